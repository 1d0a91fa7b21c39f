//! The executor: runs a [`ValidatedPlan`] step by step in simulated time and reports each action.
//!
//! Every physics step the arm's joints come from the plan (`joints_at`), through forward kinematics,
//! onto the kinematic links and cup. A guarded descent stops at the first step where the cup touches
//! an object (picking) or the held object touches something (placing), and the rest of the plan is
//! re-validated from where the arm stopped (`resume_from`). A failed pick or a lost object skips to
//! the next action once the arm is back at its transit height. Nothing here reads a clock.

use srem_plan::{PickPlace, Scene};
use srem_robot::{ActionOutcome, Joints, Phase, ValidatedPlan};

use crate::arm::Arm;
use crate::config::{DT_S, SimConfig};
use crate::error::SimError;
use crate::report::{ActionReport, ArmCollision, Disturbed, Execution, Frame, FrameObject, Outcome, Target};
use crate::world::{Seal, Settle, World, f64x3};

/// An object is disturbed when it moves more than this during another object's action, metres.
pub const DISTURBED_M: f64 = 0.005;
/// A placed object is within this of its target in the table plane, metres (Ravens' `pos_eps`).
pub const PLACE_TOLERANCE_M: f64 = 0.01;
/// And within this of its target yaw, and tilted at most this much, degrees (Ravens' `rot_eps`).
pub const PLACE_TOLERANCE_DEG: f64 = 15.0;
/// An action that runs longer than this in simulated time ends as `timeout`, seconds.
pub const MAX_ACTION_S: f64 = 120.0;

/// Hooks into a run: a frame sink, an action sink and a cancel check, all optional.
pub struct Hooks<'a> {
    /// Called every `frame_every_n_steps` steps with a snapshot.
    pub on_frame: Option<&'a mut dyn FnMut(&Frame)>,
    /// Steps between frames (at least 1).
    pub frame_every_n_steps: u64,
    /// Called with each action's report as soon as it is known (in the order the actions end;
    /// actions the arm never got to, once the run is over).
    pub on_action: Option<&'a mut dyn FnMut(&ActionReport)>,
    /// Asked every step; `true` stops the run with [`SimError::Cancelled`].
    pub cancel: Option<&'a dyn Fn() -> bool>,
}

impl Default for Hooks<'_> {
    fn default() -> Self {
        Hooks {
            on_frame: None,
            frame_every_n_steps: 8,
            on_action: None,
            cancel: None,
        }
    }
}

/// A scene in the physics with the arm in it.
pub struct Simulator {
    world: World,
    arm: Arm,
    joints: Joints,
    settle: Option<Settle>,
}

/// What happened to the current action so far.
#[derive(Debug, Default)]
struct ActionState {
    seal: Option<Seal>,
    lost: bool,
    released: bool,
    skip: bool,
    collisions: Vec<ArmCollision>,
    start_positions: Vec<[f64; 3]>,
    start_step: u64,
    timed_out: bool,
}

impl Simulator {
    /// Loads the scene (objects in containers are lowered onto their floor; an overlapping start is an error naming both objects) and puts the arm at `joints`.
    pub fn new(scene: &Scene, config: &SimConfig, joints: &Joints) -> Result<Simulator, SimError> {
        let mut world = World::new(scene, config)?;
        let arm = Arm::new(&mut world, joints, config.suction.cup_length_m);
        Ok(Simulator {
            world,
            arm,
            joints: *joints,
            settle: None,
        })
    }

    /// Lets the scene come to rest with the arm still; the report says how far objects drifted.
    pub fn settle(&mut self) -> Settle {
        let s = self.world.settle();
        if self.settle.is_none() {
            self.settle = Some(s);
        }
        s
    }

    /// The physics world, for the cameras.
    pub(crate) fn world(&self) -> &World {
        &self.world
    }

    /// The arm's joints now, radians.
    pub fn joints(&self) -> Joints {
        self.joints
    }

    /// Physics steps so far.
    pub fn n_steps(&self) -> u64 {
        self.world.n_steps()
    }

    /// Steps the scene `n_steps` times with the arm held still.
    pub fn idle(&mut self, n_steps: u64) {
        for _ in 0..n_steps {
            self.world.step();
        }
    }

    /// A version-1 scene of the objects still on the table, at their current poses.
    pub fn scene_now(&self) -> Scene {
        self.world.scene_now()
    }

    /// Every object's current state.
    pub fn object_states(&self) -> Vec<crate::world::ObjectState> {
        self.world.object_states()
    }

