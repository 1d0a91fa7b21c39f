//! The one integration test binary: a module per feature.
// Test helpers outside #[test] functions unwrap too; a panic is a test failure.
#![allow(clippy::unwrap_used)]

mod architecture;
mod bench;
mod conflicts;
mod corpus;
mod direction_words;
mod energies;
mod examples_files;
mod execute;
mod grounding;
mod held_out;
mod kill_saves;
mod landscape;
mod perceive;
mod phrasing;
mod plan;
mod quality;
#[cfg(feature = "rerun")]
mod record;
mod sampler_limits;
mod scene_files;
mod server;
mod server_arm;
mod server_execute;
mod server_limits;
mod soak;
mod teach;
mod truth;
