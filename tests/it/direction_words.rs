//! Every word of every shipped relation card means what docs/formats.md's table says: each word is planned
//! in a scene with the shipped library, and the planned footprints are checked against the table.
//!
//! The words are read from the cards (a word added later is tested with no change here); what a
//! word should mean is decided from its own text by the table's rules (the person stands across
//! the table from the robot, so "closer to me" is in front and "closer to the robot" is behind). A
//! word the rules cannot place fails the test, so the table here grows with the cards.

use std::path::Path;

use srem_plan::{ConceptCard, ConceptKind, SamplerSettings, Scene};

/// A footprint on the table: (x_min, x_max, y_min, y_max) in metres.
#[derive(Debug, Clone, Copy)]
struct Footprint {
    x: [f64; 2],
    y: [f64; 2],
}

/// docs/formats.md's table of meanings, one oracle per meaning.
fn holds(meaning: &str, subject: Footprint, reference: Footprint) -> bool {
    match meaning {
        "left" => subject.y[1] < reference.y[0],
        "right" => subject.y[0] > reference.y[1],
        "behind" => subject.x[1] < reference.x[0],
        "front" => subject.x[0] > reference.x[1],
        "inside" => {
            let overlap = |a: [f64; 2], b: [f64; 2]| (a[1].min(b[1]) - a[0].max(b[0])).max(0.0);
            let area = (subject.x[1] - subject.x[0]) * (subject.y[1] - subject.y[0]);
            overlap(subject.x, reference.x) * overlap(subject.y, reference.y) / area > 0.8
        }
        other => panic!("no oracle for the meaning {other:?}"),
    }
}

/// What a relation word should mean, from docs/formats.md's table and its viewer convention; `None` when
/// the rules do not know the word.
fn meaning_of(word: &str) -> Option<&'static str> {
    let padded = format!(" {} ", word.replace('-', " "));
    let has = |w: &str| padded.contains(&format!(" {w} "));
    let toward = has("closer") || has("nearer");
    let away = has("further") || has("farther");
    if has("robot") {
        // The robot is at the back edge (small x): closer to it is behind, further from it in front.
        return match (toward, away) {
            (true, false) => Some("behind"),
            (false, true) => Some("front"),
            _ => None,
        };
    }
    // Otherwise distance words are the viewer's ("closer than", "closer to me than").
    match (toward, away) {
        (true, false) => return Some("front"),
        (false, true) => return Some("behind"),
        (true, true) => return None,
        (false, false) => {}
    }
    if has("left") {
        return Some("left");
    }
    if has("right") {
        return Some("right");
    }
    if has("front") || has("below") || has("bottom") {
        return Some("front");
    }
    if has("on") && has("top") {
        return Some("inside");
    }
    if has("behind") || has("above") || has("top") || has("back") || has("beyond") {
        return Some("behind");
    }
    if ["in", "inside", "into", "within", "on", "onto"].iter().any(|w| has(w)) {
        return Some("inside");
    }
    None
}

fn repo_root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap()
}

fn shipped_relation_cards() -> Vec<ConceptCard> {
    let dir = repo_root().join("scenes/concepts");
    let mut cards: Vec<ConceptCard> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(".card.json"))
        .map(|p| ConceptCard::from_json(&std::fs::read_to_string(p).unwrap()).unwrap())
        .filter(|c| c.kind == ConceptKind::Relation)
        .collect();
    cards.sort_by(|a, b| a.name.cmp(&b.name));
    cards
}

/// A red cube and a blue bowl, the cube at `cube_xy`, the bowl at `bowl_xy`.
fn scene(cube_xy: [f64; 2], bowl_xy: [f64; 2]) -> Scene {
    let value = serde_json::json!({ "version": 1, "workspace": { "x": [0.25, 0.75], "y": [-0.5, 0.5] },
        "objects": [
            { "id": "cube", "category": "cube", "color": "red", "size": [0.04, 0.04, 0.04],
              "position": [cube_xy[0], cube_xy[1], 0.02] },
            { "id": "bowl", "category": "bowl", "color": "blue", "size": [0.14, 0.14, 0.06],
              "position": [bowl_xy[0], bowl_xy[1], 0.03] },
        ] });
    Scene::from_value(&value, "").unwrap()
}

