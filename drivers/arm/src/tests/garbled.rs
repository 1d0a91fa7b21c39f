//! A UR driver fed a garbled RTDE stream mid-run: whatever the bytes, the run ends, and when it
//! ends in a fault no program follows the one running when the bytes arrived.

use proptest::prelude::*;

use super::{Knobs, bounded, rig, twice_speed, wait_for_progress};

/// Runs the one-move plan and, once its first program runs, has the fake write `garbage` into
/// the RTDE stream; returns the run's error, if it failed, and the programs the fake received.
fn run_with_garbage(garbage: Vec<u8>) -> (Option<String>, usize) {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .expect("a tokio runtime");
    runtime.block_on(bounded(async move {
        let mut rig = rig(twice_speed()).await;
        let (_preview, token) = rig.arm_one_move("tab-a", true).await;
        let fake = rig.fake.clone();
        let trigger = tokio::spawn(async move {
            wait_for_progress(&fake, 1).await;
            fake.set_knobs(|k: &mut Knobs| k.rtde_garbage = Some(garbage));
        });
        let outcome = rig.driver.run("tab-a", &token.token, super::RunScope::All).await;
        trigger.abort();
        (outcome.err().map(|e| format!("{e:#}")), rig.fake.programs().len())
    }))
}

#[test]
fn a_package_size_out_of_range_ends_the_run_and_nothing_follows() {
    let (err, programs) = run_with_garbage(vec![0xff, 0xff, b'U', 1, 2, 3]);
    let err = err.expect("the garbled stream ends the run in a fault");
    assert!(err.contains("out of range") || err.contains("RTDE lost"), "{err}");
    assert_eq!(programs, 1, "a program was sent after the fault");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    #[test]
    fn a_garbled_rtde_stream_ends_the_run_and_a_fault_sends_nothing_more(
        garbage in prop::collection::vec(any::<u8>(), 1..48),
    ) {
        let (err, programs) = run_with_garbage(garbage);
        if let Some(err) = err {
            prop_assert_eq!(programs, 1, "a program was sent after the fault: {}", err);
        }
    }
}
