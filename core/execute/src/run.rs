//! Carrying a plan out on the simulated UR5e: the plan's actions become one validated motion plan,
//! srem-sim runs it, and the result is docs/formats.md's `execution` object; a closed loop then
//! looks, judges and re-places what missed, round by round.

use serde::Serialize;
use srem_plan::{PickPlace, Scene};
use srem_sim::{ActionReport, Execution, Frame, Hooks, SimConfig, Simulator};

use crate::check::{Check, GoalTerms};
use crate::error::Error;
use crate::settings::{ClosedLoop, Loop, Perception};
use crate::tracker::Tracker;

/// The `execution` object of `srem plan --execute sim --json`.
#[derive(Debug, Clone, Serialize)]
pub struct ExecutionOutput {
    /// Always `sim` here.
    pub backend: &'static str,
    /// `open`: the plan's actions run once, as planned; `closed`: then looked at and retried.
    #[serde(rename = "loop")]
    pub loop_kind: Loop,
    /// `state`: the simulator's own object poses are what the plan was made from; `render`: what
    /// its top-down heightmap shows, perceived.
    pub perception: Perception,
    /// Rounds of plan-and-execute (1 for an open loop).
    pub rounds: u32,
    /// The closed loop's looks, one after each round it checked (none for an open loop).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub checks: Vec<Check>,
    /// Settle, actions, final, scene, state hash, simulated time and steps.
    #[serde(flatten)]
    pub execution: Execution,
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
    /// The closed loop's done IoU and retry rounds (an open loop reads neither).
    pub closed_loop: ClosedLoop,
    /// Where every object should end (by true id): the plan's goal. Only the closed loop reads it.
    pub goal: &'a Scene,
    /// The instruction's terms over `goal`'s objects, for the closed loop's done check; `None`:
    /// every object is judged by its goal box alone.
    pub terms: Option<GoalTerms<'a>>,
}

/// Runs the request from Ravens' home pose. `on_frame` sees a snapshot every
/// `frame_every_n_steps` physics steps.
pub fn execute_sim(
    request: &ExecuteRequest<'_>,
    on_frame: Option<&mut dyn FnMut(&Frame)>,
    frame_every_n_steps: u64,
) -> Result<ExecutionOutput, Error> {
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
    /// Asked every physics step; `true` stops the arm where it is ([`Error::is_cancelled`]).
    pub cancel: Option<&'a dyn Fn() -> bool>,
}

/// As [`execute_sim`], with everything `watch` asks for.
pub fn execute_sim_watched(request: &ExecuteRequest<'_>, watch: &mut Watch<'_>) -> Result<ExecutionOutput, Error> {
    let start = srem_robot::HOME_JOINTS;
    if let Some(a) = request
        .actions
        .iter()
        .find(|a| request.truth.index_of(&a.pick).is_none())
    {
        return Err(Error::UnknownPick { id: a.pick.clone() });
    }
    let motion = srem_robot::motion_for(request.seen, request.actions, &start)?;
    let mut sim = Simulator::new(request.truth, &SimConfig::default(), &start)?;
    sim.settle();
    let mut reports = run_round(&mut sim, &motion, request.actions, 1, 0, watch)?;
    let mut rounds = 1;
    let mut checks = Vec::new();
    if request.loop_kind == Loop::Closed {
        let ClosedLoop {
            done_iou,
            max_retry_rounds,
        } = request.closed_loop;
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
        loop_kind: request.loop_kind,
        perception: request.perception,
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
) -> Result<Vec<ActionReport>, Error> {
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