    /// Runs `plan` (whose action `i` moves `targets[i]`) and reports each action. Settles the scene
    /// first if that was not done.
    pub fn execute(
        &mut self,
        plan: &ValidatedPlan,
        targets: &[PickPlace],
        hooks: &mut Hooks<'_>,
    ) -> Result<Vec<ActionReport>, SimError> {
        let mut announced = vec![false; targets.len()];
        let reports = self.run_actions(plan, targets, hooks, &mut announced)?;
        if let Some(sink) = hooks.on_action.as_mut() {
            for r in reports
                .iter()
                .filter(|r| !announced.get(r.index).copied().unwrap_or(true))
            {
                sink(r);
            }
        }
        Ok(reports)
    }

    fn run_actions(
        &mut self,
        plan: &ValidatedPlan,
        targets: &[PickPlace],
        hooks: &mut Hooks<'_>,
        announced: &mut [bool],
    ) -> Result<Vec<ActionReport>, SimError> {
        if plan.actions().len() != targets.len() {
            return Err(SimError::invalid(
                "targets",
                format!("{} targets for {} planned actions", targets.len(), plan.actions().len()),
            ));
        }
        for t in targets {
            if self.world.index_of(&t.pick).is_none() {
                return Err(SimError::UnknownObject { id: t.pick.clone() });
            }
        }
        if self.settle.is_none() {
            self.settle();
        }
        let mut reports: Vec<Option<ActionReport>> = vec![None; targets.len()];
        let mut plan = plan.clone();
        let mut k = 0;
        let mut current: Option<(usize, ActionState)> = None;
        loop {
            let step_action = plan.steps().get(k).map(|s| s.action_idx());
            // Leaving an action: settle and report it.
            if current.as_ref().is_some_and(|(a, _)| step_action != Some(Some(*a)))
                && let Some((a, state)) = current.take()
            {
                self.world.settle();
                reports[a] = Some(self.announce(a, &targets[a], state, hooks, announced));
            }
            let Some(step) = plan.steps().get(k) else { break };
            if let Some(a) = step.action_idx()
                && current.is_none()
            {
                current = Some((a, self.begin_action()));
            }
            let phase = step.phase();
            if let Some(on) = step.suction() {
                if let Some((a, state)) = current.as_mut() {
                    if on {
                        let target_idx = self.world.index_of(&targets[*a].pick);
                        let seal = self.world.suction_on();
                        if let Seal::Held(i) = seal
                            && Some(i) != target_idx
                        {
                            self.world.release();
                        }
                        state.skip = !matches!(seal, Seal::Held(i) if Some(i) == target_idx);
                        state.seal = Some(seal);
                    } else {
                        state.released = self.world.held().is_some();
                        self.world.release();
                    }
                }
                k += 1;
                continue;
            }
            // A motion step.
            let duration_s = step.duration_s();
            let n = (duration_s / DT_S).ceil().max(1.0) as u64;
            let guarded = step.stops_on_contact();
            let mut stopped = false;
            for j in 1..=n {
                let q = step.joints_at((j as f64 * DT_S).min(duration_s));
                self.arm.drive(&mut self.world, &q);
                self.joints = q;
                let lost = self.world.step();
                if let Some(cancel) = hooks.cancel
                    && cancel()
                {
                    return Err(SimError::Cancelled {
                        n_steps: self.world.n_steps(),
                    });
                }
                self.emit_frame(hooks);
                if let Some((a, state)) = current.as_mut() {
                    if lost.is_some() {
                        state.lost = true;
                        state.skip = true;
                    }
                    let picking = self.world.index_of(&targets[*a].pick);
                    self.note_collisions(state, phase, picking);
                    if self.world.sim_s() - state.start_step as f64 * DT_S > MAX_ACTION_S {
                        state.timed_out = true;
                        state.skip = true;
                        break;
                    }
                }
                if guarded && self.guard_met(phase) {
                    stopped = true;
                    break;
                }
            }
            let skip_now = current.as_ref().is_some_and(|(_, s)| s.skip)
                && matches!(phase, Phase::Lift | Phase::AbovePlace | Phase::Retreat)
                || current.as_ref().is_some_and(|(_, s)| s.timed_out);
            if skip_now {
                let a = current.as_ref().map_or(0, |(a, _)| *a);
                let next = plan.steps().iter().position(|s| s.action_idx().is_none_or(|b| b > a));
                match next {
                    Some(next) => match plan.resume_from(next, &self.joints) {
                        Ok(p) => {
                            plan = p;
                            k = 0;
                        }
                        Err(e) => return self.abandon(reports, targets, current, &e.to_string()),
                    },
                    None => k = plan.steps().len(),
                }
                // Reporting happens at the top of the loop, when the step's action changes.
                if next.is_none()
                    && let Some((a, state)) = current.take()
                {
                    self.world.settle();
                    reports[a] = Some(self.announce(a, &targets[a], state, hooks, announced));
                }
                continue;
            }
            if stopped {
                match plan.resume_from(k + 1, &self.joints) {
                    Ok(p) => {
                        plan = p;
                        k = 0;
                    }
                    Err(e) => return self.abandon(reports, targets, current, &e.to_string()),
                }
            } else {
                k += 1;
            }
        }
        if let Some((a, state)) = current.take() {
            self.world.settle();
            reports[a] = Some(self.announce(a, &targets[a], state, hooks, announced));
        }
        Ok(self.fill_unreachable(reports, targets, plan_reasons(&plan)))
    }

