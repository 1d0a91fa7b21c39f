//! The ROS 2 messages the rosbridge backend sends and reads, as hand-written serde types with only
//! the fields Humble and Jazzy share, and the type strings and MoveIt names they travel under.
//!
//! rosbridge refuses a request naming a field its distro's message lacks (`NonexistentFieldException`
//! in `rosbridge_library/internal/message_conversion.py`), and fills every field a request leaves
//! out with the message's default: it converts into a freshly made instance and sets only the
//! fields present. So a request here never carries a field one distro lacks; where a field exists
//! only in some versions it is an `Option` left out when `None`. One special case, from the same
//! file: a `std_msgs/Header` that is present gets the bridge's current time as its stamp unless the
//! stamp is given; a header left out entirely stays at its default (stamp zero).
//!
//! Reading is lenient the other way: the bridge sends every field of a message (`extract_values`),
//! and the fields not modelled here (`multi_dof_joint_state`, `attached_collision_objects`, …) are
//! ignored; a request type read back (as the fake bridge does) takes the default for a field left
//! out, as rosbridge would. Integer fields are integer types, so they serialise as JSON integers: rosbridge
//! refuses a float for an integer field (it casts the other way only).
//!
//! Message definitions checked against moveit/moveit_msgs (`humble` and `ros2`/master branches),
//! ros-industrial/ur_msgs `srv/SetIO.srv`, Universal_Robots_ROS2_Driver `ur_dashboard_msgs`,
//! franka_ros2 `franka_msgs`, xarm_ros2 `xarm_msgs/srv/VacuumGripperCtrl.srv` and ros-controls
//! control_msgs `action/GripperCommand.action`.

use nalgebra::{Isometry3, Quaternion as NaQuaternion, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

use crate::error::{ArmError, Result};

/// ROS 2 type strings (the `type` of a subscription, the `action_type` of a goal).
pub mod types {
    /// `moveit_msgs/srv/GetPositionIK`.
    pub const GET_POSITION_IK: &str = "moveit_msgs/srv/GetPositionIK";
    /// `moveit_msgs/srv/GetPositionFK`.
    pub const GET_POSITION_FK: &str = "moveit_msgs/srv/GetPositionFK";
    /// `moveit_msgs/srv/GetCartesianPath`.
    pub const GET_CARTESIAN_PATH: &str = "moveit_msgs/srv/GetCartesianPath";
    /// `moveit_msgs/srv/ApplyPlanningScene`.
    pub const APPLY_PLANNING_SCENE: &str = "moveit_msgs/srv/ApplyPlanningScene";
    /// `moveit_msgs/action/ExecuteTrajectory`.
    pub const EXECUTE_TRAJECTORY: &str = "moveit_msgs/action/ExecuteTrajectory";
    /// `sensor_msgs/msg/JointState`.
    pub const JOINT_STATE: &str = "sensor_msgs/msg/JointState";
    /// `ur_msgs/srv/SetIO`.
    pub const UR_SET_IO: &str = "ur_msgs/srv/SetIO";
    /// `ur_dashboard_msgs/msg/SafetyMode`.
    pub const UR_SAFETY_MODE: &str = "ur_dashboard_msgs/msg/SafetyMode";
    /// `ur_dashboard_msgs/msg/RobotMode`.
    pub const UR_ROBOT_MODE: &str = "ur_dashboard_msgs/msg/RobotMode";
    /// `ur_msgs/msg/IOStates`.
    pub const UR_IO_STATES: &str = "ur_msgs/msg/IOStates";
    /// `franka_msgs/action/Grasp`.
    pub const FRANKA_GRASP: &str = "franka_msgs/action/Grasp";
    /// `franka_msgs/action/Move`.
    pub const FRANKA_MOVE: &str = "franka_msgs/action/Move";
    /// `franka_msgs/msg/FrankaRobotState`.
    pub const FRANKA_ROBOT_STATE: &str = "franka_msgs/msg/FrankaRobotState";
    /// `xarm_msgs/srv/VacuumGripperCtrl`.
    pub const XARM_VACUUM_GRIPPER: &str = "xarm_msgs/srv/VacuumGripperCtrl";
    /// `xarm_msgs/msg/RobotMsg`.
    pub const XARM_ROBOT_MSG: &str = "xarm_msgs/msg/RobotMsg";
    /// `control_msgs/action/GripperCommand`.
    pub const GRIPPER_COMMAND: &str = "control_msgs/action/GripperCommand";
}

/// move_group's service and action names (`capability_names.hpp`) and the joint state topic.
pub mod names {
    /// `moveit_msgs/srv/GetPositionIK`.
    pub const COMPUTE_IK: &str = "/compute_ik";
    /// `moveit_msgs/srv/GetPositionFK`.
    pub const COMPUTE_FK: &str = "/compute_fk";
    /// `moveit_msgs/srv/GetCartesianPath`.
    pub const COMPUTE_CARTESIAN_PATH: &str = "/compute_cartesian_path";
    /// `moveit_msgs/srv/ApplyPlanningScene`.
    pub const APPLY_PLANNING_SCENE: &str = "/apply_planning_scene";
    /// `moveit_msgs/action/ExecuteTrajectory`.
    pub const EXECUTE_TRAJECTORY: &str = "/execute_trajectory";
    /// `sensor_msgs/msg/JointState`.
    pub const JOINT_STATES: &str = "/joint_states";
}

/// `builtin_interfaces/Time`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds, 0 ≤ nanosec < 10⁹.
    pub nanosec: u32,
}

