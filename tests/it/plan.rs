//! The Langevin sampler, the energy planner and action ordering, against energies written here
//! (smooth hinges for the box relations, a concentric pull for "inside", a spread for a row).
//! These test energies never ship: the planner uses the library's learned ones.

use std::sync::Arc;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use srem_plan::{
    BoxPair, Concept, ConceptCard, ConceptEnergy, ConceptKind, EbmPlanner, FrameSink, Goal, Layout, Library, LiveFrame,
    NoFrames, Object, RelationEnergy, SampleResult, SamplerSettings, Scene, ShapeEnergy, Term, TermModel, Workspace,
    moved_objects, plan_actions, sample, sample_watched,
};

use crate::energies::{Pull, calibrated, card, red_box};

const MARGIN_M: f64 = 0.01;
const STIFFNESS: f64 = 100.0;

/// "subject's `axis` extent entirely below (sign −1) or above (+1) the reference's", as a squared hinge
/// with a margin: E = k · max(0, d)², d the signed gap shortfall.
struct HingeRelation {
    axis: usize,
    sign: f32,
}

impl HingeRelation {
    fn gap(&self, p: &BoxPair) -> f32 {
        let a = self.axis;
        let s_lo = p.subject_center[a] - 0.5 * p.subject_size[a];
        let s_hi = p.subject_center[a] + 0.5 * p.subject_size[a];
        let r_lo = p.reference_center[a] - 0.5 * p.reference_size[a];
        let r_hi = p.reference_center[a] + 0.5 * p.reference_size[a];
        if self.sign < 0.0 {
            s_hi - r_lo + MARGIN_M as f32
        } else {
            r_hi - s_lo + MARGIN_M as f32
        }
    }
}

impl RelationEnergy for HingeRelation {
    fn energy(&self, pairs: &[BoxPair], energy: &mut [f32]) {
        for (p, e) in pairs.iter().zip(energy) {
            let d = self.gap(p).max(0.0);
            *e = STIFFNESS as f32 * d * d;
        }
    }

    fn energy_and_grad(&self, pairs: &[BoxPair], energy: &mut [f32], gs: &mut [[f32; 2]], gr: &mut [[f32; 2]]) {
        for (k, p) in pairs.iter().enumerate() {
            let d = self.gap(p).max(0.0);
            energy[k] = STIFFNESS as f32 * d * d;
            let slope = 2.0 * STIFFNESS as f32 * d;
            // d grows with the subject's centre for sign −1, shrinks for +1.
            let ds = if self.sign < 0.0 { 1.0 } else { -1.0 };
            gs[k] = [0.0; 2];
            gr[k] = [0.0; 2];
            gs[k][self.axis] = slope * ds;
            gr[k][self.axis] = -slope * ds;
        }
    }
}

/// Members on one line of constant world x: E = k · variance of their x.
struct Row;

impl ShapeEnergy for Row {
    fn energy_and_grad(&self, centers: &[[f32; 2]], n_members: usize, energy: &mut [f32], grad: &mut [[f32; 2]]) {
        for (set, e) in energy.iter_mut().enumerate() {
            let members = &centers[set * n_members..(set + 1) * n_members];
            let n = n_members as f32;
            let mean = members.iter().map(|c| c[0]).sum::<f32>() / n;
            *e = 10.0 * STIFFNESS as f32 * members.iter().map(|c| (c[0] - mean).powi(2)).sum::<f32>() / n;
            for (k, c) in members.iter().enumerate() {
                grad[set * n_members + k] = [20.0 * STIFFNESS as f32 * (c[0] - mean) / n, 0.0];
            }
        }
    }
}

fn hinge_model(axis: usize, sign: f32) -> TermModel {
    // Satisfied when the gap shortfall is below half the margin: strictly beyond the reference.
    let threshold = (STIFFNESS * (0.5 * MARGIN_M).powi(2)) as f32;
    TermModel {
        energy: ConceptEnergy::Relation(Arc::new(HingeRelation { axis, sign })),
        threshold,
        allows_overlap: false,
        floor: None,
    }
}

/// World "left of" (smaller y), "right of" (larger y).
fn left() -> TermModel {
    hinge_model(1, -1.0)
}
fn right() -> TermModel {
    hinge_model(1, 1.0)
}
fn behind() -> TermModel {
    hinge_model(0, -1.0)
}

