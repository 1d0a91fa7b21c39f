//! `srem bench latency`: goal-generation latency of the energy planner per instruction (parse, ground,
//! sample), p50 and p95 per suite, on generated episodes, and what the sampler did per episode:
//! batches run, chain steps evaluated (and their share of the most the settings allow), chains
//! stopped early. A benchmark, not a test: run it in a release build on a quiet machine.

use std::time::Instant;

use anyhow::Context as _;
use srem_eval::Split;
use srem_plan::{EbmPlanner, SamplerSettings};

/// Arguments of `srem bench latency`.
#[derive(Debug, clap::Args)]
pub(crate) struct LatencyArgs {
    /// Suites, comma-separated, or `all`.
    #[arg(long, default_value = "comp-one-step,comp-group,circle")]
    suite: String,
    /// Split of the episodes.
    #[arg(long, default_value = "seen-colors")]
    split: String,
    /// Episodes per suite.
    #[arg(long, default_value_t = 50)]
    episodes: usize,
    /// Run seed of the episodes.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    #[command(flatten)]
    library: crate::library_files::LibraryArg,
    #[command(flatten)]
    sampler: crate::sampler_args::SamplerArgs,
    /// Also record every frame, as the workbench does.
    #[arg(long)]
    frames: bool,
}

pub(crate) fn run(args: &LatencyArgs) -> anyhow::Result<()> {
    let suites = crate::suite_args::parse_suites(&args.suite)?;
    let split = Split::from_name(&args.split).context("in --split")?;
    let library = args.library.load()?;
    let settings = SamplerSettings {
        record_frames: args.frames,
        ..args.sampler.settings()
    };
    let planner = EbmPlanner::new(library, settings);
    crate::outln!(
        "goal generation (parse + ground + sample), {} steps × {} chains, frames {}",
        settings.n_steps,
        settings.n_chains,
        if settings.record_frames { "on" } else { "off" }
    );
    crate::outln!(
        "{:<16} {:>8} {:>9} {:>9} {:>9} {:>10} {:>8} {:>11} {:>9} {:>9}",
        "suite",
        "episodes",
        "p50 ms",
        "p95 ms",
        "mean ms",
        "satisfied",
        "batches",
        "chain steps",
        "of max",
        "stopped"
    );
    for suite in suites {
        let mut times_ms = Vec::with_capacity(args.episodes);
        let mut n_satisfied = 0usize;
        let mut work = srem_plan::SampleWork::default();
        for index in 0..args.episodes {
            let episode = srem_eval::generate(suite, split, index, args.seed)
                .with_context(|| format!("generating {} episode {index}", suite.name()))?;
            let started = Instant::now();
            let goal = srem_plan::Instruction::read(&episode.instruction, planner.library())
                .with_context(|| format!("parsing {:?}", episode.instruction))?
                .ground(&episode.scene)?;
            let mut rng = settings.rng();
            let result = planner.sample(&episode.scene, &goal, &mut rng)?;
            times_ms.push(started.elapsed().as_secs_f64() * 1e3);
            n_satisfied += usize::from(result.all_satisfied());
            work = work + result.work;
        }
        times_ms.sort_by(f64::total_cmp);
        let pick = |q: f64| {
            times_ms
                .get(((times_ms.len() as f64 - 1.0) * q).round() as usize)
                .copied()
                .unwrap_or(f64::NAN)
        };
        let mean = times_ms.iter().sum::<f64>() / times_ms.len().max(1) as f64;
        let per_episode = |v: usize| v as f64 / times_ms.len().max(1) as f64;
        crate::outln!(
            "{:<16} {:>8} {:>9.2} {:>9.2} {:>9.2} {:>9.1}% {:>8.2} {:>11.0} {:>8.1}% {:>9.2}",
            suite.name(),
            times_ms.len(),
            pick(0.5),
            pick(0.95),
            mean,
            100.0 * n_satisfied as f64 / times_ms.len().max(1) as f64,
            per_episode(work.rounds),
            per_episode(work.chain_steps),
            100.0 * work.chain_steps as f64
                / (settings.n_steps * settings.n_chains * settings.max_rounds * times_ms.len()).max(1) as f64,
            per_episode(work.chains_stopped_early),
        );
    }
    Ok(())
}
