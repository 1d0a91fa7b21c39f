//! `srem-arm`: dispatch to a real arm, safely: the safety rules in [`driver::Driver`], whatever the
//! backend; the Universal Robots backend ([`ur`]: Dashboard, RTDE and URScript clients, frames and
//! calibration), the ROS 2 backend ([`ros`]), and, with the cargo feature `fake`, the loopback fake
//! controllers ([`fake`]) that tests, `srem arm fake-ur|fake-ros` and `srem arm chaos` run against.
//! The motion comes from `srem_robot::motion_for`; nothing here knows the physics simulator.
//!
//! A server session drives it through [`driver::Driver`]: `preview(&plan, &scene, client)` →
//! `arm(client, digest, cell_clear, run_all)` → `run(client, token, Step | All)`, with
//! `stop_handle().stop()` always available (no token) and `status()` a watch of [`driver::ArmStatus`].
//! Nothing a browser sends names a host, port, limit or pose: the page's `arm_*` messages
//! (`serve::protocol`) carry ids, a digest, a token, confirmations and a marked point's number.

pub mod any_driver;
pub mod config;
pub mod dashboard;
pub mod driver;
pub mod envelope;
pub mod error;
#[cfg(any(test, feature = "fake"))]
pub mod fake;
pub mod fields;
pub mod frames;
pub mod refusal;
pub mod ros;
pub mod rtde;
pub mod toolpath;
pub mod ur;
pub mod urscript;

#[cfg(test)]
mod tests;

pub use any_driver::{AnyConfig, AnyDriver, load_config};
pub use error::{ArmError, Result};
pub use refusal::Refusal;
