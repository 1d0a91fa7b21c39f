//! Dispatch to a real Universal Robots arm, safely (issue 17): the Dashboard, RTDE and URScript
//! clients, frames and calibration, the safety rules in [`driver::UrDriver`], a fake controller for
//! tests (`srem arm fake-ur`), and the `srem arm` commands.
//!
//! A server session drives it through [`driver::UrDriver`]: `preview(&plan, client)` →
//! `arm(client, digest, cell_clear, run_all)` → `run(client, token, Step | All)`, with
//! `stop_handle().stop()` always available (no token) and `status()` a watch of [`driver::ArmStatus`].
//! Nothing a browser sends names a host, port, limit or pose: see [`ArmRequest`].

pub mod cmd;
pub mod config;
pub mod dashboard;
pub mod driver;
pub mod fake;
pub mod frames;
pub mod ros;
pub mod rtde;
pub mod urscript;

#[cfg(test)]
mod tests;

use serde::Deserialize;
use srem_core::{PickPlace, Scene};
use srem_robot::PickPlaceRequest;

/// What a page may ask of the arm. Each variant takes only the fields listed; anything else (a
/// host, a port, a limit, a pose) is refused by the deserialiser.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ArmRequest {
    /// Preview this tab's last plan.
    ArmPreview(Empty),
    /// Arm for the preview with this digest.
    ArmEnable(EnableRequest),
    /// Run the next step or all.
    ArmRun(RunRequest),
    /// Stop the program (not an emergency stop).
    ArmStop(Empty),
    /// Drop the token.
    ArmDisarm(Empty),
}

/// A request without fields.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Empty {}

/// `arm_enable`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnableRequest {
    /// The preview digest shown.
    pub digest: String,
    /// The person confirmed the cell is clear.
    pub cell_clear: bool,
    /// The person confirmed "run all".
    #[serde(default)]
    pub run_all: bool,
}

/// `arm_run`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRequest {
    /// The token from arming.
    pub token: String,
    /// Run every remaining step (needs a run-all token).
    #[serde(default)]
    pub all: bool,
}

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
