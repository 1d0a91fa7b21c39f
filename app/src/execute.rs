//! Carrying a plan out on the simulated UR5e: the plan's actions become one validated motion plan,
//! srem-sim runs it, and the result is docs/formats.md's `execution` object, or what the benchmark
//! scores.

use anyhow::Context as _;
use serde::Serialize;
use srem_plan::{Goal, Layout, PickPlace, Scene, Term, TermModel};
use srem_sim::{
    ActionReport, Execution, Frame, Hooks, ObjectState, PLACE_TOLERANCE_DEG, PLACE_TOLERANCE_M, SimConfig, Simulator,
};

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
    /// The closed loop's looks, one after each round it checked (none for an open loop).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub checks: Vec<Check>,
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
    /// After the actions, look again and judge the round: with the instruction's terms
    /// ([`ExecuteRequest::terms`]), it failed when a term the plan satisfies does not hold on what
    /// the look saw (the concepts' own energies and thresholds), an object a term names was not
    /// found, or an object of a term the look could not judge is off its goal box; without them,
    /// when an object's seen footprint overlaps its goal footprint by less than `done_iou` (IoU) or
    /// an object was not found. A failed round is followed by one that picks and places again
    /// every object off its goal box, for at most `max_retry_rounds` more rounds. A knocked object
    /// that was not to move counts too: its goal is where it was.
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

    /// The loop `--loop` names: `closed` is [`Loop::CLOSED`], anything else (checked before) open.
    pub fn from_name(name: &str) -> Loop {
        if name == "closed" { Loop::CLOSED } else { Loop::Open }
    }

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
    /// The instruction's terms over `goal`'s objects, for the closed loop's done check; `None`:
    /// every object is judged by its goal box alone.
    pub terms: Option<GoalTerms<'a>>,
}

/// The instruction's terms over the objects of [`ExecuteRequest::goal`] (term indices are that
/// scene's), each with its concept's model: what the closed loop judges each look by.
#[derive(Debug, Clone, Copy)]
pub struct GoalTerms<'a> {
    /// The grounded terms.
    pub goal: &'a Goal,
    /// One model per term, in order (`srem_plan::term_models`): the energy and its threshold.
    pub models: &'a [TermModel],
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
    let motion = srem_robot::motion_for(request.seen, request.actions, &start)?;
    let mut sim = Simulator::new(request.truth, &SimConfig::default(), &start)?;
    sim.settle();
    let mut reports = run_round(&mut sim, &motion, request.actions, 1, 0, watch)?;
    let mut rounds = 1;
    let mut checks = Vec::new();
    if let Loop::Closed {
        done_iou,
        max_retry_rounds,
    } = request.loop_kind
    {
        let mut tracker = Tracker::new(request.seen, request.goal, request.terms)?;
        tracker.moved(request.actions);
        for round in 2..=1 + max_retry_rounds {
            let seen = tracker.look(&sim, request.perception)?;
            let (check, retries) = tracker.check(&seen, done_iou, round - 1)?;
            checks.push(Check {
                objects: sim.object_states(),
                ..check
            });
            if retries.is_empty() {
                break;
            }
            let motion = match srem_robot::motion_for(&seen, &retries, &sim.joints()) {
                Ok(m) => m,
                // Nothing the robot model can reach: the loop ends where it is.
                Err(_) => break,
            };
            if let Some(tell) = watch.on_round.as_mut() {
                tell(round, &retries);
            }
            let first = reports.len();
            reports.extend(run_round(&mut sim, &motion, &retries, round, first, watch)?);
            tracker.moved(&retries);
            rounds = round;
        }
    }
    Ok(ExecutionOutput {
        backend: "sim",
        loop_kind: request.loop_kind.name(),
        perception: request.perception.name(),
        rounds,
        checks,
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

/// One look of the closed loop, after a round of actions: what it judged of each term, the objects
/// it picks and places again, the objects it did not find, whether it judged the round failed, and
/// the objects' true states then, which only the benchmark's oracle reads.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// The round whose actions had run.
    pub after_round: u32,
    /// True ids of the objects the next round picks and places, in the goal's order: with a
    /// failed round, those seen off their goal box (footprint IoU with it below the loop's
    /// threshold); none when the round did not fail.
    pub missed: Vec<String>,
    /// True ids of the objects the look did not find (fallen, hidden, or not recognised).
    pub not_seen: Vec<String>,
    /// Each term of the instruction judged on what the look saw, in goal order (empty when the
    /// loop was given no terms).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub terms: Vec<LookedTerm>,
    /// Whether the loop judged the round failed (its failure detector): a term the plan satisfies
    /// broken, an object a term names not found, or an object of a term not judged off its goal
    /// box (without terms: an object off its goal box or not found).
    pub failed: bool,
    /// Every object's true state when it looked (the physics'), for scoring the check.
    pub objects: Vec<ObjectState>,
}

impl Check {
    /// Whether the loop judged the round failed.
    pub fn failure_detected(&self) -> bool {
        self.failed
    }
}

/// A term of the instruction as one look judged it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LookedTerm {
    /// The concept's name.
    pub concept: String,
    /// Whether it holds on the plan's goal (each object's first-seen box at its goal centre):
    /// only then is it asked of a look.
    pub held_on_plan: bool,
    /// `true`: it holds where the look saw its objects, by the concept's energy and threshold;
    /// `false`: it is broken; `None` (`null`): not judged, because the plan does not satisfy it
    /// or an object it names was not found (its objects are then judged by their goal boxes).
    pub holds: Option<bool>,
    /// Its worst pair's energy (a shape's set energy) on the look, when judged.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub worst_energy: Option<f64>,
}

