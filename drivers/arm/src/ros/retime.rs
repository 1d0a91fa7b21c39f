//! Our own timing of every trajectory MoveIt returns (its timing differs by distro and config): a
//! rest-to-rest profile along the path so that no joint's speed exceeds its cap and the tool's
//! sampled speed stays under its cap, whatever times MoveIt put on the points. Pure.
//!
//! Each interval gets the least time at which every joint and the tool stay under their caps
//! (`τ`); a trapezoid in that "time at the caps" then adds the speed-up and the slow-down at the
//! tool's acceleration, and never runs faster than the caps (`dτ/dt ≤ 1`), so every interval's
//! mean speed and every point's velocity are within the caps; where the controller's cubic
//! between two points would still run faster than a joint's cap, the whole path slows down.

use crate::error::{ArmError, Result};

/// Two consecutive points further apart than this in any joint are a jump (refused).
pub const MAX_JOINT_STEP_RAD: f64 = 0.1;

/// Speed caps.
#[derive(Debug, Clone, PartialEq)]
pub struct Caps {
    /// Per joint, rad/s.
    pub joint_speed_rad_s: Vec<f64>,
    /// The tool, m/s.
    pub tool_speed_m_s: f64,
    /// The tool's acceleration, m/s² (shapes the speed-up and slow-down).
    pub tool_accel_m_s2: f64,
}

/// A timed path: positions with their times and velocities.
#[derive(Debug, Clone, PartialEq)]
pub struct Timed {
    /// Time of each point from the start, seconds (0 first, strictly increasing).
    pub time_s: Vec<f64>,
    /// Joint velocities at each point, rad/s (zero at both ends).
    pub velocity_rad_s: Vec<Vec<f64>>,
}

impl Timed {
    /// The duration, seconds.
    pub fn duration_s(&self) -> f64 {
        self.time_s.last().copied().unwrap_or(0.0)
    }
}

/// Times `joints_rad` (one row per point) whose tool positions are `tool_m` under `caps`.
pub fn retime(joints_rad: &[Vec<f64>], tool_m: &[[f64; 3]], caps: &Caps) -> Result<Timed> {
    let n_joints = joints_rad.first().map_or(0, Vec::len);
    if joints_rad.len() < 2 || tool_m.len() != joints_rad.len() {
        return Err(ArmError::Trajectory {
            problem: format!(
                "a trajectory needs at least 2 points with a tool position each; it has {} points and {} tool positions",
                joints_rad.len(),
                tool_m.len()
            ),
        });
    }
    for (i, q) in joints_rad.iter().enumerate() {
        if q.len() != n_joints || caps.joint_speed_rad_s.len() != n_joints {
            return Err(ArmError::Trajectory {
                problem: format!(
                    "point {i} has {} joints; the first has {n_joints} and the caps name {}",
                    q.len(),
                    caps.joint_speed_rad_s.len()
                ),
            });
        }
        if !q.iter().chain(&tool_m[i]).all(|v| v.is_finite()) {
            return Err(ArmError::Trajectory {
                problem: format!("point {i} has a position that is not a finite number"),
            });
        }
    }
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !(caps.joint_speed_rad_s.iter().all(|v| positive(*v))
        && positive(caps.tool_speed_m_s)
        && positive(caps.tool_accel_m_s2))
    {
        return Err(ArmError::Trajectory {
            problem: format!("the speed caps must be positive numbers: {caps:?}"),
        });
    }
    // Time at the caps of each interval.
    let mut tau = vec![0.0];
    for i in 1..joints_rad.len() {
        let mut dt = 0.0_f64;
        for j in 0..n_joints {
            let step = (joints_rad[i][j] - joints_rad[i - 1][j]).abs();
            if step > MAX_JOINT_STEP_RAD {
                return Err(ArmError::Trajectory {
                    problem: format!(
                        "joint {j} jumps {step:.3} rad between points {} and {i} (> {MAX_JOINT_STEP_RAD} rad): refused",
                        i - 1
                    ),
                });
            }
            dt = dt.max(step / caps.joint_speed_rad_s[j]);
        }
        let tool_step = (0..3)
            .map(|k| (tool_m[i][k] - tool_m[i - 1][k]).powi(2))
            .sum::<f64>()
            .sqrt();
        dt = dt.max(tool_step / caps.tool_speed_m_s);
        // Coincident points still take a moment, so times strictly increase.
        tau.push(tau[i - 1] + dt.max(1e-4));
    }
    let total_tau = tau[tau.len() - 1];
    // Progress u(t) runs 0 → total_tau with du/dt ≤ 1 and |d²u/dt²| ≤ alpha: the tool's
    // acceleration at its cap speed.
    let alpha = caps.tool_accel_m_s2 / caps.tool_speed_m_s;
    let profile = Trapezoid::new(total_tau, alpha);
    let time_s: Vec<f64> = tau.iter().map(|u| profile.time_at(*u)).collect();
    // Velocities: the slower of the two neighbouring intervals' speeds, zero where a joint turns
    // back and at the ends, so a cubic through the points does not overshoot between them.
    let interval_velocity =
        |i: usize, j: usize| (joints_rad[i][j] - joints_rad[i - 1][j]) / (time_s[i] - time_s[i - 1]);
    let last = joints_rad.len() - 1;
    let mut velocity_rad_s: Vec<Vec<f64>> = (0..=last)
        .map(|i| {
            (0..n_joints)
                .map(|j| {
                    if i == 0 || i == last {
                        return 0.0;
                    }
                    let (a, b) = (interval_velocity(i, j), interval_velocity(i + 1, j));
                    if a * b <= 0.0 {
                        0.0
                    } else {
                        a.signum() * a.abs().min(b.abs())
                    }
                })
                .collect()
        })
        .collect();
    // The controller interpolates positions and velocities with cubics: where a cubic would run
    // faster than a cap between points, slow the whole path down by that much (times × k,
    // velocities / k keep the same curves).
    let mut worst = 1.0_f64;
    for i in 1..=last {
        for j in 0..n_joints {
            let peak = hermite_peak_speed(interval_velocity(i, j), velocity_rad_s[i - 1][j], velocity_rad_s[i][j]);
            worst = worst.max(peak / caps.joint_speed_rad_s[j]);
        }
    }
    let mut time_s = time_s;
    if worst > 1.0 {
        for t in &mut time_s {
            *t *= worst;
        }
        for v in velocity_rad_s.iter_mut().flatten() {
            *v /= worst;
        }
    }
    Ok(Timed { time_s, velocity_rad_s })
}

