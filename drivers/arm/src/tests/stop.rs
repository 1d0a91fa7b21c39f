//! The confirmed UR Stop (the Dashboard's "Stopped" and RTDE's runtime state leaving PLAYING, or
//! the "may still be moving" error). Every wait is bounded.

use std::sync::Arc;
use std::time::Duration;

use srem_robot::MotionSettings;
use tokio::time::Instant;

use super::{bounded, fast, rig, wait_for_progress};
use crate::driver::{Backend as _, RunScope, SystemClock};
use crate::fake::{Knobs, StopReply};
use crate::rtde::{self, RtdeState};
use crate::ur::{STOP_NOT_CONFIRMED, UrBackend};

/// Arms the one-move plan at real-time speed, runs it, and presses Stop once the program plays.
/// Returns what the stop said and how long it took, and the fake.
async fn stop_during_a_step(knobs: Knobs) -> (crate::error::Result<()>, Duration, Arc<crate::fake::FakeUr>) {
    let mut rig = rig(knobs).await;
    let (_preview, token) = rig.arm_one_move("tab-a", true).await;
    let stop = rig.driver.stop_handle();
    let fake = rig.fake.clone();
    let mut rtde_state = rig.driver.backend().rtde_state();
    let stopper = tokio::spawn(async move {
        wait_for_progress(&fake, 1).await;
        // Stop once the driver's own RTDE shows the program playing (on a loaded machine that
        // comes later than the fake receiving it): a refused `stop` of a program the driver saw
        // play is what must not count as confirmed.
        rtde_state
            .wait_for(
                |s| matches!(s, RtdeState::Live { telemetry, .. } if telemetry.runtime_state == rtde::RUNTIME_PLAYING),
            )
            .await
            .expect("RTDE streams");
        let started = Instant::now();
        let stopped = stop.stop().await;
        (stopped, started.elapsed())
    });
    let run = rig.driver.run("tab-a", &token.token, RunScope::All).await;
    assert!(run.is_err(), "the run went on after Stop");
    let (stopped, took) = stopper.await.expect("the stopper ran");
    assert_eq!(rig.fake.programs().len(), 1, "a program was sent after Stop");
    assert!(
        rig.fake.dashboard_commands().iter().any(|c| c == "stop"),
        "no `stop` reached the Dashboard"
    );
    (stopped, took, rig.fake.clone())
}

