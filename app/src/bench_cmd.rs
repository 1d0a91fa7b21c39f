//! `srem bench generate` and `srem bench run`.

/// Subcommands of `srem bench`.
#[derive(Debug, clap::Subcommand)]
pub(crate) enum BenchCommand {
    /// Time the workbench server: frames streamed per second during a plan, landscape latency.
    Serve(crate::serve::bench::BenchServeArgs),
    /// Time training runs: wall time per concept and optimiser steps per second.
    Train(crate::train_cmd::BenchTrainArgs),
}

pub(crate) fn run(cmd: BenchCommand) -> anyhow::Result<()> {
    match cmd {
        BenchCommand::Serve(args) => crate::serve::bench::run(args),
        BenchCommand::Train(args) => crate::train_cmd::bench_train(args),
    }
}
