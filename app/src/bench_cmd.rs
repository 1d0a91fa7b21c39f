//! `srem bench generate`, `srem bench examples` and `srem bench run`.
//!
//! `generate` writes one pretty JSON file per episode, `DIR/SUITE-SPLIT-NNNN.episode.json`, each
//! written atomically. `examples` writes `DIR/NAME.examples.json` for every built-in concept.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use srem_core::{Library, Phrasing, Planner, Split, Suite};

/// Subcommands of `srem bench`.
#[derive(Debug, clap::Subcommand)]
pub(crate) enum BenchCommand {
    /// Time the workbench server: frames streamed per second during a plan, landscape latency.
    Serve(crate::serve::bench::BenchServeArgs),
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
    /// Suites, comma-separated, or `all`.
    #[arg(long)]
    suite: String,
    /// Splits, comma-separated, or `all`.
    #[arg(long, default_value = "all")]
    split: String,
    /// Episodes per suite and split.
    #[arg(long, default_value_t = 100)]
    episodes: usize,
    /// Run seed (the same as `generate`'s: the same episodes).
    #[arg(long, default_value_t = 0)]
    seed: u64,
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
    /// Suites, comma-separated, or `all`.
    #[arg(long)]
    suite: String,
    /// Splits, comma-separated, or `all` (seen-colors, unseen-colors, unseen-objects).
    #[arg(long, default_value = "all")]
    split: String,
    /// Episodes per suite and split.
    #[arg(long, default_value_t = 100)]
    episodes: usize,
    /// Run seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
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
        BenchCommand::Train(args) => crate::train_cmd::bench_train(args),
        BenchCommand::Generate(args) => generate(&args),
        BenchCommand::Examples(args) => examples(&args),
        BenchCommand::Run(args) => run_bench(&args),
        BenchCommand::Latency(args) => crate::latency_cmd::run(&args),
        BenchCommand::Teach(args) => crate::teach_bench::run(&args),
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

fn generate(args: &GenerateArgs) -> anyhow::Result<()> {
    let suites = parse_suites(&args.suite)?;
    let splits = parse_splits(&args.split)?;
    let mut n_written = 0usize;
    for &suite in &suites {
        for &split in &splits {
            for index in 0..args.episodes {
                let episode = srem_core::generate(suite, split, index, args.seed)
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
        let mut set = srem_core::example_set(concept, n_examples(concept), &mut rng)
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
        "initial" => Ok(Box::new(srem_core::InitialPlanner)),
        "sequential" => Ok(Box::new(srem_core::SequentialPlanner)),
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

/// One line of the table: a suite and split.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct Row {
    suite: String,
    split: String,
    episodes: usize,
    /// Instructions the parser refused (scored 0).
    parse_failures: usize,
    /// Programs that did not ground (scored 0).
    ground_failures: usize,
    /// Planner errors (scored 0).
    plan_failures: usize,
    /// Task Progress, mean reward × 100.
    tp: f64,
    /// Task Completion, share of full rewards × 100.
    tc: f64,
    /// For relation suites: share of single relations that hold (the reference's partial credit) × 100.
    relations_held: Option<f64>,
    /// Share of layouts that are physically possible (in bounds, no overlaps but inside) × 100.
    physical: f64,
}

/// Parses, grounds, plans and scores every episode of a suite and split.
pub(crate) fn evaluate(
    suite: Suite,
    split: Split,
    n_episodes: usize,
    seed: u64,
    planner: &dyn Planner,
    library: &Library,
    phrasing: Phrasing,
) -> anyhow::Result<Row> {
    let (mut parse_failures, mut ground_failures, mut plan_failures) = (0, 0, 0);
    let mut rewards = Vec::with_capacity(n_episodes);
    let mut held = Vec::new();
    let mut n_physical = 0usize;
    for index in 0..n_episodes {
        let episode = srem_core::generate(suite, split, index, seed)
            .with_context(|| format!("generating {} {} episode {index}", suite.name(), split.name()))?;
        let instruction = match phrasing {
            Phrasing::Canonical => episode.instruction.clone(),
            Phrasing::Natural => srem_core::natural_instruction(&episode.instruction, episode.seed),
        };
        let program = match srem_core::parse(&instruction, library.lexicon()) {
            Ok(p) => p,
            Err(_) => {
                parse_failures += 1;
                rewards.push(0.0);
                held.push(0.0);
                continue;
            }
        };
        let goal = match srem_core::ground(&program, &episode.scene) {
            Ok(g) => g,
            Err(_) => {
                ground_failures += 1;
                rewards.push(0.0);
                held.push(0.0);
                continue;
            }
        };
        let mut rng = ChaCha8Rng::seed_from_u64(episode.seed ^ 0x005e_ed0f_91a2);
        let layout = match planner.plan(&episode.scene, &goal, &mut rng) {
            Ok(l) if l.centers.len() == episode.scene.objects.len() => l,
            _ => {
                plan_failures += 1;
                rewards.push(0.0);
                held.push(0.0);
                continue;
            }
        };
        // Only movable objects may move, whatever the planner returned.
        let mut centers = episode.scene.centers();
        for &i in &goal.movable {
            centers[i] = layout.centers[i];
        }
        let after = episode.scene.with_centers(&centers);
        rewards.push(srem_core::reward(&episode.truth, &after)?);
        if let Some(f) = srem_core::relation_fraction(&episode.truth, &after)? {
            held.push(f);
        }
        n_physical += usize::from(srem_core::is_physical(&after));
    }
    let score = srem_core::Score::from_rewards(&rewards);
    let relations_held = (!held.is_empty()).then(|| 100.0 * held.iter().sum::<f64>() / held.len() as f64);
    Ok(Row {
        suite: suite.name().to_string(),
        split: split.name().to_string(),
        episodes: n_episodes,
        parse_failures,
        ground_failures,
        plan_failures,
        tp: score.task_progress,
        tc: score.task_completion,
        relations_held,
        physical: if n_episodes == 0 {
            0.0
        } else {
            100.0 * n_physical as f64 / n_episodes as f64
        },
    })
}

fn run_bench(args: &RunArgs) -> anyhow::Result<()> {
    let suites = parse_suites(&args.suite)?;
    let splits = parse_splits(&args.split)?;
    let library = crate::library_files::load_library(args.library.as_deref())?;
    let planner = planner_by_name(&args.planner, &library, args.sampler.settings())?;
    let phrasing = Phrasing::from_name(&args.phrasing)
        .with_context(|| format!("--phrasing {:?}: expected canonical or natural", args.phrasing))?;
    let mut rows = Vec::new();
    for &suite in &suites {
        for &split in &splits {
            rows.push(evaluate(
                suite,
                split,
                args.episodes,
                args.seed,
                planner.as_ref(),
                &library,
                phrasing,
            )?);
        }
    }
    crate::outln!(
        "planner {}, seed {}, {} episodes per suite and split, {} phrasing",
        planner.name(),
        args.seed,
        args.episodes,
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
        let body = serde_json::json!({ "planner": planner.name(), "seed": args.seed, "rows": rows });
        crate::files::write_atomic(path, serde_json::to_string_pretty(&body)?.as_bytes())?;
    }
    Ok(())
}