/// The objects `term` names (subjects and references, or members).
fn named_by(term: &Term) -> impl Iterator<Item = usize> + '_ {
    let (a, b): (&[usize], &[usize]) = match term {
        Term::Relation {
            subjects, references, ..
        } => (subjects, references),
        Term::Shape { members, .. } => (members, &[]),
    };
    a.iter().chain(b).copied()
}

/// Each term of `terms` judged on `scene` (one per term, in order).
fn judge(terms: GoalTerms<'_>, scene: &Scene, which: &[usize]) -> anyhow::Result<Vec<srem_plan::TermReport>> {
    if which.is_empty() {
        return Ok(Vec::new());
    }
    let goal = Goal::new(which.iter().map(|&k| terms.goal.terms[k].clone()).collect());
    let models: Vec<TermModel> = which.iter().map(|&k| terms.models[k].clone()).collect();
    Ok(srem_plan::judge_terms(scene, &goal, &models)?)
}

/// Per term of `terms`, whether it holds on the goal as the loop knows it: each object's
/// first-seen box at its goal centre (`first`: per object of `goal`, its first look, if any). A
/// term the plan itself does not satisfy is not asked of a look.
fn promised_terms(
    terms: GoalTerms<'_>,
    goal: &Scene,
    first: &[Option<&srem_plan::Object>],
) -> anyhow::Result<Vec<bool>> {
    anyhow::ensure!(
        terms.models.len() == terms.goal.terms.len(),
        "the closed loop got {} concept models for {} terms",
        terms.models.len(),
        terms.goal.terms.len()
    );
    let mut planned = goal.clone();
    for (object, first) in planned.objects.iter_mut().zip(first) {
        if let Some(first) = first {
            *object = srem_plan::Object {
                position: [object.position[0], object.position[1], first.position[2]],
                ..(*first).clone()
            };
        }
    }
    let all: Vec<usize> = (0..terms.goal.terms.len()).collect();
    let reports = judge(terms, &planned, &all).context("while judging the terms on the plan")?;
    Ok(reports.iter().map(|r| r.satisfied).collect())
}

