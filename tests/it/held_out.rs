//! The held-out instructions (`tests/it/corpus/held-out/instructions.txt`): fresh phrasings in
//! styles the corpus does not use, written before the parser was tuned, each with the goal it must
//! ground to on its scene or the word its refusal must name. The test reports how many are read
//! right, refused helpfully, refused with a wrong blame or silently misread.
//!
//! A misreading is a goal that differs from the expected one in what moves or where (a relation
//! term is compared as its (concept, subject, reference) triples, a shape as its concept and
//! members), or any goal where a refusal was expected. A refusal is helpful when its span or a
//! quoted word of its message contains the word the line names.

use std::collections::BTreeSet;
use std::path::Path;

use srem_plan::{Error, Goal, Instruction, Library, Scene, Term};

/// What a line expects.
enum Expected {
    /// This goal, in the line's normal form; a refusal naming `blame` (if given) is helpful.
    Goal {
        terms: BTreeSet<String>,
        blame: Option<String>,
    },
    /// A refusal that names this word.
    Refusal(String),
}

/// How the parser did on a line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Outcome {
    Right,
    RefusedHelpfully,
    WrongBlame,
    Misread,
}

/// One line's relation and shape terms as normal-form strings: `left(o1, o3)` per subject and
/// reference, `line(o5 o7)` with members sorted.
fn expected_terms(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for term in text.split(" & ") {
        let term = term.trim();
        let (concept, args) = term
            .strip_suffix(')')
            .and_then(|t| t.split_once('('))
            .unwrap_or_else(|| panic!("bad term {term:?}"));
        match args.split_once(';') {
            Some((subjects, references)) => {
                for s in subjects.split_whitespace() {
                    for r in references.split_whitespace() {
                        out.insert(format!("{concept}({s}, {r})"));
                    }
                }
            }
            None => {
                let mut members: Vec<&str> = args.split_whitespace().collect();
                members.sort_unstable();
                out.insert(format!("{concept}({})", members.join(" ")));
            }
        }
    }
    out
}

/// A grounded goal in the same normal form, by object id.
fn goal_terms(goal: &Goal, scene: &Scene) -> BTreeSet<String> {
    let id = |i: usize| scene.objects[i].id.clone();
    let mut out = BTreeSet::new();
    for term in &goal.terms {
        match term {
            Term::Relation {
                concept,
                subjects,
                references,
            } => {
                for &s in subjects {
                    for &r in references {
                        out.insert(format!("{concept}({}, {})", id(s), id(r)));
                    }
                }
            }
            Term::Shape { concept, members } => {
                let mut ids: Vec<String> = members.iter().map(|&m| id(m)).collect();
                ids.sort_unstable();
                out.insert(format!("{concept}({})", ids.join(" ")));
            }
        }
    }
    out
}

fn quoted(text: &str) -> String {
    let text = text.trim();
    text.strip_prefix('"')
        .and_then(|t| t.strip_suffix('"'))
        .unwrap_or_else(|| panic!("expected a quoted word, found {text:?}"))
        .to_lowercase()
}

fn parse_expected(text: &str) -> Expected {
    let text = text.trim();
    if let Some(word) = text.strip_prefix("refuse ") {
        return Expected::Refusal(quoted(word));
    }
    match text.split_once(" ?? ") {
        Some((goal, blame)) => Expected::Goal {
            terms: expected_terms(goal),
            blame: Some(quoted(blame)),
        },
        None => Expected::Goal {
            terms: expected_terms(text),
            blame: None,
        },
    }
}

/// Whether the refusal names `word`: its span's text contains it, or its message quotes it.
fn names(err: &Error, text: &str, word: &str) -> bool {
    let in_span = err
        .span()
        .and_then(|s| text.get(s.start..s.end))
        .is_some_and(|s| s.to_lowercase().contains(word));
    let message = err.to_string().to_lowercase();
    in_span || message.contains(&format!("'{word}'")) || message.contains(&format!("\"{word}\""))
}

