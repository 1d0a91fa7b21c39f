//! The benchmark scenes the page's "random scene" offers: any suite and split of the generators.

use anyhow::Context as _;
use srem_plan::Scene;

/// The benchmark generators a random scene can come from, as `SUITE/SPLIT`.
pub fn random_scene_suites() -> Vec<String> {
    srem_eval::Suite::ALL
        .iter()
        .flat_map(|suite| {
            srem_eval::Split::ALL
                .iter()
                .map(move |split| format!("{}/{}", suite.name(), split.name()))
        })
        .collect()
}

/// A random scene and its instruction from the generator `SUITE/SPLIT` (or `SUITE`, seen colours).
pub fn random_scene(name: &str, seed: u64) -> anyhow::Result<(Scene, String)> {
    let (suite, split) = name
        .split_once('/')
        .unwrap_or((name, srem_eval::Split::SeenColors.name()));
    let suite = srem_eval::Suite::from_name(suite).context("in the random scene's suite")?;
    let split = srem_eval::Split::from_name(split).context("in the random scene's split")?;
    let episode = srem_eval::generate(suite, split, 0, seed)?;
    Ok((episode.scene, episode.instruction))
}
