//! `srem plan`: a goal layout and pick-and-place actions, as DESIGN.md's contract gives them.

/// Arguments of `srem plan`.
#[derive(Debug, clap::Args)]
pub(crate) struct PlanArgs {
    /// Print JSON.
    #[arg(long)]
    pub(crate) json: bool,
}

pub(crate) fn run(_args: PlanArgs) -> anyhow::Result<()> {
    anyhow::bail!("`srem plan` is not written yet")
}
