//! The way home after a Stop (issue 33): a Stop mid-step leaves the UR arm away from its recorded
//! home, so arming a plan is refused and says to press Move home; Move home is a preview of a
//! validated plan from where the arm is, armed and stepped like any other, a Stop during it stops
//! it, and once it has run the plan arms again. A ROS 2 arm keeps no recorded home and says so.
//! Every wait is bounded.

use std::time::Duration;

use srem_robot::HOME_JOINTS;

use super::{bounded, one_cube_scene, wait_for_progress};
use crate::driver::RunScope;
use crate::fake::Knobs;
use crate::fake::rig::{RosRig, UrRig};
use crate::ros::adapter::AdapterKind;
use crate::urscript::tcp_of_joints;

/// The fake in real time (a Stop 0.4 s into a step lands mid-move), its first plan stopped there.
async fn stopped_mid_step() -> UrRig {
    let mut rig = UrRig::start(Knobs::default()).await;
    let (_preview, token) = rig.arm_one_move("tab-a", true).await;
    let stop = rig.driver.stop_handle();
    let fake = rig.fake.clone();
    let stopper = tokio::spawn(async move {
        wait_for_progress(&fake, 1).await;
        tokio::time::sleep(Duration::from_millis(400)).await;
        stop.stop().await
    });
    assert!(rig.driver.run("tab-a", &token.token, RunScope::All).await.is_err());
    stopper.await.expect("the stopper ran").expect("the stop is confirmed");
    rig
}

/// How far the fake's tool is from the recorded home, metres.
fn off_home_m(rig: &UrRig) -> f64 {
    let home = tcp_of_joints(&HOME_JOINTS, rig.config.tool.tcp_length_m);
    (rig.fake.tcp_base().translation.vector - home.translation.vector).norm()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn after_a_stop_move_home_runs_a_validated_preview_and_the_plan_arms_again() {
    bounded(async {
        let mut rig = stopped_mid_step().await;
        assert!(off_home_m(&rig) > 0.01, "the Stop left the arm away from home");
        let preview = rig.preview_one_move("tab-a").await;
        let refused = rig.driver.arm("tab-a", &preview.digest, true, false).await;
        let why = format!("{:#}", refused.expect_err("armed away from home"));
        assert!(
            why.contains("arm at its recorded home") && why.contains("press Move home"),
            "{why}"
        );

        let home = rig
            .driver
            .preview_home(&one_cube_scene(), "tab-a")
            .await
            .expect("the way home previews");
        assert_eq!(home.programs.len(), 1, "one step home");
        let program = &home.programs[0];
        assert!(program.common.object_id.is_none() && program.script.contains("def srem_home"));
        assert!(
            !program.script.contains("set_standard_digital_out"),
            "the way home switches no suction"
        );
        assert!(program.from_pose_base.is_some(), "it starts where the arm is");
        let token = rig
            .driver
            .arm("tab-a", &home.digest, true, false)
            .await
            .expect("the way home arms");
        let sent_before = rig.fake.programs().len();
        rig.driver
            .run("tab-a", &token.token, RunScope::Step)
            .await
            .expect("the way home runs");
        assert_eq!(rig.fake.programs().len(), sent_before + 1);
        assert!(off_home_m(&rig) < 0.002, "home: {:.4} m off", off_home_m(&rig));
        assert!(rig.fake.violations().is_empty(), "{:?}", rig.fake.violations());

        let preview = rig.preview_one_move("tab-a").await;
        rig.driver
            .arm("tab-a", &preview.digest, true, false)
            .await
            .expect("after Move home the plan arms again");
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_stop_during_the_way_home_stops_it_and_nothing_more_is_sent() {
    bounded(async {
        let mut rig = stopped_mid_step().await;
        let home = rig
            .driver
            .preview_home(&one_cube_scene(), "tab-a")
            .await
            .expect("previews");
        let token = rig.driver.arm("tab-a", &home.digest, true, false).await.expect("arms");
        let sent_before = rig.fake.programs().len();
        let stop = rig.driver.stop_handle();
        let fake = rig.fake.clone();
        let stopper = tokio::spawn(async move {
            wait_for_progress(&fake, sent_before + 1).await;
            tokio::time::sleep(Duration::from_millis(200)).await;
            stop.stop().await
        });
        let run = rig.driver.run("tab-a", &token.token, RunScope::Step).await;
        assert!(run.is_err(), "the way home ran on after Stop");
        stopper.await.expect("the stopper ran").expect("confirmed");
        assert_eq!(rig.fake.programs().len(), sent_before + 1, "nothing after the Stop");
        assert!(off_home_m(&rig) > 0.002, "stopped on the way");
        assert!(
            rig.driver.run("tab-a", &token.token, RunScope::Step).await.is_err(),
            "the token is void"
        );
        assert_eq!(rig.fake.programs().len(), sent_before + 1);
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_ros_arm_has_no_recorded_home_and_says_what_to_do() {
    bounded(async {
        let mut rig = RosRig::start(AdapterKind::Ur, one_cube_scene()).await;
        let refused = rig.driver.preview_home(&one_cube_scene(), "tab-a").await;
        let why = format!("{:#}", refused.expect_err("a ROS arm has no recorded home"));
        assert!(
            why.contains("no recorded home") && why.contains("preview the plan again"),
            "{why}"
        );
        assert!(rig.fake.executed().is_empty(), "nothing was sent");
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn what_the_fake_ur_puts_down_rests_on_the_table() {
    bounded(async {
        let mut rig = UrRig::start(super::fast()).await;
        let (_preview, token) = rig.arm_one_move("tab-a", true).await;
        rig.driver
            .run("tab-a", &token.token, RunScope::All)
            .await
            .expect("runs");
        let o = &rig.fake.scene().objects[0];
        assert!(
            (o.position[2] - o.size[2] / 2.0).abs() < 1e-9,
            "o1 rests at z = {} (half its height is {})",
            o.position[2],
            o.size[2] / 2.0
        );
        assert!(
            (o.position[0] - 0.55).abs() < 0.01 && (o.position[1] - 0.1).abs() < 0.01,
            "{:?}",
            o.position
        );
    })
    .await;
}
