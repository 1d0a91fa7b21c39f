//! The concept library on disk (a folder of `NAME.card.json` + `NAME.net` weights files) and the
//! shipped library embedded in the binary.

use std::path::Path;

use anyhow::Context as _;
use srem_core::{Concept, ConceptCard, ConceptEnergy, Library};

/// One shipped concept: its card and, once trained, its weights.
struct Shipped {
    name: &'static str,
    card: &'static str,
    weights: &'static [u8],
}

/// One entry of `SHIPPED`: the card and weights of `scenes/concepts/NAME.*`, embedded.
macro_rules! shipped {
    ($name:literal) => {
        Shipped {
            name: $name,
            card: include_str!(concat!("../../scenes/concepts/", $name, ".card.json")),
            weights: include_bytes!(concat!("../../scenes/concepts/", $name, ".net")),
        }
    };
}

/// The shipped library, embedded so the binary works from any directory.
const SHIPPED: &[Shipped] = &[
    shipped!("left"),
    shipped!("right"),
    shipped!("behind"),
    shipped!("front"),
    shipped!("inside"),
    shipped!("circle"),
    shipped!("line"),
];

/// The library in `dir`, or the shipped one when `dir` is `None`.
pub fn load_library(dir: Option<&Path>) -> anyhow::Result<Library> {
    match dir {
        Some(dir) => load_dir(dir),
        None => shipped_library(),
    }
}

/// A concept from its card and the bytes of its weights file (if the card names one).
fn concept(card: ConceptCard, weights: Option<&[u8]>) -> anyhow::Result<Concept> {
    let energy = match weights {
        Some(bytes) if !bytes.is_empty() => Some(
            ConceptEnergy::from_bytes(card.kind, bytes)
                .with_context(|| format!("in the weights of concept {:?}", card.name))?,
        ),
        _ => None,
    };
    Ok(Concept { card, energy })
}

/// The shipped library, from the copy embedded in the binary.
pub fn shipped_library() -> anyhow::Result<Library> {
    let mut concepts = Vec::new();
    for shipped in SHIPPED {
        let card = ConceptCard::from_json(shipped.card)
            .with_context(|| format!("in the shipped card of {:?}", shipped.name))?;
        let weights = card.weights.as_ref().map(|_| shipped.weights);
        concepts.push(concept(card, weights)?);
    }
    Ok(Library::new(concepts)?)
}

/// Every card in a library folder, sorted by file name.
pub fn read_cards(dir: &Path) -> anyhow::Result<Vec<ConceptCard>> {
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
    let mut cards = Vec::new();
    for path in paths {
        let text = crate::files::read_text(&path)?;
        cards.push(ConceptCard::from_json(&text).with_context(|| format!("in {}", path.display()))?);
    }
    Ok(cards)
}

fn load_dir(dir: &Path) -> anyhow::Result<Library> {
    let mut concepts = Vec::new();
    for card in read_cards(dir)? {
        let weights = match &card.weights {
            Some(name) => {
                if name.contains('/') || name.contains('\\') || name.starts_with('.') {
                    anyhow::bail!(
                        "the card of {:?} in {} names the weights file {name:?}, which is not a plain file name",
                        card.name,
                        dir.display()
                    );
                }
                let path = dir.join(name);
                Some(std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?)
            }
            None => None,
        };
        concepts.push(concept(card, weights.as_deref())?);
    }
    Library::new(concepts).with_context(|| format!("in the library {}", dir.display()))
}
