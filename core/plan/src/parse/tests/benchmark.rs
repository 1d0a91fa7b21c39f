//! The benchmarks' instruction templates (single relations, compositions, comp-group, shapes and
//! CLIPort's) parse to the programs the benchmarks mean.

use super::*;

const COLORS: &[&str] = &[
    "blue", "red", "green", "yellow", "brown", "gray", "cyan", "orange", "purple", "pink", "white",
];
const OBJECTS: &[&str] = &["ring", "cube", "cylinder", "bowl"];
/// The benchmarks' relation words and the concept each means (facts §4.9).
const BENCH_RELATIONS: &[(&str, &str)] = &[
    ("left", "left"),
    ("right", "right"),
    ("above", "behind"),
    ("below", "front"),
];

fn bench_relation(subject: (&str, &str), relation: &str, reference: (&str, &str)) -> String {
    format!(
        "put the {} {} to the {relation} of the {} {}",
        subject.0, subject.1, reference.0, reference.1
    )
}

fn assert_phrase(phrase: &NounPhrase, color: &str, noun: &str, quantifier: Quantifier) {
    assert_eq!(
        phrase.color.as_deref(),
        Some(color).filter(|c| !c.is_empty()),
        "{phrase:?}"
    );
    assert_eq!(phrase.category.as_deref(), Some(noun), "{phrase:?}");
    assert_eq!(phrase.quantifier, quantifier, "{phrase:?}");
}

#[test]
fn benchmark_single_relation_and_composition_templates() {
    let lexicon = shipped();
    let mut n_checked = 0;
    for (i, &c1) in COLORS.iter().enumerate() {
        let c2 = COLORS[(i + 3) % COLORS.len()];
        let c3 = COLORS[(i + 5) % COLORS.len()];
        for &o1 in OBJECTS {
            for &o2 in OBJECTS {
                for (k, &(word, concept)) in BENCH_RELATIONS.iter().enumerate() {
                    let (word2, concept2) = BENCH_RELATIONS[(k + 1) % BENCH_RELATIONS.len()];
                    // Comp-one-step repeats the single-relation sentence with the same subject, joined by " and ".
                    let text = format!(
                        "{} and {}",
                        bench_relation((c1, o1), word, (c2, o2)),
                        bench_relation((c1, o1), word2, (c3, o1))
                    );
                    let program = parse(&text, &lexicon).unwrap_or_else(|e| panic!("{text:?}: {e}"));
                    let [
                        Predicate::Relation {
                            concept: got1,
                            subject: s1,
                            reference: r1,
                            ..
                        },
                        Predicate::Relation {
                            concept: got2,
                            subject: s2,
                            reference: r2,
                            ..
                        },
                    ] = program.predicates.as_slice()
                    else {
                        panic!("two relations expected from {text:?}: {program:?}")
                    };
                    assert_eq!((got1.as_str(), got2.as_str()), (concept, concept2), "{text:?}");
                    assert_phrase(s1, c1, o1, Quantifier::One);
                    assert_phrase(r1, c2, o2, Quantifier::One);
                    assert_phrase(s2, c1, o1, Quantifier::One);
                    assert_phrase(r2, c3, o1, Quantifier::One);
                    n_checked += 1;
                }
            }
        }
    }
    assert_eq!(
        n_checked,
        COLORS.len() * OBJECTS.len() * OBJECTS.len() * BENCH_RELATIONS.len()
    );
}

#[test]
fn benchmark_comp_group_template() {
    // Each object the subject of one relation, clauses joined by " and ".
    let text = [
        bench_relation(("red", "cube"), "left", ("blue", "ring")),
        bench_relation(("blue", "ring"), "above", ("green", "bowl")),
        bench_relation(("green", "bowl"), "below", ("yellow", "cylinder")),
        bench_relation(("yellow", "cylinder"), "right", ("red", "cube")),
    ]
    .join(" and ");
    let program = parse(&text, &shipped()).unwrap();
    let got: Vec<String> = program.predicates.iter().map(|p| render_predicate(&text, p)).collect();
    expect![[r#"
        left 'to the left of': "the red cube" red/cube/one -> "the blue ring" blue/ring/one
        behind 'to the above of': "the blue ring" blue/ring/one -> "the green bowl" green/bowl/one
        front 'to the below of': "the green bowl" green/bowl/one -> "the yellow cylinder" yellow/cylinder/one
        right 'to the right of': "the yellow cylinder" yellow/cylinder/one -> "the red cube" red/cube/one
    "#]]
    .assert_eq(&(got.join("\n") + "\n"));
}

#[test]
fn benchmark_shape_and_cliport_templates() {
    let lexicon = shipped();
    for color in COLORS.iter().copied().chain(["all"]) {
        for object in OBJECTS {
            for shape in ["circle", "line"] {
                let text = format!("rearrange {color} {object}s into a {shape}");
                let program = parse(&text, &lexicon).unwrap_or_else(|e| panic!("{text:?}: {e}"));
                let [Predicate::Shape { concept, members, .. }] = program.predicates.as_slice() else {
                    panic!("one shape expected from {text:?}: {program:?}")
                };
                assert_eq!(concept, shape);
                let color = if color == "all" { "" } else { color };
                assert_phrase(members, color, &format!("{object}s"), Quantifier::All);
            }
        }
    }
    for color in COLORS {
        for bowl_color in COLORS {
            let text = format!("put the {color} blocks in a {bowl_color} bowl");
            let program = parse(&text, &lexicon).unwrap_or_else(|e| panic!("{text:?}: {e}"));
            let (concept, _, subject, reference) = one_relation(&text, &program);
            assert_eq!(concept, "inside");
            assert_phrase(subject, color, "blocks", Quantifier::All);
            assert_phrase(reference, bowl_color, "bowl", Quantifier::One);
        }
    }
}
