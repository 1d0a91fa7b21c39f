//! The concept library: every concept's card and, once trained, its energy.
//!
//! Built from data the caller read (the library does no IO), so the same code serves the library
//! embedded in the binary and a folder on disk.

use crate::concept::ConceptCard;
use crate::energy::{BoxPair, ConceptEnergy};
use crate::error::{Error, Result};
use crate::ground::RelationJudge;
use crate::lexicon::Lexicon;
use crate::scene::Scene;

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

/// The library judges a relation by the concept's own energy: it holds when the energy of the pair,
/// where the objects stand, is below the threshold calibrated on the concept's examples.
impl RelationJudge for Library {
    fn holds(&self, concept: &str, scene: &Scene, subject: usize, reference: usize) -> Result<bool> {
        let ConceptEnergy::Relation(relation) = self.energy(concept)? else {
            return Err(Error::invalid(format!("{concept:?} is a shape, not a relation")));
        };
        let threshold = self
            .get(concept)
            .and_then(|c| c.card.threshold)
            .ok_or_else(|| Error::invalid(format!("concept {concept:?} has no calibrated threshold in its card")))?;
        let (s, r) = (&scene.objects[subject], &scene.objects[reference]);
        let f32s = |v: [f64; 2]| [v[0] as f32, v[1] as f32];
        let pair = BoxPair {
            subject_center: f32s(s.center_xy()),
            subject_size: f32s(s.footprint().size()),
            reference_center: f32s(r.center_xy()),
            reference_size: f32s(r.footprint().size()),
        };
        let mut energy = [0.0];
        relation.energy(&[pair], &mut energy);
        Ok(energy[0] < threshold)
    }
}
