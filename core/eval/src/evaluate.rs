//! Scoring a planner on a benchmark suite: every episode parsed, grounded, planned and scored by
//! the oracle, as `srem bench run` reports it.

use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use srem_core::{Library, Planner, Result, ground, parse};

use crate::episode::{Split, Suite};
use crate::generate::generate;
use crate::metrics::{Score, is_physical, relation_fraction, reward};
use crate::phrasing::{Phrasing, natural_instruction};

/// How a planner scored on one suite and split.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// The suite's name.
    pub suite: String,
    /// The split's name.
    pub split: String,
    /// Episodes run.
    pub episodes: usize,
    /// Instructions the parser refused (scored 0).
    pub parse_failures: usize,
    /// Programs that did not ground (scored 0).
    pub ground_failures: usize,
    /// Planner errors (scored 0).
    pub plan_failures: usize,
    /// Task Progress, mean reward × 100.
    pub tp: f64,
    /// Task Completion, share of full rewards × 100.
    pub tc: f64,
    /// For relation suites: share of single relations that hold (the reference's partial credit) × 100.
    pub relations_held: Option<f64>,
    /// Share of layouts that are physically possible (in bounds, no overlaps but inside) × 100.
    pub physical: f64,
}

/// Parses, grounds, plans and scores every episode of a suite and split, worded as `phrasing` says.
pub fn evaluate(
    suite: Suite,
    split: Split,
    n_episodes: usize,
    seed: u64,
    planner: &dyn Planner,
    library: &Library,
    phrasing: Phrasing,
) -> Result<Row> {
    let (mut parse_failures, mut ground_failures, mut plan_failures) = (0, 0, 0);
    let mut rewards = Vec::with_capacity(n_episodes);
    let mut held = Vec::new();
    let mut n_physical = 0usize;
    for index in 0..n_episodes {
        let episode = generate(suite, split, index, seed)?;
        let instruction = match phrasing {
            Phrasing::Canonical => episode.instruction.clone(),
            Phrasing::Natural => natural_instruction(&episode.instruction, episode.seed),
        };
        let program = match parse(&instruction, library.lexicon()) {
            Ok(p) => p,
            Err(_) => {
                parse_failures += 1;
                rewards.push(0.0);
                held.push(0.0);
                continue;
            }
        };
        let goal = match ground(&program, &episode.scene) {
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
        rewards.push(reward(&episode.truth, &after)?);
        if let Some(f) = relation_fraction(&episode.truth, &after)? {
            held.push(f);
        }
        n_physical += usize::from(is_physical(&after));
    }
    let score = Score::from_rewards(&rewards);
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
