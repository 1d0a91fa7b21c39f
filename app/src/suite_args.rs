//! The benchmark's episode arguments (`--suite`, `--split`, `--episodes`, `--seed`), shared by the
//! bench commands.

use anyhow::Context as _;
use srem_eval::{Split, Suite};

/// Which generated episodes a bench command runs on.
#[derive(Debug, Clone, clap::Args)]
pub(crate) struct EpisodeArgs {
    /// Suites, comma-separated, or `all`.
    #[arg(long)]
    pub(crate) suite: String,
    /// Splits, comma-separated, or `all` (seen-colors, unseen-colors, unseen-objects).
    #[arg(long, default_value = "all")]
    pub(crate) split: String,
    /// Episodes per suite and split.
    #[arg(long, default_value_t = 100)]
    pub(crate) episodes: usize,
    /// Run seed: the same seed gives the same episodes.
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,
}

impl EpisodeArgs {
    /// The suites and splits named, each once, in the order given.
    pub(crate) fn suites_and_splits(&self) -> anyhow::Result<(Vec<Suite>, Vec<Split>)> {
        Ok((parse_suites(&self.suite)?, parse_splits(&self.split)?))
    }
}

/// The suites of a `--suite` value: names (or "above"/"below"), comma-separated, or `all`.
pub(crate) fn parse_suites(text: &str) -> anyhow::Result<Vec<Suite>> {
    parse_names(text, &Suite::ALL, Suite::from_name, "suite")
}

/// The splits of a `--split` value.
pub(crate) fn parse_splits(text: &str) -> anyhow::Result<Vec<Split>> {
    parse_names(text, &Split::ALL, Split::from_name, "split")
}

/// The values a `--{option}` value names, comma-separated (each once, in the order given), or
/// every one of `all` for `all`.
fn parse_names<T: Copy + PartialEq, E: std::error::Error + Send + Sync + 'static>(
    text: &str,
    all: &[T],
    from_name: impl Fn(&str) -> Result<T, E>,
    option: &str,
) -> anyhow::Result<Vec<T>> {
    if text.trim() == "all" {
        return Ok(all.to_vec());
    }
    let mut found = Vec::new();
    for name in text.split(',').filter(|s| !s.trim().is_empty()) {
        let value = from_name(name).with_context(|| format!("in --{option}"))?;
        if !found.contains(&value) {
            found.push(value);
        }
    }
    anyhow::ensure!(!found.is_empty(), "--{option} names no {option}");
    Ok(found)
}
