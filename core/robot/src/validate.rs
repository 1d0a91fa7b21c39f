//! The validator: the only way to a [`ValidatedPlan`], the one type a simulator or a real driver takes.
//!
//! `validate` follows every step finely and refuses the plan unless every number is finite, every
//! sampled tool point lies inside [`SAFETY_BOX`], every joint stays inside its position limits and
//! under its speed limit (along straight moves both through the Jacobian and between the samples that
//! the executor interpolates), and the plan has at most [`MAX_PLAN_STEPS`] steps of at most
//! [`MAX_STEP_DURATION_S`] each and [`MAX_PLAN_DURATION_S`] in all.
//!
//! # Invariant
//! A `ValidatedPlan` is built only here, from a plan that passed every check; `joints_at` returns
//! exactly the joints the checks saw (analytic along joint moves, linear between the checked samples
//! along straight moves).

use nalgebra::{IsometryMatrix3, Translation3, Vector3, Vector6};
use serde::Serialize;

use crate::error::ValidationError;
use crate::ik::{Branch, branch_of, solve_on_branch_unchecked};
use crate::kinematics::{Joints, TIP_OFFSET_M, dh_frames, jacobian_of_frames, tip_matrix, tip_position};
use crate::limits::{
    JOINT_POSITION_LIMITS_RAD, JOINT_SPEED_LIMITS_RAD_S, MAX_GUARDED_SPEED_M_S, MAX_JOINT_ACCEL_RAD_S2,
    MAX_TOOL_ACCEL_M_S2, MAX_TOOL_SPEED_M_S, SAFETY_BOX,
};
use crate::motion::{ActionPlan, MotionPlan, Phase, Step, StepKind};
use crate::profile::Trapezoid;

/// The most steps a plan may have.
pub const MAX_PLAN_STEPS: usize = 1024;

/// The longest a single step may take, seconds.
pub const MAX_STEP_DURATION_S: f64 = 60.0;

/// The longest a whole plan may take, seconds (a 20-action plan takes about 250 s).
pub const MAX_PLAN_DURATION_S: f64 = 1800.0;

/// Joint moves are checked every this much of the leading joint's travel, radians.
const JOINT_SAMPLE_RAD: f64 = 0.001;
/// Straight moves are sampled at least every this much of the tip's travel, metres.
const STRAIGHT_SAMPLE_M: f64 = 0.001;
/// …and at least every this long, seconds (finer than a 240 Hz physics step).
const STRAIGHT_SAMPLE_S: f64 = 0.004;

/// A motion plan that passed [`validate`]. It cannot be built or changed any other way.
#[derive(Debug, Clone, Serialize)]
pub struct ValidatedPlan {
    start_joints: Joints,
    steps: Vec<ValidatedStep>,
    actions: Vec<ActionPlan>,
    duration_s: f64,
    #[serde(skip)]
    source: MotionPlan,
}

/// One checked step: its labels, where it starts and ends, and how long it takes.
#[derive(Debug, Clone, Serialize)]
pub struct ValidatedStep {
    action_idx: Option<usize>,
    phase: Phase,
    kind: StepKind,
    start_s: f64,
    duration_s: f64,
    start_joints: Joints,
    end_joints: Joints,
    start_tip_m: [f64; 3],
    end_tip_m: [f64; 3],
    #[serde(skip)]
    motion: Motion,
}

/// How a step's joints follow from time.
#[derive(Debug, Clone)]
enum Motion {
    /// `from + (to − from)·profile(t)/lead_rad`.
    Joint {
        to: Joints,
        profile: Trapezoid,
        lead_rad: f64,
    },
    /// Linear between samples taken every `sample_dt_s`.
    Straight { samples: Vec<Joints>, sample_dt_s: f64 },
    /// No motion.
    Still,
}

impl ValidatedPlan {
    /// The joints the plan starts from.
    pub fn start_joints(&self) -> Joints {
        self.start_joints
    }

    /// The joints the plan ends at.
    pub fn end_joints(&self) -> Joints {
        self.steps.last().map_or(self.start_joints, |s| s.end_joints)
    }

    /// The steps in order.
    pub fn steps(&self) -> &[ValidatedStep] {
        &self.steps
    }

