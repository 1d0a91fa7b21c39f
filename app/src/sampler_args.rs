//! The sampler options that `srem plan`, `srem bench run` and `srem bench latency` share.

use srem_plan::SamplerSettings;

/// `--steps`, `--chains` and `--rounds`, each defaulting to the planner's own setting.
#[derive(Debug, clap::Args)]
pub(crate) struct SamplerArgs {
    /// Langevin steps per chain (default: the planner's).
    #[arg(long)]
    steps: Option<usize>,
    /// Chains in the batch (default: the planner's).
    #[arg(long)]
    chains: Option<usize>,
    /// Batches of chains at most, another run while no chain ends with every term holding
    /// (default: the planner's).
    #[arg(long)]
    rounds: Option<usize>,
}

impl SamplerArgs {
    /// The planner's default settings with these options applied.
    pub(crate) fn settings(&self) -> SamplerSettings {
        let defaults = SamplerSettings::default();
        SamplerSettings {
            n_steps: self.steps.unwrap_or(defaults.n_steps),
            n_chains: self.chains.unwrap_or(defaults.n_chains),
            max_rounds: self.rounds.unwrap_or(defaults.max_rounds),
            ..defaults
        }
    }
}
