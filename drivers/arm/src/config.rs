//! `arm.toml`: where the robot is, its tool, the speeds, the vacuum I/O, the recorded home and the
//! calibration points — the only source of hosts, ports, limits and poses (nothing a browser sends
//! names one). Limits above the hard caps in code are refused, never clipped.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use serde::de::DeserializeOwned;
use srem_robot::Joints;

use super::envelope::{BaseEnvelope, EnvelopeSection};
pub use super::fields::{in_range, positive_capped};
use super::frames::{Calibration, fit_rigid};
use crate::error::{ArmError, Context as _, Result};

/// Hard caps no config can exceed (URScript's own movel/movej defaults).
pub const HARD_MAX_TOOL_SPEED_M_S: f64 = 0.25;
/// Hard cap on tool acceleration, m/s².
pub const HARD_MAX_TOOL_ACCEL_M_S2: f64 = 1.2;
/// Hard cap on joint speed, rad/s (only a `movej` would use it; the generator emits none).
pub const HARD_MAX_JOINT_SPEED_RAD_S: f64 = 1.05;
/// Hard cap on joint acceleration, rad/s².
pub const HARD_MAX_JOINT_ACCEL_RAD_S2: f64 = 1.4;

/// The whole config file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmConfig {
    /// Controller address and ports.
    pub robot: RobotSection,
    /// The suction tool.
    pub tool: ToolSection,
    /// Speeds (each ≤ its hard cap).
    #[serde(default)]
    pub limits: LimitsSection,
    /// The vacuum valve and (optional) sensor.
    pub vacuum: VacuumSection,
    /// RTDE output registers our programs write.
    #[serde(default)]
    pub registers: RegistersSection,
    /// The recorded home.
    pub home: HomeSection,
    /// Touched points, table frame ↔ controller base.
    pub calibration: CalibrationSection,
    /// Where a tool point sent to the controller may be, base frame (defaults from the reach).
    #[serde(default)]
    pub envelope: EnvelopeSection,
    /// The audit log (JSON lines); relative paths are beside the config file.
    #[serde(default = "default_audit_log")]
    pub audit_log: PathBuf,
}

/// The UR5e's reach (Universal Robots' data sheet: 850 mm), metres.
pub const UR5E_REACH_M: f64 = 0.85;

/// `[robot]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    /// Host name or address of the controller.
    pub host: String,
    /// Dashboard server port.
    #[serde(default = "default_dashboard_port")]
    pub dashboard_port: u16,
    /// RTDE port.
    #[serde(default = "default_rtde_port")]
    pub rtde_port: u16,
    /// Secondary client interface port (URScript).
    #[serde(default = "default_script_port")]
    pub script_port: u16,
    /// Arm model; only `ur5e` has a kinematic model here.
    pub model: String,
    /// RTDE output frequency, Hz (125–500; CB3 controllers at most 125).
    #[serde(default = "default_frequency")]
    pub rtde_frequency_hz: f64,
}

/// `[tool]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToolSection {
    /// Distance from the flange to the cup's tip along the flange z axis, metres.
    pub tcp_length_m: f64,
    /// Tool mass, kg.
    pub mass_kg: f64,
    /// Centre of gravity in the flange frame, metres.
    pub cog_m: [f64; 3],
}

/// `[limits]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSection {
    /// Travel between above-pick and above-place, m/s.
    pub travel_speed_m_s: f64,
    /// Vertical approaches, descents, lifts and retreats, m/s.
    pub approach_speed_m_s: f64,
    /// Tool acceleration, m/s².
    pub accel_m_s2: f64,
    /// How far below the expected contact the cup presses, metres (≤ 0.01).
    pub press_m: f64,
}

impl Default for LimitsSection {
    fn default() -> Self {
        Self {
            travel_speed_m_s: 0.10,
            approach_speed_m_s: 0.03,
            accel_m_s2: 0.3,
            press_m: 0.003,
        }
    }
}