    /// The planned outcome of each requested action (indexed by `ValidatedStep::action_idx`).
    pub fn actions(&self) -> &[ActionPlan] {
        &self.actions
    }

    /// The whole plan's duration, seconds.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// The joints `t_s` seconds into step `step_idx` (clamped to the step's span); `None` if there is
    /// no such step.
    pub fn joints_at(&self, step_idx: usize, t_s: f64) -> Option<Joints> {
        self.steps.get(step_idx).map(|s| s.joints_at(t_s))
    }

    /// The index of the first step of action `action_idx`, if it has motion.
    pub fn first_step_of_action(&self, action_idx: usize) -> Option<usize> {
        self.steps.iter().position(|s| s.action_idx == Some(action_idx))
    }

    /// The index of the first step after `step_idx` that serves another action (or the final move
    /// home), `steps().len()` if none: where to resume after giving up on an action (a failed grasp).
    pub fn next_action_step(&self, step_idx: usize) -> usize {
        let action = self.steps.get(step_idx).map(|s| s.action_idx);
        (step_idx + 1..self.steps.len())
            .find(|&k| Some(self.steps[k].action_idx) != action)
            .unwrap_or(self.steps.len())
    }

    /// The rest of the plan from step `step_idx` on, started from the joints the arm actually has
    /// (after a guarded move stopped at contact, or to skip to a later action), and validated again.
    /// A straight move keeps its target point and takes its orientation from `actual_joints`; a joint
    /// move keeps its target joints. Step indices of the result count from its own start.
    pub fn resume_from(&self, step_idx: usize, actual_joints: &Joints) -> Result<ValidatedPlan, ValidationError> {
        let Some(rest) = self.source.steps.get(step_idx..) else {
            return Err(ValidationError::NoSuchStep {
                step: step_idx,
                n_steps: self.source.steps.len(),
            });
        };
        // Steps up to and including the first joint move depend on where the arm starts. A joint move
        // ends at its target whatever its start, so every step after it is exactly as checked before.
        let n_dependent = rest
            .iter()
            .position(|s| matches!(s.kind, StepKind::Joint { .. }))
            .map_or(rest.len(), |k| k + 1);
        let mut steps = check_steps(actual_joints, &rest[..n_dependent], 0)?;
        let mut clock_s = steps.last().map_or(0.0, |s| s.start_s + s.duration_s);
        for checked in &self.steps[step_idx + n_dependent..] {
            let mut step = checked.clone();
            step.start_s = clock_s;
            clock_s += step.duration_s;
            steps.push(step);
        }
        let source = MotionPlan {
            start_joints: *actual_joints,
            steps: rest.to_vec(),
            actions: self.source.actions.clone(),
        };
        Ok(ValidatedPlan {
            start_joints: *actual_joints,
            steps,
            actions: source.actions.clone(),
            duration_s: clock_s,
            source,
        })
    }
}

impl ValidatedStep {
    /// The request this step serves (`None`: the final return home).
    pub fn action_idx(&self) -> Option<usize> {
        self.action_idx
    }

    /// What the step is for.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The step as planned.
    pub fn kind(&self) -> &StepKind {
        &self.kind
    }

    /// A guarded move: stop it at contact, then `resume_from` the next step.
    pub fn stops_on_contact(&self) -> bool {
        matches!(
            self.kind,
            StepKind::Straight {
                stops_on_contact: true,
                ..
            }
        )
    }

    /// `Some(on)` for a suction switch.
    pub fn suction(&self) -> Option<bool> {
        match self.kind {
            StepKind::Suction { on } => Some(on),
            _ => None,
        }
    }

    /// When the step starts, seconds from the plan's start.
    pub fn start_s(&self) -> f64 {
        self.start_s
    }

    /// How long it takes, seconds (0 for a suction switch).
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// Joints at the start.
    pub fn start_joints(&self) -> Joints {
        self.start_joints
    }

    /// Joints at the end.
    pub fn end_joints(&self) -> Joints {
        self.end_joints
    }

