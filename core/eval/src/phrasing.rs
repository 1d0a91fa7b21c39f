//! Natural phrasing of the benchmark instructions: the generator's canonical wording rewritten, with
//! a seeded RNG, in the styles people type (politeness, stated results, other verbs and frames,
//! the viewer's distance words, clauses joined by commas, "then", semicolons or sentences).
//!
//! The rewrite reads the canonical templates this module's generators write ("put the X to the
//! left of the Y", "rearrange red cubes into a circle", "put the red blocks in a green bowl") and
//! says the same thing another way; a clause it does not know is kept as it is. The same canonical
//! instruction and seed give the same text.

use rand::{Rng as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;

/// How benchmark instructions are worded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phrasing {
    /// The generators' templates ("put the red cube to the left of the blue ring").
    Canonical,
    /// The same requests reworded by [`natural_instruction`].
    Natural,
}

impl Phrasing {
    /// "canonical" or "natural".
    pub fn from_name(name: &str) -> Option<Phrasing> {
        match name.trim() {
            "canonical" => Some(Phrasing::Canonical),
            "natural" => Some(Phrasing::Natural),
            _ => None,
        }
    }
}

/// Ways to say each benchmark relation word, in the viewer's frame (docs/formats.md).
fn relation_words(word: &str) -> &'static [&'static str] {
    match word {
        "left" => &[
            "left of",
            "to the left of",
            "on the left of",
            "on the left side of",
            "to the left-hand side of",
            "on the left hand side of",
        ],
        "right" => &[
            "right of",
            "to the right of",
            "on the right of",
            "on the right side of",
            "to the right-hand side of",
            "on the right hand side of",
        ],
        "above" => &[
            "behind",
            "above",
            "further from me than",
            "farther from me than",
            "closer to the robot than",
            "at the back of",
            "in back of",
            "beyond",
        ],
        "below" => &[
            "in front of",
            "below",
            "closer to me than",
            "nearer to me than",
            "further from the robot than",
            "at the bottom of",
            "to the front of",
        ],
        _ => &[],
    }
}

/// A relation clause: `{s}` the subject, `{w}` the relation words, `{r}` the reference.
const RELATION_TEMPLATES: &[&str] = &[
    "put the {s} {w} the {r}",
    "place the {s} {w} the {r}",
    "move the {s} {w} the {r}",
    "could you move the {s} {w} the {r}",
    "can you put the {s} {w} the {r}",
    "please set the {s} {w} the {r}",
    "move the {s} so that it is {w} the {r}",
    "the {s} should be {w} the {r}",
    "I'd like the {s} to be {w} the {r}",
    "make sure the {s} is {w} the {r}",
    "I want the {s} {w} the {r}",
    "bring the {s} {w} the {r}",
    "the {s} goes {w} the {r}",
    "slide the {s} so it's {w} the {r}",
];
/// A second relation on the same subject, after the first: `{w}` and `{r}`.
const MORE_RELATION_TEMPLATES: &[&str] = &["and {w} the {r}", ", {w} the {r}", "and also {w} the {r}"];
/// A shape clause: `{m}` the members ("the red cubes", "all cubes"), `{k}` the shape word.
const SHAPE_TEMPLATES: &[&str] = &[
    "arrange {m} in a {k}",
    "put {m} in a {k}",
    "form a {k} with {m}",
    "make a {k} out of {m}",
    "I want {m} arranged as a {k}",
    "{m} should form a {k}",
    "could you place {m} in a {k}",
    "arrange {m} so that they form a {k}",
    "gather {m} into a {k}",
    "please arrange {m} in the shape of a {k}",
];
/// A "put the items in a container" clause: `{i}` items (plural), `{c}` the container.
const CONTAINER_TEMPLATES: &[&str] = &[
    "place all the {i} into a {c}",
    "the {i} should go in a {c}",
    "could you drop the {i} inside a {c}",
    "I want all of the {i} in a {c}",
    "move every one of the {i} into a {c}",
    "put each of the {i} in a {c}",
];
const JOINERS: &[&str] = &[" and ", ", then ", ", and then ", "; ", ". ", ". Then ", ", "];
const ENDINGS: &[&str] = &["", "", ".", "!", " please", ", please.", ". Thanks!"];

