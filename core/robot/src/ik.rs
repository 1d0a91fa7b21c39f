//! Closed-form inverse kinematics of the UR5e (Hawkins' derivation for UR arms, up to 8 solutions).
//!
//! A solution is indexed by its [`Branch`]: the sign choices of the shoulder pan, the wrist 2 and the
//! elbow. Along a straight move the branch stays fixed, so the joints change continuously; a move
//! never flips branch silently.

use std::f64::consts::{PI, TAU};

use nalgebra::{Isometry3, IsometryMatrix3, Translation3, UnitQuaternion, Vector3};

use crate::error::IkError;
use crate::kinematics::{A2_M, A3_M, D4_M, D6_M, Joints, TIP_OFFSET_M, dh_transform, flange_matrix};
use crate::limits::JOINT_POSITION_LIMITS_RAD;

/// One of the 8 closed-form solution families: bit 0 the shoulder pan's sign, bit 1 wrist 2's, bit 2
/// the elbow's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Branch(u8);

/// Below this |sin q5| the wrist is singular: q6 is free and kept at the reference's value.
const WRIST_SINGULAR: f64 = 1e-9;

/// Every closed-form solution for a flange pose, each joint in (−π, π], with its branch. Solutions
/// that do not reproduce the pose to 1e-9 m (rounding at a reach boundary) are dropped.
fn flange_solutions(flange: &IsometryMatrix3<f64>, q6_reference: f64) -> Vec<(Branch, Joints)> {
    (0..8)
        .filter_map(|b| solve_branch_flange(flange, Branch(b), q6_reference).map(|q| (Branch(b), q)))
        .collect()
}

/// The solution on `branch`, checked by forward kinematics to reproduce the pose to 1e-9.
fn solve_branch_flange(flange: &IsometryMatrix3<f64>, branch: Branch, q6_reference: f64) -> Option<Joints> {
    let joints = solve_branch_flange_unchecked(flange, branch, q6_reference)?;
    let reached = flange_matrix(&joints);
    let position_error = (reached.translation.vector - flange.translation.vector).norm();
    let rotation_error = (reached.rotation.matrix() - flange.rotation.matrix()).norm();
    (position_error < 1e-9 && rotation_error < 1e-9).then_some(joints)
}

/// The closed form on `branch`, each joint in (−π, π]; the caller checks that it reproduces the pose.
fn solve_branch_flange_unchecked(flange: &IsometryMatrix3<f64>, branch: Branch, q6_reference: f64) -> Option<Joints> {
    let r = flange.rotation.matrix();
    let p06 = flange.translation.vector;
    let z6: Vector3<f64> = r.column(2).into_owned();
    let x6: Vector3<f64> = r.column(0).into_owned();
    let y6: Vector3<f64> = r.column(1).into_owned();

    // 1. Shoulder pan from the wrist centre: p05 · z1 = d4 with z1 = (sin q1, −cos q1, 0).
    let p05 = p06 - D6_M * z6;
    let radius = p05.x.hypot(p05.y);
    if radius < D4_M || !radius.is_finite() {
        return None;
    }
    let shoulder_sign = if branch.0 & 1 == 0 { 1.0 } else { -1.0 };
    let q1 = p05.y.atan2(p05.x) + shoulder_sign * (D4_M / radius).clamp(-1.0, 1.0).acos() + PI / 2.0;
    let (s1, c1) = q1.sin_cos();

    // 2. Wrist 2: p06 · z1 = d4 + d6·cos q5.
    let c5 = (p06.x * s1 - p06.y * c1 - D4_M) / D6_M;
    if c5.abs() > 1.0 + 1e-12 {
        return None;
    }
    let wrist_sign = if branch.0 & 2 == 0 { 1.0 } else { -1.0 };
    let q5 = wrist_sign * c5.clamp(-1.0, 1.0).acos();
    let s5 = q5.sin();

    // 3. Wrist 3: z1 in frame 6 is (cos q6·sin q5, −sin q6·sin q5, cos q5).
    let q6 = if s5.abs() < WRIST_SINGULAR {
        q6_reference
    } else {
        let x6_z1 = x6.x * s1 - x6.y * c1;
        let y6_z1 = y6.x * s1 - y6.y * c1;
        (-y6_z1 / s5).atan2(x6_z1 / s5)
    };

    // 4. The planar 2R chain: T14 = T01⁻¹·T06·T56⁻¹·T45⁻¹.
    let t14 = dh_transform(0, q1).inverse() * flange * dh_transform(5, q6).inverse() * dh_transform(4, q5).inverse();
    let p = t14.translation.vector;
    let c3 = (p.x * p.x + p.y * p.y - A2_M * A2_M - A3_M * A3_M) / (2.0 * A2_M * A3_M);
    if c3.abs() > 1.0 + 1e-12 {
        return None;
    }
    let elbow_sign = if branch.0 & 4 == 0 { 1.0 } else { -1.0 };
    let q3 = elbow_sign * c3.clamp(-1.0, 1.0).acos();
    let s3 = q3.sin();
    let q2 = p.y.atan2(p.x) - (A3_M * s3).atan2(A2_M + A3_M * c3);
    // x4 in frame 1 is (cos q234, sin q234, 0).
    let m = t14.rotation.matrix();
    let q4 = m[(1, 0)].atan2(m[(0, 0)]) - q2 - q3;

    Some([q1, q2, q3, q4, q5, q6].map(wrap_to_pi))
}

