//! The training loop of a shape network. Every batch holds sets of one size, drawn from the
//! examples of that size, so the network always sees sets of their actual size (no padding).

use std::collections::BTreeMap;

use burn::optim::GradientsParams;
use burn::prelude::*;
use rand::Rng as _;
use rand_chacha::ChaCha8Rng;

use crate::buffer::ReplayBuffer;
use crate::data::{self, SetSample, SetStats};
use crate::loss::step_loss;
use crate::nets::ShapeModel;
use crate::run::{Hyper, Outcome, SampleBox, SampleRole, TrainProgress, calibrate, cancelled, sample_origin};
use srem_plan::ExampleSet;
use srem_plan::Result;
use srem_plan::energy::ShapeEnergy;
use srem_plan::energy::frame::UNITS_PER_METRE;
use srem_plan::energy::shape_net::{ShapeConfig, ShapeInputs, ShapeNet};

/// The shape network's sizes. The reference uses 4 layers of width 128; 2 layers of width 64 keep
/// training within minutes on two cores. Form and size inputs: see `ShapeInputs`.
pub(crate) fn shape_config() -> ShapeConfig {
    ShapeConfig {
        inputs: ShapeInputs::FormScale,
        width: 64,
        heads: 4,
        layers: 2,
        ffn: 64,
        g_hidden: vec![64, 64],
    }
}

/// Appends the features of a set's members (centres minus their mean, in normalised units).
fn push_features(inputs: ShapeInputs, centers: &[[f32; 2]], out: &mut Vec<f32>) {
    let n = centers.len() as f32;
    let mean = centers
        .iter()
        .fold([0.0f32; 2], |m, c| [m[0] + c[0] / n, m[1] + c[1] / n]);
    let u: Vec<[f32; 2]> = centers
        .iter()
        .map(|c| [(c[0] - mean[0]) * UNITS_PER_METRE, (c[1] - mean[1]) * UNITS_PER_METRE])
        .collect();
    inputs.push_set(&u, out);
}

fn clamp_set(s: &mut SetSample) {
    let m = [
        (s.table_half[0] - s.half_size).max(0.0),
        (s.table_half[1] - s.half_size).max(0.0),
    ];
    for c in &mut s.centers {
        c[0] = c[0].clamp(-m[0], m[0]);
        c[1] = c[1].clamp(-m[1], m[1]);
    }
}

/// Runs Langevin dynamics on every set of `neg` (all of `n` members) in place; returns the
/// centres just before the last gradient step, set after set. The sets are independent, so they
/// are split over `hyper.threads` threads; the noise is drawn first, in the order a single thread
/// would draw it, so the result does not depend on the number of threads.
pub(crate) fn langevin(
    net: &ShapeNet,
    neg: &mut [SetSample],
    n: usize,
    hyper: &Hyper,
    rng: &mut ChaCha8Rng,
    should_stop: &(dyn Fn() -> bool + Sync),
) -> Vec<[f32; 2]> {
    let sigma = hyper.noise_metres();
    let per_step = neg.len() * n;
    let noise: Vec<[f32; 2]> = (0..hyper.langevin_steps * per_step)
        .map(|_| {
            let x = sigma * data::normal(rng);
            [x, sigma * data::normal(rng)]
        })
        .collect();
    let mut pre = vec![[0.0f32; 2]; per_step];
    let sets_per_thread = neg.len().div_ceil(hyper.threads.max(1)).max(1);
    if sets_per_thread >= neg.len() {
        langevin_sets(net, neg, n, hyper, &noise, 0, per_step, &mut pre, should_stop);
        return pre;
    }
    std::thread::scope(|scope| {
        for (k, (sets, pre)) in neg
            .chunks_mut(sets_per_thread)
            .zip(pre.chunks_mut(sets_per_thread * n))
            .enumerate()
        {
            let noise = &noise;
            scope.spawn(move || {
                langevin_sets(
                    net,
                    sets,
                    n,
                    hyper,
                    noise,
                    k * sets_per_thread * n,
                    per_step,
                    pre,
                    should_stop,
                )
            });
        }
    });
    pre
}

