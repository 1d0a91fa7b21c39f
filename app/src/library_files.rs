//! The concept library on disk (a folder of `NAME.card.json` + `NAME.net` weights files) and the
//! shipped library embedded in the binary.
//!
//! Every command's default library is the folder `scenes/concepts` of the working directory: read
//! from disk when it exists, the embedded shipped library when it does not. A command that changes a
//! library (train, remove, rename) and finds no folder first writes the shipped library into it, so
//! what `srem train` adds, `srem plan` and `srem serve` then see.
//!
//! Changes are atomic per file and ordered so that a failure, or a kill at any moment, leaves the
//! library as it was or as it was meant to be: new weights before the card that names them (a
//! card is the commit), a card removed before its weights.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use srem_plan::{Concept, ConceptCard, ConceptEnergy, ConceptKind, Lexicon, LexiconEntry, Library};
use srem_train::TrainedConcept;

use crate::files::write_atomic;

/// The library folder every command uses unless told otherwise.
pub const DEFAULT_LIBRARY_DIR: &str = "scenes/concepts";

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

/// The library in `dir`; when `dir` is `None`, the default folder if it exists, else the shipped
/// library.
pub fn load_library(dir: Option<&Path>) -> anyhow::Result<Library> {
    match dir {
        Some(dir) => load_dir(dir),
        None if Path::new(DEFAULT_LIBRARY_DIR).is_dir() => load_dir(Path::new(DEFAULT_LIBRARY_DIR)),
        None => shipped_library(),
    }
}

/// The folder a change to the library goes into: `dir`, or the default folder.
pub fn library_dir(dir: Option<&Path>) -> PathBuf {
    dir.map_or_else(|| PathBuf::from(DEFAULT_LIBRARY_DIR), Path::to_path_buf)
}

/// Whether `name` is one of the shipped concepts.
pub fn is_shipped(name: &str) -> bool {
    SHIPPED.iter().any(|s| s.name == name)
}

/// Makes sure `dir` is a library folder: when it does not exist, it is created holding the
/// shipped library.
pub fn ensure_library_dir(dir: &Path) -> anyhow::Result<()> {
    if dir.is_dir() {
        return Ok(());
    }
    // Filled beside it, then renamed into place: the folder appears whole or not at all.
    let name = dir
        .file_name()
        .map_or_else(|| "library".into(), |n| n.to_string_lossy().into_owned());
    let tmp = dir.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    std::fs::remove_dir_all(&tmp).ok();
    let filled = (|| -> anyhow::Result<()> {
        std::fs::create_dir_all(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        for shipped in SHIPPED {
            write_atomic(&tmp.join(format!("{}.net", shipped.name)), shipped.weights)?;
            write_atomic(
                &tmp.join(format!("{}.card.json", shipped.name)),
                shipped.card.as_bytes(),
            )?;
        }
        std::fs::rename(&tmp, dir).with_context(|| format!("cannot create the library folder {}", dir.display()))
    })();
    if filled.is_err() {
        std::fs::remove_dir_all(&tmp).ok();
    }
    filled
}

/// Refuses a concept that cannot join the library of `cards`: a word another concept has, a bad
/// name, or a name the library has for the other kind. Retraining a concept of the same name and
/// kind replaces it.
pub fn check_addable(cards: &[ConceptCard], name: &str, kind: ConceptKind, words: &[String]) -> anyhow::Result<()> {
    anyhow::ensure!(
        srem_plan::is_concept_name(name),
        "{name:?} is not a concept name: use 1 to 64 lowercase letters, digits, - or _"
    );
    if let Some(old) = cards.iter().find(|c| c.name == name)
        && old.kind != kind
    {
        anyhow::bail!(
            "the library has {name:?} as a {}, and this would make it a {}",
            old.kind.as_str(),
            kind.as_str()
        );
    }
    let others = cards.iter().filter(|c| c.name != name).map(ConceptCard::lexicon_entry);
    let mut lexicon = Lexicon::new(others).context("in the library")?;
    lexicon
        .add(LexiconEntry {
            concept: name.to_string(),
            kind,
            words: words.to_vec(),
        })
        .with_context(|| format!("cannot add {name:?} to the library"))?;
    Ok(())
}

/// Writes a trained concept into `dir` (created with the shipped library if missing), so that a
/// process killed at any moment leaves the concept wholly as it was or wholly new (see
/// [`write_concept_only`]).
pub fn write_concept(dir: &Path, trained: &TrainedConcept) -> anyhow::Result<()> {
    ensure_library_dir(dir)?;
    write_concept_only(dir, trained)
}

/// As [`write_concept`], into a folder that need not hold the shipped library.
///
/// A concept is two files, its card and the weights the card names, and no rename replaces two
/// files at once; the card is what commits. So the new weights go first under a name no card
/// names (`NAME.next.net`), then a card naming them; then the weights are copied to their own name
/// (`NAME.net`, which the old card named, but no card does now), a card naming those is written,
/// and the staging copy goes. Every file is written atomically, so at every moment the card on
/// disk names whole weights of its own version: killed before the first card, the concept is the
/// old one (and a staging file is left, which the next save overwrites); after it, the new one.
/// A failure after the first card is not an error: the concept is new and whole, under the staged
/// name until the next save.
pub fn write_concept_only(dir: &Path, trained: &TrainedConcept) -> anyhow::Result<()> {
    let name = &trained.card.name;
    let staged_name = format!("{name}.next.net");
    let final_name = match trained.card.weights.clone() {
        Some(weights) if weights != staged_name => weights,
        _ => srem_plan::weights_file_name(name),
    };
    finish_interrupted_rename(dir)?;
    crate::files::remove_stale_temps(dir);
    let mut card = trained.card.clone();
    write_atomic(&dir.join(&staged_name), &trained.weights)?;
    card.weights = Some(staged_name.clone());
    if let Err(err) = write_card(dir, &card) {
        std::fs::remove_file(dir.join(&staged_name)).ok();
        return Err(err);
    }
    // The new concept is committed. The rest only gives its weights their own name back: when it
    // fails, the card still names the staged weights, which are whole, and the next save renames.
    if write_atomic(&dir.join(&final_name), &trained.weights).is_ok() {
        card.weights = Some(final_name);
        if write_card(dir, &card).is_ok() {
            std::fs::remove_file(dir.join(&staged_name)).ok();
        }
    }
    Ok(())
}

/// Writes an example set as `NAME.examples.json` in `dir`, atomically.
pub fn write_example_set(dir: &Path, set: &srem_plan::ExampleSet) -> anyhow::Result<()> {
    let mut json = set.to_json();
    json.push('\n');
    write_atomic(&dir.join(format!("{}.examples.json", set.concept)), json.as_bytes())
}

fn card_path(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!("{name}.card.json"))
}