fn inside() -> TermModel {
    TermModel {
        energy: ConceptEnergy::Relation(Arc::new(Pull {
            // Subject centre on the reference centre.
            offset_m: [0.0; 2],
            stiffness: STIFFNESS as f32,
        })),
        threshold: (STIFFNESS * 0.005f64.powi(2)) as f32,
        allows_overlap: true,
        floor: None,
    }
}

fn row() -> TermModel {
    TermModel {
        energy: ConceptEnergy::Shape(Arc::new(Row)),
        threshold: 1.0e-3,
        allows_overlap: false,
        floor: None,
    }
}

fn cube(id: &str, x: f64, y: f64) -> Object {
    red_box(id, x, y, [0.04, 0.04, 0.02])
}

fn scene(objects: Vec<Object>) -> Scene {
    let scene = Scene {
        version: 1,
        workspace: Workspace::default(),
        objects,
    };
    assert!(scene.validate().is_ok());
    scene
}

/// Cubes a, b, c and d at `centers_m`.
fn four_cubes(centers_m: [[f64; 2]; 4]) -> Scene {
    let objects = ["a", "b", "c", "d"]
        .iter()
        .zip(centers_m)
        .map(|(id, [x, y])| cube(id, x, y));
    scene(objects.collect())
}

fn relation(concept: &str, subjects: &[usize], references: &[usize]) -> Term {
    Term::Relation {
        concept: concept.into(),
        subjects: subjects.to_vec(),
        references: references.to_vec(),
    }
}

fn run(scene: &Scene, goal: &Goal, models: &[TermModel], seed: u64) -> SampleResult {
    let settings = SamplerSettings {
        seed,
        ..SamplerSettings::default()
    };
    sample(scene, goal, models, &settings, &mut settings.rng()).expect("sampling a valid goal")
}

fn overlaps(scene: &Scene, layout: &Layout, i: usize, j: usize) -> bool {
    let a = scene.objects[i].footprint_at(layout.centers[i]);
    let b = scene.objects[j].footprint_at(layout.centers[j]);
    a.intersection_area(&b) > 0.0
}

fn comp_scene() -> Scene {
    four_cubes([[0.5, 0.2], [0.5, 0.0], [0.4, -0.2], [0.6, 0.3]])
}

#[test]
fn satisfiable_relations_are_satisfied_and_references_stay() {
    let scene = comp_scene();
    // a left of b and behind c: only a moves.
    let goal = Goal::new(vec![relation("left", &[0], &[1]), relation("behind", &[0], &[2])]);
    let result = run(&scene, &goal, &[left(), behind()], 1);
    assert!(result.all_satisfied(), "{:?}", result.terms);
    let start = scene.centers();
    for i in 1..scene.objects.len() {
        assert_eq!(
            result.layout.centers[i], start[i],
            "object {i} is not movable and must stay bit for bit"
        );
    }
    let a = scene.objects[0].footprint_at(result.layout.centers[0]);
    assert!(a.maxs[1] < scene.objects[1].footprint().mins[1], "a is left of b");
    assert!(a.maxs[0] < scene.objects[2].footprint().mins[0], "a is behind c");
    assert_eq!(result.n_physical_violations, 0);
}

#[test]
fn same_seed_same_layout_bit_for_bit() {
    let scene = comp_scene();
    let goal = Goal::new(vec![relation("left", &[0], &[1]), relation("right", &[2], &[3])]);
    let models = [left(), right()];
    let a = run(&scene, &goal, &models, 7);
    let b = run(&scene, &goal, &models, 7);
    assert_eq!(a, b);
    let bits = |r: &SampleResult| {
        r.layout
            .centers
            .iter()
            .flat_map(|c| [c[0].to_bits(), c[1].to_bits()])
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&a), bits(&b));
    let c = run(&scene, &goal, &models, 8);
    assert_ne!(bits(&a), bits(&c), "another seed explores another way");
}