/// `langevin` on a run of sets whose first member is member `first` of each step's `per_step` noise draws.
#[allow(clippy::too_many_arguments)]
fn langevin_sets(
    net: &ShapeNet,
    neg: &mut [SetSample],
    n: usize,
    hyper: &Hyper,
    noise: &[[f32; 2]],
    first: usize,
    per_step: usize,
    pre: &mut [[f32; 2]],
    should_stop: &(dyn Fn() -> bool + Sync),
) {
    let eta = hyper.step_metres();
    let mut flat: Vec<[f32; 2]> = neg.iter().flat_map(|s| s.centers.iter().copied()).collect();
    let mut energy = vec![0.0; neg.len()];
    let mut grad = vec![[0.0; 2]; flat.len()];
    for t in 0..hyper.langevin_steps {
        // The caller sees the stop too and throws these negatives away.
        if should_stop() {
            return;
        }
        let step_noise = &noise[t * per_step + first..t * per_step + first + flat.len()];
        for (c, z) in flat.iter_mut().zip(step_noise) {
            c[0] += z[0];
            c[1] += z[1];
        }
        if t + 1 == hyper.langevin_steps {
            pre.copy_from_slice(&flat);
        }
        net.energy_and_grad(&flat, n, &mut energy, &mut grad);
        for (k, s) in neg.iter_mut().enumerate() {
            for (i, c) in s.centers.iter_mut().enumerate() {
                let g = grad[k * n + i];
                let x = flat[k * n + i];
                *c = [x[0] - eta * g[0], x[1] - eta * g[1]];
            }
            clamp_set(s);
            flat[k * n..(k + 1) * n].copy_from_slice(&s.centers);
        }
    }
}

