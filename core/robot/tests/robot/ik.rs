//! Inverse kinematics: random reachable poses round-trip, the nearest solution is chosen, and
//! unreachable poses are clear errors.

use std::f64::consts::PI;

use nalgebra::{Isometry3, Point3, UnitQuaternion};
use proptest::prelude::*;
use srem_robot::{
    HOME_JOINTS, IkError, Joints, ToolPose, forward_kinematics, ik_solutions, inverse_kinematics,
    within_position_limits,
};

fn pose_error(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    (
        (a.translation.vector - b.translation.vector).norm(),
        a.rotation.angle_to(&b.rotation),
    )
}

fn joints() -> impl Strategy<Value = Joints> {
    prop::array::uniform6(-PI..PI)
}

/// The worst tip position error of FK → IK → FK over seeded random joints; printed for the report.
#[test]
fn random_joints_round_trip_below_a_nanometre() {
    let mut worst_m = 0.0_f64;
    let mut n_solutions = 0;
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let n = 2000;
    for _ in 0..n {
        let q: Joints = std::array::from_fn(|_| (uniform() * 2.0 - 1.0) * PI);
        let tip = forward_kinematics(&q).tip_in_world;
        let solutions = ik_solutions(&tip, &q);
        assert!(!solutions.is_empty() && solutions.len() <= 8);
        n_solutions += solutions.len();
        for s in &solutions {
            worst_m = worst_m.max(pose_error(&forward_kinematics(s).tip_in_world, &tip).0);
        }
    }
    println!(
        "IK round trip over {n} random joint sets: worst tip error {worst_m:.2e} m, {:.2} solutions on average",
        n_solutions as f64 / n as f64
    );
    assert!(worst_m < 1e-9);
}

proptest! {
    #[test]
    fn ik_round_trips_random_reachable_poses(q in joints(), nudge in prop::array::uniform6(-0.2..0.2_f64)) {
        let tip = forward_kinematics(&q).tip_in_world;
        let current: Joints = std::array::from_fn(|i| q[i] + nudge[i]);
        let solved = inverse_kinematics(&tip, &current).expect("a pose made by FK is reachable");
        prop_assert!(within_position_limits(&solved));
        let (position_m, angle_rad) = pose_error(&forward_kinematics(&solved).tip_in_world, &tip);
        prop_assert!(position_m < 1e-9, "position error {position_m}");
        prop_assert!(angle_rad < 1e-9, "rotation error {angle_rad}");
    }

    #[test]
    fn ik_returns_the_solution_nearest_the_current_joints(q in joints()) {
        let tip = forward_kinematics(&q).tip_in_world;
        let all = ik_solutions(&tip, &q);
        // q itself is a solution (away from singularities), so the nearest is q.
        let sin_elbow = q[2].sin().abs();
        let sin_wrist = q[4].sin().abs();
        prop_assume!(sin_elbow > 0.05 && sin_wrist > 0.05);
        let nearest = inverse_kinematics(&tip, &q).expect("reachable");
        prop_assert_eq!(nearest, all[0]);
        for (a, b) in nearest.iter().zip(&q) {
            prop_assert!((a - b).abs() < 1e-6, "{nearest:?} vs {q:?}");
        }
    }

    #[test]
    fn tool_down_poses_over_the_table_are_reached_with_the_tool_down(
        x in 0.25..0.75_f64, y in -0.5..0.5_f64, z in 0.0..0.14_f64, yaw in -PI..PI,
    ) {
        let pose = ToolPose { tip_m: Point3::new(x, y, z), yaw_rad: yaw }.to_isometry();
        let q = inverse_kinematics(&pose, &HOME_JOINTS).expect("the whole table is reachable up to 0.145 m");
        let reached = forward_kinematics(&q).tip_in_world;
        prop_assert!(pose_error(&reached, &pose).0 < 1e-9);
        prop_assert!((reached.rotation * nalgebra::Vector3::z() - nalgebra::Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-9);
        let yaw_error = (ToolPose::yaw_of(&reached) - yaw + PI).rem_euclid(2.0 * PI) - PI;
        prop_assert!(yaw_error.abs() < 1e-9);
    }
}

#[test]
fn poses_out_of_reach_are_errors() {
    let far = ToolPose {
        tip_m: Point3::new(1.2, 0.0, 0.1),
        yaw_rad: 0.0,
    }
    .to_isometry();
    assert!(matches!(
        inverse_kinematics(&far, &HOME_JOINTS),
        Err(IkError::OutOfReach { .. })
    ));
    // Inside the d4 column around the base axis the wrist cannot be placed.
    let column = ToolPose {
        tip_m: Point3::new(0.05, 0.0, 0.3),
        yaw_rad: 0.0,
    }
    .to_isometry();
    assert!(matches!(
        inverse_kinematics(&column, &HOME_JOINTS),
        Err(IkError::OutOfReach { .. })
    ));
    let not_finite = ToolPose {
        tip_m: Point3::new(f64::NAN, 0.0, 0.3),
        yaw_rad: 0.0,
    }
    .to_isometry();
    assert_eq!(inverse_kinematics(&not_finite, &HOME_JOINTS), Err(IkError::NotFinite));
}

/// A quaternion rounding left a little off unit length still names its rotation: nalgebra's
/// `slerp` from the home tool's rotation toward one turned 2.5e-4 rad about z returns, at its
/// start, one about 4e-10 short of unit, and the arm driver's reach check read the home pose itself
/// as out of reach (a shrunk proptest case of the driver's motion tests).
#[test]
fn the_home_pose_with_its_quaternion_rounded_off_unit_is_solved_to_the_home_joints() {
    let home = forward_kinematics(&HOME_JOINTS).tip_in_world;
    let turned = home.rotation * UnitQuaternion::from_euler_angles(0.0, 0.0, 2.5e-4);
    let slerped = home.rotation.slerp(&turned, 0.0);
    let scaled = |k: f64| UnitQuaternion::new_unchecked(home.rotation.into_inner() * k);
    for rotation in [slerped, scaled(1.0 - 1e-9), scaled(1.0 + 1e-9)] {
        let tip = Isometry3::from_parts(home.translation, rotation);
        let nearest = ik_solutions(&tip, &HOME_JOINTS)
            .first()
            .copied()
            .unwrap_or_else(|| panic!("no solution for the home pose with |q| = {}", rotation.norm()));
        let off_rad = nearest
            .iter()
            .zip(&HOME_JOINTS)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(off_rad < 1e-6, "|q| = {}: {nearest:?}", rotation.norm());
        assert!(inverse_kinematics(&tip, &HOME_JOINTS).is_ok());
    }
}
