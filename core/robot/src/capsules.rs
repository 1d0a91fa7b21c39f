//! Approximate link volumes of the UR5e as capsules, for collisions and drawing.
//!
//! Radii from UR's ROS description (`physical_parameters.yaml`, measured by hand): shoulder 0.060,
//! upper arm 0.054, elbow 0.060, forearm 0.040, wrist 0.045 m. The upper arm lies 0.138 m off the DH
//! plane along the shoulder's axis, the forearm 0.007 m, and the wrist 1 joint d4 = 0.1333 m.

use crate::kinematics::{D1_M, Joints, TIP_OFFSET_M, dh_frames};
use nalgebra::{Point3, Vector3};

/// A segment swept by a sphere: every point within `radius_m` of the segment from `a_m` to `b_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    /// Which part of the arm: `base`, `shoulder`, `upper_arm`, `elbow`, `forearm`, `wrist_1`,
    /// `wrist_2`, `wrist_3` or `tool`.
    pub name: &'static str,
    /// One end of the axis, world metres.
    pub a_m: Point3<f64>,
    /// The other end, world metres.
    pub b_m: Point3<f64>,
    /// Radius, metres.
    pub radius_m: f64,
}

const SHOULDER_OFFSET_M: f64 = 0.138;
const ELBOW_OFFSET_M: f64 = 0.007;
const SHOULDER_RADIUS_M: f64 = 0.060;
const UPPER_ARM_RADIUS_M: f64 = 0.054;
const ELBOW_RADIUS_M: f64 = 0.060;
const FOREARM_RADIUS_M: f64 = 0.040;
const WRIST_RADIUS_M: f64 = 0.045;
/// The suction tool: a rod from the flange whose rounded end reaches exactly the tip.
pub const TOOL_RADIUS_M: f64 = 0.015;

/// The arm's link volumes for one set of joints, from the base up to the suction tool. The tool
/// capsule (last) ends `TOOL_RADIUS_M` short of the tip, so its surface touches the tip point and
/// nothing of the arm reaches below the tip when the tool points down.
pub fn link_capsules(joints: &Joints) -> Vec<Capsule> {
    let f = dh_frames(joints);
    let origin = |i: usize| Point3::from(f[i].translation.vector);
    let axis = |i: usize| -> Vector3<f64> { f[i].rotation.matrix().column(2).into_owned() };
    // z1 = z2 = z3: the axis the shoulder, elbow and wrist 1 joints share.
    let side = axis(1);
    let shoulder = origin(1) + side * SHOULDER_OFFSET_M;
    let elbow_upper = origin(2) + side * SHOULDER_OFFSET_M;
    let elbow_fore = origin(2) + side * ELBOW_OFFSET_M;
    let wrist_fore = origin(3) + side * ELBOW_OFFSET_M;
    let tool_end = origin(6) + axis(6) * (TIP_OFFSET_M - TOOL_RADIUS_M);
    let capsule = |name, a_m, b_m, radius_m| Capsule {
        name,
        a_m,
        b_m,
        radius_m,
    };
    vec![
        capsule("base", Point3::origin(), Point3::new(0.0, 0.0, D1_M), SHOULDER_RADIUS_M),
        capsule("shoulder", origin(1), shoulder, SHOULDER_RADIUS_M),
        capsule("upper_arm", shoulder, elbow_upper, UPPER_ARM_RADIUS_M),
        capsule("elbow", elbow_upper, elbow_fore, ELBOW_RADIUS_M),
        capsule("forearm", elbow_fore, wrist_fore, FOREARM_RADIUS_M),
        capsule("wrist_1", wrist_fore, origin(4), WRIST_RADIUS_M),
        capsule("wrist_2", origin(4), origin(5), WRIST_RADIUS_M),
        capsule("wrist_3", origin(5), origin(6), WRIST_RADIUS_M),
        capsule("tool", origin(6), tool_end, TOOL_RADIUS_M),
    ]
}