fn judge(text: &str, expected: &Expected, library: &Library, scene: &Scene) -> (Outcome, String) {
    let result = Instruction::read(text, library).and_then(|i| i.ground(scene));
    match (result, expected) {
        (Ok(goal), Expected::Goal { terms, .. }) => {
            let got = goal_terms(&goal, scene);
            if &got == terms {
                (Outcome::Right, String::new())
            } else {
                (Outcome::Misread, format!("{got:?}"))
            }
        }
        (Ok(goal), Expected::Refusal(_)) => (Outcome::Misread, format!("{:?}", goal_terms(&goal, scene))),
        (Err(err), Expected::Refusal(word)) => {
            if names(&err, text, word) {
                (Outcome::Right, String::new())
            } else {
                (Outcome::WrongBlame, err.to_string())
            }
        }
        (Err(err), Expected::Goal { blame, .. }) => {
            if blame.as_deref().is_some_and(|w| names(&err, text, w)) {
                (Outcome::RefusedHelpfully, err.to_string())
            } else {
                (Outcome::WrongBlame, err.to_string())
            }
        }
    }
}

/// Every line of the held-out file with its outcome: (line number, text, outcome, detail).
fn outcomes() -> Vec<(usize, String, Outcome, String)> {
    let library = srem::library_files::shipped_library().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let path = root.join("tests/it/corpus/held-out/instructions.txt");
    let mut scene = None;
    let mut out = Vec::new();
    for (i, line) in std::fs::read_to_string(&path).unwrap().lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if let Some(file) = line.strip_prefix("@scene ") {
            let text = std::fs::read_to_string(root.join(file.trim())).unwrap();
            scene = Some(Scene::from_json(&text).unwrap());
            continue;
        }
        let scene = scene
            .as_ref()
            .unwrap_or_else(|| panic!("line {}: no @scene yet", i + 1));
        let (text, expected) = line
            .rsplit_once(" => ")
            .unwrap_or_else(|| panic!("line {}: no ' => ' in {line:?}", i + 1));
        let (outcome, detail) = judge(text, &parse_expected(expected), &library, scene);
        out.push((i + 1, text.to_string(), outcome, detail));
    }
    out
}

#[test]
fn held_out_instructions_report_their_pass_rate() {
    let outcomes = outcomes();
    let n = outcomes.len();
    assert!(n >= 150, "the held-out set has only {n} instructions");
    let count = |o: Outcome| outcomes.iter().filter(|x| x.2 == o).count();
    let pct = |k: usize| 100.0 * k as f64 / n as f64;
    let (right, helpful, blame, misread) = (
        count(Outcome::Right),
        count(Outcome::RefusedHelpfully),
        count(Outcome::WrongBlame),
        count(Outcome::Misread),
    );
    println!(
        "held-out: {n} instructions: right {right} ({:.1} %), refused helpfully {helpful} ({:.1} %), \
         wrong blame {blame} ({:.1} %), silently misread {misread} ({:.1} %)",
        pct(right),
        pct(helpful),
        pct(blame),
        pct(misread)
    );
    for (line, text, outcome, detail) in &outcomes {
        if *outcome != Outcome::Right {
            println!("  {line}: {outcome:?}: {text}\n      {detail}");
        }
    }
    let misread: Vec<String> = outcomes
        .iter()
        .filter(|x| x.2 == Outcome::Misread)
        .map(|(line, text, _, detail)| format!("{line}: {text}: {detail}"))
        .collect();
    assert!(misread.is_empty(), "silent misreadings:\n{}", misread.join("\n"));
}

/// Parse time of a 40-word instruction (hedges, a list, a relative clause, a pronoun, a trailing
/// clause): the 95th percentile of 400 parses, printed; it must stay under 1 ms.
#[test]
fn a_forty_word_instruction_parses_in_under_a_millisecond_p95() {
    let library = srem::library_files::shipped_library().unwrap();
    let text = "could you carefully pick up the red cube that is behind the blue bowl \
                and slightly move it to the left of the green bowl, and put the yellow and the purple \
                cylinders in a row when you are finished";
    assert_eq!(text.split_whitespace().count(), 40, "{text}");
    let program = srem_plan::parse(text, library.lexicon()).unwrap();
    assert_eq!(program.predicates.len(), 2, "{program:?}");
    let mut times: Vec<f64> = (0..400)
        .map(|_| {
            let start = std::time::Instant::now();
            // Both readings, as `Instruction::read` parses them.
            std::hint::black_box(srem_plan::parse_readings(std::hint::black_box(text), library.lexicon()).unwrap());
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let p95 = times[times.len() * 95 / 100];
    println!(
        "parse of a 40-word instruction: median {:.3} ms, p95 {p95:.3} ms",
        times[times.len() / 2]
    );
    assert!(p95 < 1.0, "p95 {p95:.3} ms");
}
