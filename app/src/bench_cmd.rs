//! `srem bench generate`, `srem bench examples` and `srem bench run`.
//!
//! `generate` writes one pretty JSON file per episode, `DIR/SUITE-SPLIT-NNNN.episode.json`, each
//! written atomically. `examples` writes `DIR/NAME.examples.json` for every built-in concept.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use srem_core::{Library, Planner};
use srem_eval::Phrasing;

use crate::suite_args::EpisodeArgs;

/// Subcommands of `srem bench`.
#[derive(Debug, clap::Subcommand)]
pub(crate) enum BenchCommand {
    /// Time the workbench server: frames streamed per second during a plan, landscape latency.
    Serve(crate::serve::bench::BenchServeArgs),
    /// The workbench server under big requests and many tabs: what the caps answer, peak memory,
    /// 50 tabs planning at once, how soon a closed tab's plan frees its core.
    ServeLimits(crate::serve::stress::BenchLimitsArgs),
    /// Time training runs: wall time per concept and optimiser steps per second.
    Train(crate::train_cmd::BenchTrainArgs),
    /// Write benchmark episodes as JSON files, one per episode.
    Generate(GenerateArgs),
    /// Write the training example sets of the built-in concepts.
    Examples(ExamplesArgs),
    /// Run a planner on generated episodes and print Task Progress and Task Completion.
    Run(RunArgs),
    /// Time goal generation of the energy planner per instruction: p50 and p95 per suite.
    Latency(crate::latency_cmd::LatencyArgs),
    /// Teach concepts the library lacks from generated examples and score them composed with
    /// built-in relations.
    Teach(crate::teach_bench::TeachArgs),
}

/// Arguments of `srem bench run`.
#[derive(Debug, clap::Args)]
pub(crate) struct RunArgs {
    #[command(flatten)]
    episodes: EpisodeArgs,
    /// The planner: initial, sequential or ebm.
    #[arg(long)]
    planner: String,
    /// Also write the table as JSON to this file.
    #[arg(long)]
    json: Option<PathBuf>,
    /// The concept library folder (default: the shipped library).
    #[arg(long)]
    library: Option<PathBuf>,
    /// How instructions are worded: `canonical` (the generators' templates) or `natural` (the same
    /// requests reworded in the styles people type, seeded by the episode).
    #[arg(long, default_value = "canonical")]
    phrasing: String,
    #[command(flatten)]
    sampler: crate::sampler_args::SamplerArgs,
}

