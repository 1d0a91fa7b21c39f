//! Fuzzes every WebSocket client message, dispatched to a tab with no socket: `srem_fuzz::client::check` says what must hold.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| srem_fuzz::client::check(data));