/// `builtin_interfaces/Duration` (non-negative here).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Duration {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds, 0 ≤ nanosec < 10⁹.
    pub nanosec: u32,
}

impl Duration {
    /// The duration of `seconds` (rounded to the nanosecond); refuses a negative, non-finite or
    /// out-of-range number rather than clipping it.
    pub fn from_secs_f64(seconds: f64) -> Result<Duration> {
        if !(seconds.is_finite() && (0.0..f64::from(i32::MAX)).contains(&seconds)) {
            return Err(ArmError::message(format!("a duration of {seconds} s cannot be sent")));
        }
        let mut sec = seconds.trunc();
        let mut nanosec = ((seconds - sec) * 1e9).round();
        if nanosec >= 1e9 {
            sec += 1.0;
            nanosec -= 1e9;
        }
        // Both are in range by the check above.
        Ok(Duration {
            sec: sec as i32,
            nanosec: nanosec as u32,
        })
    }

    /// The duration in seconds.
    pub fn secs_f64(&self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }
}

/// `std_msgs/Header` as sent: the stamp is left out (the bridge stamps a present header with its
/// current time); a read header carries the sender's stamp.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Header {
    /// When (read; left out when sending).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stamp: Option<Time>,
    /// The frame the data are in.
    #[serde(default)]
    pub frame_id: String,
}

impl Header {
    /// A header in `frame_id`, without a stamp.
    pub fn frame(frame_id: &str) -> Header {
        Header {
            stamp: None,
            frame_id: frame_id.to_string(),
        }
    }
}

/// `geometry_msgs/Point`, metres.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Point {
    /// x, metres.
    pub x: f64,
    /// y, metres.
    pub y: f64,
    /// z, metres.
    pub z: f64,
}

/// `geometry_msgs/Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// i part.
    pub x: f64,
    /// j part.
    pub y: f64,
    /// k part.
    pub z: f64,
    /// Real part.
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

/// `geometry_msgs/Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    /// Position, metres.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

impl Pose {
    /// The pose of a frame.
    pub fn from_isometry(pose: &Isometry3<f64>) -> Pose {
        let t = pose.translation.vector;
        let q = pose.rotation.quaternion();
        Pose {
            position: Point { x: t.x, y: t.y, z: t.z },
            orientation: Quaternion {
                x: q.i,
                y: q.j,
                z: q.k,
                w: q.w,
            },
        }
    }

    /// The frame of a pose; refuses non-finite numbers and a quaternion far from unit length.
    pub fn to_isometry(&self) -> Result<Isometry3<f64>> {
        let p = self.position;
        let o = self.orientation;
        let all = [p.x, p.y, p.z, o.x, o.y, o.z, o.w];
        if !all.iter().all(|v| v.is_finite()) {
            return Err(ArmError::message("a pose with a non-finite number"));
        }
        let q = NaQuaternion::new(o.w, o.x, o.y, o.z);
        let norm = q.norm();
        if !(0.9..=1.1).contains(&norm) {
            return Err(ArmError::message(format!(
                "a pose whose quaternion has length {norm:.3}, not 1"
            )));
        }
        Ok(Isometry3::from_parts(
            Translation3::new(p.x, p.y, p.z),
            UnitQuaternion::from_quaternion(q),
        ))
    }
}

/// `geometry_msgs/PoseStamped`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Frame (and stamp when read).
    pub header: Header,
    /// The pose in that frame.
    pub pose: Pose,
}

/// `sensor_msgs/JointState`: radians, rad/s, N·m (the fields a request leaves empty are left out).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointState {
    /// Header (read; left out when sending, so it stays at its default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub header: Option<Header>,
    /// Joint names.
    #[serde(default)]
    pub name: Vec<String>,
    /// Positions, radians (or metres for prismatic joints), in `name` order.
    #[serde(default)]
    pub position: Vec<f64>,
    /// Velocities, if known.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub velocity: Vec<f64>,
    /// Efforts, if known.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub effort: Vec<f64>,
}

