//! Loopback tests of the ROS 2 backend against the fake bridge: the happy path per adapter (the
//! fake's final scene satisfies the plan's terms), one test per fault switch (a clear message,
//! nothing sent after the fault, re-arming needs a fresh preview), and golden JSON of MoveIt's
//! requests and the trajectory goal. Every wait is bounded.

use std::sync::Arc;
use std::time::Duration;

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use srem_plan::{Object, Scene, Workspace};
use srem_robot::ValidatedPlan;
use tokio::time::timeout;

use super::adapter::{Adapter, AdapterKind};
use super::steps::RosStep;
use crate::driver::{ArmToken, Preview, RunScope};
use crate::fake::rig::RosRig;
use crate::fake::ros::{FakeRos, FakeRosConfig, RosFaults};
use crate::tests::{PlannedRun, arm_and_run_all, run_all_into_fault};

/// Every test ends within this.
const TEST_LIMIT: Duration = Duration::from_secs(90);

/// Runs `test` to its end; fails it when it takes longer than [`TEST_LIMIT`].
async fn bounded<T>(test: impl Future<Output = T>) -> T {
    timeout(TEST_LIMIT, test).await.expect("bounded")
}

/// The shared ROS rig ([`crate::fake::rig::RosRig`]) under the name these tests use.
type Rig = RosRig;

async fn rig(adapter: AdapterKind, scene: Scene) -> Rig {
    RosRig::start(adapter, scene).await
}

async fn rig_with(
    adapter: AdapterKind,
    scene: Scene,
    base_from_table: Isometry3<f64>,
    tweak: impl FnOnce(&mut FakeRosConfig),
) -> Rig {
    RosRig::start_with(adapter, scene, base_from_table, tweak).await
}

/// A cube turned 0.3 rad, so the gripper's yaw shows.
fn cube(id: &str, xy: [f64; 2], size_m: f64) -> Object {
    crate::fake::rig::cube_at(id, xy, size_m, 0.3)
}

fn one_cube_scene() -> Scene {
    Scene {
        version: 1,
        workspace: Workspace::default(),
        objects: vec![cube("o1", [0.45, -0.1], 0.04)],
    }
}

fn one_move_plan() -> ValidatedPlan {
    crate::fake::rig::move_plan(0.04, 0.3)
}

