//! `srem-robot`: the UR5e with a suction tip as pure maths — kinematics, limits, motion plans and
//! the validator that every motion passes before anything may execute it.
//!
//! No clocks, threads, files or sockets: every function is a deterministic function of its inputs
//! (f64 throughout, nalgebra types for poses). Frames and figures follow docs/formats.md, "Execution,
//! perception and arms": the world frame is the UR5e's DH base frame, lengths are metres, angles
//! radians, times seconds.
//!
//! # The API, in the order an executor uses it
//! - **Model.** [`Joints`] (`[f64; 6]`, radians), [`HOME_JOINTS`] (Ravens' home),
//!   [`forward_kinematics`] → [`LinkFrames`] (the 7 DH frames — base, after each joint, the flange
//!   last — and the suction tip [`TIP_OFFSET_M`] past the flange, all `Isometry3<f64>` in the
//!   world), [`tip_jacobian`], [`link_capsules`] → [`Capsule`]s (approximate link volumes, the
//!   tool last, its surface touching the tip).
//! - **Inverse kinematics.** [`inverse_kinematics`]`(tip_in_world, current)` → the closed-form
//!   solution (of up to 8) nearest `current` inside the joint limits, or an [`IkError`];
//!   [`ik_solutions`] lists them all. [`ToolPose`] builds a tool-pointing-down tip pose from a
//!   position and a yaw.
//! - **Limits.** [`JOINT_POSITION_LIMITS_RAD`] (±2π, the elbow ±π), [`JOINT_SPEED_LIMITS_RAD_S`]
//!   (π rad/s), [`SAFETY_BOX`] for every commanded tool point, and caps on commanded rates.
//! - **Planning.** [`plan_pick_places`]`(start, &[PickPlaceRequest], &MotionSettings)` →
//!   [`MotionPlan`]: plain data, [`Step`]s labelled with their action and [`Phase`], and one
//!   [`ActionPlan`] per request whose [`ActionOutcome`] is `Planned` or `Unreachable` (such an
//!   action has no steps).
//! - **Validation.** [`validate`]`(&MotionPlan)` → [`ValidatedPlan`] or a [`ValidationError`]. A
//!   `ValidatedPlan` can only come from `validate`; it is what a simulator or a driver takes. Walk
//!   its [`ValidatedPlan::steps`]: for each [`ValidatedStep`] sample
//!   [`ValidatedStep::joints_at`]`(t_s)` for `t_s` in `0..=duration_s()`; a step with
//!   [`ValidatedStep::suction`] `Some(on)` switches the cup (no motion, duration 0). A step with
//!   [`ValidatedStep::stops_on_contact`] is a guarded descent: stop it at contact, then continue with
//!   [`ValidatedPlan::resume_from`]`(next_step_idx, &actual_joints)`, which re-plans the following
//!   straight lift from where the arm stopped and validates again (only the steps up to the next
//!   joint move are checked again; the rest is reused). After a failed grasp, resume from
//!   [`ValidatedPlan::next_action_step`] (the next action's first step, or the move home).
//!   `ValidatedPlan` serialises (serde) as a view for the UI and recordings: per step its action,
//!   phase, kind, start time, duration, start and end joints and tip points.
//! - **Scenes.** [`ShapeKind`] (the shape family of a category noun), [`grip_point`] (where the cup
//!   seals on an object), [`pick_place_requests`] (a scene's ordered actions as requests), and
//!   [`motion_for`]`(scene, actions, start)`: the whole chain, requests → plan → validate, that
//!   every executor (simulated or real) takes its motion from.

#![warn(missing_docs)]

mod capsules;
mod error;
mod grip;
mod home;
mod ik;
mod kinematics;
mod limits;
mod motion;
mod planner;
mod profile;
mod scene_motion;
mod shape_kind;
mod validate;

pub use capsules::{Capsule, TOOL_RADIUS_M, link_capsules};
pub use error::{IkError, ValidationError};
pub use grip::{GripPoint, grip_point, pick_place_requests};
pub use home::{HomeError, move_home_motion};
pub use ik::{ik_solutions, inverse_kinematics};
pub use kinematics::{HOME_JOINTS, Joints, LinkFrames, TIP_OFFSET_M, ToolPose, forward_kinematics, tip_jacobian};
pub use limits::{
    JOINT_POSITION_LIMITS_RAD, JOINT_SPEED_LIMITS_RAD_S, MAX_GUARDED_SPEED_M_S, MAX_JOINT_ACCEL_RAD_S2,
    MAX_TOOL_ACCEL_M_S2, MAX_TOOL_SPEED_M_S, SAFETY_BOX, SafetyBox, within_position_limits,
};
pub use motion::{ActionOutcome, ActionPlan, MotionPlan, Phase, Step, StepKind};
pub use planner::{HOME_TOOL_YAW_RAD, MotionSettings, PickPlaceRequest, PlanError, plan_pick_places};
pub use scene_motion::{MotionError, motion_for};
pub use shape_kind::{RING_INNER_FRACTION, RING_SEGMENT_MIDDLE_RAD, RING_SEGMENTS, ShapeKind, is_round, wall_m};
pub use validate::{MAX_PLAN_DURATION_S, MAX_PLAN_STEPS, MAX_STEP_DURATION_S, ValidatedPlan, ValidatedStep, validate};
