//! The hand-written inference passes agree with burn's forward and autodiff; training is
//! deterministic and learns a relation from a few examples.

use burn::prelude::*;
use rand::Rng as _;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng as _;

use crate::nets::{RelationModel, ShapeModel};
use crate::shape::shape_config;
use srem_plan::energy::frame::UNITS_PER_METRE;
use srem_plan::energy::relation_net::RelationConfig;
use srem_plan::energy::shape_net::{ShapeConfig, ShapeInputs};
use srem_plan::energy::{BoxPair, RelationEnergy, ShapeEnergy};

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() <= 1e-4 * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn relation_pass_agrees_with_burn() {
    let device = Device::flex().autodiff();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let config = RelationConfig {
        hidden: vec![64, 64, 64],
    };
    let model = RelationModel::new(&config, &mut rng, &device);
    let net = model.to_inference();
    let n = 100;
    let pairs: Vec<BoxPair> = (0..n)
        .map(|_| BoxPair {
            subject_center: [rng.random_range(-0.25..0.25), rng.random_range(-0.5..0.5)],
            subject_size: [rng.random_range(0.02..0.1), rng.random_range(0.02..0.1)],
            reference_center: [rng.random_range(-0.25..0.25), rng.random_range(-0.5..0.5)],
            reference_size: [rng.random_range(0.02..0.1), rng.random_range(0.02..0.1)],
        })
        .collect();
    let mut energy = vec![0.0; n];
    let mut gs = vec![[0.0; 2]; n];
    let mut gr = vec![[0.0; 2]; n];
    net.energy_and_grad(&pairs, &mut energy, &mut gs, &mut gr);
    let mut energy_only = vec![0.0; n];
    net.energy(&pairs, &mut energy_only);

    // Burn: features as a differentiable function of the subject centres.
    let s: Vec<f32> = pairs.iter().flat_map(|p| p.subject_center).collect();
    let r: Vec<f32> = pairs.iter().flat_map(|p| p.reference_center).collect();
    let mut offsets = Vec::new();
    for p in &pairs {
        let hs = [0.5 * p.subject_size[0], 0.5 * p.subject_size[1]];
        let ho = [0.5 * p.reference_size[0], 0.5 * p.reference_size[1]];
        for v in [
            -hs[0] + ho[0],
            -hs[1] + ho[1],
            hs[0] - ho[0],
            hs[1] - ho[1],
            -hs[0] - ho[0],
            -hs[1] - ho[1],
            hs[0] + ho[0],
            hs[1] + ho[1],
        ] {
            offsets.push(v * UNITS_PER_METRE);
        }
    }
    let mut select = vec![0.0f32; 16];
    for k in 0..8 {
        select[(k % 2) * 8 + k] = UNITS_PER_METRE;
    }
    let s = Tensor::<2>::from_data(TensorData::new(s, [n, 2]), &device).require_grad();
    let r = Tensor::<2>::from_data(TensorData::new(r, [n, 2]), &device);
    let select = Tensor::<2>::from_data(TensorData::new(select, [2, 8]), &device);
    let offsets = Tensor::<2>::from_data(TensorData::new(offsets, [n, 8]), &device);
    let x = (s.clone() - r).matmul(select) + offsets;
    let e = model.forward(x).reshape([n]);
    assert_agrees_with_burn("", (&energy, &energy_only, &gs), e, &s);
    for i in 0..n {
        assert_eq!(gr[i], [-gs[i][0], -gs[i][1]]);
    }
}

