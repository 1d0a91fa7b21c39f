//! An arm config of either backend ([`AnyConfig`], read by [`load_config`]) and a driver of
//! either backend behind one type ([`AnyDriver`]): what a server or a terminal needs of "the arm"
//! (status, checks, preview, arming, runs, calibration), each answered once here for both.

use std::sync::Arc;

use srem_plan::{PickPlace, Scene};
use srem_robot::{HOME_JOINTS, ValidatedPlan, motion_for};
use tokio::sync::watch;

use crate::config::ArmConfig;
use crate::driver::{
    ArmStatus, ArmToken, Backend as _, CalibrationSession, Check, Clock, Preview, RunReport, RunScope, StepView,
    StopHandle,
};
use crate::error::{ArmError, Result};
use crate::ros::backend::RosDriver;
use crate::ros::config::RosConfig;
use crate::ur::UrDriver;

/// An arm config file of either backend.
#[derive(Debug)]
pub enum AnyConfig {
    /// A Universal Robots controller (`[robot]`).
    Ur(ArmConfig),
    /// A ROS 2 arm through rosbridge (`[ros]`).
    Ros(RosConfig),
}

/// Reads an arm config: a file with a `[ros]` table is a ROS 2 arm, any other a UR arm.
pub fn load_config(path: &std::path::Path) -> Result<AnyConfig> {
    let text = std::fs::read_to_string(path).map_err(|e| ArmError::io(format!("reading {}", path.display()), e))?;
    let is_ros = text
        .parse::<toml::Table>()
        .map(|t| t.contains_key("ros"))
        .unwrap_or(false);
    Ok(if is_ros {
        AnyConfig::Ros(RosConfig::load(path)?)
    } else {
        AnyConfig::Ur(ArmConfig::load(path)?)
    })
}

/// The driver of a Universal Robots arm or of a ROS 2 arm, under the same rules.
pub enum AnyDriver {
    /// A Universal Robots controller.
    Ur(Box<UrDriver>),
    /// A ROS 2 arm through rosbridge and MoveIt.
    Ros(Box<RosDriver>),
}

impl From<UrDriver> for AnyDriver {
    fn from(d: UrDriver) -> AnyDriver {
        AnyDriver::Ur(Box::new(d))
    }
}

impl From<RosDriver> for AnyDriver {
    fn from(d: RosDriver) -> AnyDriver {
        AnyDriver::Ros(Box::new(d))
    }
}

impl AnyDriver {
    /// Connects the backend `config` is for (nothing is sent that could move the arm).
    pub async fn connect(config: AnyConfig, clock: Arc<dyn Clock>, approach_gap_m: f64) -> Result<AnyDriver> {
        Ok(match config {
            AnyConfig::Ur(c) => UrDriver::connect(c, clock, approach_gap_m).await?.into(),
            AnyConfig::Ros(c) => RosDriver::connect_ros(c, clock, approach_gap_m).await?.into(),
        })
    }

    /// Whether it drives a ROS 2 arm.
    pub fn is_ros(&self) -> bool {
        matches!(self, AnyDriver::Ros(_))
    }

    /// The live status.
    pub fn status(&self) -> watch::Receiver<ArmStatus> {
        match self {
            AnyDriver::Ur(d) => d.status(),
            AnyDriver::Ros(d) => d.status(),
        }
    }

    /// The Stop that needs neither a token nor the driver.
    pub fn stop_handle(&self) -> StopHandle {
        match self {
            AnyDriver::Ur(d) => d.stop_handle(),
            AnyDriver::Ros(d) => d.stop_handle(),
        }
    }

    /// Takes up Stops and faults, and disarms when a condition of the armed state ended.
    pub async fn poll(&mut self) {
        match self {
            AnyDriver::Ur(d) => d.poll().await,
            AnyDriver::Ros(d) => d.poll().await,
        }
    }

    /// Every arming check, read now, for the preview with `digest`.
    pub async fn checks(&mut self, digest: Option<&str>) -> Vec<Check> {
        match self {
            AnyDriver::Ur(d) => d.checks(digest).await,
            AnyDriver::Ros(d) => d.checks(digest).await,
        }
    }

    /// The preview, as a page is shown it, of a validated plan on `scene` for `client`.
    pub async fn preview(&mut self, plan: &ValidatedPlan, scene: &Scene, client: &str) -> Result<Preview<StepView>> {
        Ok(match self {
            AnyDriver::Ur(d) => d.preview(plan, scene, client).await?.view(),
            AnyDriver::Ros(d) => d.preview(plan, scene, client).await?.view(),
        })
    }

