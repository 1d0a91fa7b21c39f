//! Benchmark generators, example sets and baseline planners.
//!
//! Every generated episode is feasible: its scene is valid, its witness layout is physically
//! possible and scores 1, the start does not already satisfy single relations, comp-one-step or
//! put-block-in-bowl, and the instruction parses and grounds to exactly the truth's objects.

use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use srem_eval::{
    Episode, InitialPlanner, Score, SequentialPlanner, Split, Suite, Truth, example_set, generate, is_physical,
    relation_holds, reward, shape_reward,
};
use srem_plan::{ConceptKind, ExampleSet, Goal, Library, Planner, Term, ground, parse};

fn library() -> Library {
    srem::library_files::shipped_library().unwrap()
}

fn index_of(episode: &Episode, id: &str) -> usize {
    episode.scene.index_of(id).unwrap()
}

/// The grounded goal names exactly the truth's relations or members, and moves what the episode lets move.
fn check_grounding(episode: &Episode, goal: &Goal) {
    let context = &episode.instruction;
    match &episode.truth {
        Truth::Relations { relations, .. } => {
            // Every grounded pair is a truth relation (several blocks may share one term) ...
            for term in &goal.terms {
                let Term::Relation {
                    concept,
                    subjects,
                    references,
                } = term
                else {
                    panic!("{context}: {term:?}")
                };
                for &s in subjects {
                    for &r in references {
                        let named = relations.iter().any(|t| {
                            &t.concept == concept
                                && index_of(episode, &t.subject) == s
                                && index_of(episode, &t.reference) == r
                        });
                        assert!(named, "{context}: {term:?} is not in the truth");
                    }
                }
            }
            // ... and every truth relation is grounded.
            for relation in relations {
                let (s, r) = (
                    index_of(episode, &relation.subject),
                    index_of(episode, &relation.reference),
                );
                let found = goal.terms.iter().any(|t| match t {
                    Term::Relation {
                        concept,
                        subjects,
                        references,
                    } => concept == &relation.concept && subjects.contains(&s) && references.contains(&r),
                    Term::Shape { .. } => false,
                });
                assert!(found, "{context}: {relation:?} not in {:?}", goal.terms);
            }
        }
        Truth::Shape { concept, members } => {
            let mut expected: Vec<usize> = members.iter().map(|m| index_of(episode, m)).collect();
            expected.sort_unstable();
            assert_eq!(
                goal.terms,
                vec![Term::Shape {
                    concept: concept.clone(),
                    members: expected
                }],
                "{context}"
            );
        }
    }
    let mut movable: Vec<usize> = episode.movable.iter().map(|m| index_of(episode, m)).collect();
    movable.sort_unstable();
    assert_eq!(goal.movable, movable, "{context}");
}

#[test]
fn every_generated_episode_is_feasible_and_grounds_to_its_truth() {
    let library = library();
    for (suite, split, index) in every_suite_and_split(0..60) {
        let seed = 1 + index as u64 % 5;
        let episode = generate(suite, split, index, seed).unwrap();
        let context = format!("{} {} {index}: {}", suite.name(), split.name(), episode.instruction);
        episode.scene.validate().unwrap();
        assert!(is_physical(&episode.scene), "{context}: start overlaps");
        let goal_scene = episode.witness_scene();
        goal_scene.validate().unwrap();
        assert!(
            is_physical(&goal_scene),
            "{context}: witness overlaps or leaves the table"
        );
        assert_eq!(
            reward(&episode.truth, &goal_scene).unwrap(),
            1.0,
            "{context}: witness does not score 1"
        );
        // Objects that may not move stand where they started in the witness.
        for (i, object) in episode.scene.objects.iter().enumerate() {
            if !episode.movable.contains(&object.id) {
                assert_eq!(episode.witness.centers[i], object.center_xy(), "{context}");
            }
        }
        if !matches!(suite, Suite::CompGroup | Suite::Circle | Suite::Line) {
            assert!(
                reward(&episode.truth, &episode.scene).unwrap() < 1.0,
                "{context}: start already done"
            );
        }
        let program = parse(&episode.instruction, library.lexicon()).unwrap_or_else(|e| panic!("{context}: {e}"));
        let goal = ground(&program, &episode.scene).unwrap_or_else(|e| panic!("{context}: {e}"));
        check_grounding(&episode, &goal);
    }
}

