//! `srem-train`: training a concept's energy network from its example set: contrastive divergence with a
//! replay buffer, the L2 energy regulariser and the KL term of improved contrastive divergence
//! (Du et al. 2021), optimised with Adam and gradient-norm clipping in burn.
//!
//! Burn has first-order gradients only. The KL term `E_θ̄(x − η∇ₓE_θ(x))` has the parameter
//! gradient `−η·∂/∂θ [vᵀ∇ₓE_θ(x)]` with `v = ∇ₓE_θ̄(x_kl)` held constant, and `vᵀ∇ₓE_θ(x)` is
//! the central difference `[E_θ(x + εv) − E_θ(x − εv)] / 2ε`; so the loss carries
//! `−η/(2ε)·[E(x + εv) − E(x − εv)]`, whose gradient burn computes.
//!
//! The training-time Langevin chains run on the hand-written inference pass (`energy/`) with the
//! current weights, which is many times faster than burn's autodiff on these small batches.
//! Deterministic for a seed: every draw comes from one `ChaCha8Rng`, weights are initialised from
//! it, and the flex backend runs on the calling thread.

mod buffer;
mod data;
mod loss;
mod nets;
mod relation;
mod run;
mod shape;
#[cfg(test)]
mod tests;

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng as _;
use srem_plan::{ConceptCard, ConceptKind, ExampleSet, Result};

use crate::run::Hyper;
pub use crate::run::{SAMPLES_EVERY_STEPS, SampleBox, SampleRole, TrainProgress, TrainSettings, TrainedConcept};

/// Trains a concept from its examples. `progress` is called after every step and may return
/// `false` to cancel, which ends the run with an error and no result.
pub fn train_concept(
    set: &ExampleSet,
    settings: &TrainSettings,
    progress: &mut dyn FnMut(&TrainProgress) -> bool,
) -> Result<TrainedConcept> {
    train_concept_until(set, settings, progress, &|| false)
}

/// As [`train_concept`], and `should_stop` is also asked within a step (between the Langevin
/// iterations of a shape's negatives, and during calibration), so a step that takes long stops
/// promptly too; the run then ends with the same error as a cancelled one.
pub fn train_concept_until(
    set: &ExampleSet,
    settings: &TrainSettings,
    progress: &mut dyn FnMut(&TrainProgress) -> bool,
    should_stop: &(dyn Fn() -> bool + Sync),
) -> Result<TrainedConcept> {
    let contains = set.subjects_overlap_references();
    let hyper = Hyper::new(set.kind, set.examples.len(), contains, settings);
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let outcome = match set.kind {
        ConceptKind::Relation => relation::train(set, &hyper, &mut rng, progress)?,
        ConceptKind::Shape => shape::train(set, &hyper, &mut rng, progress, should_stop)?,
    };
    let mut figures = outcome.figures;
    figures["seed"] = serde_json::json!(settings.seed);
    figures["hyper"] = serde_json::to_value(&hyper).unwrap_or_default();
    let card = ConceptCard {
        name: set.concept.clone(),
        kind: set.kind,
        words: set.words.clone(),
        examples_digest: Some(set.digest()),
        threshold: Some(outcome.threshold),
        allows_overlap: Some(set.subjects_overlap_references()),
        weights: Some(srem_plan::weights_file_name(&set.concept)),
        training: Some(srem_plan::TrainingFigures::from_value(figures)?),
    };
    Ok(TrainedConcept {
        card,
        weights: outcome.weights,
    })
}
