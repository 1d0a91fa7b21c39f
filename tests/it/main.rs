//! Integration tests.
mod server;