/// Asserts that a hand-written pass's energies (`ours.0`, and `ours.1` from its energy-only pass)
/// and gradients (`ours.2`) agree with burn's energies `e` and their gradient with respect to `x`;
/// `what` starts each message.
fn assert_agrees_with_burn<const D: usize>(
    what: &str,
    ours: (&[f32], &[f32], &[[f32; 2]]),
    e: Tensor<1>,
    x: &Tensor<D>,
) {
    let (energy, energy_only, grad) = ours;
    let burn_energy = e.to_data().try_to_vec::<f32>().unwrap();
    let grads = e.sum().backward();
    let burn_grad = x.grad(&grads).unwrap().into_data().try_to_vec::<f32>().unwrap();
    for (k, (&ours, &burn)) in energy.iter().zip(&burn_energy).enumerate() {
        assert!(close(ours, burn), "{what}energy {k}: {ours} vs {burn}");
        assert_eq!(ours, energy_only[k]);
    }
    for (i, g) in grad.iter().enumerate() {
        for a in 0..2 {
            let burn = burn_grad[2 * i + a];
            assert!(close(g[a], burn), "{what}grad {i}.{a}: {} vs {burn}", g[a]);
        }
    }
}

#[test]
fn shape_pass_agrees_with_burn() {
    for inputs in [ShapeInputs::Position, ShapeInputs::FormScale] {
        shape_pass_agrees_with_burn_for(ShapeConfig {
            inputs,
            ..shape_config()
        });
    }
}

fn shape_pass_agrees_with_burn_for(config: ShapeConfig) {
    let device = Device::flex().autodiff();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let model = ShapeModel::new(&config, &mut rng, &device);
    let net = model.to_inference(&config).unwrap();
    for n_members in [2usize, 5, 7] {
        let n_sets = 6;
        let centers: Vec<[f32; 2]> = (0..n_sets * n_members)
            .map(|_| [rng.random_range(-0.25..0.25), rng.random_range(-0.5..0.5)])
            .collect();
        let mut energy = vec![0.0; n_sets];
        let mut grad = vec![[0.0; 2]; centers.len()];
        net.energy_and_grad(&centers, n_members, &mut energy, &mut grad);
        let mut energy_only = vec![0.0; n_sets];
        net.energy(&centers, n_members, &mut energy_only);

        let flat: Vec<f32> = centers.iter().flatten().copied().collect();
        let x = Tensor::<3>::from_data(TensorData::new(flat, [n_sets, n_members, 2]), &device).require_grad();
        let u = (x.clone() - x.clone().mean_dim(1)).mul_scalar(UNITS_PER_METRE);
        let features = match config.inputs {
            ShapeInputs::Position => u,
            ShapeInputs::FormScale => {
                let scale = u.clone().square().sum_dim(2).mean_dim(1).add_scalar(1e-6).sqrt();
                let w = u / scale.clone();
                let wx = w.clone().narrow(2, 0, 1);
                let wy = w.clone().narrow(2, 1, 1);
                let log_scale = scale.log().repeat_dim(1, n_members);
                Tensor::cat(
                    vec![w, wx.clone() * wx.clone(), wx * wy.clone(), wy.clone() * wy, log_scale],
                    2,
                )
            }
        };
        let e = model.forward(features).reshape([n_sets]);
        assert_agrees_with_burn(&format!("n={n_members} "), (&energy, &energy_only, &grad), e, &x);
    }
}

#[test]
fn shape_training_does_not_depend_on_the_number_of_threads() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let set = srem_eval::example_set("line", 10, &mut rng).unwrap();
    let run = |threads| {
        let settings = crate::TrainSettings {
            seed: 5,
            n_steps: Some(8),
            threads,
            ..crate::TrainSettings::default()
        };
        crate::train_concept(&set, &settings, &mut |_| true).unwrap()
    };
    let one = run(None);
    assert_eq!(one, run(Some(2)));
    assert_eq!(one, run(Some(3)));
}

#[test]
fn relation_training_does_not_depend_on_the_number_of_threads() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let set = srem_eval::example_set("left", 10, &mut rng).unwrap();
    let run = |threads| {
        let settings = crate::TrainSettings {
            seed: 6,
            n_steps: Some(3),
            threads,
            ..crate::TrainSettings::default()
        };
        crate::train_concept(&set, &settings, &mut |_| true).unwrap()
    };
    let one = run(None);
    assert_eq!(one, run(Some(2)));
    assert_eq!(one, run(Some(5)));
}

