//! Grounding: noun phrases to object ids by colour, category (singular or plural) and id.

use srem_plan::{
    Error, Goal, NounPhrase, PhraseRelation, Predicate, Program, Quantifier, RelationJudge, Scene, SizeWord, Span,
    Term, ground, ground_phrase, ground_phrase_with,
};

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
        ..NounPhrase::default()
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
        ..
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
fn a_misspelt_colour_or_noun_is_respelt_as_the_scene_spells_it() {
    let scene = scene();
    let suggestions = |color: Option<&str>, category: &str, quantifier| {
        let err = ground_phrase(&phrase(color, Some(category), quantifier), &scene).unwrap_err();
        (err.suggestions().to_vec(), err.to_string())
    };
    // The noun, the colour, both, a plural, grey for gray, and "object" for any object.
    let (fixes, message) = suggestions(Some("blue"), "bowel", Quantifier::One);
    assert_eq!(fixes, ["blue bowl"]);
    assert!(message.contains("did you mean \"blue bowl\"?"), "{message}");
    assert_eq!(suggestions(Some("bleu"), "bowl", Quantifier::One).0, ["blue bowl"]);
    assert_eq!(suggestions(Some("oragne"), "strar", Quantifier::One).0, ["orange star"]);
    assert_eq!(suggestions(Some("red"), "cuebs", Quantifier::All).0, ["red cubes"]);
    assert_eq!(suggestions(Some("graay"), "box", Quantifier::One).0, ["gray box"]);
    assert_eq!(suggestions(Some("blue"), "obejct", Quantifier::One).0, ["blue object"]);
    // No fix when nothing is near, or when the respelt phrase still matches nothing.
    assert!(suggestions(Some("red"), "zorgle", Quantifier::One).0.is_empty());
    assert!(
        suggestions(Some("blue"), "cueb", Quantifier::One).0.is_empty(),
        "no blue cube in the scene"
    );
    // A phrase that is spelt right but names nothing gets no respelling.
    assert!(suggestions(Some("green"), "cube", Quantifier::One).0.is_empty());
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
        ignored: Vec::new(),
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
        ignored: Vec::new(),
    };
    let err = ground(&program, &scene).unwrap_err();
    assert!(err.to_string().contains("relative to itself"), "{err}");
}

/// A judge by the objects' centres: "left" when the subject's y is smaller, "behind" when its x is.
struct CentreJudge;

impl RelationJudge for CentreJudge {
    fn holds(&self, concept: &str, scene: &Scene, subject: usize, reference: usize) -> srem_plan::Result<bool> {
        let (s, r) = (scene.objects[subject].position, scene.objects[reference].position);
        match concept {
            "left" => Ok(s[1] < r[1]),
            "behind" => Ok(s[0] < r[0]),
            other => Err(Error::UnknownConcept { concept: other.into() }),
        }
    }
}

fn related(base: NounPhrase, concept: &str, reference: Option<NounPhrase>) -> NounPhrase {
    NounPhrase {
        relations: vec![PhraseRelation {
            concept: concept.into(),
            span: Span::new(0, 1),
            reference: reference.map(Box::new),
        }],
        ..base
    }
}

#[test]
fn a_relation_narrows_a_phrase_by_the_judge() {
    let scene = scene();
    // Cubes a (y −0.3) and b (y −0.2); the star d is at y 0.2: both are left of it, only a is left of b.
    let left_of_b = related(
        phrase(None, Some("cube"), Quantifier::One),
        "left",
        Some(NounPhrase {
            category: Some("b".into()),
            ..phrase(None, Some("b"), Quantifier::One)
        }),
    );
    let got = ground_phrase_with(&left_of_b, &scene, &CentreJudge).unwrap();
    assert_eq!(ids(&scene, &got), ["a"]);
    let left_of_star = related(
        phrase(None, Some("cube"), Quantifier::One),
        "left",
        Some(phrase(Some("orange"), Some("star"), Quantifier::One)),
    );
    let err = ground_phrase_with(&left_of_star, &scene, &CentreJudge).unwrap_err();
    assert!(
        matches!(&err, Error::Grounding { candidates, .. } if candidates == &["a", "b"]),
        "{err}"
    );
    // With no reference: left of the other cubes.
    let leftmost = related(phrase(None, Some("cube"), Quantifier::One), "left", None);
    assert_eq!(
        ids(&scene, &ground_phrase_with(&leftmost, &scene, &CentreJudge).unwrap()),
        ["a"]
    );
    // None is behind the star and the box together... the box e (x 0.7) and the star d (x 0.6):
    let behind_all = related(
        phrase(None, Some("cube"), Quantifier::All),
        "behind",
        Some(phrase(Some("orange"), Some("star"), Quantifier::One)),
    );
    assert_eq!(
        ids(&scene, &ground_phrase_with(&behind_all, &scene, &CentreJudge).unwrap()),
        ["a", "b"]
    );
    let nothing = related(
        phrase(Some("orange"), Some("star"), Quantifier::One),
        "behind",
        Some(phrase(Some("red"), Some("cubes"), Quantifier::All)),
    );
    let err = ground_phrase_with(&nothing, &scene, &CentreJudge).unwrap_err();
    assert!(err.to_string().contains("matches no object"), "{err}");
    // Without a judge, a narrowed phrase is refused, not guessed.
    assert!(ground_phrase(&leftmost, &scene).is_err());
}

