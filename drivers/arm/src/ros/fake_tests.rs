//! The rosbridge client against the fake bridge on loopback: MoveIt's services, execution, every
//! fault switch as the client sees it, and a pick-and-place through each adapter's gripper. Every
//! wait is bounded.

use crate::fake::rig::cube;
use std::time::Duration;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use serde_json::{Value, json};
use srem_plan::{Scene, Workspace};
use srem_robot::ToolPose;
use tokio::time::{Instant, timeout};

use super::adapter::{Adapter, AdapterKind, Gripper};
use super::bridge::{ActionResult, Bridge, STATUS_ABORTED, STATUS_CANCELED, STATUS_SUCCEEDED, STATUS_UNKNOWN};
use super::msgs::{
    ExecuteTrajectoryGoal, FrankaGraspGoal, FrankaMoveGoal, GetCartesianPathRequest, GetCartesianPathResponse,
    GetPositionFKRequest, GetPositionFKResponse, GetPositionIKRequest, GetPositionIKResponse, GraspEpsilon,
    GripperCommand, GripperCommandGoal, Header, JointState, MoveItErrorCodes, Pose, PoseStamped, PositionIKRequest,
    RobotState, SetIoRequest, VacuumGripperCtrlRequest, names, types,
};
use crate::fake::ros::{FakeRos, FakeRosConfig};

const LIMIT: Duration = Duration::from_secs(30);

fn base_from_table() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(0.02, -0.01, 0.0),
        UnitQuaternion::from_euler_angles(0.0, 0.0, 0.05),
    )
}

fn to_base(table: [f64; 3]) -> Vector3<f64> {
    (base_from_table() * Point3::from(table)).coords
}

fn one_cube() -> Scene {
    Scene {
        version: 1,
        workspace: Workspace::default(),
        objects: vec![cube("o1", [0.45, -0.1])],
    }
}

struct Rig {
    fake: FakeRos,
    bridge: Bridge,
    adapter: Adapter,
}

async fn rig(kind: AdapterKind, scene: Scene, time_scale: f64) -> Rig {
    let mut config = FakeRosConfig::loopback(kind, scene, base_from_table());
    config.time_scale = time_scale;
    config.joint_state_period = Duration::from_millis(20);
    let fake = timeout(LIMIT, FakeRos::start(config)).await.unwrap().unwrap();
    let url = format!("ws://127.0.0.1:{}", fake.port);
    let bridge = timeout(LIMIT, Bridge::connect(&url, LIMIT)).await.unwrap().unwrap();
    Rig {
        fake,
        bridge,
        adapter: Adapter::preset(kind),
    }
}

fn down_at(tip: Vector3<f64>) -> Pose {
    Pose::from_isometry(
        &ToolPose {
            tip_m: Point3::from(tip),
            yaw_rad: 0.0,
        }
        .to_isometry(),
    )
}

impl Rig {
    async fn call(&self, service: &str, args: Value) -> crate::error::Result<Value> {
        timeout(LIMIT, self.bridge.call_service(service, args, LIMIT))
            .await
            .map_err(|_| crate::error::ArmError::fault(format!("{service} did not answer in time")))?
    }

    fn here(&self) -> RobotState {
        RobotState {
            joint_state: JointState::positions(&self.adapter.joint_names, &self.fake.joints()),
            is_diff: false,
        }
    }

    async fn ik(&self, tip: Vector3<f64>) -> GetPositionIKResponse {
        let request = GetPositionIKRequest {
            ik_request: PositionIKRequest {
                group_name: self.adapter.group.clone(),
                robot_state: self.here(),
                avoid_collisions: true,
                ik_link_name: self.adapter.tip_link.clone(),
                pose_stamped: PoseStamped {
                    header: Header::frame(&self.adapter.planning_frame),
                    pose: down_at(tip),
                },
                timeout: super::msgs::Duration::from_secs_f64(0.1).unwrap(),
            },
        };
        let v = self
            .call(names::COMPUTE_IK, serde_json::to_value(&request).unwrap())
            .await
            .unwrap();
        serde_json::from_value(v).unwrap()
    }

