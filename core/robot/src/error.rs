//! The package's errors: inverse kinematics that has no answer, and motion plans the validator refuses.

use thiserror::Error;

/// Why inverse kinematics found no joints for a tip pose.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IkError {
    /// No closed-form solution: the pose is beyond the arm's reach (or inside the column around
    /// the base axis that the wrist cannot enter).
    #[error("tip pose at {tip_m:?} m is out of the arm's reach")]
    OutOfReach {
        /// The tip position asked for, world metres.
        tip_m: [f64; 3],
    },
    /// Solutions exist but none has every joint inside its limits.
    #[error("tip pose at {tip_m:?} m is reachable only outside the joint limits")]
    OutsideJointLimits {
        /// The tip position asked for, world metres.
        tip_m: [f64; 3],
    },
    /// The pose or the current joints hold a NaN or an infinity.
    #[error("tip pose or current joints are not finite")]
    NotFinite,
}

/// Why the validator refused a motion plan. `step` is the index of the offending step in the plan.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ValidationError {
    /// The plan has more steps than [`crate::MAX_PLAN_STEPS`].
    #[error("plan has {n_steps} steps, more than the cap of {cap}")]
    TooManySteps {
        /// Steps in the plan.
        n_steps: usize,
        /// The cap.
        cap: usize,
    },
    /// A number of the plan is a NaN or an infinity.
    #[error("step {step:?}: {field} is not finite")]
    NotFinite {
        /// The step (`None`: the plan's start joints).
        step: Option<usize>,
        /// The field.
        field: &'static str,
    },
    /// A commanded speed or acceleration is not positive or exceeds its cap.
    #[error("step {step}: {field} = {value} is outside (0, {cap}]")]
    BadRate {
        /// The step.
        step: usize,
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// Its cap.
        cap: f64,
    },
    /// A step would take longer than [`crate::MAX_STEP_DURATION_S`].
    #[error("step {step} takes {duration_s} s, more than the cap of {cap_s} s")]
    TooLong {
        /// The step.
        step: usize,
        /// Its duration.
        duration_s: f64,
        /// The cap.
        cap_s: f64,
    },
    /// The whole plan would take longer than [`crate::MAX_PLAN_DURATION_S`] (this bounds the memory
    /// and time that validating and executing it take).
    #[error("plan takes more than {cap_s} s (by step {step})")]
    PlanTooLong {
        /// The step that crosses the cap.
        step: usize,
        /// The cap.
        cap_s: f64,
    },
    /// The tool point leaves the safety box.
    #[error("step {step:?}: tool point {tip_m:?} m at t = {t_s} s is outside the safety box")]
    OutsideSafetyBox {
        /// The step (`None`: the plan's start joints).
        step: Option<usize>,
        /// Time into the step.
        t_s: f64,
        /// The tool point.
        tip_m: [f64; 3],
    },
    /// A joint leaves its position limits.
    #[error("step {step:?}: joint {joint} at {angle_rad} rad (t = {t_s} s) is outside its limits")]
    OutsideJointLimits {
        /// The step (`None`: the plan's start joints).
        step: Option<usize>,
        /// Time into the step.
        t_s: f64,
        /// The joint, 0-based.
        joint: usize,
        /// Its angle.
        angle_rad: f64,
    },
    /// A joint moves faster than its limit.
    #[error("step {step}: joint {joint} at {speed_rad_s} rad/s (t = {t_s} s) exceeds its limit of {limit_rad_s} rad/s")]
    TooFast {
        /// The step.
        step: usize,
        /// Time into the step.
        t_s: f64,
        /// The joint, 0-based.
        joint: usize,
        /// Its speed.
        speed_rad_s: f64,
        /// Its limit.
        limit_rad_s: f64,
    },
    /// A straight move leaves the arm's reach, crosses a singularity or would have to flip branch.
    #[error("step {step}: the straight move cannot be followed at t = {t_s} s (tool point {tip_m:?} m)")]
    StraightMoveBroken {
        /// The step.
        step: usize,
        /// Time into the step.
        t_s: f64,
        /// The tool point where it breaks.
        tip_m: [f64; 3],
    },
    /// A straight move starts from joints whose branch cannot be told (a singular wrist or elbow).
    #[error("step {step}: a straight move cannot start at a singular configuration")]
    SingularStart {
        /// The step.
        step: usize,
    },
    /// `resume_from` was given a step index past the end of the plan.
    #[error("no step {step} in a plan of {n_steps} steps")]
    NoSuchStep {
        /// The index given.
        step: usize,
        /// Steps in the plan.
        n_steps: usize,
    },
}
