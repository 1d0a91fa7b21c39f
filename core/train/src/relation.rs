//! The training loop of a relation network.

use burn::optim::GradientsParams;
use burn::prelude::*;
use rand::Rng as _;
use rand_chacha::ChaCha8Rng;

use crate::buffer::ReplayBuffer;
use crate::data::{self, PairSample, RelationStats};
use crate::loss::step_loss;
use crate::nets::RelationModel;
use crate::run::{Hyper, Outcome, SampleBox, SampleRole, TrainProgress, calibrate, cancelled, sample_origin};
use srem_plan::ExampleSet;
use srem_plan::Result;
use srem_plan::energy::frame::{N_RELATION_FEATURES, UNITS_PER_METRE, relation_features};
use srem_plan::energy::relation_net::{RelationConfig, RelationNet};
use srem_plan::energy::{BoxPair, RelationEnergy};

/// Hidden widths of the relation MLP. The reference uses 128-128-128; 64-64-64 reaches the same
/// accuracy here at a quarter of the cost in the sampler's inner loop.
pub(crate) const RELATION_HIDDEN: [usize; 3] = [64, 64, 64];

fn box_pair(p: &PairSample) -> BoxPair {
    BoxPair {
        subject_center: p.subject_center,
        subject_size: p.subject_size,
        reference_center: p.reference_center,
        reference_size: p.reference_size,
    }
}

fn push_features(p: &PairSample, subject_center: [f32; 2], out: &mut Vec<f32>) {
    out.extend_from_slice(&relation_features(
        subject_center,
        p.subject_size,
        p.reference_center,
        p.reference_size,
        UNITS_PER_METRE,
    ));
}

/// Runs Langevin dynamics on the subjects of `neg` in place; returns each chain's state just
/// before its last gradient step (after that step's noise). The chains are independent, so they
/// are split over `hyper.threads` threads; the noise is drawn first, in the order one thread
/// drew it step by step, so the result does not depend on the number of threads.
pub(crate) fn langevin(
    net: &RelationNet,
    neg: &mut [PairSample],
    hyper: &Hyper,
    rng: &mut ChaCha8Rng,
) -> Vec<[f32; 2]> {
    let n = neg.len();
    let sigma = hyper.noise_metres();
    let noise: Vec<[f32; 2]> = (0..hyper.langevin_steps * n)
        .map(|_| {
            let x = sigma * data::normal(rng);
            [x, sigma * data::normal(rng)]
        })
        .collect();
    let mut pre = vec![[0.0f32; 2]; n];
    // Below this many chains a thread costs more than it saves.
    const MIN_CHAINS_PER_THREAD: usize = 16;
    let per_thread = n.div_ceil(hyper.threads.max(1)).max(MIN_CHAINS_PER_THREAD);
    if per_thread >= n {
        langevin_chains(net, neg, hyper, &noise, 0, n, &mut pre);
        return pre;
    }
    std::thread::scope(|scope| {
        for (k, (chains, pre)) in neg.chunks_mut(per_thread).zip(pre.chunks_mut(per_thread)).enumerate() {
            let noise = &noise;
            scope.spawn(move || langevin_chains(net, chains, hyper, noise, k * per_thread, n, pre));
        }
    });
    pre
}

/// `langevin` on a run of chains whose first is chain `first` of each step's `per_step` noise draws.
fn langevin_chains(
    net: &RelationNet,
    neg: &mut [PairSample],
    hyper: &Hyper,
    noise: &[[f32; 2]],
    first: usize,
    per_step: usize,
    pre: &mut [[f32; 2]],
) {
    let n = neg.len();
    let eta = hyper.step_metres();
    let mut pairs: Vec<BoxPair> = neg.iter().map(box_pair).collect();
    let mut energy = vec![0.0; n];
    let mut gs = vec![[0.0; 2]; n];
    let mut gr = vec![[0.0; 2]; n];
    for t in 0..hyper.langevin_steps {
        let step_noise = &noise[t * per_step + first..t * per_step + first + n];
        for ((q, p), z) in neg.iter_mut().zip(pairs.iter_mut()).zip(step_noise) {
            q.subject_center[0] += z[0];
            q.subject_center[1] += z[1];
            p.subject_center = q.subject_center;
        }
        if t + 1 == hyper.langevin_steps {
            for (x, q) in pre.iter_mut().zip(neg.iter()) {
                *x = q.subject_center;
            }
        }
        net.energy_and_grad(&pairs, &mut energy, &mut gs, &mut gr);
        for ((q, p), g) in neg.iter_mut().zip(pairs.iter_mut()).zip(&gs) {
            q.subject_center[0] -= eta * g[0];
            q.subject_center[1] -= eta * g[1];
            data::clamp_center(&mut q.subject_center, q.subject_size, q.table_half);
            p.subject_center = q.subject_center;
        }
    }
}

