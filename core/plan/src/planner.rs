//! The planner interface: a goal layout for a grounded goal. Benchmarks run any planner.

use rand_chacha::ChaCha8Rng;

use crate::error::Result;
use crate::goal::{Goal, Layout};
use crate::scene::Scene;

/// Chooses goal positions for the movable objects of a goal.
pub trait Planner {
    /// A short name, as `--planner` takes it.
    fn name(&self) -> &str;

    /// A layout of every object of `scene`; objects outside `goal.movable` keep their centres.
    fn plan(&self, scene: &Scene, goal: &Goal, rng: &mut ChaCha8Rng) -> Result<Layout>;
}