    async fn path(&self, to: &[Vector3<f64>], max_step_m: f64) -> GetCartesianPathResponse {
        let request = GetCartesianPathRequest {
            header: Header::frame(&self.adapter.planning_frame),
            start_state: self.here(),
            group_name: self.adapter.group.clone(),
            link_name: self.adapter.tip_link.clone(),
            waypoints: to.iter().map(|p| down_at(*p)).collect(),
            max_step: max_step_m,
            jump_threshold: 5.0,
            avoid_collisions: true,
        };
        let v = self
            .call(names::COMPUTE_CARTESIAN_PATH, serde_json::to_value(&request).unwrap())
            .await
            .unwrap();
        serde_json::from_value(v).unwrap()
    }

    async fn execute(&self, path: &GetCartesianPathResponse) -> super::bridge::ActionGoal {
        let goal = ExecuteTrajectoryGoal {
            trajectory: path.solution.clone(),
        };
        self.bridge
            .send_action_goal(
                names::EXECUTE_TRAJECTORY,
                types::EXECUTE_TRAJECTORY,
                serde_json::to_value(&goal).unwrap(),
            )
            .await
            .unwrap()
    }

    /// A straight move of the tip to `to` (base frame), to its end.
    async fn move_to(&self, to: Vector3<f64>) -> ActionResult {
        let path = self.path(&[to], 0.01).await;
        assert_eq!(path.fraction, 1.0);
        let goal = self.execute(&path).await;
        timeout(LIMIT, goal.result).await.unwrap().unwrap()
    }

    /// Closes or opens the adapter's gripper through its own service or action.
    async fn gripper(&self, close: bool) {
        match &self.adapter.gripper {
            Gripper::UrSetIo { service, pin } => {
                let args = serde_json::to_value(SetIoRequest::digital_out(*pin, close).unwrap()).unwrap();
                assert_eq!(self.call(service, args).await.unwrap(), json!({"success": true}));
            }
            Gripper::XarmVacuum { service } => {
                let args = serde_json::to_value(VacuumGripperCtrlRequest::switch(close)).unwrap();
                assert_eq!(self.call(service, args).await.unwrap()["ret"], 0);
            }
            Gripper::FrankaHand {
                grasp_action,
                move_action,
            } => {
                let goal = if close {
                    let grasp = FrankaGraspGoal {
                        width: 0.05,
                        epsilon: GraspEpsilon {
                            inner: 0.005,
                            outer: 0.005,
                        },
                        speed: 0.1,
                        force: 20.0,
                    };
                    self.bridge
                        .send_action_goal(grasp_action, types::FRANKA_GRASP, serde_json::to_value(grasp).unwrap())
                        .await
                } else {
                    let open = FrankaMoveGoal {
                        width: 0.08,
                        speed: 0.1,
                    };
                    self.bridge
                        .send_action_goal(move_action, types::FRANKA_MOVE, serde_json::to_value(open).unwrap())
                        .await
                };
                let result = timeout(LIMIT, goal.unwrap().result).await.unwrap().unwrap();
                assert!(result.succeeded(), "{result:?}");
                assert_eq!(result.values["success"], true);
            }
            Gripper::GripperCommand {
                action,
                closed_position,
                open_position,
                max_effort,
            } => {
                let goal = GripperCommandGoal {
                    command: GripperCommand {
                        position: if close { *closed_position } else { *open_position },
                        max_effort: *max_effort,
                    },
                };
                let goal = self
                    .bridge
                    .send_action_goal(action, types::GRIPPER_COMMAND, serde_json::to_value(goal).unwrap())
                    .await
                    .unwrap();
                let result = timeout(LIMIT, goal.result).await.unwrap().unwrap();
                assert!(result.succeeded(), "{result:?}");
            }
        }
    }
}

fn close_to(a: [f64; 3], b: Vector3<f64>, tolerance_m: f64) -> bool {
    (Vector3::from(a) - b).norm() <= tolerance_m
}