pub(crate) fn train(
    set: &ExampleSet,
    hyper: &Hyper,
    rng: &mut ChaCha8Rng,
    progress: &mut dyn FnMut(&TrainProgress) -> bool,
    should_stop: &(dyn Fn() -> bool + Sync),
) -> Result<Outcome> {
    let device = Device::flex().autodiff();
    let positives = data::shape_positives(set)?;
    let stats = SetStats::new(&positives);
    let mut by_size: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for (i, p) in positives.iter().enumerate() {
        by_size.entry(p.centers.len()).or_default().push(i);
    }
    let config = shape_config();
    let mut model = ShapeModel::new(&config, rng, &device);
    let mut optim = hyper.optimizer();
    let mut buffers: BTreeMap<usize, ReplayBuffer<SetSample>> = BTreeMap::new();
    let b = hyper.batch_size;
    let mut report = TrainProgress::before_start(hyper.n_steps);
    for _ in 0..hyper.n_steps {
        let net = model.to_inference(&config)?;
        let n = positives[rng.random_range(0..positives.len())].centers.len();
        let group = &by_size[&n];
        let pos: Vec<SetSample> = (0..b)
            .map(|_| data::augment_set(&positives[group[rng.random_range(0..group.len())]], true, rng))
            .collect();
        let mut neg: Vec<SetSample> = pos
            .iter()
            .map(|p| SetSample {
                centers: data::set_start(p, rng),
                ..p.clone()
            })
            .collect();
        let buffer = buffers
            .entry(n)
            .or_insert_with(|| ReplayBuffer::new(hyper.buffer_capacity));
        buffer.refill(&mut neg, hyper.buffer_share, rng);
        // The first negatives stay where they start (fresh, not from the buffer); the rest are refined.
        let n_raw = hyper.n_raw_negatives(b);
        for (q, p) in neg.iter_mut().zip(&pos).take(n_raw) {
            q.centers = data::set_start(p, rng);
        }
        let mut pre: Vec<[f32; 2]> = neg[..n_raw].iter().flat_map(|q| q.centers.iter().copied()).collect();
        pre.extend(langevin(&net, &mut neg[n_raw..], n, hyper, rng, should_stop));
        if should_stop() {
            return Err(cancelled());
        }
        let flat: Vec<[f32; 2]> = neg.iter().flat_map(|s| s.centers.iter().copied()).collect();
        let mut energy = vec![0.0; b];
        let mut v = vec![[0.0; 2]; flat.len()];
        net.energy_and_grad(&flat, n, &mut energy, &mut v);

        let width = config.inputs.width();
        let mut xs = Vec::with_capacity(4 * b * n * width);
        for p in &pos {
            push_features(config.inputs, &p.centers, &mut xs);
        }
        for q in &neg {
            push_features(config.inputs, &q.centers, &mut xs);
        }
        let delta = hyper.kl_delta_metres();
        let mut coef = Vec::with_capacity(b);
        let mut minus = Vec::with_capacity(b * n * width);
        for k in 0..b {
            let x = &pre[k * n..(k + 1) * n];
            let g = &v[k * n..(k + 1) * n];
            let norm = g.iter().map(|g| g[0] * g[0] + g[1] * g[1]).sum::<f32>().sqrt();
            // No KL term for a negative that took no Langevin step.
            let eps = if norm < 1e-9 { 0.0 } else { delta / norm };
            coef.push(if norm < 1e-9 || k < n_raw {
                0.0
            } else {
                -hyper.kl_weight * hyper.step_metres() / (2.0 * eps) / b as f32
            });
            let plus: Vec<[f32; 2]> = x
                .iter()
                .zip(g)
                .map(|(x, g)| [x[0] + eps * g[0], x[1] + eps * g[1]])
                .collect();
            let minus_set: Vec<[f32; 2]> = x
                .iter()
                .zip(g)
                .map(|(x, g)| [x[0] - eps * g[0], x[1] - eps * g[1]])
                .collect();
            push_features(config.inputs, &plus, &mut xs);
            push_features(config.inputs, &minus_set, &mut minus);
        }
        xs.extend_from_slice(&minus);
        let x = Tensor::<3>::from_data(TensorData::new(xs, [4 * b, n, width]), &device);
        let e = model.forward(x).reshape([4 * b]);
        let loss = step_loss(e, coef, hyper.l2_weight, &device);
        let grads = GradientsParams::from_grads(loss.total.backward(), &model);
        model = optim.step(hyper.learning_rate, model, grads);

        report = report.after_step(loss, &neg[n_raw..], |q| stats.looks_satisfied(&q.centers), sample_boxes);
        let buffer = buffers
            .entry(n)
            .or_insert_with(|| ReplayBuffer::new(hyper.buffer_capacity));
        for q in neg {
            buffer.push(q, rng);
        }
        if !progress(&report) {
            return Err(cancelled());
        }
    }

    let net = model.to_inference(&config)?;
    let (mut e_pos, mut e_rand) = (Vec::new(), Vec::new());
    for i in 0..512 {
        if i % 32 == 0 && should_stop() {
            return Err(cancelled());
        }
        let p = data::augment_set(&positives[i % positives.len()], true, rng);
        let n = p.centers.len();
        let r = data::set_start(
            &SetSample {
                centers: p.centers.clone(),
                ..p.clone()
            },
            rng,
        );
        let mut e = [0.0f32];
        net.energy(&p.centers, n, &mut e);
        e_pos.push(e[0]);
        net.energy(&r, n, &mut e);
        e_rand.push(e[0]);
    }
    let (threshold, calibration) = calibrate(e_pos, e_rand);
    let (lo, hi) = stats.ranges();
    let mut figures = report.final_figures(
        "share of Langevin samples whose radial spread, thinness and spacing spread lie in the examples' range",
    );
    figures["statistics_range"] = serde_json::json!({ "lo": lo, "hi": hi });
    figures["set_sizes"] = serde_json::json!(by_size.keys().collect::<Vec<_>>());
    figures["calibration"] = calibration;
    figures["architecture"] = serde_json::json!(config);
    Ok(Outcome {
        weights: model.export(&config).to_bytes(),
        threshold,
        figures,
    })
}

/// A negative as member boxes on the default workspace.
fn sample_boxes(s: &SetSample) -> Vec<SampleBox> {
    let o = sample_origin();
    let side = 2.0 * s.half_size;
    s.centers
        .iter()
        .map(|c| SampleBox {
            center: [o[0] + c[0], o[1] + c[1]],
            size: [side, side],
            role: SampleRole::Member,
        })
        .collect()
}
