//! `srem-sim`: pick-and-place on a simulated UR5e with a suction cup, in rapier3d.
//!
//! A [`Scene`](srem_plan::Scene) becomes a rapier world (table top at z = 0, gravity −z, 240 Hz);
//! the arm's links are kinematic capsules driven every step from a validated motion plan through
//! the robot model's forward kinematics; suction is a fixed joint that breaks above a force limit.
//! Time is counted in physics steps, never wall clock, and the same episode gives the same
//! `state_hash` in any process.
//!
//! # Use
//! `srem_robot::motion_for` (the robot model's chain from a scene's actions) gives a
//! `ValidatedPlan`; [`Simulator::new`] loads the scene with the arm at the plan's start joints,
//! [`Simulator::settle`] lets it come to rest, [`Simulator::execute`] runs the plan and reports each
//! action, [`Simulator::finish`] gives the final state and hash. [`bench_sim`] measures speed.
//! [`Simulator::render`] and [`Simulator::render_heightmap`] are its cameras.
#![warn(missing_docs)]

mod arm;
mod bench;
mod config;
mod error;
mod executor;
mod render;
mod report;
mod shapes;
mod world;

pub use bench::{SimBench, bench_sim};
pub use config::{DT_S, GRAVITY_M_PER_S2, SimConfig, SuctionConfig};
pub use error::SimError;
pub use executor::{DISTURBED_M, Hooks, MAX_ACTION_S, PLACE_TOLERANCE_DEG, PLACE_TOLERANCE_M, Simulator};
pub use render::{CameraView, RenderNoise, Rendered};
pub use report::{ActionReport, ArmCollision, Disturbed, Execution, Frame, FrameObject, Outcome, Target};
pub use world::{ObjectState, Settle};

#[cfg(test)]
mod tests;
