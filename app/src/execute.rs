//! Carrying a plan out on the simulated UR5e: the plan's actions become one validated motion plan,
//! srem-sim runs it, and the result is docs/formats.md's `execution` object, or what the benchmark
//! scores.

use anyhow::Context as _;
use serde::Serialize;
use srem_core::{Layout, PickPlace, Scene};
use srem_sim::{ActionReport, Execution, Frame, Hooks, PLACE_TOLERANCE_DEG, PLACE_TOLERANCE_M, SimConfig, Simulator};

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
    /// What the rendered top-down heightmap shows, perceived.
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

/// Open loop, or the paper's closed loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Loop {
    /// The planned actions run once.
    Open,
    /// After the actions, look again: an object whose seen footprint overlaps its goal footprint
    /// by less than `done_iou` (IoU) is picked and placed at its goal again, for at most
    /// `max_retry_rounds` more rounds. A knocked object that was not to move counts too: its goal
    /// is where it was.
    Closed {
        /// IoU of the seen footprint with the goal footprint at which an object is done.
        done_iou: f64,
        /// Rounds of retries after the first.
        max_retry_rounds: u32,
    },
}

impl Loop {
    /// The paper's loop with a 0.5 IoU and two retry rounds.
    pub const CLOSED: Loop = Loop::Closed {
        done_iou: 0.5,
        max_retry_rounds: 2,
    };

    fn name(self) -> &'static str {
        match self {
            Loop::Open => "open",
            Loop::Closed { .. } => "closed",
        }
    }
}

/// What to carry out: the true scene, the scene the motions are planned from, the actions, and
/// for a closed loop the goal every object should end at.
pub struct ExecuteRequest<'a> {
    /// The objects as they really are (the simulator loads these).
    pub truth: &'a Scene,
    /// The poses the first round's motions are planned from: `truth` itself with
    /// `Perception::State`, the perceived scene with true ids with `Perception::Render`.
    pub seen: &'a Scene,
    /// How the arm knows where things are, in every round.
    pub perception: Perception,
    /// The planned pick-and-places, on true ids.
    pub actions: &'a [PickPlace],
    /// Open or closed loop.
    pub loop_kind: Loop,
    /// Where every object should end (by true id): the plan's goal. Only the closed loop reads it.
    pub goal: &'a Scene,
}

/// Runs the request from Ravens' home pose. `on_frame` sees a snapshot every
/// `frame_every_n_steps` physics steps.
pub fn execute_sim(
    request: &ExecuteRequest<'_>,
    on_frame: Option<&mut dyn FnMut(&Frame)>,
    frame_every_n_steps: u64,
) -> anyhow::Result<ExecutionOutput> {
    let mut watch = Watch {
        on_frame,
        frame_every_n_steps,
        ..Watch::default()
    };
    execute_sim_watched(request, &mut watch)
}

/// Told that a closed-loop round starts: its number and its retries.
pub type RoundSink<'a> = &'a mut dyn FnMut(u32, &[PickPlace]);

/// What a caller watching an execution is told, and how it stops one; every part optional.
#[derive(Default)]
pub struct Watch<'a> {
    /// A snapshot every `frame_every_n_steps` physics steps.
    pub on_frame: Option<&'a mut dyn FnMut(&Frame)>,
    /// Physics steps between two frames (at least 1).
    pub frame_every_n_steps: u64,
    /// Each action's report as soon as it is known, with its place in the whole run and its round.
    pub on_action: Option<&'a mut dyn FnMut(&ActionReport)>,
    /// A closed-loop round is about to run (round 2 onwards): its number and its retries.
    pub on_round: Option<RoundSink<'a>>,
    /// Asked every physics step; `true` stops the arm where it is (`SimError::Cancelled`).
    pub cancel: Option<&'a dyn Fn() -> bool>,
}

