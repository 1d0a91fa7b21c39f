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

pub mod config;
pub mod dashboard;
pub mod driver;
pub mod envelope;
#[cfg(any(test, feature = "fake"))]
pub mod fake;
pub mod fields;
pub mod frames;
pub mod ros;
pub mod rtde;
pub mod toolpath;
pub mod ur;
pub mod urscript;

#[cfg(test)]
mod tests;

/// An arm config file of either backend.
#[derive(Debug)]
pub enum AnyConfig {
    /// A Universal Robots controller (`[robot]`).
    Ur(config::ArmConfig),
    /// A ROS 2 arm through rosbridge (`[ros]`).
    Ros(ros::config::RosConfig),
}

/// Reads an arm config: a file with a `[ros]` table is a ROS 2 arm, any other a UR arm.
pub fn load_config(path: &std::path::Path) -> anyhow::Result<AnyConfig> {
    let text = std::fs::read_to_string(path).map_err(|e| anyhow::anyhow!("reading {}: {e}", path.display()))?;
    let is_ros = text
        .parse::<toml::Table>()
        .map(|t| t.contains_key("ros"))
        .unwrap_or(false);
    Ok(if is_ros {
        AnyConfig::Ros(ros::config::RosConfig::load(path)?)
    } else {
        AnyConfig::Ur(config::ArmConfig::load(path)?)
    })
}