#[test]
fn frames_count_equals_steps_and_replay_the_winning_chain() {
    let scene = comp_scene();
    let goal = Goal::new(vec![relation("left", &[0], &[1])]);
    let settings = SamplerSettings {
        n_steps: 37,
        n_chains: 3,
        ..SamplerSettings::default()
    };
    let result = sample(&scene, &goal, &[left()], &settings, &mut ChaCha8Rng::seed_from_u64(3)).expect("sample");
    assert_eq!(result.frames.len(), 37);
    assert_eq!(result.chains.len(), 3);
    for (k, frame) in result.frames.iter().enumerate() {
        assert_eq!(frame.step, k);
        assert_eq!(frame.centers.len(), scene.objects.len());
        assert_eq!(frame.term_energies.len(), 1);
        assert_eq!(frame.satisfied.len(), 1);
        // One total everywhere: the floored terms and the priors.
        assert!((frame.total - frame.floored_energies[0] - frame.prior_energy).abs() < 1e-9);
    }
    let last = result.frames.last().expect("frames");
    let best = &result.chains[result.best_chain];
    assert_eq!(last.centers, best.layout.centers);
    assert_eq!(last.total, best.total, "the frame's total is the chain's");
    assert_eq!(
        last.satisfied.iter().filter(|s| !**s).count(),
        best.n_unsatisfied,
        "the frame's verdicts are the chain's, by the same rule"
    );
    if result.best_chain == 0 {
        assert_eq!(
            result.frames[0].centers,
            scene.centers(),
            "chain 0 starts from the scene"
        );
    }
    let quiet = SamplerSettings {
        record_frames: false,
        ..settings
    };
    let unrecorded = sample(&scene, &goal, &[left()], &quiet, &mut ChaCha8Rng::seed_from_u64(3)).expect("sample");
    assert!(unrecorded.frames.is_empty());
    assert_eq!(unrecorded.layout, result.layout, "recording does not change the result");
}

#[test]
fn a_contradiction_reports_unsatisfied_terms() {
    let scene = comp_scene();
    let goal = Goal::new(vec![relation("left", &[0], &[1]), relation("right", &[0], &[1])]);
    let result = run(&scene, &goal, &[left(), right()], 2);
    assert_eq!(result.terms.len(), 2);
    assert!(
        !result.all_satisfied(),
        "left of and right of the same object cannot both hold"
    );
    assert!(result.terms.iter().any(|t| !t.satisfied && t.energy > t.threshold));
}

/// A hinge that goes flat a few centimetres short of where it holds: a chain that starts further
/// away sees no slope at all.
struct CappedHinge {
    hinge: HingeRelation,
    cap: f32,
}

impl RelationEnergy for CappedHinge {
    fn energy(&self, pairs: &[BoxPair], energy: &mut [f32]) {
        self.hinge.energy(pairs, energy);
        for e in energy.iter_mut() {
            *e = e.min(self.cap);
        }
    }

    fn energy_and_grad(&self, pairs: &[BoxPair], energy: &mut [f32], gs: &mut [[f32; 2]], gr: &mut [[f32; 2]]) {
        self.hinge.energy_and_grad(pairs, energy, gs, gr);
        for (k, e) in energy.iter_mut().enumerate() {
            if *e >= self.cap {
                *e = self.cap;
                gs[k] = [0.0; 2];
                gr[k] = [0.0; 2];
            }
        }
    }
}

#[test]
fn another_round_of_chains_runs_only_while_a_term_fails() {
    // "a right of b", with a slope only within 5 cm of where it holds; a starts 50 cm short.
    let scene = scene(vec![cube("a", 0.5, -0.3), cube("b", 0.5, 0.2)]);
    let goal = Goal::new(vec![relation("right", &[0], &[1])]);
    let capped = TermModel {
        energy: ConceptEnergy::Relation(Arc::new(CappedHinge {
            hinge: HingeRelation { axis: 1, sign: 1.0 },
            cap: (STIFFNESS * 0.05f64.powi(2)) as f32,
        })),
        ..right()
    };
    let models = [capped];
    let with_rounds = |max_rounds: usize, seed: u64| {
        let settings = SamplerSettings {
            n_chains: 2,
            max_rounds,
            seed,
            record_frames: false,
            ..SamplerSettings::default()
        };
        sample(&scene, &goal, &models, &settings, &mut settings.rng()).expect("sample")
    };
    let (mut held_one, mut held_six) = (0, 0);
    for seed in 0..20 {
        let (one, six) = (with_rounds(1, seed), with_rounds(6, seed));
        held_one += usize::from(one.all_satisfied());
        held_six += usize::from(six.all_satisfied());
        if one.all_satisfied() {
            assert_eq!(one, six, "seed {seed}: the first round held, so it is the only one");
        }
    }
    assert!(
        held_six >= held_one + 5,
        "{held_one} of 20 held in one round, {held_six} in up to six"
    );
}