/// One clause of a canonical instruction, read back from its template.
enum Clause<'a> {
    Relation {
        subject: &'a str,
        word: &'a str,
        reference: &'a str,
    },
    Shape {
        members: &'a str,
        shape: &'a str,
    },
    Container {
        items: &'a str,
        container: &'a str,
    },
    Other(&'a str),
}

fn read_clause(clause: &str) -> Clause<'_> {
    if let Some(rest) = clause.strip_prefix("put the ")
        && let Some((subject, rest)) = rest.split_once(" to the ")
        && let Some((word, reference)) = rest.split_once(" of the ")
        && !relation_words(word).is_empty()
    {
        return Clause::Relation {
            subject,
            word,
            reference,
        };
    }
    if let Some(rest) = clause.strip_prefix("rearrange ")
        && let Some((members, shape)) = rest.split_once(" into a ")
    {
        return Clause::Shape { members, shape };
    }
    if let Some(rest) = clause.strip_prefix("put the ")
        && let Some((items, container)) = rest.split_once(" in a ")
    {
        return Clause::Container { items, container };
    }
    Clause::Other(clause)
}

fn pick<'a>(options: &[&'a str], rng: &mut ChaCha8Rng) -> &'a str {
    options[rng.random_range(0..options.len())]
}

fn shape_words(shape: &str) -> &[&str] {
    match shape {
        "circle" => &["circle", "circle", "circular shape", "round shape"],
        "line" => &["line", "row", "straight line"],
        _ => &[],
    }
}

/// The canonical instruction `canonical` reworded in natural styles, seeded by `seed`.
pub fn natural_instruction(canonical: &str, seed: u64) -> String {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6e61_7475_7261_6c00);
    let clauses: Vec<Clause> = canonical.split(" and ").map(read_clause).collect();
    let mut out = String::new();
    let mut previous_subject: Option<&str> = None;
    for (k, clause) in clauses.iter().enumerate() {
        let text = match clause {
            Clause::Relation {
                subject,
                word,
                reference,
            } => {
                let words = pick(relation_words(word), &mut rng);
                if previous_subject == Some(*subject) && rng.random_bool(0.6) {
                    // Another relation on the same subject continues its clause.
                    let more = pick(MORE_RELATION_TEMPLATES, &mut rng);
                    let more = more.replace("{w}", words).replace("{r}", reference);
                    out.push_str(if more.starts_with(',') { "" } else { " " });
                    out.push_str(&more);
                    continue;
                }
                previous_subject = Some(*subject);
                pick(RELATION_TEMPLATES, &mut rng)
                    .replace("{s}", subject)
                    .replace("{w}", words)
                    .replace("{r}", reference)
            }
            Clause::Shape { members, shape } => {
                previous_subject = None;
                let members = match members.strip_prefix("all ") {
                    Some(noun) => format!(
                        "{} {noun}",
                        pick(&["all", "all the", "all of the", "every one of the"], &mut rng)
                    ),
                    None => format!("the {members}"),
                };
                let shape_word = match shape_words(shape) {
                    [] => shape.to_string(),
                    words => pick(words, &mut rng).to_string(),
                };
                if *shape == "line" && rng.random_bool(0.2) {
                    format!("line up {members}")
                } else {
                    pick(SHAPE_TEMPLATES, &mut rng)
                        .replace("{m}", &members)
                        .replace("{k}", &shape_word)
                }
            }
            Clause::Container { items, container } => {
                previous_subject = None;
                pick(CONTAINER_TEMPLATES, &mut rng)
                    .replace("{i}", items)
                    .replace("{c}", container)
            }
            Clause::Other(text) => {
                previous_subject = None;
                text.to_string()
            }
        };
        if k > 0 {
            let joiner = pick(JOINERS, &mut rng);
            out.push_str(joiner);
            if joiner.starts_with('.') {
                out.push_str(&capitalize(&text));
                continue;
            }
        }
        if k == 0 && rng.random_bool(0.3) {
            out.push_str(&capitalize(&text));
        } else {
            out.push_str(&text);
        }
    }
    out.push_str(pick(ENDINGS, &mut rng));
    out
}

fn capitalize(text: &str) -> String {
    let mut chars = text.chars();
    match chars.next() {
        Some(first) => first.to_uppercase().chain(chars).collect(),
        None => String::new(),
    }
}