    /// The joints `t_s` seconds into the step (clamped to its span).
    pub fn joints_at(&self, t_s: f64) -> Joints {
        // A NaN time is an executor's bug; it gets the step's start rather than NaN joints.
        let t_s = if t_s.is_nan() {
            0.0
        } else {
            t_s.clamp(0.0, self.duration_s)
        };
        match &self.motion {
            Motion::Still => self.start_joints,
            Motion::Joint { to, profile, lead_rad } => {
                let fraction = if *lead_rad > 0.0 {
                    profile.position_at(t_s) / lead_rad
                } else {
                    1.0
                };
                lerp(&self.start_joints, to, fraction)
            }
            Motion::Straight { samples, sample_dt_s } => {
                let last = samples.len() - 1;
                let k_float = t_s / sample_dt_s;
                let k = (k_float.floor() as usize).min(last);
                if k == last {
                    samples[last]
                } else {
                    lerp(&samples[k], &samples[k + 1], k_float - k as f64)
                }
            }
        }
    }
}

fn lerp(a: &Joints, b: &Joints, fraction: f64) -> Joints {
    std::array::from_fn(|i| a[i] + (b[i] - a[i]) * fraction)
}

/// Checks a motion plan and, if it passes, makes it executable. See the module doc for the checks.
pub fn validate(plan: &MotionPlan) -> Result<ValidatedPlan, ValidationError> {
    if plan.steps.len() > MAX_PLAN_STEPS {
        return Err(ValidationError::TooManySteps {
            n_steps: plan.steps.len(),
            cap: MAX_PLAN_STEPS,
        });
    }
    let steps = check_steps(&plan.start_joints, &plan.steps, 0)?;
    let duration_s = steps.last().map_or(0.0, |s| s.start_s + s.duration_s);
    Ok(ValidatedPlan {
        start_joints: plan.start_joints,
        steps,
        actions: plan.actions.clone(),
        duration_s,
        source: plan.clone(),
    })
}

/// Checks steps from `start`; `first_idx` numbers the first step in errors. Used by `validate` and
/// by the planner to decide whether an action can be carried out.
pub(crate) fn check_steps(
    start: &Joints,
    steps: &[Step],
    first_idx: usize,
) -> Result<Vec<ValidatedStep>, ValidationError> {
    if !start.iter().all(|q| q.is_finite()) {
        return Err(ValidationError::NotFinite {
            step: None,
            field: "start_joints",
        });
    }
    check_pose(None, 0.0, start)?;
    let mut out = Vec::with_capacity(steps.len());
    let mut joints = *start;
    let mut clock_s = 0.0;
    for (offset, step) in steps.iter().enumerate() {
        let checked = check_step(first_idx + offset, step, &joints, clock_s)?;
        joints = checked.end_joints;
        clock_s += checked.duration_s;
        if clock_s > MAX_PLAN_DURATION_S {
            return Err(ValidationError::PlanTooLong {
                step: first_idx + offset,
                cap_s: MAX_PLAN_DURATION_S,
            });
        }
        out.push(checked);
    }
    Ok(out)
}

fn check_step(idx: usize, step: &Step, from: &Joints, start_s: f64) -> Result<ValidatedStep, ValidationError> {
    let (motion, duration_s, end_joints) = match step.kind {
        StepKind::Joint {
            to,
            speed_rad_s,
            accel_rad_s2,
        } => check_joint_move(idx, from, &to, speed_rad_s, accel_rad_s2)?,
        StepKind::Straight {
            to_tip_m,
            speed_m_s,
            accel_m_s2,
            stops_on_contact,
        } => check_straight_move(idx, from, to_tip_m, speed_m_s, accel_m_s2, stops_on_contact)?,
        StepKind::Suction { .. } => (Motion::Still, 0.0, *from),
    };
    Ok(ValidatedStep {
        action_idx: step.action_idx,
        phase: step.phase,
        kind: step.kind,
        start_s,
        duration_s,
        start_joints: *from,
        end_joints,
        start_tip_m: tip_position(from).coords.into(),
        end_tip_m: tip_position(&end_joints).coords.into(),
        motion,
    })
}

