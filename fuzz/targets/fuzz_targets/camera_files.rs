//! Fuzzes srem perceive's camera file and PNG decoding: `srem_fuzz::camera::check` says what must hold.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| srem_fuzz::camera::check(data));
