//! The pass before the grammar: negations and unplannable words refused by name.

use super::shipped;
use crate::error::Error;
use crate::parse::parse;

/// The text at the span of the instruction's refusal.
#[track_caller]
fn refused_at(text: &str) -> String {
    match parse(text, &shipped()) {
        Err(Error::Parse { span, .. }) => text[span.start..span.end].to_string(),
        other => panic!("{text:?} was not refused: {other:?}"),
    }
}

#[test]
fn negations_are_refused_by_name_never_read_as_if_absent() {
    assert_eq!(refused_at("put the not red cube in the bowl"), "not");
    assert_eq!(refused_at("put the cube that is not red in the bowl"), "not");
    assert_eq!(refused_at("put the bowl that isn't blue left of the cube"), "isn't");
    assert_eq!(refused_at("don't move the blue cube"), "don't");
    assert_eq!(refused_at("put every cube except the red one in a line"), "except");
    assert_eq!(refused_at("put the red cube anywhere but in the bowl"), "anywhere but");
    assert_eq!(refused_at("never put the red cube in the bowl"), "never");
}

#[test]
fn relations_and_shapes_with_no_concept_are_refused_by_name() {
    assert_eq!(refused_at("put the red cube between the two bowls"), "between");
    assert_eq!(refused_at("put the red cube next to the bowl"), "next to");
    assert_eq!(refused_at("put the red cube close to the bowl"), "close to");
    assert_eq!(refused_at("put the red cube away from the bowl"), "away from");
    assert_eq!(refused_at("rotate the red cube"), "rotate");
    assert_eq!(refused_at("arrange the cubes in a triangle"), "triangle");
    assert_eq!(refused_at("put the cubes in a square pattern"), "square");
    assert_eq!(refused_at("put the cylinders on top of each other"), "each other");
}

#[test]
fn lexicon_phrases_and_object_nouns_are_not_refused() {
    let lexicon = shipped();
    for text in [
        "put the red cube further away from me than the blue bowl",
        "place the yellow cylinders around in a circle",
        "put the red pyramid in the bowl",
        "put the cube in the star",
        "next, put the red cube left of the bowl",
    ] {
        assert!(parse(text, &lexicon).is_ok(), "{text}: {:?}", parse(text, &lexicon));
    }
}

/// The words left out of an instruction that parses, as `reason: text`.
#[track_caller]
fn ignored(text: &str) -> Vec<String> {
    let program = parse(text, &shipped()).unwrap_or_else(|e| panic!("{text:?}: {e}"));
    program
        .ignored
        .iter()
        .map(|g| {
            assert_eq!(&text[g.span.start..g.span.end], g.text, "{text:?}");
            format!("{}: {}", g.reason, g.text)
        })
        .collect()
}

#[test]
fn words_that_change_nothing_are_left_out_and_reported() {
    assert_eq!(ignored("put the red cube left of the blue bowl"), Vec::<String>::new());
    assert_eq!(
        ignored("slightly move the red cube left of the bowl"),
        ["adverb: slightly"]
    );
    assert_eq!(
        ignored("put the red cube a little behind the bowl"),
        ["adverb: a little"]
    );
    assert_eq!(ignored("put the the red cube left of the bowl"), ["doubled: the"]);
    assert_eq!(
        ignored("put the red cube in the bowl when you are finished"),
        ["clause: when you are finished"]
    );
    assert_eq!(
        ignored("if you could, put the red cube in the bowl"),
        ["clause: if you could"]
    );
    assert_eq!(
        ignored("would it be possible to put the red cube in the bowl?"),
        ["opening: would it be possible to"]
    );
    assert_eq!(ignored("hi there! put the red cube in the bowl"), ["aside: hi there"]);
    assert_eq!(
        ignored("put the red cube left of the bowl, whatever works"),
        ["aside: whatever works"]
    );
}

