//! `srem arm run`'s Ctrl-C / SIGTERM (the arm stopped, nothing more sent) and `srem arm check`'s
//! wait for telemetry, words and verdict, against the fake UR controller. Every wait is bounded.

use std::time::Duration;

use srem_arm::fake::Knobs;
use srem_arm::fake::rig::{UrRig, fast, one_cube_scene, one_move_plan, wait_for_progress};
use srem_arm::ur::STOP_NOT_CONFIRMED;
use tokio::time::timeout;

use super::{Ask, RunAsked, check_report, preview_and_run};

/// Every test ends within this.
const TEST_LIMIT: Duration = Duration::from_secs(60);

/// Answers every question yes.
fn yes() -> Ask {
    Box::new(|_| Box::pin(async { Ok(true) }))
}

/// `srem arm run` of the one-move plan on `rig`, answering yes, with a shutdown `signal` once the
/// first program runs: the command's error, which a shutdown must give.
async fn run_until_shutdown(rig: &mut UrRig, asked: RunAsked, signal: &'static str) -> String {
    let fake = rig.fake.clone();
    let shutdown = async move {
        wait_for_progress(&fake, 1).await;
        signal
    };
    let err = preview_and_run(
        &mut rig.driver,
        &one_move_plan(),
        &one_cube_scene(),
        asked,
        shutdown,
        &mut yes(),
    )
    .await
    .expect_err("a shutdown ends the command with an error");
    format!("{err:#}")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_shutdown_signal_mid_step_stops_the_arm_and_sends_nothing_more() {
    timeout(TEST_LIMIT, async {
        let mut rig = UrRig::start(Knobs::default()).await;
        let asked = RunAsked {
            step: Some(2),
            all: false,
        };
        let err = run_until_shutdown(&mut rig, asked, "Ctrl-C").await;
        assert!(err.contains("Ctrl-C") && err.contains("stop confirmed"), "{err}");
        assert!(
            rig.fake.dashboard_commands().iter().any(|c| c == "stop"),
            "the fake never received `stop`"
        );
        tokio::time::sleep(Duration::from_millis(200)).await;
        assert_eq!(rig.fake.programs().len(), 1, "a program was sent after the shutdown");
        let status = rig.driver.status().borrow().clone();
        assert!(status.armed_by.is_none() && !status.scene_known, "{status:?}");
    })
    .await
    .expect("bounded");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_shutdown_whose_stop_is_not_confirmed_says_so() {
    timeout(TEST_LIMIT, async {
        let mut rig = UrRig::start(Knobs {
            playing_after_stop: true,
            ..Knobs::default()
        })
        .await;
        let asked = RunAsked { step: None, all: true };
        let err = run_until_shutdown(&mut rig, asked, "SIGTERM").await;
        assert!(err.contains("SIGTERM") && err.contains(STOP_NOT_CONFIRMED), "{err}");
    })
    .await
    .expect("bounded");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn arm_check_waits_for_telemetry_names_modes_in_words_and_gives_a_verdict() {
    timeout(TEST_LIMIT, async {
        // RTDE sends nothing for the first 300 ms after the driver connects.
        let mut rig = UrRig::start(Knobs {
            rtde_stall: true,
            ..fast()
        })
        .await;
        let fake = rig.fake.clone();
        tokio::spawn(async move {
            tokio::time::sleep(Duration::from_millis(300)).await;
            fake.set_knobs(|k| k.rtde_stall = false);
        });
        let (lines, failed) = check_report(&mut rig.driver).await.expect("report");
        let text = lines.join("\n");
        assert_eq!(failed, 0, "{text}");
        assert!(text.contains("ready to arm"), "{text}");
        assert!(!text.contains("has not sent a package"), "{text}");
        assert!(
            text.contains("dashboard RUNNING, RTDE RUNNING") && text.contains("RTDE NORMAL"),
            "{text}"
        );
        assert!(text.contains("RTDE runtime STOPPED"), "{text}");
        assert!(text.contains("\"robot_mode_name\": \"RUNNING\""), "{text}");
        assert!(text.contains("\"safety_mode_name\": \"NORMAL\""), "{text}");
        for debug in ["Ok(", "Some(", "Err("] {
            assert!(!text.contains(debug), "Rust's {debug} in the output: {text}");
        }
        // A failing check: the verdict counts it and the command would exit non-zero.
        rig.fake.set_knobs(|k| k.local_mode = true);
        let (lines, failed) = check_report(&mut rig.driver).await.expect("report");
        let text = lines.join("\n");
        assert_eq!(failed, 1, "{text}");
        assert!(text.contains("not ready: 1 checks failed"), "{text}");
        assert!(text.contains("FAIL remote control"), "{text}");
    })
    .await
    .expect("bounded");
}
