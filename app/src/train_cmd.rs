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

/// `srem bench train`: wall time per concept and optimiser steps per second.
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
        rows.push((set.concept.clone(), set.kind.as_str(), steps, wall_s, quality));
    }
    crate::outln!(
        "{:<12} {:<9} {:>6} {:>9} {:>8} {:>8}",
        "concept",
        "kind",
        "steps",
        "wall s",
        "steps/s",
        "quality"
    );
    for (name, kind, steps, wall_s, quality) in rows {
        crate::outln!(
            "{name:<12} {kind:<9} {steps:>6} {wall_s:>9.1} {:>8.1} {:>7.0}%",
            steps as f64 / wall_s.max(1e-9),
            100.0 * quality
        );
    }
    Ok(())
}