fn write_card(dir: &Path, card: &ConceptCard) -> anyhow::Result<()> {
    let mut json = card.to_json();
    json.push('\n');
    write_atomic(&card_path(dir, &card.name), json.as_bytes())
}

fn find_card(dir: &Path, name: &str) -> anyhow::Result<ConceptCard> {
    let cards = read_cards(dir)?;
    let names: Vec<_> = cards.iter().map(|c| c.name.as_str()).collect();
    cards.iter().find(|c| c.name == name).cloned().with_context(|| {
        format!(
            "the library {} has no concept {name:?} (it has {})",
            dir.display(),
            names.join(", ")
        )
    })
}

/// Removes a concept from `dir`: its card first (then it is gone), then its weights. Its example
/// set, if one is kept beside it, stays.
pub fn remove_concept(dir: &Path, name: &str) -> anyhow::Result<ConceptCard> {
    finish_interrupted_rename(dir)?;
    let card = find_card(dir, name)?;
    let path = card_path(dir, name);
    std::fs::remove_file(&path).with_context(|| format!("cannot remove {}", path.display()))?;
    if let Some(weights) = &card.weights {
        std::fs::remove_file(dir.join(weights)).ok();
    }
    Ok(card)
}

/// Renames a concept in `dir`, and replaces its words when `words` is given: the weights are copied
/// to the new name after a rename record is written, the new card written (the commit: from then on the
/// old card counts as gone, see [`read_cards`]), then the old card, its weights and the record are
/// removed. A kill at any moment leaves the old concept or the new one, never both or neither.
pub fn rename_concept(
    dir: &Path,
    name: &str,
    new_name: &str,
    words: Option<Vec<String>>,
) -> anyhow::Result<ConceptCard> {
    finish_interrupted_rename(dir)?;
    let old = find_card(dir, name)?;
    let others: Vec<ConceptCard> = read_cards(dir)?.into_iter().filter(|c| c.name != name).collect();
    anyhow::ensure!(
        !others.iter().any(|c| c.name == new_name),
        "the library {} already has a concept {new_name:?}",
        dir.display()
    );
    let words = words.unwrap_or_else(|| old.words.clone());
    check_addable(&others, new_name, old.kind, &words)?;
    let mut card = old.clone();
    card.name = new_name.to_string();
    card.words = words;
    if name == new_name {
        write_card(dir, &card)?;
        return Ok(card);
    }
    // The record first (so a kill from here on is finished by the next change), then the new
    // weights (nothing names them yet), then the new card.
    crate::files::remove_stale_temps(dir);
    let record = RenameRecord {
        from: name.to_string(),
        to: new_name.to_string(),
    };
    write_atomic(&dir.join(RENAME_RECORD), record.to_json().as_bytes())?;
    let committed = (|| -> anyhow::Result<()> {
        card.weights = match &old.weights {
            Some(old_weights) => {
                let path = dir.join(old_weights);
                let bytes = std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?;
                let new_weights = srem_plan::weights_file_name(new_name);
                write_atomic(&dir.join(&new_weights), &bytes)?;
                Some(new_weights)
            }
            None => None,
        };
        write_card(dir, &card)
    })();
    // Forward when the new card is written, back when not.
    let finished = finish_interrupted_rename(dir);
    committed?;
    finished?;
    Ok(card)
}

