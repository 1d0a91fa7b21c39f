//! The simulator's settings: time step, materials, suction and settling, with the values used
//! when nothing else is said.

use serde::{Deserialize, Serialize};

use crate::error::SimError;

/// One physics step, seconds (Ravens' 240 Hz).
pub const DT_S: f64 = 1.0 / 240.0;

/// Gravity along −z, m/s².
pub const GRAVITY_M_PER_S2: f64 = 9.81;

/// The suction cup and its force limit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SuctionConfig {
    /// With `false` the cup never seals: no pick can succeed.
    pub enabled: bool,
    /// The joint breaks when its force stays above this for `break_steps` steps, newtons.
    /// A Ø 20 mm cup at −60 kPa holds about 18.8 N; Ravens caps its constraint at 50 N.
    pub force_limit_n: f64,
    /// Consecutive steps above the limit that break the seal.
    pub break_steps: u32,
    /// The contact normal must be within this angle of the cup's axis to seal, degrees.
    pub seal_max_angle_deg: f64,
    /// Radius of the cup, metres.
    pub cup_radius_m: f64,
    /// Length of the cup body behind the tool point, metres.
    pub cup_length_m: f64,
}

impl Default for SuctionConfig {
    fn default() -> Self {
        SuctionConfig {
            enabled: true,
            force_limit_n: 20.0,
            break_steps: 3,
            seal_max_angle_deg: 20.0,
            cup_radius_m: 0.01,
            cup_length_m: 0.03,
        }
    }
}

/// Everything that shapes a simulation besides the scene and the plan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimConfig {
    /// Coulomb friction of every surface (objects, table, cup).
    pub friction: f64,
    /// Density of every object, kg/m³. 780 makes a 4 cm cube 0.050 kg (Ravens' blocks are 0.01 kg
    /// with a fake inertia of 1 kg·m²; here mass and inertia both follow the geometry).
    pub density_kg_per_m3: f64,
    /// The suction cup.
    pub suction: SuctionConfig,
    /// An object counts as at rest below this speed, m/s (Ravens' `is_static`).
    pub rest_speed_m_per_s: f64,
    /// And below this spin, rad/s.
    pub rest_spin_rad_per_s: f64,
    /// Longest wait for the scene to come to rest, seconds of simulated time.
    pub max_settle_s: f64,
    /// Penetration tolerated between objects at the start, metres.
    pub overlap_tolerance_m: f64,
    /// Solver iterations per step (rapier's substeps).
    pub solver_iterations: usize,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            friction: 0.9,
            density_kg_per_m3: 780.0,
            suction: SuctionConfig::default(),
            rest_speed_m_per_s: 5e-3,
            rest_spin_rad_per_s: 0.05,
            max_settle_s: 5.0,
            overlap_tolerance_m: 1e-3,
            solver_iterations: 4,
        }
    }
}

impl SimConfig {
    /// Checks every number, naming the first bad field.
    pub fn validate(&self) -> Result<(), SimError> {
        let positive = [
            ("config.friction", self.friction),
            ("config.density_kg_per_m3", self.density_kg_per_m3),
            ("config.suction.force_limit_n", self.suction.force_limit_n),
            ("config.suction.cup_radius_m", self.suction.cup_radius_m),
            ("config.suction.cup_length_m", self.suction.cup_length_m),
            ("config.rest_speed_m_per_s", self.rest_speed_m_per_s),
            ("config.rest_spin_rad_per_s", self.rest_spin_rad_per_s),
            ("config.max_settle_s", self.max_settle_s),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(SimError::invalid(
                    field,
                    format!("must be positive and finite, got {value}"),
                ));
            }
        }
        if !(self.overlap_tolerance_m.is_finite() && self.overlap_tolerance_m >= 0.0) {
            return Err(SimError::invalid(
                "config.overlap_tolerance_m",
                "must be finite and not negative",
            ));
        }
        let angle = self.suction.seal_max_angle_deg;
        if !(angle.is_finite() && angle > 0.0 && angle < 90.0) {
            return Err(SimError::invalid(
                "config.suction.seal_max_angle_deg",
                "must lie in (0, 90)",
            ));
        }
        if self.solver_iterations == 0 || self.solver_iterations > 64 {
            return Err(SimError::invalid("config.solver_iterations", "must lie in 1..=64"));
        }
        if self.suction.break_steps == 0 {
            return Err(SimError::invalid("config.suction.break_steps", "must be at least 1"));
        }
        Ok(())
    }
}