#[test]
fn no_room_beyond_the_edge_is_reported_and_objects_stay_in_bounds() {
    // The reference touches the workspace's left edge (y = −0.5): nothing fits to its left.
    let scene = scene(vec![cube("a", 0.5, 0.2), cube("b", 0.5, -0.48)]);
    let goal = Goal::new(vec![relation("left", &[0], &[1])]);
    let result = run(&scene, &goal, &[left()], 4);
    assert!(!result.terms[0].satisfied);
    let footprint = scene.objects[0].footprint_at(result.layout.centers[0]);
    assert!(scene.workspace.contains_aabb(&footprint), "{footprint:?}");
}

#[test]
fn priors_keep_several_subjects_apart_and_in_bounds() {
    // Five cubes all left of one cube near the left edge: they must share a narrow strip.
    let mut objects = vec![cube("ref", 0.5, -0.3)];
    for k in 0..5 {
        objects.push(cube(&format!("s{k}"), 0.3 + 0.1 * k as f64, 0.1 + 0.05 * k as f64));
    }
    let scene = scene(objects);
    let subjects: Vec<usize> = (1..6).collect();
    let goal = Goal::new(vec![relation("left", &subjects, &[0])]);
    let result = run(&scene, &goal, &[left()], 5);
    assert!(result.all_satisfied(), "{:?}", result.terms);
    assert_eq!(result.n_physical_violations, 0);
    for &i in &subjects {
        assert!(
            scene
                .workspace
                .contains_aabb(&scene.objects[i].footprint_at(result.layout.centers[i]))
        );
        for j in 0..scene.objects.len() {
            if j != i {
                assert!(
                    !overlaps(&scene, &result.layout, i, j),
                    "{} overlaps {}",
                    scene.objects[i].id,
                    scene.objects[j].id
                );
            }
        }
    }
}

#[test]
fn a_concept_that_allows_overlap_may_overlap_its_reference_only() {
    let mut bowl = cube("bowl", 0.6, 0.1);
    bowl.size = [0.12, 0.12, 0.04];
    let scene = scene(vec![cube("a", 0.3, -0.3), cube("b", 0.35, 0.35), bowl]);
    let goal = Goal::new(vec![relation("inside", &[0, 1], &[2])]);
    let result = run(&scene, &goal, &[inside()], 6);
    assert!(
        overlaps(&scene, &result.layout, 0, 2) && overlaps(&scene, &result.layout, 1, 2),
        "both go into the bowl"
    );
    assert!(!overlaps(&scene, &result.layout, 0, 1), "but not into each other");
}

#[test]
fn shapes_are_sampled_over_their_member_set() {
    let scene = four_cubes([[0.3, -0.3], [0.5, 0.0], [0.7, 0.3], [0.4, 0.4]]);
    let goal = Goal::new(vec![Term::Shape {
        concept: "row".into(),
        members: vec![0, 1, 2],
    }]);
    let result = run(&scene, &goal, &[row()], 9);
    assert!(result.all_satisfied(), "{:?}", result.terms);
    let xs: Vec<f64> = (0..3).map(|i| result.layout.centers[i][0]).collect();
    assert!(xs.iter().all(|x| (x - xs[0]).abs() < 0.02), "{xs:?}");
    assert_eq!(result.layout.centers[3], scene.centers()[3]);
    assert_eq!(result.n_physical_violations, 0);
}

#[test]
fn objects_that_already_hold_are_not_moved() {
    // a is already left of b; c is not left of d. Both are subjects, only c must move.
    let scene = four_cubes([[0.5, -0.3], [0.5, 0.0], [0.6, 0.4], [0.6, 0.2]]);
    let goal = Goal::new(vec![relation("left", &[0], &[1]), relation("left", &[2], &[3])]);
    let result = run(&scene, &goal, &[left(), left()], 10);
    assert!(result.all_satisfied());
    assert_eq!(result.layout.centers[0], scene.centers()[0]);
    let moved = srem_plan::moved_objects(&scene, &result.layout);
    assert_eq!(moved, vec![2]);
}

