//! The instruction language's program: what an instruction asks for, before it meets a scene.

use serde::{Deserialize, Serialize};

/// A byte range `[start, end)` in the instruction text; serialised as `[start, end]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantifier {
    /// "the red cube", "a cube", "red cube": exactly one object.
    One,
    /// "the red cubes", "all red cubes", "every cube", "all the cubes": every match, at least one.
    All,
}

/// A phrase that picks out objects: "the red cube", "all yellow cylinders", "the orange star".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NounPhrase {
    /// The phrase as written.
    pub text: String,
    /// Where it is in the instruction.
    pub span: Span,
    /// The colour word(s), lowercased ("red", "light blue"), if any.
    pub color: Option<String>,
    /// The noun as written, lowercased ("cube", "cubes", "star", "objects"); grounding treats
    /// "object", "thing" and "item" as any object. The parser always sets it.
    pub category: Option<String>,
    /// Whether the noun was plural (or the phrase said "all" / "every").
    pub plural: bool,
    /// One object or every match.
    pub quantifier: Quantifier,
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

impl Predicate {
    /// The concept this predicate uses.
    pub fn concept(&self) -> &str {
        match self {
            Predicate::Relation { concept, .. } | Predicate::Shape { concept, .. } => concept,
        }
    }
}

/// A parsed instruction: the conjunction of its predicates, in the order written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Program {
    /// Every predicate must hold at once.
    pub predicates: Vec<Predicate>,
}