#[test]
fn form_inputs_keep_the_form_apart_from_where_the_set_is_and_its_size() {
    let set: Vec<[f32; 2]> = vec![[0.1, -0.3], [0.05, 0.2], [-0.2, 0.1], [0.3, 0.25]];
    let moved: Vec<[f32; 2]> = set.iter().map(|c| [1.7 * c[0] + 0.05, 1.7 * c[1] - 0.1]).collect();
    let features = |centers: &[[f32; 2]]| {
        let n = centers.len() as f32;
        let mean = centers
            .iter()
            .fold([0.0f32; 2], |m, c| [m[0] + c[0] / n, m[1] + c[1] / n]);
        let u: Vec<[f32; 2]> = centers.iter().map(|c| [c[0] - mean[0], c[1] - mean[1]]).collect();
        let mut out = Vec::new();
        ShapeInputs::FormScale.push_set(&u, &mut out);
        out
    };
    let (a, b) = (features(&set), features(&moved));
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        if k % 6 == 5 {
            assert!(close(y - x, 1.7f32.ln()), "log scale {x} → {y}");
        } else {
            assert!(close(*x, *y), "feature {k}: {x} vs {y}");
        }
    }
}

#[test]
fn shape_files_from_before_the_form_inputs_read_as_positions() {
    let config: ShapeConfig =
        serde_json::from_str(r#"{"width": 64, "heads": 4, "layers": 2, "ffn": 64, "g_hidden": [64, 64]}"#).unwrap();
    assert_eq!(config.inputs, ShapeInputs::Position);
    assert_eq!(config.tensor_shapes()[0].1, vec![2, 64]);
}

#[test]
fn a_pair_mixed_across_axes_has_the_x_features_of_one_and_the_y_features_of_the_other() {
    use crate::data::{PairSample, mix_axes};
    let a = PairSample {
        subject_center: [0.1, -0.2],
        subject_size: [0.04, 0.06],
        reference_center: [-0.05, 0.1],
        reference_size: [0.15, 0.15],
        table_half: [0.25, 0.5],
    };
    let b = PairSample {
        subject_center: [-0.2, 0.3],
        subject_size: [0.08, 0.02],
        reference_center: [0.02, -0.1],
        reference_size: [0.04, 0.1],
        table_half: [0.3, 0.4],
    };
    let (fa, fb, fm) = (a.features(), b.features(), mix_axes(&a, &b).features());
    for k in 0..fm.len() {
        // Even features move with x, odd ones with y.
        let expected = if k % 2 == 0 { fa[k] } else { fb[k] };
        assert_eq!(fm[k], expected, "feature {k}");
    }
    assert_eq!(mix_axes(&a, &b).table_half, [0.25, 0.4]);
}

#[test]
fn relations_mix_their_pairs_across_axes_but_containment_and_shapes_do_not() {
    use crate::run::{Hyper, TrainSettings};
    use srem_plan::ConceptKind;
    let s = TrainSettings::default();
    assert!(Hyper::new(ConceptKind::Relation, 10, false, &s).mix_axes);
    assert!(!Hyper::new(ConceptKind::Relation, 40, true, &s).mix_axes);
    assert!(!Hyper::new(ConceptKind::Shape, 10, false, &s).mix_axes);
    // Resizing follows mixing; edge negatives are for every relation, containment too.
    assert!(Hyper::new(ConceptKind::Relation, 10, false, &s).resize_boxes);
    assert!(!Hyper::new(ConceptKind::Relation, 40, true, &s).resize_boxes);
    assert!(Hyper::new(ConceptKind::Relation, 40, true, &s).n_edge_negatives(128) > 0);
    assert_eq!(Hyper::new(ConceptKind::Shape, 10, false, &s).n_edge_negatives(64), 0);
}

#[test]
fn mixed_positives_overlap_only_when_an_example_does() {
    use crate::data::PairSample;
    use crate::relation::{Mixing, draw_positive};
    let pair = |subject_center: [f32; 2], reference_center: [f32; 2]| PairSample {
        subject_center,
        subject_size: [0.04, 0.04],
        reference_center,
        reference_size: [0.04, 0.04],
        table_half: [0.25, 0.5],
    };
    // Beside the reference along y (overlapping along x), and along x (overlapping along y): the
    // x extents of the first with the y extents of the second put the subject on its reference.
    let near = [pair([0.0, 0.06], [0.0, 0.0]), pair([0.06, 0.0], [0.0, 0.0])];
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let draw = |positives: &[PairSample], may_overlap: bool, rng: &mut ChaCha8Rng| {
        let mixing = Mixing {
            on: true,
            may_overlap,
            sizes: None,
        };
        (0..200)
            .filter(|_| draw_positive(positives, mixing, rng).boxes_overlap())
            .count()
    };
    assert_eq!(draw(&near, false, &mut rng), 0);
    assert!(draw(&near, true, &mut rng) > 0);
}

#[test]
fn resized_boxes_keep_their_gaps_and_the_order_of_their_edges() {
    use crate::data::{PairSample, resize_boxes};
    // Apart along y (a 1 cm gap, the subject on the low side), overlapping along x.
    let p = PairSample {
        subject_center: [0.005, -0.035],
        subject_size: [0.04, 0.05],
        reference_center: [0.0, 0.02],
        reference_size: [0.06, 0.04],
        table_half: [0.25, 0.5],
    };
    let signs = |q: &PairSample| q.features().map(|f| f > 0.0);
    let edges = |c: f32, s: f32| (c - 0.5 * s, c + 0.5 * s);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut resized_x = 0;
    for _ in 0..500 {
        let q = resize_boxes(&p, [0.03, 0.18], &mut rng);
        for s in q.subject_size.into_iter().chain(q.reference_size) {
            assert!((0.03..=0.18).contains(&s), "size {s}");
        }
        assert_eq!(signs(&q), signs(&p));
        // The facing edges along y stay where they were.
        let (_, subject_hi) = edges(q.subject_center[1], q.subject_size[1]);
        let (reference_lo, _) = edges(q.reference_center[1], q.reference_size[1]);
        assert!((subject_hi + 0.01).abs() < 1e-6 && reference_lo.abs() < 1e-6);
        // Along x each box keeps its centre.
        assert_eq!([q.subject_center[0], q.reference_center[0]], [0.005, 0.0]);
        resized_x += usize::from(q.subject_size[0] != p.subject_size[0]);
    }
    // The subject lies within the reference along x: a draw that would take it past either of
    // the reference's edges is refused.
    assert!((100..500).contains(&resized_x), "{resized_x} of 500 resized along x");
}

#[test]
fn an_edge_negative_is_just_past_the_nearest_edge_every_example_keeps_to() {
    use crate::data::{PairSample, RelationStats, edge_start};
    // Subjects left of their references (every odd corner difference negative), at different gaps.
    let pair = |subject_x: f32, subject_y: f32| PairSample {
        subject_center: [subject_x, subject_y],
        subject_size: [0.04, 0.04],
        reference_center: [0.0, 0.0],
        reference_size: [0.06, 0.06],
        table_half: [0.25, 0.5],
    };
    let stats = RelationStats::new(&[pair(0.02, -0.06), pair(-0.15, -0.1), pair(0.2, -0.2)]);
    assert_eq!(stats.signs(), [0, -1, 0, -1, 0, -1, 0, -1]);
    let p = pair(0.02, -0.08);
    let c = edge_start(&p, &stats.signs(), 0.01).expect("room past the edge");
    // The nearest edge is the subject's right side against the reference's left side: the subject
    // moves along y only, until it overlaps the reference by 1 cm.
    assert_eq!(c[0], p.subject_center[0]);
    let subject_hi = c[1] + 0.02;
    assert!((subject_hi - (-0.03 + 0.01)).abs() < 1e-6, "{subject_hi}");
    let moved = PairSample { subject_center: c, ..p };
    assert!(!stats.looks_satisfied(&moved));
    // No shared sign, no edge.
    assert_eq!(edge_start(&p, &[0; 8], 0.01), None);
}
