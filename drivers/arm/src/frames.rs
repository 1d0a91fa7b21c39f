//! Frames: the table frame (the planner's world) and the controller's `base` frame, the rigid fit
//! between them from touched points, and UR's pose vectors `[x, y, z, rx, ry, rz]` (a rotation
//! vector: axis × angle).
//!
//! UR's controller `base` frame is the DH base frame of the arm model (srem-robot's world); ROS
//! `base_link` is `base` turned 180° about z (ur_description's `base_link-base_fixed_joint`, rpy
//! 0 0 π). A calibration of the identity therefore means "the table sits exactly where the
//! simulator puts it"; nothing ever assumes it.

use crate::error::{ArmError, Result};
use nalgebra::{Isometry3, Matrix3, Point3, Translation3, UnitQuaternion, Vector3};

/// Largest residual at which the calibration may be used to arm, metres.
pub const MAX_CALIBRATION_RESIDUAL_M: f64 = 0.005;

/// The touched table points must span a triangle at least this high (its smallest height),
/// metres: points near one line leave the rotation about that line to a millimetre of noise (three
/// marks 3 mm off a line, touched 1.5 mm high, fit a table tilted 26° with a 0.24 mm residual).
pub const MIN_CALIBRATION_SPAN_M: f64 = 0.15;

/// A fitted table → base transform with its residuals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// Maps table-frame points and poses into the controller's base frame.
    pub base_from_table: Isometry3<f64>,
    /// Largest distance between a touched point and its fitted image, metres.
    pub max_residual_m: f64,
    /// Root-mean-square residual, metres.
    pub rms_residual_m: f64,
    /// The angle between the table's normal (its frame's z axis) mapped into the base frame and
    /// the base's z axis, radians.
    pub tilt_rad: f64,
    /// The smallest height of the widest triangle of touched table points, metres.
    pub span_m: f64,
}

impl Calibration {
    /// Whether the fit is good enough to arm, tilt aside (see [`Self::problem`]).
    pub fn is_valid(&self) -> bool {
        self.max_residual_m <= MAX_CALIBRATION_RESIDUAL_M
    }

    /// Why this calibration may not be used, if it may not: its residual, or a table tilted more
    /// than `max_tilt_rad` against the base's z axis (the `[envelope] max_table_tilt_deg` of the
    /// config).
    pub fn problem(&self, max_tilt_rad: f64) -> Option<String> {
        if !self.is_valid() {
            return Some(format!(
                "the fit's largest residual is {:.1} mm (> {:.0} mm): touch the points again",
                self.max_residual_m * 1000.0,
                MAX_CALIBRATION_RESIDUAL_M * 1000.0
            ));
        }
        self.tilt_problem(max_tilt_rad)
    }

    /// Why the fitted table is too tilted against the base's z axis, if it is (more than
    /// `max_tilt_rad`, or a limit that is not a number).
    pub fn tilt_problem(&self, max_tilt_rad: f64) -> Option<String> {
        // A limit that is not a number allows nothing.
        if max_tilt_rad.is_nan() || self.tilt_rad > max_tilt_rad {
            return Some(format!(
                "the fitted table is tilted {:.1}° against the base's z axis (at most {:.1}°): touch the points again, or set [envelope] max_table_tilt_deg if the table really is tilted",
                self.tilt_rad.to_degrees(),
                max_tilt_rad.to_degrees()
            ));
        }
        None
    }

    /// A table point in the base frame.
    pub fn to_base(&self, table: &Point3<f64>) -> Point3<f64> {
        self.base_from_table * table
    }

    /// A base point in the table frame.
    pub fn to_table(&self, base: &Point3<f64>) -> Point3<f64> {
        self.base_from_table.inverse_transform_point(base)
    }
}