/// As [`execute_sim`], with everything `watch` asks for.
pub fn execute_sim_watched(request: &ExecuteRequest<'_>, watch: &mut Watch<'_>) -> anyhow::Result<ExecutionOutput> {
    let start = srem_robot::HOME_JOINTS;
    for a in request.actions {
        anyhow::ensure!(
            request.truth.index_of(&a.pick).is_some(),
            "the plan picks {:?}, which is no object on the table",
            a.pick
        );
    }
    let motion = srem_sim::plan_motion(request.seen, request.actions, &start)?;
    let mut sim = Simulator::new(request.truth, &SimConfig::default(), &start)?;
    sim.settle();
    let mut reports = run_round(&mut sim, &motion, request.actions, 1, 0, watch)?;
    let mut rounds = 1;
    if let Loop::Closed {
        done_iou,
        max_retry_rounds,
    } = request.loop_kind
    {
        for round in 2..=1 + max_retry_rounds {
            let seen = look(&sim, request.truth, request.perception)?;
            let retries = misses(&seen, request.goal, done_iou);
            if retries.is_empty() {
                break;
            }
            let motion = match srem_sim::plan_motion(&seen, &retries, &sim.joints()) {
                Ok(m) => m,
                // Nothing the robot model can reach: the loop ends where it is.
                Err(_) => break,
            };
            if let Some(tell) = watch.on_round.as_mut() {
                tell(round, &retries);
            }
            let first = reports.len();
            reports.extend(run_round(&mut sim, &motion, &retries, round, first, watch)?);
            rounds = round;
        }
    }
    Ok(ExecutionOutput {
        backend: "sim",
        loop_kind: request.loop_kind.name(),
        perception: request.perception.name(),
        rounds,
        execution: sim.finish(reports),
    })
}

/// Runs one round's validated motion; its reports numbered from `first` and marked `round`.
fn run_round(
    sim: &mut Simulator,
    motion: &srem_robot::ValidatedPlan,
    actions: &[PickPlace],
    round: u32,
    first: usize,
    watch: &mut Watch<'_>,
) -> anyhow::Result<Vec<ActionReport>> {
    let renumber = |r: &mut ActionReport| {
        r.index += first;
        r.round = round;
    };
    let tell_action = &mut watch.on_action;
    let mut on_action = |r: &ActionReport| {
        if let Some(tell) = tell_action.as_mut() {
            let mut r = r.clone();
            renumber(&mut r);
            tell(&r);
        }
    };
    let on_frame: Option<&mut dyn FnMut(&Frame)> = match watch.on_frame.as_mut() {
        Some(f) => Some(&mut **f),
        None => None,
    };
    let mut hooks = Hooks {
        on_frame,
        frame_every_n_steps: watch.frame_every_n_steps.max(1),
        on_action: Some(&mut on_action),
        cancel: watch.cancel,
    };
    let mut reports = sim.execute(motion, actions, &mut hooks)?;
    reports.iter_mut().for_each(renumber);
    Ok(reports)
}

/// The scene as the arm's perception has it now, by true id: the physics' poses, or the top
/// camera's view with each perceived object named after the true object it shows (matched by
/// colour, category and the nearest place).
fn look(sim: &Simulator, truth: &Scene, perception: Perception) -> anyhow::Result<Scene> {
    match perception {
        Perception::State => Ok(sim.scene_now()),
        Perception::Render => {
            let seen = perceive_top(sim, &truth.workspace)?;
            // Each true object takes the nearest unclaimed perceived object that looks like it.
            let mut claimed = vec![false; seen.objects.len()];
            let mut objects = Vec::new();
            for o in &truth.objects {
                let best = seen
                    .objects
                    .iter()
                    .enumerate()
                    .filter(|(k, p)| !claimed[*k] && p.color == o.color && p.category == o.category)
                    .min_by(|(_, a), (_, b)| {
                        let d = |p: &srem_core::Object| {
                            (p.position[0] - o.position[0]).hypot(p.position[1] - o.position[1])
                        };
                        d(a).total_cmp(&d(b))
                    });
                if let Some((k, p)) = best {
                    claimed[k] = true;
                    objects.push(srem_core::Object {
                        id: o.id.clone(),
                        ..p.clone()
                    });
                }
            }
            Ok(Scene {
                version: truth.version,
                workspace: truth.workspace,
                objects,
            })
        }
    }
}

