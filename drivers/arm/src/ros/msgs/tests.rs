//! The messages' golden JSON and their parsing of what Humble and Jazzy send.

use super::*;
use serde_json::json;

#[test]
fn durations_round_trip_and_refuse_nonsense() {
    let d = Duration::from_secs_f64(1.25).unwrap();
    assert_eq!(
        d,
        Duration {
            sec: 1,
            nanosec: 250_000_000
        }
    );
    assert!((d.secs_f64() - 1.25).abs() < 1e-12);
    let carry = Duration::from_secs_f64(1.999_999_999_9).unwrap();
    assert_eq!(carry, Duration { sec: 2, nanosec: 0 });
    assert_eq!(
        serde_json::to_value(d).unwrap(),
        json!({"sec": 1, "nanosec": 250000000})
    );
    for bad in [-0.1, f64::NAN, f64::INFINITY, 3e9] {
        assert!(Duration::from_secs_f64(bad).is_err(), "{bad}");
    }
}

#[test]
fn poses_convert_both_ways() {
    let iso = Isometry3::from_parts(
        Translation3::new(0.4, -0.1, 0.2),
        UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.3),
    );
    let back = Pose::from_isometry(&iso).to_isometry().unwrap();
    assert!((back.translation.vector - iso.translation.vector).norm() < 1e-12);
    assert!(back.rotation.angle_to(&iso.rotation) < 1e-12);
    let mut bad = Pose::default();
    bad.orientation.w = 0.0;
    assert!(bad.to_isometry().is_err());
    bad.orientation.w = f64::NAN;
    assert!(bad.to_isometry().is_err());
}

#[test]
fn ik_request_golden() {
    let names: Vec<String> = ["a", "b"].map(String::from).to_vec();
    let request = GetPositionIKRequest {
        ik_request: PositionIKRequest {
            group_name: "ur_manipulator".into(),
            robot_state: RobotState {
                joint_state: JointState::positions(&names, &[0.5, -1.0]),
                is_diff: false,
            },
            avoid_collisions: true,
            ik_link_name: "tool0".into(),
            pose_stamped: PoseStamped {
                header: Header::frame("base_link"),
                pose: Pose {
                    position: Point { x: 0.4, y: 0.0, z: 0.2 },
                    orientation: Quaternion {
                        x: 1.0,
                        y: 0.0,
                        z: 0.0,
                        w: 0.0,
                    },
                },
            },
            timeout: Duration::from_secs_f64(0.1).unwrap(),
        },
    };
    let value = serde_json::to_value(&request).unwrap();
    assert_eq!(
        value,
        json!({"ik_request": {
            "group_name": "ur_manipulator",
            "robot_state": {"joint_state": {"name": ["a", "b"], "position": [0.5, -1.0]}, "is_diff": false},
            "avoid_collisions": true,
            "ik_link_name": "tool0",
            "pose_stamped": {
                "header": {"frame_id": "base_link"},
                "pose": {
                    "position": {"x": 0.4, "y": 0.0, "z": 0.2},
                    "orientation": {"x": 1.0, "y": 0.0, "z": 0.0, "w": 0.0}
                }
            },
            "timeout": {"sec": 0, "nanosec": 100000000}
        }})
    );
    let back: GetPositionIKRequest = serde_json::from_value(value).unwrap();
    assert_eq!(back, request);
}

#[test]
fn fk_request_golden() {
    let request = GetPositionFKRequest {
        header: Header::frame("base_link"),
        fk_link_names: vec!["tool0".into()],
        robot_state: RobotState {
            joint_state: JointState::positions(&["j".to_string()], &[0.25]),
            is_diff: true,
        },
    };
    assert_eq!(
        serde_json::to_value(&request).unwrap(),
        json!({
            "header": {"frame_id": "base_link"},
            "fk_link_names": ["tool0"],
            "robot_state": {"joint_state": {"name": ["j"], "position": [0.25]}, "is_diff": true}
        })
    );
}

#[test]
fn cartesian_request_golden_has_only_common_fields() {
    let request = GetCartesianPathRequest {
        header: Header::frame("base_link"),
        start_state: RobotState::default(),
        group_name: "ur_manipulator".into(),
        link_name: "tool0".into(),
        waypoints: vec![Pose::default()],
        max_step: 0.005,
        jump_threshold: 5.0,
        avoid_collisions: true,
    };
    assert_eq!(
        serde_json::to_value(&request).unwrap(),
        json!({
            "header": {"frame_id": "base_link"},
            "start_state": {"joint_state": {"name": [], "position": []}, "is_diff": false},
            "group_name": "ur_manipulator",
            "link_name": "tool0",
            "waypoints": [{
                "position": {"x": 0.0, "y": 0.0, "z": 0.0},
                "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
            }],
            "max_step": 0.005,
            "jump_threshold": 5.0,
            "avoid_collisions": true
        })
    );
}

