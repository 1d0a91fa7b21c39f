//! The UR step deadline under the pendant's speed slider, and REDUCED as an armable safety mode.

use std::time::Duration;

use tokio::time::Instant;

use super::{bounded, fast, rig};
use crate::driver::{RunScope, StepInfo as _};
use crate::fake::Knobs;
use crate::fake::rig::until_reading;
use crate::rtde;
use crate::ur::{DEADLINE_MIN_SPEED_FRACTION, deadline_speed_fraction, step_allowance_s};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_low_speed_slider_does_not_time_the_step_out() {
    bounded(async {
        // The slider at 20 %, the fake's clock at 2×: the step takes 2.5 × its predicted time of
        // wall time, more than 1.5 × predicted + 2 s, but well under it once scaled by the slider.
        let slider = 0.2;
        let mut rig = rig(Knobs {
            speed_slider: slider,
            time_scale: 2.0,
            ..Knobs::default()
        })
        .await;
        let preview = rig.preview_one_move("tab-a").await;
        let predicted_s = preview.programs[0].predicted_s();
        let wall_s = predicted_s / (slider * 2.0);
        assert!(
            wall_s > step_allowance_s(predicted_s) + 0.5,
            "the test must outlast the unscaled deadline: {wall_s} s vs {} s",
            step_allowance_s(predicted_s)
        );
        let token = rig
            .driver
            .arm("tab-a", &preview.digest, true, false)
            .await
            .expect("arms");
        let started = Instant::now();
        let report = rig
            .driver
            .run("tab-a", &token.token, RunScope::Step)
            .await
            .expect("the step runs to its end at a 20 % slider");
        assert_eq!(report.completed, vec![0]);
        assert!(started.elapsed() > Duration::from_secs_f64(step_allowance_s(predicted_s)));
    })
    .await;
}

#[test]
fn the_deadline_counts_wall_time_at_the_slider_with_a_floor() {
    assert_eq!(deadline_speed_fraction(0.15), 0.15);
    assert_eq!(deadline_speed_fraction(1.0), 1.0);
    assert_eq!(deadline_speed_fraction(1.7), 1.0, "never faster than full speed");
    assert_eq!(
        deadline_speed_fraction(0.0),
        DEADLINE_MIN_SPEED_FRACTION,
        "a paused slider still times out"
    );
    assert_eq!(deadline_speed_fraction(f64::NAN), 1.0);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn reduced_mode_arms_and_runs_and_a_protective_stop_does_not() {
    bounded(async {
        let mut rig = rig(fast()).await;
        rig.fake.set_safety_mode(rtde::SAFETY_MODE_REDUCED);
        until_reading(&mut rig.driver, "REDUCED", |r| {
            r.safety_mode == Some(rtde::SAFETY_MODE_REDUCED)
        })
        .await;
        let (preview, token) = rig.arm_one_move("tab-a", false).await;
        rig.driver
            .run("tab-a", &token.token, RunScope::Step)
            .await
            .expect("a step runs in REDUCED");
        rig.driver.poll().await;
        assert!(rig.driver.status().borrow().armed_by.is_some(), "REDUCED disarmed");
        assert_eq!(
            rig.driver.status().borrow().reading.safety_mode_name.as_deref(),
            Some("REDUCED")
        );
        // A protective stop is not.
        rig.fake.set_safety_mode(rtde::SAFETY_MODE_PROTECTIVE_STOP);
        until_reading(&mut rig.driver, "PROTECTIVE_STOP", |r| {
            r.safety_mode == Some(rtde::SAFETY_MODE_PROTECTIVE_STOP)
        })
        .await;
        rig.driver.poll().await;
        assert!(rig.driver.status().borrow().armed_by.is_none());
        assert!(rig.driver.arm("tab-a", &preview.digest, true, false).await.is_err());
    })
    .await;
}
