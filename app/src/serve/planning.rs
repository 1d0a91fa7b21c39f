//! The server's one door to the planner: sampler settings as the page edits them, and the core's
//! `Plan` of an instruction, as the page shows it.
//!
//! Planning is the core's one door from text to plan (`srem_plan::Instruction`, then
//! `Grounded::plan`: the energy planner, the Langevin sampler over the library's learned
//! energies and the physical priors); this module adds nothing to what it returns.

use serde::{Deserialize, Serialize};
use srem_plan::{FrameSink, Grounded, Library, Planned, SamplerSettings, Scene};

use super::words::SettingOutOfRange;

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
    /// Refuses settings outside what the server will run (a `SettingOutOfRange`, which says in
    /// words which setting and what it may be).
    pub fn validate(&self) -> anyhow::Result<()> {
        let whole = |field, label, value: usize, max: usize| SettingOutOfRange {
            field,
            label,
            value: value as f64,
            min: 1.0,
            min_excluded: false,
            max: max as f64,
            whole: true,
        };
        let fraction = |field, label, value: f64, min_excluded, max| SettingOutOfRange {
            field,
            label,
            value,
            min: 0.0,
            min_excluded,
            max,
            whole: false,
        };
        let in_range = |r: &SettingOutOfRange| {
            r.value.is_finite() && r.value <= r.max && (r.value > r.min || (!r.min_excluded && r.value == r.min))
        };
        for range in [
            whole("steps", "Steps", self.steps, 2000),
            whole("chains", "Chains", self.chains, 64),
            fraction("noise", "Noise", self.noise, false, 0.2),
            fraction("step_size", "Step size", self.step_size, true, 0.5),
        ] {
            if !in_range(&range) {
                return Err(range.into());
            }
        }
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

/// Runs the planner on an instruction read and grounded in `scene` (the core's one door from
/// text to plan). `Ok(None)` when `should_stop` answered true: the sampler asks it before
/// every step and stops at once when a newer request has made the plan moot. `sink` gets the
/// leading chain's frames while the sampler runs.
pub fn plan(
    scene: &Scene,
    grounded: Grounded,
    library: &Library,
    settings: &Settings,
    should_stop: &dyn Fn() -> bool,
    sink: &mut dyn FrameSink,
) -> anyhow::Result<Option<Planned>> {
    settings.validate()?;
    Ok(grounded.plan(scene, library, &settings.to_sampler(), should_stop, sink)?)
}

/// Plans again with the same settings (so the same frames, bit for bit) and returns the plan as
/// the bytes of a Rerun recording.
#[cfg(feature = "rerun")]
pub fn recording(
    scene: &Scene,
    grounded: Grounded,
    library: &Library,
    settings: &Settings,
    should_stop: &dyn Fn() -> bool,
) -> anyhow::Result<Option<Vec<u8>>> {
    let Some(planned) = plan(
        scene,
        grounded,
        library,
        settings,
        should_stop,
        &mut srem_plan::NoFrames,
    )?
    else {
        return Ok(None);
    };
    let record = crate::record::PlanRecord {
        scene,
        planned: &planned,
        library,
        execution: None,
    };
    crate::record::recording_bytes(&record, should_stop)
}

/// Without the `rerun` feature there is nothing to record with.
#[cfg(not(feature = "rerun"))]
pub fn recording(
    _: &Scene,
    _: Grounded,
    _: &Library,
    _: &Settings,
    _: &dyn Fn() -> bool,
) -> anyhow::Result<Option<Vec<u8>>> {
    anyhow::bail!("this server was built without the `rerun` feature, so it cannot write recordings")
}
