//! What an execution reports: per action its outcome and errors, the final state of every object,
//! and the frames a UI streams. Plain serde data in the shape of docs/formats.md's `execution` contract.

use serde::{Deserialize, Serialize};
use srem_plan::Scene;

use crate::world::{ObjectState, Settle};

/// How one pick-and-place ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Released at its target and, once at rest, within 1 cm and 15° of it, tilted at most 15°.
    Placed,
    /// The cup did not hold the object (no contact, no seal, or another object).
    PickFailed,
    /// Held, then lost: it left the cup in transit, or slid, tipped or fell after release.
    Dropped,
    /// The robot model found no motion for it (or could not continue from where the arm was).
    Unreachable,
    /// The action ran past its step budget.
    Timeout,
}

/// Where an action should put its object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Target {
    /// Centre, world metres.
    pub position: [f64; 3],
    /// Turn about z, radians.
    pub yaw: f64,
}

/// An object that moved although the action did not pick it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Disturbed {
    /// Its id.
    pub id: String,
    /// How far its centre moved during the action, metres.
    pub moved_m: f64,
}

/// A contact of the arm (a link, or the cup with something it is not there to touch).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmCollision {
    /// The link: `base`, `shoulder`, …, `tool`, or `cup`.
    pub link: String,
    /// The object's id, or `table`.
    pub id: String,
    /// When it first touched during the action, simulated seconds since the start.
    pub sim_s: f64,
}

/// The report of one pick-and-place.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActionReport {
    /// Position in the plan's action list.
    pub index: usize,
    /// Closed-loop round (1 for an open-loop run).
    pub round: u32,
    /// The object picked.
    pub pick: String,
    /// How it ended.
    pub outcome: Outcome,
    /// Why, when it did not end `placed` (e.g. `no_contact`, `no_seal`, `lost_in_transit`,
    /// `out_of_tolerance`, or the robot model's reason for `unreachable`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Where the object should have gone.
    pub target: Target,
    /// Distance in the table plane from the target to where the object came to rest, metres.
    pub error_xy_m: f64,
    /// Yaw difference modulo the object's symmetry, degrees (0 for round objects).
    pub error_yaw_deg: f64,
    /// The object's tilt at rest, degrees.
    pub tilt_deg: f64,
    /// Other objects that moved more than 5 mm.
    pub disturbed: Vec<Disturbed>,
    /// Contacts of the arm with objects or the table.
    pub collisions: Vec<ArmCollision>,
    /// Simulated time of the action, seconds (its settling included).
    pub sim_s: f64,
    /// Physics steps of the action.
    pub n_steps: u64,
}

/// Everything an execution produced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Execution {
    /// How the scene settled before the first action.
    pub settle: Settle,
    /// One report per action of the plan, in order.
    pub actions: Vec<ActionReport>,
    /// Every object as the physics left it.
    #[serde(rename = "final")]
    pub final_objects: Vec<ObjectState>,
    /// A version-1 scene of what is still on the table.
    pub scene: Scene,
    /// Hash of the final body states (16 hex digits).
    pub state_hash: String,
    /// Simulated time of the whole run, seconds.
    pub sim_s: f64,
    /// Physics steps of the whole run.
    pub n_steps: u64,
}

/// One object's pose in a frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameObject {
    /// Its id.
    pub id: String,
    /// Centre, world metres.
    pub position: [f64; 3],
    /// Orientation as a unit quaternion `[x, y, z, w]`.
    pub rotation_xyzw: [f64; 4],
}

/// A snapshot for a UI, sent every N steps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Simulated seconds since the start.
    pub sim_s: f64,
    /// The arm's joints, radians.
    pub joints: [f64; 6],
    /// Whether suction holds an object.
    pub suction_on: bool,
    /// The id of the held object.
    pub held: Option<String>,
    /// Every object, in scene order.
    pub objects: Vec<FrameObject>,
}
