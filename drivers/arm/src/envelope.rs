//! The base-frame envelope: the last check before bytes leave for the arm. Every tool pose written
//! into a URScript program or a MoveIt request (and the tool point of every joint set sent) must lie
//! inside it, in the controller's own base frame, after the calibration has mapped it there — so a
//! wrong calibration (a tilted table, a point touched off its mark) is caught on what the arm
//! receives, not only on the table-frame plan.
//!
//! The envelope is a vertical ring around the base's z axis: above `min_z_m` (the base's z = 0
//! plane minus a margin: the arm stands on or above the table), below `max_z_m`, no nearer the
//! base's axis than `min_radius_m` (the arm's own column) and no farther than `max_radius_m` (the
//! arm's reach plus the tool). It is symmetric about z, so ROS' `base_link` (UR's `base` turned
//! 180° about z) has the same envelope.

use serde::Deserialize;

use super::fields::in_range;

/// `[envelope]` of `arm.toml`: every field optional, the defaults from the arm's reach and the
/// mounting (see [`EnvelopeSection::resolve`]).
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeSection {
    /// Lowest tool point, base frame, metres (default [`DEFAULT_MIN_Z_M`]: the base plane minus 2 cm).
    #[serde(default)]
    pub min_z_m: Option<f64>,
    /// Highest tool point, base frame, metres (default: 1 m above the base).
    #[serde(default)]
    pub max_z_m: Option<f64>,
    /// Nearest horizontal distance of the tool from the base's z axis, metres (default 0.10).
    #[serde(default)]
    pub min_radius_m: Option<f64>,
    /// Farthest horizontal distance of the tool from the base's z axis, metres (default: the arm's
    /// reach plus the tool's length).
    #[serde(default)]
    pub max_radius_m: Option<f64>,
    /// Largest angle between the fitted table's normal and the base's z axis that a calibration
    /// may have, degrees (default [`DEFAULT_MAX_TABLE_TILT_DEG`]; raise it only for a table that
    /// really is tilted against the arm's mounting).
    #[serde(default)]
    pub max_table_tilt_deg: Option<f64>,
}

/// The default lowest tool point: the base's z = 0 plane minus a 2 cm margin.
pub const DEFAULT_MIN_Z_M: f64 = -0.02;
/// The default highest tool point, metres above the base.
pub const DEFAULT_MAX_Z_M: f64 = 1.0;
/// The default keep-out radius around the base's axis, metres.
pub const DEFAULT_MIN_RADIUS_M: f64 = 0.10;
/// The default largest tilt of a calibrated table against the base's z axis, degrees.
pub const DEFAULT_MAX_TABLE_TILT_DEG: f64 = 3.0;

/// The envelope in force, in the controller's base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseEnvelope {
    /// Lowest tool point, metres.
    pub min_z_m: f64,
    /// Highest tool point, metres.
    pub max_z_m: f64,
    /// Nearest horizontal distance from the base's axis, metres.
    pub min_radius_m: f64,
    /// Farthest horizontal distance from the base's axis, metres.
    pub max_radius_m: f64,
    /// Largest tilt of the calibrated table's normal against the base's z axis, radians.
    pub max_table_tilt_rad: f64,
}

impl EnvelopeSection {
    /// The envelope of an arm whose reach is `reach_m` carrying a tool `tool_length_m` long,
    /// with this section's overrides; refuses values that are not finite or make an empty ring,
    /// naming the field.
    pub fn resolve(&self, reach_m: f64, tool_length_m: f64) -> crate::error::Result<BaseEnvelope> {
        let e = BaseEnvelope {
            min_z_m: self.min_z_m.unwrap_or(DEFAULT_MIN_Z_M),
            max_z_m: self.max_z_m.unwrap_or(DEFAULT_MAX_Z_M),
            min_radius_m: self.min_radius_m.unwrap_or(DEFAULT_MIN_RADIUS_M),
            max_radius_m: self.max_radius_m.unwrap_or(reach_m + tool_length_m),
            max_table_tilt_rad: self
                .max_table_tilt_deg
                .unwrap_or(DEFAULT_MAX_TABLE_TILT_DEG)
                .to_radians(),
        };
        in_range(
            "envelope.max_table_tilt_deg",
            e.max_table_tilt_rad.to_degrees(),
            0.0,
            180.0,
        )?;
        in_range("envelope.min_z_m", e.min_z_m, -2.0, 2.0)?;
        in_range("envelope.max_z_m", e.max_z_m, e.min_z_m, 3.0)?;
        in_range("envelope.min_radius_m", e.min_radius_m, 0.0, 2.0)?;
        in_range("envelope.max_radius_m", e.max_radius_m, e.min_radius_m, 3.0)?;
        Ok(e)
    }
}

impl BaseEnvelope {
    /// `Ok` when the tool point `p_base` (base frame, metres) lies inside; otherwise why not, in
    /// words a person can act on.
    pub fn check(&self, p_base: [f64; 3]) -> Result<(), String> {
        let [x, y, z] = p_base;
        let at = format!("({x:.3}, {y:.3}, {z:.3}) m in the base frame");
        if !(x.is_finite() && y.is_finite() && z.is_finite()) {
            return Err(format!("a tool point is not a finite number: {at}"));
        }
        let r = x.hypot(y);
        if z < self.min_z_m {
            return Err(format!(
                "{at} is below the envelope's floor z = {:.3} m (is the calibration tilted or the table lower than the base?)",
                self.min_z_m
            ));
        }
        if z > self.max_z_m {
            return Err(format!("{at} is above the envelope's top z = {:.3} m", self.max_z_m));
        }
        if r < self.min_radius_m {
            return Err(format!(
                "{at} is {r:.3} m from the base's axis, inside the keep-out radius {:.3} m",
                self.min_radius_m
            ));
        }
        if r > self.max_radius_m {
            return Err(format!(
                "{at} is {r:.3} m from the base's axis, beyond the envelope's {:.3} m (the arm's reach)",
                self.max_radius_m
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ur5e() -> BaseEnvelope {
        EnvelopeSection::default()
            .resolve(0.85, 0.12)
            .expect("defaults resolve")
    }

    #[test]
    fn the_defaults_hold_the_table_and_refuse_below_the_base_plane() {
        let e = ur5e();
        assert!(e.check([0.5, 0.0, 0.1]).is_ok());
        assert!(e.check([0.75, 0.5, 0.0]).is_ok(), "the table's far corner is inside");
        let below = e.check([0.5, 0.0, -0.05]).expect_err("below the floor");
        assert!(below.contains("below the envelope's floor"), "{below}");
        assert!(e.check([1.2, 0.0, 0.1]).is_err(), "beyond the reach");
        assert!(e.check([0.02, 0.0, 0.3]).is_err(), "inside the arm's column");
        assert!(e.check([f64::NAN, 0.0, 0.3]).is_err());
    }

    #[test]
    fn overrides_are_checked_naming_the_field() {
        let s = EnvelopeSection {
            min_z_m: Some(0.5),
            max_z_m: Some(0.2),
            ..EnvelopeSection::default()
        };
        let err = format!("{:#}", s.resolve(0.85, 0.12).expect_err("empty"));
        assert!(err.contains("envelope.max_z_m"), "{err}");
        let s = EnvelopeSection {
            min_z_m: Some(-0.4),
            ..EnvelopeSection::default()
        };
        assert!(s.resolve(0.85, 0.12).expect("resolves").check([0.5, 0.0, -0.3]).is_ok());
    }
}