/// Arguments of `srem bench generate`.
#[derive(Debug, clap::Args)]
pub(crate) struct GenerateArgs {
    #[command(flatten)]
    episodes: EpisodeArgs,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

/// Arguments of `srem bench examples`.
#[derive(Debug, clap::Args)]
pub(crate) struct ExamplesArgs {
    /// Output folder.
    #[arg(long, default_value = "scenes/examples")]
    out: PathBuf,
    /// Seed of the draws.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Concepts to write, comma-separated (default: every built-in concept).
    #[arg(long, default_value = "left,right,behind,front,inside,circle,line")]
    concepts: String,
}

pub(crate) fn run(cmd: BenchCommand) -> anyhow::Result<()> {
    match cmd {
        BenchCommand::Serve(args) => crate::serve::bench::run(args),
        BenchCommand::ServeLimits(args) => crate::serve::stress::run(args),
        BenchCommand::Train(args) => crate::train_cmd::bench_train(args),
        BenchCommand::Generate(args) => generate(&args),
        BenchCommand::Examples(args) => examples(&args),
        BenchCommand::Run(args) => run_bench(&args),
        BenchCommand::Latency(args) => crate::latency_cmd::run(&args),
        BenchCommand::Teach(args) => crate::teach_bench::run(&args),
    }
}

fn generate(args: &GenerateArgs) -> anyhow::Result<()> {
    let (suites, splits) = args.episodes.suites_and_splits()?;
    let mut n_written = 0usize;
    for &suite in &suites {
        for &split in &splits {
            for index in 0..args.episodes.episodes {
                let episode = srem_eval::generate(suite, split, index, args.episodes.seed)
                    .with_context(|| format!("generating {} {} episode {index}", suite.name(), split.name()))?;
                let path = args
                    .out
                    .join(format!("{}-{}-{index:04}.episode.json", suite.name(), split.name()));
                crate::files::write_atomic(&path, episode.to_json().as_bytes())?;
                n_written += 1;
            }
        }
    }
    crate::outln!("wrote {n_written} episodes to {}", args.out.display());
    Ok(())
}

/// Examples per concept: ten, forty for inside (as the reference trains them).
fn n_examples(concept: &str) -> usize {
    if concept == "inside" { 40 } else { 10 }
}

fn examples(args: &ExamplesArgs) -> anyhow::Result<()> {
    let library = crate::library_files::shipped_library()?;
    for concept in args.concepts.split(',').map(str::trim).filter(|c| !c.is_empty()) {
        // One stream per concept name, so adding a concept never changes the others' files.
        let mut rng = ChaCha8Rng::seed_from_u64(args.seed ^ name_hash(concept));
        let mut set = srem_eval::example_set(concept, n_examples(concept), &mut rng)
            .with_context(|| format!("drawing the examples of {concept:?}"))?;
        if let Some(card) = library.get(concept) {
            set.words = card.card.words.clone();
        }
        let path: PathBuf = Path::new(&args.out).join(format!("{concept}.examples.json"));
        crate::files::write_atomic(&path, set.to_json().as_bytes())?;
        crate::outln!(
            "wrote {} examples of {concept} to {}",
            set.examples.len(),
            path.display()
        );
    }
    Ok(())
}

/// FNV-1a 64 of a name.
fn name_hash(name: &str) -> u64 {
    name.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The planner named `name`. The one place planners are looked up by name.
pub(crate) fn planner_by_name(
    name: &str,
    library: &Library,
    settings: srem_core::SamplerSettings,
) -> anyhow::Result<Box<dyn Planner>> {
    match name {
        "initial" => Ok(Box::new(srem_eval::InitialPlanner)),
        "sequential" => Ok(Box::new(srem_eval::SequentialPlanner)),
        // The Langevin planner over the trained concepts of `library`; frames are not needed here.
        "ebm" => {
            let settings = srem_core::SamplerSettings {
                record_frames: false,
                ..settings
            };
            Ok(Box::new(srem_core::EbmPlanner::new(library.clone(), settings)))
        }
        other => anyhow::bail!("unknown planner {other:?}; expected initial, sequential or ebm"),
    }
}

fn run_bench(args: &RunArgs) -> anyhow::Result<()> {
    let (suites, splits) = args.episodes.suites_and_splits()?;
    let library = crate::library_files::load_library(args.library.as_deref())?;
    let planner = planner_by_name(&args.planner, &library, args.sampler.settings())?;
    let phrasing = Phrasing::from_name(&args.phrasing)
        .with_context(|| format!("--phrasing {:?}: expected canonical or natural", args.phrasing))?;
    let mut rows = Vec::new();
    for &suite in &suites {
        for &split in &splits {
            rows.push(srem_eval::evaluate(
                suite,
                split,
                args.episodes.episodes,
                args.episodes.seed,
                planner.as_ref(),
                &library,
                phrasing,
            )?);
        }
    }
    crate::outln!(
        "planner {}, seed {}, {} episodes per suite and split, {} phrasing",
        planner.name(),
        args.episodes.seed,
        args.episodes.episodes,
        args.phrasing.trim()
    );
    crate::outln!(
        "{:<18} {:<15} {:>5} {:>6} {:>6} {:>6} {:>7} {:>7} {:>9} {:>9}",
        "suite",
        "split",
        "n",
        "parse",
        "ground",
        "plan",
        "TP",
        "TC",
        "rel held",
        "physical"
    );
    for r in &rows {
        let held = r.relations_held.map_or_else(|| "-".to_string(), |h| format!("{h:.1}"));
        crate::outln!(
            "{:<18} {:<15} {:>5} {:>6} {:>6} {:>6} {:>7.1} {:>7.1} {:>9} {:>9.1}",
            r.suite,
            r.split,
            r.episodes,
            r.parse_failures,
            r.ground_failures,
            r.plan_failures,
            r.tp,
            r.tc,
            held,
            r.physical
        );
    }
    crate::outln!(
        "parse/ground/plan: episodes that failed there (scored 0); rel held: share of single relations that hold"
    );
    if let Some(path) = &args.json {
        let body = serde_json::json!({ "planner": planner.name(), "seed": args.episodes.seed, "rows": rows });
        crate::files::write_atomic(path, serde_json::to_string_pretty(&body)?.as_bytes())?;
    }
    Ok(())
}