#[test]
fn execute_goal_golden() {
    let goal = ExecuteTrajectoryGoal {
        trajectory: RobotTrajectory {
            joint_trajectory: JointTrajectory {
                header: None,
                joint_names: vec!["j".into()],
                points: vec![JointTrajectoryPoint {
                    positions: vec![0.1],
                    velocities: vec![0.0],
                    accelerations: vec![],
                    time_from_start: Duration::from_secs_f64(0.5).unwrap(),
                }],
            },
        },
    };
    assert_eq!(
        serde_json::to_value(&goal).unwrap(),
        json!({"trajectory": {"joint_trajectory": {
            "joint_names": ["j"],
            "points": [{
                "positions": [0.1], "velocities": [0.0], "accelerations": [],
                "time_from_start": {"sec": 0, "nanosec": 500000000}
            }]
        }}})
    );
}

#[test]
fn gripper_messages_golden() {
    assert_eq!(
        serde_json::to_value(SetIoRequest::digital_out(3, true).unwrap()).unwrap(),
        json!({"fun": 1, "pin": 3, "state": 1.0})
    );
    assert!(SetIoRequest::digital_out(18, true).is_err());
    assert_eq!(
        serde_json::to_value(VacuumGripperCtrlRequest::switch(false)).unwrap(),
        json!({"on": false})
    );
    let full = VacuumGripperCtrlRequest {
        on: true,
        wait: Some(true),
        timeout: Some(2.0),
        delay_sec: Some(0.0),
    };
    assert_eq!(
        serde_json::to_value(full).unwrap(),
        json!({"on": true, "wait": true, "timeout": 2.0, "delay_sec": 0.0})
    );
    let grasp = FrankaGraspGoal {
        width: 0.04,
        epsilon: GraspEpsilon {
            inner: 0.005,
            outer: 0.005,
        },
        speed: 0.1,
        force: 20.0,
    };
    assert_eq!(
        serde_json::to_value(grasp).unwrap(),
        json!({"width": 0.04, "epsilon": {"inner": 0.005, "outer": 0.005}, "speed": 0.1, "force": 20.0})
    );
    assert_eq!(
        serde_json::to_value(FrankaMoveGoal {
            width: 0.08,
            speed: 0.1
        })
        .unwrap(),
        json!({"width": 0.08, "speed": 0.1})
    );
    assert_eq!(
        serde_json::to_value(GripperCommandGoal {
            command: GripperCommand {
                position: 0.0,
                max_effort: 40.0
            }
        })
        .unwrap(),
        json!({"command": {"position": 0.0, "max_effort": 40.0}})
    );
}

#[test]
fn responses_ignore_the_fields_not_modelled() {
    let ik: GetPositionIKResponse = serde_json::from_value(json!({
        "solution": {
            "joint_state": {
                "header": {"stamp": {"sec": 3, "nanosec": 4}, "frame_id": ""},
                "name": ["a"], "position": [0.5], "velocity": [], "effort": []
            },
            "multi_dof_joint_state": {
                "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""},
                "joint_names": [], "transforms": [], "twist": [], "wrench": []
            },
            "attached_collision_objects": [],
            "is_diff": false
        },
        "error_code": {"val": -31}
    }))
    .unwrap();
    assert_eq!(ik.error_code.val, MoveItErrorCodes::NO_IK_SOLUTION);
    assert_eq!(
        ik.solution.joint_state.positions_for(&["a".to_string()]).unwrap(),
        vec![0.5]
    );
    assert_eq!(
        ik.solution.joint_state.header.and_then(|h| h.stamp),
        Some(Time { sec: 3, nanosec: 4 })
    );
    assert!(ik.error_code.describe().starts_with("NO_IK_SOLUTION (-31)"));
    assert!(MoveItErrorCodes { val: 1 }.is_success());
    let state: JointState = serde_json::from_value(json!({"name": ["a"], "position": [1.0]})).unwrap();
    assert!(state.positions_for(&["b".to_string()]).is_err());
    let status: FrankaRobotState = serde_json::from_value(json!({"robot_mode": 2, "q": [0.0]})).unwrap();
    assert_eq!(status.robot_mode, 2);
}
