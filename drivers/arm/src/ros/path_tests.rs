//! The refusals of [`check_path`](super::steps::check_path) on constructed Cartesian paths, with a
//! stand-in MoveIt whose FK puts the tip at (q0, q1, q2) in the planning frame: a point outside
//! the safety box, a point off the straight segment by more than 2 mm, a path that does not start
//! at the start joints — each refused with its message, and the straight path they are made from
//! accepted.

use nalgebra::{Isometry3, Translation3};

use super::steps::{MoveIt, check_path};
use crate::frames::Calibration;

/// FK only: the tip at the first three joints; IK and Cartesian paths are never asked here.
struct TipAtJoints {
    fk_calls: usize,
}

impl MoveIt for TipAtJoints {
    async fn ik(&mut self, _pose: &Isometry3<f64>, _seed: &[f64]) -> crate::error::Result<Vec<f64>> {
        Err(crate::error::ArmError::fault("no IK in these tests"))
    }

    async fn cartesian(
        &mut self,
        _start: &[f64],
        _pose: &Isometry3<f64>,
    ) -> crate::error::Result<(Vec<Vec<f64>>, f64)> {
        Err(crate::error::ArmError::fault("no Cartesian paths in these tests"))
    }

    async fn fk(&mut self, joints: &[f64]) -> crate::error::Result<Isometry3<f64>> {
        self.fk_calls += 1;
        Ok(Isometry3::translation(joints[0], joints[1], joints[2]))
    }
}

fn identity() -> Calibration {
    Calibration {
        base_from_table: Isometry3::identity(),
        max_residual_m: 0.0,
        rms_residual_m: 0.0,
        tilt_rad: 0.0,
        span_m: 1.0,
    }
}

/// Six joints with the tip at `tip_m`.
fn joints_at(tip_m: [f64; 3]) -> Vec<f64> {
    vec![tip_m[0], tip_m[1], tip_m[2], 0.0, 0.0, 0.0]
}

/// A straight path from `a` to `b` (table = planning frame), points 5 mm apart.
fn straight(a: [f64; 3], b: [f64; 3]) -> Vec<Vec<f64>> {
    let length_m = (0..3).map(|i| (b[i] - a[i]).powi(2)).sum::<f64>().sqrt();
    let n = (length_m / 0.005).ceil().max(1.0) as usize;
    (0..=n)
        .map(|k| {
            let f = k as f64 / n as f64;
            joints_at([0, 1, 2].map(|i| a[i] + (b[i] - a[i]) * f))
        })
        .collect()
}

fn pose(p: [f64; 3]) -> Isometry3<f64> {
    Translation3::new(p[0], p[1], p[2]).into()
}

async fn check(points: &[Vec<f64>], start: &[f64], a: [f64; 3], b: [f64; 3]) -> crate::error::Result<Vec<[f64; 3]>> {
    let mut moveit = TipAtJoints { fk_calls: 0 };
    check_path(
        &mut moveit,
        points,
        start,
        &pose(a),
        &pose(b),
        &identity(),
        "step 0 (Travel)",
    )
    .await
}

const A: [f64; 3] = [0.40, 0.0, 0.10];
const B: [f64; 3] = [0.50, 0.0, 0.10];

#[tokio::test]
async fn a_straight_path_inside_the_box_is_accepted() {
    let points = straight(A, B);
    let tool = check(&points, &points[0], A, B).await.expect("accepted");
    assert_eq!(tool.len(), points.len());
    assert_eq!(tool[0], A);
}

#[tokio::test]
async fn a_path_point_outside_the_safety_box_is_refused() {
    // Straight and complete, but its end is 5 cm beyond the box's far face (x ≤ 0.80 m).
    let (a, b) = ([0.70, 0.0, 0.10], [0.85, 0.0, 0.10]);
    let points = straight(a, b);
    let err = format!("{:#}", check(&points, &points[0], a, b).await.expect_err("refused"));
    assert!(err.contains("step 0 (Travel): point "), "{err}");
    assert!(err.contains("on the table, outside the safety box"), "{err}");
}

#[tokio::test]
async fn a_path_off_the_straight_segment_by_more_than_2_mm_is_refused() {
    let mut points = straight(A, B);
    let middle = points.len() / 2;
    // 3 mm to the side at the middle, the neighbours as they were.
    points[middle][1] += 0.003;
    let err = format!("{:#}", check(&points, &points[0], A, B).await.expect_err("refused"));
    assert!(
        err.contains(&format!(
            "point {middle} of MoveIt's Cartesian path leaves the straight segment by 3.0 mm (> 2 mm)"
        )),
        "{err}"
    );
    // 1.5 mm is within the tolerance.
    points[middle][1] -= 0.0015;
    assert!(check(&points, &points[0], A, B).await.is_ok());
}

#[tokio::test]
async fn a_path_that_does_not_start_at_the_start_joints_is_refused() {
    let points = straight(A, B);
    // The arm's wrist is 0.02 rad from the path's first point; the tip is where it starts.
    let mut start = points[0].clone();
    start[4] += 0.02;
    let err = format!("{:#}", check(&points, &start, A, B).await.expect_err("refused"));
    assert!(
        err.contains("step 0 (Travel): the Cartesian path does not start where the arm is (> 0.01 rad off)"),
        "{err}"
    );
    // A path for another robot (five joints) is refused the same way.
    let short: Vec<Vec<f64>> = points.iter().map(|q| q[..5].to_vec()).collect();
    assert!(check(&short, &points[0], A, B).await.is_err());
}
