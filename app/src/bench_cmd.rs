//! `srem bench generate` and `srem bench run`.

/// Subcommands of `srem bench`.
#[derive(Debug, clap::Subcommand)]
pub(crate) enum BenchCommand {}

pub(crate) fn run(cmd: BenchCommand) -> anyhow::Result<()> {
    match cmd {}
}
