//! What the UR generator lets leave for the arm, checked on the programs themselves: every
//! commanded pose is the plan's waypoint mapped by a calibration that is not the identity (so the
//! mapping is what is tested), the robot-frame safety box, the base-frame envelope, the reach, and
//! the joint speeds along a `movel`.

use std::f64::consts::PI;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};
use proptest::prelude::*;
use srem_robot::{HOME_JOINTS, MotionSettings, PickPlaceRequest, SAFETY_BOX, plan_pick_places, validate};

use super::{calibration_points, one_move_plan};
use crate::config::tests::test_config_text;
use crate::config::{ArmConfig, HARD_MAX_JOINT_SPEED_RAD_S};
use crate::fake::interp::{Statement, parse_program};
use crate::frames::{fit_rigid, pose_from_ur};
use crate::toolpath::{ToolMove, tool_groups};
use crate::urscript::{ArmAt, MoveLimits, check_movel, generate, tcp_of_joints};

/// The config and calibration of a table placed at `truth`, touched exactly.
fn placed_at(truth: &Isometry3<f64>, extra_config: &str) -> (ArmConfig, crate::frames::Calibration) {
    let points = calibration_points(truth, 0.0);
    let text = format!("{}{extra_config}", test_config_text([1, 2, 3], &points, HOME_JOINTS));
    let config = ArmConfig::parse(&text).expect("config");
    let calibration = fit_rigid(&points).expect("fit");
    (config, calibration)
}

/// Why the generator refuses the one-move plan on a table placed at `truth` (see [`placed_at`]),
/// with every cause in the chain.
fn refusal_of_one_move(truth: &Isometry3<f64>, extra_config: &str) -> String {
    let (config, calibration) = placed_at(truth, extra_config);
    let refused = generate_for(&config, &calibration, &one_move_plan()).expect_err("refused");
    format!("{refused:#}")
}

