//! Training a concept's energy network from its example set: contrastive divergence with a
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
mod nets;
mod relation;
mod shape;
#[cfg(test)]
mod tests;

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng as _;
use serde::Serialize;

use crate::concept::ConceptCard;
use crate::energy::frame::UNITS_PER_METRE;
use crate::error::Result;
use crate::examples::ExampleSet;
use crate::lexicon::ConceptKind;

/// What may be changed about a training run; `None` takes the kind's default.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrainSettings {
    /// Seed of every random draw (initial weights, batches, augmentation, Langevin noise).
    pub seed: u64,
    /// Optimiser steps.
    pub n_steps: Option<usize>,
    /// Positives (and negatives) per step.
    pub batch_size: Option<usize>,
    /// Langevin steps per negative.
    pub langevin_steps: Option<usize>,
    /// Adam's learning rate.
    pub learning_rate: Option<f64>,
    /// Threads the training-time Langevin chains of a shape may use (`None`: the calling thread
    /// only). The result is the same for any number.
    pub threads: Option<usize>,
}

/// What a box of a training sample stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SampleRole {
    /// The object a relation places.
    Subject,
    /// The object a relation places it with respect to.
    Reference,
    /// A member of a shape.
    Member,
}

/// One box of a layout the concept's Langevin chains drew during training, placed on the default
/// workspace (world metres).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SampleBox {
    /// Centre on the table plane, world metres.
    pub center: [f32; 2],
    /// Footprint extents along x and y, metres.
    pub size: [f32; 2],
    /// Its role in the concept.
    pub role: SampleRole,
}

/// Optimiser steps between the reports that carry samples.
pub const SAMPLES_EVERY_STEPS: usize = 25;
/// Samples such a report carries.
pub(crate) const SAMPLES_PER_REPORT: usize = 6;

/// A progress report, sent after every optimiser step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrainProgress {
    /// Steps done.
    pub step: usize,
    /// Steps in the run.
    pub n_steps: usize,
    /// Contrastive-divergence loss plus the L2 regulariser, this step.
    pub loss: f32,
    /// Mean energy of the (augmented) positives, this step.
    pub energy_positive: f32,
    /// Mean energy of the Langevin negatives, this step.
    pub energy_negative: f32,
    /// Share of recent Langevin samples that the examples' own statistics call satisfied
    /// (a moving average).
    pub sample_quality: f32,
    /// A few of this step's Langevin samples, every `SAMPLES_EVERY_STEPS` steps and at the last;
    /// empty otherwise.
    pub samples: Vec<Vec<SampleBox>>,
}

/// Whether the report after `step` steps (of `n_steps`) carries samples.
pub(crate) fn reports_samples(step: usize, n_steps: usize) -> bool {
    step.is_multiple_of(SAMPLES_EVERY_STEPS) || step == n_steps
}

/// The table frame's origin in world metres: training works relative to the table centre, and
/// samples are shown on the default workspace.
pub(crate) fn sample_origin() -> [f32; 2] {
    let c = crate::scene::Workspace::default().center();
    [c[0] as f32, c[1] as f32]
}

/// A trained concept: its card (with threshold and training figures) and its weights file.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainedConcept {
    /// The card to write as `NAME.card.json`.
    pub card: ConceptCard,
    /// The bytes to write as the card's `weights` file.
    pub weights: Vec<u8>,
}

/// Hyper-parameters of a run, in normalised units where a length is meant.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct Hyper {
    pub(crate) n_steps: usize,
    pub(crate) batch_size: usize,
    pub(crate) langevin_steps: usize,
    /// Langevin step on normalised coordinates (the reference's `step_lr`).
    pub(crate) langevin_step: f32,
    /// Langevin noise per step, normalised units.
    pub(crate) langevin_noise: f32,
    pub(crate) learning_rate: f64,
    pub(crate) l2_weight: f32,
    pub(crate) kl_weight: f32,
    /// Length of the central difference of the KL term, normalised units.
    pub(crate) kl_delta: f32,
    pub(crate) buffer_capacity: usize,
    pub(crate) buffer_share: f32,
    /// Share of each step's negatives left where they start (uniform over the table, or a
    /// positive perturbed), without Langevin refinement: they keep the energy high far from the
    /// examples and just off them, where the chains of a sharp model seldom go.
    pub(crate) raw_negative_share: f32,
    pub(crate) grad_clip_norm: f32,
    /// Whether a relation's positives take their x extents from one example pair and their y
    /// extents from another (`data::mix_axes`), so they cover every combination of the examples'
    /// offsets along the two table axes.
    pub(crate) mix_axes: bool,
    /// Whether a relation's positives take new box extents from the range of its examples'
    /// (`data::resize_boxes`), the gaps and the order of the edges kept.
    pub(crate) resize_boxes: bool,
    /// Share of each step's negatives put just past the nearest edge that no example crosses
    /// (`data::edge_start`), without Langevin refinement.
    pub(crate) edge_negative_share: f32,
    /// Threads for the shapes' Langevin chains (not a figure of the run: results do not depend on it).
    #[serde(skip)]
    pub(crate) threads: usize,
}