/// Episode indices `indices` of every suite and split.
pub(crate) fn every_suite_and_split(indices: std::ops::Range<usize>) -> impl Iterator<Item = (Suite, Split, usize)> {
    Suite::ALL
        .into_iter()
        .flat_map(|suite| Split::ALL.into_iter().map(move |split| (suite, split)))
        .flat_map(move |(suite, split)| indices.clone().map(move |index| (suite, split, index)))
}

#[test]
fn generation_is_deterministic_and_files_round_trip() {
    for suite in Suite::ALL {
        let a = generate(suite, Split::UnseenColors, 3, 42).unwrap();
        assert_eq!(a, generate(suite, Split::UnseenColors, 3, 42).unwrap());
        assert_ne!(a.scene, generate(suite, Split::UnseenColors, 4, 42).unwrap().scene);
        // JSON keeps every field; floats come back within an ulp or so.
        let b = Episode::from_json(&a.to_json()).unwrap();
        assert_eq!(
            (&b.instruction, &b.truth, &b.movable, b.seed),
            (&a.instruction, &a.truth, &a.movable, a.seed)
        );
        for (p, q) in b
            .scene
            .centers()
            .iter()
            .zip(a.scene.centers())
            .chain(b.witness.centers.iter().zip(a.witness.centers.clone()))
        {
            assert!((p[0] - q[0]).abs() < 1e-12 && (p[1] - q[1]).abs() < 1e-12);
        }
    }
}

#[test]
fn splits_use_their_colours_and_nouns() {
    let seen_nouns = ["ring", "cube", "cylinder", "bowl", "block"];
    for suite in Suite::ALL {
        for index in 0..20 {
            let unseen_colors = generate(suite, Split::UnseenColors, index, 9).unwrap();
            for o in &unseen_colors.scene.objects {
                assert!(["blue", "red", "green", "orange", "purple", "pink", "white"].contains(&o.color.as_str()));
            }
            let unseen_objects = generate(suite, Split::UnseenObjects, index, 9).unwrap();
            for o in &unseen_objects.scene.objects {
                assert!(!seen_nouns.contains(&o.category.as_str()), "{}", o.category);
            }
        }
    }
}

fn score(planner: &dyn Planner, suite: Suite, n: usize) -> Score {
    let library = library();
    let rewards: Vec<f64> = (0..n)
        .map(|index| {
            let episode = generate(suite, Split::SeenColors, index, 0).unwrap();
            let goal = ground(&parse(&episode.instruction, library.lexicon()).unwrap(), &episode.scene).unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(index as u64);
            let layout = planner.plan(&episode.scene, &goal, &mut rng).unwrap();
            reward(&episode.truth, &episode.scene.with_centers(&layout.centers)).unwrap()
        })
        .collect();
    Score::from_rewards(&rewards)
}

#[test]
fn initial_planner_reproduces_the_no_movement_row() {
    assert_eq!(score(&InitialPlanner, Suite::CompOneStep, 60).task_progress, 0.0);
    for suite in [Suite::Left, Suite::Front, Suite::PutBlockInBowl] {
        assert_eq!(score(&InitialPlanner, suite, 30).task_progress, 0.0);
    }
    let group = score(&InitialPlanner, Suite::CompGroup, 100).task_progress;
    assert!(
        (20.0..=50.0).contains(&group),
        "comp-group with nothing moving: TP {group}"
    );
}

#[test]
fn sequential_planner_solves_single_predicates_and_not_every_composition() {
    for suite in [
        Suite::Left,
        Suite::Right,
        Suite::Behind,
        Suite::Front,
        Suite::Circle,
        Suite::Line,
    ] {
        assert_eq!(
            score(&SequentialPlanner, suite, 20).task_completion,
            100.0,
            "{}",
            suite.name()
        );
    }
    let one_step = score(&SequentialPlanner, Suite::CompOneStep, 60);
    assert!(
        one_step.task_completion > 30.0 && one_step.task_completion < 100.0,
        "{one_step:?}"
    );
    let group = score(&SequentialPlanner, Suite::CompGroup, 60);
    let initial = score(&InitialPlanner, Suite::CompGroup, 60);
    assert!(group.task_progress > initial.task_progress, "{group:?} vs {initial:?}");
}