pub(crate) fn train(
    set: &ExampleSet,
    hyper: &Hyper,
    rng: &mut ChaCha8Rng,
    progress: &mut dyn FnMut(&TrainProgress) -> bool,
) -> Result<Outcome> {
    let device = Device::flex().autodiff();
    let positives = data::relation_positives(set)?;
    let stats = RelationStats::new(&positives);
    let config = RelationConfig {
        hidden: RELATION_HIDDEN.to_vec(),
    };
    let mut model = RelationModel::new(&config, rng, &device);
    let mut optim = hyper.optimizer();
    let mut buffer: ReplayBuffer<PairSample> = ReplayBuffer::new(hyper.buffer_capacity);
    let b = hyper.batch_size;
    let mut report = TrainProgress::before_start(hyper.n_steps);
    let mixing = Mixing {
        on: hyper.mix_axes,
        may_overlap: positives.iter().any(PairSample::boxes_overlap),
        sizes: hyper.resize_boxes.then(|| data::size_range(&positives)),
    };
    let shared_signs = stats.signs();
    for _ in 0..hyper.n_steps {
        let net = model.to_inference();
        let pos: Vec<PairSample> = (0..b)
            .map(|_| data::augment_pair(&draw_positive(&positives, mixing, rng), rng))
            .collect();
        let mut neg: Vec<PairSample> = pos
            .iter()
            .map(|p| PairSample {
                subject_center: data::relation_start(p, rng),
                ..*p
            })
            .collect();
        buffer.refill(&mut neg, hyper.buffer_share, rng);
        // The first negatives stay where they start (fresh, not from the buffer); the rest are refined.
        let n_raw = hyper.n_raw_negatives(b);
        for (q, p) in neg.iter_mut().zip(&pos).take(n_raw) {
            q.subject_center = data::relation_start(p, rng);
        }
        // The next ones start just past the nearest edge that every example keeps to, also unrefined.
        let n_edge = hyper.n_edge_negatives(b);
        for (q, p) in neg.iter_mut().zip(&pos).skip(n_raw).take(n_edge) {
            let past_m = rng.random_range(EDGE_PAST_M.0..EDGE_PAST_M.1);
            q.subject_center =
                data::edge_start(p, &shared_signs, past_m).unwrap_or_else(|| data::relation_start(p, rng));
        }
        let n_raw = n_raw + n_edge;
        let mut pre: Vec<[f32; 2]> = neg[..n_raw].iter().map(|q| q.subject_center).collect();
        pre.extend(langevin(&net, &mut neg[n_raw..], hyper, rng));
        // v = ∇ₓE at the final samples, for the KL term.
        let pairs: Vec<BoxPair> = neg.iter().map(box_pair).collect();
        let mut energy = vec![0.0; b];
        let mut v = vec![[0.0; 2]; b];
        let mut gr = vec![[0.0; 2]; b];
        net.energy_and_grad(&pairs, &mut energy, &mut v, &mut gr);

        let mut feats = Vec::with_capacity(4 * b * N_RELATION_FEATURES);
        for p in &pos {
            push_features(p, p.subject_center, &mut feats);
        }
        for q in &neg {
            push_features(q, q.subject_center, &mut feats);
        }
        let mut coef = Vec::with_capacity(b);
        let delta = hyper.kl_delta_metres();
        let mut minus = Vec::with_capacity(b * N_RELATION_FEATURES);
        for (k, ((q, x), g)) in neg.iter().zip(&pre).zip(&v).enumerate() {
            let norm = (g[0] * g[0] + g[1] * g[1]).sqrt();
            // No KL term for a negative that took no Langevin step.
            if norm < 1e-9 || k < n_raw {
                coef.push(0.0);
                push_features(q, *x, &mut feats);
                push_features(q, *x, &mut minus);
                continue;
            }
            let eps = delta / norm;
            coef.push(-hyper.kl_weight * hyper.step_metres() / (2.0 * eps) / b as f32);
            push_features(q, [x[0] + eps * g[0], x[1] + eps * g[1]], &mut feats);
            push_features(q, [x[0] - eps * g[0], x[1] - eps * g[1]], &mut minus);
        }
        feats.extend_from_slice(&minus);
        let x = Tensor::<2>::from_data(TensorData::new(feats, [4 * b, N_RELATION_FEATURES]), &device);
        let e = model.forward(x).reshape([4 * b]);
        let loss = step_loss(e, coef, hyper.l2_weight, &device);
        let grads = GradientsParams::from_grads(loss.total.backward(), &model);
        model = optim.step(hyper.learning_rate, model, grads);

        report = report.after_step(loss, &neg[n_raw..], |q| stats.looks_satisfied(q), sample_boxes);
        for q in neg {
            buffer.push(q, rng);
        }
        if !progress(&report) {
            return Err(cancelled());
        }
    }

    let net = model.to_inference();
    let n_cal = 2048;
    let pos: Vec<PairSample> = (0..n_cal)
        .map(|i| data::augment_pair(&positives[i % positives.len()], rng))
        .collect();
    let random: Vec<PairSample> = pos
        .iter()
        .map(|p| PairSample {
            subject_center: uniform_start(p, rng),
            ..*p
        })
        .collect();
    let energies = |ps: &[PairSample]| {
        let pairs: Vec<BoxPair> = ps.iter().map(box_pair).collect();
        let mut e = vec![0.0; pairs.len()];
        net.energy(&pairs, &mut e);
        e
    };
    let (threshold, calibration) = calibrate(energies(&pos), energies(&random));
    let mut figures =
        report.final_figures("share of Langevin samples with every corner-difference sign that all examples share");
    figures["shared_signs"] = serde_json::json!(stats.signs());
    figures["calibration"] = calibration;
    figures["architecture"] = serde_json::json!({ "features": "8 corner differences, normalised units (2 per metre)", "hidden": config.hidden });
    Ok(Outcome {
        weights: model.export(&config).to_bytes(),
        threshold,
        figures,
    })
}

