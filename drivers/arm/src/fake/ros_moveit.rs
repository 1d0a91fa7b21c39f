//! The fake's MoveIt services on its stand-in kinematics: `/compute_ik` (inside the reach, the yaw
//! nearest the seed's), `/compute_fk`, `/compute_cartesian_path` (straight legs timed at a nominal
//! speed, partial where the reach or a fault ends it), `/apply_planning_scene`, and the adapters'
//! gripper services; requests checked against rosbridge's schema first.

use nalgebra::Isometry3;
use serde_json::{Value, json};
use srem_robot::ToolPose;

use super::ros_world::{MAX_PATH_POINTS, NOMINAL_SPEED_M_S, World, grip, nearest_turn, tip_of, to_json, tool_base};
use crate::fake::ros_schema::{self, Field};
use crate::ros::adapter::Gripper;
use crate::ros::msgs::{
    Duration as RosDuration, GetCartesianPathRequest, GetCartesianPathResponse, GetPositionFKRequest,
    GetPositionFKResponse, GetPositionIKRequest, GetPositionIKResponse, Header, JointTrajectory, JointTrajectoryPoint,
    MoveItErrorCodes, Pose, PoseStamped, RobotState, RobotTrajectory, SetIoRequest, Time, VacuumGripperCtrlRequest,
    names, types,
};

/// Checks args and reads them into `T`, with rosbridge's words on failure.
fn read_args<T: serde::de::DeserializeOwned>(root: &str, args: &Value, schema: &Field) -> Result<T, String> {
    ros_schema::check(root, args, schema)?;
    serde_json::from_value(args.clone()).map_err(|e| format!("{root}: {e}"))
}

pub(in crate::fake) fn service_outcome(world: &World, service: &str, args: &Value) -> Result<Value, String> {
    let a = &world.adapter;
    let request = |ty: &str| format!("{ty}_Request");
    match service {
        names::COMPUTE_IK => {
            let req: GetPositionIKRequest =
                read_args(&request(types::GET_POSITION_IK), args, &ros_schema::GET_POSITION_IK)?;
            Ok(decorate_states(to_json(&compute_ik(world, &req))))
        }
        names::COMPUTE_FK => {
            let req: GetPositionFKRequest =
                read_args(&request(types::GET_POSITION_FK), args, &ros_schema::GET_POSITION_FK)?;
            Ok(to_json(&compute_fk(world, &req)))
        }
        names::COMPUTE_CARTESIAN_PATH => {
            let req: GetCartesianPathRequest = read_args(
                &request(types::GET_CARTESIAN_PATH),
                args,
                &ros_schema::GET_CARTESIAN_PATH,
            )?;
            Ok(decorate_states(to_json(&cartesian_path(world, &req))))
        }
        names::APPLY_PLANNING_SCENE => {
            ros_schema::check(
                &request(types::APPLY_PLANNING_SCENE),
                args,
                &ros_schema::APPLY_PLANNING_SCENE,
            )?;
            world
                .lock()
                .applied_scenes
                .push(args.get("scene").cloned().unwrap_or(Value::Null));
            Ok(json!({"success": true}))
        }
        _ => match &a.gripper {
            Gripper::UrSetIo { service: s, pin } if s == service => {
                let req: SetIoRequest = read_args(&request(types::UR_SET_IO), args, &ros_schema::SET_IO)?;
                if req.fun != SetIoRequest::FUN_SET_DIGITAL_OUT {
                    return Ok(json!({"success": false}));
                }
                if i16::from(req.pin) == i16::from(*pin) {
                    grip(world, req.state >= 0.5, false);
                }
                Ok(json!({"success": true}))
            }
            Gripper::XarmVacuum { service: s } if s == service => {
                let req: VacuumGripperCtrlRequest =
                    read_args(&request(types::XARM_VACUUM_GRIPPER), args, &ros_schema::VACUUM_GRIPPER)?;
                grip(world, req.on, false);
                Ok(json!({"ret": 0, "message": "set_vacuum_gripper, ret=0"}))
            }
            _ => Err(format!("Service {service} does not exist")),
        },
    }
}

