//! Carrying a plan out on the simulated UR5e: the plan's actions become one validated motion plan,
//! srem-sim runs it, and the result is docs/formats.md's `execution` object, or what the benchmark
//! scores.

use anyhow::Context as _;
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

/// How the arm knows where things are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Perception {
    /// The physics' own poses.
    State,
    /// What the top-down camera's rendered image shows, perceived.
    Render,
}

impl Perception {
    /// `state` or `render`.
    pub fn from_name(name: &str) -> Option<Perception> {
        match name {
            "state" => Some(Perception::State),
            "render" => Some(Perception::Render),
            _ => None,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Perception::State => "state",
            Perception::Render => "render",
        }
    }
}

/// Runs `actions` from Ravens' home pose, open loop, on the objects of `truth`; the motions are
/// planned from the poses in `seen` (the truth itself with `Perception::State`, the perceived
/// scene with the true ids of what it matched with `Perception::Render`). `on_frame` sees a
/// snapshot every `frame_every_n_steps` physics steps.
pub fn execute_sim(
    truth: &Scene,
    seen: &Scene,
    perception: Perception,
    actions: &[PickPlace],
    on_frame: Option<&mut dyn FnMut(&Frame)>,
    frame_every_n_steps: u64,
) -> anyhow::Result<ExecutionOutput> {
    let start = srem_robot::HOME_JOINTS;
    for a in actions {
        anyhow::ensure!(
            truth.index_of(&a.pick).is_some(),
            "the plan picks {:?}, which is no object on the table",
            a.pick
        );
    }
    let motion = srem_sim::plan_motion(seen, actions, &start)?;
    let mut sim = Simulator::new(truth, &SimConfig::default(), &start)?;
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
        perception: perception.name(),
        rounds: 1,
        execution: sim.finish(reports),
    })
}

/// What the simulator's top-down camera shows of a scene, perceived.
pub struct Perceived {
    /// The perceived scene (ids `p1`, `p2`, …).
    pub scene: Scene,
    /// Per perceived object, the id of the true object its footprint overlaps most (IoU ≥ 0.5).
    pub true_ids: Vec<Option<String>>,
}

/// Footprint IoU below which a perceived object stands for no true one.
const MATCH_IOU: f64 = 0.5;

/// Settles `truth` in the simulator, renders the top-down D415 view, perceives it, and matches
/// each perceived object to the true object under it.
pub fn perceive_rendered(truth: &Scene) -> anyhow::Result<Perceived> {
    let mut sim = Simulator::new(truth, &SimConfig::default(), &srem_robot::HOME_JOINTS)?;
    sim.settle();
    let camera = srem_sim::CameraView::Top.camera();
    let rendered = sim.render(&camera, None)?;
    let view = srem_perceive::View::Camera {
        image: &rendered.image,
        camera: &camera,
    };
    let scene = srem_perceive::perceive(&srem_perceive::GeometricDetector::default(), &view, &truth.workspace)?;
    let true_ids = scene
        .objects
        .iter()
        .map(|p| {
            truth
                .objects
                .iter()
                .map(|t| (t, p.footprint().iou(&t.footprint())))
                .filter(|(_, overlap)| *overlap >= MATCH_IOU)
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(t, _)| t.id.clone())
        })
        .collect();
    Ok(Perceived { scene, true_ids })
}

impl Perceived {
    /// The perceived scene with each matched object renamed to its true id.
    pub fn with_true_ids(&self) -> Scene {
        let mut scene = self.scene.clone();
        for (o, id) in scene.objects.iter_mut().zip(&self.true_ids) {
            if let Some(id) = id {
                o.id.clone_from(id);
            }
        }
        scene
    }

    /// `actions` planned on the perceived scene, with true ids; an action on an object that
    /// matches none is an error naming it.
    pub fn true_actions(&self, actions: &[PickPlace]) -> anyhow::Result<Vec<PickPlace>> {
        actions
            .iter()
            .map(|a| {
                let k = self
                    .scene
                    .index_of(&a.pick)
                    .with_context(|| format!("{} was not perceived", a.pick))?;
                let id = self.true_ids[k]
                    .clone()
                    .with_context(|| format!("the plan moves {}, which matches no object on the table", a.pick))?;
                Ok(PickPlace { pick: id, ..a.clone() })
            })
            .collect()
    }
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
        let output = execute_sim(before, before, Perception::State, &actions, None, 1).map_err(|e| format!("{e:#}"))?;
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
