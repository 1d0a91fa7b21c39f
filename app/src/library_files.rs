//! The concept library on disk (a folder of `NAME.card.json` + weights files) and the shipped
//! library embedded in the binary.

use std::path::Path;

use anyhow::Context as _;
use srem_core::{Concept, ConceptCard, Library};

/// The shipped library's cards, embedded so the binary works from any directory.
const SHIPPED_CARDS: &[(&str, &str)] = &[
    ("left", include_str!("../../scenes/concepts/left.card.json")),
    ("right", include_str!("../../scenes/concepts/right.card.json")),
    ("behind", include_str!("../../scenes/concepts/behind.card.json")),
    ("front", include_str!("../../scenes/concepts/front.card.json")),
    ("inside", include_str!("../../scenes/concepts/inside.card.json")),
    ("circle", include_str!("../../scenes/concepts/circle.card.json")),
    ("line", include_str!("../../scenes/concepts/line.card.json")),
];

/// The library in `dir`, or the shipped one when `dir` is `None`.
pub fn load_library(dir: Option<&Path>) -> anyhow::Result<Library> {
    match dir {
        Some(dir) => load_dir(dir),
        None => shipped_library(),
    }
}

/// The shipped library, from the copy embedded in the binary.
pub fn shipped_library() -> anyhow::Result<Library> {
    let mut concepts = Vec::new();
    for (name, text) in SHIPPED_CARDS {
        let card = ConceptCard::from_json(text).with_context(|| format!("in the shipped card of {name:?}"))?;
        concepts.push(Concept { card, energy: None });
    }
    Ok(Library::new(concepts)?)
}

fn load_dir(dir: &Path) -> anyhow::Result<Library> {
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read the library folder {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.ends_with(".card.json"))
        })
        .collect();
    paths.sort();
    let mut concepts = Vec::new();
    for path in paths {
        let text = crate::files::read_text(&path)?;
        let card = ConceptCard::from_json(&text).with_context(|| format!("in {}", path.display()))?;
        concepts.push(Concept { card, energy: None });
    }
    Library::new(concepts).with_context(|| format!("in the library {}", dir.display()))
}
