//! The benchmark's side of execution: `SimExecutor` carries each planned layout out in srem-sim
//! (open or closed loop) and scores nothing itself, handing the oracle what the arm left on the
//! table; `RenderPerceiver` is the benchmark's camera. The only module of the package that sees
//! srem-eval: the loop itself never reads the oracle.

use srem_plan::{Layout, Scene};
use srem_sim::{ObjectState, PLACE_TOLERANCE_DEG, PLACE_TOLERANCE_M};

use crate::check::GoalTerms;
use crate::perceived::perceive_rendered;
use crate::run::{ExecuteRequest, ExecutionOutput, execute_sim};
use crate::settings::{ClosedLoop, Loop, Perception};

/// The benchmark's executor: each planned layout carried out in srem-sim, open or closed loop.
pub struct SimExecutor {
    /// Open or closed loop.
    pub loop_kind: Loop,
    /// The closed loop's done IoU and retry rounds (an open loop reads neither).
    pub closed_loop: ClosedLoop,
    /// Where the motions (and the closed loop's second look) take the objects' poses from.
    pub perception: Perception,
}

/// The benchmark's camera: the simulator's top-down view, perceived, each object matched to the
/// true one under it.
pub struct RenderPerceiver;

impl srem_eval::Perceiver for RenderPerceiver {
    fn perceive(&self, scene: &Scene) -> Result<srem_eval::Seen, String> {
        let perceived = perceive_rendered(scene).map_err(|e| e.with_causes())?;
        Ok(srem_eval::Seen {
            scene: perceived.scene,
            true_ids: perceived.true_ids,
        })
    }
}

impl srem_eval::Executor for SimExecutor {
    fn name(&self) -> &str {
        match self.loop_kind {
            Loop::Open => "sim",
            Loop::Closed => "sim, closed loop",
        }
    }

    fn execute(
        &self,
        before: &Scene,
        after: &Scene,
        terms: Option<&srem_eval::GoalTerms>,
    ) -> Result<srem_eval::Executed, String> {
        let layout = Layout {
            centers: after.centers(),
        };
        let actions = srem_plan::plan_actions(before, &layout).map_err(|e| e.to_string())?;
        let seen = match self.perception {
            Perception::State => before.clone(),
            Perception::Render => perceive_rendered(before).map_err(|e| e.with_causes())?.with_true_ids(),
        };
        let request = ExecuteRequest {
            truth: before,
            seen: &seen,
            perception: self.perception,
            actions: &actions,
            loop_kind: self.loop_kind,
            closed_loop: self.closed_loop,
            goal: after,
            terms: terms.map(|t| GoalTerms {
                goal: &t.goal,
                models: &t.models,
            }),
        };
        let output = execute_sim(&request, None, 1).map_err(|e| e.with_causes())?;
        Ok(executed(before, after, &output))
    }
}

/// Every object of `before` at its pose in `states`, and the ids of those off the table (or
/// missing from `states`).
fn at_rest(before: &Scene, states: &[ObjectState]) -> (Scene, Vec<String>) {
    let mut scene = before.clone();
    let mut off_table = Vec::new();
    for object in &mut scene.objects {
        match states.iter().find(|s| s.id == object.id) {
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
    (scene, off_table)
}

/// What `output` left, for the oracle: every object of `before` at its final pose, and for a
/// closed loop the table at its first look with what the loop judged of it.
///
/// A moved object reached its goal when it rests on the table, upright (modulo its symmetry), and
/// within 1 cm of its planned centre; or, when it was planned inside another object (a bowl, a
/// tray), when it ended inside that object, since a container's walls decide where it comes to rest.
fn executed(before: &Scene, after: &Scene, output: &ExecutionOutput) -> srem_eval::Executed {
    let execution = &output.execution;
    let (scene, off_table) = at_rest(before, &execution.final_objects);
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
    let first_check = output.checks.first().map(|check| {
        let (scene, off_table) = at_rest(before, &check.objects);
        srem_eval::LoopCheck {
            scene,
            off_table,
            failure_detected: check.failure_detected(),
        }
    });
    srem_eval::Executed {
        scene,
        off_table,
        goal_reached,
        n_actions: execution.actions.len(),
        n_retry_actions: execution.actions.iter().filter(|a| a.round > 1).count(),
        n_rounds: output.rounds,
        first_check,
        sim_s: execution.sim_s,
        n_steps: execution.n_steps,
    }
}
