//! Dispatch to a real arm, safely: the safety rules in [`driver::Driver`], whatever the backend;
//! the Universal Robots backend ([`ur`]: Dashboard, RTDE and URScript clients, frames and
//! calibration), a fake controller for tests (`srem arm fake-ur`), and the `srem arm` commands.
//!
//! A server session drives it through [`driver::Driver`]: `preview(&plan, &scene, client)` →
//! `arm(client, digest, cell_clear, run_all)` → `run(client, token, Step | All)`, with
//! `stop_handle().stop()` always available (no token) and `status()` a watch of [`driver::ArmStatus`].
//! Nothing a browser sends names a host, port, limit or pose: the page's `arm_*` messages
//! (`serve::protocol`) carry ids, a digest, a token, confirmations and a marked point's number.

pub mod cmd;
pub mod config;
pub mod dashboard;
pub mod driver;
pub mod envelope;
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

use srem_plan::{PickPlace, Scene};
use srem_robot::PickPlaceRequest;

/// The robot model's pick-and-place requests for ordered actions (srem-sim's, the simulator's own:
/// each object followed as the actions move it, the guarded descent above what is under each place),
/// refusing an action that picks an object the scene does not have.
pub fn pick_place_requests(scene: &Scene, actions: &[PickPlace]) -> anyhow::Result<Vec<PickPlaceRequest>> {
    for a in actions {
        anyhow::ensure!(
            scene.index_of(&a.pick).is_some(),
            "action picks {:?}, which is not in the scene",
            a.pick
        );
    }
    Ok(srem_sim::pick_place_requests(scene, actions))
}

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
