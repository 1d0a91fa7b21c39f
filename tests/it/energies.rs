//! Analytic energies standing in for trained networks (test fixtures only), the cards that name
//! them in a test library, and the red boxes of test scenes.

use srem_plan::{BoxPair, Calibration, ConceptCard, ConceptKind, Object, RelationEnergy, ShapeEnergy, TrainingFigures};

/// The subject's centre pulled to a point `offset_m` from the reference's centre:
/// E = stiffness · |s − r − offset|².
pub(crate) struct Pull {
    pub(crate) offset_m: [f32; 2],
    pub(crate) stiffness: f32,
}

impl RelationEnergy for Pull {
    fn energy_and_grad(&self, pairs: &[BoxPair], energy: &mut [f32], gs: &mut [[f32; 2]], gr: &mut [[f32; 2]]) {
        let k = self.stiffness;
        for (i, p) in pairs.iter().enumerate() {
            let d = [
                p.subject_center[0] - p.reference_center[0] - self.offset_m[0],
                p.subject_center[1] - p.reference_center[1] - self.offset_m[1],
            ];
            energy[i] = k * (d[0] * d[0] + d[1] * d[1]);
            gs[i] = [2.0 * k * d[0], 2.0 * k * d[1]];
            gr[i] = [-gs[i][0], -gs[i][1]];
        }
    }
}

/// Sum of squared distances of the members from their mean.
pub(crate) struct Spread;

impl ShapeEnergy for Spread {
    fn energy_and_grad(&self, centers: &[[f32; 2]], n: usize, energy: &mut [f32], grad: &mut [[f32; 2]]) {
        for (set, e) in energy.iter_mut().enumerate() {
            let c = &centers[set * n..(set + 1) * n];
            let mean = [
                c.iter().map(|p| p[0]).sum::<f32>() / n as f32,
                c.iter().map(|p| p[1]).sum::<f32>() / n as f32,
            ];
            *e = c
                .iter()
                .map(|p| (p[0] - mean[0]).powi(2) + (p[1] - mean[1]).powi(2))
                .sum();
            for (k, p) in c.iter().enumerate() {
                grad[set * n + k] = [2.0 * (p[0] - mean[0]), 2.0 * (p[1] - mean[1])];
            }
        }
    }
}

/// An untrained card: `words` name the concept, `threshold` says when it holds.
pub(crate) fn card(name: &str, kind: ConceptKind, words: &[&str], threshold: f32) -> ConceptCard {
    ConceptCard {
        name: name.into(),
        kind,
        words: words.iter().map(|w| w.to_string()).collect(),
        examples_digest: None,
        threshold: Some(threshold),
        allows_overlap: None,
        weights: None,
        training: None,
    }
}

/// Training figures with only a calibration, whose positives' median `positive_p50` is the floor
/// the sampler puts under a term.
pub(crate) fn calibrated(positive_p50: f64, positive_p99: f64) -> TrainingFigures {
    TrainingFigures {
        calibration: Some(Calibration {
            rule: "test".into(),
            positive_p50,
            positive_p99,
            random_p10: 1.0,
            random_p50: 2.0,
        }),
        ..TrainingFigures::default()
    }
}

/// A red box of the cube category, `size_m` along x, y and z, standing on the table at
/// (`x_m`, `y_m`).
pub(crate) fn red_box(id: &str, x_m: f64, y_m: f64, size_m: [f64; 3]) -> Object {
    Object {
        id: id.into(),
        category: "cube".into(),
        color: "red".into(),
        rgb: None,
        size: size_m,
        position: [x_m, y_m, 0.5 * size_m[2]],
        yaw: 0.0,
    }
}
