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
    if text.trim() == "all" {
        return Ok(Suite::ALL.to_vec());
    }
    let mut suites = Vec::new();
    for name in text.split(',').filter(|s| !s.trim().is_empty()) {
        let suite = Suite::from_name(name).context("in --suite")?;
        if !suites.contains(&suite) {
            suites.push(suite);
        }
    }
    anyhow::ensure!(!suites.is_empty(), "--suite names no suite");
    Ok(suites)
}

/// The splits of a `--split` value.
pub(crate) fn parse_splits(text: &str) -> anyhow::Result<Vec<Split>> {
    if text.trim() == "all" {
        return Ok(Split::ALL.to_vec());
    }
    let mut splits = Vec::new();
    for name in text.split(',').filter(|s| !s.trim().is_empty()) {
        let split = Split::from_name(name).context("in --split")?;
        if !splits.contains(&split) {
            splits.push(split);
        }
    }
    anyhow::ensure!(!splits.is_empty(), "--split names no split");
    Ok(splits)
}
