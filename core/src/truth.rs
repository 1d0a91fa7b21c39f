//! Oracle truth tests of the built-in concepts (DESIGN.md's table). They score results in
//! benchmarks and tests; the energy planner never uses them.
