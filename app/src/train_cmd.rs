//! `srem train`: a concept trained from an example set into the library.

/// Arguments of `srem train`.
#[derive(Debug, clap::Args)]
pub(crate) struct TrainArgs {}

pub(crate) fn run(_args: TrainArgs) -> anyhow::Result<()> {
    anyhow::bail!("`srem train` is not written yet")
}
