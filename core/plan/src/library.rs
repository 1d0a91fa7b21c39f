//! The concept library: every concept's card and, once trained, its energy.
//!
//! Built from data the caller read (the library does no IO), so the same code serves the library
//! embedded in the binary and a folder on disk.

use crate::concept::ConceptCard;
use crate::energy::ConceptEnergy;
use crate::error::{Error, Result};
use crate::lexicon::Lexicon;

/// One concept of the library.
#[derive(Debug, Clone)]
pub struct Concept {
    /// Name, kind, words, threshold, training figures.
    pub card: ConceptCard,
    /// The trained energy; `None` for a card that has words but no network yet.
    pub energy: Option<ConceptEnergy>,
}

/// Every concept, with the lexicon of their words.
#[derive(Debug, Clone, Default)]
pub struct Library {
    concepts: Vec<Concept>,
    lexicon: Lexicon,
}

impl Library {
    /// A library of these concepts; refuses clashing names or words.
    pub fn new(concepts: Vec<Concept>) -> Result<Library> {
        let lexicon = Lexicon::new(concepts.iter().map(|c| c.card.lexicon_entry()))?;
        Ok(Library { concepts, lexicon })
    }

    /// The words of every concept.
    pub fn lexicon(&self) -> &Lexicon {
        &self.lexicon
    }

    /// Every concept, in the order given.
    pub fn concepts(&self) -> &[Concept] {
        &self.concepts
    }

    /// A concept by name.
    pub fn get(&self, name: &str) -> Option<&Concept> {
        self.concepts.iter().find(|c| c.card.name == name)
    }

    /// A concept's trained energy, or an error naming what is missing.
    pub fn energy(&self, name: &str) -> Result<&ConceptEnergy> {
        let concept = self.get(name).ok_or_else(|| Error::UnknownConcept {
            concept: name.to_string(),
        })?;
        concept.energy.as_ref().ok_or_else(|| {
            Error::invalid(format!(
                "concept {name:?} has no trained network; run `srem train` for it"
            ))
        })
    }
}
