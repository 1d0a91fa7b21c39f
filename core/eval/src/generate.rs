//! Benchmark episodes from their suite, split, index and run seed.

use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;

use srem_plan::{Error, Result, Scene};

use crate::draft::{Task, finish};
use crate::episode::{Episode, Split, Suite, episode_seed};

/// Attempts per episode; each failed placement restarts the episode (as the reference resamples).
const N_ATTEMPTS: usize = 500;

/// Generates episode `index` of `suite` in `split` under the run seed `seed`; the same arguments
/// give the same episode, bit for bit.
pub fn generate(suite: Suite, split: Split, index: usize, seed: u64) -> Result<Episode> {
    let episode_seed = episode_seed(suite, split, index, seed);
    let mut rng = ChaCha8Rng::seed_from_u64(episode_seed);
    let task = generate_task(suite, split, &mut rng)?;
    Ok(Episode {
        suite,
        split,
        index,
        seed: episode_seed,
        scene: task.scene,
        instruction: task.instruction,
        truth: task.truth,
        movable: task.movable,
        witness: task.witness,
    })
}

/// Draws a task of `suite` in `split`, restarting until every placement succeeds and the checks
/// pass: the witness scores 1, is physically valid, and (where the reference requires it) the
/// start does not already satisfy the goal.
pub(crate) fn generate_task(suite: Suite, split: Split, rng: &mut ChaCha8Rng) -> Result<Task> {
    for _ in 0..N_ATTEMPTS {
        let draft = match suite {
            Suite::Left => crate::relations::single("left", split, rng),
            Suite::Right => crate::relations::single("right", split, rng),
            Suite::Behind => crate::relations::single("behind", split, rng),
            Suite::Front => crate::relations::single("front", split, rng),
            Suite::CompOneStep => crate::relations::comp_one_step(split, rng),
            Suite::CompGroup => crate::relations::comp_group(split, rng),
            Suite::Circle => crate::shapes::circle(split, rng),
            Suite::Line => crate::shapes::line(split, rng),
            Suite::PutBlockInBowl => crate::shapes::put_block_in_bowl(split, rng),
        };
        let Some(draft) = draft else { continue };
        let task = finish(draft, rng);
        if is_sound(suite, &task) {
            return Ok(task);
        }
    }
    Err(Error::invalid(format!(
        "could not generate a feasible {} episode in {} attempts",
        suite.name(),
        N_ATTEMPTS
    )))
}

fn is_sound(suite: Suite, task: &Task) -> bool {
    if task.scene.validate().is_err() {
        return false;
    }
    let goal_scene = task.scene.with_centers(&task.witness.centers);
    if goal_scene.validate().is_err() || !crate::metrics::is_physical(&goal_scene) {
        return false;
    }
    if !crate::metrics::is_physical(&task.scene) {
        return false;
    }
    let full = |scene: &Scene| crate::metrics::reward(&task.truth, scene).is_ok_and(|r| r >= 1.0);
    if !full(&goal_scene) {
        return false;
    }
    let start_must_fail = matches!(
        suite,
        Suite::Left | Suite::Right | Suite::Behind | Suite::Front | Suite::CompOneStep | Suite::PutBlockInBowl
    );
    !(start_must_fail && full(&task.scene))
}