#[test]
fn words_that_could_name_something_are_kept() {
    let lexicon = shipped();
    // "a little" before a noun is a size word, not an adverb.
    let program = parse("put a little cube in the bowl", &lexicon).unwrap();
    assert!(program.ignored.is_empty());
    // An opening with an object in it is not left out: it is the pronoun's object.
    assert_eq!(
        compact("the red cube, put it in the bowl"),
        "inside(the red cube, the bowl)"
    );
    // A clause with a relation in it is not a clause of time to skip.
    assert!(parse("move the red cube until it is in the bowl", &lexicon).is_err());
}

/// A program as `concept(subject text [colour/noun/one|all], reference text)`.
fn compact(text: &str) -> String {
    let program = parse(text, &shipped()).unwrap_or_else(|e| panic!("{text:?}: {e}"));
    let np = |p: &crate::program::NounPhrase| {
        if p.parts.is_empty() {
            p.text.clone()
        } else {
            let parts: Vec<String> = p
                .parts
                .iter()
                .map(|q| {
                    format!(
                        "{}/{}/{:?}",
                        q.color.as_deref().unwrap_or("-"),
                        q.category.as_deref().unwrap_or("-"),
                        q.quantifier
                    )
                })
                .collect();
            parts.join(" + ")
        }
    };
    program
        .predicates
        .iter()
        .map(|p| match p {
            crate::program::Predicate::Relation {
                concept,
                subject,
                reference,
                ..
            } => format!("{concept}({}, {})", np(subject), np(reference)),
            crate::program::Predicate::Shape { concept, members, .. } => format!("{concept}({})", np(members)),
        })
        .collect::<Vec<_>>()
        .join(" ; ")
}

#[test]
fn a_pronoun_stands_for_the_object_of_the_clause_before() {
    assert_eq!(
        compact("pick up the red cube and put it in the green bowl"),
        "inside(the red cube, the green bowl)"
    );
    assert_eq!(
        compact("take both rings, then place them left of the bowl"),
        "left(both rings, the bowl)"
    );
    // With no clause before that only names an object, "it" is no object.
    assert!(parse("put it in the bowl", &shipped()).is_err());
}

#[test]
fn coordinated_colours_share_the_noun_after_them() {
    assert_eq!(
        compact("put the red and the blue cube in the bowl"),
        "inside(red/cube/One + blue/cube/One, the bowl)"
    );
    assert_eq!(
        compact("put the red, green and blue cubes in a row"),
        "line(red/cubes/All + green/cubes/All + blue/cubes/All)"
    );
    // A part with its own noun keeps it.
    assert_eq!(
        compact("put the red cube and the blue bowl in a row"),
        "line(red/cube/One + blue/bowl/One)"
    );
}

#[test]
fn superlatives_in_most_are_the_relation_to_the_others() {
    let program = parse("put the red cube in the leftmost bowl", &shipped()).unwrap();
    let crate::program::Predicate::Relation { reference, .. } = &program.predicates[0] else {
        panic!("{program:?}")
    };
    assert_eq!(reference.category.as_deref(), Some("bowl"));
    assert_eq!(reference.color, None);
    assert_eq!(reference.relations.len(), 1);
    assert_eq!(reference.relations[0].concept, "left");
    assert!(reference.relations[0].reference.is_none(), "left of the other bowls");
    // A word in "-most" whose stem is no relation stays a modifier.
    let program = parse("put the utmost cube in the bowl", &shipped()).unwrap();
    let crate::program::Predicate::Relation { subject, .. } = &program.predicates[0] else {
        panic!("{program:?}")
    };
    assert_eq!(subject.color.as_deref(), Some("utmost"));
}

#[test]
fn but_and_as_well_as_join_predicates_and_subjects() {
    assert_eq!(
        compact("put the red cube left of the blue bowl but behind the green bowl"),
        "left(the red cube, the blue bowl) ; behind(the red cube, the green bowl)"
    );
    assert_eq!(
        compact("put the red cube as well as the green ring in the bowl"),
        "inside(red/cube/One + green/ring/One, the bowl)"
    );
}