/// Which digital output bank drives the valve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IoBank {
    /// `set_standard_digital_out` / `get_standard_digital_in` (pins 0–7).
    Standard,
    /// `set_tool_digital_out` / `get_tool_digital_in` (pins 0–1).
    Tool,
}

/// `[vacuum]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VacuumSection {
    /// Output bank of the valve.
    pub bank: IoBank,
    /// Output pin of the valve.
    pub output_pin: u8,
    /// Input pin of a vacuum sensor on the same bank (checked after each grip), if any.
    #[serde(default)]
    pub sensor_pin: Option<u8>,
    /// Wait after switching, seconds.
    #[serde(default = "default_settle")]
    pub settle_s: f64,
}

/// `[registers]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegistersSection {
    /// Output int register for progress (24–47, the external-client range).
    pub progress: u8,
    /// Output int register for the run token.
    pub run_token: u8,
}

impl Default for RegistersSection {
    fn default() -> Self {
        Self {
            progress: 24,
            run_token: 25,
        }
    }
}

/// `[home]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HomeSection {
    /// The recorded home joints, radians (read from `actual_q` at commissioning).
    pub joints_rad: Joints,
}

/// `[calibration]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationSection {
    /// At least 3 touched points.
    pub points: Vec<CalibrationPoint>,
}

/// One touched point: where it is on the table and where the controller read the TCP.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationPoint {
    /// Table frame, metres.
    pub table_m: [f64; 3],
    /// Controller `base` frame (`actual_TCP_pose` x, y, z), metres.
    pub base_m: [f64; 3],
}

/// Reads a config file with `parse`; the audit log path `audit_log` points at, when relative, is
/// resolved beside the file. Both backends' configs load so.
pub(crate) fn load_file<T>(
    path: &Path,
    parse: impl FnOnce(&str) -> Result<T>,
    audit_log: impl FnOnce(&mut T) -> &mut PathBuf,
) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| ArmError::io(format!("reading {}", path.display()), e))?;
    let mut config = parse(&text).with_context(|| format!("in {}", path.display()))?;
    let log = audit_log(&mut config);
    if log.is_relative() {
        let dir = path.parent().unwrap_or(Path::new("."));
        *log = dir.join(&*log);
    }
    Ok(config)
}

/// Parses TOML config text (`what` names it in a syntax error) and checks it with `check`.
pub(crate) fn parse_checked<T: DeserializeOwned>(
    text: &str,
    what: &'static str,
    check: impl FnOnce(&T) -> Result<()>,
) -> Result<T> {
    let config: T = toml::from_str(text).map_err(|error| ArmError::ConfigSyntax { what, error })?;
    check(&config)?;
    Ok(config)
}

fn default_audit_log() -> PathBuf {
    PathBuf::from("arm-audit.jsonl")
}
fn default_dashboard_port() -> u16 {
    29999
}
fn default_rtde_port() -> u16 {
    30004
}
fn default_script_port() -> u16 {
    30002
}
fn default_frequency() -> f64 {
    125.0
}
fn default_settle() -> f64 {
    0.3
}

impl ArmConfig {
    /// Reads and checks a config file; the audit log path is resolved beside it.
    pub fn load(path: &Path) -> Result<ArmConfig> {
        load_file(path, ArmConfig::parse, |c| &mut c.audit_log)
    }

    /// Parses and checks config text.
    pub fn parse(text: &str) -> Result<ArmConfig> {
        parse_checked(text, "arm config", ArmConfig::check)
    }