#[test]
fn lists_counts_and_sizes() {
    let value = serde_json::json!({ "version": 1, "workspace": { "x": [0.25, 0.75], "y": [-0.5, 0.5] },
        "objects": [
            { "id": "small", "category": "bowl", "color": "blue", "size": [0.1, 0.1, 0.05], "position": [0.4, 0.0, 0.03] },
            { "id": "big", "category": "bowl", "color": "blue", "size": [0.16, 0.16, 0.05], "position": [0.6, 0.2, 0.03] },
            { "id": "c1", "category": "cube", "color": "red", "size": [0.04, 0.04, 0.04], "position": [0.3, -0.3, 0.02] },
            { "id": "c2", "category": "cube", "color": "green", "size": [0.04, 0.04, 0.04], "position": [0.5, -0.3, 0.02] },
        ] });
    let scene = Scene::from_value(&value, "").unwrap();
    let sized = |size| NounPhrase {
        size: Some(size),
        ..phrase(None, Some("bowl"), Quantifier::One)
    };
    assert_eq!(
        ids(&scene, &ground_phrase(&sized(SizeWord::Largest), &scene).unwrap()),
        ["big"]
    );
    assert_eq!(
        ids(&scene, &ground_phrase(&sized(SizeWord::Smallest), &scene).unwrap()),
        ["small"]
    );
    let same_size = NounPhrase {
        size: Some(SizeWord::Largest),
        ..phrase(None, Some("cube"), Quantifier::One)
    };
    let err = ground_phrase(&same_size, &scene).unwrap_err();
    assert!(
        matches!(&err, Error::Grounding { candidates, .. } if candidates == &["c1", "c2"]),
        "{err}"
    );
    let counted = |n| NounPhrase {
        count: Some(n),
        ..phrase(None, Some("cubes"), Quantifier::All)
    };
    assert_eq!(ids(&scene, &ground_phrase(&counted(2), &scene).unwrap()), ["c1", "c2"]);
    let err = ground_phrase(&counted(3), &scene).unwrap_err();
    assert!(err.to_string().contains("says 3, but 2 match"), "{err}");
    let list = NounPhrase {
        parts: vec![
            phrase(Some("green"), Some("cube"), Quantifier::One),
            phrase(Some("red"), Some("cube"), Quantifier::One),
        ],
        ..phrase(None, None, Quantifier::All)
    };
    assert_eq!(ids(&scene, &ground_phrase(&list, &scene).unwrap()), ["c1", "c2"]);
    let twice = NounPhrase {
        parts: vec![
            phrase(Some("red"), Some("cube"), Quantifier::One),
            phrase(None, Some("cubes"), Quantifier::All),
        ],
        ..phrase(None, None, Quantifier::All)
    };
    assert!(ground_phrase(&twice, &scene).unwrap_err().to_string().contains("twice"));
}

#[test]
fn colour_and_noun_synonyms_from_wordnet_ground_to_the_scenes_words() {
    let scene = scene();
    let got = ground_phrase(&phrase(Some("crimson"), Some("cubes"), Quantifier::All), &scene).unwrap();
    assert_eq!(ids(&scene, &got), ["a", "b"], "crimson names red");
    let got = ground_phrase(&phrase(Some("navy"), Some("bowl"), Quantifier::One), &scene).unwrap();
    assert_eq!(ids(&scene, &got), ["c"], "navy names blue");
    let got = ground_phrase(&phrase(Some("red"), Some("blocks"), Quantifier::All), &scene).unwrap();
    assert_eq!(ids(&scene, &got), ["a", "b"], "a cube is a block");
    let got = ground_phrase(&phrase(None, Some("box"), Quantifier::One), &scene).unwrap();
    assert_eq!(ids(&scene, &got), ["e"], "the scene's own noun comes first");
    assert!(
        ground_phrase(&phrase(Some("crimson"), Some("bowl"), Quantifier::One), &scene).is_err(),
        "a synonym that still matches nothing is refused"
    );
}

#[test]
fn the_other_objects_are_those_no_other_phrase_names() {
    let scene = scene();
    let library = srem::library_files::shipped_library().unwrap();
    let text = "put the blue bowl left of the orange star and the other things in a line";
    let goal = srem_plan::Instruction::read(text, &library)
        .unwrap()
        .ground(&scene)
        .unwrap();
    let Term::Shape { members, .. } = &goal.terms[1] else {
        panic!("{goal:?}")
    };
    assert_eq!(
        ids(&scene, members),
        ["a", "b", "e"],
        "{text}: all but the bowl and the star"
    );
}

#[test]
fn two_readings_that_ground_differently_are_refused_with_both_as_rewordings() {
    let library = srem::library_files::shipped_library().unwrap();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/it/corpus/held-out/workshop.scene.json");
    let scene = Scene::from_json(&std::fs::read_to_string(path).unwrap()).unwrap();
    // The pink ring is right of the white bowl already: both readings ground, to different goals.
    let text = "put the pink ring right of the white bowl into the orange bowl";
    let err = srem_plan::Instruction::read(text, &library)
        .unwrap()
        .ground(&scene)
        .unwrap_err();
    assert_eq!(
        err.suggestions(),
        [
            "put the pink ring right of the white bowl and into the orange bowl",
            "put the pink ring that is right of the white bowl into the orange bowl"
        ],
        "{err}"
    );
    for reworded in err.suggestions() {
        let reading = srem_plan::Instruction::read(reworded, &library).unwrap();
        assert!(reading.ground(&scene).is_ok(), "{reworded}: one reading");
    }
    // With "the ring" (two rings) only the second reading grounds, and it is taken.
    let text = "put the ring right of the white bowl into the orange bowl";
    let goal = srem_plan::Instruction::read(text, &library)
        .unwrap()
        .ground(&scene)
        .unwrap();
    let Term::Relation { subjects, .. } = &goal.terms[0] else {
        panic!("{goal:?}")
    };
    assert_eq!(ids(&scene, subjects), ["r2"]);
}
