//! Integration tests.
mod plan;