#[tokio::test]
async fn ik_solves_inside_the_reach_and_fk_inverts_it() {
    let r = rig(AdapterKind::Ur, Scene::empty(), 50.0).await;
    let p = Vector3::new(0.5, -0.2, 0.1);
    let ik = r.ik(p).await;
    assert!(ik.error_code.is_success(), "{}", ik.error_code.describe());
    let q = ik.solution.joint_state.positions_for(&r.adapter.joint_names).unwrap();
    assert_eq!(&q[..3], &[0.5, -0.2, 0.1]);
    let fk = GetPositionFKRequest {
        header: Header::frame(&r.adapter.planning_frame),
        fk_link_names: vec![r.adapter.tip_link.clone()],
        robot_state: ik.solution.clone(),
    };
    let v = r
        .call(names::COMPUTE_FK, serde_json::to_value(&fk).unwrap())
        .await
        .unwrap();
    let fk: GetPositionFKResponse = serde_json::from_value(v).unwrap();
    let pose = fk.pose_stamped[0].pose.to_isometry().unwrap();
    assert!((pose.translation.vector - p).norm() < 1e-9);
    assert!((pose.rotation * Vector3::z()).z < -0.999, "the tool points down");
    let far = r.ik(Vector3::new(0.9, 0.0, 0.1)).await;
    assert_eq!(far.error_code.val, MoveItErrorCodes::NO_IK_SOLUTION);
    let below = r.ik(Vector3::new(0.4, 0.0, -0.01)).await;
    assert_eq!(below.error_code.val, MoveItErrorCodes::NO_IK_SOLUTION);
}

#[tokio::test]
async fn a_cartesian_path_is_straight_complete_and_timed() {
    let r = rig(AdapterKind::Fr3, Scene::empty(), 50.0).await;
    let start = Vector3::from(r.fake.tip_in_base());
    let end = start + Vector3::new(0.1, 0.05, -0.2);
    let path = r.path(&[end], 0.01).await;
    assert_eq!(path.fraction, 1.0);
    assert!(path.error_code.is_success());
    let t = &path.solution.joint_trajectory;
    assert_eq!(t.joint_names, r.adapter.joint_names);
    let tips: Vec<Vector3<f64>> = t
        .points
        .iter()
        .map(|p| Vector3::new(p.positions[0], p.positions[1], p.positions[2]))
        .collect();
    assert!((tips[0] - start).norm() < 1e-12 && (tips[tips.len() - 1] - end).norm() < 1e-12);
    let along = (end - start).normalize();
    for w in tips.windows(2) {
        assert!((w[1] - w[0]).norm() <= 0.01 + 1e-12);
        assert!((w[1] - w[0]).normalize().dot(&along) > 1.0 - 1e-9, "straight");
    }
    for w in t.points.windows(2) {
        assert!(w[1].time_from_start.secs_f64() > w[0].time_from_start.secs_f64());
    }
    let total_s = t.points[t.points.len() - 1].time_from_start.secs_f64();
    assert!(
        (total_s - (end - start).norm() / 0.1).abs() < 1e-3,
        "timed at 0.1 m/s: {total_s}"
    );
    // Out of reach part of the way: a partial path.
    let partial = r.path(&[Vector3::new(0.95, 0.0, 0.3)], 0.01).await;
    assert!(partial.fraction > 0.5 && partial.fraction < 1.0, "{}", partial.fraction);
}

#[tokio::test]
async fn execution_moves_the_tip_and_succeeds() {
    let r = rig(AdapterKind::Xarm, Scene::empty(), 50.0).await;
    let target = Vector3::new(0.4, 0.1, 0.2);
    let path = r.path(&[target], 0.01).await;
    let mut goal = r.execute(&path).await;
    let feedback = timeout(LIMIT, goal.feedback.recv()).await.unwrap().unwrap();
    assert_eq!(feedback, json!({"state": "MONITOR"}));
    let result = timeout(LIMIT, goal.result).await.unwrap().unwrap();
    assert_eq!(result.status, STATUS_SUCCEEDED);
    assert_eq!(result.values, json!({"error_code": {"val": 1}}));
    assert!(close_to(r.fake.tip_in_base(), target, 1e-9));
    assert_eq!(r.fake.executed(), vec![path.solution]);
    // A trajectory that starts elsewhere than the robot is refused as MoveIt refuses it.
    let stale = r.path(&[Vector3::new(0.3, 0.0, 0.3)], 0.01).await;
    r.move_to(Vector3::new(0.35, 0.0, 0.2)).await;
    let goal = r.execute(&stale).await;
    let result = timeout(LIMIT, goal.result).await.unwrap().unwrap();
    assert_eq!(result.status, STATUS_ABORTED);
    assert_eq!(result.values["error_code"]["val"], MoveItErrorCodes::CONTROL_FAILED);
}