/// The closed-form least-squares rigid fit (Kabsch/Umeyama without scale, by SVD) of
/// `base ≈ R·table + t` over point pairs. Needs ≥ 3 points not on one line.
pub fn fit_rigid(pairs: &[([f64; 3], [f64; 3])]) -> Result<Calibration> {
    let refuse = |problem: String| -> Result<Calibration> { Err(ArmError::Calibration { problem }) };
    if pairs.len() < 3 {
        return Err(ArmError::TooFewCalibrationPoints { got: pairs.len() });
    }
    if let Some(i) = pairs
        .iter()
        .position(|(t, b)| !t.iter().chain(b).all(|v| v.is_finite()))
    {
        return refuse(format!("point {i} has a coordinate that is not a finite number"));
    }
    let n = pairs.len() as f64;
    let table: Vec<Vector3<f64>> = pairs.iter().map(|(t, _)| Vector3::from(*t)).collect();
    let base: Vec<Vector3<f64>> = pairs.iter().map(|(_, b)| Vector3::from(*b)).collect();
    let ct = table.iter().sum::<Vector3<f64>>() / n;
    let cb = base.iter().sum::<Vector3<f64>>() / n;
    let mut h = Matrix3::zeros();
    for (t, b) in table.iter().zip(&base) {
        h += (t - ct) * (b - cb).transpose();
    }
    let span_m = span(&table);
    if span_m < MIN_CALIBRATION_SPAN_M {
        return refuse(format!(
            "the touched points span {:.0} mm (the smallest height of their widest triangle); they must span at least {:.0} mm: touch 3 corners of the table",
            span_m * 1000.0,
            MIN_CALIBRATION_SPAN_M * 1000.0
        ));
    }
    let svd = h.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return refuse("the SVD did not converge".into());
    };
    // Three points on a line (or all equal) leave the rotation about that line undetermined.
    let mut sv = svd.singular_values.as_slice().to_vec();
    sv.sort_by(|a, b| b.total_cmp(a));
    if sv[1] < 1e-6 {
        return refuse("the touched points lie on a line (or coincide); touch 3 corners of the table".into());
    }
    let v = v_t.transpose();
    let d = (v * u.transpose()).determinant().signum();
    let correction = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d));
    let r = v * correction * u.transpose();
    let rotation = UnitQuaternion::from_matrix(&r);
    let translation = cb - rotation * ct;
    let base_from_table = Isometry3::from_parts(Translation3::from(translation), rotation);
    let residuals: Vec<f64> = table
        .iter()
        .zip(&base)
        .map(|(t, b)| (base_from_table * Point3::from(*t) - Point3::from(*b)).norm())
        .collect();
    // `f64::max` drops a NaN: refuse one first.
    if residuals.iter().any(|r| !r.is_finite()) {
        return refuse("a residual is not a finite number".into());
    }
    let max_residual_m = residuals.iter().copied().fold(0.0, f64::max);
    let rms_residual_m = (residuals.iter().map(|r| r * r).sum::<f64>() / n).sqrt();
    let tilt_rad = (rotation * Vector3::z()).angle(&Vector3::z());
    Ok(Calibration {
        base_from_table,
        max_residual_m,
        rms_residual_m,
        tilt_rad,
        span_m,
    })
}

/// The smallest height of the widest triangle of `points` (the triangle whose smallest height is
/// largest), metres; 0 for fewer than 3 points.
fn span(points: &[Vector3<f64>]) -> f64 {
    let mut best = 0.0_f64;
    for i in 0..points.len() {
        for j in i + 1..points.len() {
            for k in j + 1..points.len() {
                let (a, b, c) = (points[i], points[j], points[k]);
                let twice_area = (b - a).cross(&(c - a)).norm();
                let longest = (b - a).norm().max((c - b).norm()).max((a - c).norm());
                if longest > 0.0 {
                    best = best.max(twice_area / longest);
                }
            }
        }
    }
    best
}

/// A pose as UR writes it: `[x, y, z, rx, ry, rz]`, the rotation as a rotation vector.
pub fn ur_pose(pose: &Isometry3<f64>) -> [f64; 6] {
    let t = pose.translation.vector;
    let r = rotation_vector(&pose.rotation);
    [t.x, t.y, t.z, r[0], r[1], r[2]]
}

/// The rotation vector (axis × angle, angle in [0, π]) of a rotation; at a half-turn the axis is
/// the one with a non-negative first non-zero component, so the text is stable.
pub fn rotation_vector(rotation: &UnitQuaternion<f64>) -> [f64; 3] {
    let q = rotation.quaternion();
    // q and −q are the same rotation: take w ≥ 0, so the angle is ≤ π.
    let (w, mut v) = if q.w < 0.0 {
        (-q.w, -q.vector())
    } else {
        (q.w, q.vector().into_owned())
    };
    let s = v.norm();
    if s < 1e-15 {
        return [0.0, 0.0, 0.0];
    }
    let angle = 2.0 * s.atan2(w);
    if w.abs() < 1e-12 {
        let first = v.iter().copied().find(|c| c.abs() > 1e-12).unwrap_or(0.0);
        if first < 0.0 {
            v = -v;
        }
    }
    let axis = v / s;
    [axis.x * angle, axis.y * angle, axis.z * angle]
}

