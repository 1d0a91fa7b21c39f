//! `srem concepts list | show NAME | remove NAME | rename NAME NEW`: the concept library from the
//! command line.

use std::path::PathBuf;

use anyhow::Context as _;
use srem_plan::ConceptCard;

use crate::library_files::{
    DEFAULT_LIBRARY_DIR, cards_for_change, ensure_library_dir, is_shipped, library_dir, read_cards, remove_concept,
    rename_concept,
};

/// `srem concepts`.
#[derive(Debug, clap::Subcommand)]
pub(crate) enum ConceptsCommand {
    /// One line per concept: name, kind, trained or not, threshold, words.
    List(LibraryArg),
    /// A concept's whole card (words, threshold, training figures) as JSON.
    Show {
        /// The concept.
        name: String,
        #[command(flatten)]
        library: LibraryArg,
    },
    /// Removes a concept (its card and weights; an example set kept beside them stays).
    Remove {
        /// The concept.
        name: String,
        #[command(flatten)]
        library: LibraryArg,
    },
    /// Renames a concept, keeping its network; `--words` replaces its words.
    Rename {
        /// The concept.
        name: String,
        /// Its new name.
        new_name: String,
        /// New words, comma-separated (default: keep the words).
        #[arg(long, value_delimiter = ',')]
        words: Option<Vec<String>>,
        #[command(flatten)]
        library: LibraryArg,
    },
}

/// The library folder a `concepts` command works on.
#[derive(Debug, clap::Args)]
pub(crate) struct LibraryArg {
    /// The library folder (default `scenes/concepts`; the shipped library when that is missing).
    #[arg(long)]
    library: Option<PathBuf>,
}

pub(crate) fn run(cmd: ConceptsCommand) -> anyhow::Result<()> {
    match cmd {
        ConceptsCommand::List(arg) => list(arg),
        ConceptsCommand::Show { name, library } => show(&name, library),
        ConceptsCommand::Remove { name, library } => {
            let dir = library_dir(library.library.as_deref());
            ensure_library_dir(&dir)?;
            let card = remove_concept(&dir, &name)?;
            eprintln!("removed {:?} from {}", card.name, dir.display());
            Ok(())
        }
        ConceptsCommand::Rename {
            name,
            new_name,
            words,
            library,
        } => {
            let dir = library_dir(library.library.as_deref());
            ensure_library_dir(&dir)?;
            let words = words.map(|w| w.into_iter().map(|s| s.trim().to_string()).collect());
            let card = rename_concept(&dir, &name, &new_name, words)?;
            eprintln!(
                "renamed {name:?} to {:?} ({}) in {}",
                card.name,
                card.words.join(", "),
                dir.display()
            );
            Ok(())
        }
    }
}

/// The cards the commands read: the folder's, or the shipped library's when the default folder is
/// missing.
fn cards(arg: &LibraryArg) -> anyhow::Result<(Vec<ConceptCard>, String)> {
    match &arg.library {
        Some(dir) => Ok((read_cards(dir)?, dir.display().to_string())),
        None => {
            let dir = PathBuf::from(DEFAULT_LIBRARY_DIR);
            let from = if dir.is_dir() {
                dir.display().to_string()
            } else {
                "the shipped library".to_string()
            };
            Ok((cards_for_change(&dir)?, from))
        }
    }
}

fn list(arg: LibraryArg) -> anyhow::Result<()> {
    let (cards, from) = cards(&arg)?;
    crate::outln!("{} concepts in {from}", cards.len());
    crate::outln!(
        "{:<14} {:<9} {:<8} {:>9}  words",
        "name",
        "kind",
        "network",
        "threshold"
    );
    for card in &cards {
        let threshold = card.threshold.map_or("-".to_string(), |t| format!("{t:.3}"));
        let network = match (&card.weights, is_shipped(&card.name)) {
            (Some(_), true) => "shipped",
            (Some(_), false) => "taught",
            (None, _) => "none",
        };
        crate::outln!(
            "{:<14} {:<9} {:<8} {:>9}  {}",
            card.name,
            card.kind.as_str(),
            network,
            threshold,
            card.words.join(", ")
        );
    }
    Ok(())
}

fn show(name: &str, arg: LibraryArg) -> anyhow::Result<()> {
    let (cards, from) = cards(&arg)?;
    let names: Vec<_> = cards.iter().map(|c| c.name.as_str()).collect();
    let card = cards
        .iter()
        .find(|c| c.name == name)
        .with_context(|| format!("{from} has no concept {name:?} (it has {})", names.join(", ")))?;
    crate::outln!("{}", card.to_json());
    Ok(())
}
