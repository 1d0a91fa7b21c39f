//! The ROS 2 arm's config file (`arm.toml` with a `[ros]` table): the rosbridge address, the robot
//! adapter and its overrides, the speed caps, the parallel gripper's grasp, and the calibration —
//! the only source of addresses, limits and poses. Caps above the hard caps in code are refused,
//! never clipped.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::adapter::{Adapter, AdapterKind, Gripper};
use crate::config::{
    CalibrationSection, HARD_MAX_JOINT_SPEED_RAD_S, LimitsSection, in_range, load_file, parse_checked, positive_capped,
};
use crate::envelope::{BaseEnvelope, EnvelopeSection};
use crate::error::{ArmError, Result};

/// The whole file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RosConfig {
    /// The bridge and the robot.
    pub ros: RosSection,
    /// Tool speeds (each ≤ its hard cap).
    #[serde(default)]
    pub limits: LimitsSection,
    /// A parallel gripper's grasp (Franka Hand, or a `GripperCommand` gripper).
    #[serde(default)]
    pub grasp: GraspSection,
    /// Touched points, table frame ↔ the planning frame.
    pub calibration: CalibrationSection,
    /// Where a tool point sent to MoveIt may be, planning frame (defaults from the adapter's reach).
    #[serde(default)]
    pub envelope: EnvelopeSection,
    /// The audit log (JSON lines); relative paths are beside the config file.
    #[serde(default = "default_audit_log")]
    pub audit_log: PathBuf,
}

/// `[ros]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RosSection {
    /// `ws://host:9090` of `rosbridge_websocket` (rosbridge_suite ≥ 2.0).
    pub url: String,
    /// The robot adapter: `ur`, `fr3`, `xarm` or `generic`.
    pub adapter: AdapterKind,
    /// MoveIt planning group (default: the adapter's).
    #[serde(default)]
    pub group: Option<String>,
    /// The tip link MoveIt moves (default: the adapter's).
    #[serde(default)]
    pub tip_link: Option<String>,
    /// MoveIt's planning frame, where the calibration's robot points are (default: the adapter's).
    #[serde(default)]
    pub planning_frame: Option<String>,
    /// The group's joints in order (default: the adapter's).
    #[serde(default)]
    pub joint_names: Option<Vec<String>>,
    /// UR: the digital output driving the vacuum valve.
    #[serde(default)]
    pub vacuum_pin: Option<u8>,
    /// Every joint's speed cap, rad/s (≤ 1.05).
    #[serde(default = "default_joint_speed")]
    pub joint_speed_rad_s: f64,
    /// How far the tip link is beyond the flange, metres (default: the adapter's; set it when
    /// `tip_link` names a TCP link of your own tool).
    #[serde(default)]
    pub tool_length_m: Option<f64>,
}

/// `[grasp]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspSection {
    /// Grasp force, N (Franka Hand: ≤ 70).
    pub force_n: f64,
    /// Finger speed, m/s.
    pub speed_m_s: f64,
    /// How far below an object's top the fingers close, metres (at most half its height).
    pub depth_m: f64,
    /// The gripper's widest opening, metres (Franka Hand 0.08).
    pub max_width_m: f64,
    /// Extra opening beyond the object on the way down, metres.
    pub clearance_m: f64,
}

impl Default for GraspSection {
    fn default() -> Self {
        Self {
            force_n: 20.0,
            speed_m_s: 0.05,
            depth_m: 0.02,
            max_width_m: 0.08,
            clearance_m: 0.01,
        }
    }
}

fn default_audit_log() -> PathBuf {
    PathBuf::from("arm-audit.jsonl")
}

fn default_joint_speed() -> f64 {
    0.5
}

impl RosConfig {
    /// Reads and checks a config file; the audit log path is resolved beside it.
    pub fn load(path: &Path) -> Result<RosConfig> {
        load_file(path, RosConfig::parse, |c| &mut c.audit_log)
    }

    /// Parses and checks config text.
    pub fn parse(text: &str) -> Result<RosConfig> {
        parse_checked(text, "ROS arm config", RosConfig::check)
    }

