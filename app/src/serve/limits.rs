//! Every cap the server puts on what one request may ask, in one place, and the checks that apply
//! them. Each refusal names its limit and the value asked for; the planner's own limits (shape
//! members, relation pairs, terms, trajectory memory) are `srem_plan::SamplerSettings::check_limits`.
//!
//! Together they bound one request's memory (a scene of `MAX_SCENE_OBJECTS`, a trajectory of
//! `srem_plan::MAX_TRAJECTORY_VALUES`) and, with the planner's checks inside a step, keep a running
//! job's answer to a cancel within a few tens of milliseconds.

use anyhow::Context as _;
use srem_plan::{ExampleSet, Goal, Scene};

/// Objects of one scene (set, opened, saved, or sent with a concept landscape).
pub const MAX_SCENE_OBJECTS: usize = 64;
/// Objects one plan may move.
pub const MAX_MOVABLE_OBJECTS: usize = 32;
/// Longest text message the server reads; a longer one gets an `error` reply, the socket stays up.
pub const MAX_MESSAGE_BYTES: usize = 1 << 20;
/// The WebSocket frame and message limit: above `MAX_MESSAGE_BYTES`, so a message a little too
/// long is read and answered with an error; a longer one closes the connection.
pub const SOCKET_MESSAGE_BYTES: usize = 4 << 20;
/// How many examples an example set taught from the page may have, to be trained or saved; the
/// page learns the rule from `welcome` and checks it before sending.
pub const EXAMPLES: std::ops::RangeInclusive<usize> = 3..=20;
/// Objects of one example's scene.
pub const MAX_EXAMPLE_OBJECTS: usize = 16;
/// Members of one shape example: training evaluates every negative's attention each Langevin step.
pub const MAX_EXAMPLE_MEMBERS: usize = 12;
/// Optimiser steps of one training run.
pub const MAX_TRAIN_STEPS: usize = 20_000;
/// Trainings running at once across every tab; the others queue.
pub const MAX_TRAININGS: usize = 1;
/// Executions in the simulator running at once across every tab; the others queue. An execution
/// is paced to the wall clock and asleep most of the time, so more run than there are cores.
pub const MAX_EXECUTIONS: usize = 4;
/// Recordings (`.rrd`) made at once across every tab; the others queue.
pub const MAX_RECORDINGS: usize = 1;

/// `value` over `limit`: the error (the core's `Limit`, as the planner's own limits give it) names
/// the limit.
fn check(what: &str, value: usize, limit: usize, name: &'static str) -> anyhow::Result<()> {
    Ok(srem_plan::Error::check_limit(what, value, limit, name)?)
}

/// A scene the server will hold.
pub fn check_scene(scene: &Scene) -> anyhow::Result<()> {
    check(
        "objects in the scene",
        scene.objects.len(),
        MAX_SCENE_OBJECTS,
        "MAX_SCENE_OBJECTS",
    )
}

/// A goal the server will plan or draw a landscape of, with the sampler settings it will use.
pub fn check_goal(goal: &Goal, sampler: &srem_plan::SamplerSettings) -> anyhow::Result<()> {
    check(
        "objects the plan moves",
        goal.movable.len(),
        MAX_MOVABLE_OBJECTS,
        "MAX_MOVABLE_OBJECTS",
    )?;
    sampler.check_limits(goal).context("the plan is too large")
}

/// An example set the server will train on or save.
pub fn check_example_set(set: &ExampleSet) -> anyhow::Result<()> {
    anyhow::ensure!(
        EXAMPLES.contains(&set.examples.len()),
        "examples: {} examples; give {} to {}",
        set.examples.len(),
        EXAMPLES.start(),
        EXAMPLES.end()
    );
    for (i, example) in set.examples.iter().enumerate() {
        check(
            &format!("examples[{i}]: objects in its scene"),
            example.scene.objects.len(),
            MAX_EXAMPLE_OBJECTS,
            "MAX_EXAMPLE_OBJECTS",
        )?;
        check(
            &format!("examples[{i}]: members"),
            example.members.len(),
            MAX_EXAMPLE_MEMBERS,
            "MAX_EXAMPLE_MEMBERS",
        )?;
    }
    Ok(())
}

/// Optimiser steps asked of a training run.
pub fn check_train_steps(steps: usize) -> anyhow::Result<()> {
    anyhow::ensure!(steps >= 1, "steps: {steps} is below 1");
    check("steps", steps, MAX_TRAIN_STEPS, "MAX_TRAIN_STEPS")
}