impl JointState {
    /// Positions only.
    pub fn positions(names: &[String], position_rad: &[f64]) -> JointState {
        JointState {
            header: None,
            name: names.to_vec(),
            position: position_rad.to_vec(),
            velocity: Vec::new(),
            effort: Vec::new(),
        }
    }

    /// The positions in the order of `names`; an error names the first joint missing.
    pub fn positions_for(&self, names: &[String]) -> Result<Vec<f64>> {
        if self.name.len() != self.position.len() {
            return Err(ArmError::message(format!(
                "a joint state with {} names and {} positions",
                self.name.len(),
                self.position.len()
            )));
        }
        names
            .iter()
            .map(|n| match self.name.iter().position(|m| m == n) {
                Some(i) => Ok(self.position[i]),
                None => Err(ArmError::message(format!("the joint state has no joint {n:?}"))),
            })
            .collect()
    }
}

/// `moveit_msgs/RobotState` (joints only).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RobotState {
    /// Joint positions.
    #[serde(default)]
    pub joint_state: JointState,
    /// Whether this state is a change to the current one (joints not named stay where they are).
    #[serde(default)]
    pub is_diff: bool,
}

/// `trajectory_msgs/JointTrajectoryPoint`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointTrajectoryPoint {
    /// Positions, radians, in `joint_names` order.
    #[serde(default)]
    pub positions: Vec<f64>,
    /// Velocities, rad/s (empty: unspecified).
    #[serde(default)]
    pub velocities: Vec<f64>,
    /// Accelerations, rad/s² (empty: unspecified).
    #[serde(default)]
    pub accelerations: Vec<f64>,
    /// Time since the trajectory's start.
    #[serde(default)]
    pub time_from_start: Duration,
}

/// `trajectory_msgs/JointTrajectory`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointTrajectory {
    /// Header as MoveIt returned it; left out when `None` (stamp zero: "start now").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub header: Option<Header>,
    /// Joint names.
    #[serde(default)]
    pub joint_names: Vec<String>,
    /// The points.
    #[serde(default)]
    pub points: Vec<JointTrajectoryPoint>,
}

/// `moveit_msgs/RobotTrajectory` (joints only).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RobotTrajectory {
    /// The joint trajectory.
    #[serde(default)]
    pub joint_trajectory: JointTrajectory,
}

/// `moveit_msgs/MoveItErrorCodes`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct MoveItErrorCodes {
    /// The code; see the constants.
    pub val: i32,
}

impl MoveItErrorCodes {
    /// Success.
    pub const SUCCESS: i32 = 1;
    /// Planning failed.
    pub const PLANNING_FAILED: i32 = -1;
    /// The motion plan was invalid.
    pub const INVALID_MOTION_PLAN: i32 = -2;
    /// The controller failed during execution.
    pub const CONTROL_FAILED: i32 = -4;
    /// Timed out.
    pub const TIMED_OUT: i32 = -6;
    /// Preempted (cancelled, or replaced by another goal).
    pub const PREEMPTED: i32 = -7;
    /// The start state is in collision.
    pub const START_STATE_IN_COLLISION: i32 = -10;
    /// The goal is in collision.
    pub const GOAL_IN_COLLISION: i32 = -12;
    /// No such planning group.
    pub const INVALID_GROUP_NAME: i32 = -15;
    /// The robot state is invalid (unknown joints).
    pub const INVALID_ROBOT_STATE: i32 = -17;
    /// No such link.
    pub const INVALID_LINK_NAME: i32 = -18;
    /// A frame could not be transformed.
    pub const FRAME_TRANSFORM_FAILURE: i32 = -21;
    /// No inverse kinematics solution.
    pub const NO_IK_SOLUTION: i32 = -31;

    /// Whether the code is SUCCESS.
    pub fn is_success(&self) -> bool {
        self.val == Self::SUCCESS
    }