/// Pick-and-places that bring every seen object whose footprint misses its goal footprint
/// (IoU below `done_iou`) back to its goal.
fn misses(seen: &Scene, goal: &Scene, done_iou: f64) -> Vec<PickPlace> {
    seen.objects
        .iter()
        .filter_map(|o| {
            let g = goal.objects.iter().find(|g| g.id == o.id)?;
            let at_goal = srem_core::Object {
                position: g.position,
                yaw: g.yaw,
                ..o.clone()
            };
            (o.footprint().iou(&at_goal.footprint()) < done_iou).then(|| PickPlace {
                pick: o.id.clone(),
                place: srem_core::Place {
                    position: g.position,
                    yaw: g.yaw,
                },
                temporary: false,
            })
        })
        .collect()
}

/// What the simulator's top-down heightmap shows of a scene, perceived.
pub struct Perceived {
    /// The perceived scene (ids `p1`, `p2`, …).
    pub scene: Scene,
    /// Per perceived object, the id of the true object its footprint overlaps most (IoU ≥ 0.5).
    pub true_ids: Vec<Option<String>>,
}

/// Footprint IoU below which a perceived object stands for no true one.
const MATCH_IOU: f64 = 0.5;

/// What the simulator's top-down view shows now, perceived: SREM's 640 × 320 heightmap (what its
/// cameras are fused into), which sees every object from straight above.
fn perceive_top(sim: &Simulator, workspace: &srem_core::Workspace) -> anyhow::Result<Scene> {
    let map = sim.render_heightmap(&srem_perceive::HeightmapGrid::srem(), None)?;
    let view = srem_perceive::View::Heightmap(&map);
    Ok(srem_perceive::perceive(
        &srem_perceive::GeometricDetector::default(),
        &view,
        workspace,
    )?)
}

/// Settles `truth` in the simulator, renders the top-down heightmap, perceives it, and matches
/// each perceived object to the true object under it.
pub fn perceive_rendered(truth: &Scene) -> anyhow::Result<Perceived> {
    let mut sim = Simulator::new(truth, &SimConfig::default(), &srem_robot::HOME_JOINTS)?;
    sim.settle();
    let scene = perceive_top(&sim, &truth.workspace)?;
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
        self.to_true_ids(&self.scene)
    }

    /// A scene of the perceived objects (in the perceived scene's order, such as the plan's goal
    /// layout) with each matched object renamed to its true id.
    pub fn to_true_ids(&self, perceived: &Scene) -> Scene {
        let mut scene = perceived.clone();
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

/// The benchmark's executor: each planned layout carried out in srem-sim, open or closed loop.
pub struct SimExecutor {
    /// Open or closed loop.
    pub loop_kind: Loop,
    /// Where the motions (and the closed loop's second look) take the objects' poses from.
    pub perception: Perception,
}

/// The benchmark's camera: the simulator's top-down view, perceived, each object matched to the
/// true one under it.
pub struct RenderPerceiver;

impl srem_eval::Perceiver for RenderPerceiver {
    fn perceive(&self, scene: &Scene) -> Result<srem_eval::Seen, String> {
        let perceived = perceive_rendered(scene).map_err(|e| format!("{e:#}"))?;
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
            Loop::Closed { .. } => "sim, closed loop",
        }
    }

    fn execute(&self, before: &Scene, after: &Scene) -> Result<srem_eval::Executed, String> {
        let layout = Layout {
            centers: after.centers(),
        };
        let actions = srem_core::plan_actions(before, &layout).map_err(|e| e.to_string())?;
        let seen = match self.perception {
            Perception::State => before.clone(),
            Perception::Render => perceive_rendered(before).map_err(|e| format!("{e:#}"))?.with_true_ids(),
        };
        let request = ExecuteRequest {
            truth: before,
            seen: &seen,
            perception: self.perception,
            actions: &actions,
            loop_kind: self.loop_kind,
            goal: after,
        };
        let output = execute_sim(&request, None, 1).map_err(|e| format!("{e:#}"))?;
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
