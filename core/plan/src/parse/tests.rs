//! Parser tests: snapshot tables of instructions (`UPDATE_EXPECT=1 cargo test -p srem-plan parse::`
//! updates them), the benchmarks' templates, and a lexicon extended by taught concepts.
//!
//! Snapshot format, one line per predicate:
//! `concept 'relation words': "subject" colour/noun/one|all -> "reference" colour/noun/one|all`, or
//! `error START..END "text at the span": message`.

use expect_test::{Expect, expect};

use super::parse;
use crate::concept::ConceptCard;
use crate::error::Error;
use crate::lexicon::{ConceptKind, Lexicon, LexiconEntry};
use crate::program::{NounPhrase, Predicate, Program, Quantifier, Span};

mod benchmark;
mod robust;

const CARDS: &[&str] = &[
    include_str!("../../../../scenes/concepts/behind.card.json"),
    include_str!("../../../../scenes/concepts/circle.card.json"),
    include_str!("../../../../scenes/concepts/front.card.json"),
    include_str!("../../../../scenes/concepts/inside.card.json"),
    include_str!("../../../../scenes/concepts/left.card.json"),
    include_str!("../../../../scenes/concepts/line.card.json"),
    include_str!("../../../../scenes/concepts/right.card.json"),
];

fn shipped() -> Lexicon {
    let entries = CARDS
        .iter()
        .map(|card| ConceptCard::from_json(card).unwrap().lexicon_entry());
    Lexicon::new(entries).unwrap()
}

fn entry(concept: &str, kind: ConceptKind, words: &[&str]) -> LexiconEntry {
    LexiconEntry {
        concept: concept.into(),
        kind,
        words: words.iter().map(|w| w.to_string()).collect(),
    }
}

/// The shipped lexicon plus concepts taught later, as `srem train` would add them.
fn taught() -> Lexicon {
    let mut lexicon = shipped();
    lexicon
        .add(entry("near", ConceptKind::Relation, &["near", "close to"]))
        .unwrap();
    lexicon
        .add(entry("far", ConceptKind::Relation, &["far from", "away from"]))
        .unwrap();
    lexicon
        .add(entry(
            "diagonal",
            ConceptKind::Relation,
            &["diagonally behind and left of"],
        ))
        .unwrap();
    lexicon
        .add(entry("triangle", ConceptKind::Shape, &["triangle"]))
        .unwrap();
    lexicon
        .add(entry("arc", ConceptKind::Shape, &["arc", "half circle"]))
        .unwrap();
    lexicon
}

fn slice(text: &str, span: Span) -> &str {
    &text[span.start..span.end]
}

fn render_phrase(text: &str, phrase: &NounPhrase) -> String {
    assert_eq!(slice(text, phrase.span), phrase.text, "a phrase's span is its text");
    assert_eq!(phrase.plural, phrase.quantifier == Quantifier::All);
    let quantifier = match phrase.quantifier {
        Quantifier::One => "one",
        Quantifier::All => "all",
    };
    format!(
        "{:?} {}/{}/{quantifier}",
        phrase.text,
        phrase.color.as_deref().unwrap_or("-"),
        phrase.category.as_deref().unwrap_or("-")
    )
}

fn render_predicate(text: &str, predicate: &Predicate) -> String {
    match predicate {
        Predicate::Relation {
            concept,
            span,
            subject,
            reference,
        } => format!(
            "{concept} '{}': {} -> {}",
            slice(text, *span),
            render_phrase(text, subject),
            render_phrase(text, reference)
        ),
        Predicate::Shape { concept, span, members } => {
            format!("{concept} '{}': {}", slice(text, *span), render_phrase(text, members))
        }
    }
}

fn render(text: &str, lexicon: &Lexicon) -> String {
    match parse(text, lexicon) {
        Ok(program) => program
            .predicates
            .iter()
            .map(|p| render_predicate(text, p))
            .collect::<Vec<_>>()
            .join("\n"),
        Err(Error::Parse { span, message, .. }) => {
            format!("error {}..{} {:?}: {message}", span.start, span.end, slice(text, span))
        }
        Err(other) => format!("unexpected error kind: {other}"),
    }
}