impl Hyper {
    /// The defaults for an example set of `kind` with `n_examples` examples; `contains` when its
    /// subjects overlap their references (inside, on).
    fn new(kind: ConceptKind, n_examples: usize, contains: bool, s: &TrainSettings) -> Hyper {
        // Relations: the reference's KL weight (1.0) let the energies of front and left run away
        // in some seeds, and without unrefined negatives a compact relation (near) kept spurious
        // low-energy regions far from its examples; 0.1 and a quarter unrefined fixed both
        // (behind 79 → 99 % TP, front 95 → 100 %). From ten examples a relation overfits: 700 steps
        // beat the reference's 1400 (comp-one-step 86 → 92 %, near composed 73 → 82 %). Shapes
        // trained with the relations' settings lost their circle (80 → 31 % TP), so they keep the
        // reference's.
        // A containment relation keeps the reference's settings too: a contained subject nudged a
        // little is mostly still contained, so unrefined negatives would teach it the wrong thing
        // (put-block-in-bowl 86 → 42 % TP).
        // A relation's energy learned from ten pairs held only near the offsets its examples
        // happened to have: `left` refused a subject straight left of its reference, and the
        // regions of two relations often did not meet. Positives drawn from every combination of
        // the examples' offsets along x and along y (`mix_axes`), with chains of 100 Langevin steps
        // to find the wider region's edge, took comp-one-step from 89 / 88 / 89 to 98 / 97 / 99 %
        // TP (seen colours / unseen colours / unseen objects, the mean of four seeds; 30 steps:
        // 98 / 96 / 97 %). Containment keeps its own pairs: mixed, put-block-in-bowl fell from 87
        // to 40–77 %.
        // Ten examples have few large objects, and the energies' edges followed the centres more
        // than the facing edges: a 15 cm bowl was called left of a 4 cm ring with 2 cm of overlap.
        // Positives with their boxes resized over the examples' range of sizes (gaps kept), and
        // an eighth of the negatives just past the nearest edge that every example keeps to,
        // took comp-one-step from 97.2 / 96.2 / 96.7 to 99.5 / 99.7 / 99.7 % TP and behind and
        // front to 100 % (the mean of four seeds, 1000 episodes, one batch of chains). The energy
        // off a relation's side is flatter with them, so a chain that starts far on the wrong side
        // can stay there: the sampler's further batches (`SamplerSettings::max_rounds`) find the
        // way, and left and right reach 99.7–100 %. Containment takes the edge negatives too (a
        // subject just over its reference's rim: put-block-in-bowl 87 / 88 / 89 → 100 / 100 / 94)
        // but not the resizing (62 / 61 / 53).
        let n_steps = if n_examples > 20 { 2000 } else { 700 };
        // Shapes learn ten times too slowly at the reference's 3e-4 (their energies stayed within
        // 1e-3 of each other): 3e-3 took circle 80 → 94 % TP and line 21 → 73 %. With the form
        // inputs 1000 steps do as well as 1200 (circle 100 %, line 98.7 % TP) in 5/6 of the time.
        // Unrefined negatives, which relations need, cost a shape its form (line 77 → 31 % TP).
        let (n_steps, batch_size, langevin_steps, kl_weight, raw_negative_share, learning_rate) = match kind {
            ConceptKind::Relation if contains => (n_steps, 128, 30, 1.0, 0.0, 3e-4),
            ConceptKind::Relation => (n_steps, 128, 100, 0.1, 0.25, 3e-4),
            ConceptKind::Shape => (1000, 64, 20, 1.0, 0.0, 3e-3),
        };
        Hyper {
            n_steps: s.n_steps.unwrap_or(n_steps),
            batch_size: s.batch_size.unwrap_or(batch_size).max(2),
            langevin_steps: s.langevin_steps.unwrap_or(langevin_steps).max(1),
            langevin_step: 1.0,
            langevin_noise: 0.005,
            learning_rate: s.learning_rate.unwrap_or(learning_rate),
            l2_weight: 1.0,
            kl_weight,
            kl_delta: 0.005,
            buffer_capacity: 100_000,
            buffer_share: 0.3,
            raw_negative_share,
            grad_clip_norm: 0.5,
            mix_axes: kind == ConceptKind::Relation && !contains,
            resize_boxes: kind == ConceptKind::Relation && !contains,
            edge_negative_share: if kind == ConceptKind::Relation { 0.125 } else { 0.0 },
            threads: s.threads.unwrap_or(1).max(1),
        }
    }

