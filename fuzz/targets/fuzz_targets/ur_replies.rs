//! Fuzzes the RTDE stream and the Dashboard replies the UR driver reads: `srem_fuzz::ur::check` says what must hold.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| srem_fuzz::ur::check(data));
