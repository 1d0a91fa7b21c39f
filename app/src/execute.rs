//! Carrying a plan out on the simulated UR5e: the plan's actions become one validated motion plan,
//! srem-sim runs it, and the result is docs/formats.md's `execution` object, or what the benchmark
//! scores.

use serde::Serialize;
use srem_core::{Layout, PickPlace, Scene};
use srem_sim::{Execution, Frame, Hooks, PLACE_TOLERANCE_DEG, PLACE_TOLERANCE_M, SimConfig, Simulator};

/// The `execution` object of `srem plan --execute sim --json`.
#[derive(Debug, Clone, Serialize)]
pub struct ExecutionOutput {
    /// Always `sim` here.
    pub backend: &'static str,
    /// `open`: the plan's actions run once, as planned.
    #[serde(rename = "loop")]
    pub loop_kind: &'static str,
    /// `state`: the simulator's own object poses are what the plan was made from.
    pub perception: &'static str,
    /// Rounds of plan-and-execute (1 for an open loop).
    pub rounds: u32,
    /// Settle, actions, final, scene, state hash, simulated time and steps.
    #[serde(flatten)]
    pub execution: Execution,
}

/// Runs `actions` (planned on `scene`) from Ravens' home pose, open loop, with the physics' own
/// state as perception. `on_frame` sees a snapshot every `frame_every_n_steps` physics steps.
pub fn execute_sim(
    scene: &Scene,
    actions: &[PickPlace],
    on_frame: Option<&mut dyn FnMut(&Frame)>,
    frame_every_n_steps: u64,
) -> anyhow::Result<ExecutionOutput> {
    let start = srem_robot::HOME_JOINTS;
    let motion = srem_sim::plan_motion(scene, actions, &start)?;
    let mut sim = Simulator::new(scene, &SimConfig::default(), &start)?;
    sim.settle();
    let mut hooks = Hooks {
        on_frame,
        frame_every_n_steps: frame_every_n_steps.max(1),
        cancel: None,
    };
    let reports = sim.execute(&motion, actions, &mut hooks)?;
    Ok(ExecutionOutput {
        backend: "sim",
        loop_kind: "open",
        perception: "state",
        rounds: 1,
        execution: sim.finish(reports),
    })
}

/// The benchmark's executor: each planned layout carried out in srem-sim.
pub struct SimExecutor;

impl srem_eval::Executor for SimExecutor {
    fn name(&self) -> &str {
        "sim"
    }

    fn execute(&self, before: &Scene, after: &Scene) -> Result<srem_eval::Executed, String> {
        let layout = Layout {
            centers: after.centers(),
        };
        let actions = srem_core::plan_actions(before, &layout).map_err(|e| e.to_string())?;
        let output = execute_sim(before, &actions, None, 1).map_err(|e| format!("{e:#}"))?;
        Ok(executed(before, after, &output.execution))
    }
}

/// What `execution` left, for the oracle: every object of `before` at its final pose.
///
/// A moved object reached its goal when it rests on the table, upright (modulo its symmetry), and
/// within 1 cm of its planned centre; or, when it was planned inside another object (a bowl, a
/// tray), when it ended inside that object, since a container's walls decide where it comes to rest.
fn executed(before: &Scene, after: &Scene, execution: &Execution) -> srem_eval::Executed {
    let mut scene = before.clone();
    let mut off_table = Vec::new();
    for object in &mut scene.objects {
        match execution.final_objects.iter().find(|s| s.id == object.id) {
            Some(state) => {
                object.position = state.position;
                object.yaw = state.yaw;
                if !state.on_table {
                    off_table.push(object.id.clone());
                }
            }
            None => off_table.push(object.id.clone()),
        }
    }
    let goal_reached = before.objects.iter().enumerate().all(|(i, start)| {
        let planned = &after.objects[i];
        let moved = (0..2).any(|k| (planned.position[k] - start.position[k]).abs() > 1e-9);
        if !moved {
            return true;
        }
        let Some(state) = execution.final_objects.iter().find(|s| s.id == start.id) else {
            return false;
        };
        if !state.on_table || state.tilt_deg > PLACE_TOLERANCE_DEG {
            return false;
        }
        let container = (0..after.objects.len()).find(|&j| {
            j != i
                && srem_eval::relation_holds("inside", &planned.footprint(), &after.objects[j].footprint())
                    == Some(true)
        });
        match container {
            Some(j) => {
                srem_eval::relation_holds("inside", &scene.objects[i].footprint(), &scene.objects[j].footprint())
                    == Some(true)
            }
            None => {
                (state.position[0] - planned.position[0]).hypot(state.position[1] - planned.position[1])
                    <= PLACE_TOLERANCE_M
            }
        }
    });
    srem_eval::Executed {
        scene,
        off_table,
        goal_reached,
        n_actions: execution.actions.len(),
        sim_s: execution.sim_s,
        n_steps: execution.n_steps,
    }
}