fn footprint(center: [f64; 2], size: [f64; 3]) -> Footprint {
    Footprint {
        x: [center[0] - size[0] / 2.0, center[0] + size[0] / 2.0],
        y: [center[1] - size[1] / 2.0, center[1] + size[1] / 2.0],
    }
}

fn start_footprints(scene: &Scene) -> (Footprint, Footprint) {
    let at = |i: usize| {
        let o = &scene.objects[i];
        footprint([o.position[0], o.position[1]], o.size)
    };
    (at(0), at(1))
}

#[test]
fn every_relation_word_means_what_the_design_table_says() {
    let library = srem::library_files::shipped_library().unwrap();
    let settings = SamplerSettings {
        n_chains: 4,
        record_frames: false,
        ..SamplerSettings::default()
    };
    // Two starts, mirrored; each word is planned from one where its meaning does not hold yet, so
    // the plan has to move the cube.
    let starts = [scene([0.38, 0.2], [0.6, -0.15]), scene([0.62, -0.2], [0.4, 0.15])];
    let mut failures = Vec::new();
    let mut n_words = 0;
    for card in shipped_relation_cards() {
        for word in &card.words {
            n_words += 1;
            let Some(meaning) = meaning_of(word) else {
                failures.push(format!(
                    "{word:?} ({}): the table's rules do not place this word",
                    card.name
                ));
                continue;
            };
            if meaning != card.name {
                failures.push(format!("{word:?} is in the card {:?} but means {meaning:?}", card.name));
                continue;
            }
            let start = starts
                .iter()
                .find(|s| {
                    let (cube, bowl) = start_footprints(s);
                    !holds(meaning, cube, bowl)
                })
                .unwrap_or(&starts[0]);
            let instruction = format!("put the red cube {word} the blue bowl");
            let planned = srem::plan(start, &instruction, library.clone(), settings)
                .unwrap_or_else(|e| panic!("{instruction:?}: {e:#}"));
            let json = serde_json::to_value(&planned.plan).unwrap();
            let goal = &json["goal"]["objects"];
            let center = |id: &str| {
                let object = goal.as_array().unwrap().iter().find(|o| o["id"] == id).unwrap();
                [
                    object["position"][0].as_f64().unwrap(),
                    object["position"][1].as_f64().unwrap(),
                ]
            };
            let cube = footprint(center("cube"), start.objects[0].size);
            let bowl = footprint(center("bowl"), start.objects[1].size);
            if !holds(meaning, cube, bowl) {
                failures.push(format!(
                    "{instruction:?}: planned cube {cube:?}, bowl {bowl:?} do not satisfy {meaning:?}"
                ));
            }
        }
    }
    assert!(n_words >= 20, "only {n_words} relation words in the shipped cards");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_rules_place_distance_words_in_the_viewers_frame() {
    // The rules themselves, on words a card might say (and the two that once shipped inverted).
    assert_eq!(meaning_of("closer to the robot than"), Some("behind"));
    assert_eq!(meaning_of("further from the robot than"), Some("front"));
    assert_eq!(meaning_of("closer to me than"), Some("front"));
    assert_eq!(meaning_of("farther from me than"), Some("behind"));
    assert_eq!(meaning_of("on top of"), Some("inside"));
    assert_eq!(meaning_of("at the top of"), Some("behind"));
    assert_eq!(meaning_of("in front of"), Some("front"));
    assert_eq!(meaning_of("on the left-hand side of"), Some("left"));
    assert_eq!(meaning_of("diagonally from"), None);
}
