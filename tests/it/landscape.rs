//! Tests of the energy landscape against analytic test energies (not trained concepts).

use std::sync::Arc;

use srem_plan::{
    Concept, ConceptEnergy, ConceptKind, Goal, Landscape, LandscapeQuery, Library, Scene, Term, Workspace, landscape,
};

use crate::energies::{Pull, Spread, calibrated, card, red_box};

/// Test energy: squared distance of the subject's centre from a point 0.1 m to the reference's -y.
fn offset() -> Pull {
    Pull {
        offset_m: [0.0, -0.1],
        stiffness: 1.0,
    }
}

fn library() -> Library {
    Library::new(vec![
        Concept {
            card: card("offset", ConceptKind::Relation, &["offset"], 1.0),
            energy: Some(ConceptEnergy::Relation(Arc::new(offset()))),
        },
        Concept {
            card: card("spread", ConceptKind::Shape, &["spread"], 1.0),
            energy: Some(ConceptEnergy::Shape(Arc::new(Spread))),
        },
    ])
    .expect("test library")
}

fn scene() -> Scene {
    let object = |id: &str, x_m: f64, y_m: f64| red_box(id, x_m, y_m, [0.04; 3]);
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
    let mut offset_card = card("offset", ConceptKind::Relation, &["offset"], 1.0);
    offset_card.training = Some(calibrated(floor, 0.5));
    let library = Library::new(vec![Concept {
        card: offset_card,
        energy: Some(ConceptEnergy::Relation(Arc::new(offset()))),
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
