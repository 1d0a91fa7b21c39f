//! Robot presets for the ROS 2 backend (data only): MoveIt's planning group, tip link and planning
//! frame, the joints, the gripper's service or action, and the status topics that must read "may
//! move" — the upstream defaults of each vendor's MoveIt config and driver.
//!
//! Where each name comes from:
//! - UR (verified): `ur_manipulator` = chain `base_link` → `tool0` and the six joint names in
//!   Universal_Robots_ROS2_Driver `ur_moveit_config/srdf/ur_macro.srdf.xacro`;
//!   `/io_and_status_controller/set_io` (`ur_msgs/srv/SetIO`, fun 1 = FUN_SET_DIGITAL_OUT) and the
//!   topics `~/safety_mode` (`ur_dashboard_msgs/msg/SafetyMode`, `uint8 mode`, 1 NORMAL) and
//!   `~/robot_mode` (`RobotMode`, `int8 mode`, 7 RUNNING) of the io_and_status_controller in the
//!   driver's `ROS_INTERFACE.rst` and `ur_dashboard_msgs`.
//! - FR3: `franka_msgs/msg/FrankaRobotState.robot_mode` (verified in franka_ros2: 0 OTHER, 1 IDLE,
//!   2 MOVE, 3 GUIDING, 4 REFLEX, 5 USER_STOPPED, 6 AUTOMATIC_ERROR_RECOVERY; IDLE and MOVE are the
//!   modes a move may start in — under ros2_control a running controller reads MOVE), the
//!   Grasp/Move action definitions and the `fr3_hand_tcp` link (verified in the FR3 URDF); the
//!   group `fr3_arm`, the frame `fr3_link0`, the joints `fr3_joint1..7`, the action names
//!   `/franka_gripper/grasp`, `/franka_gripper/move` and the topic
//!   `/franka_robot_state_broadcaster/robot_state` are from public configs and the franka_ros2 docs,
//!   not read in an SRDF here (unverified).
//! - xArm 6: the group `xarm6` and the joints `joint1..6` (verified in xarm_ros2
//!   `xarm_moveit_config/srdf/_xarm6_macro.srdf.xacro`, whose chain ends at `joint_eef`; with a
//!   vacuum gripper it ends at `link_tcp` instead), `link_base` (same file), the service
//!   `/xarm/set_vacuum_gripper` (`xarm_msgs/srv/VacuumGripperCtrl`, xarm_ros2's README, `hw_ns`
//!   "xarm"); `link_eef` as the tip and the status topic `/xarm/robot_states`
//!   (`xarm_msgs/msg/RobotMsg`, `err` 0 = no error; only published with a `report_type`) are
//!   unverified.
//! - Generic: a placeholder (`manipulator`, `tool0`, `base_link`, `joint_1..6`, a
//!   `control_msgs/action/GripperCommand` server at `/gripper_controller/gripper_cmd`); the config
//!   must name the real ones.

use std::fmt;
use std::str::FromStr;

use crate::error::ArmError;
use serde::{Deserialize, Serialize};

use super::msgs::types;

/// Which robot stack the user runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AdapterKind {
    /// Universal Robots: ur_robot_driver + ur_moveit_config.
    Ur,
    /// Franka FR3: franka_ros2 + franka_fr3_moveit_config.
    Fr3,
    /// UFACTORY xArm 6: xarm_ros2 + xarm_moveit_config.
    Xarm,
    /// Any MoveIt arm with a GripperCommand action server.
    Generic,
}

impl AdapterKind {
    /// Every kind.
    pub const ALL: [AdapterKind; 4] = [
        AdapterKind::Ur,
        AdapterKind::Fr3,
        AdapterKind::Xarm,
        AdapterKind::Generic,
    ];

    /// The config word: `ur`, `fr3`, `xarm`, `generic`.
    pub fn name(self) -> &'static str {
        match self {
            AdapterKind::Ur => "ur",
            AdapterKind::Fr3 => "fr3",
            AdapterKind::Xarm => "xarm",
            AdapterKind::Generic => "generic",
        }
    }
}

impl fmt::Display for AdapterKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for AdapterKind {
    type Err = ArmError;

    fn from_str(s: &str) -> Result<AdapterKind, ArmError> {
        match AdapterKind::ALL.into_iter().find(|k| k.name() == s) {
            Some(k) => Ok(k),
            None => Err(ArmError::UnknownAdapter { name: s.to_string() }),
        }
    }
}

