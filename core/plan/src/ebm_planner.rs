//! The energy planner: a goal's terms looked up in the concept library, then the Langevin sampler.
//!
//! Layouts are chosen by the learned energies and the physical priors alone; no rule for any concept
//! lives here. Whether a relation lets its subjects overlap its references comes from the concept's
//! card (`allows_overlap`, set by training from its examples) or, for a card that does not say, from
//! the concept's own verdict on each pair set concentrically.

use rand_chacha::ChaCha8Rng;

use crate::concept::TrainingFigures;
use crate::energy::{BoxPair, ConceptEnergy};
use crate::error::{Error, Result};
use crate::goal::{Goal, Layout, Term};
use crate::library::Library;
use crate::plan::Plan;
use crate::planner::Planner;
use crate::program::Program;
use crate::sample::{FrameSink, SampleResult, SamplerSettings, TermModel, sample, sample_watched};
use crate::scene::Scene;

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

    /// Samples a goal layout for `goal` and makes it a [`Plan`]: the settled layout, what moved,
    /// the actions in order and every term's verdict. `Ok(None)` once `should_stop` answers true;
    /// `sink` gets the frames it wants while the sampler runs.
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
        let Some(result) = sample_watched(scene, goal, &models, &self.settings, rng, should_stop, sink)? else {
            return Ok(None);
        };
        Plan::new(scene, program, goal, result).map(Some)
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

/// One model per term of `goal`, from the library: the concept's energy, its calibrated threshold,
/// its floor (the median energy of its augmented examples) and whether its pairs may overlap.
/// The sampler and the landscape both resolve terms this way.
pub fn term_models(library: &Library, scene: &Scene, goal: &Goal) -> Result<Vec<TermModel>> {
    goal.terms.iter().map(|term| model(library, scene, term)).collect()
}

fn model(library: &Library, scene: &Scene, term: &Term) -> Result<TermModel> {
    let name = term.concept();
    let energy = library.energy(name)?.clone();
    let card = &library
        .get(name)
        .ok_or_else(|| Error::UnknownConcept {
            concept: name.to_string(),
        })?
        .card;
    let threshold = card.threshold.ok_or_else(|| {
        Error::invalid(format!(
            "concept {name:?} has no calibrated threshold in its card; retrain it with `srem train`"
        ))
    })?;
    let allows_overlap = match (term, &energy, card.allows_overlap) {
        (_, _, Some(flag)) => flag,
        (
            Term::Relation {
                subjects, references, ..
            },
            ConceptEnergy::Relation(relation),
            None,
        ) => concentric_pairs_hold(scene, subjects, references, relation.as_ref(), threshold),
        _ => false,
    };
    // The median energy of the concept's augmented examples: a layout that typical holds.
    let floor = card.training.as_ref().and_then(TrainingFigures::positive_p50);
    Ok(TermModel {
        energy,
        threshold,
        allows_overlap,
        floor,
    })
}

/// Whether the concept holds for every pair with the subject's centre on the reference's centre.
fn concentric_pairs_hold(
    scene: &Scene,
    subjects: &[usize],
    references: &[usize],
    relation: &dyn crate::energy::RelationEnergy,
    threshold: f32,
) -> bool {
    let size = |i: usize| {
        let s = scene.objects[i].footprint().size();
        [s[0] as f32, s[1] as f32]
    };
    let pairs: Vec<BoxPair> = subjects
        .iter()
        .flat_map(|&s| {
            references.iter().map(move |&r| {
                let c = scene.objects[r].center_xy();
                let c = [c[0] as f32, c[1] as f32];
                BoxPair {
                    subject_center: c,
                    subject_size: size(s),
                    reference_center: c,
                    reference_size: size(r),
                }
            })
        })
        .collect();
    let mut energy = vec![0.0; pairs.len()];
    relation.energy(&pairs, &mut energy);
    !pairs.is_empty() && energy.iter().all(|&e| e < threshold)
}