#[tokio::test]
async fn cancel_stops_the_move_with_canceled() {
    let r = rig(AdapterKind::Ur, Scene::empty(), 1.0).await;
    let start = Vector3::from(r.fake.tip_in_base());
    let path = r.path(&[start + Vector3::new(0.0, 0.3, 0.0)], 0.01).await;
    let mut goal = r.execute(&path).await;
    timeout(LIMIT, goal.feedback.recv()).await.unwrap().unwrap();
    tokio::time::sleep(Duration::from_millis(200)).await;
    r.bridge
        .cancel_action_goal(names::EXECUTE_TRAJECTORY, &goal.id)
        .await
        .unwrap();
    let result = timeout(LIMIT, goal.result).await.unwrap().unwrap();
    assert_eq!(result.status, STATUS_CANCELED);
    let moved = (Vector3::from(r.fake.tip_in_base()) - start).norm();
    assert!(moved > 0.0 && moved < 0.2, "stopped part of the way: {moved}");
}

#[tokio::test]
async fn each_fault_is_seen_by_the_client() {
    let r = rig(AdapterKind::Ur, Scene::empty(), 50.0).await;
    let start = Vector3::from(r.fake.tip_in_base());
    let target = start + Vector3::new(0.05, 0.0, -0.1);

    r.fake.set_faults(|f| f.execute_aborts = true);
    let goal = r.execute(&r.path(&[target], 0.01).await).await;
    let result = timeout(LIMIT, goal.result).await.unwrap().unwrap();
    assert_eq!((result.status, result.result), (STATUS_ABORTED, true));
    assert!(!result.succeeded());
    assert_eq!(result.values["error_code"]["val"], MoveItErrorCodes::CONTROL_FAILED);

    r.fake.set_faults(|f| *f = Default::default());
    r.fake.set_faults(|f| f.reject_goals = true);
    let goal = r.execute(&r.path(&[target], 0.01).await).await;
    let result = timeout(LIMIT, goal.result).await.unwrap().unwrap();
    assert_eq!(result.status, STATUS_UNKNOWN);
    assert!(!result.result);
    assert_eq!(result.values, json!("Action goal was rejected"));

    r.fake.set_faults(|f| *f = Default::default());
    r.fake.set_faults(|f| f.execute_never_answers = true);
    let mut goal = r.execute(&r.path(&[target], 0.01).await).await;
    timeout(LIMIT, goal.feedback.recv()).await.unwrap().unwrap();
    r.bridge
        .cancel_action_goal(names::EXECUTE_TRAJECTORY, &goal.id)
        .await
        .unwrap();
    assert!(
        timeout(Duration::from_millis(400), &mut goal.result).await.is_err(),
        "no answer"
    );

    r.fake.set_faults(|f| *f = Default::default());
    r.fake.set_faults(|f| f.old_bridge = true);
    let sent = r.fake.received().len();
    let goal = r.execute(&r.path(&[target], 0.01).await).await;
    assert!(
        timeout(Duration::from_millis(400), goal.result).await.is_err(),
        "no answer"
    );
    let received = r.fake.received();
    assert_eq!(
        received.len(),
        sent + 2,
        "the path call and the goal reached the bridge"
    );
    assert_eq!(received[sent + 1]["op"], "send_action_goal");
    assert!(r.bridge.closed().is_none());

    r.fake.set_faults(|f| *f = Default::default());
    r.fake.set_faults(|f| f.cartesian_fraction = Some(0.5));
    let half = r.path(&[target], 0.01).await;
    assert!((half.fraction - 0.5).abs() < 1e-9, "{}", half.fraction);
    let last = &half.solution.joint_trajectory.points.last().unwrap().positions;
    assert!((Vector3::new(last[0], last[1], last[2]) - (start + target) / 2.0).norm() < 1e-9);

    r.fake.set_faults(|f| *f = Default::default());
    r.fake.set_faults(|f| f.abort_after_s = Some(0.3));
    let goal = r.execute(&r.path(&[target], 0.01).await).await;
    let result = timeout(LIMIT, goal.result).await.unwrap().unwrap();
    assert_eq!(result.status, STATUS_ABORTED);
    let moved = (Vector3::from(r.fake.tip_in_base()) - start).norm();
    assert!((moved - 0.03).abs() < 1e-9, "stopped 0.3 s in, at 0.1 m/s: {moved}");
    assert!(r.fake.executed().len() >= 3);
}