/// How the gripper is driven.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Gripper {
    /// A suction valve on a UR digital output through `ur_msgs/srv/SetIO` (fun 1, state 1/0).
    UrSetIo {
        /// The service.
        service: String,
        /// The output pin (0–7 standard, 8–15 configurable, 16–17 tool).
        pin: u8,
    },
    /// The Franka Hand: `franka_msgs/action/Grasp` to close, `Move` to open.
    FrankaHand {
        /// The grasp action.
        grasp_action: String,
        /// The move action.
        move_action: String,
    },
    /// The xArm vacuum gripper through `xarm_msgs/srv/VacuumGripperCtrl`.
    XarmVacuum {
        /// The service.
        service: String,
    },
    /// A `control_msgs/action/GripperCommand` server.
    GripperCommand {
        /// The action.
        action: String,
        /// The position that means closed.
        closed_position: f64,
        /// The position that means open.
        open_position: f64,
        /// Effort limit, N.
        max_effort: f64,
    },
}

/// A topic published at a fixed rate by the same node as a change-only status topic: while it is
/// fresh, that node is alive and the status topic's last (latched) value still holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Heartbeat {
    /// The topic.
    pub topic: String,
    /// Its message type.
    pub msg_type: String,
}

/// A topic whose field must hold one of `ok_values` before and during a move, and be fresh: its
/// newest message (or, for a topic published on change only, its [`Heartbeat`]'s) at most
/// `max_age_ms` old.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StatusTopic {
    /// The topic.
    pub topic: String,
    /// Its message type.
    pub msg_type: String,
    /// The integer field read.
    pub field: String,
    /// The values that mean "may move".
    pub ok_values: Vec<i64>,
    /// What it is called in messages ("safety mode").
    pub name: String,
    /// The oldest its newest message (or its heartbeat's) may be, milliseconds.
    pub max_age_ms: u64,
    /// For a topic published on change only: the periodic topic of the same node whose age
    /// stands for it (`None`: the topic is periodic and its own age counts).
    pub heartbeat: Option<Heartbeat>,
}

impl StatusTopic {
    /// The field's value in a message of the topic, if it has one.
    pub fn read(&self, msg: &serde_json::Value) -> Option<i64> {
        msg.get(&self.field).and_then(serde_json::Value::as_i64)
    }

    /// Whether `value` means "may move".
    pub fn is_ok(&self, value: i64) -> bool {
        self.ok_values.contains(&value)
    }

    /// The name of `value` where the type's enum is known, e.g. "PROTECTIVE_STOP".
    pub fn value_name(&self, value: i64) -> Option<&'static str> {
        value_name(&self.msg_type, &self.field, value)
    }

    /// The value with its name where the type's enum is known, e.g. "3 (PROTECTIVE_STOP)".
    pub fn describe(&self, value: i64) -> String {
        match self.value_name(value) {
            Some(name) => format!("{value} ({name})"),
            None => value.to_string(),
        }
    }
}

fn value_name(msg_type: &str, field: &str, value: i64) -> Option<&'static str> {
    const UR_SAFETY: [&str; 13] = [
        "NORMAL",
        "REDUCED",
        "PROTECTIVE_STOP",
        "RECOVERY",
        "SAFEGUARD_STOP",
        "SYSTEM_EMERGENCY_STOP",
        "ROBOT_EMERGENCY_STOP",
        "VIOLATION",
        "FAULT",
        "VALIDATE_JOINT_ID",
        "UNDEFINED_SAFETY_MODE",
        "AUTOMATIC_MODE_SAFEGUARD_STOP",
        "SYSTEM_THREE_POSITION_ENABLING_STOP",
    ];
    const UR_ROBOT: [&str; 10] = [
        "NO_CONTROLLER",
        "DISCONNECTED",
        "CONFIRM_SAFETY",
        "BOOTING",
        "POWER_OFF",
        "POWER_ON",
        "IDLE",
        "BACKDRIVE",
        "RUNNING",
        "UPDATING_FIRMWARE",
    ];
    const FRANKA: [&str; 7] = [
        "OTHER",
        "IDLE",
        "MOVE",
        "GUIDING",
        "REFLEX",
        "USER_STOPPED",
        "AUTOMATIC_ERROR_RECOVERY",
    ];
    let index = |offset: i64| usize::try_from(value + offset).ok();
    match (msg_type, field) {
        (types::UR_SAFETY_MODE, "mode") => index(-1).and_then(|i| UR_SAFETY.get(i)).copied(),
        (types::UR_ROBOT_MODE, "mode") => index(1).and_then(|i| UR_ROBOT.get(i)).copied(),
        (types::FRANKA_ROBOT_STATE, "robot_mode") => index(0).and_then(|i| FRANKA.get(i)).copied(),
        _ => None,
    }
}