/// The pose a UR pose vector stands for.
pub fn pose_from_ur(p: &[f64; 6]) -> Isometry3<f64> {
    let rotation = UnitQuaternion::from_scaled_axis(Vector3::new(p[3], p[4], p[5]));
    Isometry3::from_parts(Translation3::new(p[0], p[1], p[2]), rotation)
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;

    #[test]
    fn tool_down_with_a_yaw_has_the_half_turn_rotation_vector() {
        // Rz(θ)·Rx(π) is a half-turn about the horizontal axis at θ/2.
        for theta in [0.0, 0.3, -0.7, 1.5] {
            let r =
                UnitQuaternion::from_euler_angles(0.0, 0.0, theta) * UnitQuaternion::from_euler_angles(PI, 0.0, 0.0);
            let v = rotation_vector(&r);
            let expected = [PI * (theta / 2.0).cos(), PI * (theta / 2.0).sin(), 0.0];
            for i in 0..3 {
                assert!((v[i] - expected[i]).abs() < 1e-9, "θ {theta}: {v:?} vs {expected:?}");
            }
            let back = pose_from_ur(&[0.0, 0.0, 0.0, v[0], v[1], v[2]]);
            assert!(back.rotation.angle_to(&r) < 1e-9);
        }
    }

    fn corners() -> Vec<[f64; 3]> {
        vec![[0.25, -0.5, 0.0], [0.75, -0.5, 0.0], [0.75, 0.5, 0.0], [0.25, 0.5, 0.0]]
    }

    #[test]
    fn the_fit_recovers_a_transform_from_exact_points() {
        let truth = Isometry3::from_parts(
            Translation3::new(-0.1, 0.05, 0.02),
            UnitQuaternion::from_euler_angles(0.01, -0.005, 2.9),
        );
        let pairs: Vec<_> = corners()
            .into_iter()
            .map(|t| (t, (truth * Point3::from(t)).coords.into()))
            .collect();
        let c = fit_rigid(&pairs).expect("fits");
        assert!(c.max_residual_m < 1e-9);
        for t in corners() {
            let p = Point3::from(t);
            assert!((c.to_base(&p) - truth * p).norm() < 1e-9);
        }
        assert!(c.is_valid());
    }

    #[test]
    fn noise_shows_in_the_residual_and_a_bad_touch_makes_it_invalid() {
        let noise = [
            [0.001, -0.0005, 0.0],
            [-0.0008, 0.0, 0.0004],
            [0.0, 0.001, -0.0003],
            [0.0002, -0.0007, 0.0],
        ];
        let pairs: Vec<_> = corners()
            .into_iter()
            .zip(noise)
            .map(|(t, n)| (t, [t[0] + n[0], t[1] + n[1], t[2] + n[2]]))
            .collect();
        let c = fit_rigid(&pairs).expect("fits");
        assert!(
            c.max_residual_m > 1e-4 && c.max_residual_m < 0.002,
            "{}",
            c.max_residual_m
        );
        assert!(c.is_valid());
        let mut bad = pairs.clone();
        bad[2].1[0] += 0.03; // one point touched 3 cm off
        let c = fit_rigid(&bad).expect("fits");
        assert!(!c.is_valid(), "residual {}", c.max_residual_m);
    }

    #[test]
    fn near_collinear_marks_are_refused_before_they_can_tilt_the_table() {
        // The third mark 3 mm off the line of the other two, touched 1.5 mm high: without the span
        // rule this fits with a 0.24 mm residual and a table tilted 26°.
        let pairs = vec![
            ([0.3, -0.4, 0.0], [0.3, -0.4, 0.0]),
            ([0.7, -0.4, 0.0], [0.7, -0.4, 0.0]),
            ([0.5, -0.397, 0.0], [0.5, -0.397, 0.0015]),
        ];
        let err = format!("{:#}", fit_rigid(&pairs).expect_err("refused"));
        assert!(err.contains("must span at least 150 mm"), "{err}");
        // Three corners of the table span it.
        let wide = vec![
            ([0.3, -0.4, 0.0], [0.3, -0.4, 0.0]),
            ([0.7, -0.4, 0.0], [0.7, -0.4, 0.0]),
            ([0.5, 0.4, 0.0], [0.5, 0.4, 0.0015]),
        ];
        let c = fit_rigid(&wide).expect("fits");
        assert!(c.span_m > 0.38 && c.tilt_rad.to_degrees() < 0.3, "{c:?}");
    }

    #[test]
    fn a_tilted_fit_is_refused_unless_the_config_allows_the_tilt() {
        // A table turned 5° about the base's x axis: a good fit of a tilted table.
        let tilted = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 0.0),
            UnitQuaternion::from_euler_angles(5f64.to_radians(), 0.0, 0.0),
        );
        let pairs: Vec<_> = corners()
            .into_iter()
            .map(|t| (t, (tilted * Point3::from(t)).coords.into()))
            .collect();
        let c = fit_rigid(&pairs).expect("fits");
        assert!(c.is_valid(), "the residual is tiny");
        assert!(
            (c.tilt_rad.to_degrees() - 5.0).abs() < 1e-6,
            "{}",
            c.tilt_rad.to_degrees()
        );
        let why = c.problem(3f64.to_radians()).expect("refused at 3°");
        assert!(why.contains("tilted 5.0°"), "{why}");
        assert_eq!(c.problem(10f64.to_radians()), None, "a config that allows 10° takes it");
        assert!(c.problem(f64::NAN).is_some(), "a NaN limit allows nothing");
    }

    #[test]
    fn non_finite_points_are_refused() {
        let mut pairs: Vec<_> = corners().into_iter().map(|t| (t, t)).collect();
        pairs[1].1[2] = f64::NAN;
        let err = format!("{:#}", fit_rigid(&pairs).expect_err("refused"));
        assert!(err.contains("point 1"), "{err}");
        pairs[1].1[2] = f64::INFINITY;
        assert!(fit_rigid(&pairs).is_err());
    }

    #[test]
    fn collinear_points_are_refused() {
        let pairs = vec![
            ([0.3, 0.0, 0.0], [0.3, 0.0, 0.0]),
            ([0.5, 0.0, 0.0], [0.5, 0.0, 0.0]),
            ([0.7, 0.0, 0.0], [0.7, 0.0, 0.0]),
        ];
        assert!(fit_rigid(&pairs).is_err());
    }
}
