//! What one training run takes and gives, for either kind of concept: settings and the kind's
//! hyper-parameters, progress reports with samples, the result, calibration of the threshold.

use serde::Serialize;

use crate::loss::StepLoss;
use srem_plan::energy::frame::UNITS_PER_METRE;
use srem_plan::{ConceptCard, ConceptKind, Error};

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
const SAMPLES_PER_REPORT: usize = 6;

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

impl TrainProgress {
    /// The report before the first of `n_steps` steps.
    pub(crate) fn before_start(n_steps: usize) -> TrainProgress {
        TrainProgress {
            step: 0,
            n_steps,
            loss: 0.0,
            energy_positive: 0.0,
            energy_negative: 0.0,
            sample_quality: 0.0,
            samples: Vec::new(),
        }
    }

    /// The report after the next step, from that step's loss and its refined negatives: the share
    /// of them that `looks_satisfied` enters the moving average, and `boxes` draws the samples
    /// when the report carries some.
    pub(crate) fn after_step<T>(
        &self,
        loss: StepLoss,
        refined: &[T],
        looks_satisfied: impl Fn(&T) -> bool,
        boxes: impl Fn(&T) -> Vec<SampleBox>,
    ) -> TrainProgress {
        let satisfied = refined.iter().filter(|q| looks_satisfied(q)).count() as f32 / refined.len().max(1) as f32;
        let step = self.step + 1;
        TrainProgress {
            step,
            n_steps: self.n_steps,
            loss: loss.contrastive.into_scalar::<f32>(),
            energy_positive: loss.energy_positive.mean().into_scalar::<f32>(),
            energy_negative: loss.energy_negative.mean().into_scalar::<f32>(),
            sample_quality: ema(self.sample_quality, satisfied, self.step),
            samples: if reports_samples(step, self.n_steps) {
                refined.iter().take(SAMPLES_PER_REPORT).map(boxes).collect()
            } else {
                Vec::new()
            },
        }
    }

    /// The figures of a run that ended with this report, `sample_quality_rule` saying what the
    /// sample quality counts; each kind adds its own.
    pub(crate) fn final_figures(&self, sample_quality_rule: &str) -> serde_json::Value {
        serde_json::json!({
            "steps": self.n_steps,
            "final_loss": self.loss,
            "final_energy_positive": self.energy_positive,
            "final_energy_negative": self.energy_negative,
            "sample_quality": self.sample_quality,
            "sample_quality_rule": sample_quality_rule,
        })
    }
}

/// Whether the report after `step` steps (of `n_steps`) carries samples.
fn reports_samples(step: usize, n_steps: usize) -> bool {
    step.is_multiple_of(SAMPLES_EVERY_STEPS) || step == n_steps
}

/// The table frame's origin in world metres: training works relative to the table centre, and
/// samples are shown on the default workspace.
pub(crate) fn sample_origin() -> [f32; 2] {
    let c = srem_plan::Workspace::default().center();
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
    pub(crate) fn new(kind: ConceptKind, n_examples: usize, contains: bool, s: &TrainSettings) -> Hyper {
        // The experiments behind these defaults, with their figures, are in docs/training.md.
        // Relations overfit ten examples past 700 steps; containment keeps the reference's
        // settings (unrefined negatives teach it the wrong thing); shapes need a larger learning
        // rate and no unrefined negatives.
        let n_steps = if n_examples > 20 { 2000 } else { 700 };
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
pub(crate) fn cancelled() -> Error {
    Error::invalid("training cancelled")
}

/// Exponential moving average used for the sample-quality figure.
fn ema(old: f32, new: f32, step: usize) -> f32 {
    if step == 0 { new } else { 0.95 * old + 0.05 * new }
}
