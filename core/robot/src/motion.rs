//! Motion plans as plain data: a start, then steps (joint moves, straight moves, suction switches),
//! each labelled with the action and phase it belongs to, and the outcome planned for each action.
//!
//! A `MotionPlan` is only a proposal: nothing executes it until [`crate::validate`] turns it into a
//! [`crate::ValidatedPlan`]. Each step starts where the previous one ended, so a plan cannot jump.

use serde::Serialize;

use crate::kinematics::Joints;

/// A proposed motion: where the arm starts, the steps in order, and the planned actions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MotionPlan {
    /// The joints the plan starts from (the arm's current joints).
    pub start_joints: Joints,
    /// The steps, each starting where the previous ended.
    pub steps: Vec<Step>,
    /// One entry per requested pick-and-place, in request order.
    pub actions: Vec<ActionPlan>,
}

/// One step of a plan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Step {
    /// The request this step serves (`None`: the final return home).
    pub action_idx: Option<usize>,
    /// What the step is for.
    pub phase: Phase,
    /// The motion or switch.
    pub kind: StepKind,
}

/// The motion of a step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum StepKind {
    /// A joint move: every joint reaches `to` at the same moment, along a synchronised trapezoid
    /// whose leading joint (the one that moves farthest) keeps to the speed and acceleration.
    Joint {
        /// Target joints, radians.
        to: Joints,
        /// Cruise speed of the leading joint, rad/s.
        speed_rad_s: f64,
        /// Acceleration of the leading joint, rad/s².
        accel_rad_s2: f64,
    },
    /// A straight move of the tool tip to `to_tip_m`, keeping the tool's orientation at the start,
    /// along a Cartesian trapezoid, followed through inverse kinematics on one branch.
    Straight {
        /// Target tip position, world metres.
        to_tip_m: [f64; 3],
        /// Cruise speed of the tip, m/s.
        speed_m_s: f64,
        /// Acceleration of the tip, m/s².
        accel_m_s2: f64,
        /// A guarded move: the executor stops it when the tool (or what it holds) touches something
        /// and continues from where the arm stopped (`ValidatedPlan::resume_from`). Its target is
        /// the lowest point the move may reach.
        stops_on_contact: bool,
    },
    /// Suction switched on (`true`) or off; no motion.
    Suction {
        /// On or off.
        on: bool,
    },
}

/// What a step is for, in the order an action runs them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Joint move to the transit pose above the pick.
    AbovePick,
    /// Straight descent at movel speed to just above the expected contact.
    ApproachPick,
    /// Guarded descent until the cup touches the object.
    DescendPick,
    /// Suction on.
    Grip,
    /// Straight lift to the transit height.
    Lift,
    /// Joint move to the transit pose above the place.
    AbovePlace,
    /// Straight descent at movel speed to just above the expected put-down.
    ApproachPlace,
    /// Guarded descent until the held object touches its support.
    DescendPlace,
    /// Suction off.
    Release,
    /// Straight retreat to the transit height.
    Retreat,
    /// Joint move back to the home joints after the last action.
    Home,
}

/// The planned outcome of one requested pick-and-place.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ActionPlan {
    /// The object picked.
    pub object_id: String,
    /// Whether it has motion in the plan.
    pub outcome: ActionOutcome,
}

/// Whether an action got motion.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum ActionOutcome {
    /// Its steps are in the plan; `transit_z_m` is the tip height of the transit above the pick and
    /// above the place.
    Planned {
        /// Tip height above the pick and above the place, world metres.
        transit_z_m: [f64; 2],
    },
    /// No motion: the pick or the place cannot be reached (or followed) within the limits.
    Unreachable {
        /// Why, in words.
        reason: String,
    },
}