    fn check(&self) -> Result<()> {
        if self.robot.host.trim().is_empty() {
            return Err(ArmError::config("robot.host", "is empty"));
        }
        if self.robot.model != "ur5e" {
            return Err(ArmError::config(
                "robot.model",
                format!(
                    "= {:?}: only \"ur5e\" has a kinematic model for the reach check",
                    self.robot.model
                ),
            ));
        }
        if !(125.0..=500.0).contains(&self.robot.rtde_frequency_hz) {
            return Err(ArmError::config(
                "robot.rtde_frequency_hz",
                format!("= {} is outside [125, 500]", self.robot.rtde_frequency_hz),
            ));
        }
        let t = &self.tool;
        in_range("tool.tcp_length_m", t.tcp_length_m, 0.0, 0.4)?;
        in_range("tool.mass_kg", t.mass_kg, 0.0, 5.0)?;
        for (i, c) in t.cog_m.iter().enumerate() {
            in_range(&format!("tool.cog_m[{i}]"), *c, -0.3, 0.3)?;
        }
        self.limits.check()?;
        let v = &self.vacuum;
        let max_pin = match v.bank {
            IoBank::Standard => 7,
            IoBank::Tool => 1,
        };
        if v.output_pin > max_pin {
            return Err(ArmError::config(
                "vacuum.output_pin",
                format!("= {} is above {max_pin} for this bank", v.output_pin),
            ));
        }
        if let Some(p) = v.sensor_pin
            && p > max_pin
        {
            return Err(ArmError::config(
                "vacuum.sensor_pin",
                format!("= {p} is above {max_pin} for this bank"),
            ));
        }
        in_range("vacuum.settle_s", v.settle_s, 0.0, 5.0)?;
        let r = &self.registers;
        for (name, reg) in [("registers.progress", r.progress), ("registers.run_token", r.run_token)] {
            if !(24..=47).contains(&reg) {
                return Err(ArmError::config(
                    name,
                    format!("= {reg} is outside the external-client range 24–47"),
                ));
            }
        }
        if r.progress == r.run_token {
            return Err(ArmError::config(
                "registers.progress",
                format!("and registers.run_token are both {}", r.progress),
            ));
        }
        for (i, q) in self.home.joints_rad.iter().enumerate() {
            in_range(&format!("home.joints_rad[{i}]"), *q, -7.0, 7.0)?;
        }
        self.envelope()?;
        self.calibration.check()
    }

    /// The base-frame envelope in force: `[envelope]` over the UR5e's reach and this tool.
    pub fn envelope(&self) -> Result<BaseEnvelope> {
        self.envelope.resolve(UR5E_REACH_M, self.tool.tcp_length_m)
    }
}

impl LimitsSection {
    /// Every speed positive and under its hard cap, the press at most 10 mm.
    pub fn check(&self) -> Result<()> {
        let l = &self;
        positive_capped("limits.travel_speed_m_s", l.travel_speed_m_s, HARD_MAX_TOOL_SPEED_M_S)?;
        positive_capped(
            "limits.approach_speed_m_s",
            l.approach_speed_m_s,
            HARD_MAX_TOOL_SPEED_M_S,
        )?;
        positive_capped("limits.accel_m_s2", l.accel_m_s2, HARD_MAX_TOOL_ACCEL_M_S2)?;
        in_range("limits.press_m", l.press_m, 0.0, 0.01)?;
        Ok(())
    }
}

impl CalibrationSection {
    /// The points as (table, robot) pairs.
    pub fn pairs(&self) -> Vec<([f64; 3], [f64; 3])> {
        self.points.iter().map(|p| (p.table_m, p.base_m)).collect()
    }

    /// The points of (table, robot) pairs.
    pub fn from_pairs(pairs: &[([f64; 3], [f64; 3])]) -> CalibrationSection {
        CalibrationSection {
            points: pairs
                .iter()
                .map(|(table_m, base_m)| CalibrationPoint {
                    table_m: *table_m,
                    base_m: *base_m,
                })
                .collect(),
        }
    }

    /// The calibration fitted to these points, or why none fits (in words): what a backend
    /// holds in force from its config.
    pub fn fit(&self) -> std::result::Result<Calibration, String> {
        fit_rigid(&self.pairs()).map_err(|e| format!("{e:#}"))
    }

    /// Replaces the points with `pairs` when they fit, and gives their calibration; pairs that do
    /// not fit change nothing.
    pub fn replace(&mut self, pairs: &[([f64; 3], [f64; 3])]) -> Result<Calibration> {
        let calibration = fit_rigid(pairs)?;
        *self = CalibrationSection::from_pairs(pairs);
        Ok(calibration)
    }

