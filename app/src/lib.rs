//! `srem`: the command line, the web server and the file handling of SREM Workbench.
//!
//! Everything that touches files, sockets, threads or the terminal lives here; the planning itself
//! is `srem-plan`.

pub mod arm_cmd;
pub mod cli;
#[cfg(feature = "rerun")]
mod colors;
pub mod errors;
pub mod files;
pub mod images;
pub mod library_files;
#[cfg(feature = "rerun")]
pub mod record;
#[cfg(feature = "rerun")]
pub mod record_execution;
#[cfg(feature = "rerun")]
mod record_stream;
pub mod serve;
pub mod teach_bench;
pub mod ws_client;

mod bench_cmd;
mod concepts_cmd;
mod latency_cmd;
mod parse_cmd;
mod perceive_cmd;
mod plan_cmd;
mod sampler_args;
mod soak_cmd;
mod soak_tab;
mod suite_args;
mod train_cmd;
mod training;

/// Reads, grounds and plans `instruction` in `scene`, neither stopped nor watched: `srem plan`'s
/// planning (docs/formats.md's `plan` contract) through the core's one door,
/// [`srem_plan::plan_instruction`], with the command line's error context.
pub fn plan(
    scene: &srem_plan::Scene,
    instruction: &str,
    library: srem_plan::Library,
    settings: srem_plan::SamplerSettings,
) -> anyhow::Result<srem_plan::Planned> {
    use anyhow::Context as _;
    let grounded = srem_plan::Instruction::read(instruction, &library)?.grounded(scene)?;
    grounded
        .plan(scene, &library, &settings, &|| false, &mut srem_plan::NoFrames)
        .context("while planning the goal layout")?
        .context("the planner was stopped")
}