    /// How many of `b` negatives stay unrefined.
    pub(crate) fn n_raw_negatives(&self, b: usize) -> usize {
        ((b as f32 * self.raw_negative_share).round() as usize).min(b)
    }

    /// How many of `b` negatives start just past an edge (after the unrefined ones).
    pub(crate) fn n_edge_negatives(&self, b: usize) -> usize {
        ((b as f32 * self.edge_negative_share) as usize).min(b - self.n_raw_negatives(b))
    }

    /// The Langevin step on world-metre coordinates with world-metre gradients.
    pub(crate) fn step_metres(&self) -> f32 {
        self.langevin_step / (UNITS_PER_METRE * UNITS_PER_METRE)
    }

    pub(crate) fn noise_metres(&self) -> f32 {
        self.langevin_noise / UNITS_PER_METRE
    }

    pub(crate) fn kl_delta_metres(&self) -> f32 {
        self.kl_delta / UNITS_PER_METRE
    }

    pub(crate) fn optimizer(&self) -> burn::optim::ModuleOptimizer {
        burn::optim::AdamConfig::new()
            .with_beta_1(0.0)
            .with_beta_2(0.9)
            .with_epsilon(1e-8)
            .with_grad_clipping(Some(burn::grad_clipping::GradientClippingConfig::Norm(
                self.grad_clip_norm,
            )))
            .init()
    }
}

/// What a kind's training loop returns.
pub(crate) struct Outcome {
    pub(crate) weights: Vec<u8>,
    pub(crate) threshold: f32,
    pub(crate) figures: serde_json::Value,
}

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
        weights: Some(weights_file_name(&set.concept)),
        training: Some(figures),
    };
    Ok(TrainedConcept {
        card,
        weights: outcome.weights,
    })
}

/// The weights file name of a concept, beside its card.
pub fn weights_file_name(concept: &str) -> String {
    format!("{concept}.net")
}

/// The threshold from energies of augmented positives and of random layouts: the 99th
/// percentile of the positives, raised by a tenth of the way to the random layouts' median.
pub(crate) fn calibrate(mut positive: Vec<f32>, mut random: Vec<f32>) -> (f32, serde_json::Value) {
    let q = |v: &mut Vec<f32>, p: f32| {
        v.sort_by(f32::total_cmp);
        v[((v.len() - 1) as f32 * p).round() as usize]
    };
    let (p50, p99) = (q(&mut positive, 0.5), q(&mut positive, 0.99));
    let (r10, r50) = (q(&mut random, 0.1), q(&mut random, 0.5));
    let threshold = p99 + 0.1 * (r50 - p99).max(0.0);
    let figures = serde_json::json!({
        "rule": "p99(augmented positives) + 0.1 * max(0, p50(random layouts) - p99(augmented positives))",
        "positive_p50": p50, "positive_p99": p99, "random_p10": r10, "random_p50": r50,
    });
    (threshold, figures)
}

/// Cancelling error.
pub(crate) fn cancelled() -> crate::error::Error {
    crate::error::Error::invalid("training cancelled")
}

/// Exponential moving average used for the sample-quality figure.
pub(crate) fn ema(old: f32, new: f32, step: usize) -> f32 {
    if step == 0 { new } else { 0.95 * old + 0.05 * new }
}