    /// The preview of a plan's `actions` on `scene` for `client`: the robot model's validated
    /// motion from home ([`motion_for`]), then the backend's steps. Nothing moves.
    pub async fn preview_actions(
        &mut self,
        scene: &Scene,
        actions: &[PickPlace],
        client: &str,
    ) -> Result<Preview<StepView>> {
        let plan = motion_for(scene, actions, &HOME_JOINTS)?;
        self.preview(&plan, scene, client).await
    }

    /// The preview, for `client`, of the way home from where the arm is (see
    /// [`crate::driver::Driver::preview_home`]); `scene` is the tab's, for what a backend reads of
    /// it. Nothing moves.
    pub async fn preview_home(&mut self, scene: &Scene, client: &str) -> Result<Preview<StepView>> {
        Ok(match self {
            AnyDriver::Ur(d) => d.preview_home(scene, client).await?.view(),
            AnyDriver::Ros(d) => d.preview_home(scene, client).await?.view(),
        })
    }

    /// Arms `client` for the preview with `digest`.
    pub async fn arm(&mut self, client: &str, digest: &str, cell_clear: bool, run_all: bool) -> Result<ArmToken> {
        match self {
            AnyDriver::Ur(d) => d.arm(client, digest, cell_clear, run_all).await,
            AnyDriver::Ros(d) => d.arm(client, digest, cell_clear, run_all).await,
        }
    }

    /// Runs the next step (or all) of the armed preview.
    pub async fn run(&mut self, client: &str, token: &str, scope: RunScope) -> Result<RunReport> {
        match self {
            AnyDriver::Ur(d) => d.run(client, token, scope).await,
            AnyDriver::Ros(d) => d.run(client, token, scope).await,
        }
    }

    /// The calibration being touched.
    pub fn calibration_session(&self) -> CalibrationSession {
        match self {
            AnyDriver::Ur(d) => d.calibration_session(),
            AnyDriver::Ros(d) => d.calibration_session(),
        }
    }

    /// Records where the tool is now as touching marked point `index`.
    pub fn touch(&mut self, index: usize) -> Result<CalibrationSession> {
        match self {
            AnyDriver::Ur(d) => d.touch(index),
            AnyDriver::Ros(d) => d.touch(index),
        }
    }

    /// The touched (table, robot) pairs, when they make a calibration good enough to use.
    pub fn touched_pairs(&self) -> Result<Vec<([f64; 3], [f64; 3])>> {
        match self {
            AnyDriver::Ur(d) => d.touched_pairs(),
            AnyDriver::Ros(d) => d.touched_pairs(),
        }
    }

    /// Whether `text` is a config of this backend that loads (a new calibration written into it
    /// must still load).
    pub fn check_config_text(&self, text: &str) -> Result<()> {
        match self {
            AnyDriver::Ur(_) => ArmConfig::parse(text).map(drop),
            AnyDriver::Ros(_) => RosConfig::parse(text).map(drop),
        }
    }

    /// Puts exactly `pairs` in force (see [`crate::driver::Driver::apply_calibration`]).
    pub fn apply_calibration(&mut self, pairs: &[([f64; 3], [f64; 3])]) -> Result<()> {
        match self {
            AnyDriver::Ur(d) => d.apply_calibration(pairs),
            AnyDriver::Ros(d) => d.apply_calibration(pairs),
        }
    }

    /// Where the tool is now in the robot's frame, metres, or why it is not known.
    pub fn tool_in_robot_m(&self) -> std::result::Result<[f64; 3], String> {
        match self {
            AnyDriver::Ur(d) => d.backend().tool_in_robot_m(),
            AnyDriver::Ros(d) => d.backend().tool_in_robot_m(),
        }
    }

    /// The client the preview in force was made for.
    pub fn preview_client(&self) -> Option<&str> {
        match self {
            AnyDriver::Ur(d) => d.preview_client(),
            AnyDriver::Ros(d) => d.preview_client(),
        }
    }

    /// Drops the token (the preview stays).
    pub fn disarm(&mut self, why: &str) {
        match self {
            AnyDriver::Ur(d) => d.disarm(why),
            AnyDriver::Ros(d) => d.disarm(why),
        }
    }

    /// Drops the preview and the token.
    pub fn invalidate(&mut self, why: &str) {
        match self {
            AnyDriver::Ur(d) => d.invalidate(why),
            AnyDriver::Ros(d) => d.invalidate(why),
        }
    }
}