#[tokio::test]
async fn status_faults_show_on_the_status_topic_and_abort_moves() {
    let r = rig(AdapterKind::Ur, Scene::empty(), 50.0).await;
    let safety = &r.adapter.status_topics[0];
    let mut sub = r.bridge.subscribe(&safety.topic, &safety.msg_type, 0).await.unwrap();
    timeout(LIMIT, sub.latest.wait_for(Option::is_some))
        .await
        .unwrap()
        .unwrap();
    let ok = sub.latest.borrow().clone().unwrap().0;
    assert_eq!(safety.read(&ok), Some(1));
    r.fake.set_faults(|f| f.status_fault = true);
    timeout(
        LIMIT,
        sub.latest
            .wait_for(|m| m.as_ref().and_then(|(v, _)| safety.read(v)) == Some(3)),
    )
    .await
    .unwrap()
    .unwrap();
    let start = Vector3::from(r.fake.tip_in_base());
    let result = r.move_to(start + Vector3::new(0.0, 0.0, -0.05)).await;
    assert_eq!(result.status, STATUS_ABORTED);
    assert!(close_to(r.fake.tip_in_base(), start, 1e-9));
}

#[tokio::test]
async fn stale_joint_states_stop_advancing() {
    let r = rig(AdapterKind::Generic, Scene::empty(), 50.0).await;
    let mut sub = r
        .bridge
        .subscribe(names::JOINT_STATES, types::JOINT_STATE, 0)
        .await
        .unwrap();
    for _ in 0..2 {
        timeout(LIMIT, sub.latest.changed()).await.unwrap().unwrap();
    }
    let (msg, _) = sub.latest.borrow().clone().unwrap();
    let state: JointState = serde_json::from_value(msg).unwrap();
    assert_eq!(state.positions_for(&r.adapter.joint_names).unwrap(), r.fake.joints());
    assert!(state.header.and_then(|h| h.stamp).is_some());
    r.fake.set_faults(|f| f.stale_joint_states = true);
    tokio::time::sleep(Duration::from_millis(100)).await;
    let before = sub.latest.borrow().as_ref().map(|(_, at)| *at);
    tokio::time::sleep(Duration::from_millis(300)).await;
    let after = sub.latest.borrow().as_ref().map(|(_, at)| *at);
    assert_eq!(before, after, "no message for 300 ms");
    assert!(Instant::now().duration_since(after.unwrap()) >= Duration::from_millis(300));
}

#[tokio::test]
async fn refusals_read_like_rosbridge() {
    let r = rig(AdapterKind::Ur, Scene::empty(), 50.0).await;
    let e = r.call("/nope", json!({})).await.unwrap_err();
    assert_eq!(
        e.to_string(),
        "rosbridge: call_service /nope failed: Service /nope does not exist"
    );
    let mut jazzy_only = serde_json::to_value(GetCartesianPathRequest {
        header: Header::frame("base_link"),
        start_state: r.here(),
        group_name: r.adapter.group.clone(),
        link_name: r.adapter.tip_link.clone(),
        waypoints: vec![],
        max_step: 0.01,
        jump_threshold: 5.0,
        avoid_collisions: true,
    })
    .unwrap();
    jazzy_only["max_cartesian_speed"] = json!(0.1);
    let e = r.call(names::COMPUTE_CARTESIAN_PATH, jazzy_only).await.unwrap_err();
    assert!(
        e.to_string().contains("does not have a field max_cartesian_speed"),
        "{e}"
    );
    let e = r
        .call(
            "/io_and_status_controller/set_io",
            json!({"fun": 1, "pin": 0.0, "state": 1}),
        )
        .await
        .unwrap_err();
    assert!(e.to_string().contains("requires a int for field pin"), "{e}");
    let goal = r
        .bridge
        .send_action_goal("/move_action", "moveit_msgs/action/MoveGroup", json!({}))
        .await
        .unwrap();
    let result = timeout(LIMIT, goal.result).await.unwrap().unwrap();
    assert_eq!(
        (result.status, result.values),
        (STATUS_UNKNOWN, json!("No action server available"))
    );
}

