//! Terms that cannot hold together, said before sampling, and repeated clauses merged (issue 33,
//! item 9): a contradiction of the shipped library's relations is found by their energies, and no
//! instruction of the benchmark's suites or of the hand-written corpus is called one.

use std::path::Path;
use std::time::Instant;

use srem_eval::{Phrasing, Split, Suite, generate, read_episode, relation_holds};
use srem_plan::{
    Goal, Instruction, Library, NounPhrase, Object, Predicate, SamplerSettings, Scene, Term, TermConflict,
    find_conflicts, singular,
};

fn library() -> Library {
    srem::library_files::shipped_library().unwrap()
}

fn default_scene() -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/default.scene.json");
    Scene::from_json(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn left_of_and_right_of_one_bowl_is_said_before_sampling() {
    let library = library();
    let scene = default_scene();
    let text = "put the red cube left of the blue bowl and right of the blue bowl";
    let grounded = Instruction::read(text, &library).unwrap().grounded(&scene).unwrap();
    let start = Instant::now();
    let conflicts = find_conflicts(&library, &scene, &grounded.goal, &|| false)
        .unwrap()
        .unwrap();
    let check_s = start.elapsed().as_secs_f64();
    assert_eq!(conflicts.len(), 1, "{conflicts:?}");
    assert_eq!(conflicts[0].terms, [0, 1]);
    assert_eq!(conflicts[0].concepts, ["left".to_string(), "right".to_string()]);
    assert_eq!(conflicts[0].objects, ["o1".to_string(), "o3".to_string()]);
    // The plan carries it, as `srem plan --json` prints it.
    let start = Instant::now();
    let planned = srem::plan(&scene, text, library.clone(), SamplerSettings::default()).unwrap();
    let plan_s = start.elapsed().as_secs_f64();
    println!(
        "the check: {:.1} ms; the plan with it: {:.1} ms",
        1e3 * check_s,
        1e3 * plan_s
    );
    assert_eq!(planned.plan.conflicts, conflicts);
    let json = serde_json::to_value(&planned.plan).unwrap();
    assert_eq!(json["conflicts"][0]["concepts"], serde_json::json!(["left", "right"]));
    // Either way round: the bowl left of the cube is the cube right of the bowl.
    let text = "put the red cube left of the blue bowl and put the blue bowl left of the red cube";
    let grounded = Instruction::read(text, &library).unwrap().grounded(&scene).unwrap();
    let conflicts = find_conflicts(&library, &scene, &grounded.goal, &|| false)
        .unwrap()
        .unwrap();
    assert_eq!(conflicts.len(), 1, "{conflicts:?}");
}

#[test]
fn terms_that_can_hold_together_are_no_conflict() {
    let library = library();
    let scene = default_scene();
    for text in [
        "put the red cube left of the blue bowl and behind the blue bowl",
        "put the red cube left of the blue bowl and left of the green bowl",
        "put the red cube in the blue bowl and put the green ring left of the blue bowl",
    ] {
        let grounded = Instruction::read(text, &library).unwrap().grounded(&scene).unwrap();
        let conflicts = find_conflicts(&library, &scene, &grounded.goal, &|| false)
            .unwrap()
            .unwrap();
        assert!(conflicts.is_empty(), "{text}: {conflicts:?}");
    }
}

#[test]
fn a_repeated_clause_is_one_term() {
    let library = library();
    let scene = default_scene();
    let clause = "put the red cube left of the blue bowl";
    let text = vec![clause; 60].join(" and ");
    let grounded = Instruction::read(&text, &library).unwrap().grounded(&scene).unwrap();
    assert_eq!(grounded.program.predicates.len(), 60);
    assert_eq!(grounded.goal.terms.len(), 1, "{:?}", grounded.goal.terms);
    // The same objects named another way, in another order, are the same term too.
    let text = "put the red cube and the blue cube left of the green ring and put the blue cube and the red cube left of the green ring";
    let grounded = Instruction::read(text, &library).unwrap().grounded(&scene).unwrap();
    assert_eq!(grounded.goal.terms.len(), 1);
    // Another concept on the same objects is another term.
    let text = "put the red cube left of the blue bowl and put the red cube behind the blue bowl";
    let grounded = Instruction::read(text, &library).unwrap().grounded(&scene).unwrap();
    assert_eq!(grounded.goal.terms.len(), 2);
}

/// Episodes per suite and split the false-alarm check reads.
const EPISODES: usize = 20;

/// Whether the oracle (docs/formats.md's truth tests, which the planner never sees) finds a
/// placement of the conflict's first object, on a 5 mm grid around the second, where both terms
/// hold: a conflict it can satisfy is a false alarm.
fn oracle_satisfies(scene: &Scene, goal: &Goal, conflict: &TermConflict) -> bool {
    let [s, r] = conflict.objects.clone().map(|id| scene.index_of(&id).unwrap());
    oracle_finds(scene, s, r, &conflict.terms.map(|t| &goal.terms[t]))
}

/// Whether the oracle finds a placement of object `s` (5 mm grid, 30 cm around `r`) where every
/// term of `terms` (relations between `s` and `r`, either way round) holds.
fn oracle_finds(scene: &Scene, s: usize, r: usize, terms: &[&Term]) -> bool {
    let (subject, reference) = (&scene.objects[s], &scene.objects[r]);
    let fixed = reference.footprint();
    let holds_at = |center: [f64; 2], term: &Term| {
        let Term::Relation { concept, subjects, .. } = term else {
            return false;
        };
        let moved = subject.footprint_at(center);
        let verdict = if subjects.contains(&s) {
            relation_holds(concept, &moved, &fixed)
        } else {
            relation_holds(concept, &fixed, &moved)
        };
        verdict.unwrap_or(true)
    };
    let [x0, y0] = reference.center_xy();
    (-60..=60).any(|i| {
        (-60..=60).any(|j| {
            let c = [x0 + 0.005 * i as f64, y0 + 0.005 * j as f64];
            terms.iter().all(|t| holds_at(c, t))
        })
    })
}

#[test]
fn every_two_relations_of_the_library_on_one_pair_are_called_a_conflict_only_when_the_oracle_agrees() {
    let library = library();
    let scene = default_scene();
    let relations = ["left", "right", "behind", "front", "inside"];
    // (subject, reference): a cube and a bowl, two cubes, a ring and a cylinder.
    let pairs = [(0, 2), (0, 1), (4, 6)];
    let (mut n, mut seconds, mut false_alarms, mut found, mut missed) = (0, 0.0, Vec::new(), Vec::new(), Vec::new());
    for (s, r) in pairs {
        for (i, a) in relations.iter().enumerate() {
            for (j, b) in relations.iter().enumerate() {
                for reversed in [false, true] {
                    if (i, reversed) == (j, false) {
                        continue; // the same term twice is merged, never checked
                    }
                    let term = |concept: &str, s: usize, r: usize| Term::Relation {
                        concept: concept.to_string(),
                        subjects: vec![s],
                        references: vec![r],
                    };
                    let first = term(a, s, r);
                    let second = if reversed { term(b, r, s) } else { term(b, s, r) };
                    let what = format!(
                        "{a}({s}, {r}) and {b}({})",
                        if reversed {
                            format!("{r}, {s}")
                        } else {
                            format!("{s}, {r}")
                        }
                    );
                    let goal = Goal::new(vec![first.clone(), second.clone()]);
                    let start = Instant::now();
                    let conflicts = find_conflicts(&library, &scene, &goal, &|| false).unwrap().unwrap();
                    seconds += start.elapsed().as_secs_f64();
                    n += 1;
                    let together = oracle_finds(&scene, s, r, &[&first, &second]);
                    let alone = oracle_finds(&scene, s, r, &[&first]) && oracle_finds(&scene, s, r, &[&second]);
                    match (conflicts.is_empty(), together) {
                        (false, true) => false_alarms.push(what),
                        (false, false) => found.push(what),
                        (true, false) if alone => missed.push(what),
                        _ => {}
                    }
                }
            }
        }
    }
    println!(
        "{n} pairs of terms: {} conflicts found, all the oracle's; {} the oracle calls impossible not found ({}); {:.1} ms a check",
        found.len(),
        missed.len(),
        missed.join(", "),
        1e3 * seconds / n as f64
    );
    assert!(false_alarms.is_empty(), "false alarms: {}", false_alarms.join(", "));
    assert!(
        found.len() >= 12,
        "only {} conflicts found: {}",
        found.len(),
        found.join(", ")
    );
}

/// Whether two relation terms of `goal` relate one pair of objects: what the check samples.
fn shares_a_pair(goal: &Goal) -> bool {
    let pairs = |t: &Term| match t {
        Term::Relation {
            subjects, references, ..
        } => subjects
            .iter()
            .flat_map(|&s| references.iter().map(move |&r| if s < r { (s, r) } else { (r, s) }))
            .collect(),
        Term::Shape { .. } => Vec::new(),
    };
    let all: Vec<Vec<(usize, usize)>> = goal.terms.iter().map(pairs).collect();
    (0..all.len()).any(|i| (i + 1..all.len()).any(|j| all[i].iter().any(|p| all[j].contains(p))))
}

/// Checks `goal`: the conflicts found, split into the oracle's true ones and false alarms.
#[derive(Default)]
struct Tally {
    checked: usize,
    sampled: usize,
    seconds: f64,
    true_conflicts: Vec<String>,
    false_alarms: Vec<String>,
}

impl Tally {
    fn check(&mut self, library: &Library, scene: &Scene, goal: &Goal, text: &str) {
        let start = Instant::now();
        let found = find_conflicts(library, scene, goal, &|| false).unwrap().unwrap();
        self.seconds += start.elapsed().as_secs_f64();
        self.checked += 1;
        self.sampled += usize::from(shares_a_pair(goal));
        for c in found {
            let line = format!("{text}: {}", c.message);
            if oracle_satisfies(scene, goal, &c) {
                self.false_alarms.push(line);
            } else {
                self.true_conflicts.push(line);
            }
        }
    }

    fn report(&self, what: &str) -> String {
        format!(
            "{what}: {} instructions checked, {} with two terms on one pair (sampled), {:.2} ms a check; \
             {} conflicts the oracle confirms, {} false alarms",
            self.checked,
            self.sampled,
            1e3 * self.seconds / self.checked as f64,
            self.true_conflicts.len(),
            self.false_alarms.len()
        )
    }
}

#[test]
fn no_benchmark_instruction_is_called_a_conflict() {
    let library = library();
    let mut tally = Tally::default();
    for suite in Suite::ALL {
        for split in Split::ALL {
            for index in 0..EPISODES {
                let episode = generate(suite, split, index, 0).unwrap();
                for phrasing in [Phrasing::Canonical, Phrasing::Natural] {
                    let instruction = read_episode(&episode, phrasing, &library).unwrap();
                    let goal = instruction.ground(&episode.scene).unwrap();
                    tally.check(&library, &episode.scene, &goal, instruction.text());
                }
            }
        }
    }
    println!("{}", tally.report("benchmark"));
    // Every episode is feasible, so any conflict there is a false alarm.
    let found = [&tally.true_conflicts[..], &tally.false_alarms[..]].concat();
    assert!(found.is_empty(), "false alarms:\n{}", found.join("\n"));
}

/// A scene for a corpus instruction: per phrase with a noun, as many objects of its colour and
/// noun as it names, on a grid.
fn scene_for(predicates: &[Predicate]) -> Scene {
    fn add(phrase: &NounPhrase, wanted: &mut Vec<(String, String)>) {
        for part in &phrase.parts {
            add(part, wanted);
        }
        for relation in &phrase.relations {
            if let Some(reference) = &relation.reference {
                add(reference, wanted);
            }
        }
        if let Some(noun) = &phrase.category {
            let noun = singular(noun);
            if !["object", "thing", "item"].contains(&noun.as_str()) {
                let color = phrase.color.clone().unwrap_or_else(|| "gray".into());
                let n = phrase.count.unwrap_or(if phrase.plural { 2 } else { 1 });
                let have = wanted.iter().filter(|w| w.0 == color && w.1 == noun).count();
                wanted.extend((have..n).map(|_| (color.clone(), noun.clone())));
            }
        }
    }
    let mut wanted = Vec::new();
    for predicate in predicates {
        match predicate {
            Predicate::Relation { subject, reference, .. } => {
                add(subject, &mut wanted);
                add(reference, &mut wanted);
            }
            Predicate::Shape { members, .. } => add(members, &mut wanted),
        }
    }
    let objects = wanted
        .into_iter()
        .take(40)
        .enumerate()
        .map(|(k, (color, category))| Object {
            id: format!("o{}", k + 1),
            category,
            color,
            rgb: None,
            size: [0.04, 0.04, 0.04],
            position: [0.3 + 0.1 * (k % 5) as f64, -0.45 + 0.1 * (k / 5) as f64, 0.02],
            yaw: 0.0,
        })
        .collect();
    Scene {
        version: 1,
        workspace: Default::default(),
        objects,
    }
}

#[test]
fn no_corpus_instruction_is_called_a_conflict() {
    let library = library();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("it/corpus");
    let (mut not_grounded, mut tally) = (0, Tally::default());
    let mut paths: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    paths.sort();
    for path in paths.iter().filter(|p| p.extension().is_some_and(|e| e == "txt")) {
        for line in std::fs::read_to_string(path).unwrap().lines() {
            let line = line.trim();
            let Some((text, _)) = line.rsplit_once(" => ").filter(|_| !line.starts_with('#')) else {
                continue;
            };
            let Ok(instruction) = Instruction::read(text, &library) else {
                continue;
            };
            let scene = scene_for(&instruction.program().predicates);
            let Ok(goal) = instruction.ground(&scene) else {
                not_grounded += 1;
                continue;
            };
            tally.check(&library, &scene, &goal, text);
        }
    }
    println!(
        "{} ({not_grounded} that read did not ground on their scene)",
        tally.report("corpus")
    );
    println!("the corpus's contradictions:\n{}", tally.true_conflicts.join("\n"));
    assert!(
        tally.checked >= 300,
        "only {} corpus instructions grounded",
        tally.checked
    );
    assert!(
        tally.sampled >= 3,
        "only {} corpus instructions have two terms on one pair",
        tally.sampled
    );
    assert!(
        tally.false_alarms.is_empty(),
        "false alarms:\n{}",
        tally.false_alarms.join("\n")
    );
}
