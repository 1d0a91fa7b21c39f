//! Trapezoidal speed profiles: accelerate, cruise, decelerate over a distance, starting and ending at
//! rest (a triangle when the distance is too short to reach the cruise speed).

/// A rest-to-rest trapezoid over `distance` (any unit) with a speed and acceleration cap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Trapezoid {
    distance: f64,
    accel: f64,
    peak_speed: f64,
    accel_time_s: f64,
    duration_s: f64,
}

impl Trapezoid {
    /// The fastest profile over `distance ≥ 0` with `speed > 0` and `accel > 0`.
    pub(crate) fn new(distance: f64, speed: f64, accel: f64) -> Self {
        let peak_speed = speed.min((distance * accel).sqrt());
        if peak_speed <= 0.0 {
            return Self {
                distance: 0.0,
                accel,
                peak_speed: 0.0,
                accel_time_s: 0.0,
                duration_s: 0.0,
            };
        }
        let accel_time_s = peak_speed / accel;
        // Accelerating and decelerating cover peak²/accel; the rest is cruised.
        let cruise_time_s = (distance - peak_speed * accel_time_s) / peak_speed;
        Self {
            distance,
            accel,
            peak_speed,
            accel_time_s,
            duration_s: 2.0 * accel_time_s + cruise_time_s.max(0.0),
        }
    }

    pub(crate) fn duration_s(&self) -> f64 {
        self.duration_s
    }

    pub(crate) fn peak_speed(&self) -> f64 {
        self.peak_speed
    }

    /// Distance covered at time `t_s` (clamped to the profile's span).
    pub(crate) fn position_at(&self, t_s: f64) -> f64 {
        if self.duration_s <= 0.0 {
            return self.distance;
        }
        let t = t_s.clamp(0.0, self.duration_s);
        let ta = self.accel_time_s;
        if t < ta {
            0.5 * self.accel * t * t
        } else if t <= self.duration_s - ta {
            0.5 * self.accel * ta * ta + self.peak_speed * (t - ta)
        } else {
            let left = self.duration_s - t;
            self.distance - 0.5 * self.accel * left * left
        }
    }

    /// Speed at time `t_s`.
    pub(crate) fn speed_at(&self, t_s: f64) -> f64 {
        if t_s <= 0.0 || t_s >= self.duration_s {
            return 0.0;
        }
        (self.accel * t_s)
            .min(self.peak_speed)
            .min(self.accel * (self.duration_s - t_s))
    }
}
