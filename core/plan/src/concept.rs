//! Concept cards: the JSON half of a concept in the library (the other half is its network file).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::lexicon::{ConceptKind, LexiconEntry};

/// What the library knows of a concept besides its weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConceptCard {
    /// The concept's name; also the stem of its files in the library.
    pub name: String,
    /// Relation or shape.
    pub kind: ConceptKind,
    /// The phrases that name it in instructions.
    pub words: Vec<String>,
    /// Digest of the example set it was trained from (`ExampleSet::digest`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub examples_digest: Option<String>,
    /// Energy below which the concept counts as satisfied, calibrated on its examples.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold: Option<f32>,
    /// Whether a relation's subjects may overlap its references (true when its examples overlap, as
    /// `ExampleSet::subjects_overlap_references` tells); the sampler's no-overlap prior skips those
    /// pairs. `None`: the sampler asks the concept's energy.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub allows_overlap: Option<bool>,
    /// Name of the weights file beside the card.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights: Option<String>,
    /// Training figures (steps, wall time, losses, sample quality), as the trainer wrote them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub training: Option<serde_json::Value>,
}

impl ConceptCard {
    /// Reads a card.
    pub fn from_json(text: &str) -> Result<ConceptCard> {
        serde_json::from_str(text).map_err(|e| Error::json("concept card", &e))
    }

    /// The card as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The card's words as a lexicon entry.
    pub fn lexicon_entry(&self) -> LexiconEntry {
        LexiconEntry {
            concept: self.name.clone(),
            kind: self.kind,
            words: self.words.clone(),
        }
    }
}

/// The weights file name of a concept, beside its card.
pub fn weights_file_name(concept: &str) -> String {
    format!("{concept}.net")
}
