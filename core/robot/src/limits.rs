//! The arm's limits: joint positions and speeds, the caps on commanded speeds and accelerations, and
//! the safety box every commanded tool point must stay inside.
//!
//! Position limits follow UR's ROS description for the UR5e (and Ravens' URDF): ±2π on every joint
//! except the elbow, ±π (the elbow cannot fold through itself). Speed limits are UR's published
//! UR5e figures: 180°/s (π rad/s) on every joint.

use std::f64::consts::{PI, TAU};

use nalgebra::Point3;
use serde::Serialize;

use crate::kinematics::Joints;

/// Lower and upper position limit of each joint, radians.
pub const JOINT_POSITION_LIMITS_RAD: [[f64; 2]; 6] = [
    [-TAU, TAU],
    [-TAU, TAU],
    [-PI, PI],
    [-TAU, TAU],
    [-TAU, TAU],
    [-TAU, TAU],
];

/// Largest speed of each joint, rad/s (UR5e: 180°/s on every joint).
pub const JOINT_SPEED_LIMITS_RAD_S: Joints = [PI; 6];

/// Largest acceleration a joint move may command on its leading joint, rad/s² (UR's movej default
/// is 1.4; this cap is the project's choice, well under what the arm can do).
pub const MAX_JOINT_ACCEL_RAD_S2: f64 = 10.0;

/// Largest tool speed a straight move may command, m/s (UR's tool speed limit is 1 m/s by default
/// on the safety page; movel's default is 0.25).
pub const MAX_TOOL_SPEED_M_S: f64 = 1.0;

/// Largest tool acceleration a straight move may command, m/s² (movel's default is 1.2).
pub const MAX_TOOL_ACCEL_M_S2: f64 = 5.0;

/// Largest tool speed of a guarded move (one that stops at contact), m/s.
pub const MAX_GUARDED_SPEED_M_S: f64 = 0.05;

/// Whether every joint is inside its position limits.
pub fn within_position_limits(joints: &Joints) -> bool {
    joints
        .iter()
        .zip(JOINT_POSITION_LIMITS_RAD)
        .all(|(q, [lo, hi])| (lo..=hi).contains(q))
}

/// An axis-aligned box in the world, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SafetyBox {
    /// Smallest x, y, z.
    pub min_m: [f64; 3],
    /// Largest x, y, z.
    pub max_m: [f64; 3],
}

/// The box every commanded tool point lies in (docs/formats.md, "The robot"): x ∈ [0.20, 0.80], y ∈ [−0.55, 0.55],
/// z ∈ [−0.005, 0.60].
pub const SAFETY_BOX: SafetyBox = SafetyBox {
    min_m: [0.20, -0.55, -0.005],
    max_m: [0.80, 0.55, 0.60],
};

impl SafetyBox {
    /// Whether a point lies inside the box (its faces included).
    pub fn contains(&self, point_m: &Point3<f64>) -> bool {
        (0..3).all(|i| (self.min_m[i]..=self.max_m[i]).contains(&point_m[i]))
    }
}