#[test]
fn mismatched_models_are_refused() {
    let scene = comp_scene();
    let goal = Goal::new(vec![relation("left", &[0], &[1])]);
    let settings = SamplerSettings::default();
    assert!(sample(&scene, &goal, &[], &settings, &mut settings.rng()).is_err());
    assert!(sample(&scene, &goal, &[row()], &settings, &mut settings.rng()).is_err());
    let bad = SamplerSettings { n_steps: 0, ..settings };
    assert!(sample(&scene, &goal, &[left()], &bad, &mut bad.rng()).is_err());
    let no_rounds = SamplerSettings {
        max_rounds: 0,
        ..settings
    };
    assert!(sample(&scene, &goal, &[left()], &no_rounds, &mut no_rounds.rng()).is_err());
}

/// The actions from `scene` to the layout with `centers_m`, checked by `check_actions`.
fn checked_actions(scene: &Scene, centers_m: Vec<[f64; 2]>) -> Vec<srem_plan::PickPlace> {
    let layout = Layout { centers: centers_m };
    let actions = plan_actions(scene, &layout).expect("actions");
    check_actions(scene, &layout, &actions);
    actions
}

/// Replays actions and checks that every place target is free of objects that have yet to move.
fn check_actions(scene: &Scene, layout: &Layout, actions: &[srem_plan::PickPlace]) {
    let mut current = scene.centers();
    let moved = srem_plan::moved_objects(scene, layout);
    let mut done = vec![false; scene.objects.len()];
    for action in actions {
        let i = scene.index_of(&action.pick).expect("pick names an object");
        let c = [action.place.position[0], action.place.position[1]];
        let target = scene.objects[i].footprint_at(c);
        for &j in &moved {
            if j != i && !done[j] && current[j] == scene.centers()[j] {
                assert_eq!(
                    target.intersection_area(&scene.objects[j].footprint_at(current[j])),
                    0.0,
                    "{} is placed onto {} before it moved",
                    action.pick,
                    scene.objects[j].id
                );
            }
        }
        current[i] = c;
        if !action.temporary {
            done[i] = true;
        }
    }
    assert_eq!(current, layout.centers, "the actions end at the layout");
}

#[test]
fn a_swap_needs_a_temporary_place() {
    let scene = scene(vec![cube("a", 0.4, 0.0), cube("b", 0.6, 0.0), cube("c", 0.5, 0.3)]);
    let actions = checked_actions(&scene, vec![[0.6, 0.0], [0.4, 0.0], [0.5, 0.3]]);
    assert_eq!(actions.len(), 3, "{actions:?}");
    assert_eq!(actions.iter().filter(|a| a.temporary).count(), 1);
}

#[test]
fn a_chain_of_moves_is_ordered_without_temporary_places() {
    // a goes where b is, b where c is, c to free space: c, then b, then a.
    let scene = four_cubes([[0.3, 0.0], [0.45, 0.0], [0.6, 0.0], [0.3, 0.3]]);
    let actions = checked_actions(&scene, vec![[0.45, 0.0], [0.6, 0.0], [0.6, -0.3], [0.3, 0.3]]);
    let order: Vec<&str> = actions.iter().map(|a| a.pick.as_str()).collect();
    assert_eq!(order, ["c", "b", "a"]);
    assert!(actions.iter().all(|a| !a.temporary));
}

#[test]
fn a_three_cycle_is_broken_once() {
    let scene = scene(vec![cube("a", 0.3, 0.0), cube("b", 0.45, 0.0), cube("c", 0.6, 0.0)]);
    let actions = checked_actions(&scene, vec![[0.45, 0.0], [0.6, 0.0], [0.3, 0.0]]);
    assert_eq!(actions.len(), 4);
    assert_eq!(actions.iter().filter(|a| a.temporary).count(), 1);
}

