//! The server's one door to the planner: sampler settings as the page edits them, and the frames,
//! chain ends and verdicts of a plan as the page shows them.
//!
//! Planning is the core's energy planner (`EbmPlanner`, the Langevin sampler over the library's
//! learned energies and the physical priors); this module only translates its types.

use serde::{Deserialize, Serialize};
use srem_core::{EbmPlanner, Goal, Library, SamplerSettings, Scene};

/// The sampler settings the page can change; `Default` is the planner's own.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// Langevin steps per chain.
    pub steps: usize,
    /// Chains run side by side; the best wins.
    pub chains: usize,
    /// Noise at the first step, metres (annealed to zero).
    pub noise: f64,
    /// Step size at the first step, metres.
    pub step_size: f64,
    /// Seed of the sampler's random draws.
    pub seed: u64,
}

impl Default for Settings {
    fn default() -> Self {
        let d = SamplerSettings::default();
        Settings {
            steps: d.n_steps,
            chains: d.n_chains,
            noise: d.noise_m,
            step_size: d.step_m,
            seed: d.seed,
        }
    }
}

impl Settings {
    /// Refuses settings outside what the server will run.
    pub fn validate(&self) -> anyhow::Result<()> {
        anyhow::ensure!(
            (1..=2000).contains(&self.steps),
            "settings.steps: {} is not in 1..=2000",
            self.steps
        );
        anyhow::ensure!(
            (1..=64).contains(&self.chains),
            "settings.chains: {} is not in 1..=64",
            self.chains
        );
        anyhow::ensure!(
            self.noise.is_finite() && (0.0..=0.2).contains(&self.noise),
            "settings.noise: {} is not in [0, 0.2]",
            self.noise
        );
        anyhow::ensure!(
            self.step_size.is_finite() && self.step_size > 0.0 && self.step_size <= 0.5,
            "settings.step_size: {} is not in (0, 0.5]",
            self.step_size
        );
        Ok(())
    }

    /// The planner's settings with these five replaced.
    pub fn to_sampler(self) -> SamplerSettings {
        let d = SamplerSettings::default();
        SamplerSettings {
            n_steps: self.steps,
            n_chains: self.chains,
            noise_m: self.noise,
            step_m: self.step_size,
            final_step_m: d.final_step_m.min(self.step_size),
            seed: self.seed,
            record_frames: true,
            ..d
        }
    }
}

/// One iteration of the winning chain.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Frame {
    /// Iteration index, 0 = the start.
    pub step: usize,
    /// Table-plane centre of every object of the scene, in scene order.
    pub centers: Vec<[f64; 2]>,
    /// Each goal term's energy, in goal order.
    pub term_energies: Vec<f32>,
    /// Energy of the physical priors (bounds, overlap).
    pub prior_energy: f32,
    /// Sum of the terms and the priors.
    pub total: f32,
}

/// Where one chain ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChainEnd {
    /// Table-plane centre of every object.
    pub centers: Vec<[f64; 2]>,
    /// Final total energy.
    pub total: f32,
    /// Terms its concepts do not call satisfied.
    pub n_unsatisfied: usize,
}

/// A term's verdict on the chosen layout.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verdict {
    /// The term's energy.
    pub energy: f32,
    /// The concept's own verdict (below its calibrated threshold).
    pub satisfied: bool,
}

/// A finished plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanOutcome {
    /// Every iteration of the winning chain.
    pub frames: Vec<Frame>,
    /// Every chain's end.
    pub chains: Vec<ChainEnd>,
    /// Index of the winning chain.
    pub best_chain: usize,
    /// The goal layout (the winning chain's end, with needless moves put back).
    pub layout: Vec<[f64; 2]>,
    /// Each term's verdict on `layout`.
    pub verdicts: Vec<Verdict>,
}

/// Runs the planner. `Ok(None)` when `should_stop` answered true: the sampler asks it before
/// every step and stops at once when a newer request has made the plan moot.
pub fn plan(
    scene: &Scene,
    goal: &Goal,
    library: &Library,
    settings: &Settings,
    should_stop: &dyn Fn() -> bool,
) -> anyhow::Result<Option<PlanOutcome>> {
    settings.validate()?;
    let sampler = settings.to_sampler();
    let planner = EbmPlanner::new(library.clone(), sampler);
    let mut rng = sampler.rng();
    let Some(result) = planner.sample_until(scene, goal, &mut rng, should_stop)? else {
        return Ok(None);
    };
    let frames = result
        .frames
        .iter()
        .map(|f| Frame {
            step: f.step,
            centers: f.centers.clone(),
            term_energies: f.term_energies.iter().map(|&e| e as f32).collect(),
            prior_energy: f.prior_energy as f32,
            total: f.total as f32,
        })
        .collect();
    let chains = result
        .chains
        .iter()
        .map(|c| ChainEnd {
            centers: c.layout.centers.clone(),
            total: c.total as f32,
            n_unsatisfied: c.n_unsatisfied,
        })
        .collect();
    let verdicts = result
        .terms
        .iter()
        .map(|t| Verdict {
            energy: t.energy as f32,
            satisfied: t.satisfied,
        })
        .collect();
    Ok(Some(PlanOutcome {
        frames,
        chains,
        best_chain: result.best_chain,
        layout: result.layout.centers,
        verdicts,
    }))
}

/// Plans again with the same settings (so the same frames, bit for bit) and returns the plan as
/// the bytes of a Rerun recording.
#[cfg(feature = "rerun")]
pub fn recording(
    scene: &Scene,
    goal: &Goal,
    library: &Library,
    settings: &Settings,
    instruction: &str,
    should_stop: &dyn Fn() -> bool,
) -> anyhow::Result<Option<Vec<u8>>> {
    settings.validate()?;
    let sampler = settings.to_sampler();
    let planner = EbmPlanner::new(library.clone(), sampler);
    let mut rng = sampler.rng();
    let Some(result) = planner.sample_until(scene, goal, &mut rng, should_stop)? else {
        return Ok(None);
    };
    let record = crate::record::PlanRecord {
        scene,
        goal,
        library,
        frames: &result.frames,
        instruction,
    };
    crate::record::recording_bytes(&record, should_stop)
}

/// Without the `rerun` feature there is nothing to record with.
#[cfg(not(feature = "rerun"))]
pub fn recording(
    _: &Scene,
    _: &Goal,
    _: &Library,
    _: &Settings,
    _: &str,
    _: &dyn Fn() -> bool,
) -> anyhow::Result<Option<Vec<u8>>> {
    anyhow::bail!("this server was built without the `rerun` feature, so it cannot write recordings")
}
