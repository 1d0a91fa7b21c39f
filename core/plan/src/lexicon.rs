//! The lexicon: which words name which concept. It is data, built from the concept library's cards,
//! so a concept taught later brings its own words with no code change.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Whether a concept relates a subject to a reference, or shapes a set of members.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConceptKind {
    /// Binary: subjects with respect to references.
    Relation,
    /// Over a set: members.
    Shape,
}

impl ConceptKind {
    /// "relation" or "shape".
    pub fn as_str(self) -> &'static str {
        match self {
            ConceptKind::Relation => "relation",
            ConceptKind::Shape => "shape",
        }
    }
}

/// The words of one concept.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LexiconEntry {
    /// The concept's name.
    pub concept: String,
    /// Relation or shape.
    pub kind: ConceptKind,
    /// Phrases that name it, lowercased, words separated by single spaces ("left of", "to the left of").
    pub words: Vec<String>,
}

/// Every concept's words.
///
/// # Invariant
/// No two concepts share a name or a word.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Lexicon {
    entries: Vec<LexiconEntry>,
}

/// Lowercases a phrase and folds runs of white space to one space.
pub fn normalize_words(phrase: &str) -> String {
    phrase
        .split_whitespace()
        .map(str::to_lowercase)
        .collect::<Vec<_>>()
        .join(" ")
}

impl Lexicon {
    /// A lexicon of these entries, refusing clashes.
    pub fn new(entries: impl IntoIterator<Item = LexiconEntry>) -> Result<Self> {
        let mut lexicon = Lexicon::default();
        for entry in entries {
            lexicon.add(entry)?;
        }
        Ok(lexicon)
    }

    /// Adds one concept's words; refuses a name or a word that another concept has.
    pub fn add(&mut self, entry: LexiconEntry) -> Result<()> {
        let words: Vec<String> = entry.words.iter().map(|w| normalize_words(w)).collect();
        if entry.concept.trim().is_empty() {
            return Err(Error::Clash {
                message: "a concept needs a non-empty name".into(),
            });
        }
        if words.is_empty() || words.iter().any(String::is_empty) {
            return Err(Error::Clash {
                message: format!("concept {:?} needs at least one non-empty word", entry.concept),
            });
        }
        if self.entries.iter().any(|e| e.concept == entry.concept) {
            return Err(Error::Clash {
                message: format!("a concept named {:?} is already in the library", entry.concept),
            });
        }
        for word in &words {
            if let Some(other) = self.concept_of(word) {
                return Err(Error::Clash {
                    message: format!("the word {word:?} already names the concept {:?}", other.concept),
                });
            }
        }
        self.entries.push(LexiconEntry { words, ..entry });
        Ok(())
    }

    /// Removes a concept's words; returns whether it was there.
    pub fn remove(&mut self, concept: &str) -> bool {
        let before = self.entries.len();
        self.entries.retain(|e| e.concept != concept);
        before != self.entries.len()
    }

    /// Every entry, in the order added.
    pub fn entries(&self) -> &[LexiconEntry] {
        &self.entries
    }

    /// The entry of a concept, by name.
    pub fn entry(&self, concept: &str) -> Option<&LexiconEntry> {
        self.entries.iter().find(|e| e.concept == concept)
    }

    /// The concept a normalised phrase names, if any.
    pub fn concept_of(&self, words: &str) -> Option<&LexiconEntry> {
        self.entries.iter().find(|e| e.words.iter().any(|w| w == words))
    }
}