fn generate_for(
    config: &ArmConfig,
    calibration: &crate::frames::Calibration,
    plan: &srem_robot::ValidatedPlan,
) -> crate::error::Result<Vec<crate::urscript::Program>> {
    generate(
        plan,
        config,
        calibration,
        MotionSettings::default().approach_gap_m,
        &mut || 1,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    /// For generated pick-and-places and table placements at least 2 cm and 0.05 rad from the
    /// identity, every generated program is produced (never skipped), the fake reads it, and every
    /// pose it commands is the plan's own waypoint carried by the true placement (so a generator
    /// that did not map through the calibration fails here) and lies in the safety box once mapped
    /// back to the table by the true transform.
    #[test]
    fn every_commanded_pose_is_the_plans_waypoint_mapped_into_the_robot_frame(
        pick in (0.35f64..0.65, -0.3f64..0.3),
        place in (0.35f64..0.65, -0.3f64..0.3),
        height in 0.02f64..0.1,
        yaw_rad in 0.05f64..0.15,
        shift_m in (0.02f64..0.04, 0.02f64..0.04, -0.01f64..0.01),
        signs in (any::<bool>(), any::<bool>(), any::<bool>()),
    ) {
        let sign = |b: bool| if b { 1.0 } else { -1.0 };
        let truth = Isometry3::from_parts(
            Translation3::new(sign(signs.0) * shift_m.0, sign(signs.1) * shift_m.1, shift_m.2),
            UnitQuaternion::from_euler_angles(0.0, 0.0, sign(signs.2) * yaw_rad),
        );
        let (config, calibration) = placed_at(&truth, "");
        let request = PickPlaceRequest {
            object_id: "o".into(),
            pick_xyz_m: [pick.0, pick.1, height / 2.0],
            pick_top_z_m: height,
            pick_yaw_rad: 0.0,
            place_xyz_m: [place.0, place.1, height / 2.0],
            place_yaw_rad: 0.0,
            held_height_m: height,
            obstacle_top_z_m: height,
            place_clearance_z_m: 0.0,
        };
        let settings = MotionSettings::default();
        let motion = plan_pick_places(&HOME_JOINTS, &[request], &settings).expect("plans");
        let plan = validate(&motion).expect("a pick and place inside the table validates");
        let programs = generate(&plan, &config, &calibration, settings.approach_gap_m, &mut || 1)
            .expect("a table within 4 cm and 0.15 rad of the simulator's is reachable and inside the envelope");
        // The plan's own waypoints in the table frame, in order (the way home goes to the recorded
        // home, which is in the base frame already).
        let expected: Vec<Isometry3<f64>> = tool_groups(&plan, settings.approach_gap_m, config.limits.press_m)
            .into_iter()
            .flat_map(|g| g.moves)
            .filter_map(|m| match m {
                ToolMove::To { tip_in_table, phase, .. } if phase != srem_robot::Phase::Home => Some(tip_in_table),
                _ => None,
            })
            .collect();
        let mut commanded = Vec::new();
        for p in &programs {
            let parsed = parse_program(&p.script).expect("the fake reads every generated program");
            for st in parsed.body {
                if let Statement::MoveL { pose, speed_m_s, accel_m_s2 } = st {
                    commanded.push(pose);
                    prop_assert!(speed_m_s <= 0.25 && accel_m_s2 <= 1.2);
                }
            }
        }
        // All but the last (the way home) are the plan's waypoints.
        prop_assert_eq!(commanded.len(), expected.len() + 1);
        for (pose, want) in commanded.iter().zip(&expected) {
            let table = truth.inverse_transform_point(&Point3::new(pose[0], pose[1], pose[2]));
            prop_assert!(SAFETY_BOX.contains(&table), "{table:?} outside the box");
            let off_m = (table.coords - want.translation.vector).norm();
            prop_assert!(off_m < 1e-3, "commanded {table:?} is {off_m} m from the waypoint {:?}", want.translation);
            let turn_rad = (truth.rotation * want.rotation).angle_to(&pose_from_ur(pose).rotation);
            prop_assert!(turn_rad < 1e-3, "the tool's orientation is {turn_rad} rad off");
        }
        let home = tcp_of_joints(&config.home.joints_rad, config.tool.tcp_length_m);
        let last = commanded.last().expect("the way home");
        prop_assert!((pose_from_ur(last).translation.vector - home.translation.vector).norm() < 1e-6);
    }
}

#[test]
fn a_calibration_that_puts_a_place_below_the_base_plane_is_refused_by_the_envelope() {
    // The table touched 10 cm below the base plane: the plan is fine on the table (the safety box
    // is checked in the table frame and passes) and the arm reaches below its base, so only the
    // base-frame envelope (floor z = -0.02 m) stands between this calibration and the arm.
    let truth = Isometry3::translation(0.0, 0.0, -0.10);
    let err = refusal_of_one_move(&truth, "");
    assert!(err.contains("below the envelope's floor"), "{err}");
    assert!(err.contains("program 0 (srem_action_0)"), "names the program: {err}");
    assert!(
        err.contains("m on the table") && err.contains("m in the base frame"),
        "names the point: {err}"
    );
    // The same plan with the table at the base plane is generated.
    let (config, calibration) = placed_at(&Isometry3::translation(0.0, 0.0, 0.0), "");
    generate_for(&config, &calibration, &one_move_plan()).expect("at the base plane");
}

#[test]
fn a_place_out_of_the_arms_reach_is_refused() {
    // The table touched 25 cm farther out and 40 cm to the side: the recorded home stays over the
    // table, the place (0.55, 0.1) lands 0.94 m from the base's axis, beyond a UR5e. The envelope
    // is widened so that the reach check, not the envelope, is what refuses.
    let truth = Isometry3::translation(0.25, 0.40, 0.0);
    let err = refusal_of_one_move(&truth, "[envelope]\nmax_radius_m = 2.5\n");
    assert!(err.contains("out of the arm's reach"), "{err}");
    assert!(err.contains("program 0 (srem_action_0)"), "{err}");
}

/// The tool at home moved by `dx_m` along x while turning `turn_rad` about its own axis.
fn turning_move(from: &ArmAt, dx_m: f64, turn_rad: f64) -> Isometry3<f64> {
    let mut target = from.tcp_base * UnitQuaternion::from_euler_angles(0.0, 0.0, turn_rad);
    target.translation.vector.x += dx_m;
    target
}

#[test]
fn a_tool_turn_too_fast_for_the_wrist_is_slowed_under_the_joint_cap() {
    let (config, calibration) = placed_at(&Isometry3::identity(), "");
    let limits = MoveLimits::of(&config, &calibration).expect("limits");
    let from = ArmAt::home(&config);
    // 0.6 rad of wrist 3 over 10 cm at 0.25 m/s is 0.6 / 0.4 s = 1.5 rad/s > 1.05 rad/s.
    let target = turning_move(&from, 0.10, 0.6);
    let checked = check_movel(&from, &target, 0.25, 1.2, &limits).expect("slowed, not refused");
    assert!(checked.speed_m_s < 0.25, "not slowed: {}", checked.speed_m_s);
    let wrist_rad_s = (checked.end.joints[5] - from.joints[5]).abs() / (0.10 / checked.speed_m_s);
    assert!(
        wrist_rad_s <= HARD_MAX_JOINT_SPEED_RAD_S,
        "wrist 3 still turns {wrist_rad_s} rad/s"
    );
    // The same translation without the turn keeps its speed.
    let straight = turning_move(&from, 0.10, 0.0);
    let checked = check_movel(&from, &straight, 0.25, 1.2, &limits).expect("fine");
    assert_eq!(checked.speed_m_s, 0.25);
}

#[test]
fn a_wrist_flip_between_samples_is_refused() {
    let (config, calibration) = placed_at(&Isometry3::identity(), "");
    let limits = MoveLimits::of(&config, &calibration).expect("limits");
    let from = ArmAt::home(&config);
    // Half a turn of the tool over 1 cm: wrist 3 must jump about 1.5 rad between 5 mm samples.
    let target = turning_move(&from, 0.01, 0.95 * PI);
    let err = check_movel(&from, &target, 0.25, 1.2, &limits).expect_err("refused");
    assert!(err.contains("jump") && err.contains("IK branch"), "{err}");
}

#[test]
fn a_turn_of_the_tool_in_place_is_refused() {
    let (config, calibration) = placed_at(&Isometry3::identity(), "");
    let limits = MoveLimits::of(&config, &calibration).expect("limits");
    let from = ArmAt::home(&config);
    let err = check_movel(&from, &turning_move(&from, 0.0, 0.5), 0.25, 1.2, &limits).expect_err("refused");
    assert!(err.contains("without moving it"), "{err}");
    // Staying in place is no move at all.
    check_movel(&from, &from.tcp_base, 0.25, 1.2, &limits).expect("a zero move");
}

#[test]
fn a_generated_plan_keeps_every_joint_under_the_cap() {
    // The one-move plan, re-checked sample by sample: the speeds the script commands keep every
    // joint under the cap (by the checker's own estimate) and nothing was refused.
    let (config, calibration) = placed_at(&Isometry3::translation(0.01, -0.02, 0.005), "");
    let programs = generate_for(&config, &calibration, &one_move_plan()).expect("generates");
    let limits = MoveLimits::of(&config, &calibration).expect("limits");
    let mut arm = ArmAt::home(&config);
    for p in &programs {
        for c in &p.commands {
            if let crate::urscript::Command::MoveL {
                pose_base,
                speed_m_s,
                accel_m_s2,
                ..
            } = c
            {
                let checked =
                    check_movel(&arm, &pose_from_ur(pose_base), *speed_m_s, *accel_m_s2, &limits).expect("checked");
                assert_eq!(checked.speed_m_s, *speed_m_s, "a commanded speed would be slowed again");
                arm = checked.end;
            }
        }
    }
}
