//! The sampler's settings, and the limits that bound one request's time and memory.

use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::goal::{Goal, Term};

/// Most members of one shape term: a shape's attention is quadratic in its members, so this bounds
/// the time and memory of one evaluation.
pub const MAX_SHAPE_MEMBERS: usize = 32;
/// Most subject × reference pairs of one relation term.
pub const MAX_RELATION_PAIRS: usize = 1024;
/// Most terms of one goal.
pub const MAX_TERMS: usize = 64;
/// Most values the trajectory of one batch holds while it runs: steps × chains × (movable objects
/// + terms), each a centre or an energy of 8 to 16 bytes, so at most 32 MiB.
pub const MAX_TRAJECTORY_VALUES: usize = 1 << 21;
/// Relation pairs evaluated between two looks at `should_stop` (a multiple of the networks' chunk).
pub(super) const ROWS_PER_CHECK: usize = 4096;
/// Members² of the shape sets evaluated between two looks at `should_stop`.
pub(super) const SHAPE_WORK_PER_CHECK: usize = 16_384;

/// The sampler's knobs, with the planner's defaults. The UI exposes them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SamplerSettings {
    /// Energy evaluations per chain; the last one has no update after it.
    pub n_steps: usize,
    /// Chains in the batch: the first starts from the current layout, the others from random layouts.
    pub n_chains: usize,
    /// Batches of chains at most. When no chain of a batch ends with every term holding and the
    /// layout physical, another batch is run from new random layouts; the best batch's best chain
    /// wins. A chain that starts on a flat stretch of energy, far from where a term holds, can end
    /// where it started; more starts find the way.
    pub max_rounds: usize,
    /// Largest move of one coordinate in one step at the start, metres (the preconditioned step size).
    pub step_m: f64,
    /// Step size at the last step, metres; the step shrinks geometrically from `step_m` to this.
    pub final_step_m: f64,
    /// Standard deviation of the noise added to each coordinate at the first step, metres.
    pub noise_m: f64,
    /// Share of the steps after which the noise has been annealed to zero (0 to 1).
    pub noise_until: f64,
    /// Seed of the RNG, for callers that build it from the settings (`SamplerSettings::rng`).
    pub seed: u64,
    /// Weight of the physical priors, per square metre of violation.
    pub prior_weight: f64,
    /// Gap kept between footprints by the no-overlap prior, metres.
    pub clearance_m: f64,
    /// Whether to record every step of the winning chain (for replay); off saves time in benchmarks.
    pub record_frames: bool,
}

impl Default for SamplerSettings {
    fn default() -> Self {
        SamplerSettings {
            n_steps: 100,
            n_chains: 8,
            max_rounds: 5,
            step_m: 0.03,
            final_step_m: 0.001,
            noise_m: 0.01,
            noise_until: 0.6,
            seed: 0,
            prior_weight: 1.0e4,
            clearance_m: 0.005,
            record_frames: true,
        }
    }
}

impl SamplerSettings {
    /// The RNG these settings name.
    pub fn rng(&self) -> ChaCha8Rng {
        ChaCha8Rng::seed_from_u64(self.seed)
    }

    pub(super) fn check(&self) -> Result<()> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if self.n_steps == 0 || self.n_chains == 0 || self.max_rounds == 0 {
            return Err(Error::invalid(
                "sampler settings: n_steps, n_chains and max_rounds must be at least 1",
            ));
        }
        if !positive(self.step_m) || !positive(self.final_step_m) {
            return Err(Error::invalid(
                "sampler settings: step_m and final_step_m must be positive metres",
            ));
        }
        if !(self.noise_m.is_finite() && self.noise_m >= 0.0 && (0.0..=1.0).contains(&self.noise_until)) {
            return Err(Error::invalid(
                "sampler settings: noise_m must be ≥ 0 and noise_until within [0, 1]",
            ));
        }
        if !(self.prior_weight.is_finite()
            && self.prior_weight >= 0.0
            && self.clearance_m.is_finite()
            && self.clearance_m >= 0.0)
        {
            return Err(Error::invalid(
                "sampler settings: prior_weight and clearance_m must be ≥ 0",
            ));
        }
        Ok(())
    }

    /// Refuses a problem whose one batch would hold more than the limits allow: shapes of more
    /// than `MAX_SHAPE_MEMBERS` members, relations of more than `MAX_RELATION_PAIRS` pairs, goals
    /// of more than `MAX_TERMS` terms, and a recorded trajectory of more than
    /// `MAX_TRAJECTORY_VALUES` values. Each refusal is an `Error::Limit` naming its limit.
    pub fn check_limits(&self, goal: &Goal) -> Result<()> {
        Error::check_limit("terms of the goal", goal.terms.len(), MAX_TERMS, "MAX_TERMS")?;
        for term in &goal.terms {
            match term {
                Term::Relation {
                    concept,
                    subjects,
                    references,
                } => Error::check_limit(
                    format!("subject × reference pairs of {concept:?}"),
                    subjects.len().saturating_mul(references.len()),
                    MAX_RELATION_PAIRS,
                    "MAX_RELATION_PAIRS",
                )?,
                Term::Shape { concept, members } => Error::check_limit(
                    format!("members of the shape {concept:?}"),
                    members.len(),
                    MAX_SHAPE_MEMBERS,
                    "MAX_SHAPE_MEMBERS",
                )?,
            }
        }
        if self.record_frames {
            let values = self
                .n_steps
                .saturating_mul(self.n_chains)
                .saturating_mul(goal.movable.len() + goal.terms.len());
            Error::check_limit(
                "steps × chains × (movable objects + terms) of the trajectory",
                values,
                MAX_TRAJECTORY_VALUES,
                "MAX_TRAJECTORY_VALUES",
            )?;
        }
        Ok(())
    }
}
