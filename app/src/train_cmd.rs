//! `srem train`: a concept trained from an example set into the library, with a progress bar.
//!
//! Nothing is written until training has finished; then the weights and the card are written
//! atomically, so a failed or interrupted run leaves the library exactly as it was.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use srem_core::ExampleSet;
use srem_train::{TrainSettings, TrainedConcept, train_concept};

use crate::files::read_text;
use crate::library_files::{cards_for_change, check_addable, library_dir, write_concept};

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

/// Trains with a progress bar on the terminal; returns the concept and the wall time in seconds.
pub(crate) fn train_with_bar(set: &ExampleSet, settings: &TrainSettings) -> anyhow::Result<(TrainedConcept, f64)> {
    let bar = indicatif::ProgressBar::new(1);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {elapsed} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix(format!("training {}", set.concept));
    let start = Instant::now();
    let result = train_concept(set, settings, &mut |p| {
        bar.set_length(p.n_steps as u64);
        bar.set_position(p.step as u64);
        if p.step % 10 == 0 || p.step == p.n_steps {
            bar.set_message(format!(
                "loss {:+.3}  E+ {:+.3}  E- {:+.3}  samples like the examples {:.0}%",
                p.loss,
                p.energy_positive,
                p.energy_negative,
                100.0 * p.sample_quality
            ));
        }
        true
    });
    bar.finish();
    let trained = result.with_context(|| format!("training {:?} failed", set.concept))?;
    Ok((trained, start.elapsed().as_secs_f64()))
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

/// Adds the run's wall time and speed to the card's training figures.
pub(crate) fn stamp_wall_time(trained: &mut TrainedConcept, wall_s: f64) {
    if let Some(training) = trained.card.training.as_mut() {
        training.wall_time_s = Some((wall_s * 10.0).round() / 10.0);
        let steps = training.steps.unwrap_or(0) as f64;
        training.steps_per_s = Some((steps / wall_s.max(1e-9) * 10.0).round() / 10.0);
    }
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

/// Threads a training run may use: every core (the result does not depend on it).
pub(crate) fn train_threads() -> Option<usize> {
    std::thread::available_parallelism().ok().map(|n| n.get())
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