#[test]
fn sampled_layouts_give_valid_actions() {
    let scene = comp_scene();
    let goal = Goal::new(vec![
        relation("left", &[0], &[1]),
        relation("right", &[2], &[3]),
        relation("behind", &[3], &[1]),
    ]);
    let result = run(&scene, &goal, &[left(), right(), behind()], 11);
    let actions = checked_actions(&scene, result.layout.centers.clone());
    let json = serde_json::to_value(&actions[0]).expect("json");
    assert!(json.get("pick").is_some() && json["place"]["position"].as_array().is_some_and(|p| p.len() == 3));
    assert!(json.get("temporary").is_none(), "temporary appears only when true");
}

/// Takes every `every`-th frame the sampler offers.
struct EveryNth {
    every: usize,
    offered: usize,
    frames: Vec<LiveFrame>,
}

impl FrameSink for EveryNth {
    fn wants_frame(&mut self) -> bool {
        self.offered += 1;
        (self.offered - 1).is_multiple_of(self.every)
    }

    fn frame(&mut self, frame: LiveFrame) {
        self.frames.push(frame);
    }
}

#[test]
fn a_frame_sink_sees_the_leading_chain_while_it_runs_and_changes_nothing() {
    let scene = comp_scene();
    let goal = Goal::new(vec![relation("left", &[0], &[1]), relation("behind", &[0], &[2])]);
    let models = [left(), behind()];
    let settings = SamplerSettings {
        n_steps: 40,
        n_chains: 4,
        ..SamplerSettings::default()
    };
    let plain = sample(&scene, &goal, &models, &settings, &mut settings.rng()).expect("sample");
    // The sampler's result with every `every`-th frame taken, and the sink that took them.
    let watch = |every| {
        let mut sink = EveryNth {
            every,
            offered: 0,
            frames: Vec::new(),
        };
        let result = sample_watched(
            &scene,
            &goal,
            &models,
            &settings,
            &mut settings.rng(),
            &|| false,
            &mut sink,
        )
        .expect("sample")
        .expect("not stopped");
        (result, sink)
    };
    let (watched, sink) = watch(1);
    assert_eq!(watched, plain, "watching does not change the result");
    assert_eq!(
        sink.offered % settings.n_steps,
        0,
        "every step of every round is offered"
    );
    assert_eq!(sink.frames.len(), sink.offered);
    let start = scene.centers();
    for (k, live) in sink.frames.iter().enumerate() {
        assert_eq!(live.round, k / settings.n_steps);
        assert_eq!(live.frame.step, k % settings.n_steps);
        assert_eq!(live.n_steps, settings.n_steps);
        assert!(live.chain < settings.n_chains);
        assert_eq!(live.frame.centers[1..], start[1..], "what may not move stays");
        let floored: f64 = live.frame.floored_energies.iter().sum();
        assert!((live.frame.total - floored - live.frame.prior_energy).abs() < 1e-9);
    }
    // At the last step the leading chain is the winning chain.
    let best = &plain.chains[plain.best_chain];
    assert!(
        sink.frames.iter().any(|l| l.frame.step + 1 == settings.n_steps
            && l.chain == plain.best_chain
            && l.frame.centers == best.layout.centers),
        "the winner leads at the end of its round"
    );

    // A sink that takes a frame now and then gets only those.
    let (_, sparse) = watch(7);
    assert_eq!(sparse.frames.len(), sparse.offered.div_ceil(7));
}

/// A one-concept library of the test "left of", calibrated so its floor is in play.
fn left_library() -> Library {
    let model = left();
    let threshold = f64::from(model.threshold);
    let card = ConceptCard {
        allows_overlap: Some(false),
        training: Some(calibrated(0.1 * threshold, threshold)),
        ..card("left", ConceptKind::Relation, &["left of"], model.threshold)
    };
    Library::new(vec![Concept {
        card,
        energy: Some(model.energy),
    }])
    .expect("library")
}