fn check_set(set: &ExampleSet) {
    let set = ExampleSet::from_json(&set.to_json()).unwrap();
    for (k, example) in set.examples.iter().enumerate() {
        let scene = &example.scene;
        assert!(is_physical(scene), "{} example {k}", set.concept);
        let fp = |id: &String| scene.objects[scene.index_of(id).unwrap()].footprint();
        match set.kind {
            ConceptKind::Relation => {
                let holds = relation_holds(&set.concept, &fp(&example.subjects[0]), &fp(&example.references[0]));
                assert_eq!(holds, Some(true), "{} example {k}", set.concept);
            }
            ConceptKind::Shape => {
                let centers: Vec<[f64; 2]> = example
                    .members
                    .iter()
                    .map(|m| scene.objects[scene.index_of(m).unwrap()].center_xy())
                    .collect();
                assert_eq!(
                    shape_reward(&set.concept, &centers),
                    Some(1.0),
                    "{} example {k}",
                    set.concept
                );
            }
        }
    }
}

#[test]
fn example_sets_are_positive_and_varied() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for concept in ["left", "right", "behind", "front", "inside", "circle", "line"] {
        check_set(&example_set(concept, 20, &mut rng).unwrap());
    }
    // Lines come at many angles, circles and lines with varied member counts.
    let lines = example_set("line", 30, &mut rng).unwrap();
    let angles: Vec<f64> = lines
        .examples
        .iter()
        .map(|e| {
            let c: Vec<[f64; 2]> = e
                .members
                .iter()
                .map(|m| e.scene.objects[e.scene.index_of(m).unwrap()].center_xy())
                .collect();
            let (dx, dy) = (c[c.len() - 1][0] - c[0][0], c[c.len() - 1][1] - c[0][1]);
            dy.atan2(dx).rem_euclid(std::f64::consts::PI)
        })
        .collect();
    let spread = angles.iter().cloned().fold(f64::MIN, f64::max) - angles.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread > 1.5, "line angles span only {spread} rad");
    let counts: std::collections::BTreeSet<usize> = lines.examples.iter().map(|e| e.members.len()).collect();
    assert!(counts.len() >= 3, "{counts:?}");
    assert!(example_set("near", 3, &mut rng).is_err());
}

#[test]
fn shipped_example_files_are_valid_positives() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/examples");
    for (concept, n) in [
        ("left", 10),
        ("right", 10),
        ("behind", 10),
        ("front", 10),
        ("inside", 40),
        ("circle", 10),
        ("line", 10),
    ] {
        let text = std::fs::read_to_string(dir.join(format!("{concept}.examples.json"))).unwrap();
        let set = ExampleSet::from_json(&text).unwrap();
        assert_eq!((set.concept.as_str(), set.examples.len()), (concept, n));
        check_set(&set);
    }
}

/// The smallest gap between a subject and its reference along `axis` in a concept's examples.
fn smallest_example_gap(concept: &str, axis: usize) -> f32 {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/examples");
    let text = std::fs::read_to_string(dir.join(format!("{concept}.examples.json"))).unwrap();
    let set = ExampleSet::from_json(&text).unwrap();
    let mut smallest = f64::INFINITY;
    for example in &set.examples {
        let footprint = |id: &String| example.scene.objects[example.scene.index_of(id).unwrap()].footprint();
        for (s, r) in example.subjects.iter().zip(&example.references) {
            let (s, r) = (footprint(s), footprint(r));
            smallest = smallest.min((s.mins[axis] - r.maxs[axis]).max(r.mins[axis] - s.maxs[axis]));
        }
    }
    smallest as f32
}