/// An angle wrapped to (−π, π].
fn wrap_to_pi(angle_rad: f64) -> f64 {
    let wrapped = (angle_rad + PI).rem_euclid(TAU) - PI;
    if wrapped <= -PI { wrapped + TAU } else { wrapped }
}

/// Each joint moved by a multiple of 2π to the value inside its limits nearest `reference`; `None`
/// when some joint has no equivalent inside its limits.
pub(crate) fn unwrap_near(joints: &Joints, reference: &Joints) -> Option<Joints> {
    let mut out = [0.0; 6];
    for i in 0..6 {
        let [lo, hi] = JOINT_POSITION_LIMITS_RAD[i];
        let base = joints[i] + TAU * ((reference[i] - joints[i]) / TAU).round();
        let candidates = [base, base - TAU, base + TAU];
        out[i] = candidates
            .into_iter()
            .filter(|q| (lo..=hi).contains(q))
            .min_by(|a, b| (a - reference[i]).abs().total_cmp(&(b - reference[i]).abs()))?;
    }
    Some(out)
}

fn tip_to_flange(tip: &IsometryMatrix3<f64>) -> IsometryMatrix3<f64> {
    tip * Translation3::new(0.0, 0.0, -TIP_OFFSET_M)
}

/// The pose as a matrix, its rotation the one the quaternion stands for even when rounding left
/// the quaternion off unit length: nalgebra's `slerp` between two nearly equal rotations returns one
/// up to ~1e-9 short of unit (its `acos` and `sqrt` round differently), whose matrix no joint
/// solution reproduces to the 1e-9 the solutions are checked to, so every branch would be dropped
/// and a pose in the middle of the workspace read as out of reach.
fn to_matrix(pose: &Isometry3<f64>) -> IsometryMatrix3<f64> {
    let rotation = UnitQuaternion::new_normalize(pose.rotation.into_inner());
    IsometryMatrix3::from_parts(pose.translation, rotation.to_rotation_matrix())
}

/// Every inverse-kinematics solution for a tip pose inside the joint limits, each unwrapped to the
/// equivalent nearest `current`, sorted from nearest to farthest (joint-space distance, the wrist
/// weighted less than the arm).
pub fn ik_solutions(tip_in_world: &Isometry3<f64>, current: &Joints) -> Vec<Joints> {
    solutions_near(&to_matrix(tip_in_world), current)
        .into_iter()
        .map(|(_, q)| q)
        .collect()
}

