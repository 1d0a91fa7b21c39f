//! The vendors' messages: UR's `SetIO` and mode topics, the Franka Hand's actions and robot state,
//! the xArm's vacuum gripper service, and control_msgs' `GripperCommand` action.

use anyhow::ensure;
use serde::{Deserialize, Serialize};

/// `ur_msgs/srv/SetIO` request.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct SetIoRequest {
    /// The function (`FUN_SET_DIGITAL_OUT`).
    pub fun: i8,
    /// The pin: 0–7 standard, 8–15 configurable, 16–17 tool outputs.
    pub pin: i8,
    /// `STATE_ON` or `STATE_OFF` for a digital output.
    pub state: f64,
}

impl SetIoRequest {
    /// `FUN_SET_DIGITAL_OUT`.
    pub const FUN_SET_DIGITAL_OUT: i8 = 1;
    /// `STATE_ON`.
    pub const STATE_ON: f64 = 1.0;
    /// `STATE_OFF`.
    pub const STATE_OFF: f64 = 0.0;

    /// Switch digital output `pin` on or off; refuses a pin outside 0–17.
    pub fn digital_out(pin: u8, on: bool) -> anyhow::Result<SetIoRequest> {
        ensure!(pin <= 17, "UR digital output pin {pin} is not 0–17");
        Ok(SetIoRequest {
            fun: Self::FUN_SET_DIGITAL_OUT,
            pin: pin as i8,
            state: if on { Self::STATE_ON } else { Self::STATE_OFF },
        })
    }
}

/// `ur_msgs/srv/SetIO` response.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SetIoResponse {
    /// Whether the driver set it.
    #[serde(default)]
    pub success: bool,
}

/// `franka_msgs/msg/GraspEpsilon`, metres.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct GraspEpsilon {
    /// How much narrower than `width` the object may be.
    pub inner: f64,
    /// How much wider.
    pub outer: f64,
}

/// `franka_msgs/action/Grasp` goal.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct FrankaGraspGoal {
    /// Expected object width, metres.
    pub width: f64,
    /// Tolerance on the width.
    pub epsilon: GraspEpsilon,
    /// Closing speed, m/s.
    pub speed: f64,
    /// Grasp force, N.
    pub force: f64,
}

/// `franka_msgs/action/Move` goal.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct FrankaMoveGoal {
    /// Finger opening, metres.
    pub width: f64,
    /// Speed, m/s.
    pub speed: f64,
}

/// `franka_msgs/action/Grasp` and `Move` result.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct FrankaGripperResult {
    /// Whether it worked (a grasp: whether an object of the width is held).
    #[serde(default)]
    pub success: bool,
    /// Why not.
    #[serde(default)]
    pub error: String,
}

/// `xarm_msgs/srv/VacuumGripperCtrl` request. Only `on` is in every version; the others are left out
/// unless set (newer versions also have `sync` and `hardware_version`, which are never sent).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct VacuumGripperCtrlRequest {
    /// Suction on.
    pub on: bool,
    /// Wait for the vacuum (default false).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wait: Option<bool>,
    /// How long to wait, seconds (default 3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timeout: Option<f64>,
    /// Delay before switching, seconds (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay_sec: Option<f64>,
}

impl VacuumGripperCtrlRequest {
    /// Suction on or off with the driver's defaults.
    pub fn switch(on: bool) -> VacuumGripperCtrlRequest {
        VacuumGripperCtrlRequest {
            on,
            ..Default::default()
        }
    }
}

/// `xarm_msgs/srv/VacuumGripperCtrl` response.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct VacuumGripperCtrlResponse {
    /// 0 on success, else the SDK's error code.
    #[serde(default)]
    pub ret: i16,
    /// The driver's words.
    #[serde(default)]
    pub message: String,
}

/// `control_msgs/msg/GripperCommand`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct GripperCommand {
    /// Gap (or joint position) to reach, metres.
    pub position: f64,
    /// Effort limit, N (0: none).
    pub max_effort: f64,
}

/// `control_msgs/action/GripperCommand` goal.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct GripperCommandGoal {
    /// The command.
    pub command: GripperCommand,
}

/// `control_msgs/action/GripperCommand` result.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct GripperCommandResult {
    /// Gap reached, metres.
    #[serde(default)]
    pub position: f64,
    /// Effort, N.
    #[serde(default)]
    pub effort: f64,
    /// At max effort and not moving (holding something).
    #[serde(default)]
    pub stalled: bool,
    /// The setpoint was reached.
    #[serde(default)]
    pub reached_goal: bool,
}

/// `ur_dashboard_msgs/msg/SafetyMode` (`uint8 mode`: 1 NORMAL, 2 REDUCED, 3 PROTECTIVE_STOP, …).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct UrSafetyMode {
    /// The mode.
    pub mode: u8,
}

/// `ur_dashboard_msgs/msg/RobotMode` (`int8 mode`: 7 RUNNING, …).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct UrRobotMode {
    /// The mode.
    pub mode: i8,
}

/// `franka_msgs/msg/FrankaRobotState`, only `robot_mode` (`uint8`: 0 OTHER, 1 IDLE, 2 MOVE,
/// 3 GUIDING, 4 REFLEX, 5 USER_STOPPED, 6 AUTOMATIC_ERROR_RECOVERY).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct FrankaRobotState {
    /// The mode.
    pub robot_mode: u8,
}