/// The shipped relations hold all along their side of a reference, not only near the offsets
/// their ten examples had: a 4 cm cube beside a 4 cm cube at the table's centre, straight or
/// moved 6 cm across, at gaps of 6–40 cm along y (left, right) and 6–12 cm along x (behind,
/// front), is satisfied by its concept's own verdict; the same cube on the far side, or half over
/// the reference, or a 15 cm subject 2 cm over it, is not. A gap smaller than every example's is not asked of a concept (right's
/// examples keep 7.5 cm and more, and its edge is learned between that and touching). The networks
/// shipped at the end of the third session failed 28 of the 108 checks.
#[test]
fn shipped_relations_hold_along_their_whole_side() {
    use srem_plan::{BoxPair, ConceptEnergy};
    let library = library();
    let reference = [0.5f32, 0.0];
    let size = [0.04f32, 0.04];
    let mut failures = Vec::new();
    // (concept, the axis it orders, the sign of the subject's side, the gaps in metres)
    let cases: [(&str, usize, f32, &[f32]); 4] = [
        ("left", 1, -1.0, &[0.06, 0.1, 0.2, 0.3, 0.4]),
        ("right", 1, 1.0, &[0.06, 0.1, 0.2, 0.3, 0.4]),
        ("behind", 0, -1.0, &[0.06, 0.09, 0.12]),
        ("front", 0, 1.0, &[0.06, 0.09, 0.12]),
    ];
    for (concept, axis, sign, gaps) in cases {
        let ConceptEnergy::Relation(energy) = library.energy(concept).unwrap() else {
            panic!("{concept} is not a relation")
        };
        let threshold = library.get(concept).unwrap().card.threshold.unwrap();
        let verdict = |along: f32, across: f32, subject_size: [f32; 2]| {
            let mut center = reference;
            center[axis] += along;
            center[1 - axis] += across;
            let pair = BoxPair {
                subject_center: center,
                subject_size,
                reference_center: reference,
                reference_size: size,
            };
            let mut e = [0.0f32];
            energy.energy(&[pair], &mut e);
            (e[0], e[0] < threshold)
        };
        let smallest = smallest_example_gap(concept, axis);
        for &gap in gaps.iter().filter(|&&gap| gap >= smallest) {
            for across in [-0.06, 0.0, 0.06] {
                let along = gap + size[axis];
                let (e, holds) = verdict(sign * along, across, size);
                if !holds {
                    failures.push(format!(
                        "{concept}: gap {gap} m, {across} m across: energy {e} ≥ threshold {threshold}"
                    ));
                }
                let (e, holds) = verdict(-sign * along, across, size);
                if holds {
                    failures.push(format!(
                        "{concept} on the far side: gap {gap} m, {across} m across: energy {e}"
                    ));
                }
            }
        }
        for across in [-0.06, 0.0, 0.06] {
            let (e, holds) = verdict(sign * 0.5 * size[axis], across, size);
            if holds {
                failures.push(format!("{concept} overlapping by half: {across} m across: energy {e}"));
            }
            // A 15 cm bowl 2 cm over a 4 cm cube: the edges count, not the centres. (At 1 cm the
            // shipped `left` still says yes 6 cm across, by 0.014 of energy.)
            let big = [0.15f32, 0.15];
            let (e, holds) = verdict(sign * (0.5 * (big[axis] + size[axis]) - 0.02), across, big);
            if holds {
                failures.push(format!(
                    "{concept}: a 15 cm subject 2 cm over, {across} m across: energy {e}"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The benchmark reads and grounds an instruction as the page and `srem plan` do (the core's one
/// door): a referring expression ("the cube left of the green bowl") is judged by the library's
/// own energies, where `ground`, the benchmark's grounding before, refused it for want of a judge.
#[test]
fn the_benchmark_grounds_a_referring_expression_as_the_page_does() {
    let library = library();
    let mut episode = generate(Suite::Left, Split::SeenColors, 0, 0).unwrap();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/default.scene.json");
    episode.scene = srem::files::read_scene(&path).unwrap();
    episode.instruction = "put the cube that is left of the green bowl to the right of the purple cylinder".into();

    let program = parse(&episode.instruction, library.lexicon()).unwrap();
    let refused = ground(&program, &episode.scene).unwrap_err();
    assert!(refused.to_string().contains("needs the concept library"), "{refused}");

    let instruction = srem_eval::read_episode(&episode, srem_eval::Phrasing::Canonical, &library).unwrap();
    let goal = instruction.ground(&episode.scene).unwrap();
    let page = srem_plan::Instruction::read(&episode.instruction, &library)
        .and_then(|i| i.ground(&episode.scene))
        .unwrap();
    assert_eq!(goal, page, "the benchmark grounds as the page does");
    let Term::Relation {
        subjects, references, ..
    } = &goal.terms[0]
    else {
        panic!("{goal:?}")
    };
    assert_eq!(
        subjects,
        &vec![index_of(&episode, "o1")],
        "the red cube is the one left of the green bowl"
    );
    assert_eq!(references, &vec![index_of(&episode, "o9")]);

    // The benchmark plans that goal; the page's door plans the same instruction from its text.
    let settings = srem_plan::SamplerSettings::default();
    let planner = srem_plan::EbmPlanner::new(library.clone(), settings);
    let layout = planner
        .plan(&episode.scene, &goal, &mut ChaCha8Rng::seed_from_u64(0))
        .unwrap();
    assert_eq!(layout.centers.len(), episode.scene.objects.len());
    let planned = srem_plan::plan_instruction(
        &episode.scene,
        &episode.instruction,
        &library,
        &settings,
        &|| false,
        &mut srem_plan::NoFrames,
    )
    .unwrap()
    .expect("not stopped");
    assert_eq!(planned.goal, goal);
    assert_eq!(planned.plan.program, *instruction.program());
}
