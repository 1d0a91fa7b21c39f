//! MoveIt's messages: the error codes with their names, `/compute_ik`, `/compute_fk` and
//! `/compute_cartesian_path`'s requests and responses, and the `ExecuteTrajectory` action's goal,
//! result and feedback (only the fields Humble and Jazzy share).

use serde::{Deserialize, Serialize};

use super::{Duration, Header, Pose, PoseStamped, RobotState, RobotTrajectory};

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