    /// The adapter preset with this file's overrides.
    pub fn adapter(&self) -> Adapter {
        let r = &self.ros;
        let mut a = Adapter::preset(r.adapter);
        if let Some(g) = &r.group {
            a.group = g.clone();
        }
        if let Some(t) = &r.tip_link {
            a.tip_link = t.clone();
        }
        if let Some(f) = &r.planning_frame {
            a.planning_frame = f.clone();
        }
        if let Some(j) = &r.joint_names {
            a.joint_names = j.clone();
        }
        if let (Some(p), Gripper::UrSetIo { pin, .. }) = (r.vacuum_pin, &mut a.gripper) {
            *pin = p;
        }
        if let Some(t) = r.tool_length_m {
            a.tool_length_m = t;
        }
        a
    }

    /// The envelope in force, planning frame: `[envelope]` over the adapter's reach and tool.
    pub fn envelope(&self) -> Result<BaseEnvelope> {
        let a = self.adapter();
        self.envelope.resolve(a.reach_m, a.tool_length_m)
    }

    fn check(&self) -> Result<()> {
        let r = &self.ros;
        let Some(rest) = r.url.strip_prefix("ws://") else {
            return Err(ArmError::config(
                "ros.url",
                format!("= {:?}: rosbridge's address starts with ws://", r.url),
            ));
        };
        if rest.trim_matches('/').is_empty() {
            return Err(ArmError::config("ros.url", format!("= {:?} names no host", r.url)));
        }
        if let Some(j) = &r.joint_names
            && j.is_empty()
        {
            return Err(ArmError::config("ros.joint_names", "is empty"));
        }
        if r.vacuum_pin.is_some() && r.adapter != AdapterKind::Ur {
            return Err(ArmError::config("ros.vacuum_pin", "is for the ur adapter only"));
        }
        if let Some(p) = r.vacuum_pin
            && p > 17
        {
            return Err(ArmError::config(
                "ros.vacuum_pin",
                format!("= {p} is not a UR digital output (0–17)"),
            ));
        }
        positive_capped("ros.joint_speed_rad_s", r.joint_speed_rad_s, HARD_MAX_JOINT_SPEED_RAD_S)?;
        if let Some(t) = r.tool_length_m {
            in_range("ros.tool_length_m", t, 0.0, 0.4)?;
        }
        self.envelope()?;
        self.limits.check()?;
        let g = &self.grasp;
        in_range("grasp.force_n", g.force_n, 1.0, 70.0)?;
        in_range("grasp.speed_m_s", g.speed_m_s, 0.005, 0.1)?;
        in_range("grasp.depth_m", g.depth_m, 0.0, 0.05)?;
        in_range("grasp.max_width_m", g.max_width_m, 0.01, 0.3)?;
        in_range("grasp.clearance_m", g.clearance_m, 0.0, 0.05)?;
        self.calibration.check()
    }
}

/// The config of an arm behind a loopback bridge (the fake): its port, the adapter, calibration
/// points (table, planning frame) and the audit log; the limits at the hard caps.
pub fn loopback_ros_config_text(
    port: u16,
    adapter: AdapterKind,
    points: &[([f64; 3], [f64; 3])],
    audit_log: &Path,
) -> String {
    let pts: String = points
        .iter()
        .map(|(t, b)| format!("  {{ table_m = {t:?}, base_m = {b:?} }},\n"))
        .collect();
    let adapter = serde_json::to_value(adapter)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default();
    format!(
        "audit_log = {:?}\n\
         [ros]\nurl = \"ws://127.0.0.1:{port}\"\nadapter = {adapter:?}\njoint_speed_rad_s = 1.0\n\
         [limits]\ntravel_speed_m_s = 0.25\napproach_speed_m_s = 0.1\naccel_m_s2 = 1.2\npress_m = 0.003\n\
         [calibration]\npoints = [\n{pts}]\n",
        audit_log.display().to_string(),
    )
}