/// Adds the fields every real `moveit_msgs/RobotState` has, so the client meets them.
fn decorate_states(mut v: Value) -> Value {
    for key in ["solution", "start_state"] {
        if let Some(state) = v.get_mut(key).and_then(Value::as_object_mut)
            && state.contains_key("joint_state")
        {
            state.insert(
                "multi_dof_joint_state".into(),
                json!({"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""}, "joint_names": [],
                       "transforms": [], "twist": [], "wrench": []}),
            );
            state.insert("attached_collision_objects".into(), json!([]));
        }
    }
    if let Some(t) = v.get_mut("solution").and_then(Value::as_object_mut)
        && t.contains_key("joint_trajectory")
    {
        t.insert(
            "multi_dof_joint_trajectory".into(),
            json!({"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""}, "joint_names": [], "points": []}),
        );
    }
    v
}

/// An error code unless group, link and frame are the adapter's.
fn check_names(world: &World, group: &str, link: &str, frame: &str) -> Option<i32> {
    let a = &world.adapter;
    if group != a.group {
        Some(MoveItErrorCodes::INVALID_GROUP_NAME)
    } else if !link.is_empty() && link != a.tip_link {
        Some(MoveItErrorCodes::INVALID_LINK_NAME)
    } else if !frame.is_empty() && frame != a.planning_frame {
        Some(MoveItErrorCodes::FRAME_TRANSFORM_FAILURE)
    } else {
        None
    }
}

fn failed_ik(val: i32) -> GetPositionIKResponse {
    GetPositionIKResponse {
        solution: RobotState::default(),
        error_code: MoveItErrorCodes { val },
    }
}

fn compute_ik(world: &World, req: &GetPositionIKRequest) -> GetPositionIKResponse {
    let r = &req.ik_request;
    if let Some(val) = check_names(world, &r.group_name, &r.ik_link_name, &r.pose_stamped.header.frame_id) {
        return failed_ik(val);
    }
    let Ok(pose) = r.pose_stamped.pose.to_isometry() else {
        return failed_ik(MoveItErrorCodes::NO_IK_SOLUTION);
    };
    let p = pose.translation.vector;
    if !world.reachable(&p) {
        return failed_ik(MoveItErrorCodes::NO_IK_SOLUTION);
    }
    // The yaw nearest the seed's, as a solver seeded there would find it.
    let current = world.lock().q.clone();
    let seed_yaw = world
        .joints_from(&r.robot_state.joint_state, &current)
        .map_or(current[3], |q| q[3]);
    let q = world.joints_of(p, nearest_turn(seed_yaw, ToolPose::yaw_of(&pose)));
    GetPositionIKResponse {
        solution: world.full_state(&q),
        error_code: MoveItErrorCodes {
            val: MoveItErrorCodes::SUCCESS,
        },
    }
}

fn compute_fk(world: &World, req: &GetPositionFKRequest) -> GetPositionFKResponse {
    let a = &world.adapter;
    let fail = |val| GetPositionFKResponse {
        error_code: MoveItErrorCodes { val },
        ..Default::default()
    };
    if !req.header.frame_id.is_empty() && req.header.frame_id != a.planning_frame {
        return fail(MoveItErrorCodes::FRAME_TRANSFORM_FAILURE);
    }
    let current = world.lock().q.clone();
    let Ok(q) = world.joints_from(&req.robot_state.joint_state, &current) else {
        return fail(MoveItErrorCodes::INVALID_ROBOT_STATE);
    };
    let mut poses = Vec::new();
    for link in &req.fk_link_names {
        let pose = if *link == a.tip_link {
            tool_base(&q)
        } else if *link == a.planning_frame {
            Isometry3::identity()
        } else {
            return fail(MoveItErrorCodes::INVALID_LINK_NAME);
        };
        poses.push(PoseStamped {
            header: Header {
                stamp: Some(world.stamp()),
                frame_id: a.planning_frame.clone(),
            },
            pose: Pose::from_isometry(&pose),
        });
    }
    GetPositionFKResponse {
        pose_stamped: poses,
        fk_link_names: req.fk_link_names.clone(),
        error_code: MoveItErrorCodes {
            val: MoveItErrorCodes::SUCCESS,
        },
    }
}

fn cartesian_path(world: &World, req: &GetCartesianPathRequest) -> GetCartesianPathResponse {
    let fail = |val| GetCartesianPathResponse {
        error_code: MoveItErrorCodes { val },
        ..Default::default()
    };
    if let Some(val) = check_names(world, &req.group_name, &req.link_name, &req.header.frame_id) {
        return fail(val);
    }
    if !(req.max_step.is_finite() && req.max_step > 0.0) {
        return fail(MoveItErrorCodes::INVALID_MOTION_PLAN);
    }
    let current = world.lock().q.clone();
    let Ok(start) = world.joints_from(&req.start_state.joint_state, &current) else {
        return fail(MoveItErrorCodes::INVALID_ROBOT_STATE);
    };
    let mut targets = vec![(tip_of(&start), start[3])];
    for w in &req.waypoints {
        let Ok(pose) = w.to_isometry() else {
            return fail(MoveItErrorCodes::INVALID_MOTION_PLAN);
        };
        let previous_yaw = targets.last().map_or(start[3], |t| t.1);
        targets.push((
            pose.translation.vector,
            nearest_turn(previous_yaw, ToolPose::yaw_of(&pose)),
        ));
    }
    let total_m: f64 = targets.windows(2).map(|w| (w[1].0 - w[0].0).norm()).sum();
    if total_m / req.max_step > MAX_PATH_POINTS as f64 {
        return fail(MoveItErrorCodes::INVALID_MOTION_PLAN);
    }
    let wanted = world
        .lock()
        .faults
        .cartesian_fraction
        .map_or(1.0, |f| f.clamp(0.0, 1.0));
    // Sample each leg in steps ≤ max_step (and ≤ 0.05 rad of yaw), timed at the nominal speed.
    let mut points = vec![(start.clone(), 0.0)];
    let (mut done_m, mut t_s, mut complete) = (0.0, 0.0, true);
    'legs: for w in targets.windows(2) {
        let ((a, yaw_a), (b, yaw_b)) = (w[0], w[1]);
        let length = (b - a).norm();
        let turn = yaw_b - yaw_a;
        let n = ((length / req.max_step).ceil() as usize)
            .max((turn.abs() / 0.05).ceil() as usize)
            .max(1);
        for k in 1..=n {
            let f = k as f64 / n as f64;
            let p = a.lerp(&b, f);
            let step_m = length / n as f64;
            if (total_m > 0.0 && done_m + step_m > wanted * total_m + 1e-9) || !world.reachable(&p) {
                complete = false;
                break 'legs;
            }
            done_m += step_m;
            t_s += (step_m / NOMINAL_SPEED_M_S)
                .max((turn.abs() / n as f64) / 0.5)
                .max(1e-3);
            points.push((world.joints_of(p, yaw_a + turn * f), t_s));
        }
    }
    let fraction = if complete {
        1.0
    } else if total_m > 0.0 {
        done_m / total_m
    } else {
        0.0
    };
    GetCartesianPathResponse {
        start_state: world.full_state(&start),
        solution: RobotTrajectory {
            joint_trajectory: timed_trajectory(world, &points),
        },
        fraction,
        error_code: MoveItErrorCodes {
            val: MoveItErrorCodes::SUCCESS,
        },
    }
}

/// Points with velocities and accelerations by central differences (zero at the ends).
fn timed_trajectory(world: &World, points: &[(Vec<f64>, f64)]) -> JointTrajectory {
    let n = points.len();
    let dofs = world.adapter.joint_names.len();
    let diff = |values: &[Vec<f64>], i: usize| -> Vec<f64> {
        if i == 0 || i + 1 >= n {
            return vec![0.0; dofs];
        }
        let dt = points[i + 1].1 - points[i - 1].1;
        (0..dofs).map(|j| (values[i + 1][j] - values[i - 1][j]) / dt).collect()
    };
    let positions: Vec<Vec<f64>> = points.iter().map(|(q, _)| q.clone()).collect();
    let velocities: Vec<Vec<f64>> = (0..n).map(|i| diff(&positions, i)).collect();
    JointTrajectory {
        header: Some(Header {
            stamp: Some(Time::default()),
            frame_id: world.adapter.planning_frame.clone(),
        }),
        joint_names: world.adapter.joint_names.clone(),
        points: (0..n)
            .map(|i| JointTrajectoryPoint {
                positions: positions[i].clone(),
                velocities: velocities[i].clone(),
                accelerations: diff(&velocities, i),
                time_from_start: RosDuration::from_secs_f64(points[i].1).unwrap_or_default(),
            })
            .collect(),
    }
}