#[tokio::test]
async fn a_goal_blocks_the_connection_like_rosbridges_default() {
    let r = rig(AdapterKind::Ur, Scene::empty(), 1.0).await;
    r.fake.set_faults(|f| f.goals_block_incoming = true);
    let start = Vector3::from(r.fake.tip_in_base());
    let path = r.path(&[start + Vector3::new(0.0, 0.03, 0.0)], 0.01).await;
    let goal = r.execute(&path).await;
    let asked = Instant::now();
    r.ik(start).await;
    assert!(
        asked.elapsed() >= Duration::from_millis(200),
        "the IK call waited for the move"
    );
    let result = timeout(LIMIT, goal.result).await.unwrap().unwrap();
    assert!(result.succeeded());
}

/// Picks the cube and places it 0.2 m away through the adapter's own gripper op.
async fn pick_and_place(kind: AdapterKind) {
    let r = rig(kind, one_cube(), 50.0).await;
    let fingers = matches!(kind, AdapterKind::Fr3 | AdapterKind::Generic);
    let grip_z = if fingers { 0.025 } else { 0.047 };
    let (pick, place) = ([0.45, -0.1], [0.6, 0.15]);
    for (xy, close) in [(pick, true), (place, false)] {
        for step in [to_base([xy[0], xy[1], 0.15]), to_base([xy[0], xy[1], grip_z])] {
            assert!(r.move_to(step).await.succeeded());
        }
        r.gripper(close).await;
        assert!(r.move_to(to_base([xy[0], xy[1], 0.15])).await.succeeded());
        if close {
            let held = &r.fake.scene().objects[0];
            assert!(
                held.position[2] > 0.1,
                "{kind}: the cube rose with the tip: {:?}",
                held.position
            );
        }
    }
    let o = &r.fake.scene().objects[0];
    assert!(
        (o.position[0] - place[0]).abs() < 1e-6 && (o.position[1] - place[1]).abs() < 1e-6,
        "{kind}: released at {:?}",
        o.position
    );
    assert!((o.position[2] - 0.025).abs() < 1e-9, "{kind}: resting on the table");
    let log = r.fake.gripper_log();
    assert_eq!(log.iter().map(|(c, _)| *c).collect::<Vec<_>>(), vec![true, false]);
    assert!((log[0].1[2] - grip_z).abs() < 1e-9);
}

#[tokio::test]
async fn pick_and_place_through_ur_set_io() {
    pick_and_place(AdapterKind::Ur).await;
}

#[tokio::test]
async fn pick_and_place_through_the_franka_hand() {
    pick_and_place(AdapterKind::Fr3).await;
}

#[tokio::test]
async fn pick_and_place_through_the_xarm_vacuum() {
    pick_and_place(AdapterKind::Xarm).await;
}

#[tokio::test]
async fn pick_and_place_through_gripper_command() {
    pick_and_place(AdapterKind::Generic).await;
}

#[tokio::test]
async fn a_franka_grasp_of_the_wrong_width_fails_and_holds_nothing() {
    let r = rig(AdapterKind::Fr3, one_cube(), 50.0).await;
    assert!(r.move_to(to_base([0.45, -0.1, 0.025])).await.succeeded());
    let grasp = FrankaGraspGoal {
        width: 0.02,
        epsilon: GraspEpsilon {
            inner: 0.005,
            outer: 0.005,
        },
        speed: 0.1,
        force: 20.0,
    };
    let goal = r
        .bridge
        .send_action_goal(
            "/franka_gripper/grasp",
            types::FRANKA_GRASP,
            serde_json::to_value(grasp).unwrap(),
        )
        .await
        .unwrap();
    let result = timeout(LIMIT, goal.result).await.unwrap().unwrap();
    assert_eq!(result.status, STATUS_ABORTED);
    assert_eq!(result.values["success"], false);
    assert!(r.move_to(to_base([0.45, -0.1, 0.15])).await.succeeded());
    assert_eq!(r.fake.scene().objects[0].position, [0.45, -0.1, 0.025]);
}

#[tokio::test]
async fn the_fake_binds_loopback_only() {
    let mut config = FakeRosConfig::loopback(AdapterKind::Ur, Scene::empty(), Isometry3::identity());
    config.host = "0.0.0.0".parse().unwrap();
    assert!(FakeRos::start(config).await.is_err());
}
