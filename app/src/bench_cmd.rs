//! `srem bench generate` and `srem bench run`.

/// Subcommands of `srem bench`.
#[derive(Debug, clap::Subcommand)]
pub(crate) enum BenchCommand {
    /// Time the workbench server: frames streamed per second during a plan, landscape latency.
    Serve(crate::serve::bench::BenchServeArgs),
}

pub(crate) fn run(cmd: BenchCommand) -> anyhow::Result<()> {
    match cmd {
        BenchCommand::Serve(args) => crate::serve::bench::run(args),
    }
}