/// How training positives are drawn.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Mixing {
    /// Whether two example pairs are mixed across the axes (`Hyper::mix_axes`).
    pub(crate) on: bool,
    /// Whether some example pair overlaps; if none does, neither may a mixed one.
    pub(crate) may_overlap: bool,
    /// The examples' box extents, smallest and largest, when positives are resized
    /// (`Hyper::resize_boxes`).
    pub(crate) sizes: Option<[f32; 2]>,
}

/// How far past an edge a negative of `data::edge_start` is put, metres.
const EDGE_PAST_M: (f32, f32) = (0.002, 0.04);

/// Mixed pairs drawn for one positive before it falls back to a plain example pair.
const MIX_TRIES: usize = 8;

/// One training positive before augmentation: an example pair, or two mixed across the axes
/// (`data::mix_axes`), with its boxes resized when `mixing.sizes` is set (`data::resize_boxes`).
/// Mixing assumes a relation is a condition along x and one along y; for a relation that holds
/// along either axis (near) it can put a subject on its reference, so a mixed pair that overlaps
/// is drawn again unless some example overlaps too. Resizing keeps every gap and the order of the
/// edges, so it assumes only that a relation is about where the boxes' edges are, not their sizes
/// (which the planner cannot change).
pub(crate) fn draw_positive(positives: &[PairSample], mixing: Mixing, rng: &mut ChaCha8Rng) -> PairSample {
    let p = draw_mixed(positives, mixing, rng);
    match mixing.sizes {
        Some(sizes) => data::resize_boxes(&p, sizes, rng),
        None => p,
    }
}

fn draw_mixed(positives: &[PairSample], mixing: Mixing, rng: &mut ChaCha8Rng) -> PairSample {
    let p = positives[rng.random_range(0..positives.len())];
    if !mixing.on {
        return p;
    }
    for _ in 0..MIX_TRIES {
        let mixed = data::mix_axes(&p, &positives[rng.random_range(0..positives.len())]);
        if mixing.may_overlap || !mixed.boxes_overlap() {
            return mixed;
        }
    }
    p
}

/// A negative as boxes on the default workspace.
fn sample_boxes(p: &PairSample) -> Vec<SampleBox> {
    let o = sample_origin();
    let at = |c: [f32; 2]| [o[0] + c[0], o[1] + c[1]];
    vec![
        SampleBox {
            center: at(p.subject_center),
            size: p.subject_size,
            role: SampleRole::Subject,
        },
        SampleBox {
            center: at(p.reference_center),
            size: p.reference_size,
            role: SampleRole::Reference,
        },
    ]
}

fn uniform_start(p: &PairSample, rng: &mut ChaCha8Rng) -> [f32; 2] {
    let mut c = [0.0; 2];
    for (a, ca) in c.iter_mut().enumerate() {
        let m = (p.table_half[a] - 0.5 * p.subject_size[a]).max(1e-4);
        *ca = rng.random_range(-m..m);
    }
    c
}
