//! The simulator's benchmark: physics steps per second with the arm moving and without, and the
//! wall time of one pick-and-place. Wall clock is read here only to measure, never to simulate.

use std::time::Instant;

use serde::{Deserialize, Serialize};
use srem_plan::{PickPlace, Place, Scene};
use srem_robot::{HOME_JOINTS, motion_for};

use crate::config::SimConfig;
use crate::error::SimError;
use crate::executor::{Hooks, Simulator};

/// What [`bench_sim`] measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimBench {
    /// Physics steps per second of wall time while the arm carries out the pick-and-place.
    pub steps_per_s_arm_moving: f64,
    /// Physics steps per second with the arm parked and the scene at rest.
    pub steps_per_s_idle: f64,
    /// Wall time of the whole pick-and-place (settling included), seconds.
    pub pick_place_wall_s: f64,
    /// Simulated time of the pick-and-place, seconds.
    pub pick_place_sim_s: f64,
    /// Physics steps of the pick-and-place.
    pub pick_place_steps: u64,
    /// How the pick-and-place ended (`placed` when all went well).
    pub outcome: crate::report::Outcome,
    /// Drift of the scene while it settled before the action, metres.
    pub settle_drift_m: f64,
}

/// Moves `pick` of `scene` to `to_xy` (same yaw) once and measures; then steps the settled scene
/// with the arm parked for `idle_steps` steps.
pub fn bench_sim(scene: &Scene, pick: &str, to_xy: [f64; 2], idle_steps: u64) -> Result<SimBench, SimError> {
    let object = scene
        .objects
        .iter()
        .find(|o| o.id == pick)
        .ok_or_else(|| SimError::UnknownObject { id: pick.into() })?;
    let actions = vec![PickPlace {
        pick: pick.into(),
        place: Place {
            position: [to_xy[0], to_xy[1], object.position[2]],
            yaw: object.yaw,
        },
        temporary: false,
    }];
    let plan = motion_for(scene, &actions, &HOME_JOINTS).map_err(|e| SimError::Plan { message: e.to_string() })?;
    let config = SimConfig::default();
    let started = Instant::now();
    let mut sim = Simulator::new(scene, &config, &HOME_JOINTS)?;
    let settle = sim.settle();
    let steps_before = sim.n_steps();
    let moving_started = Instant::now();
    let reports = sim.execute(&plan, &actions, &mut Hooks::default())?;
    let moving_wall_s = moving_started.elapsed().as_secs_f64();
    let pick_place_wall_s = started.elapsed().as_secs_f64();
    let moving_steps = sim.n_steps() - steps_before;
    let idle_started = Instant::now();
    sim.idle(idle_steps);
    let idle_wall_s = idle_started.elapsed().as_secs_f64();
    let outcome = reports
        .first()
        .map_or(crate::report::Outcome::Unreachable, |r| r.outcome);
    Ok(SimBench {
        steps_per_s_arm_moving: moving_steps as f64 / moving_wall_s.max(1e-9),
        steps_per_s_idle: idle_steps as f64 / idle_wall_s.max(1e-9),
        pick_place_wall_s,
        pick_place_sim_s: moving_steps as f64 * crate::config::DT_S,
        pick_place_steps: moving_steps,
        outcome,
        settle_drift_m: settle.drift_m,
    })
}
