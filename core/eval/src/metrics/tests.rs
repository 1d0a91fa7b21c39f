//! The failure detector's confusion counts and figures on constructed verdicts.

use super::FailureDetection;

#[test]
fn a_failure_is_the_positive_class() {
    let mut d = FailureDetection::default();
    // (detected, failed): two failures caught, one missed, one false alarm, six successes passed.
    let verdicts = [(true, true), (true, true), (false, true), (true, false)];
    for (detected, failed) in verdicts {
        d.add(detected, failed);
    }
    for _ in 0..6 {
        d.add(false, false);
    }
    assert_eq!(
        (d.true_positives, d.false_positives, d.false_negatives, d.true_negatives),
        (2, 1, 1, 6)
    );
    assert_eq!(d.n_episodes(), 10);
    let close = |a: Option<f64>, b: f64| a.is_some_and(|a| (a - b).abs() < 1e-9);
    assert!(close(d.precision(), 200.0 / 3.0), "{:?}", d.precision());
    assert!(close(d.recall(), 200.0 / 3.0), "{:?}", d.recall());
    assert!(close(d.accuracy(), 80.0), "{:?}", d.accuracy());
}

#[test]
fn figures_without_cases_are_undefined_and_written_beside_the_counts() {
    let mut d = FailureDetection::default();
    assert_eq!(d.accuracy(), None);
    d.add(false, false);
    assert_eq!(d.precision(), None, "nothing was called a failure");
    assert_eq!(d.recall(), None, "nothing failed");
    assert_eq!(d.accuracy(), Some(100.0));
    let json = serde_json::to_value(d).unwrap();
    assert_eq!(json["true_negatives"], 1);
    assert!(json["precision"].is_null());
    assert_eq!(json["accuracy"], 100.0);
}