/// A robot preset: what MoveIt and the drivers call things.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Adapter {
    /// Which stack.
    pub kind: AdapterKind,
    /// MoveIt planning group.
    pub group: String,
    /// The link the waypoints are for.
    pub tip_link: String,
    /// MoveIt's planning frame (the robot's base).
    pub planning_frame: String,
    /// The group's joints, base to tip.
    pub joint_names: Vec<String>,
    /// The gripper.
    pub gripper: Gripper,
    /// Status topics that must be ok.
    pub status_topics: Vec<StatusTopic>,
    /// How far the arm reaches from its base's axis to the flange, metres (the vendor's data
    /// sheet; the envelope's default radius with `tool_length_m`).
    pub reach_m: f64,
    /// How far the tip link is beyond the flange, metres.
    pub tool_length_m: f64,
}

/// The UR e-Series arms' `io_and_status_controller` status: `robot_mode` and `safety_mode` are
/// published on change only (latched), `io_states` at every controller update.
fn ur_status(topic: &str, msg_type: &str, ok: i64, name: &str) -> StatusTopic {
    StatusTopic {
        topic: topic.into(),
        msg_type: msg_type.into(),
        field: "mode".into(),
        ok_values: vec![ok],
        name: name.into(),
        max_age_ms: UR_HEARTBEAT_MAX_AGE_MS,
        heartbeat: Some(Heartbeat {
            topic: UR_IO_STATES.into(),
            msg_type: types::UR_IO_STATES.into(),
        }),
    }
}

/// The io_and_status_controller's periodic topic (`ur_msgs/msg/IOStates`, every update cycle).
pub const UR_IO_STATES: &str = "/io_and_status_controller/io_states";
/// The oldest UR's `io_states` may be, milliseconds (it comes at the controller's rate, ≥ 100 Hz).
pub const UR_HEARTBEAT_MAX_AGE_MS: u64 = 500;
/// The oldest Franka's `robot_state` may be, milliseconds (the broadcaster publishes at the
/// controller manager's rate).
pub const FR3_STATE_MAX_AGE_MS: u64 = 500;
/// The oldest xArm's `robot_states` may be, milliseconds (xarm_ros2 publishes it at the report
/// rate, 5 Hz for `report_type` normal: 5 periods).
pub const XARM_STATE_MAX_AGE_MS: u64 = 1000;
/// The generic adapter's reach when the config names none: a mid-size arm's; set
/// `envelope.max_radius_m` to the real arm's reach plus its tool.
pub const GENERIC_REACH_M: f64 = 0.85;

fn strings(names: &[&str]) -> Vec<String> {
    names.iter().map(|s| s.to_string()).collect()
}

fn numbered(prefix: &str, n: usize) -> Vec<String> {
    (1..=n).map(|i| format!("{prefix}{i}")).collect()
}

