//! The table plane: RANSAC over a fixed subsample with a seeded generator, then a total least-squares
//! refit on every inlier. Nothing assumes the table is at z = 0.
//!
//! # Invariant
//! The normal is a unit vector pointing up (positive world z), so `height_m` is positive above the
//! table.

use rand::{Rng as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};
use crate::surface::Surface;

/// How many samples RANSAC scores each hypothesis on.
const N_SCORED: usize = 4096;
/// How many samples the least-squares refit uses at most (a regular subsample).
const N_REFIT: usize = 32768;

/// A plane `normal · p = offset_m` with a unit upward normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Plane {
    pub(crate) normal: [f64; 3],
    pub(crate) offset_m: f64,
}

impl Plane {
    /// Signed distance of `p` above the plane.
    pub(crate) fn height_m(&self, p: [f64; 3]) -> f64 {
        self.normal[0] * p[0] + self.normal[1] * p[1] + self.normal[2] * p[2] - self.offset_m
    }

    /// Through three points, oriented up; `None` when they are (nearly) collinear.
    fn through(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> Option<Plane> {
        let u = sub(b, a);
        let v = sub(c, a);
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if len < 1e-9 {
            return None;
        }
        Some(Plane::oriented([n[0] / len, n[1] / len, n[2] / len], a))
    }

    fn oriented(normal: [f64; 3], through: [f64; 3]) -> Plane {
        let n = if normal[2] < 0.0 {
            [-normal[0], -normal[1], -normal[2]]
        } else {
            normal
        };
        Plane {
            normal: n,
            offset_m: n[0] * through[0] + n[1] * through[1] + n[2] * through[2],
        }
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn point(surface: &Surface, i: usize) -> [f64; 3] {
    let p = surface.points[i];
    [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])]
}

/// How the table is searched for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PlaneSearch {
    pub(crate) seed: u64,
    pub(crate) n_hypotheses: usize,
    pub(crate) inlier_m: f64,
    /// Hypotheses whose normal leans further than this from world z are skipped (object sides).
    pub(crate) max_tilt_rad: f64,
}

/// The table found: its plane and the RMS distance of its inliers from it (the depth noise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TableFit {
    pub(crate) plane: Plane,
    pub(crate) noise_m: f64,
}

/// The dominant near-horizontal plane of the surface.
pub(crate) fn fit_table(surface: &Surface, search: &PlaneSearch) -> Result<TableFit> {
    let valid: Vec<usize> = (0..surface.points.len()).filter(|&i| surface.is_valid(i)).collect();
    if valid.len() < 3 {
        return Err(Error::NoTable {
            reason: format!("{} valid samples", valid.len()),
        });
    }
    let stride = valid.len().div_ceil(N_SCORED);
    let scored: Vec<[f64; 3]> = valid.iter().step_by(stride).map(|&i| point(surface, i)).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(search.seed);
    let min_up = search.max_tilt_rad.cos();
    let mut best: Option<(usize, Plane)> = None;
    for _ in 0..search.n_hypotheses {
        let pick = |rng: &mut ChaCha8Rng| scored[rng.random_range(0..scored.len())];
        let (a, b, c) = (pick(&mut rng), pick(&mut rng), pick(&mut rng));
        let Some(plane) = Plane::through(a, b, c) else {
            continue;
        };
        if plane.normal[2] < min_up {
            continue;
        }
        let n_in = scored
            .iter()
            .filter(|p| plane.height_m(**p).abs() <= search.inlier_m)
            .count();
        if best.is_none_or(|(n, _)| n_in > n) {
            best = Some((n_in, plane));
        }
    }
    let Some((_, mut plane)) = best else {
        return Err(Error::NoTable {
            reason: "no near-horizontal plane through the samples".into(),
        });
    };
    // Two refits: the second uses the inliers of the better plane.
    let refit_stride = valid.len().div_ceil(N_REFIT);
    for _ in 0..2 {
        let inliers = valid
            .iter()
            .step_by(refit_stride)
            .map(|&i| point(surface, i))
            .filter(|p| plane.height_m(*p).abs() <= search.inlier_m);
        if let Some(refit) = least_squares(inliers) {
            plane = refit;
        }
    }
    let (mut sum_sq, mut n) = (0.0, 0usize);
    for p in valid.iter().step_by(refit_stride).map(|&i| point(surface, i)) {
        let d = plane.height_m(p);
        if d.abs() <= search.inlier_m {
            sum_sq += d * d;
            n += 1;
        }
    }
    Ok(TableFit {
        plane,
        noise_m: (sum_sq / n.max(1) as f64).sqrt(),
    })
}

/// The total least-squares plane (normal = the covariance's least eigenvector); `None` for < 3 points.
fn least_squares(points: impl Iterator<Item = [f64; 3]> + Clone) -> Option<Plane> {
    let mut n = 0usize;
    let mut mean = [0.0; 3];
    for p in points.clone() {
        n += 1;
        for k in 0..3 {
            mean[k] += p[k];
        }
    }
    if n < 3 {
        return None;
    }
    for m in &mut mean {
        *m /= n as f64;
    }
    let mut cov = [[0.0; 3]; 3];
    for p in points {
        let d = sub(p, mean);
        for i in 0..3 {
            for j in 0..3 {
                cov[i][j] += d[i] * d[j];
            }
        }
    }
    let normal = least_eigenvector(cov);
    Some(Plane::oriented(normal, mean))
}

/// The unit eigenvector of a symmetric 3 × 3 matrix with the smallest eigenvalue (cyclic Jacobi).
fn least_eigenvector(mut a: [[f64; 3]; 3]) -> [f64; 3] {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _sweep in 0..32 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        let scale = a[0][0].abs() + a[1][1].abs() + a[2][2].abs();
        if off <= 1e-15 * scale.max(f64::MIN_POSITIVE) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // a ← Jᵀ a J with the rotation J in the (p, q) plane.
            for k in 0..3 {
                let akp = a[k][p];
                let akq = a[k][q];
                a[k][p] = c * akp - s * akq;
                a[k][q] = s * akp + c * akq;
            }
            for k in 0..3 {
                let apk = a[p][k];
                let aqk = a[q][k];
                a[p][k] = c * apk - s * aqk;
                a[q][k] = s * apk + c * aqk;
            }
            for k in 0..3 {
                let vkp = v[k][p];
                let vkq = v[k][q];
                v[k][p] = c * vkp - s * vkq;
                v[k][q] = s * vkp + c * vkq;
            }
        }
    }
    let mut least = 0;
    for k in 1..3 {
        if a[k][k] < a[least][least] {
            least = k;
        }
    }
    [v[0][least], v[1][least], v[2][least]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_least_eigenvector_of_a_flat_cloud_is_its_normal() {
        // Points spread in x and y, thin in a tilted direction.
        let n = [0.1f64, -0.05, 1.0];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let n = [n[0] / len, n[1] / len, n[2] / len];
        let cloud: Vec<[f64; 3]> = (0..400)
            .map(|k| {
                let x = f64::from(k % 20) * 0.01;
                let y = f64::from(k / 20) * 0.01;
                let z = -(n[0] * x + n[1] * y) / n[2] + 0.3;
                [x, y, z]
            })
            .collect();
        let plane = least_squares(cloud.iter().copied()).expect("enough points");
        for k in 0..3 {
            assert!((plane.normal[k] - n[k]).abs() < 1e-9, "{:?} vs {n:?}", plane.normal);
        }
        assert!(plane.height_m([0.0, 0.0, 0.3]).abs() < 1e-9);
    }
}