pub(crate) fn solutions_near(tip: &IsometryMatrix3<f64>, current: &Joints) -> Vec<(Branch, Joints)> {
    let flange = tip_to_flange(tip);
    let mut found: Vec<(Branch, Joints, f64)> = flange_solutions(&flange, current[5])
        .into_iter()
        .filter_map(|(b, q)| unwrap_near(&q, current).map(|q| (b, q, joint_distance(&q, current))))
        .collect();
    found.sort_by(|a, b| a.2.total_cmp(&b.2));
    found.into_iter().map(|(b, q, _)| (b, q)).collect()
}

/// How much each joint's travel counts when choosing the nearest solution: the wrist counts less than
/// the arm, and wrist 3 least (it only turns the tool about its axis), so that a long turn of the tool
/// never makes a solution on another shoulder or elbow branch look nearer.
const DISTANCE_WEIGHTS: Joints = [1.0, 1.0, 1.0, 0.5, 0.5, 0.1];

/// Weighted squared joint-space distance.
fn joint_distance(a: &Joints, b: &Joints) -> f64 {
    a.iter()
        .zip(b)
        .zip(DISTANCE_WEIGHTS)
        .map(|((x, y), w)| w * (x - y) * (x - y))
        .sum()
}

/// The inverse-kinematics solution for a tip pose nearest the `current` joints (the wrist weighted
/// less than the arm), inside the joint limits. Fails when the pose is out of the arm's reach or no solution is inside the limits.
pub fn inverse_kinematics(tip_in_world: &Isometry3<f64>, current: &Joints) -> Result<Joints, IkError> {
    nearest_solution(&to_matrix(tip_in_world), current).map(|(_, q)| q)
}

pub(crate) fn nearest_solution(tip: &IsometryMatrix3<f64>, current: &Joints) -> Result<(Branch, Joints), IkError> {
    let tip_m = tip.translation.vector.into();
    if !tip
        .translation
        .vector
        .iter()
        .chain(tip.rotation.matrix().iter())
        .all(|v| v.is_finite())
        || !current.iter().all(|q| q.is_finite())
    {
        return Err(IkError::NotFinite);
    }
    let flange = tip_to_flange(tip);
    let raw = flange_solutions(&flange, current[5]);
    if raw.is_empty() {
        return Err(IkError::OutOfReach { tip_m });
    }
    solutions_near(tip, current)
        .into_iter()
        .next()
        .ok_or(IkError::OutsideJointLimits { tip_m })
}

/// The branch that `joints` lie on, found by solving their own pose.
pub(crate) fn branch_of(joints: &Joints) -> Option<Branch> {
    let flange = flange_matrix(joints);
    flange_solutions(&flange, joints[5])
        .into_iter()
        .find(|(_, q)| q.iter().zip(joints).all(|(a, b)| wrap_to_pi(a - b).abs() < 1e-7))
        .map(|(b, _)| b)
}

/// The solution on `branch` for a tip pose, unwrapped nearest `reference` inside the limits.
pub(crate) fn solve_on_branch(tip: &IsometryMatrix3<f64>, branch: Branch, reference: &Joints) -> Option<Joints> {
    let q = solve_branch_flange(&tip_to_flange(tip), branch, reference[5])?;
    unwrap_near(&q, reference)
}

/// The closed form on `branch` for a tip pose, each joint the 2π-equivalent nearest `reference`;
/// neither limits nor the pose are checked (the validator checks both on its own forward kinematics).
pub(crate) fn solve_on_branch_unchecked(
    tip: &IsometryMatrix3<f64>,
    branch: Branch,
    reference: &Joints,
) -> Option<Joints> {
    let q = solve_branch_flange_unchecked(&tip_to_flange(tip), branch, reference[5])?;
    Some(std::array::from_fn(|i| {
        q[i] + TAU * ((reference[i] - q[i]) / TAU).round()
    }))
}