fn check_rate(idx: usize, field: &'static str, value: f64, cap: f64) -> Result<(), ValidationError> {
    if !value.is_finite() {
        return Err(ValidationError::NotFinite { step: Some(idx), field });
    }
    if value <= 0.0 || value > cap {
        return Err(ValidationError::BadRate {
            step: idx,
            field,
            value,
            cap,
        });
    }
    Ok(())
}

fn check_duration(idx: usize, duration_s: f64) -> Result<(), ValidationError> {
    if duration_s > MAX_STEP_DURATION_S || !duration_s.is_finite() {
        return Err(ValidationError::TooLong {
            step: idx,
            duration_s,
            cap_s: MAX_STEP_DURATION_S,
        });
    }
    Ok(())
}

/// Joint limits and the tool point inside the box, at one sample.
fn check_pose(step: Option<usize>, t_s: f64, joints: &Joints) -> Result<(), ValidationError> {
    check_limits(step, t_s, joints)?;
    check_tip(step, t_s, &tip_position(joints).coords)
}

fn check_limits(step: Option<usize>, t_s: f64, joints: &Joints) -> Result<(), ValidationError> {
    for (joint, (&angle_rad, [lo, hi])) in joints.iter().zip(JOINT_POSITION_LIMITS_RAD).enumerate() {
        if !(lo..=hi).contains(&angle_rad) {
            return Err(ValidationError::OutsideJointLimits {
                step,
                t_s,
                joint,
                angle_rad,
            });
        }
    }
    Ok(())
}

fn check_tip(step: Option<usize>, t_s: f64, tip_m: &Vector3<f64>) -> Result<(), ValidationError> {
    if !SAFETY_BOX.contains(&(*tip_m).into()) {
        return Err(ValidationError::OutsideSafetyBox {
            step,
            t_s,
            tip_m: (*tip_m).into(),
        });
    }
    Ok(())
}

fn check_speeds(idx: usize, t_s: f64, speeds_rad_s: &Joints) -> Result<(), ValidationError> {
    for (joint, (&speed, limit)) in speeds_rad_s.iter().zip(JOINT_SPEED_LIMITS_RAD_S).enumerate() {
        if speed.is_nan() || speed.abs() > limit {
            return Err(ValidationError::TooFast {
                step: idx,
                t_s,
                joint,
                speed_rad_s: speed.abs(),
                limit_rad_s: limit,
            });
        }
    }
    Ok(())
}

fn check_joint_move(
    idx: usize,
    from: &Joints,
    to: &Joints,
    speed_rad_s: f64,
    accel_rad_s2: f64,
) -> Result<(Motion, f64, Joints), ValidationError> {
    if !to.iter().all(|q| q.is_finite()) {
        return Err(ValidationError::NotFinite {
            step: Some(idx),
            field: "to",
        });
    }
    check_rate(idx, "speed_rad_s", speed_rad_s, f64::MAX)?;
    check_rate(idx, "accel_rad_s2", accel_rad_s2, MAX_JOINT_ACCEL_RAD_S2)?;
    let deltas: Joints = std::array::from_fn(|i| to[i] - from[i]);
    let lead_rad = deltas.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
    let profile = Trapezoid::new(lead_rad, speed_rad_s, accel_rad_s2);
    // The target inside the limits bounds the travel, hence the number of samples below.
    check_limits(Some(idx), profile.duration_s(), to)?;
    check_duration(idx, profile.duration_s())?;
    // Every joint moves in proportion to the leading one, so its peak speed is its share of the peak.
    let peak_t_s = profile.duration_s() / 2.0;
    let peak_speeds: Joints = std::array::from_fn(|i| {
        if lead_rad > 0.0 {
            deltas[i] / lead_rad * profile.peak_speed()
        } else {
            0.0
        }
    });
    check_speeds(idx, peak_t_s, &peak_speeds)?;
    let n_samples = (lead_rad / JOINT_SAMPLE_RAD).ceil() as usize;
    for k in 0..=n_samples {
        let fraction = if n_samples == 0 {
            1.0
        } else {
            k as f64 / n_samples as f64
        };
        let t_s = profile.duration_s() * fraction; // label only: the sample is by distance
        check_pose(Some(idx), t_s, &lerp(from, to, fraction))?;
    }
    Ok((
        Motion::Joint {
            to: *to,
            profile,
            lead_rad,
        },
        profile.duration_s(),
        *to,
    ))
}