/// Each term of `terms` judged where `now` saw the objects of `goal` (per object of `goal`, what
/// the look saw of it, if anything): a term is judged when the plan satisfies it (`promised`) and
/// the look saw every object it names.
fn judge_look(
    terms: GoalTerms<'_>,
    promised: &[bool],
    goal: &Scene,
    now: &[Option<&srem_plan::Object>],
) -> anyhow::Result<Vec<LookedTerm>> {
    let mut scene = goal.clone();
    for (object, seen) in scene.objects.iter_mut().zip(now) {
        if let Some(seen) = seen {
            object.clone_from(seen);
        }
    }
    let decided: Vec<usize> = (0..terms.goal.terms.len())
        .filter(|&k| promised[k] && named_by(&terms.goal.terms[k]).all(|i| now.get(i).is_some_and(Option::is_some)))
        .collect();
    let reports = judge(terms, &scene, &decided).context("while judging the terms on the look")?;
    Ok(terms
        .goal
        .terms
        .iter()
        .enumerate()
        .map(|(k, term)| {
            let report = decided.iter().position(|&d| d == k).map(|j| &reports[j]);
            LookedTerm {
                concept: term.concept().to_string(),
                held_on_plan: promised[k],
                holds: report.map(|r| r.satisfied),
                worst_energy: report.map(|r| r.worst_energy),
            }
        })
        .collect())
}

/// What the closed loop knows of the objects it looks after, without the truth: how each looked
/// at the first look (by true id), where its goal is, and where it should be now (where it was
/// last seen, or where the arm last put it).
struct Tracker<'a> {
    goal: &'a Scene,
    /// The instruction's terms, and per term whether the plan satisfies it.
    terms: Option<(GoalTerms<'a>, Vec<bool>)>,
    /// Per object of the first look that has a goal: its first-seen appearance and box.
    first: Vec<&'a srem_plan::Object>,
    /// Where each object of `first` should be now, world metres.
    expected_xy: Vec<[f64; 2]>,
}

