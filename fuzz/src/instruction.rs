//! The instruction parser and grounder, on any text and any scene: a reading gives a program
//! whose spans lie inside the text, and a goal over the scene's objects and the library's
//! concepts; a refusal's span lies inside the text too. Reading twice reads the same.

use std::sync::OnceLock;

use serde_json::Value;
use srem_plan::{Goal, Instruction, Library, Object, Scene, Term};

use crate::pieces::split;

/// Nouns and colours the generated scenes draw from: the catalogue's words and a few it lacks.
const CATEGORIES: [&str; 10] = [
    "cube", "cylinder", "ring", "bowl", "plate", "cone", "pyramid", "star", "mug", "block",
];
const COLORS: [&str; 10] = [
    "red",
    "green",
    "blue",
    "yellow",
    "orange",
    "purple",
    "light blue",
    "gray",
    "pink",
    "white",
];

/// The shipped library, loaded once per process.
pub fn library() -> &'static Library {
    static LIBRARY: OnceLock<Library> = OnceLock::new();
    LIBRARY.get_or_init(|| srem::library_files::shipped_library().expect("the shipped library loads"))
}

/// Input: a scene (a scene file, or bytes a scene is made of) and the instruction's text.
pub fn check(data: &[u8]) {
    let pieces = split(data, 2);
    let scene = scene_of(pieces[0]);
    let text = String::from_utf8_lossy(pieces[1]);
    check_instruction(&text, &scene, library());
}

/// The parser's and the grounder's invariants for `text` on `scene`.
pub fn check_instruction(text: &str, scene: &Scene, library: &Library) {
    let read = Instruction::read(text, library);
    let again = Instruction::read(text, library);
    match (&read, &again) {
        (Ok(a), Ok(b)) => assert_eq!(a.program(), b.program(), "a second reading of {text:?} differs"),
        (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "a second refusal of {text:?} differs"),
        _ => panic!("{text:?} read once and refused once"),
    }
    let instruction = match read {
        Ok(instruction) => instruction,
        Err(err) => return refusal_is_placed(&err, text, "the parser"),
    };
    let program = serde_json::to_value(instruction.program()).expect("a program serialises");
    for_each_span(&program, &mut |span| span_is_inside(span, text, "a program"));
    assert!(
        !instruction.program().predicates.is_empty(),
        "{text:?} read to a program that asks for nothing"
    );
    match instruction.grounded(scene) {
        Ok(grounded) => goal_is_over(&grounded.goal, scene, library, text),
        Err(err) => refusal_is_placed(&err, text, "the grounder"),
    }
}

/// A refusal says what was wrong, and where, inside the text.
fn refusal_is_placed(err: &srem_plan::Error, text: &str, who: &str) {
    assert!(
        !err.to_string().trim().is_empty(),
        "{who} refused {text:?} without a word"
    );
    if let Some(span) = err.span() {
        span_is_inside([span.start, span.end], text, who);
    }
}

fn span_is_inside([start, end]: [usize; 2], text: &str, whose: &str) {
    assert!(
        start <= end && end <= text.len() && text.is_char_boundary(start) && text.is_char_boundary(end),
        "{whose}'s span [{start}, {end}] is not inside {text:?} ({} bytes)",
        text.len()
    );
}

/// Calls `f` with every `"span": [start, end]` in `value`.
fn for_each_span(value: &Value, f: &mut dyn FnMut([usize; 2])) {
    match value {
        Value::Object(map) => {
            for (key, v) in map {
                if key == "span" {
                    let pair = v
                        .as_array()
                        .and_then(|a| Some([a.first()?.as_u64()?, a.get(1)?.as_u64()?]));
                    let [start, end] = pair.unwrap_or_else(|| panic!("a span that is not two numbers: {v}"));
                    f([start as usize, end as usize]);
                } else {
                    for_each_span(v, f);
                }
            }
        }
        Value::Array(items) => items.iter().for_each(|v| for_each_span(v, f)),
        _ => {}
    }
}

/// A goal names the scene's objects and the library's concepts, and no relation places an
/// object with respect to itself.
fn goal_is_over(goal: &Goal, scene: &Scene, library: &Library, text: &str) {
    let n = scene.objects.len();
    assert!(!goal.terms.is_empty(), "{text:?} grounded to a goal of no terms");
    for term in &goal.terms {
        assert!(
            library.get(term.concept()).is_some(),
            "{text:?}: a term of unknown concept {}",
            term.concept()
        );
        match term {
            Term::Relation {
                subjects, references, ..
            } => {
                assert!(
                    !subjects.is_empty() && !references.is_empty(),
                    "{text:?}: an empty side in {term:?}"
                );
                assert!(
                    subjects.iter().chain(references).all(|&i| i < n),
                    "{text:?}: {term:?} names no object"
                );
                assert!(
                    !(subjects.len() == 1 && references == subjects),
                    "{text:?}: {term:?} places an object with respect to itself"
                );
            }
            Term::Shape { members, .. } => {
                assert!(
                    !members.is_empty() && members.iter().all(|&i| i < n),
                    "{text:?}: {term:?} names no object"
                );
            }
        }
    }
    assert!(
        goal.movable.iter().all(|&i| i < n),
        "{text:?}: a movable index past the scene"
    );
}

/// A scene file when `bytes` is one, else a scene made of them: six bytes an object (noun,
/// colour, size, x, y, yaw), at most twelve objects, on the default workspace.
pub fn scene_of(bytes: &[u8]) -> Scene {
    if let Some(scene) = std::str::from_utf8(bytes).ok().and_then(|t| Scene::from_json(t).ok()) {
        return scene;
    }
    let mut scene = Scene::empty();
    let [x0, x1] = scene.workspace.x;
    let [y0, y1] = scene.workspace.y;
    let unit = |b: u8| f64::from(b) / 255.0;
    for (i, b) in bytes.chunks_exact(6).take(12).enumerate() {
        let side_m = 0.03 + 0.09 * unit(b[2]);
        scene.objects.push(Object {
            id: format!("o{}", i + 1),
            category: CATEGORIES[usize::from(b[0]) % CATEGORIES.len()].to_string(),
            color: COLORS[usize::from(b[1]) % COLORS.len()].to_string(),
            rgb: None,
            size: [side_m, side_m, side_m / 2.0],
            position: [x0 + (x1 - x0) * unit(b[3]), y0 + (y1 - y0) * unit(b[4]), side_m / 4.0],
            yaw: std::f64::consts::PI * unit(b[5]),
        });
    }
    scene
}
