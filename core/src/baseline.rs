//! Baseline planners: `initial` (nothing moves) and `sequential` (oracle placement, one predicate at a time).