impl<'a> Tracker<'a> {
    fn new(seen: &'a Scene, goal: &'a Scene, terms: Option<GoalTerms<'a>>) -> anyhow::Result<Tracker<'a>> {
        let first: Vec<_> = seen.objects.iter().filter(|o| goal.index_of(&o.id).is_some()).collect();
        let expected_xy = first.iter().map(|o| o.center_xy()).collect();
        let terms = match terms {
            None => None,
            Some(terms) => {
                let first_of_goal: Vec<_> = goal
                    .objects
                    .iter()
                    .map(|g| first.iter().find(|o| o.id == g.id).copied())
                    .collect();
                Some((terms, promised_terms(terms, goal, &first_of_goal)?))
            }
        };
        Ok(Tracker {
            goal,
            terms,
            first,
            expected_xy,
        })
    }

    /// The arm put the objects of `actions` at their places.
    fn moved(&mut self, actions: &[PickPlace]) {
        for a in actions {
            if let Some(k) = self.first.iter().position(|o| o.id == a.pick) {
                self.expected_xy[k] = [a.place.position[0], a.place.position[1]];
            }
        }
    }

    /// The scene as the arm's perception has it now, by true id: the physics' poses, or the top
    /// camera's view with each perceived object named after the tracked object it shows: among
    /// the perceived objects of the colour and category that object was first seen with, pairs are
    /// matched nearest first to where each should be (so look-alikes keep their identities).
    fn look(&mut self, sim: &Simulator, perception: Perception) -> anyhow::Result<Scene> {
        let seen = match perception {
            Perception::State => sim.scene_now(),
            Perception::Render => {
                let view = perceive_top(sim, &self.goal.workspace)?;
                let mut pairs = Vec::new();
                for (k, o) in self.first.iter().enumerate() {
                    for (j, p) in view.objects.iter().enumerate() {
                        if p.color == o.color && p.category == o.category {
                            let [x, y] = self.expected_xy[k];
                            pairs.push(((p.position[0] - x).hypot(p.position[1] - y), k, j));
                        }
                    }
                }
                pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
                let mut tracked = vec![None; self.first.len()];
                let mut claimed = vec![false; view.objects.len()];
                for (_, k, j) in pairs {
                    if tracked[k].is_none() && !claimed[j] {
                        tracked[k] = Some(j);
                        claimed[j] = true;
                    }
                }
                let objects = self
                    .first
                    .iter()
                    .zip(&tracked)
                    .filter_map(|(o, j)| {
                        j.map(|j| srem_plan::Object {
                            id: o.id.clone(),
                            ..view.objects[j].clone()
                        })
                    })
                    .collect();
                Scene {
                    version: view.version,
                    workspace: view.workspace,
                    objects,
                }
            }
        };
        for (k, o) in self.first.iter().enumerate() {
            if let Some(now) = seen.objects.iter().find(|s| s.id == o.id) {
                self.expected_xy[k] = now.center_xy();
            }
        }
        Ok(seen)
    }

    /// The check of what `seen` shows after round `after_round`, and the pick-and-places that take
    /// the objects it picks and places again back to their goals. An object's goal box is the box
    /// it was first seen with, moved to its goal centre (the box the plan imagined there: plans
    /// move centres, never sizes or turns); it is off it below IoU `done_iou`.
    ///
    /// With the instruction's terms, the round failed when a term the plan satisfies is broken on
    /// the look, an object a term names was not seen, or an object a term names that the look
    /// could not judge by its terms (one the plan does not satisfy) is off its goal box; an object
    /// no term names may be anywhere. Without terms, it failed when an object is off its goal box
    /// or was not seen. A failed round's retries are the objects seen off their goal boxes.
    fn check(&self, seen: &Scene, done_iou: f64, after_round: u32) -> anyhow::Result<(Check, Vec<PickPlace>)> {
        // Per object of the goal: what the look saw of it, when it is tracked.
        let now: Vec<Option<&srem_plan::Object>> = self
            .goal
            .objects
            .iter()
            .map(|g| {
                self.first
                    .iter()
                    .any(|o| o.id == g.id)
                    .then(|| seen.objects.iter().find(|o| o.id == g.id))
                    .flatten()
            })
            .collect();
        let mut not_seen = Vec::new();
        let mut off_box = vec![false; self.goal.objects.len()];
        for (i, g) in self.goal.objects.iter().enumerate() {
            let Some(first) = self.first.iter().find(|o| o.id == g.id) else {
                continue;
            };
            match now[i] {
                None => not_seen.push(i),
                Some(o) => off_box[i] = o.footprint().iou(&first.footprint_at(g.center_xy())) < done_iou,
            }
        }
        let (looked, failed, redo) = match &self.terms {
            Some((terms, promised)) => {
                let looked = judge_look(*terms, promised, self.goal, &now)?;
                let terms = &terms.goal.terms;
                let broken = looked.iter().any(|l| l.holds == Some(false));
                let named = |i: usize| terms.iter().any(|t| named_by(t).any(|j| j == i));
                // Objects a term names that the look did not judge by it: their goal boxes speak.
                let unjudged = |i: usize| {
                    terms
                        .iter()
                        .zip(&looked)
                        .any(|(t, l)| l.holds.is_none() && named_by(t).any(|j| j == i))
                };
                let failed = broken
                    || not_seen.iter().any(|&i| named(i))
                    || (0..self.goal.objects.len()).any(|i| off_box[i] && unjudged(i));
                let redo: Vec<bool> = off_box.iter().map(|&off| failed && off).collect();
                (looked, failed, redo)
            }
            None => (Vec::new(), off_box.iter().any(|&b| b) || !not_seen.is_empty(), off_box),
        };
        let mut check = Check {
            after_round,
            missed: Vec::new(),
            not_seen: not_seen.iter().map(|&i| self.goal.objects[i].id.clone()).collect(),
            terms: looked,
            failed,
            objects: Vec::new(),
        };
        let mut retries = Vec::new();
        for (g, _) in self.goal.objects.iter().zip(&redo).filter(|(_, r)| **r) {
            check.missed.push(g.id.clone());
            retries.push(PickPlace {
                pick: g.id.clone(),
                place: srem_plan::Place {
                    position: g.position,
                    yaw: g.yaw,
                },
                temporary: false,
            });
        }
        Ok((check, retries))
    }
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
fn perceive_top(sim: &Simulator, workspace: &srem_plan::Workspace) -> anyhow::Result<Scene> {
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
            Perception::Render => perceive_rendered(before).map_err(|e| format!("{e:#}"))?.with_true_ids(),
        };
        let request = ExecuteRequest {
            truth: before,
            seen: &seen,
            perception: self.perception,
            actions: &actions,
            loop_kind: self.loop_kind,
            goal: after,
            terms: terms.map(|t| GoalTerms {
                goal: &t.goal,
                models: &t.models,
            }),
        };
        let output = execute_sim(&request, None, 1).map_err(|e| format!("{e:#}"))?;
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