/// The fastest speed of a cubic Hermite segment with mean speed `secant` and end speeds `v0`,
/// `v1`: `p'(u) = 6u(1−u)·secant + (3u²−4u+1)·v0 + (3u²−2u)·v1` over `u ∈ [0, 1]`.
pub fn hermite_peak_speed(secant: f64, v0: f64, v1: f64) -> f64 {
    let speed =
        |u: f64| 6.0 * u * (1.0 - u) * secant + (3.0 * u * u - 4.0 * u + 1.0) * v0 + (3.0 * u * u - 2.0 * u) * v1;
    let mut peak = v0.abs().max(v1.abs());
    let a = -6.0 * secant + 3.0 * v0 + 3.0 * v1;
    let b = 6.0 * secant - 4.0 * v0 - 2.0 * v1;
    if a != 0.0 {
        let u = -b / (2.0 * a);
        if (0.0..=1.0).contains(&u) {
            peak = peak.max(speed(u).abs());
        }
    }
    peak
}

/// A rest-to-rest trapezoid of progress `total` at peak rate 1 and acceleration `alpha`.
struct Trapezoid {
    total: f64,
    alpha: f64,
    peak: f64,
    t_ramp: f64,
    u_ramp: f64,
}

impl Trapezoid {
    fn new(total: f64, alpha: f64) -> Trapezoid {
        // The peak is 1 unless the path is too short to reach it.
        let peak = (total * alpha).sqrt().min(1.0);
        let t_ramp = peak / alpha;
        let u_ramp = 0.5 * peak * t_ramp;
        Trapezoid {
            total,
            alpha,
            peak,
            t_ramp,
            u_ramp,
        }
    }

