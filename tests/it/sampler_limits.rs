//! The sampler's own limits (`SamplerSettings::check_limits`: an `Error::Limit` naming the limit)
//! and its stop inside a long Langevin step.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use srem_plan::{
    ConceptEnergy, Error, Goal, MAX_SHAPE_MEMBERS, MAX_TRAJECTORY_VALUES, Object, SamplerSettings, Scene, ShapeEnergy,
    Term, TermModel, Workspace,
};

use crate::energies::Spread;

/// `Spread`, counting the sets it is asked for.
struct CountingCluster {
    sets: Arc<AtomicUsize>,
}

impl ShapeEnergy for CountingCluster {
    fn energy_and_grad(&self, centers: &[[f32; 2]], n: usize, energy: &mut [f32], grad: &mut [[f32; 2]]) {
        self.sets.fetch_add(energy.len(), Ordering::SeqCst);
        Spread.energy_and_grad(centers, n, energy, grad);
    }
}

fn scene(n: usize) -> Scene {
    let objects = (0..n)
        .map(|i| Object {
            id: format!("o{i}"),
            category: "cube".into(),
            color: "green".into(),
            rgb: None,
            size: [0.02, 0.02, 0.02],
            position: [0.27 + 0.03 * (i / 30) as f64, -0.45 + 0.03 * (i % 30) as f64, 0.01],
            yaw: 0.0,
        })
        .collect();
    Scene {
        version: 1,
        workspace: Workspace::default(),
        objects,
    }
}

fn model(sets: &Arc<AtomicUsize>) -> TermModel {
    TermModel {
        energy: ConceptEnergy::Shape(Arc::new(CountingCluster { sets: sets.clone() })),
        threshold: 1e-9,
        allows_overlap: false,
        floor: None,
    }
}

fn shape_goal(n: usize) -> Goal {
    Goal::new(vec![Term::Shape {
        concept: "cluster".into(),
        members: (0..n).collect(),
    }])
}

/// Samples a cluster of `n` objects with `CountingCluster` counting into `sets`.
fn sample_cluster(
    n: usize,
    sets: &Arc<AtomicUsize>,
    settings: &SamplerSettings,
    should_stop: &dyn Fn() -> bool,
) -> srem_plan::Result<Option<srem_plan::SampleResult>> {
    srem_plan::sample_until(
        &scene(n),
        &shape_goal(n),
        &[model(sets)],
        settings,
        &mut settings.rng(),
        should_stop,
    )
}

#[test]
fn a_problem_over_a_limit_is_an_error_naming_it() {
    let sets = Arc::new(AtomicUsize::new(0));
    let settings = SamplerSettings::default();
    let n = MAX_SHAPE_MEMBERS + 1;
    let err = sample_cluster(n, &sets, &settings, &|| false).expect_err("too many members");
    assert!(
        matches!(err, Error::Limit { name: "MAX_SHAPE_MEMBERS", value, .. } if value == n),
        "{err}"
    );
    assert_eq!(err.kind(), "limit");
    assert_eq!(sets.load(Ordering::SeqCst), 0, "refused before any work");
    let long = SamplerSettings {
        n_steps: 2000,
        n_chains: 64,
        ..SamplerSettings::default()
    };
    let err = long
        .check_limits(&shape_goal(MAX_SHAPE_MEMBERS))
        .expect_err("too long a trajectory");
    assert!(
        matches!(err, Error::Limit { name: "MAX_TRAJECTORY_VALUES", limit, .. } if limit == MAX_TRAJECTORY_VALUES),
        "{err}"
    );
    assert!(
        err.to_string().contains("4224000 is over the limit of 2097152"),
        "{err}"
    );
    // Without frames there is no trajectory to hold.
    let unrecorded = SamplerSettings {
        record_frames: false,
        ..long
    };
    assert!(unrecorded.check_limits(&shape_goal(MAX_SHAPE_MEMBERS)).is_ok());
}

#[test]
fn a_stop_is_seen_within_one_langevin_step() {
    let sets = Arc::new(AtomicUsize::new(0));
    let settings = SamplerSettings {
        n_chains: 64,
        ..SamplerSettings::default()
    };
    let n = MAX_SHAPE_MEMBERS;
    let counter = sets.clone();
    // Stop as soon as the energy has been asked for anything: the step in progress ends there.
    let stop = move || counter.load(Ordering::SeqCst) > 0;
    let result = sample_cluster(n, &sets, &settings, &stop).expect("valid");
    assert!(result.is_none(), "stopped");
    let evaluated = sets.load(Ordering::SeqCst);
    assert!(
        evaluated > 0 && evaluated < settings.n_chains,
        "stopped within the first step: {evaluated} of its {} sets",
        settings.n_chains
    );
}
