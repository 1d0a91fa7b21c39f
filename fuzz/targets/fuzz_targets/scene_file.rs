//! Fuzzes the scene file loader: `srem_fuzz::files::scene_file` says what must hold.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| srem_fuzz::files::scene_file(data));
