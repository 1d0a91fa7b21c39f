//! The energy planner: a goal's terms looked up in the concept library (`term_models.rs`), checked
//! for pairs that cannot hold together (`conflicts.rs`), then the Langevin sampler.
//!
//! Layouts are chosen by the learned energies and the physical priors alone; no rule for any concept
//! lives here.

use rand_chacha::ChaCha8Rng;

use crate::conflicts::find_conflicts;
use crate::error::Result;
use crate::goal::{Goal, Layout};
use crate::library::Library;
use crate::plan::Plan;
use crate::planner::Planner;
use crate::program::Program;
use crate::sample::{FrameSink, SampleResult, SamplerSettings, TermModel, sample, sample_watched};
use crate::scene::Scene;
use crate::term_models::term_models;

/// Plans with the library's learned energies.
#[derive(Debug, Clone)]
pub struct EbmPlanner {
    library: Library,
    settings: SamplerSettings,
}

impl EbmPlanner {
    /// A planner over this library with these sampler settings.
    pub fn new(library: Library, settings: SamplerSettings) -> Self {
        EbmPlanner { library, settings }
    }

    /// The sampler settings in use.
    pub fn settings(&self) -> &SamplerSettings {
        &self.settings
    }

    /// The library in use.
    pub fn library(&self) -> &Library {
        &self.library
    }

    /// One model per term of `goal`: the concept's energy, threshold, floor and overlap rule.
    pub fn models(&self, scene: &Scene, goal: &Goal) -> Result<Vec<TermModel>> {
        term_models(&self.library, scene, goal)
    }

    /// Checks `goal`'s terms for pairs that cannot hold together (`find_conflicts`, handed to
    /// `sink` before sampling), samples a goal layout and makes it a [`Plan`]: the settled layout,
    /// what moved, the actions in order, every term's verdict and the conflicts. `Ok(None)` once
    /// `should_stop` answers true; `sink` gets the frames it wants while the sampler runs.
    pub fn plan_goal(
        &self,
        scene: &Scene,
        program: &Program,
        goal: &Goal,
        rng: &mut ChaCha8Rng,
        should_stop: &dyn Fn() -> bool,
        sink: &mut dyn FrameSink,
    ) -> Result<Option<Plan>> {
        let models = self.models(scene, goal)?;
        self.settings.check_limits(goal)?;
        let Some(conflicts) = find_conflicts(&self.library, scene, goal, should_stop)? else {
            return Ok(None);
        };
        sink.conflicts(&conflicts);
        let Some(result) = sample_watched(scene, goal, &models, &self.settings, rng, should_stop, sink)? else {
            return Ok(None);
        };
        Plan::new(scene, program, goal, conflicts, result).map(Some)
    }

    /// Samples a goal layout for `goal`, with every frame and chain.
    pub fn sample(&self, scene: &Scene, goal: &Goal, rng: &mut ChaCha8Rng) -> Result<SampleResult> {
        let models = self.models(scene, goal)?;
        sample(scene, goal, &models, &self.settings, rng)
    }

    /// As [`EbmPlanner::sample`], ending early with `Ok(None)` once `should_stop` answers true.
    pub fn sample_until(
        &self,
        scene: &Scene,
        goal: &Goal,
        rng: &mut ChaCha8Rng,
        should_stop: &dyn Fn() -> bool,
    ) -> Result<Option<SampleResult>> {
        let models = self.models(scene, goal)?;
        crate::sample::sample_until(scene, goal, &models, &self.settings, rng, should_stop)
    }
}

impl Planner for EbmPlanner {
    fn name(&self) -> &str {
        "ebm"
    }

    fn plan(&self, scene: &Scene, goal: &Goal, rng: &mut ChaCha8Rng) -> Result<Layout> {
        Ok(self.sample(scene, goal, rng)?.layout)
    }
}