    /// The final state: every object, the scene still on the table, the hash.
    pub fn finish(&self, actions: Vec<ActionReport>) -> Execution {
        Execution {
            settle: self.settle.unwrap_or(Settle {
                n_steps: 0,
                settled: false,
                drift_m: 0.0,
            }),
            actions,
            final_objects: self.world.object_states(),
            scene: self.world.scene_now(),
            state_hash: self.world.state_hash(),
            sim_s: self.world.sim_s(),
            n_steps: self.world.n_steps(),
        }
    }

    /// Reports action `a` and hands the report to the hooks' action sink.
    fn announce(
        &self,
        a: usize,
        target: &PickPlace,
        state: ActionState,
        hooks: &mut Hooks<'_>,
        announced: &mut [bool],
    ) -> ActionReport {
        let report = self.report(a, target, state);
        if let Some(sink) = hooks.on_action.as_mut() {
            sink(&report);
            announced[a] = true;
        }
        report
    }

    fn begin_action(&self) -> ActionState {
        ActionState {
            start_positions: self.world.object_states().into_iter().map(|s| s.position).collect(),
            start_step: self.world.n_steps(),
            ..ActionState::default()
        }
    }

    /// Whether a guarded descent of this phase has met its contact.
    fn guard_met(&self, phase: Phase) -> bool {
        if self.world.held().is_some() {
            self.world.held_touches_something()
        } else {
            let _ = phase;
            !self.world.cup_touches().is_empty() || self.world.cup_touches_table()
        }
    }

    fn note_collisions(&self, state: &mut ActionState, phase: Phase, picking: Option<usize>) {
        let sim_s = self.world.sim_s();
        let objects = self.world.objects();
        let mut add = |link: &str, id: &str| {
            if !state.collisions.iter().any(|c| c.link == link && c.id == id) {
                state.collisions.push(ArmCollision {
                    link: link.into(),
                    id: id.into(),
                    sim_s,
                });
            }
        };
        for (link, object) in self.world.link_contacts() {
            add(self.arm.link_name(link), &objects[object].object.id);
        }
        // The cup may touch what it is picking while it picks; anything else is a collision.
        let at_pick = matches!(phase, Phase::DescendPick | Phase::Grip | Phase::ApproachPick);
        for object in self.world.cup_touches() {
            if !(at_pick && Some(object) == picking) && self.world.held().is_none() {
                add("cup", &objects[object].object.id);
            }
        }
    }

    fn emit_frame(&self, hooks: &mut Hooks<'_>) {
        let every = hooks.frame_every_n_steps.max(1);
        let Some(sink) = hooks.on_frame.as_mut() else { return };
        if !self.world.n_steps().is_multiple_of(every) {
            return;
        }
        let objects = (0..self.world.objects().len())
            .map(|i| {
                let b = self.world.object_body(i);
                let r = b.rotation();
                FrameObject {
                    id: self.world.objects()[i].object.id.clone(),
                    position: f64x3(b.translation()),
                    rotation_xyzw: [r.x as f64, r.y as f64, r.z as f64, r.w as f64],
                }
            })
            .collect();
        let held = self.world.held();
        sink(&Frame {
            sim_s: self.world.sim_s(),
            joints: self.joints,
            suction_on: held.is_some(),
            held: held.map(|i| self.world.objects()[i].object.id.clone()),
            objects,
        });
    }