/// The file that records a rename under way, in the library folder.
const RENAME_RECORD: &str = "renaming.json";

/// A rename under way: once the card of `to` exists, the card of `from` is stale.
struct RenameRecord {
    from: String,
    to: String,
}

impl RenameRecord {
    fn to_json(&self) -> String {
        format!("{}\n", serde_json::json!({ "from": self.from, "to": self.to }))
    }

    /// The record in `dir`, if one is there and reads as one.
    fn read(dir: &Path) -> anyhow::Result<Option<RenameRecord>> {
        let path = dir.join(RENAME_RECORD);
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(err) if err.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(err) => return Err(err).with_context(|| format!("cannot read {}", path.display())),
        };
        let value: serde_json::Value = serde_json::from_str(&text).with_context(|| format!("in {}", path.display()))?;
        let field = |key: &str| {
            value
                .get(key)
                .and_then(|v| v.as_str())
                .filter(|name| srem_plan::is_concept_name(name))
                .map(str::to_string)
                .with_context(|| format!("{}: field {key:?} is not a concept name", path.display()))
        };
        Ok(Some(RenameRecord {
            from: field("from")?,
            to: field("to")?,
        }))
    }
}

/// Ends a rename that a kill or a failure interrupted: forward when the new card was written (the
/// old card and weights go), back when it was not (the copied weights go); then the record goes.
fn finish_interrupted_rename(dir: &Path) -> anyhow::Result<()> {
    let Some(record) = RenameRecord::read(dir)? else {
        return Ok(());
    };
    let new_card = card_path(dir, &record.to);
    if new_card.is_file() {
        let new_weights = read_card_file(&new_card)?.weights;
        let old_card = card_path(dir, &record.from);
        // Killed after the old card went, its weights may be left under their usual name.
        let mut old_weights = Some(srem_plan::weights_file_name(&record.from));
        if old_card.is_file() {
            old_weights = read_card_file(&old_card)?.weights;
            std::fs::remove_file(&old_card).with_context(|| format!("cannot remove {}", old_card.display()))?;
        }
        if let Some(weights) = old_weights.filter(|w| Some(w) != new_weights.as_ref()) {
            std::fs::remove_file(dir.join(weights)).ok();
        }
    } else {
        std::fs::remove_file(dir.join(srem_plan::weights_file_name(&record.to))).ok();
    }
    let path = dir.join(RENAME_RECORD);
    std::fs::remove_file(&path).with_context(|| format!("cannot remove {}", path.display()))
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

/// The cards a change to `dir` starts from: the folder's, or the shipped library's when the folder
/// does not exist yet (it will be created holding them).
pub fn cards_for_change(dir: &Path) -> anyhow::Result<Vec<ConceptCard>> {
    if dir.exists() {
        return read_cards(dir);
    }
    SHIPPED
        .iter()
        .map(|s| ConceptCard::from_json(s.card).with_context(|| format!("in the shipped card of {:?}", s.name)))
        .collect()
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
    // A rename that was killed after its new card was written: the old card no longer counts.
    if let Some(record) = RenameRecord::read(dir)?
        && card_path(dir, &record.to).is_file()
    {
        let stale = card_path(dir, &record.from);
        paths.retain(|p| *p != stale);
    }
    paths.iter().map(|path| read_card_file(path)).collect()
}

/// One `NAME.card.json`, checked against its file name.
fn read_card_file(path: &Path) -> anyhow::Result<ConceptCard> {
    let text = crate::files::read_text(path)?;
    let card = ConceptCard::from_json(&text).with_context(|| format!("in {}", path.display()))?;
    let file = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    anyhow::ensure!(
        srem_plan::is_concept_name(&card.name) && file == format!("{}.card.json", card.name),
        "{}: the card names the concept {:?}, which does not match its file name",
        path.display(),
        card.name
    );
    if let Some(weights) = &card.weights {
        anyhow::ensure!(
            is_plain_file_name(weights),
            "{}: the weights file {weights:?} is not a plain file name",
            path.display()
        );
    }
    Ok(card)
}

/// A file name with no folder in it, and not hidden.
fn is_plain_file_name(name: &str) -> bool {
    !name.is_empty() && !name.contains('/') && !name.contains('\\') && !name.starts_with('.')
}

fn load_dir(dir: &Path) -> anyhow::Result<Library> {
    let mut concepts = Vec::new();
    for card in read_cards(dir)? {
        let weights = match &card.weights {
            Some(name) => {
                if !is_plain_file_name(name) {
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

/// `--library`, for every command that plans.
#[derive(Debug, Clone, clap::Args)]
pub(crate) struct LibraryArg {
    /// The concept library folder (default: the shipped library).
    #[arg(long)]
    library: Option<PathBuf>,
}

impl LibraryArg {
    /// The library named, or the shipped one.
    pub(crate) fn load(&self) -> anyhow::Result<Library> {
        load_library(self.library.as_deref())
    }
}
