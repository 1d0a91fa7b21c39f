//! The instruction language's program: what an instruction asks for, before it meets a scene.

use serde::{Deserialize, Serialize};

/// A byte range `[start, end)` in the instruction text; serialised as `[start, end]`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(into = "[usize; 2]", from = "[usize; 2]")]
pub struct Span {
    /// First byte.
    pub start: usize,
    /// One past the last byte.
    pub end: usize,
}

impl Span {
    /// The span `[start, end)`.
    pub fn new(start: usize, end: usize) -> Self {
        Span { start, end }
    }

    /// The smallest span covering both.
    pub fn cover(self, other: Span) -> Span {
        Span {
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }
}

impl From<Span> for [usize; 2] {
    fn from(s: Span) -> Self {
        [s.start, s.end]
    }
}

impl From<[usize; 2]> for Span {
    fn from(a: [usize; 2]) -> Self {
        Span { start: a[0], end: a[1] }
    }
}

/// How a noun phrase quantifies: a singular phrase must name exactly one object.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantifier {
    /// "the red cube", "a cube", "red cube": exactly one object.
    #[default]
    One,
    /// "the red cubes", "all red cubes", "every cube", "all the cubes": every match, at least one.
    All,
}

/// A size word of a noun phrase: "the big bowl", "the smallest cube" pick, among the objects that
/// match the rest of the phrase, the one with the largest or smallest footprint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SizeWord {
    /// "big", "large", "bigger", "biggest", "largest".
    Largest,
    /// "small", "little", "tiny", "smaller", "smallest".
    Smallest,
}

/// A relation that narrows a noun phrase down: "the cube *left of the bowl*", "the ring *that is
/// behind the green cylinder*", "the bowl *in front of me*". Grounding keeps the objects for which
/// the concept holds on the current scene, judged by the concept itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhraseRelation {
    /// The concept's name in the library.
    pub concept: String,
    /// Where the relation's words are in the instruction.
    pub span: Span,
    /// What the object is related to; `None` for the person ("me", "us"): then the relation holds
    /// for an object when it holds with respect to every other object the phrase could mean
    /// ("the bowl in front of me" is the bowl in front of the other bowls).
    pub reference: Option<Box<NounPhrase>>,
}

/// A phrase that picks out objects: "the red cube", "all yellow cylinders", "the orange star", "the
/// red cube and the blue cube", "the big bowl that is left of the ring".
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct NounPhrase {
    /// The phrase as written.
    pub text: String,
    /// Where it is in the instruction.
    pub span: Span,
    /// The colour word(s), lowercased ("red", "light blue"), if any.
    pub color: Option<String>,
    /// The noun as written, lowercased ("cube", "cubes", "star", "objects"); grounding treats
    /// "object", "thing" and "item" as any object. The parser sets it on every phrase but a list.
    pub category: Option<String>,
    /// Whether the noun was plural (or the phrase said "all" / "every", or is a list).
    pub plural: bool,
    /// One object or every match.
    pub quantifier: Quantifier,
    /// How many objects the phrase says it names ("the two cylinders", "both cubes"); grounding
    /// refuses a scene where another number matches.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<usize>,
    /// A size word, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<SizeWord>,
    /// "the other cubes": the matches less every object the instruction's other phrases name.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub others: bool,
    /// Relations that narrow the phrase down, all of which must hold.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub relations: Vec<PhraseRelation>,
    /// For a list ("the red cube and the blue cube"): its phrases, each grounded on its own; the
    /// list names all of their objects. Empty for a single phrase.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub parts: Vec<NounPhrase>,
}

/// One predicate of an instruction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Predicate {
    /// A binary relation between a subject set and a reference set ("left of").
    Relation {
        /// The concept's name in the library ("left", "inside", or a taught one).
        concept: String,
        /// Where the relation's words are in the instruction.
        span: Span,
        /// What is to be placed.
        subject: NounPhrase,
        /// What it is placed with respect to.
        reference: NounPhrase,
    },
    /// A shape over a member set ("in a circle").
    Shape {
        /// The concept's name in the library ("circle", "line", or a taught one).
        concept: String,
        /// Where the shape's words are in the instruction.
        span: Span,
        /// The objects that form the shape.
        members: NounPhrase,
    },
}

impl Program {
    /// "ignored: 'slightly' (adverb), 'the' (doubled)" when words were left out; `None` when none.
    pub fn ignored_summary(&self) -> Option<String> {
        if self.ignored.is_empty() {
            return None;
        }
        let words: Vec<String> = self
            .ignored
            .iter()
            .map(|g| format!("'{}' ({})", g.text, g.reason))
            .collect();
        Some(format!("ignored: {}", words.join(", ")))
    }
}

impl Predicate {
    /// The concept this predicate uses.
    pub fn concept(&self) -> &str {
        match self {
            Predicate::Relation { concept, .. } | Predicate::Shape { concept, .. } => concept,
        }
    }
}

/// Words the parser left out of an instruction because the reading is the same without them
/// ("slightly", "the the", "when you are finished"); reported so that nothing is skipped silently.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Ignored {
    /// The words as written.
    pub text: String,
    /// Where they are in the instruction.
    pub span: Span,
    /// Why they could be left out: `doubled` (a word said twice), `adverb` (a word that is only an
    /// adverb in WordNet, so neither a colour nor a noun), `opening` (words before the command's
    /// verb), `clause` (a clause of time or condition with no relation or shape in it), `aside`
    /// (a sentence or fragment with no object, relation or verb).
    pub reason: String,
}

/// A parsed instruction: the conjunction of its predicates, in the order written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Program {
    /// Every predicate must hold at once.
    pub predicates: Vec<Predicate>,
    /// Words left out, in the order written; absent from the JSON when none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ignored: Vec<Ignored>,
}
