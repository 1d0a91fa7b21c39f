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
    /// Training figures (steps, wall time, losses, sample quality, the threshold's calibration).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub training: Option<TrainingFigures>,
}

/// A card's training figures: the ones the planner and the tools read are typed; every other
/// figure the trainer wrote is kept as it was, so a card reads and writes back without loss.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TrainingFigures {
    /// How the threshold was calibrated, with the energies it came from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration: Option<Calibration>,
    /// Optimiser steps of the run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps: Option<u64>,
    /// Share of the run's Langevin samples that look like its examples (0 to 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_quality: Option<f64>,
    /// Wall time of the run, seconds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_time_s: Option<f64>,
    /// Optimiser steps per second.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps_per_s: Option<f64>,
    /// Every other figure (losses, hyper-parameters, architecture), as written.
    #[serde(flatten)]
    pub other: serde_json::Map<String, serde_json::Value>,
}

/// The calibration of a concept's threshold on the energies of its augmented examples
/// ("positives") and of random layouts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// The rule the threshold was computed by, in words.
    pub rule: String,
    /// Median energy of the augmented positives: a layout that typically holds. The sampler uses
    /// it as the term's floor (`TermModel::floor`).
    pub positive_p50: f64,
    /// 99th percentile of the positives' energies.
    pub positive_p99: f64,
    /// 10th percentile of the random layouts' energies.
    pub random_p10: f64,
    /// Median energy of the random layouts.
    pub random_p50: f64,
}

impl TrainingFigures {
    /// Figures from the trainer's JSON object (the typed fields are checked).
    pub fn from_value(value: serde_json::Value) -> Result<TrainingFigures> {
        serde_json::from_value(value).map_err(|e| Error::json("training figures", &e))
    }

    /// The median energy of the concept's augmented examples, when the card was calibrated.
    pub fn positive_p50(&self) -> Option<f32> {
        self.calibration.as_ref().map(|c| c.positive_p50 as f32)
    }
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
