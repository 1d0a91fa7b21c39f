//! A grounded goal: energy terms over object indices of one scene, and which objects may move.

use serde::{Deserialize, Serialize};

/// One predicate, grounded: object indices refer to `Scene::objects`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Term {
    /// A relation, averaged over every subject × reference pair.
    Relation {
        /// The concept's name.
        concept: String,
        /// Objects to be placed.
        subjects: Vec<usize>,
        /// Objects placed with respect to.
        references: Vec<usize>,
    },
    /// A shape over a set of members.
    Shape {
        /// The concept's name.
        concept: String,
        /// The members, in scene order.
        members: Vec<usize>,
    },
}

impl Term {
    /// The concept this term uses.
    pub fn concept(&self) -> &str {
        match self {
            Term::Relation { concept, .. } | Term::Shape { concept, .. } => concept,
        }
    }

    /// Whether `other` asks for the same as this term: the same concept over the same objects in
    /// the same roles, in any order.
    pub fn same_as(&self, other: &Term) -> bool {
        let set = |ids: &[usize]| {
            let mut ids = ids.to_vec();
            ids.sort_unstable();
            ids.dedup();
            ids
        };
        match (self, other) {
            (
                Term::Relation {
                    concept,
                    subjects,
                    references,
                },
                Term::Relation {
                    concept: c,
                    subjects: s,
                    references: r,
                },
            ) => concept == c && set(subjects) == set(s) && set(references) == set(r),
            (Term::Shape { concept, members }, Term::Shape { concept: c, members: m }) => {
                concept == c && set(members) == set(m)
            }
            _ => false,
        }
    }

    /// The objects this term asks to move: the subjects of a relation, the members of a shape.
    pub fn movers(&self) -> &[usize] {
        match self {
            Term::Relation { subjects, .. } => subjects,
            Term::Shape { members, .. } => members,
        }
    }
}

/// What the sampler minimises: the sum of the terms, with only `movable` objects free.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Goal {
    /// The predicates, in instruction order.
    pub terms: Vec<Term>,
    /// Indices of the objects that may move, ascending: every subject and every shape member.
    /// A reference stays put unless it is also a subject.
    pub movable: Vec<usize>,
}

impl Goal {
    /// A goal over these terms, with `movable` derived from them.
    pub fn new(terms: Vec<Term>) -> Self {
        let mut movable: Vec<usize> = terms.iter().flat_map(|t| t.movers().iter().copied()).collect();
        movable.sort_unstable();
        movable.dedup();
        Goal { terms, movable }
    }
}

/// Two terms of a goal that cannot hold together, by the library's energies (`find_conflicts`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TermConflict {
    /// The two terms, as indices into the goal's terms (and the plan's `terms`), the earlier first.
    pub terms: [usize; 2],
    /// Their concepts.
    pub concepts: [String; 2],
    /// The ids of the two objects both relate.
    pub objects: [String; 2],
    /// In words, for a person.
    pub message: String,
}

/// A goal position for every object of a scene, in object order (table-plane centres, metres).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Layout {
    /// Centre of each object, indexed like `Scene::objects`.
    pub centers: Vec<[f64; 2]>,
}