#[test]
fn the_plan_is_the_settled_goal_by_id_with_its_actions_verdicts_and_the_contract() {
    let mut objects = vec![cube("a", 0.5, 0.2), cube("b", 0.5, 0.0), cube("c", 0.4, -0.2)];
    objects[1].color = "blue".into();
    objects[2].color = "green".into();
    let scene = scene(objects);
    let library = left_library();
    let program = srem_plan::parse("put the red cube left of the blue cube", library.lexicon()).expect("parses");
    let goal = srem_plan::ground(&program, &scene).expect("grounds");
    let settings = SamplerSettings {
        seed: 4,
        n_steps: 60,
        ..SamplerSettings::default()
    };
    let planner = EbmPlanner::new(library, settings);
    let direct = planner.sample(&scene, &goal, &mut settings.rng()).expect("sample");
    let plan = planner
        .plan_goal(&scene, &program, &goal, &mut settings.rng(), &|| false, &mut NoFrames)
        .expect("plan")
        .expect("not stopped");
    assert_eq!(plan.layout(), direct.layout, "the goal is the sampler's settled layout");
    let ids: Vec<_> = plan.goal.objects.iter().map(|o| o.id.as_str()).collect();
    assert_eq!(ids, ["a", "b", "c"]);
    let moved: Vec<String> = moved_objects(&scene, &direct.layout)
        .iter()
        .map(|&i| scene.objects[i].id.clone())
        .collect();
    assert_eq!(plan.moved, moved);
    assert_eq!(plan.moved, ["a"]);
    assert_eq!(plan.actions, plan_actions(&scene, &direct.layout).expect("actions"));
    assert_eq!(
        plan.goal.objects[2].position, scene.objects[2].position,
        "c stays where it was"
    );
    let term = &plan.terms[0];
    assert!(plan.all_satisfied(), "{:?}", plan.terms);
    assert_eq!(
        (term.subjects.as_slice(), term.references.as_slice()),
        (&["a".to_string()][..], &["b".to_string()][..])
    );
    assert_eq!(
        term.satisfied,
        term.worst_energy < term.threshold,
        "the worst-pair rule"
    );
    assert!(term.floored_energy >= term.energy, "floored at {}", term.floored_energy);
    assert!((plan.total - term.floored_energy - plan.prior_energy).abs() < 1e-12);
    assert_eq!(plan.frames, direct.frames);
    assert_eq!(
        plan.chains[plan.best_chain].layout.centers,
        direct.chains[direct.best_chain].layout.centers
    );

    // The JSON keeps docs/formats.md's `srem plan --json` contract.
    let json = serde_json::to_value(&plan).expect("json");
    for key in ["program", "goal", "moved", "actions", "terms"] {
        assert!(json.get(key).is_some(), "{key}");
    }
    // An addition: the pairs of terms found not to hold together before sampling (none here).
    assert_eq!(json["conflicts"], serde_json::json!([]));
    let object = &json["goal"]["objects"][0];
    assert_eq!(object["id"], "a");
    assert_eq!(object["position"].as_array().map(Vec::len), Some(3));
    assert!(object["yaw"].is_number());
    assert_eq!(json["moved"], serde_json::json!(["a"]));
    assert_eq!(json["actions"][0]["pick"], "a");
    assert_eq!(
        json["actions"][0]["place"]["position"].as_array().map(Vec::len),
        Some(3)
    );
    let t = &json["terms"][0];
    assert_eq!(t["concept"], "left");
    assert_eq!(t["subjects"], serde_json::json!(["a"]));
    assert_eq!(t["references"], serde_json::json!(["b"]));
    assert!(t["energy"].is_number() && t["satisfied"] == true);
    assert!(t.get("members").is_none(), "a relation has no members");
    let back: srem_plan::Plan = serde_json::from_value(json).expect("the plan reads back");
    assert_eq!(back, plan);
}

#[test]
fn shipped_cards_read_their_calibration_typed_and_write_back_unchanged() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/concepts");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("the shipped library") {
        let path = entry.expect("entry").path();
        if !path.to_string_lossy().ends_with(".card.json") {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("card");
        let card = ConceptCard::from_json(&text).expect("a card reads");
        let training = card.training.as_ref().expect("trained");
        let calibration = training.calibration.as_ref().expect("calibrated");
        assert!(
            calibration.positive_p50 < calibration.positive_p99,
            "{}",
            path.display()
        );
        assert!(f64::from(card.threshold.expect("threshold")) >= calibration.positive_p99);
        assert!(training.steps.is_some_and(|s| s > 0));
        let before: serde_json::Value = serde_json::from_str(&text).expect("json");
        let after: serde_json::Value = serde_json::from_str(&card.to_json()).expect("json");
        assert_eq!(after, before, "{}: every figure kept", path.display());
        n += 1;
    }
    assert!(n >= 7, "{n} cards");
}