    /// The code's name and a plain explanation, e.g. "NO_IK_SOLUTION (−31): the pose is out of reach".
    pub fn describe(&self) -> String {
        let (name, what) = match self.val {
            1 => ("SUCCESS", "done"),
            -1 => ("PLANNING_FAILED", "MoveIt found no plan"),
            -2 => ("INVALID_MOTION_PLAN", "the trajectory is invalid"),
            -4 => (
                "CONTROL_FAILED",
                "the controller failed or the robot stopped during the move",
            ),
            -6 => ("TIMED_OUT", "the move took too long"),
            -7 => ("PREEMPTED", "the move was cancelled or replaced"),
            -10 => ("START_STATE_IN_COLLISION", "the start state is in collision"),
            -12 => ("GOAL_IN_COLLISION", "the goal is in collision"),
            -15 => ("INVALID_GROUP_NAME", "MoveIt has no such planning group"),
            -17 => (
                "INVALID_ROBOT_STATE",
                "the robot state names joints MoveIt does not know",
            ),
            -18 => ("INVALID_LINK_NAME", "MoveIt has no such link"),
            -21 => ("FRAME_TRANSFORM_FAILURE", "a frame could not be transformed"),
            -31 => ("NO_IK_SOLUTION", "the pose is out of reach"),
            _ => ("error", "see MoveItErrorCodes.msg"),
        };
        format!("{name} ({}): {what}", self.val)
    }
}

/// `moveit_msgs/PositionIKRequest` (the fields every distro has, minus the unused constraints and
/// multi-link forms).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct PositionIKRequest {
    /// Planning group.
    pub group_name: String,
    /// The seed (start) state.
    pub robot_state: RobotState,
    /// Refuse solutions in collision.
    pub avoid_collisions: bool,
    /// The link the pose is for.
    pub ik_link_name: String,
    /// The pose wanted.
    pub pose_stamped: PoseStamped,
    /// How long the solver may try.
    pub timeout: Duration,
}

/// `moveit_msgs/srv/GetPositionIK` request.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct GetPositionIKRequest {
    /// The request.
    pub ik_request: PositionIKRequest,
}

/// `moveit_msgs/srv/GetPositionIK` response.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct GetPositionIKResponse {
    /// The solution (when `error_code` is SUCCESS).
    #[serde(default)]
    pub solution: RobotState,
    /// The outcome.
    #[serde(default)]
    pub error_code: MoveItErrorCodes,
}

/// `moveit_msgs/srv/GetPositionFK` request.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct GetPositionFKRequest {
    /// The frame to answer in.
    pub header: Header,
    /// The links wanted.
    pub fk_link_names: Vec<String>,
    /// The joints.
    pub robot_state: RobotState,
}

/// `moveit_msgs/srv/GetPositionFK` response.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct GetPositionFKResponse {
    /// One pose per link.
    #[serde(default)]
    pub pose_stamped: Vec<PoseStamped>,
    /// The links, in the order of the poses.
    #[serde(default)]
    pub fk_link_names: Vec<String>,
    /// The outcome.
    #[serde(default)]
    pub error_code: MoveItErrorCodes,
}

/// `moveit_msgs/srv/GetCartesianPath` request: only the fields Humble and Jazzy share (no speed
/// limits, no velocity scaling; the client re-times the answer itself).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct GetCartesianPathRequest {
    /// The waypoints' frame.
    pub header: Header,
    /// Where the path starts.
    pub start_state: RobotState,
    /// Planning group.
    pub group_name: String,
    /// The link that moves along the waypoints.
    pub link_name: String,
    /// Waypoints after the start, in `header.frame_id`.
    pub waypoints: Vec<Pose>,
    /// Largest Cartesian step between points, metres.
    pub max_step: f64,
    /// Joint-jump detection (> 0; 0 disables it).
    pub jump_threshold: f64,
    /// Refuse a path in collision.
    pub avoid_collisions: bool,
}

/// `moveit_msgs/srv/GetCartesianPath` response.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct GetCartesianPathResponse {
    /// The start state used.
    #[serde(default)]
    pub start_state: RobotState,
    /// The path, timed by MoveIt.
    #[serde(default)]
    pub solution: RobotTrajectory,
    /// How much of the path was planned, 0–1.
    #[serde(default)]
    pub fraction: f64,
    /// The outcome.
    #[serde(default)]
    pub error_code: MoveItErrorCodes,
}

/// `moveit_msgs/action/ExecuteTrajectory` goal.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct ExecuteTrajectoryGoal {
    /// What to run.
    pub trajectory: RobotTrajectory,
}

/// `moveit_msgs/action/ExecuteTrajectory` result.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ExecuteTrajectoryResult {
    /// The outcome.
    #[serde(default)]
    pub error_code: MoveItErrorCodes,
}

/// `moveit_msgs/action/ExecuteTrajectory` feedback.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ExecuteTrajectoryFeedback {
    /// MoveIt's state word (e.g. "MONITOR").
    #[serde(default)]
    pub state: String,
}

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
    pub fn digital_out(pin: u8, on: bool) -> Result<SetIoRequest> {
        if pin > 17 {
            return Err(ArmError::message(format!("UR digital output pin {pin} is not 0–17")));
        }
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

#[cfg(test)]
mod tests;