/// Plans an instruction on the default scene, runs it all on `adapter`'s fake, and checks the
/// fake's table against the plan's terms.
async fn happy_path(adapter: AdapterKind) {
    let run = PlannedRun::on_default_scene();
    // The xArm 6 reaches 0.70 m: it stands 12 cm nearer the table than the others, or the default
    // scene's far places are outside its envelope.
    let base_from_table = match adapter {
        AdapterKind::Xarm => Isometry3::from(Translation3::new(-0.12, 0.0, 0.0)),
        _ => Isometry3::identity(),
    };
    let mut rig = rig_with(adapter, run.scene.clone(), base_from_table, |_| {}).await;
    let preview = run.preview_on(&mut rig.driver).await;
    assert_eq!(rig.fake.executed().len(), 0, "a preview executed something");
    arm_and_run_all(&mut rig.driver, &preview.digest).await;
    run.assert_satisfied_by(&rig.fake.scene(), &format!("{adapter:?}"));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn happy_path_ur() {
    bounded(happy_path(AdapterKind::Ur)).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn happy_path_fr3() {
    bounded(happy_path(AdapterKind::Fr3)).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn happy_path_xarm() {
    bounded(happy_path(AdapterKind::Xarm)).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn happy_path_generic() {
    bounded(happy_path(AdapterKind::Generic)).await;
}

/// The preview of [`one_move_plan`] on [`one_cube_scene`] for `tab-a`, armed with "run all".
async fn armed(rig: &mut Rig) -> (Arc<Preview<RosStep>>, ArmToken) {
    let preview = rig
        .driver
        .preview(&one_move_plan(), &one_cube_scene(), "tab-a")
        .await
        .expect("preview");
    let token = rig
        .driver
        .arm("tab-a", &preview.digest, true, true)
        .await
        .expect("arms");
    (preview, token)
}

/// Why the preview of [`one_move_plan`] on `scene` for `tab-a` is refused, with every cause.
async fn preview_refusal(rig: &mut Rig, scene: &Scene) -> String {
    let refused = rig
        .driver
        .preview(&one_move_plan(), scene, "tab-a")
        .await
        .expect_err("refused");
    format!("{refused:#}")
}

/// Frames the client sent that could move the arm or its gripper.
fn moving_ops(fake: &FakeRos) -> usize {
    fake.received()
        .iter()
        .filter(|f| {
            let op = f["op"].as_str().unwrap_or("");
            op == "send_action_goal"
                || (op == "call_service" && !f["service"].as_str().is_some_and(|s| s.starts_with("/compute_")))
        })
        .count()
}

/// Starts the rig `rig`, arms the one-move plan, turns `faults` on once `after_ops` moving
/// operations were sent, runs all; the run fails with an error `names` accepts, nothing that moves
/// is sent after the failing operation, and re-arming needs a fresh preview. Bounded by
/// [`TEST_LIMIT`], the rig's start included.
async fn assert_fault_ends_the_run(
    rig: impl Future<Output = Rig>,
    after_ops: usize,
    faults: impl FnOnce(&mut RosFaults) + Send + 'static,
    names: impl Fn(&str) -> bool,
) {
    bounded(async { fault_ends_the_run(rig.await, after_ops, faults, names).await }).await;
}

async fn fault_ends_the_run(
    mut rig: Rig,
    after_ops: usize,
    faults: impl FnOnce(&mut RosFaults) + Send + 'static,
    names: impl Fn(&str) -> bool,
) {
    let (preview, token) = armed(&mut rig).await;
    let fake = rig.fake.clone();
    let mut faults = Some(faults);
    if after_ops == 0
        && let Some(f) = faults.take()
    {
        fake.set_faults(f);
    }
    let trigger = tokio::spawn(async move {
        while moving_ops(&fake) < after_ops {
            tokio::time::sleep(Duration::from_millis(1)).await;
        }
        if let Some(f) = faults {
            fake.set_faults(f);
        }
    });
    let err = run_all_into_fault(&mut rig.driver, &token.token, trigger).await;
    assert!(names(&err), "{err}");
    let sent = moving_ops(&rig.fake);
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert_eq!(moving_ops(&rig.fake), sent, "something was sent after the fault");
    assert!(rig.driver.run("tab-a", &token.token, RunScope::Step).await.is_err());
    let status = rig.driver.status().borrow().clone();
    assert!(status.fault.is_some() && !status.scene_known);
    assert!(
        rig.driver.arm("tab-a", &preview.digest, true, true).await.is_err(),
        "re-arming needs a fresh preview"
    );
}

/// The one-move plan's scene on `adapter`'s fake.
async fn one_cube_rig(adapter: AdapterKind) -> Rig {
    rig(adapter, one_cube_scene()).await
}

/// Motion in real time, so a status fault that shows after its stated age (0.5 s) meets a run still
/// in progress.
async fn real_time_rig(adapter: AdapterKind) -> Rig {
    rig_with(adapter, one_cube_scene(), Isometry3::identity(), |c| c.time_scale = 1.0).await
}

/// One test per fault switch, each by its name: `name: rig(adapter) after n, the switch, what the
/// error says;` runs [`assert_fault_ends_the_run`] on that rig with the switch turned on once `n`
/// moving operations were sent.
macro_rules! fault_tests {
    ($($name:ident: $rig:ident($adapter:ident) after $after_ops:literal, $faults:expr, $names:expr;)*) => {
        $(
            #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
            async fn $name() {
                assert_fault_ends_the_run($rig(AdapterKind::$adapter), $after_ops, $faults, $names).await;
            }
        )*
    };
}

fault_tests! {
    an_aborted_trajectory_ends_the_run: one_cube_rig(Ur) after 0,
        |f| f.execute_aborts = true,
        |e| e.contains("status 6");
    a_trajectory_that_never_answers_times_out: one_cube_rig(Fr3) after 1,
        |f| f.execute_never_answers = true,
        |e| e.contains("no feedback") || e.contains("timeout");
    a_rejected_goal_ends_the_run: one_cube_rig(Xarm) after 0,
        |f| f.reject_goals = true,
        |e| e.contains("execute_trajectory");
    stale_joint_states_cancel_the_goal: one_cube_rig(Generic) after 1,
        |f| f.stale_joint_states = true,
        |e| e.contains("/joint_states is");
    a_bridge_older_than_2_0_is_named: one_cube_rig(Ur) after 0,
        |f| f.old_bridge = true,
        |e| e.contains("rosbridge < 2.0");
    a_protective_stop_on_the_status_topic_ends_the_run: one_cube_rig(Ur) after 1,
        |f| f.status_fault = true,
        |e| e.contains("PROTECTIVE_STOP");
    // UR's mode topics come on change only: their node's io_states heartbeat going silent shows it.
    a_silent_ur_status_controller_ends_the_run: real_time_rig(Ur) after 1,
        |f| f.status_silent = true,
        |e| e.contains("/io_and_status_controller/io_states is silent for") && e.contains("may have died");
    a_silent_franka_state_topic_ends_the_run: real_time_rig(Fr3) after 1,
        |f| f.status_silent = true,
        |e| e.contains("robot mode on /franka_robot_state_broadcaster/robot_state is") && e.contains("(> 500 ms)");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_silent_status_topic_refuses_arming_and_ends_an_armed_state() {
    bounded(async {
        for adapter in [AdapterKind::Ur, AdapterKind::Xarm] {
            let mut rig = rig(adapter, one_cube_scene()).await;
            let preview = rig
                .driver
                .preview(&one_move_plan(), &one_cube_scene(), "tab-a")
                .await
                .expect("preview");
            rig.driver
                .arm("tab-a", &preview.digest, true, true)
                .await
                .expect("arms while the status is fresh");
            rig.fake.set_faults(|f| f.status_silent = true);
            // Past the largest stated age (xArm's 1 s).
            tokio::time::sleep(Duration::from_millis(1300)).await;
            rig.driver.poll().await;
            let status = rig.driver.status().borrow().clone();
            assert_eq!(status.armed_by, None, "{adapter}: a stale status left the arm armed");
            let err = format!(
                "{:#}",
                rig.driver
                    .arm("tab-a", &preview.digest, true, true)
                    .await
                    .expect_err("a stale status refuses arming")
            );
            assert!(err.contains("may have died"), "{adapter}: {err}");
            assert_eq!(moving_ops(&rig.fake), 0);
        }
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_readings_and_checks_name_the_modes_in_words() {
    bounded(async {
        let mut rig = rig(AdapterKind::Ur, one_cube_scene()).await;
        // The modes come once (on change only) soon after connecting.
        for _ in 0..50 {
            rig.driver.poll().await;
            let s = rig.driver.status().borrow().clone();
            if s.reading.safety_mode_name.is_some() && s.reading.robot_mode_name.is_some() {
                break;
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        let s = rig.driver.status().borrow().clone();
        assert_eq!(
            (s.reading.robot_mode, s.reading.robot_mode_name.as_deref()),
            (Some(7), Some("RUNNING"))
        );
        assert_eq!(
            (s.reading.safety_mode, s.reading.safety_mode_name.as_deref()),
            (Some(1), Some("NORMAL"))
        );
        let checks = rig.driver.checks(None).await;
        let details: Vec<&str> = checks
            .iter()
            .filter(|c| c.name == "robot status good")
            .map(|c| c.detail.as_str())
            .collect();
        assert_eq!(
            details,
            [
                "safety mode is 1 (NORMAL) on /io_and_status_controller/safety_mode",
                "robot mode is 7 (RUNNING) on /io_and_status_controller/robot_mode"
            ]
        );
        for c in &checks {
            assert!(
                !c.detail.contains("Some(") && !c.detail.contains("Ok(") && !c.detail.contains("Err("),
                "{}: {}",
                c.name,
                c.detail
            );
        }
    })
    .await;
}

/// The poses of the `/compute_ik` and `/compute_cartesian_path` requests the fake received,
/// planning frame.
fn poses_sent_to_moveit(fake: &FakeRos) -> Vec<[f64; 3]> {
    let xyz = |p: &serde_json::Value| {
        [
            p["position"]["x"].as_f64().unwrap_or(f64::NAN),
            p["position"]["y"].as_f64().unwrap_or(f64::NAN),
            p["position"]["z"].as_f64().unwrap_or(f64::NAN),
        ]
    };
    let mut out = Vec::new();
    for f in fake.received() {
        match f["service"].as_str() {
            Some("/compute_ik") => out.push(xyz(&f["args"]["ik_request"]["pose_stamped"]["pose"])),
            Some("/compute_cartesian_path") => {
                out.extend(f["args"]["waypoints"].as_array().into_iter().flatten().map(xyz));
            }
            _ => {}
        }
    }
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_calibration_below_the_base_plane_is_refused_at_the_preview() {
    bounded(async {
        // The table 10 cm below the base, and a MoveIt that solves there (no table collision
        // object): only the envelope stands between the plan and the arm.
        let below = Isometry3::from(Translation3::new(0.0, 0.0, -0.10));
        let mut rig = rig_with(AdapterKind::Ur, one_cube_scene(), below, |c| c.min_z_m = -0.5).await;
        let err = preview_refusal(&mut rig, &one_cube_scene()).await;
        assert!(err.contains("step 0 ("), "{err}");
        assert!(
            err.contains("the waypoint for /compute_ik and /compute_cartesian_path is outside the envelope"),
            "{err}"
        );
        assert!(
            err.contains("m in the base frame is below the envelope's floor z = -0.020 m"),
            "{err}"
        );
        let sent = poses_sent_to_moveit(&rig.fake);
        assert!(!sent.is_empty(), "the waypoints above the floor were asked");
        assert!(
            sent.iter().all(|p| p[2] >= -0.02),
            "a pose below the floor was sent to MoveIt: {sent:?}"
        );
        assert_eq!(moving_ops(&rig.fake), 0);
        assert!(rig.fake.executed().is_empty());
        assert!(
            rig.driver.arm("tab-a", "", true, true).await.is_err(),
            "no preview to arm"
        );
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_tilted_calibration_is_refused_at_the_preview() {
    bounded(async {
        // The table turned 5° about the x axis (> the default 3°); the fake's world agrees, so
        // the plan itself would run.
        let tilted = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 0.1),
            UnitQuaternion::from_euler_angles(5_f64.to_radians(), 0.0, 0.0),
        );
        let mut rig = rig_with(AdapterKind::Ur, one_cube_scene(), tilted, |_| {}).await;
        let err = preview_refusal(&mut rig, &one_cube_scene()).await;
        assert!(err.contains("the fitted table is tilted 5.0°"), "{err}");
        assert_eq!(poses_sent_to_moveit(&rig.fake), Vec::<[f64; 3]>::new());
        assert!(rig.fake.executed().is_empty());
        let checks = rig.driver.checks(None).await;
        let level = checks
            .iter()
            .find(|c| c.name == "calibration level and spread")
            .expect("a level check");
        assert!(!level.ok && level.detail.contains("(at most 3.0°)"), "{}", level.detail);
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_trajectory_through_the_arms_column_is_refused_at_the_preview() {
    bounded(async {
        // The base's axis stands at (0.5, 0) on the table: every waypoint of the one-move plan is
        // > 0.10 m from it, the straight path from the start to above the pick passes 7 cm from it.
        let shifted = Isometry3::from(Translation3::new(-0.5, 0.0, 0.0));
        let mut rig = rig_with(AdapterKind::Ur, one_cube_scene(), shifted, |c| {
            c.start_joints[0] = 0.2;
        })
        .await;
        let err = preview_refusal(&mut rig, &one_cube_scene()).await;
        assert!(
            err.contains("of the /execute_trajectory goal puts the tool outside the envelope"),
            "{err}"
        );
        assert!(err.contains("step 0 ("), "{err}");
        assert!(err.contains("inside the keep-out radius 0.100 m"), "{err}");
        assert_eq!(moving_ops(&rig.fake), 0);
        assert!(rig.fake.executed().is_empty());
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_partial_cartesian_path_is_refused_at_the_preview() {
    bounded(async {
        let mut rig = rig(AdapterKind::Ur, one_cube_scene()).await;
        rig.fake.set_faults(|f| f.cartesian_fraction = Some(0.8));
        let err = preview_refusal(&mut rig, &one_cube_scene()).await;
        assert!(err.contains("% of the straight segment (refused below 100 %)"), "{err}");
        assert_eq!(moving_ops(&rig.fake), 0);
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_object_too_wide_for_the_franka_hand_is_refused_at_the_preview() {
    bounded(async {
        let scene = Scene {
            objects: vec![cube("o1", [0.45, -0.1], 0.07)],
            ..one_cube_scene()
        };
        let mut rig = rig(AdapterKind::Fr3, scene.clone()).await;
        let err = preview_refusal(&mut rig, &scene).await;
        assert!(err.contains("the gripper opens 80 mm"), "{err}");
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn stop_cancels_the_goal_in_flight() {
    bounded(async {
        let mut rig = rig(AdapterKind::Ur, one_cube_scene()).await;
        let (_preview, token) = armed(&mut rig).await;
        let stop = rig.driver.stop_handle();
        let fake = rig.fake.clone();
        tokio::spawn(async move {
            while moving_ops(&fake) < 1 {
                tokio::time::sleep(Duration::from_millis(5)).await;
            }
            stop.stop().await.expect("stops");
        });
        let err = rig
            .driver
            .run("tab-a", &token.token, RunScope::All)
            .await
            .expect_err("stopped");
        assert!(format!("{err:#}").contains("stopped by the person"), "{err:#}");
        assert!(
            rig.fake.received().iter().any(|f| f["op"] == "cancel_action_goal"),
            "Stop sent no cancel_action_goal"
        );
    })
    .await;
}

#[test]
fn golden_moveit_requests() {
    use super::moveit::{cartesian_request, fk_request, ik_request};
    let adapter = Adapter::preset(AdapterKind::Ur);
    let pose = Isometry3::translation(0.5, -0.1, 0.2);
    let seed = [0.0, -1.57, 1.57, -1.57, -1.57, 0.0];
    expect_test::expect![[r#"
        {
          "ik_request": {
            "group_name": "ur_manipulator",
            "robot_state": {
              "joint_state": {
                "name": [
                  "shoulder_pan_joint",
                  "shoulder_lift_joint",
                  "elbow_joint",
                  "wrist_1_joint",
                  "wrist_2_joint",
                  "wrist_3_joint"
                ],
                "position": [
                  0.0,
                  -1.57,
                  1.57,
                  -1.57,
                  -1.57,
                  0.0
                ]
              },
              "is_diff": false
            },
            "avoid_collisions": true,
            "ik_link_name": "tool0",
            "pose_stamped": {
              "header": {
                "frame_id": "base_link"
              },
              "pose": {
                "position": {
                  "x": 0.5,
                  "y": -0.1,
                  "z": 0.2
                },
                "orientation": {
                  "x": 0.0,
                  "y": 0.0,
                  "z": 0.0,
                  "w": 1.0
                }
              }
            },
            "timeout": {
              "sec": 0,
              "nanosec": 200000000
            }
          }
        }"#]]
    .assert_eq(
        &serde_json::to_string_pretty(&ik_request(&adapter, &pose, &seed).expect("request")).unwrap_or_default(),
    );
    expect_test::expect![[r#"
        {
          "header": {
            "frame_id": "base_link"
          },
          "start_state": {
            "joint_state": {
              "name": [
                "shoulder_pan_joint",
                "shoulder_lift_joint",
                "elbow_joint",
                "wrist_1_joint",
                "wrist_2_joint",
                "wrist_3_joint"
              ],
              "position": [
                0.0,
                -1.57,
                1.57,
                -1.57,
                -1.57,
                0.0
              ]
            },
            "is_diff": false
          },
          "group_name": "ur_manipulator",
          "link_name": "tool0",
          "waypoints": [
            {
              "position": {
                "x": 0.5,
                "y": -0.1,
                "z": 0.2
              },
              "orientation": {
                "x": 0.0,
                "y": 0.0,
                "z": 0.0,
                "w": 1.0
              }
            }
          ],
          "max_step": 0.005,
          "jump_threshold": 2.0,
          "avoid_collisions": true
        }"#]]
    .assert_eq(&serde_json::to_string_pretty(&cartesian_request(&adapter, &seed, &pose)).unwrap_or_default());
    expect_test::expect![[r#"
        {
          "header": {
            "frame_id": "base_link"
          },
          "fk_link_names": [
            "tool0"
          ],
          "robot_state": {
            "joint_state": {
              "name": [
                "shoulder_pan_joint",
                "shoulder_lift_joint",
                "elbow_joint",
                "wrist_1_joint",
                "wrist_2_joint",
                "wrist_3_joint"
              ],
              "position": [
                0.0,
                -1.57,
                1.57,
                -1.57,
                -1.57,
                0.0
              ]
            },
            "is_diff": false
          }
        }"#]]
    .assert_eq(&serde_json::to_string_pretty(&fk_request(&adapter, &seed)).unwrap_or_default());
}