    /// The time at which progress `u` is reached.
    fn time_at(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, self.total);
        let cruise_t = (self.total - 2.0 * self.u_ramp).max(0.0) / self.peak;
        if u <= self.u_ramp {
            (2.0 * u / self.alpha).sqrt()
        } else if u <= self.total - self.u_ramp {
            self.t_ramp + (u - self.u_ramp) / self.peak
        } else {
            let left = (self.total - u).max(0.0);
            2.0 * self.t_ramp + cruise_t - (2.0 * left / self.alpha).sqrt()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn caps(n: usize) -> Caps {
        Caps {
            joint_speed_rad_s: vec![0.5; n],
            tool_speed_m_s: 0.1,
            tool_accel_m_s2: 0.3,
        }
    }

    #[test]
    fn a_straight_line_takes_its_length_over_the_speed_plus_the_ramps() {
        let n = 101;
        let joints: Vec<Vec<f64>> = (0..n).map(|i| vec![i as f64 * 1e-3; 6]).collect();
        let tool: Vec<[f64; 3]> = (0..n).map(|i| [i as f64 * 0.003, 0.0, 0.2]).collect();
        let t = retime(&joints, &tool, &caps(6)).expect("timed");
        // 0.3 m at 0.1 m/s, plus one ramp's time (v/a = 1/3 s).
        assert!((t.duration_s() - (3.0 + 1.0 / 3.0)).abs() < 1e-9, "{}", t.duration_s());
        assert_eq!(t.time_s[0], 0.0);
        assert!(t.velocity_rad_s[0].iter().all(|v| *v == 0.0));
        assert!(t.velocity_rad_s[n - 1].iter().all(|v| *v == 0.0));
    }

    #[test]
    fn a_joint_jump_is_refused_naming_the_joint_and_points() {
        let joints = vec![vec![0.0, 0.0], vec![0.0, 0.25]];
        let tool = vec![[0.0; 3], [0.0; 3]];
        let e = retime(&joints, &tool, &caps(2)).expect_err("refused");
        assert_eq!(
            e.to_string(),
            "joint 1 jumps 0.250 rad between points 0 and 1 (> 0.1 rad): refused"
        );
    }

    #[test]
    fn bad_shapes_and_numbers_are_refused() {
        assert!(retime(&[vec![0.0]], &[[0.0; 3]], &caps(1)).is_err());
        assert!(retime(&[vec![0.0], vec![f64::NAN]], &[[0.0; 3]; 2], &caps(1)).is_err());
        assert!(retime(&[vec![0.0], vec![0.0, 1.0]], &[[0.0; 3]; 2], &caps(1)).is_err());
    }

    proptest! {
        #[test]
        fn no_joint_and_no_tool_speed_exceeds_its_cap(
            steps in proptest::collection::vec((proptest::collection::vec(-0.1f64..0.1, 6), proptest::collection::vec(-0.01f64..0.01, 3)), 1..80),
            joint_cap in 0.05f64..1.05,
            tool_cap in 0.01f64..0.25,
            accel in 0.05f64..1.2,
        ) {
            let mut joints = vec![vec![0.0; 6]];
            let mut tool = vec![[0.3, 0.0, 0.2]];
            for (dq, dp) in &steps {
                let q: Vec<f64> = joints[joints.len() - 1].iter().zip(dq).map(|(a, b)| a + b).collect();
                let last = tool[tool.len() - 1];
                joints.push(q);
                tool.push([last[0] + dp[0], last[1] + dp[1], last[2] + dp[2]]);
            }
            let caps = Caps { joint_speed_rad_s: vec![joint_cap; 6], tool_speed_m_s: tool_cap, tool_accel_m_s2: accel };
            let t = retime(&joints, &tool, &caps).expect("timed");
            let eps = 1e-9;
            for i in 1..joints.len() {
                let dt = t.time_s[i] - t.time_s[i - 1];
                prop_assert!(dt > 0.0);
                for j in 0..6 {
                    prop_assert!((joints[i][j] - joints[i - 1][j]).abs() / dt <= joint_cap * (1.0 + eps));
                }
                let d = ((0..3).map(|k| (tool[i][k] - tool[i - 1][k]).powi(2)).sum::<f64>()).sqrt();
                prop_assert!(d / dt <= tool_cap * (1.0 + eps));
            }
            for v in &t.velocity_rad_s {
                for x in v {
                    prop_assert!(x.abs() <= joint_cap * (1.0 + eps));
                }
            }
            // Between points too, as the controller's cubics run.
            for i in 1..joints.len() {
                let dt = t.time_s[i] - t.time_s[i - 1];
                for j in 0..6 {
                    let secant = (joints[i][j] - joints[i - 1][j]) / dt;
                    let (v0, v1) = (t.velocity_rad_s[i - 1][j], t.velocity_rad_s[i][j]);
                    for k in 0..=20 {
                        let u = f64::from(k) / 20.0;
                        let speed = 6.0 * u * (1.0 - u) * secant + (3.0 * u * u - 4.0 * u + 1.0) * v0 + (3.0 * u * u - 2.0 * u) * v1;
                        prop_assert!(speed.abs() <= joint_cap * (1.0 + 1e-6), "joint {} between points {} and {}: {} rad/s", j, i - 1, i, speed);
                    }
                }
            }
        }
    }
}
