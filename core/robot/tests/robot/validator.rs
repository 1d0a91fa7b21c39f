//! The validator: generated plans pass and keep every executed sample inside the limits; plans with a
//! point outside the box, a NaN, a joint too fast or too many steps are refused.

use std::f64::consts::PI;

use proptest::prelude::*;
use srem_robot::{
    HOME_JOINTS, JOINT_SPEED_LIMITS_RAD_S, Joints, MAX_PLAN_STEPS, MotionPlan, MotionSettings, Phase, SAFETY_BOX, Step,
    StepKind, ValidationError, forward_kinematics, plan_pick_places, validate, within_position_limits,
};

use crate::planner::cube;

/// Executor-rate sampling (500 Hz, UR's controller rate) of every step of a validated plan.
fn check_executed_samples(plan: &srem_robot::ValidatedPlan) -> Result<(), TestCaseError> {
    let dt = 1.0 / 500.0;
    for step in plan.steps() {
        let n = (step.duration_s() / dt).ceil() as usize;
        let mut previous = step.joints_at(0.0);
        prop_assert_eq!(previous, step.start_joints());
        for k in 0..=n {
            let t = (k as f64 * dt).min(step.duration_s());
            let q = step.joints_at(t);
            prop_assert!(q.iter().all(|v| v.is_finite()));
            prop_assert!(within_position_limits(&q));
            let tip = forward_kinematics(&q).tip_in_world.translation.vector;
            prop_assert!(
                SAFETY_BOX.contains(&tip.into()),
                "tip {tip:?} outside at {:?} t = {t}",
                step.phase()
            );
            if k > 0 {
                let elapsed = t - ((k - 1) as f64 * dt);
                for j in 0..6 {
                    let speed = (q[j] - previous[j]).abs() / elapsed.max(1e-12);
                    prop_assert!(
                        speed <= JOINT_SPEED_LIMITS_RAD_S[j] * (1.0 + 1e-9),
                        "joint {j} at {speed} rad/s"
                    );
                }
            }
            previous = q;
        }
        for (a, b) in step.joints_at(step.duration_s()).iter().zip(step.end_joints()) {
            prop_assert!((a - b).abs() < 1e-12);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]
    #[test]
    fn validated_plans_keep_every_sample_inside_the_limits(requests in crate::scenes::requests()) {
        let plan = plan_pick_places(&HOME_JOINTS, &requests, &MotionSettings::default()).expect("finite");
        let validated = validate(&plan).map_err(|e| TestCaseError::fail(format!("planner made an invalid plan: {e}")))?;
        check_executed_samples(&validated)?;
        // Steps chain: each starts where the previous ended.
        for pair in validated.steps().windows(2) {
            prop_assert_eq!(pair[0].end_joints(), pair[1].start_joints());
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]
    #[test]
    fn a_nan_anywhere_in_a_generated_plan_is_refused(
        requests in crate::scenes::requests(),
        pick in any::<prop::sample::Index>(),
        field in 0..3_usize,
    ) {
        let mut plan = plan_pick_places(&HOME_JOINTS, &requests, &MotionSettings::default()).expect("finite");
        let moves: Vec<usize> = (0..plan.steps.len()).filter(|&k| !matches!(plan.steps[k].kind, StepKind::Suction { .. })).collect();
        let step = moves[pick.index(moves.len())];
        let expected = match &mut plan.steps[step].kind {
            StepKind::Joint { to, speed_rad_s, accel_rad_s2 } => {
                [(&mut to[field * 2], "to"), (speed_rad_s, "speed_rad_s"), (accel_rad_s2, "accel_rad_s2")]
                    .into_iter()
                    .nth(field)
                    .map(|(value, name)| { *value = f64::NAN; name })
            }
            StepKind::Straight { to_tip_m, speed_m_s, accel_m_s2, .. } => {
                [(&mut to_tip_m[field], "to_tip_m"), (speed_m_s, "speed_m_s"), (accel_m_s2, "accel_m_s2")]
                    .into_iter()
                    .nth(field)
                    .map(|(value, name)| { *value = f64::NAN; name })
            }
            StepKind::Suction { .. } => None,
        };
        let name = expected.expect("a move step");
        prop_assert_eq!(validate(&plan).unwrap_err(), ValidationError::NotFinite { step: Some(step), field: name });
    }
}

fn joint_step(to: Joints, speed_rad_s: f64) -> Step {
    Step {
        action_idx: Some(0),
        phase: Phase::AbovePick,
        kind: StepKind::Joint {
            to,
            speed_rad_s,
            accel_rad_s2: 1.4,
        },
    }
}

fn straight_step(to_tip_m: [f64; 3], speed_m_s: f64, stops_on_contact: bool) -> Step {
    Step {
        action_idx: Some(0),
        phase: Phase::ApproachPick,
        kind: StepKind::Straight {
            to_tip_m,
            speed_m_s,
            accel_m_s2: 1.2,
            stops_on_contact,
        },
    }
}

fn plan_of(start_joints: Joints, steps: Vec<Step>) -> MotionPlan {
    MotionPlan {
        start_joints,
        steps,
        actions: vec![],
    }
}

#[test]
fn a_joint_move_whose_middle_leaves_the_box_is_refused() {
    // Wrist 2 turning a full circle ends where it started, inside the box, but swings the tool up and out.
    let mut to = HOME_JOINTS;
    to[4] += 2.0 * PI;
    let err = validate(&plan_of(HOME_JOINTS, vec![joint_step(to, 1.05)])).unwrap_err();
    assert!(
        matches!(err, ValidationError::OutsideSafetyBox { step: Some(0), .. }),
        "{err}"
    );
    // The same turn by a quarter stays inside and passes.
    let mut quarter = HOME_JOINTS;
    quarter[5] += PI / 2.0;
    assert!(validate(&plan_of(HOME_JOINTS, vec![joint_step(quarter, 1.05)])).is_ok());
}

#[test]
fn a_straight_move_past_the_ceiling_is_refused() {
    let home_tip = forward_kinematics(&HOME_JOINTS).tip_in_world.translation.vector;
    let up = |z| straight_step([home_tip.x, home_tip.y, z], 0.25, false);
    assert!(validate(&plan_of(HOME_JOINTS, vec![up(0.55)])).is_ok());
    let err = validate(&plan_of(HOME_JOINTS, vec![up(0.62)])).unwrap_err();
    assert!(
        matches!(err, ValidationError::OutsideSafetyBox { step: Some(0), .. }),
        "{err}"
    );
}

#[test]
fn non_finite_numbers_are_refused() {
    let mut nan_joints = HOME_JOINTS;
    nan_joints[2] = f64::NAN;
    let start = validate(&plan_of(nan_joints, vec![])).unwrap_err();
    assert_eq!(
        start,
        ValidationError::NotFinite {
            step: None,
            field: "start_joints"
        }
    );
    let target = validate(&plan_of(HOME_JOINTS, vec![joint_step(nan_joints, 1.05)])).unwrap_err();
    assert_eq!(
        target,
        ValidationError::NotFinite {
            step: Some(0),
            field: "to"
        }
    );
    let speed = validate(&plan_of(HOME_JOINTS, vec![joint_step(HOME_JOINTS, f64::NAN)])).unwrap_err();
    assert_eq!(
        speed,
        ValidationError::NotFinite {
            step: Some(0),
            field: "speed_rad_s"
        }
    );
    let point = validate(&plan_of(
        HOME_JOINTS,
        vec![straight_step([0.5, f64::INFINITY, 0.3], 0.25, false)],
    ))
    .unwrap_err();
    assert_eq!(
        point,
        ValidationError::NotFinite {
            step: Some(0),
            field: "to_tip_m"
        }
    );
}

#[test]
fn a_joint_move_too_fast_is_refused() {
    // Wrist 3 only turns the tool about its axis, so the tip stays put and only the speed matters.
    let mut to = HOME_JOINTS;
    to[5] += 3.0;
    let fast = |speed_rad_s| Step {
        action_idx: Some(0),
        phase: Phase::AbovePick,
        kind: StepKind::Joint {
            to,
            speed_rad_s,
            accel_rad_s2: 10.0,
        },
    };
    assert!(validate(&plan_of(HOME_JOINTS, vec![fast(3.0)])).is_ok());
    let err = validate(&plan_of(HOME_JOINTS, vec![fast(4.0)])).unwrap_err();
    assert!(
        matches!(err, ValidationError::TooFast { step: 0, joint: 5, .. }),
        "{err}"
    );
}

#[test]
fn a_straight_move_near_the_base_axis_too_fast_for_the_shoulder_is_refused() {
    // Sideways along the box's near edge (x = 0.2 m): the shoulder pan turns fastest where the tip
    // passes closest to the base axis. Legal tool speeds, but at 1 m/s the pan would exceed π rad/s.
    let start = srem_robot::inverse_kinematics(
        &srem_robot::ToolPose {
            tip_m: nalgebra::Point3::new(0.21, -0.3, 0.1),
            yaw_rad: -PI / 2.0,
        }
        .to_isometry(),
        &HOME_JOINTS,
    )
    .expect("reachable");
    let across = |speed| plan_of(start, vec![straight_step([0.21, 0.3, 0.1], speed, false)]);
    assert!(validate(&across(0.25)).is_ok());
    let err = validate(&across(1.0)).unwrap_err();
    assert!(
        matches!(err, ValidationError::TooFast { step: 0, joint: 0, .. }),
        "{err}"
    );
}

#[test]
fn a_guarded_move_faster_than_5_cm_per_second_is_refused() {
    let home_tip = forward_kinematics(&HOME_JOINTS).tip_in_world.translation.vector;
    let down = |speed| straight_step([home_tip.x, home_tip.y, 0.3], speed, true);
    assert!(validate(&plan_of(HOME_JOINTS, vec![down(0.05)])).is_ok());
    let err = validate(&plan_of(HOME_JOINTS, vec![down(0.06)])).unwrap_err();
    assert!(
        matches!(
            err,
            ValidationError::BadRate {
                step: 0,
                field: "speed_m_s",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn joints_past_their_limits_are_refused() {
    // Wrist 3 turning past 2π: the tip stays put, only the limit is crossed.
    let mut to = HOME_JOINTS;
    to[5] = 6.0;
    assert!(validate(&plan_of(HOME_JOINTS, vec![joint_step(to, 1.05)])).is_ok());
    to[5] = 6.4;
    let err = validate(&plan_of(HOME_JOINTS, vec![joint_step(to, 1.05)])).unwrap_err();
    assert!(
        matches!(
            err,
            ValidationError::OutsideJointLimits {
                step: Some(0),
                joint: 5,
                ..
            }
        ),
        "{err}"
    );
    // The elbow's limit is π.
    let mut start = HOME_JOINTS;
    start[2] = 3.2;
    let err = validate(&plan_of(start, vec![])).unwrap_err();
    assert!(
        matches!(
            err,
            ValidationError::OutsideJointLimits {
                step: None,
                joint: 2,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn plans_with_too_many_steps_are_refused() {
    let switch = Step {
        action_idx: Some(0),
        phase: Phase::Grip,
        kind: StepKind::Suction { on: true },
    };
    assert!(validate(&plan_of(HOME_JOINTS, vec![switch; MAX_PLAN_STEPS])).is_ok());
    let err = validate(&plan_of(HOME_JOINTS, vec![switch; MAX_PLAN_STEPS + 1])).unwrap_err();
    assert_eq!(
        err,
        ValidationError::TooManySteps {
            n_steps: MAX_PLAN_STEPS + 1,
            cap: MAX_PLAN_STEPS
        }
    );
}

#[test]
fn resuming_after_a_guarded_stop_lifts_from_where_the_arm_stopped() {
    let plan = plan_pick_places(
        &HOME_JOINTS,
        &[cube("o1", [0.4, -0.2], [0.6, 0.25])],
        &MotionSettings::default(),
    )
    .expect("finite");
    let validated = validate(&plan).expect("valid");
    let descend = validated
        .steps()
        .iter()
        .position(|s| s.stops_on_contact())
        .expect("a guarded descent");
    // Contact halfway down the guarded descent.
    let stopped = validated
        .joints_at(descend, validated.steps()[descend].duration_s() / 2.0)
        .expect("step exists");
    let resumed = validated
        .resume_from(descend + 1, &stopped)
        .expect("valid from the stop");
    assert_eq!(resumed.start_joints(), stopped);
    assert_eq!(resumed.steps()[0].suction(), Some(true));
    let lift = &resumed.steps()[1];
    assert_eq!(lift.phase(), Phase::Lift);
    assert_eq!(lift.start_joints(), stopped);
    let original_lift = &validated.steps()[descend + 2];
    assert!(lift.duration_s() < original_lift.duration_s());
    for (a, b) in lift.end_joints().iter().zip(original_lift.end_joints()) {
        assert!((a - b).abs() < 1e-9);
    }
    assert_eq!(resumed.steps().len(), validated.steps().len() - descend - 1);
    // Reusing the checked steps after the next joint move gives exactly what validating afresh gives.
    let afresh = validate(&MotionPlan {
        start_joints: stopped,
        steps: plan.steps[descend + 1..].to_vec(),
        actions: plan.actions.clone(),
    })
    .expect("valid");
    assert_eq!(
        serde_json::to_value(&resumed).expect("json"),
        serde_json::to_value(&afresh).expect("json")
    );
    for step_idx in 0..resumed.steps().len() {
        for t_s in [0.0, 0.1, 0.5, 1.0, 10.0] {
            assert_eq!(resumed.joints_at(step_idx, t_s), afresh.joints_at(step_idx, t_s));
        }
    }
    // After a failed grasp the executor skips to the next action's first step.
    let next = validated.next_action_step(descend);
    assert_eq!(validated.steps()[next].phase(), Phase::Home);
    assert!(validated.resume_from(next, &stopped).is_ok());
    // A stop outside the box cannot be resumed from.
    let mut outside = stopped;
    outside[0] += PI; // the tip swung behind the base
    assert!(validated.resume_from(descend + 1, &outside).is_err());
    assert!(matches!(
        validated.resume_from(999, &stopped),
        Err(ValidationError::NoSuchStep { .. })
    ));
}

#[test]
fn the_plan_serialises_as_a_view() {
    let plan = plan_pick_places(
        &HOME_JOINTS,
        &[cube("o1", [0.4, -0.2], [0.6, 0.25])],
        &MotionSettings::default(),
    )
    .expect("finite");
    let json = serde_json::to_value(validate(&plan).expect("valid")).expect("serialises");
    let steps = json["steps"].as_array().expect("steps");
    assert_eq!(steps.len(), plan.steps.len());
    assert_eq!(steps[2]["phase"], "descend_pick");
    assert_eq!(steps[2]["kind"]["type"], "straight");
    assert_eq!(steps[2]["kind"]["stops_on_contact"], true);
    assert_eq!(json["actions"][0]["outcome"]["outcome"], "planned");
    assert!(json["duration_s"].as_f64().expect("a number") > 0.0);
}

#[test]
fn steps_and_plans_that_take_too_long_are_refused() {
    // Wrist 3 turning slowly back and forth: the tip stays put; each turn takes 50.07 s.
    let mut turned = HOME_JOINTS;
    turned[5] = 5.0;
    let slow = |to| Step {
        action_idx: Some(0),
        phase: Phase::AbovePick,
        kind: StepKind::Joint {
            to,
            speed_rad_s: 0.1,
            accel_rad_s2: 1.4,
        },
    };
    let turns = |n: usize| {
        (0..n)
            .map(|k| slow(if k % 2 == 0 { turned } else { HOME_JOINTS }))
            .collect::<Vec<_>>()
    };
    assert!(validate(&plan_of(HOME_JOINTS, turns(35))).is_ok());
    let err = validate(&plan_of(HOME_JOINTS, turns(36))).unwrap_err();
    assert_eq!(
        err,
        ValidationError::PlanTooLong {
            step: 35,
            cap_s: srem_robot::MAX_PLAN_DURATION_S
        }
    );
    let mut far = HOME_JOINTS;
    far[5] = 6.2; // 62 s at 0.1 rad/s
    let err = validate(&plan_of(HOME_JOINTS, vec![slow(far)])).unwrap_err();
    assert!(matches!(err, ValidationError::TooLong { step: 0, .. }), "{err}");
}