fn check_straight_move(
    idx: usize,
    from: &Joints,
    to_tip_m: [f64; 3],
    speed_m_s: f64,
    accel_m_s2: f64,
    stops_on_contact: bool,
) -> Result<(Motion, f64, Joints), ValidationError> {
    if !to_tip_m.iter().all(|v| v.is_finite()) {
        return Err(ValidationError::NotFinite {
            step: Some(idx),
            field: "to_tip_m",
        });
    }
    let speed_cap = if stops_on_contact {
        MAX_GUARDED_SPEED_M_S
    } else {
        MAX_TOOL_SPEED_M_S
    };
    check_rate(idx, "speed_m_s", speed_m_s, speed_cap)?;
    check_rate(idx, "accel_m_s2", accel_m_s2, MAX_TOOL_ACCEL_M_S2)?;
    let branch: Branch = branch_of(from).ok_or(ValidationError::SingularStart { step: idx })?;
    let start: IsometryMatrix3<f64> = tip_matrix(from);
    let travel = Vector3::from(to_tip_m) - start.translation.vector;
    let length_m = travel.norm();
    let direction = if length_m > 0.0 {
        travel / length_m
    } else {
        Vector3::zeros()
    };
    check_pose(Some(idx), 0.0, from)?;
    if length_m == 0.0 {
        return Ok((Motion::Still, 0.0, *from));
    }
    let profile = Trapezoid::new(length_m, speed_m_s, accel_m_s2);
    let duration_s = profile.duration_s();
    check_duration(idx, duration_s)?;
    let n_intervals = ((length_m / STRAIGHT_SAMPLE_M).ceil() as usize)
        .max((duration_s / STRAIGHT_SAMPLE_S).ceil() as usize)
        .max(1);
    let sample_dt_s = duration_s / n_intervals as f64;
    let mut samples = Vec::with_capacity(n_intervals + 1);
    samples.push(*from);
    for k in 1..=n_intervals {
        let t_s = sample_dt_s * k as f64;
        let distance = if k == n_intervals {
            length_m
        } else {
            profile.position_at(t_s)
        };
        let point = start.translation.vector + direction * distance;
        let pose = IsometryMatrix3::from_parts(Translation3::from(point), start.rotation);
        let previous = samples[k - 1];
        let broken = || ValidationError::StraightMoveBroken {
            step: idx,
            t_s,
            tip_m: point.into(),
        };
        let joints = solve_on_branch_unchecked(&pose, branch, &previous).ok_or_else(broken)?;
        check_limits(Some(idx), t_s, &joints)?;
        // The joints must put the tip on the line, tool orientation unchanged.
        let frames = dh_frames(&joints);
        let reached = frames[6] * Translation3::new(0.0, 0.0, TIP_OFFSET_M);
        let off_line_m = (reached.translation.vector - point).norm();
        let turned = (reached.rotation.matrix() - start.rotation.matrix()).norm();
        if !(off_line_m < 1e-9 && turned < 1e-9) {
            return Err(broken());
        }
        check_tip(Some(idx), t_s, &reached.translation.vector)?;
        // The executor interpolates linearly between samples: these are the speeds it commands.
        let between: Joints = std::array::from_fn(|i| (joints[i] - previous[i]) / sample_dt_s);
        check_speeds(idx, t_s, &between)?;
        // And the instantaneous joint speeds the tip's speed needs, through the Jacobian.
        let tip_velocity = direction * profile.speed_at(t_s);
        let twist = Vector6::new(tip_velocity.x, tip_velocity.y, tip_velocity.z, 0.0, 0.0, 0.0);
        let joint_speeds = jacobian_of_frames(&frames).lu().solve(&twist).ok_or_else(broken)?;
        check_speeds(idx, t_s, &std::array::from_fn(|i| joint_speeds[i]))?;
        samples.push(joints);
    }
    let end = *samples.last().unwrap_or(from);
    Ok((Motion::Straight { samples, sample_dt_s }, duration_s, end))
}