    /// The marked table points.
    pub fn table_points(&self) -> Vec<[f64; 3]> {
        self.points.iter().map(|p| p.table_m).collect()
    }

    /// At least 3 points, every coordinate a finite number of metres.
    pub fn check(&self) -> Result<()> {
        if self.points.len() < 3 {
            return Err(ArmError::config(
                "calibration.points",
                format!("has {} points; at least 3 touched points are needed", self.points.len()),
            ));
        }
        for (i, p) in self.points.iter().enumerate() {
            if !p
                .table_m
                .iter()
                .chain(&p.base_m)
                .all(|v| v.is_finite() && v.abs() < 5.0)
            {
                return Err(ArmError::config(
                    format!("calibration.points[{i}]"),
                    "has a coordinate that is not a finite number of metres",
                ));
            }
        }
        Ok(())
    }
}

/// `text` (an `arm.toml`) with its `[calibration]` table replaced by `pairs` (table, robot), every
/// other line kept as it was.
pub fn with_calibration(text: &str, pairs: &[([f64; 3], [f64; 3])]) -> Result<String> {
    let lines: Vec<&str> = text.lines().collect();
    let is_header = |l: &str| l.trim_start().starts_with('[') && !l.trim_start().starts_with("[[");
    let Some(start) = lines.iter().position(|l| l.trim() == "[calibration]") else {
        return Err(ArmError::NoCalibrationTable);
    };
    let end = lines[start + 1..]
        .iter()
        .position(|l| {
            // A table header starts a line with `[name]`; an array's continuation does not.
            let t = l.trim_start();
            is_header(l)
                && t.find(']')
                    .is_some_and(|e| t[1..e].chars().all(|c| c.is_alphanumeric() || "_.-".contains(c)))
        })
        .map_or(lines.len(), |k| start + 1 + k);
    let mut out: Vec<String> = lines[..start].iter().map(|l| l.to_string()).collect();
    out.push("[calibration]".into());
    out.push("points = [".into());
    for (t, r) in pairs {
        out.push(format!("  {{ table_m = {t:?}, base_m = {r:?} }},"));
    }
    out.push("]".into());
    out.extend(lines[end..].iter().map(|l| l.to_string()));
    let mut text = out.join("\n");
    text.push('\n');
    Ok(text)
}

/// The config text `old` with `pairs` as its calibration, every other line kept, once `check` (the
/// driver's: it must still load, and its calibration pass) accepts it. Writing it is the caller's:
/// whole or not at all.
pub fn calibrated_config(
    old: &str,
    pairs: &[([f64; 3], [f64; 3])],
    check: impl Fn(&str) -> Result<()>,
) -> Result<String> {
    let new = with_calibration(old, pairs)?;
    check(&new).with_context(|| "the new calibration".to_string())?;
    Ok(new)
}

