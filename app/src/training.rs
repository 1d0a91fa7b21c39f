//! Training on this machine, for every command and the server's Teach mode alike: the threads a
//! run may use, a run with a progress bar on the terminal, and the wall time stamped on the card.

use std::time::Instant;

use anyhow::Context as _;
use srem_plan::ExampleSet;
use srem_train::{TrainSettings, TrainedConcept, train_concept};

/// Threads a training run may use: every core (the result does not depend on it).
pub(crate) fn train_threads() -> Option<usize> {
    std::thread::available_parallelism().ok().map(|n| n.get())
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

/// Adds the run's wall time and speed to the card's training figures.
pub(crate) fn stamp_wall_time(trained: &mut TrainedConcept, wall_s: f64) {
    if let Some(training) = trained.card.training.as_mut() {
        training.wall_time_s = Some((wall_s * 10.0).round() / 10.0);
        let steps = training.steps.unwrap_or(0) as f64;
        training.steps_per_s = Some((steps / wall_s.max(1e-9) * 10.0).round() / 10.0);
    }
}
