//! Fuzzes the example-set file loader: `srem_fuzz::files::example_file` says what must hold.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| srem_fuzz::files::example_file(data));
