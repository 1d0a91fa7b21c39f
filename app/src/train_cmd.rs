//! `srem train`: a concept trained from an example set into the library, with a progress bar.
//!
//! Nothing is written until training has finished; then the weights and the card are written
//! atomically, so a failed or interrupted run leaves the library exactly as it was.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use srem_plan::ExampleSet;
use srem_train::TrainSettings;

use crate::files::read_text;
use crate::library_files::{cards_for_change, check_addable, library_dir, write_concept};
use crate::training::{stamp_wall_time, train_threads, train_with_bar};

/// Arguments of `srem train`.
#[derive(Debug, clap::Args)]
pub(crate) struct TrainArgs {
    /// The example set (`*.examples.json`, version 1).
    #[arg(long)]
    examples: PathBuf,
    /// The library folder to train into (default `scenes/concepts`, created holding the shipped
    /// library when missing).
    #[arg(long)]
    library: Option<PathBuf>,
    /// Seed of every random draw of the run.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Optimiser steps (default: the kind's own).
    #[arg(long)]
    steps: Option<usize>,
    /// Adam's learning rate (default: the kind's own, 3e-4 for relations, 3e-3 for shapes).
    #[arg(long)]
    learning_rate: Option<f64>,
}

/// Reads and validates an example set file.
pub(crate) fn read_examples(path: &Path) -> anyhow::Result<ExampleSet> {
    let text = read_text(path)?;
    ExampleSet::from_json(&text).with_context(|| format!("in {}", path.display()))
}

pub(crate) fn run(args: TrainArgs) -> anyhow::Result<()> {
    let set = read_examples(&args.examples)?;
    let dir = library_dir(args.library.as_deref());
    let cards = cards_for_change(&dir)?;
    check_addable(&cards, &set.concept, set.kind, &set.words).with_context(|| format!("in {}", dir.display()))?;
    if let Some(lr) = args.learning_rate {
        anyhow::ensure!(
            lr.is_finite() && lr > 0.0 && lr < 1.0,
            "--learning-rate {lr}: expected a value in (0, 1)"
        );
    }
    let settings = TrainSettings {
        seed: args.seed,
        n_steps: args.steps,
        learning_rate: args.learning_rate,
        threads: train_threads(),
        ..TrainSettings::default()
    };
    let (mut trained, wall_s) = train_with_bar(&set, &settings)?;
    stamp_wall_time(&mut trained, wall_s);
    write_concept(&dir, &trained)?;
    eprintln!(
        "trained {:?} in {:.1} s: threshold {:.3}, written to {}",
        set.concept,
        wall_s,
        trained.card.threshold.unwrap_or(f32::NAN),
        dir.display()
    );
    Ok(())
}

/// Arguments of `srem bench train`.
#[derive(Debug, clap::Args)]
pub(crate) struct BenchTrainArgs {
    /// Example sets to time, one training run each (nothing is written).
    #[arg(long, required = true, num_args = 1..)]
    examples: Vec<PathBuf>,
    /// Seed of the runs.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Optimiser steps (default: the kind's own).
    #[arg(long)]
    steps: Option<usize>,
}

/// One concept's line of `srem bench train`.
struct Row {
    name: String,
    kind: &'static str,
    /// Optimiser steps run (a run has no early stop).
    steps: u64,
    /// Positives (and negatives) per step.
    batch: u64,
    /// Langevin steps per refined negative.
    langevin_steps: u64,
    wall_s: f64,
    quality: f64,
}

/// `srem bench train`: per concept what the run did (optimiser steps, batch, Langevin steps per
/// negative, and the threads they ran on) beside its wall time and optimiser steps per second.
pub(crate) fn bench_train(args: BenchTrainArgs) -> anyhow::Result<()> {
    let mut rows = Vec::new();
    for path in &args.examples {
        let set = read_examples(path)?;
        let settings = TrainSettings {
            seed: args.seed,
            n_steps: args.steps,
            threads: train_threads(),
            ..TrainSettings::default()
        };
        let (trained, wall_s) = train_with_bar(&set, &settings)?;
        let training = trained.card.training.unwrap_or_default();
        let steps = training.steps.unwrap_or(0);
        let quality = training.sample_quality.unwrap_or(f64::NAN);
        let hyper = |name: &str| {
            training
                .other
                .get("hyper")
                .and_then(|h| h.get(name))
                .and_then(serde_json::Value::as_u64)
                .unwrap_or(0)
        };
        rows.push(Row {
            name: set.concept.clone(),
            kind: set.kind.as_str(),
            steps,
            batch: hyper("batch_size"),
            langevin_steps: hyper("langevin_steps"),
            wall_s,
            quality,
        });
    }
    let threads = train_threads().unwrap_or(1);
    crate::outln!("threads for the Langevin negatives: {threads}");
    crate::outln!(
        "{:<12} {:<9} {:>6} {:>6} {:>9} {:>9} {:>8} {:>8}",
        "concept",
        "kind",
        "steps",
        "batch",
        "langevin",
        "wall s",
        "steps/s",
        "quality"
    );
    for r in rows {
        crate::outln!(
            "{:<12} {:<9} {:>6} {:>6} {:>9} {:>9.1} {:>8.1} {:>7.0}%",
            r.name,
            r.kind,
            r.steps,
            r.batch,
            r.langevin_steps,
            r.wall_s,
            r.steps as f64 / r.wall_s.max(1e-9),
            100.0 * r.quality
        );
    }
    Ok(())
}
