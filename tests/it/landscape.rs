//! Tests of the energy landscape against analytic test energies (not trained concepts).

use std::sync::Arc;

use super::*;
use crate::concept::{Calibration, ConceptCard, TrainingFigures};
use crate::energy::{BoxPair, ConceptEnergy};
use crate::energy::{RelationEnergy, ShapeEnergy};
use crate::goal::Term;
use crate::lexicon::ConceptKind;
use crate::library::Concept;
use crate::scene::{Object, Workspace};

/// Test energy: squared distance of the subject's centre from a point 0.1 m to the reference's -y.
struct Offset;

impl RelationEnergy for Offset {
    fn energy(&self, pairs: &[BoxPair], energy: &mut [f32]) {
        let mut gs = vec![[0.0; 2]; pairs.len()];
        let mut gr = vec![[0.0; 2]; pairs.len()];
        self.energy_and_grad(pairs, energy, &mut gs, &mut gr);
    }
    fn energy_and_grad(&self, pairs: &[BoxPair], energy: &mut [f32], gs: &mut [[f32; 2]], gr: &mut [[f32; 2]]) {
        for (k, p) in pairs.iter().enumerate() {
            let d = [
                p.subject_center[0] - p.reference_center[0],
                p.subject_center[1] - p.reference_center[1] + 0.1,
            ];
            energy[k] = d[0] * d[0] + d[1] * d[1];
            gs[k] = [2.0 * d[0], 2.0 * d[1]];
            gr[k] = [-2.0 * d[0], -2.0 * d[1]];
        }
    }
}

/// Test energy: sum of squared distances of members from their mean.
struct Spread;