impl Adapter {
    /// The upstream defaults of `kind` (UR's SetIO pin 0).
    pub fn preset(kind: AdapterKind) -> Adapter {
        match kind {
            AdapterKind::Ur => Adapter {
                kind,
                group: "ur_manipulator".into(),
                tip_link: "tool0".into(),
                planning_frame: "base_link".into(),
                joint_names: strings(&[
                    "shoulder_pan_joint",
                    "shoulder_lift_joint",
                    "elbow_joint",
                    "wrist_1_joint",
                    "wrist_2_joint",
                    "wrist_3_joint",
                ]),
                gripper: Gripper::UrSetIo {
                    service: "/io_and_status_controller/set_io".into(),
                    pin: 0,
                },
                status_topics: vec![
                    ur_status(
                        "/io_and_status_controller/safety_mode",
                        types::UR_SAFETY_MODE,
                        1,
                        "safety mode",
                    ),
                    ur_status(
                        "/io_and_status_controller/robot_mode",
                        types::UR_ROBOT_MODE,
                        7,
                        "robot mode",
                    ),
                ],
                // UR data sheet (UR5e): reach 850 mm; tool0 is the flange.
                reach_m: 0.85,
                tool_length_m: 0.0,
            },
            AdapterKind::Fr3 => Adapter {
                kind,
                group: "fr3_arm".into(),
                tip_link: "fr3_hand_tcp".into(),
                planning_frame: "fr3_link0".into(),
                joint_names: numbered("fr3_joint", 7),
                gripper: Gripper::FrankaHand {
                    grasp_action: "/franka_gripper/grasp".into(),
                    move_action: "/franka_gripper/move".into(),
                },
                status_topics: vec![StatusTopic {
                    topic: "/franka_robot_state_broadcaster/robot_state".into(),
                    msg_type: types::FRANKA_ROBOT_STATE.into(),
                    field: "robot_mode".into(),
                    ok_values: vec![1, 2],
                    name: "robot mode".into(),
                    max_age_ms: FR3_STATE_MAX_AGE_MS,
                    heartbeat: None,
                }],
                // Franka data sheet (FR3): reach 855 mm to the flange; fr3_hand_tcp is 0.1034 m
                // beyond it (franka_description's hand TCP).
                reach_m: 0.855,
                tool_length_m: 0.1034,
            },
            AdapterKind::Xarm => Adapter {
                kind,
                group: "xarm6".into(),
                tip_link: "link_eef".into(),
                planning_frame: "link_base".into(),
                joint_names: numbered("joint", 6),
                gripper: Gripper::XarmVacuum {
                    service: "/xarm/set_vacuum_gripper".into(),
                },
                status_topics: vec![StatusTopic {
                    topic: "/xarm/robot_states".into(),
                    msg_type: types::XARM_ROBOT_MSG.into(),
                    field: "err".into(),
                    ok_values: vec![0],
                    name: "error code".into(),
                    max_age_ms: XARM_STATE_MAX_AGE_MS,
                    heartbeat: None,
                }],
                // UFactory data sheet (xArm 6): reach 700 mm; link_eef is the flange.
                reach_m: 0.70,
                tool_length_m: 0.0,
            },
            AdapterKind::Generic => Adapter {
                kind,
                group: "manipulator".into(),
                tip_link: "tool0".into(),
                planning_frame: "base_link".into(),
                joint_names: numbered("joint_", 6),
                gripper: Gripper::GripperCommand {
                    action: "/gripper_controller/gripper_cmd".into(),
                    closed_position: 0.0,
                    open_position: 0.08,
                    max_effort: 40.0,
                },
                status_topics: Vec::new(),
                reach_m: GENERIC_REACH_M,
                tool_length_m: 0.0,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn kinds_read_and_print_their_config_words() {
        for k in AdapterKind::ALL {
            assert_eq!(k.name().parse::<AdapterKind>().unwrap(), k);
            assert_eq!(serde_json::to_value(k).unwrap(), json!(k.name()));
            assert_eq!(Adapter::preset(k).kind, k);
        }
        assert!("ur5".parse::<AdapterKind>().is_err());
    }

    #[test]
    fn presets_are_the_upstream_defaults() {
        let ur = Adapter::preset(AdapterKind::Ur);
        assert_eq!((ur.group.as_str(), ur.tip_link.as_str()), ("ur_manipulator", "tool0"));
        assert_eq!(ur.joint_names.len(), 6);
        assert_eq!(ur.joint_names[5], "wrist_3_joint");
        let fr3 = Adapter::preset(AdapterKind::Fr3);
        assert_eq!(fr3.joint_names, numbered("fr3_joint", 7));
        assert_eq!(fr3.joint_names[6], "fr3_joint7");
        assert_eq!(Adapter::preset(AdapterKind::Xarm).joint_names[0], "joint1");
        assert_eq!(Adapter::preset(AdapterKind::Generic).joint_names[5], "joint_6");
        assert_eq!(
            serde_json::to_value(&ur.gripper).unwrap(),
            json!({"type": "ur_set_io", "service": "/io_and_status_controller/set_io", "pin": 0})
        );
        let back: Adapter = serde_json::from_value(serde_json::to_value(&fr3).unwrap()).unwrap();
        assert_eq!(back, fr3);
    }

    #[test]
    fn status_values_are_judged_and_named() {
        let ur = Adapter::preset(AdapterKind::Ur);
        let safety = &ur.status_topics[0];
        assert_eq!(safety.read(&json!({"mode": 3})), Some(3));
        assert!(!safety.is_ok(3) && safety.is_ok(1));
        assert_eq!(safety.describe(3), "3 (PROTECTIVE_STOP)");
        assert_eq!(ur.status_topics[1].describe(7), "7 (RUNNING)");
        assert_eq!(ur.status_topics[1].describe(-1), "-1 (NO_CONTROLLER)");
        let fr3 = Adapter::preset(AdapterKind::Fr3);
        assert_eq!(fr3.status_topics[0].describe(4), "4 (REFLEX)");
        assert_eq!(fr3.status_topics[0].describe(40), "40");
        assert_eq!(safety.read(&json!({"other": 1})), None);
    }
}
