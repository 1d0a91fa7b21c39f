//! Benchmark suites: seeded episode generators and the evaluation of a planner on them.