/// Renders every instruction of the table, each followed by its predicates, indented.
#[track_caller]
fn check_table(lexicon: &Lexicon, table: &[&str], expect: Expect) {
    let out: Vec<String> = table
        .iter()
        .map(|text| {
            let lines = render(text, lexicon)
                .lines()
                .map(|l| format!("  {l}"))
                .collect::<Vec<_>>()
                .join("\n");
            format!("{text}\n{lines}")
        })
        .collect();
    expect.assert_eq(&(out.join("\n") + "\n"));
}

#[test]
fn single_relations() {
    check_table(
        &shipped(),
        &[
            "put the red cube to the left of the blue ring",
            "place the red cube left of the blue ring",
            "Move the red cube on the left side of the blue ring.",
            "set the red cube on the left-hand side of the blue ring",
            "arrange the red cube on the left hand side of the blue ring",
            "rearrange the red cube to the right of the blue ring",
            "make the red cube right of the blue ring",
            "position the red cube on the right side of the blue ring",
            "put the red cube to the above of the blue ring",
            "put the red cube to the below of the blue ring",
            "put the red cube behind the green bowl",
            "push the red cube further than the green bowl",
            "put the red cube at the top of the green bowl",
            "put the red cube in front of the green bowl",
            "put the red cube to the front of the green bowl",
            "put the red cube closer to the robot than the green bowl",
            "put the red cube inside the green bowl",
            "put the red cube on top of the green bowl",
            "put the red cube on the green bowl",
            "please put the cube into the bowl",
            "the red cube left of the blue ring",
            "the red cube is left of the blue ring",
            "put the red cube so that it is to the left of the blue ring",
            "move the cubes so they are behind the bowl",
            "arrange the cubes so that they form a circle",
            "PUT THE RED CUBE TO THE LEFT OF THE BLUE RING.",
        ],
        expect![[r#"
            put the red cube to the left of the blue ring
              left 'to the left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
            place the red cube left of the blue ring
              left 'left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
            Move the red cube on the left side of the blue ring.
              left 'on the left side of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
            set the red cube on the left-hand side of the blue ring
              left 'on the left-hand side of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
            arrange the red cube on the left hand side of the blue ring
              left 'on the left hand side of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
            rearrange the red cube to the right of the blue ring
              right 'to the right of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
            make the red cube right of the blue ring
              right 'right of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
            position the red cube on the right side of the blue ring
              right 'on the right side of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
            put the red cube to the above of the blue ring
              behind 'to the above of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
            put the red cube to the below of the blue ring
              front 'to the below of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
            put the red cube behind the green bowl
              behind 'behind': "the red cube" red/cube/one -> "the green bowl" green/bowl/one
            push the red cube further than the green bowl
              behind 'further than': "the red cube" red/cube/one -> "the green bowl" green/bowl/one
            put the red cube at the top of the green bowl
              behind 'at the top of': "the red cube" red/cube/one -> "the green bowl" green/bowl/one
            put the red cube in front of the green bowl
              front 'in front of': "the red cube" red/cube/one -> "the green bowl" green/bowl/one
            put the red cube to the front of the green bowl
              front 'to the front of': "the red cube" red/cube/one -> "the green bowl" green/bowl/one
            put the red cube closer to the robot than the green bowl
              behind 'closer to the robot than': "the red cube" red/cube/one -> "the green bowl" green/bowl/one
            put the red cube inside the green bowl
              inside 'inside': "the red cube" red/cube/one -> "the green bowl" green/bowl/one
            put the red cube on top of the green bowl
              inside 'on top of': "the red cube" red/cube/one -> "the green bowl" green/bowl/one
            put the red cube on the green bowl
              inside 'on': "the red cube" red/cube/one -> "the green bowl" green/bowl/one
            please put the cube into the bowl
              inside 'into': "the cube" -/cube/one -> "the bowl" -/bowl/one
            the red cube left of the blue ring
              left 'left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
            the red cube is left of the blue ring
              left 'is left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
            put the red cube so that it is to the left of the blue ring
              left 'so that it is to the left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
            move the cubes so they are behind the bowl
              behind 'so they are behind': "the cubes" -/cubes/all -> "the bowl" -/bowl/one
            arrange the cubes so that they form a circle
              circle 'so that they form a circle': "the cubes" -/cubes/all
            PUT THE RED CUBE TO THE LEFT OF THE BLUE RING.
              left 'TO THE LEFT OF': "THE RED CUBE" red/cube/one -> "THE BLUE RING" blue/ring/one
        "#]],
    );
}

#[test]
fn several_relations_and_clauses() {
    check_table(
        &shipped(),
        &[
            "put the red cube left of the blue ring, behind the green bowl and right of the gray cylinder",
            "put the red cube to the left of the blue ring and put the red cube above the green bowl",
            "put the red cube left of the blue ring and the green bowl behind the red cube, then put the yellow ring in front of the green bowl",
            "put the red cube left of the blue ring; move the green bowl behind the red cube",
            "put the red cube left of the blue ring and then move the green bowl behind the red cube.",
            "put the red cube left of the blue ring. Then put the green bowl below the red cube",
            "put the red cube left of the blue ring and behind the green bowl",
            "put the red cube left of the blue ring behind the green bowl",
            "put the red cube, left of the blue ring",
            "put the red cube left of the blue bowl and behind the green ring",
            "put the red cube behind and left of the blue ring",
            "put the red cube behind, left of and in front of the blue ring and right of the green bowl",
        ],
        expect![[r#"
            put the red cube left of the blue ring, behind the green bowl and right of the gray cylinder
              left 'left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
              behind 'behind': "the red cube" red/cube/one -> "the green bowl" green/bowl/one
              right 'right of': "the red cube" red/cube/one -> "the gray cylinder" gray/cylinder/one
            put the red cube to the left of the blue ring and put the red cube above the green bowl
              left 'to the left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
              behind 'above': "the red cube" red/cube/one -> "the green bowl" green/bowl/one
            put the red cube left of the blue ring and the green bowl behind the red cube, then put the yellow ring in front of the green bowl
              left 'left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
              behind 'behind': "the green bowl" green/bowl/one -> "the red cube" red/cube/one
              front 'in front of': "the yellow ring" yellow/ring/one -> "the green bowl" green/bowl/one
            put the red cube left of the blue ring; move the green bowl behind the red cube
              left 'left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
              behind 'behind': "the green bowl" green/bowl/one -> "the red cube" red/cube/one
            put the red cube left of the blue ring and then move the green bowl behind the red cube.
              left 'left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
              behind 'behind': "the green bowl" green/bowl/one -> "the red cube" red/cube/one
            put the red cube left of the blue ring. Then put the green bowl below the red cube
              left 'left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
              front 'below': "the green bowl" green/bowl/one -> "the red cube" red/cube/one
            put the red cube left of the blue ring and behind the green bowl
              left 'left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
              behind 'behind': "the red cube" red/cube/one -> "the green bowl" green/bowl/one
            put the red cube left of the blue ring behind the green bowl
              left 'left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
              behind 'behind': "the red cube" red/cube/one -> "the green bowl" green/bowl/one
            put the red cube, left of the blue ring
              left 'left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
            put the red cube left of the blue bowl and behind the green ring
              left 'left of': "the red cube" red/cube/one -> "the blue bowl" blue/bowl/one
              behind 'behind': "the red cube" red/cube/one -> "the green ring" green/ring/one
            put the red cube behind and left of the blue ring
              behind 'behind': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
              left 'left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
            put the red cube behind, left of and in front of the blue ring and right of the green bowl
              behind 'behind': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
              left 'left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
              front 'in front of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
              right 'right of': "the red cube" red/cube/one -> "the green bowl" green/bowl/one
        "#]],
    );
}

#[test]
fn shapes() {
    check_table(
        &shipped(),
        &[
            "rearrange the red cubes into a circle",
            "arrange all yellow cylinders in a line",
            "make a circle out of the blue rings",
            "put the green blocks in a line",
            "form a line with the cubes",
            "form a row using all the red rings",
            "make a straight line from every cube",
            "arrange the cubes in the shape of a circle",
            "arrange the bowls to form a circle",
            "arrange the bowls in a circular shape",
            "arrange the bowls in a circle formation",
            "put the cubes in a row behind the blue bowl",
            "rearrange all cubes into a circle",
            "use the blue rings to make a circle",
        ],
        expect![[r#"
            rearrange the red cubes into a circle
              circle 'into a circle': "the red cubes" red/cubes/all
            arrange all yellow cylinders in a line
              line 'in a line': "all yellow cylinders" yellow/cylinders/all
            make a circle out of the blue rings
              circle 'a circle': "the blue rings" blue/rings/all
            put the green blocks in a line
              line 'in a line': "the green blocks" green/blocks/all
            form a line with the cubes
              line 'a line': "the cubes" -/cubes/all
            form a row using all the red rings
              line 'a row': "all the red rings" red/rings/all
            make a straight line from every cube
              line 'a straight line': "every cube" -/cube/all
            arrange the cubes in the shape of a circle
              circle 'in the shape of a circle': "the cubes" -/cubes/all
            arrange the bowls to form a circle
              circle 'to form a circle': "the bowls" -/bowls/all
            arrange the bowls in a circular shape
              circle 'in a circular shape': "the bowls" -/bowls/all
            arrange the bowls in a circle formation
              circle 'in a circle formation': "the bowls" -/bowls/all
            put the cubes in a row behind the blue bowl
              line 'in a row': "the cubes" -/cubes/all
              behind 'behind': "the cubes" -/cubes/all -> "the blue bowl" blue/bowl/one
            rearrange all cubes into a circle
              circle 'into a circle': "all cubes" -/cubes/all
            use the blue rings to make a circle
              circle 'to make a circle': "the blue rings" blue/rings/all
        "#]],
    );
}

#[test]
fn inside_and_noun_phrases() {
    check_table(
        &shipped(),
        &[
            "put the red blocks in a green bowl",
            "put the cube in the bowl",
            "pack the light blue box into the dark-green bowl",
            "put the orange star left of the teal pyramid",
            "put every cube left of the bowl",
            "put each cube left of all the bowls",
            "put both cubes left of the bowl",
            "put all of the objects behind any bowl",
            "arrange all things in a circle",
            "put o1 left of o2",
            "put the boxes behind the glass",
            "put the café cube left of the bowl",
            "arrange the three red cubes in a line",
            "put two cubes in the bowl",
        ],
        expect![[r#"
            put the red blocks in a green bowl
              inside 'in': "the red blocks" red/blocks/all -> "a green bowl" green/bowl/one
            put the cube in the bowl
              inside 'in': "the cube" -/cube/one -> "the bowl" -/bowl/one
            pack the light blue box into the dark-green bowl
              inside 'into': "the light blue box" light blue/box/one -> "the dark-green bowl" dark-green/bowl/one
            put the orange star left of the teal pyramid
              left 'left of': "the orange star" orange/star/one -> "the teal pyramid" teal/pyramid/one
            put every cube left of the bowl
              left 'left of': "every cube" -/cube/all -> "the bowl" -/bowl/one
            put each cube left of all the bowls
              left 'left of': "each cube" -/cube/all -> "all the bowls" -/bowls/all
            put both cubes left of the bowl
              left 'left of': "both cubes" -/cubes/all -> "the bowl" -/bowl/one
            put all of the objects behind any bowl
              behind 'behind': "all of the objects" -/objects/all -> "any bowl" -/bowl/one
            arrange all things in a circle
              circle 'in a circle': "all things" -/things/all
            put o1 left of o2
              left 'left of': "o1" -/o1/one -> "o2" -/o2/one
            put the boxes behind the glass
              behind 'behind': "the boxes" -/boxes/all -> "the glass" -/glass/one
            put the café cube left of the bowl
              left 'left of': "the café cube" café/cube/one -> "the bowl" -/bowl/one
            arrange the three red cubes in a line
              line 'in a line': "the three red cubes" red/cubes/all
            put two cubes in the bowl
              inside 'in': "two cubes" -/cubes/all -> "the bowl" -/bowl/one
        "#]],
    );
}

#[test]
fn malformed_instructions() {
    check_table(
        &shipped(),
        &[
            "",
            "  . ",
            "put",
            "put the red cube",
            "put the red cube and",
            "put the red cube left of",
            "put the red cube left of the",
            "put the red cube left of the blue ring and",
            "put the red cube left of the blue ring, then",
            "put the red cube near the blue ring",
            "put the red cube close to the blue ring",
            "put the red cube and the blue cube left of the ring",
            "put the red cube left of the blue ring and the green bowl",
            "put the red cube left of the blue ring of the bowl",
            "put the red cube left of and the bowl",
            "make a circle",
            "make a circle the cubes",
            "arrange the cubes in a triangle",
            "put the red cube (left of) the bowl",
            "put the red cube left of the bowl # now",
            "put the cube in the front of the bowl",
            "put the cube in the bowl that is left of the ring",
        ],
        expect![[r##"

              error 0..0 "": empty instruction
              . 
              error 0..4 "  . ": empty instruction
            put
              error 0..3 "put": expected a noun phrase after "put", found the end of the instruction
            put the red cube
              error 4..16 "the red cube": expected a relation (such as 'behind', 'front' or 'in') or a shape (such as 'in a circle' or 'in a line') after "the red cube"
            put the red cube and
              error 17..20 "and": expected a noun phrase after "and", found the end of the instruction
            put the red cube left of
              error 17..24 "left of": expected a noun phrase after 'left of', found the end of the instruction
            put the red cube left of the
              error 25..28 "the": expected a noun after "the", found the end of the instruction
            put the red cube left of the blue ring and
              error 39..42 "and": expected another instruction after "and"
            put the red cube left of the blue ring, then
              error 38..44 ", then": expected another instruction after ", then"
            put the red cube near the blue ring
              error 17..21 "near": 'near' is not something the concept library can plan: it knows the relations (such as 'behind', 'front' or 'in') and the shapes (such as 'in a circle' or 'in a line')
            put the red cube close to the blue ring
              error 17..25 "close to": 'close to' is not something the concept library can plan: it knows the relations (such as 'behind', 'front' or 'in') and the shapes (such as 'in a circle' or 'in a line')
            put the red cube and the blue cube left of the ring
              left 'left of': "the red cube and the blue cube" -/-/all -> "the ring" -/ring/one
            put the red cube left of the blue ring and the green bowl
              error 43..57 "the green bowl": expected a relation (such as 'behind', 'front' or 'in') or a shape (such as 'in a circle' or 'in a line') after "the green bowl"
            put the red cube left of the blue ring of the bowl
              error 39..41 "of": expected 'and', ',', 'then', a relation (such as 'behind', 'front' or 'in'), a shape (such as 'in a circle' or 'in a line') or the end of the instruction after "the blue ring", found "of"
            put the red cube left of and the bowl
              error 25..28 "and": expected a noun phrase after 'left of', found "and"
            make a circle
              error 5..13 "a circle": expected 'out of', 'with' or 'using' and the members after "a circle", found the end of the instruction
            make a circle the cubes
              error 14..17 "the": expected 'out of', 'with' or 'using' and the members after "a circle", found "the"
            arrange the cubes in a triangle
              error 23..31 "triangle": 'triangle' is not something the concept library can plan: it knows the relations (such as 'behind', 'front' or 'in') and the shapes (such as 'in a circle' or 'in a line')
            put the red cube (left of) the bowl
              error 17..18 "(": unexpected character '(': an instruction is words, commas, semicolons and periods
            put the red cube left of the bowl # now
              error 34..35 "#": unexpected character '#': an instruction is words, commas, semicolons and periods
            put the cube in the front of the bowl
              error 20..25 "front": expected a noun after "the", found "front"
            put the cube in the bowl that is left of the ring
              inside 'in': "the cube" -/cube/one -> "the bowl that is left of the ring" -/bowl/one
        "##]],
    );
}

#[test]
fn taught_concepts_parse_with_no_code_change() {
    check_table(
        &taught(),
        &[
            "put the red cube near the blue ring",
            "put the red cube close to the blue ring and behind the green bowl",
            "put the red cube far from the blue ring",
            "put the red cube diagonally behind and left of the blue ring",
            "put the red cube diagonally behind and left of the blue ring and right of the green bowl",
            "put the red cube behind the blue ring and left of the green bowl",
            "arrange the cubes in a triangle",
            "make a triangle out of the green rings",
            "arrange the rings in a half circle",
            "arrange the rings into an arc and near the bowl",
        ],
        expect![[r#"
            put the red cube near the blue ring
              near 'near': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
            put the red cube close to the blue ring and behind the green bowl
              near 'close to': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
              behind 'behind': "the red cube" red/cube/one -> "the green bowl" green/bowl/one
            put the red cube far from the blue ring
              far 'far from': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
            put the red cube diagonally behind and left of the blue ring
              diagonal 'diagonally behind and left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
            put the red cube diagonally behind and left of the blue ring and right of the green bowl
              diagonal 'diagonally behind and left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
              right 'right of': "the red cube" red/cube/one -> "the green bowl" green/bowl/one
            put the red cube behind the blue ring and left of the green bowl
              behind 'behind': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
              left 'left of': "the red cube" red/cube/one -> "the green bowl" green/bowl/one
            arrange the cubes in a triangle
              triangle 'in a triangle': "the cubes" -/cubes/all
            make a triangle out of the green rings
              triangle 'a triangle': "the green rings" green/rings/all
            arrange the rings in a half circle
              arc 'in a half circle': "the rings" -/rings/all
            arrange the rings into an arc and near the bowl
              arc 'into an arc': "the rings" -/rings/all
              near 'near': "the rings" -/rings/all -> "the bowl" -/bowl/one
        "#]],
    );
}

/// The one predicate of `program` (parsed from `text`), a relation: its concept, the span of its
/// words, its subject and its reference.
fn one_relation<'p>(text: &str, program: &'p Program) -> (&'p str, Span, &'p NounPhrase, &'p NounPhrase) {
    let [
        Predicate::Relation {
            concept,
            span,
            subject,
            reference,
        },
    ] = program.predicates.as_slice()
    else {
        panic!("one relation expected from {text:?}: {program:?}")
    };
    (concept, *span, subject, reference)
}

#[test]
fn spans_are_bytes_into_the_original_text() {
    let text = "Put  the CAFÉ cube , to the Left of the blue ring.";
    let program = parse(text, &shipped()).unwrap();
    let (concept, span, subject, reference) = one_relation(text, &program);
    assert_eq!(concept, "left");
    assert_eq!(slice(text, span), "to the Left of");
    assert_eq!(subject.text, "the CAFÉ cube");
    assert_eq!(subject.color.as_deref(), Some("café"));
    assert_eq!(slice(text, reference.span), "the blue ring");
}

#[test]
fn every_shipped_word_names_its_concept() {
    let lexicon = shipped();
    for entry in lexicon.entries() {
        for word in &entry.words {
            let text = match entry.kind {
                ConceptKind::Relation => format!("put the red cube {word} the blue ring"),
                ConceptKind::Shape => format!("arrange the red cubes into a {word}"),
            };
            let program = parse(&text, &lexicon).unwrap_or_else(|e| panic!("{text:?}: {e}"));
            let concepts: Vec<&str> = program.predicates.iter().map(Predicate::concept).collect();
            assert_eq!(concepts, [entry.concept.as_str()], "{text:?}");
        }
    }
}

/// Whatever the text, the parser returns a non-empty program whose spans and texts agree with the
/// input, or a parse error whose span lies inside the text on character boundaries.
fn check_total(text: &str, lexicon: &Lexicon) {
    let in_text = |span: Span| {
        span.start <= span.end
            && span.end <= text.len()
            && text.is_char_boundary(span.start)
            && text.is_char_boundary(span.end)
    };
    match parse(text, lexicon) {
        Ok(program) => {
            assert!(!program.predicates.is_empty(), "{text:?}");
            for predicate in &program.predicates {
                let (span, phrases) = match predicate {
                    Predicate::Relation {
                        span,
                        subject,
                        reference,
                        ..
                    } => (*span, vec![subject, reference]),
                    Predicate::Shape { span, members, .. } => (*span, vec![members]),
                };
                assert!(in_text(span), "{text:?}: {predicate:?}");
                for phrase in phrases {
                    assert!(in_text(phrase.span), "{text:?}: {phrase:?}");
                    assert_eq!(slice(text, phrase.span), phrase.text);
                }
            }
        }
        Err(Error::Parse { span, message, .. }) => {
            assert!(in_text(span), "{text:?}: {span:?}");
            assert!(!message.is_empty());
        }
        Err(other) => panic!("{text:?}: not a parse error: {other}"),
    }
}

const SOUP: &[&str] = &[
    "put",
    "make",
    "arrange",
    "please",
    "the",
    "a",
    "all",
    "every",
    "red",
    "light",
    "blue",
    "cube",
    "cubes",
    "bowl",
    "left",
    "right",
    "of",
    "to",
    "on",
    "side",
    "-",
    "hand",
    "in",
    "into",
    "front",
    "behind",
    "above",
    "and",
    ",",
    ".",
    ";",
    "then",
    "circle",
    "line",
    "shape",
    "out",
    "with",
    "near",
    "close",
    "diagonally",
    "far",
    "from",
    "triangle",
];

proptest::proptest! {
    #[test]
    fn any_text_parses_or_fails_with_a_span_inside_it(text in "\\PC{0,60}") {
        check_total(&text, &shipped());
    }

    #[test]
    fn any_word_soup_parses_or_fails_with_a_span_inside_it(
        words in proptest::collection::vec(proptest::sample::select(SOUP), 0..16),
        taught_words in proptest::bool::ANY,
    ) {
        let lexicon = if taught_words { taught() } else { shipped() };
        check_total(&words.join(" "), &lexicon);
    }
}

#[test]
fn unknown_words_come_with_suggestions_from_the_lexicon_and_verbs() {
    let cases: &[(&str, &str, &[&str], bool)] = &[
        (
            "put the red cube lefft of the blue bowl",
            "lefft of",
            &["left of"],
            false,
        ),
        ("put the red cube behnd the blue bowl", "behnd", &["behind"], false),
        ("plce the red cube left of the blue bowl", "plce", &["place"], false),
        ("put the red cube insdie the blue bowl", "insdie", &["inside"], false),
        // A taught word is suggested too.
        ("put the red cube neer the blue bowl", "neer", &["near"], true),
        // Nothing near: no suggestion, the error stands alone.
        ("put the red cube opposite the blue bowl", "opposite", &[], false),
    ];
    for &(text, at, want, taught_words) in cases {
        let lexicon = if taught_words { taught() } else { shipped() };
        let err = parse(text, &lexicon).unwrap_err();
        let Error::Parse {
            span,
            suggestions,
            message,
        } = &err
        else {
            panic!("{text:?}: {err}")
        };
        assert_eq!(slice(text, *span), at, "{text:?}: {message}");
        assert_eq!(
            suggestions.first().map(String::as_str),
            want.first().copied(),
            "{text:?}: {suggestions:?}"
        );
        if let Some(first) = want.first() {
            assert!(message.contains(&format!("did you mean \"{first}\"")), "{message}");
        }
    }
}

#[test]
fn edit_distance_counts_swaps_as_one() {
    assert_eq!(super::edit_distance("behind", "behind"), 0);
    assert_eq!(super::edit_distance("behnid", "behind"), 1);
    assert_eq!(super::edit_distance("lefft of", "left of"), 1);
    assert_eq!(super::edit_distance("", "in"), 2);
}
