//! Fuzzes the instruction parser and grounder on any text and scene: `srem_fuzz::instruction::check` says what must hold.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| srem_fuzz::instruction::check(data));