    fn report(&self, index: usize, target: &PickPlace, state: ActionState) -> ActionReport {
        let states = self.world.object_states();
        let picked = self.world.index_of(&target.pick).unwrap_or(0);
        let s = &states[picked];
        let o = &self.world.objects()[picked];
        let error_xy_m = (s.position[0] - target.place.position[0]).hypot(s.position[1] - target.place.position[1]);
        let error_yaw_deg = match o.kind.yaw_period_rad(o.object.size) {
            None => 0.0,
            Some(period) => {
                let d = (s.yaw - target.place.yaw).rem_euclid(period);
                d.min(period - d).to_degrees()
            }
        };
        let within = error_xy_m <= PLACE_TOLERANCE_M
            && error_yaw_deg <= PLACE_TOLERANCE_DEG
            && s.tilt_deg <= PLACE_TOLERANCE_DEG
            && s.on_table;
        let (outcome, reason) = if state.timed_out {
            (Outcome::Timeout, Some("step budget".to_string()))
        } else {
            match state.seal {
                None => (Outcome::PickFailed, Some("no_suction".into())),
                Some(Seal::NoContact) => (Outcome::PickFailed, Some("no_contact".into())),
                Some(Seal::Refused) => (Outcome::PickFailed, Some("no_seal".into())),
                Some(Seal::Held(i)) if i != picked => (Outcome::PickFailed, Some("wrong_object".into())),
                Some(Seal::Held(_)) if state.lost => (Outcome::Dropped, Some("lost_in_transit".into())),
                Some(Seal::Held(_)) if !state.released => (Outcome::Dropped, Some("not_released".into())),
                Some(Seal::Held(_)) if within => (Outcome::Placed, None),
                Some(Seal::Held(_)) => (Outcome::Dropped, Some("out_of_tolerance".into())),
            }
        };
        let disturbed = states
            .iter()
            .zip(&state.start_positions)
            .enumerate()
            .filter(|(i, _)| *i != picked)
            .filter_map(|(_, (now, start))| {
                let moved_m = (0..3).map(|k| (now.position[k] - start[k]).powi(2)).sum::<f64>().sqrt();
                (moved_m > DISTURBED_M).then(|| Disturbed {
                    id: now.id.clone(),
                    moved_m,
                })
            })
            .collect();
        let n_steps = self.world.n_steps() - state.start_step;
        ActionReport {
            index,
            round: 1,
            pick: target.pick.clone(),
            outcome,
            reason,
            target: Target {
                position: target.place.position,
                yaw: target.place.yaw,
            },
            error_xy_m,
            error_yaw_deg,
            tilt_deg: s.tilt_deg,
            disturbed,
            collisions: state.collisions,
            sim_s: n_steps as f64 * DT_S,
            n_steps,
        }
    }

    /// A report for an action that never ran (no motion, or the run stopped before it).
    fn not_run(&self, index: usize, target: &PickPlace, outcome: Outcome, reason: String) -> ActionReport {
        let mut r = self.report(index, target, self.begin_action());
        r.outcome = outcome;
        r.reason = Some(reason);
        r.disturbed.clear();
        r
    }

    fn fill_unreachable(
        &self,
        reports: Vec<Option<ActionReport>>,
        targets: &[PickPlace],
        reasons: Vec<Option<String>>,
    ) -> Vec<ActionReport> {
        reports
            .into_iter()
            .enumerate()
            .map(|(i, r)| {
                r.unwrap_or_else(|| {
                    let reason = reasons.get(i).cloned().flatten().unwrap_or_else(|| "not run".into());
                    self.not_run(i, &targets[i], Outcome::Unreachable, reason)
                })
            })
            .collect()
    }

    /// The plan cannot go on from where the arm is: the current action and every later one are
    /// `unreachable`, with the validator's words.
    fn abandon(
        &mut self,
        mut reports: Vec<Option<ActionReport>>,
        targets: &[PickPlace],
        current: Option<(usize, ActionState)>,
        why: &str,
    ) -> Result<Vec<ActionReport>, SimError> {
        self.world.release();
        self.world.settle();
        if let Some((a, state)) = current {
            let mut r = self.report(a, &targets[a], state);
            if r.outcome == Outcome::Placed {
                r.outcome = Outcome::Unreachable;
            }
            r.reason = Some(format!("cannot continue: {why}"));
            reports[a] = Some(r);
        }
        let reasons = vec![Some(format!("cannot continue: {why}")); targets.len()];
        Ok(self.fill_unreachable(reports, targets, reasons))
    }
}

/// The robot model's reason for each action it gave no motion.
fn plan_reasons(plan: &ValidatedPlan) -> Vec<Option<String>> {
    plan.actions()
        .iter()
        .map(|a| match &a.outcome {
            ActionOutcome::Unreachable { reason } => Some(reason.clone()),
            ActionOutcome::Planned { .. } => None,
        })
        .collect()
}
