//! Fuzzes the concept card and weights file loaders: `srem_fuzz::files::concept_files` says what must hold.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| srem_fuzz::files::concept_files(data));
