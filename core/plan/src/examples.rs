//! Concept example sets (`*.examples.json`, version 1): what teaching produces and training reads.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::error::{Error, Result};
use crate::lexicon::ConceptKind;
use crate::scene::Scene;

const WHAT: &str = "example set";

/// One annotated scene: which objects play which role.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Example {
    /// The scene, a valid version-1 scene.
    pub scene: Scene,
    /// Relation examples: the objects that satisfy the concept with respect to `references`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub subjects: Vec<String>,
    /// Relation examples: the reference objects.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub references: Vec<String>,
    /// Shape examples: the objects that form the shape.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub members: Vec<String>,
}

/// The examples of one concept.
///
/// # Invariant
/// Every example's roles name objects of its scene, with the roles its kind needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExampleSet {
    /// Always 1.
    pub version: u32,
    /// The concept's name.
    pub concept: String,
    /// Relation or shape.
    pub kind: ConceptKind,
    /// The phrases that will name the concept.
    pub words: Vec<String>,
    /// The annotated scenes.
    pub examples: Vec<Example>,
}

impl ExampleSet {
    /// Reads and validates a version-1 example set.
    pub fn from_json(text: &str) -> Result<ExampleSet> {
        let value: Value = serde_json::from_str(text).map_err(|e| Error::json(WHAT, &e))?;
        let root = value
            .as_object()
            .ok_or_else(|| Error::field(WHAT, "(root)", "expected a JSON object"))?;
        for key in root.keys() {
            if !["version", "concept", "kind", "words", "examples"].contains(&key.as_str()) {
                return Err(Error::field(
                    WHAT,
                    key.clone(),
                    "unknown field, expected version, concept, kind, words, examples",
                ));
            }
        }
        let required = |key: &str| root.get(key).ok_or_else(|| Error::field(WHAT, key, "missing"));
        let version = required("version")?;
        if version.as_u64() != Some(1) {
            let message = format!("unknown version {version}, expected 1");
            return Err(Error::field(WHAT, "version", message));
        }
        let concept = match required("concept")? {
            Value::String(s) if is_concept_name(s) => s.clone(),
            v => {
                let message = format!("expected a name of lowercase letters, digits, '-' or '_', got {v}");
                return Err(Error::field(WHAT, "concept", message));
            }
        };
        let kind = match root.get("kind").and_then(Value::as_str) {
            Some("relation") => ConceptKind::Relation,
            Some("shape") => ConceptKind::Shape,
            Some(other) => {
                return Err(Error::field(
                    WHAT,
                    "kind",
                    format!("expected \"relation\" or \"shape\", got {other:?}"),
                ));
            }
            None => {
                return Err(Error::field(
                    WHAT,
                    "kind",
                    "missing, expected \"relation\" or \"shape\"",
                ));
            }
        };
        let words: Vec<String> = match root.get("words").and_then(Value::as_array) {
            Some(items) if !items.is_empty() => items
                .iter()
                .enumerate()
                .map(|(i, w)| match w.as_str().map(crate::lexicon::normalize_words) {
                    Some(s) if !s.is_empty() => Ok(s),
                    _ => Err(Error::field(
                        WHAT,
                        format!("words[{i}]"),
                        format!("expected a non-empty string, got {w}"),
                    )),
                })
                .collect::<Result<_>>()?,
            _ => return Err(Error::field(WHAT, "words", "expected a non-empty array of phrases")),
        };
        let items = root
            .get("examples")
            .and_then(Value::as_array)
            .ok_or_else(|| Error::field(WHAT, "examples", "expected an array of examples"))?;
        if items.is_empty() {
            return Err(Error::field(WHAT, "examples", "needs at least one example"));
        }
        let mut examples = Vec::with_capacity(items.len());
        for (i, item) in items.iter().enumerate() {
            examples.push(read_example(item, &format!("examples[{i}]"), kind)?);
        }
        Ok(ExampleSet {
            version: 1,
            concept,
            kind,
            words,
            examples,
        })
    }

    /// The set as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// A stable digest of the set's content (FNV-1a 64 of its canonical JSON), as 16 hex digits.
    pub fn digest(&self) -> String {
        let text = serde_json::to_string(self).unwrap_or_default();
        let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
        for byte in text.bytes() {
            hash ^= u64::from(byte);
            hash = hash.wrapping_mul(0x0100_0000_01b3);
        }
        format!("{hash:016x}")
    }

