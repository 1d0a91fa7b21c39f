//! Fuzzes the rosbridge frames the ROS 2 driver reads: `srem_fuzz::ros::check` says what must hold.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| srem_fuzz::ros::check(data));
