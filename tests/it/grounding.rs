//! Grounding: noun phrases to object ids by colour, category (singular or plural) and id.

use srem_core::{Error, Goal, NounPhrase, Predicate, Program, Quantifier, Scene, Span, Term, ground, ground_phrase};

fn scene() -> Scene {
    let object = |id: &str, category: &str, color: &str, x: f64, y: f64| {
        serde_json::json!({ "id": id, "category": category, "color": color,
            "size": [0.04, 0.04, 0.02], "position": [x, y, 0.01] })
    };
    let value = serde_json::json!({ "version": 1, "workspace": { "x": [0.25, 0.75], "y": [-0.5, 0.5] },
        "objects": [
            object("a", "cube", "red", 0.3, -0.3),
            object("b", "cube", "red", 0.4, -0.2),
            object("c", "bowl", "blue", 0.5, 0.0),
            object("d", "star", "orange", 0.6, 0.2),
            object("e", "box", "Grey", 0.7, 0.4),
        ] });
    Scene::from_value(&value, "").unwrap()
}

fn phrase(color: Option<&str>, category: Option<&str>, quantifier: Quantifier) -> NounPhrase {
    NounPhrase {
        text: [color, category].into_iter().flatten().collect::<Vec<_>>().join(" "),
        span: Span::new(4, 12),
        color: color.map(str::to_string),
        category: category.map(str::to_string),
        plural: quantifier == Quantifier::All,
        quantifier,
    }
}

fn ids(scene: &Scene, idx: &[usize]) -> Vec<String> {
    idx.iter().map(|&i| scene.objects[i].id.clone()).collect()
}

#[test]
fn plural_and_all_take_every_match() {
    let scene = scene();
    let got = ground_phrase(&phrase(Some("red"), Some("cubes"), Quantifier::All), &scene).unwrap();
    assert_eq!(ids(&scene, &got), ["a", "b"]);
    let got = ground_phrase(&phrase(None, Some("cube"), Quantifier::All), &scene).unwrap();
    assert_eq!(ids(&scene, &got), ["a", "b"]);
}

#[test]
fn unseen_nouns_and_colours_match_the_scene() {
    let scene = scene();
    let got = ground_phrase(&phrase(Some("orange"), Some("star"), Quantifier::One), &scene).unwrap();
    assert_eq!(ids(&scene, &got), ["d"]);
    let got = ground_phrase(&phrase(Some("gray"), Some("boxes"), Quantifier::All), &scene).unwrap();
    assert_eq!(ids(&scene, &got), ["e"], "grey/gray and -es plurals");
    let got = ground_phrase(&phrase(Some("blue"), Some("object"), Quantifier::One), &scene).unwrap();
    assert_eq!(ids(&scene, &got), ["c"]);
    let got = ground_phrase(&phrase(Some("big orange"), Some("star"), Quantifier::One), &scene).unwrap();
    assert_eq!(ids(&scene, &got), ["d"], "modifiers before the colour");
    assert!(ground_phrase(&phrase(Some("orange big"), Some("star"), Quantifier::One), &scene).is_err());
}

#[test]
fn singular_phrase_with_several_matches_lists_the_candidates() {
    let scene = scene();
    let err = ground_phrase(&phrase(Some("red"), Some("cube"), Quantifier::One), &scene).unwrap_err();
    let Error::Grounding {
        span,
        candidates,
        message,
    } = &err
    else {
        panic!("{err:?}")
    };
    assert_eq!(*span, Span::new(4, 12));
    assert_eq!(candidates, &["a", "b"]);
    assert!(message.contains("matches 2 objects"), "{message}");
}

#[test]
fn phrase_with_no_match_suggests_near_misses() {
    let scene = scene();
    let err = ground_phrase(&phrase(Some("green"), Some("cube"), Quantifier::One), &scene).unwrap_err();
    let Error::Grounding {
        candidates, message, ..
    } = &err
    else {
        panic!("{err:?}")
    };
    assert_eq!(candidates, &["a", "b"]);
    assert!(message.contains("matches no object"), "{message}");
    let err = ground_phrase(&phrase(Some("purple"), Some("ring"), Quantifier::All), &scene).unwrap_err();
    assert!(err.to_string().contains("the scene has"), "{err}");
}

#[test]
fn goal_moves_subjects_and_members_only() {
    let scene = scene();
    let program = Program {
        predicates: vec![
            Predicate::Relation {
                concept: "left".into(),
                span: Span::new(0, 1),
                subject: phrase(Some("orange"), Some("star"), Quantifier::One),
                reference: phrase(Some("blue"), Some("bowl"), Quantifier::One),
            },
            Predicate::Shape {
                concept: "line".into(),
                span: Span::new(0, 1),
                members: phrase(Some("red"), Some("cubes"), Quantifier::All),
            },
        ],
    };
    let goal = ground(&program, &scene).unwrap();
    assert_eq!(
        goal,
        Goal {
            terms: vec![
                Term::Relation {
                    concept: "left".into(),
                    subjects: vec![3],
                    references: vec![2]
                },
                Term::Shape {
                    concept: "line".into(),
                    members: vec![0, 1]
                },
            ],
            movable: vec![0, 1, 3],
        }
    );
}

#[test]
fn an_object_cannot_relate_to_itself() {
    let scene = scene();
    let program = Program {
        predicates: vec![Predicate::Relation {
            concept: "left".into(),
            span: Span::new(0, 1),
            subject: phrase(Some("red"), Some("cubes"), Quantifier::All),
            reference: phrase(None, Some("cubes"), Quantifier::All),
        }],
    };
    let err = ground(&program, &scene).unwrap_err();
    assert!(err.to_string().contains("relative to itself"), "{err}");
}
