//! The plain data the driver and its backends exchange and a page or terminal is shown: checks,
//! steps and previews, tokens, run reports, readings and the live status.

use serde::Serialize;

use crate::frames::Calibration;

/// One arming check.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// What is checked.
    pub name: &'static str,
    /// Whether it passed.
    pub ok: bool,
    /// The value read, or why it failed.
    pub detail: String,
}

impl Check {
    /// The check every backend makes of its calibration: one in force whose largest residual is
    /// at most 5 mm.
    pub fn calibration(calibration: &Result<Calibration, String>) -> Check {
        let (ok, detail) = match calibration {
            Ok(c) => (
                c.is_valid(),
                format!("largest residual {:.1} mm (≤ 5 mm)", c.max_residual_m * 1000.0),
            ),
            Err(e) => (false, e.clone()),
        };
        Check {
            name: "calibration valid",
            ok,
            detail,
        }
    }
}

/// What every backend's step is, whatever it sends.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepCommon {
    /// 0-based index in the preview.
    pub index: usize,
    /// The action it carries out (`None`: the way home).
    pub action_idx: Option<usize>,
    /// The object it moves (`None`: the way home).
    pub object_id: Option<String>,
    /// The tool path in the table frame (start, then each waypoint), metres.
    pub path_table_m: Vec<[f64; 3]>,
    /// Predicted duration, seconds.
    pub predicted_s: f64,
}

/// What every backend's step shows in a preview.
pub trait StepInfo: Serialize + Send + Sync + 'static {
    /// The fields every backend's step has.
    fn common(&self) -> &StepCommon;
    /// The exact text of what is sent (URScript, or the trajectories and gripper commands as JSON):
    /// the preview's digest covers it.
    fn sent_text(&self) -> &str;
    /// 0-based index in the preview.
    fn index(&self) -> usize {
        self.common().index
    }
    /// The object it moves (`None`: the way home).
    fn object_id(&self) -> Option<&str> {
        self.common().object_id.as_deref()
    }
    /// Predicted duration, seconds.
    fn predicted_s(&self) -> f64 {
        self.common().predicted_s
    }
    /// The tool path in the table frame (start, then each waypoint), metres.
    fn path_table_m(&self) -> &[[f64; 3]] {
        &self.common().path_table_m
    }
}

/// What a page is shown of one step, whatever the backend.
#[derive(Debug, Clone, Serialize)]
pub struct StepView {
    /// 0-based index in the preview.
    pub index: usize,
    /// The object it moves (`None`: the way home).
    pub object_id: Option<String>,
    /// Predicted duration, seconds.
    pub predicted_s: f64,
    /// The tool path in the table frame, metres.
    pub path_table_m: Vec<[f64; 3]>,
    /// The exact text sent.
    pub script: String,
}

impl<S: StepInfo> Preview<S> {
    /// What a page is shown.
    pub fn view(&self) -> Preview<StepView> {
        Preview {
            digest: self.digest.clone(),
            programs: self
                .programs
                .iter()
                .map(|s| StepView {
                    index: s.index(),
                    object_id: s.object_id().map(str::to_string),
                    predicted_s: s.predicted_s(),
                    path_table_m: s.path_table_m().to_vec(),
                    script: s.sent_text().to_string(),
                })
                .collect(),
            total_s: self.total_s,
            calibration_residual_m: self.calibration_residual_m,
        }
    }
}

/// A preview: the exact steps, the tool path and the durations; nothing moves.
#[derive(Debug, Clone, Serialize)]
pub struct Preview<S> {
    /// SHA-256 of the steps' text, hex.
    pub digest: String,
    /// The steps, one per pick-and-place, then the way home (`programs` for the page's sake:
    /// URScript programs, or MoveIt trajectories with gripper commands).
    pub programs: Vec<S>,
    /// The sum of the predicted durations, seconds.
    pub total_s: f64,
    /// The calibration's largest residual, metres.
    pub calibration_residual_m: f64,
}

/// A backend's steps for a plan, before the driver digests them.
pub struct Prepared<S> {
    /// The steps.
    pub steps: Vec<S>,
    /// The calibration's largest residual, metres.
    pub calibration_residual_m: f64,
}

/// A token returned by arming.
#[derive(Debug, Clone, Serialize)]
pub struct ArmToken {
    /// The secret the client hands back.
    pub token: String,
    /// The preview it is bound to.
    pub digest: String,
    /// Seconds until it expires.
    pub expires_in_s: f64,
    /// Whether "run all" was confirmed.
    pub run_all: bool,
}

/// Where a plan to prepare starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanStart {
    /// At the recorded home (every plan of the planner's actions).
    Home,
    /// Where the arm is now (the way home after a Stop or an unfinished run).
    WhereTheArmIs,
}

/// How much a run call runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunScope {
    /// The next step only.
    Step,
    /// Every remaining step (needs a token armed with `run_all`).
    All,
}

/// What a run call did.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// Steps that ran to their end in this call.
    pub completed: Vec<usize>,
    /// Steps of the preview not yet run.
    pub remaining: usize,
}

/// What a backend reads of the arm, for the status.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Reading {
    /// Telemetry is streaming.
    pub connected: bool,
    /// Age of the newest telemetry, ms.
    pub age_ms: Option<f64>,
    /// The robot mode (UR `robot_mode`, or the adapter's mode topic).
    pub robot_mode: Option<i32>,
    /// The safety mode (UR `safety_mode`, or the adapter's).
    pub safety_mode: Option<i32>,
    /// The robot mode in words (`RUNNING`, `IDLE`, …).
    pub robot_mode_name: Option<String>,
    /// The safety mode in words (`NORMAL`, `PROTECTIVE_STOP`, …).
    pub safety_mode_name: Option<String>,
    /// The tool on the table, metres.
    pub tcp_table_m: Option<[f64; 3]>,
}

/// The live state for a page or terminal.
#[derive(Debug, Clone, Default, Serialize)]
pub struct ArmStatus {
    /// What the backend reads of the arm (its fields first in the JSON, as they were).
    #[serde(flatten)]
    pub reading: Reading,
    /// The client holding a live token.
    pub armed_by: Option<String>,
    /// The client whose run is sending steps now.
    pub running_for: Option<String>,
    /// The last fault (cleared by a fresh preview).
    pub fault: Option<String>,
    /// Whether the scene is still known (false after any fault).
    pub scene_known: bool,
    /// The next step to run.
    pub next_program: usize,
    /// Steps in the preview.
    pub n_programs: usize,
}