    /// Whether the examples show subjects overlapping their references: true when, in at least half
    /// of the examples, some subject has more than half of its footprint over a reference. A relation
    /// concept trained from such examples lets the sampler's no-overlap prior skip its pairs (its card's
    /// `allows_overlap`). Always false for shapes.
    pub fn subjects_overlap_references(&self) -> bool {
        if self.kind != ConceptKind::Relation || self.examples.is_empty() {
            return false;
        }
        let overlapping = self
            .examples
            .iter()
            .filter(|ex| {
                let footprint = |id: &String| ex.scene.index_of(id).map(|i| ex.scene.objects[i].footprint());
                ex.subjects.iter().filter_map(footprint).any(|s| {
                    ex.references
                        .iter()
                        .filter_map(footprint)
                        .any(|r| s.intersection_area(&r) > 0.5 * s.area())
                })
            })
            .count();
        2 * overlapping >= self.examples.len()
    }
}

/// Whether a string can name a concept (and a file in the library).
pub fn is_concept_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 64
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '_')
}

fn read_example(value: &Value, field: &str, kind: ConceptKind) -> Result<Example> {
    let map = value
        .as_object()
        .ok_or_else(|| Error::field(WHAT, field, "expected an object"))?;
    for key in map.keys() {
        if !["scene", "subjects", "references", "members"].contains(&key.as_str()) {
            return Err(Error::field(WHAT, format!("{field}.{key}"), "unknown field"));
        }
    }
    let scene_value = map
        .get("scene")
        .ok_or_else(|| Error::field(WHAT, format!("{field}.scene"), "missing"))?;
    let scene = Scene::from_value(scene_value, &format!("{field}.scene"))?;
    let ids = |key: &str| -> Result<Vec<String>> {
        let Some(v) = map.get(key) else { return Ok(Vec::new()) };
        let items = v
            .as_array()
            .ok_or_else(|| Error::field(WHAT, format!("{field}.{key}"), "expected an array of ids"))?;
        let mut out = Vec::new();
        for (k, item) in items.iter().enumerate() {
            let id = item.as_str().ok_or_else(|| {
                Error::field(
                    WHAT,
                    format!("{field}.{key}[{k}]"),
                    format!("expected an id, got {item}"),
                )
            })?;
            if scene.index_of(id).is_none() {
                return Err(Error::field(
                    WHAT,
                    format!("{field}.{key}[{k}]"),
                    format!("no object with id {id:?} in this example's scene"),
                ));
            }
            if out.iter().any(|o| o == id) {
                return Err(Error::field(
                    WHAT,
                    format!("{field}.{key}[{k}]"),
                    format!("id {id:?} is listed twice"),
                ));
            }
            out.push(id.to_string());
        }
        Ok(out)
    };
    let (subjects, references, members) = (ids("subjects")?, ids("references")?, ids("members")?);
    match kind {
        ConceptKind::Relation => {
            if subjects.is_empty() {
                return Err(Error::field(
                    WHAT,
                    format!("{field}.subjects"),
                    "a relation example needs at least one subject",
                ));
            }
            if references.is_empty() {
                return Err(Error::field(
                    WHAT,
                    format!("{field}.references"),
                    "a relation example needs at least one reference",
                ));
            }
            if let Some(both) = subjects.iter().find(|s| references.contains(s)) {
                return Err(Error::field(
                    WHAT,
                    format!("{field}.references"),
                    format!("{both:?} is both a subject and a reference"),
                ));
            }
            if !members.is_empty() {
                return Err(Error::field(
                    WHAT,
                    format!("{field}.members"),
                    "a relation example names subjects and references, not members",
                ));
            }
        }
        ConceptKind::Shape => {
            if members.len() < 2 {
                return Err(Error::field(
                    WHAT,
                    format!("{field}.members"),
                    "a shape example needs at least two members",
                ));
            }
            if !subjects.is_empty() || !references.is_empty() {
                return Err(Error::field(
                    WHAT,
                    format!("{field}.subjects"),
                    "a shape example names members, not subjects or references",
                ));
            }
        }
    }
    Ok(Example {
        scene,
        subjects,
        references,
        members,
    })
}
