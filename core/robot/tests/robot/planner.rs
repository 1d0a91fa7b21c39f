//! Motion plans: the primitive's phases in order, transit heights limited by reach, unreachable
//! actions as outcomes, bad requests as errors.

use std::f64::consts::PI;

use srem_robot::{
    ActionOutcome, HOME_JOINTS, MotionPlan, MotionSettings, Phase, PickPlaceRequest, PlanError, StepKind, ToolPose,
    forward_kinematics, plan_pick_places, validate,
};

pub(crate) fn cube(id: &str, from: [f64; 2], to: [f64; 2]) -> PickPlaceRequest {
    PickPlaceRequest {
        object_id: id.into(),
        pick_xyz_m: [from[0], from[1], 0.02],
        pick_top_z_m: 0.04,
        pick_yaw_rad: 0.0,
        place_xyz_m: [to[0], to[1], 0.02],
        place_yaw_rad: 0.0,
        held_height_m: 0.04,
        obstacle_top_z_m: 0.04,
        place_clearance_z_m: 0.0,
    }
}

fn plan(requests: &[PickPlaceRequest]) -> MotionPlan {
    plan_pick_places(&HOME_JOINTS, requests, &MotionSettings::default()).expect("requests are finite")
}

#[test]
fn an_action_runs_the_primitive_phases_in_order() {
    let plan = plan(&[cube("o1", [0.4, -0.2], [0.6, 0.25])]);
    let phases: Vec<Phase> = plan.steps.iter().map(|s| s.phase).collect();
    use Phase::*;
    let mut expected = vec![AbovePick, ApproachPick, DescendPick, Grip, Lift, AbovePlace];
    expected.extend([ApproachPlace, DescendPlace, Release, Retreat, Home]);
    let mut deduplicated = phases.clone();
    deduplicated.dedup(); // a joint move split at via poses repeats its phase
    assert_eq!(deduplicated, expected);
    let ActionOutcome::Planned { transit_z_m } = plan.actions[0].outcome else {
        panic!("planned")
    };
    // Nothing blocks the reach here: transit 0.25 m above the tallest top (0.04 m).
    assert!(
        (transit_z_m[0] - 0.29).abs() < 1e-9 && (transit_z_m[1] - 0.29).abs() < 1e-9,
        "{transit_z_m:?}"
    );
    for step in &plan.steps {
        if let StepKind::Straight {
            to_tip_m,
            speed_m_s,
            stops_on_contact,
            ..
        } = step.kind
        {
            if stops_on_contact {
                assert!(speed_m_s <= 0.05);
                // Guarded descents may reach 2 cm below the expected contact, the cup at the top face.
                assert!((to_tip_m[2] - 0.02).abs() < 1e-12);
            }
            if step.phase == Phase::Grip || step.phase == Phase::Lift {
                assert!((to_tip_m[0] - 0.4).abs() < 1e-12 && (to_tip_m[1] + 0.2).abs() < 1e-12);
            }
        }
    }
    assert!(validate(&plan).is_ok());
}

#[test]
fn the_tool_turns_by_the_yaw_between_pick_and_place() {
    let mut request = cube("o1", [0.45, 0.1], [0.55, -0.3]);
    request.pick_yaw_rad = 0.3;
    request.place_yaw_rad = 0.3 + 2.0 * PI - 1.0; // a turn of −1 rad, given the long way round
    let plan = validate(&plan(&[request])).expect("valid");
    let yaw_at = |phase: Phase| {
        let step = plan.steps().iter().find(|s| s.phase() == phase).expect("phase present");
        ToolPose::yaw_of(&forward_kinematics(&step.end_joints()).tip_in_world)
    };
    let turn = yaw_at(Phase::DescendPlace) - yaw_at(Phase::DescendPick);
    let wrapped = (turn + PI).rem_euclid(2.0 * PI) - PI;
    assert!((wrapped + 1.0).abs() < 1e-9, "turn {wrapped}");
}

#[test]
fn far_corners_get_lower_transit_heights() {
    // r = 0.90 m: the Ravens table corner; reachable with the tool down only up to about 0.145 m.
    let plan = plan(&[cube("o1", [0.75, 0.5], [0.5, 0.0])]);
    let ActionOutcome::Planned { transit_z_m } = plan.actions[0].outcome else {
        panic!("the corner is reachable low down")
    };
    assert!(transit_z_m[0] < 0.2 && transit_z_m[0] > 0.04 + 0.03, "{transit_z_m:?}");
    assert!((transit_z_m[1] - 0.29).abs() < 1e-9);
    assert!(validate(&plan).is_ok());
}

#[test]
fn unreachable_actions_get_no_motion_and_later_ones_still_run() {
    let plan = plan(&[
        cube("far", [0.79, 0.54], [0.5, 0.0]),
        cube("near", [0.4, 0.0], [0.5, 0.2]),
    ]);
    assert!(
        matches!(plan.actions[0].outcome, ActionOutcome::Unreachable { .. }),
        "{:?}",
        plan.actions[0]
    );
    assert!(matches!(plan.actions[1].outcome, ActionOutcome::Planned { .. }));
    assert!(plan.steps.iter().all(|s| s.action_idx != Some(0)));
    assert!(plan.steps.iter().any(|s| s.action_idx == Some(1)));
    assert!(validate(&plan).is_ok());
}

#[test]
fn non_finite_requests_are_errors_naming_the_field() {
    let mut request = cube("o1", [0.4, 0.0], [0.5, 0.2]);
    request.place_yaw_rad = f64::NAN;
    let err = plan_pick_places(&HOME_JOINTS, &[request], &MotionSettings::default()).unwrap_err();
    assert_eq!(
        err,
        PlanError::NotFinite {
            action_idx: Some(0),
            field: "place_yaw_rad"
        }
    );
    assert_eq!(err.to_string(), "request Some(0): place_yaw_rad is not finite");
}

#[test]
fn settings_the_validator_would_refuse_are_errors() {
    let request = cube("o1", [0.4, 0.0], [0.5, 0.2]);
    let fast = MotionSettings {
        guarded_speed_m_s: 0.08,
        ..MotionSettings::default()
    };
    let err = plan_pick_places(&HOME_JOINTS, std::slice::from_ref(&request), &fast).unwrap_err();
    assert_eq!(
        err,
        PlanError::BadSetting {
            field: "guarded_speed_m_s",
            value: 0.08,
            cap: 0.05
        }
    );
    let zero_gap = MotionSettings {
        approach_gap_m: 0.0,
        ..MotionSettings::default()
    };
    assert!(matches!(
        plan_pick_places(&HOME_JOINTS, &[request], &zero_gap),
        Err(PlanError::BadSetting {
            field: "approach_gap_m",
            ..
        })
    ));
}