/// The config of an arm on loopback (the fake controller): its three ports, calibration points
/// (table, base), the home joints and the audit log; the limits at UR's defaults, below the caps.
pub fn loopback_config_text(
    ports: [u16; 3],
    points: &[([f64; 3], [f64; 3])],
    home: Joints,
    audit_log: &std::path::Path,
) -> String {
    let pts: String = points
        .iter()
        .map(|(t, b)| format!("  {{ table_m = {t:?}, base_m = {b:?} }},\n"))
        .collect();
    format!(
        "audit_log = {:?}\n\
         [robot]\nhost = \"127.0.0.1\"\ndashboard_port = {}\nrtde_port = {}\nscript_port = {}\nmodel = \"ur5e\"\nrtde_frequency_hz = 250.0\n\
         [tool]\ntcp_length_m = 0.12\nmass_kg = 0.4\ncog_m = [0.0, 0.0, 0.05]\n\
         [limits]\ntravel_speed_m_s = 0.25\napproach_speed_m_s = 0.1\naccel_m_s2 = 1.2\npress_m = 0.003\n\
         [vacuum]\nbank = \"standard\"\noutput_pin = 0\nsensor_pin = 1\nsettle_s = 0.1\n\
         [home]\njoints_rad = {:?}\n\
         [calibration]\npoints = [\n{pts}]\n",
        audit_log.display().to_string(),
        ports[0],
        ports[1],
        ports[2],
        home
    )
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A config for tests: loopback ports, the model's home, calibration points of `base_from_table`.
    pub(crate) fn test_config_text(ports: [u16; 3], points: &[([f64; 3], [f64; 3])], home: Joints) -> String {
        loopback_config_text(ports, points, home, std::path::Path::new("/dev/null"))
    }

    fn sample() -> String {
        let pts = [
            ([0.3, -0.4, 0.0], [0.3, -0.4, 0.0]),
            ([0.7, -0.4, 0.0], [0.7, -0.4, 0.0]),
            ([0.7, 0.4, 0.0], [0.7, 0.4, 0.0]),
        ];
        test_config_text([29999, 30004, 30002], &pts, srem_robot::HOME_JOINTS)
    }

    #[test]
    fn a_sample_config_parses() {
        let c = ArmConfig::parse(&sample()).expect("parses");
        assert_eq!(c.robot.rtde_port, 30004);
        assert_eq!(c.vacuum.sensor_pin, Some(1));
    }

    #[test]
    fn limits_above_the_hard_caps_are_refused_naming_the_field() {
        let text = sample().replace("travel_speed_m_s = 0.25", "travel_speed_m_s = 0.3");
        let err = format!("{:#}", ArmConfig::parse(&text).expect_err("refused"));
        assert!(err.contains("limits.travel_speed_m_s"), "{err}");
        let text = sample().replace("accel_m_s2 = 1.2", "accel_m_s2 = 1.5");
        assert!(format!("{:#}", ArmConfig::parse(&text).expect_err("refused")).contains("limits.accel_m_s2"));
    }

    #[test]
    fn unknown_fields_and_other_models_are_refused() {
        let text = sample().replace("[tool]\n", "[tool]\nspeed_override = 2.0\n");
        assert!(ArmConfig::parse(&text).is_err());
        let text = sample().replace("\"ur5e\"", "\"ur10e\"");
        assert!(format!("{:#}", ArmConfig::parse(&text).expect_err("refused")).contains("robot.model"));
    }

    #[test]
    fn a_new_calibration_replaces_only_its_table() {
        let text = format!("{}[later]\nkey = 1\n", sample());
        let pairs = [
            ([0.3, -0.4, 0.0], [0.31, -0.4, 0.0]),
            ([0.7, -0.4, 0.0], [0.71, -0.4, 0.0]),
            ([0.7, 0.4, 0.0], [0.71, 0.4, 0.0]),
        ];
        let new = with_calibration(&text, &pairs).expect("replaced");
        assert!(new.ends_with("[later]\nkey = 1\n"), "{new}");
        assert_eq!(new.matches("table_m").count(), 3);
        let c = ArmConfig::parse(&with_calibration(&sample(), &pairs).expect("replaced")).expect("still parses");
        assert_eq!(c.calibration.points[0].base_m, [0.31, -0.4, 0.0]);
        assert_eq!(c.robot.rtde_port, 30004, "the rest is kept");
        assert!(with_calibration("[robot]\nhost = \"x\"\n", &pairs).is_err());
    }

    #[test]
    fn fewer_than_three_calibration_points_are_refused() {
        let pts = [
            ([0.3, -0.4, 0.0], [0.3, -0.4, 0.0]),
            ([0.7, -0.4, 0.0], [0.7, -0.4, 0.0]),
        ];
        let text = test_config_text([1, 2, 3], &pts, srem_robot::HOME_JOINTS);
        assert!(format!("{:#}", ArmConfig::parse(&text).expect_err("refused")).contains("at least 3"));
    }
}