impl ShapeEnergy for Spread {
    fn energy(&self, centers: &[[f32; 2]], n: usize, energy: &mut [f32]) {
        let mut g = vec![[0.0; 2]; centers.len()];
        self.energy_and_grad(centers, n, energy, &mut g);
    }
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

fn card(name: &str, kind: ConceptKind) -> ConceptCard {
    ConceptCard {
        name: name.into(),
        kind,
        words: vec![name.into()],
        examples_digest: None,
        threshold: Some(1.0),
        allows_overlap: None,
        weights: None,
        training: None,
    }
}

fn library() -> Library {
    Library::new(vec![
        Concept {
            card: card("offset", ConceptKind::Relation),
            energy: Some(ConceptEnergy::Relation(Arc::new(Offset))),
        },
        Concept {
            card: card("spread", ConceptKind::Shape),
            energy: Some(ConceptEnergy::Shape(Arc::new(Spread))),
        },
    ])
    .expect("test library")
}

fn scene() -> Scene {
    let object = |id: &str, x: f64, y: f64| Object {
        id: id.into(),
        category: "cube".into(),
        color: "red".into(),
        rgb: None,
        size: [0.04, 0.04, 0.04],
        position: [x, y, 0.02],
        yaw: 0.0,
    };
    Scene {
        version: 1,
        workspace: Workspace::default(),
        objects: vec![object("a", 0.4, 0.2), object("b", 0.5, 0.0), object("c", 0.6, -0.3)],
    }
}

fn goal() -> Goal {
    Goal::new(vec![
        Term::Relation {
            concept: "offset".into(),
            subjects: vec![0],
            references: vec![1],
        },
        Term::Shape {
            concept: "spread".into(),
            members: vec![0, 1, 2],
        },
    ])
}

fn run(query: LandscapeQuery) -> Landscape {
    let scene = scene();
    landscape(&scene, &scene.centers(), &goal(), &library(), query, &|| false)
        .expect("valid")
        .expect("not stopped")
}

#[test]
fn grid_covers_the_workspace_row_along_x() {
    let l = run(LandscapeQuery {
        object_idx: 0,
        term_idx: Some(0),
        n_cells: 8,
    });
    assert_eq!(l.energy.len(), 64);
    let first = l.cell_center(0, 0);
    let last = l.cell_center(7, 7);
    assert!((first[0] - (0.25 + 0.5 / 16.0)).abs() < 1e-12 && (first[1] - (-0.5 + 1.0 / 16.0)).abs() < 1e-12);
    assert!((last[0] - (0.75 - 0.5 / 16.0)).abs() < 1e-12 && (last[1] - (0.5 - 1.0 / 16.0)).abs() < 1e-12);
    // The minimum of the offset term lies next to the reference, toward -y.
    let best = (0..64)
        .min_by(|&a, &b| l.energy[a].total_cmp(&l.energy[b]))
        .expect("cells");
    let c = l.cell_center(best / 8, best % 8);
    assert!(
        (c[0] - 0.5).abs() < 0.07 && (c[1] + 0.1).abs() < 0.13,
        "minimum at {c:?}"
    );
}

#[test]
fn gradient_matches_finite_differences_of_the_total() {
    let n = 32;
    let l = run(LandscapeQuery {
        object_idx: 1,
        term_idx: None,
        n_cells: n,
    });
    let (dx, dy) = (0.5 / n as f64, 1.0 / n as f64);
    for (row, col) in [(5, 7), (16, 16), (20, 3)] {
        let g = l.grad[row * n + col];
        let fd_x = (l.energy[(row + 1) * n + col] - l.energy[(row - 1) * n + col]) as f64 / (2.0 * dx);
        let fd_y = (l.energy[row * n + col + 1] - l.energy[row * n + col - 1]) as f64 / (2.0 * dy);
        assert!(
            (g[0] as f64 - fd_x).abs() < 1e-3 + 0.02 * fd_x.abs(),
            "x at {row},{col}: {g:?} vs {fd_x}"
        );
        assert!(
            (g[1] as f64 - fd_y).abs() < 1e-3 + 0.02 * fd_y.abs(),
            "y at {row},{col}: {g:?} vs {fd_y}"
        );
    }
}

#[test]
fn total_is_the_sum_of_terms_and_an_uninvolved_object_sees_a_flat_term() {
    let total = run(LandscapeQuery {
        object_idx: 0,
        term_idx: None,
        n_cells: 8,
    });
    let t0 = run(LandscapeQuery {
        object_idx: 0,
        term_idx: Some(0),
        n_cells: 8,
    });
    let t1 = run(LandscapeQuery {
        object_idx: 0,
        term_idx: Some(1),
        n_cells: 8,
    });
    for k in 0..64 {
        assert!((total.energy[k] - t0.energy[k] - t1.energy[k]).abs() < 1e-5);
    }
    let flat = run(LandscapeQuery {
        object_idx: 2,
        term_idx: Some(0),
        n_cells: 8,
    });
    let [lo, hi] = flat.energy_range();
    assert!(hi - lo < 1e-6 && flat.grad.iter().all(|g| g == &[0.0, 0.0]));
}

#[test]
fn bad_queries_are_errors_and_a_stop_request_stops() {
    let scene = scene();
    let lib = library();
    let centers = scene.centers();
    let bad = |q| landscape(&scene, &centers, &goal(), &lib, q, &|| false).is_err();
    assert!(bad(LandscapeQuery {
        object_idx: 3,
        term_idx: None,
        n_cells: 8
    }));
    assert!(bad(LandscapeQuery {
        object_idx: 0,
        term_idx: Some(2),
        n_cells: 8
    }));
    assert!(bad(LandscapeQuery {
        object_idx: 0,
        term_idx: None,
        n_cells: 1
    }));
    let stopped = landscape(
        &scene,
        &centers,
        &goal(),
        &lib,
        LandscapeQuery {
            object_idx: 0,
            term_idx: None,
            n_cells: 8,
        },
        &|| true,
    );
    assert_eq!(stopped, Ok(None));
}

#[test]
fn a_term_is_floored_as_the_sampler_floors_it() {
    // The offset energy is the squared distance to a target 0.1 m to the reference's -y; with a
    // floor of 0.002 it is flat (and has no slope) within √0.002 ≈ 4.5 cm of the target.
    let floor = 0.002;
    let mut offset = card("offset", ConceptKind::Relation);
    offset.training = Some(TrainingFigures {
        calibration: Some(Calibration {
            rule: "test".into(),
            positive_p50: floor,
            positive_p99: 0.5,
            random_p10: 1.0,
            random_p50: 2.0,
        }),
        ..TrainingFigures::default()
    });
    let library = Library::new(vec![Concept {
        card: offset,
        energy: Some(ConceptEnergy::Relation(Arc::new(Offset))),
    }])
    .expect("library");
    let scene = scene();
    let goal = Goal::new(vec![Term::Relation {
        concept: "offset".into(),
        subjects: vec![0],
        references: vec![1],
    }]);
    let query = LandscapeQuery {
        object_idx: 0,
        term_idx: None,
        n_cells: 32,
    };
    let l = landscape(&scene, &scene.centers(), &goal, &library, query, &|| false)
        .expect("valid")
        .expect("not stopped");
    let target = [0.5, -0.1];
    let mut n_floored = 0;
    for row in 0..32 {
        for col in 0..32 {
            let c = l.cell_center(row, col);
            let d2 = (c[0] - target[0]).powi(2) + (c[1] - target[1]).powi(2);
            let (e, g) = (l.energy[row * 32 + col], l.grad[row * 32 + col]);
            if d2 < 0.75 * floor {
                assert!((f64::from(e) - floor).abs() < 1e-6, "{e} at {c:?}");
                assert_eq!(g, [0.0, 0.0]);
                n_floored += 1;
            } else if d2 > 1.25 * floor {
                assert!((f64::from(e) - d2).abs() < 1e-4, "{e} vs {d2} at {c:?}");
            }
        }
    }
    assert!(n_floored > 0, "some cells lie on the floor");
}