fn assert_not_confirmed(stopped: &crate::error::Result<()>) {
    let err = format!("{:#}", stopped.as_ref().expect_err("the stop was taken as confirmed"));
    assert!(err.contains(STOP_NOT_CONFIRMED), "{err}");
    assert!(err.contains("may still be moving") && err.contains("pendant"), "{err}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_normal_stop_is_confirmed() {
    bounded(async {
        let (stopped, took, fake) = stop_during_a_step(Knobs::default()).await;
        stopped.expect("confirmed");
        assert!(took < Duration::from_secs(2), "{took:?}");
        let stops = fake.dashboard_commands().iter().filter(|c| *c == "stop").count();
        // The Stop, then the driver's halt after the fault: each confirmed the first time.
        assert!(stops <= 2, "{stops} stops sent");
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_dashboard_that_refuses_stop_is_not_a_confirmed_stop() {
    bounded(async {
        // The reply alone: the program does stop, but the Dashboard says it failed.
        let (stopped, _, fake) = stop_during_a_step(Knobs {
            stop_reply: StopReply::Refuses,
            ..Knobs::default()
        })
        .await;
        assert_not_confirmed(&stopped);
        let stops = fake.dashboard_commands().iter().filter(|c| *c == "stop").count();
        assert!(stops >= 2, "the stop was not sent again: {stops}");
        // A controller that refuses and goes on.
        let (stopped, _, _) = stop_during_a_step(Knobs {
            stop_reply: StopReply::Refuses,
            playing_after_stop: true,
            ..Knobs::default()
        })
        .await;
        assert_not_confirmed(&stopped);
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_dashboard_that_never_answers_stop_is_not_a_confirmed_stop() {
    bounded(async {
        let (stopped, took, _) = stop_during_a_step(Knobs {
            stop_reply: StopReply::Silent,
            ..Knobs::default()
        })
        .await;
        assert_not_confirmed(&stopped);
        assert!(took < Duration::from_secs(4), "each attempt waits 1 s: {took:?}");
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_program_still_playing_after_stop_is_not_a_confirmed_stop() {
    bounded(async {
        let (stopped, _, _) = stop_during_a_step(Knobs {
            playing_after_stop: true,
            ..Knobs::default()
        })
        .await;
        assert_not_confirmed(&stopped);
        let err = format!("{:#}", stopped.expect_err("unconfirmed"));
        assert!(err.contains("PLAYING"), "names the runtime state in words: {err}");
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_refused_stop_with_nothing_playing_is_confirmed() {
    bounded(async {
        // UR may answer "Failed to execute: stop" when no program runs: RTDE shows none before
        // and after, so nothing moves.
        let rig = rig(Knobs {
            stop_reply: StopReply::Refuses,
            ..fast()
        })
        .await;
        rig.driver.stop_handle().stop().await.expect("nothing was playing");
        // And a program playing (a foreign one) is not excused.
        rig.fake.set_knobs(|k| k.foreign_program = true);
        tokio::time::sleep(Duration::from_millis(50)).await;
        assert_not_confirmed(&rig.driver.stop_handle().stop().await);
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn halt_confirms_the_stop_or_says_the_arm_may_still_move() {
    bounded(async {
        let rig = rig(fast()).await;
        let gap = MotionSettings::default().approach_gap_m;
        let mut backend = UrBackend::connect(rig.config.clone(), Arc::new(SystemClock), gap)
            .await
            .expect("connects");
        // Nothing runs, as the first RTDE package shows.
        let until = Instant::now() + Duration::from_secs(10);
        while !backend.reading(Instant::now()).connected {
            assert!(Instant::now() < until, "RTDE never streamed");
            tokio::time::sleep(Duration::from_millis(5)).await;
        }
        backend.halt().await.expect("nothing runs: confirmed");
        rig.fake.set_knobs(|k| k.stop_reply = StopReply::Silent);
        let stops = || rig.fake.dashboard_commands().iter().filter(|c| *c == "stop").count();
        let before = stops();
        let err = format!("{:#}", backend.halt().await.expect_err("unanswered"));
        assert!(err.contains(STOP_NOT_CONFIRMED), "{err}");
        assert_eq!(
            stops() - before,
            2,
            "an unconfirmed stop is sent once more, then reported"
        );
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_stop_between_a_program_sent_and_its_start_stops_it_once_it_starts() {
    bounded(async {
        // A controller that plays a program 300 ms after reading it and, as UR does, refuses
        // `stop` while none plays: a Stop pressed in between is refused, yet the program starts
        // after it. The stop may count as confirmed only once that program is stopped too.
        let mut rig = rig(Knobs {
            stop_reply: StopReply::RefusesWhenIdle,
            start_delay_s: 0.3,
            ..Knobs::default()
        })
        .await;
        let (_preview, token) = rig.arm_one_move("tab-a", true).await;
        let stop = rig.driver.stop_handle();
        let fake = rig.fake.clone();
        let stopper = tokio::spawn(async move {
            let until = Instant::now() + Duration::from_secs(10);
            while fake.programs().is_empty() {
                assert!(Instant::now() < until, "the program never reached the fake");
                tokio::time::sleep(Duration::from_millis(2)).await;
            }
            let stopped = stop.stop().await;
            // Once the stop says it is confirmed, the tool stays where it is.
            let at = fake.tcp_base().translation.vector;
            tokio::time::sleep(Duration::from_millis(700)).await;
            let moved_m = (fake.tcp_base().translation.vector - at).norm();
            (stopped, moved_m)
        });
        let run = rig.driver.run("tab-a", &token.token, RunScope::All).await;
        assert!(run.is_err(), "the run went on after Stop");
        let (stopped, moved_m) = stopper.await.expect("the stopper ran");
        stopped.expect("confirmed, once the program that started after the refusal is stopped");
        assert!(moved_m < 1e-6, "the tool moved {moved_m} m after a confirmed Stop");
        let stops = rig.fake.dashboard_commands().iter().filter(|c| *c == "stop").count();
        assert!(
            stops >= 2,
            "the program that started was not stopped again: {stops} stops"
        );
        assert_eq!(rig.fake.programs().len(), 1, "a program was sent after Stop");
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_stops_at_once_are_both_confirmed_by_a_controller_that_refuses_stop_when_idle() {
    bounded(async {
        // Stop pressed twice at once (two tabs, or a Stop and the run's own halt): the controller
        // stops the program on the first `stop` and, as UR does, refuses the second with none
        // playing. Sent side by side, both read the program as playing first, and the refused one
        // would be reported as "may still be moving" although nothing moves; in turn, the second
        // sees it stopped.
        let (stopped, fake) = {
            let mut rig = rig(Knobs {
                stop_reply: StopReply::RefusesWhenIdle,
                ..Knobs::default()
            })
            .await;
            let (_preview, token) = rig.arm_one_move("tab-a", true).await;
            let (a, b) = (rig.driver.stop_handle(), rig.driver.stop_handle());
            let fake = rig.fake.clone();
            let mut rtde_state = rig.driver.backend().rtde_state();
            let stopper = tokio::spawn(async move {
                wait_for_progress(&fake, 1).await;
                rtde_state
                    .wait_for(|s| {
                        matches!(s, RtdeState::Live { telemetry, .. } if telemetry.runtime_state == rtde::RUNTIME_PLAYING)
                    })
                    .await
                    .expect("RTDE streams");
                let (a, b) = tokio::join!(a.stop(), b.stop());
                (a, b)
            });
            let run = rig.driver.run("tab-a", &token.token, RunScope::All).await;
            assert!(run.is_err(), "the run went on after Stop");
            (stopper.await.expect("the stopper ran"), rig.fake.clone())
        };
        let (a, b) = stopped;
        a.expect("the first stop is confirmed");
        b.expect("the second stop is confirmed: the program it found stopped does not move");
        assert_eq!(fake.programs().len(), 1, "a program was sent after Stop");
    })
    .await;
}
