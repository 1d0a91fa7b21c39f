//! Motion plans for a list of pick-and-place requests, Ravens' primitive made safe: per action a
//! joint move above the pick, a straight approach, a guarded descent until contact, suction on, a
//! straight lift, a joint move above the place, a straight approach, a guarded descent until the
//! held object touches, suction off and a straight retreat; a joint move home at the end.
//!
//! Transit heights are the highest the arm can reach (and follow straight down from) up to
//! `transit_above_tallest_m` above the tallest thing on the way: far table corners are out of reach
//! higher up. An action the arm cannot carry out within its limits gets no motion and the outcome
//! `Unreachable`; it is never planned as a wrong motion.

use std::f64::consts::{PI, TAU};

use nalgebra::{IsometryMatrix3, Point3, Translation3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::ik::{Branch, branch_of, nearest_solution, solve_on_branch};
use crate::kinematics::{HOME_JOINTS, Joints, ToolPose, tip_matrix};
use crate::limits::{
    JOINT_SPEED_LIMITS_RAD_S, MAX_GUARDED_SPEED_M_S, MAX_JOINT_ACCEL_RAD_S2, MAX_TOOL_ACCEL_M_S2, MAX_TOOL_SPEED_M_S,
    SAFETY_BOX,
};
use crate::motion::{ActionOutcome, ActionPlan, MotionPlan, Phase, Step, StepKind};
use crate::validate::check_steps;

/// One pick-and-place to plan, in world metres and radians.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PickPlaceRequest {
    /// The object picked (for labels only).
    pub object_id: String,
    /// Its centre.
    pub pick_xyz_m: [f64; 3],
    /// The height of its top face, where the cup seals.
    pub pick_top_z_m: f64,
    /// Its turn about z.
    pub pick_yaw_rad: f64,
    /// The centre it should have once put down (z as it will stand).
    pub place_xyz_m: [f64; 3],
    /// The turn about z it should have once put down; the tool turns by the difference from
    /// `pick_yaw_rad`, wrapped to [−π, π].
    pub place_yaw_rad: f64,
    /// Its full height: held by its top, its centre is half of this below the tip.
    pub held_height_m: f64,
    /// The highest top of anything on the table along the way (pick, place and between).
    pub obstacle_top_z_m: f64,
    /// The highest top of anything under the object's footprint at its place (a bowl's rim, the
    /// object it goes on), or 0 over bare table. The straight approach stops the approach gap
    /// above where the held object would first touch it; the guarded descent goes on from there.
    pub place_clearance_z_m: f64,
}

/// Speeds and distances of the primitive. `Default` gives UR's movej/movel defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MotionSettings {
    /// Joint moves: cruise speed of the leading joint (movej default 1.05 rad/s).
    pub joint_speed_rad_s: f64,
    /// Joint moves: acceleration of the leading joint (movej default 1.4 rad/s²).
    pub joint_accel_rad_s2: f64,
    /// Straight moves: tip speed (movel default 0.25 m/s).
    pub straight_speed_m_s: f64,
    /// Straight moves: tip acceleration (movel default 1.2 m/s²).
    pub straight_accel_m_s2: f64,
    /// Guarded descents: tip speed (at most 0.05 m/s).
    pub guarded_speed_m_s: f64,
    /// Guarded descents: tip acceleration.
    pub guarded_accel_m_s2: f64,
    /// The straight approach stops this far above the expected contact; the guarded descent goes on.
    pub approach_gap_m: f64,
    /// A guarded descent may go this far below the expected contact (never below the safety box).
    pub overtravel_m: f64,
    /// Transit heights are at most this far above the tallest thing on the way.
    pub transit_above_tallest_m: f64,
    /// Transit heights are searched downwards in steps of this.
    pub transit_search_step_m: f64,
}

impl Default for MotionSettings {
    fn default() -> Self {
        Self {
            joint_speed_rad_s: 1.05,
            joint_accel_rad_s2: 1.4,
            straight_speed_m_s: 0.25,
            straight_accel_m_s2: 1.2,
            guarded_speed_m_s: 0.05,
            guarded_accel_m_s2: 1.2,
            approach_gap_m: 0.03,
            overtravel_m: 0.02,
            transit_above_tallest_m: 0.25,
            transit_search_step_m: 0.01,
        }
    }
}

/// A request the planner cannot read.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlanError {
    /// A number of a request (or the start joints) is a NaN or an infinity.
    #[error("request {action_idx:?}: {field} is not finite")]
    NotFinite {
        /// The request (`None`: the start joints).
        action_idx: Option<usize>,
        /// The field.
        field: &'static str,
    },
    /// A speed, acceleration or distance of the settings is not positive and finite, or a rate is
    /// above the cap the validator applies.
    #[error("settings: {field} = {value} is outside (0, {cap}]")]
    BadSetting {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The largest value allowed.
        cap: f64,
    },
    /// A held height is negative.
    #[error("request {action_idx}: held_height_m = {value} is negative")]
    NegativeHeight {
        /// The request.
        action_idx: usize,
        /// The value given.
        value: f64,
    },
}

/// The tool's yaw at the home joints (the tool's x axis along −y of the world).
pub const HOME_TOOL_YAW_RAD: f64 = -PI / 2.0;

/// Planned points keep this far (m) inside the safety box's floor and ceiling, so that rounding in
/// inverse kinematics never puts a sample outside.
pub(crate) const BOX_MARGIN_M: f64 = 0.001;

/// How far (m) a joint move's tip may dip below the lower of its two ends before it is split at a
/// via pose; and how many times it may be halved.
const DIP_TOLERANCE_M: f64 = 0.01;
const MAX_SPLIT_DEPTH: u32 = 3;

/// Plans the requests in order from `start` (the arm's current joints), then a joint move home.
/// The result still has to pass [`crate::validate`].
pub fn plan_pick_places(
    start: &Joints,
    requests: &[PickPlaceRequest],
    settings: &MotionSettings,
) -> Result<MotionPlan, PlanError> {
    if !start.iter().all(|q| q.is_finite()) {
        return Err(PlanError::NotFinite {
            action_idx: None,
            field: "start_joints",
        });
    }
    check_settings(settings)?;
    for (i, r) in requests.iter().enumerate() {
        check_request(i, r)?;
    }
    let mut steps = Vec::new();
    let mut actions = Vec::with_capacity(requests.len());
    let mut joints = *start;
    for (i, request) in requests.iter().enumerate() {
        match plan_action(i, request, &joints, settings) {
            Ok((action_steps, transit_z_m, end)) => {
                steps.extend(action_steps);
                joints = end;
                actions.push(ActionPlan {
                    object_id: request.object_id.clone(),
                    outcome: ActionOutcome::Planned { transit_z_m },
                });
            }
            Err(reason) => actions.push(ActionPlan {
                object_id: request.object_id.clone(),
                outcome: ActionOutcome::Unreachable { reason },
            }),
        }
    }
    if let Some(home) = joint_move(None, Phase::Home, &joints, &HOME_JOINTS, settings, f64::NEG_INFINITY) {
        steps.extend(home);
    }
    Ok(MotionPlan {
        start_joints: *start,
        steps,
        actions,
    })
}

fn check_settings(s: &MotionSettings) -> Result<(), PlanError> {
    let fields = [
        (
            "joint_speed_rad_s",
            s.joint_speed_rad_s,
            JOINT_SPEED_LIMITS_RAD_S.iter().copied().fold(f64::INFINITY, f64::min),
        ),
        ("joint_accel_rad_s2", s.joint_accel_rad_s2, MAX_JOINT_ACCEL_RAD_S2),
        ("straight_speed_m_s", s.straight_speed_m_s, MAX_TOOL_SPEED_M_S),
        ("straight_accel_m_s2", s.straight_accel_m_s2, MAX_TOOL_ACCEL_M_S2),
        ("guarded_speed_m_s", s.guarded_speed_m_s, MAX_GUARDED_SPEED_M_S),
        ("guarded_accel_m_s2", s.guarded_accel_m_s2, MAX_TOOL_ACCEL_M_S2),
        ("approach_gap_m", s.approach_gap_m, 1.0),
        ("overtravel_m", s.overtravel_m, 1.0),
        ("transit_above_tallest_m", s.transit_above_tallest_m, 1.0),
        ("transit_search_step_m", s.transit_search_step_m, 1.0),
    ];
    for (field, value, cap) in fields {
        if !(value > 0.0 && value <= cap) {
            return Err(PlanError::BadSetting { field, value, cap });
        }
    }
    Ok(())
}

fn check_request(i: usize, r: &PickPlaceRequest) -> Result<(), PlanError> {
    let fields: [(&'static str, &[f64]); 8] = [
        ("pick_xyz_m", &r.pick_xyz_m),
        ("pick_top_z_m", std::slice::from_ref(&r.pick_top_z_m)),
        ("pick_yaw_rad", std::slice::from_ref(&r.pick_yaw_rad)),
        ("place_xyz_m", &r.place_xyz_m),
        ("place_yaw_rad", std::slice::from_ref(&r.place_yaw_rad)),
        ("held_height_m", std::slice::from_ref(&r.held_height_m)),
        ("obstacle_top_z_m", std::slice::from_ref(&r.obstacle_top_z_m)),
        ("place_clearance_z_m", std::slice::from_ref(&r.place_clearance_z_m)),
    ];
    for (field, values) in fields {
        if !values.iter().all(|v| v.is_finite()) {
            return Err(PlanError::NotFinite {
                action_idx: Some(i),
                field,
            });
        }
    }
    if r.held_height_m < 0.0 {
        return Err(PlanError::NegativeHeight {
            action_idx: i,
            value: r.held_height_m,
        });
    }
    Ok(())
}

fn wrap_to_pi(angle_rad: f64) -> f64 {
    (angle_rad + PI).rem_euclid(TAU) - PI
}

fn tool_pose(xy: [f64; 2], z_m: f64, yaw_rad: f64) -> IsometryMatrix3<f64> {
    ToolPose {
        tip_m: Point3::new(xy[0], xy[1], z_m),
        yaw_rad,
    }
    .to_matrix()
}

/// Where a put-down or pick happens: the contact pose's branch and joints, and the transit above.
struct Site {
    xy: [f64; 2],
    contact_z_m: f64,
    /// Where the straight approach ends and the guarded descent begins.
    approach_z_m: f64,
    transit_z_m: f64,
    above_joints: Joints,
}

/// The joints for a contact pose: on the branch of `near` if that reaches it, else the nearest
/// solution; wrist 3 unwrapped nearest `q6_near_rad`.
fn contact_joints(
    what: &str,
    pose: &IsometryMatrix3<f64>,
    near: &Joints,
    q6_near_rad: f64,
) -> Result<(Branch, Joints), String> {
    let mut reference = *near;
    reference[5] = q6_near_rad;
    let same_branch = branch_of(near).and_then(|b| solve_on_branch(pose, b, &reference).map(|q| (b, q)));
    match same_branch {
        Some(found) => Ok(found),
        None => nearest_solution(pose, &reference).map_err(|e| {
            let p = pose.translation.vector;
            format!("{what} at ({:.3}, {:.3}, {:.3}) m: {e}", p.x, p.y, p.z)
        }),
    }
}

/// The contact pose, then the highest transit pose straight above it, on the same branch, that a
/// straight move from the contact can follow. The guarded descent starts the approach gap above
/// `first_touch_z_m` (at least the contact height), where the first thing below could be met.
#[allow(clippy::too_many_arguments)]
fn site(
    what: &str,
    xy: [f64; 2],
    contact_z_m: f64,
    first_touch_z_m: f64,
    yaw_rad: f64,
    z_cap_m: f64,
    near: &Joints,
    q6_near_rad: f64,
    settings: &MotionSettings,
) -> Result<Site, String> {
    let (branch, contact_joints) = contact_joints(what, &tool_pose(xy, contact_z_m, yaw_rad), near, q6_near_rad)?;
    let lowest_z = contact_z_m.max(first_touch_z_m) + settings.approach_gap_m;
    let mut z = z_cap_m;
    while z >= lowest_z - 1e-12 {
        if let Some(above) = solve_on_branch(&tool_pose(xy, z, yaw_rad), branch, &contact_joints) {
            let rise = Step {
                action_idx: None,
                phase: Phase::Lift,
                kind: StepKind::Straight {
                    to_tip_m: [xy[0], xy[1], z],
                    speed_m_s: settings.straight_speed_m_s,
                    accel_m_s2: settings.straight_accel_m_s2,
                    stops_on_contact: false,
                },
            };
            if check_steps(&contact_joints, &[rise], 0).is_ok() {
                return Ok(Site {
                    xy,
                    contact_z_m,
                    approach_z_m: lowest_z,
                    transit_z_m: z,
                    above_joints: above,
                });
            }
        }
        z -= settings.transit_search_step_m;
    }
    Err(format!(
        "{what} at ({:.3}, {:.3}) m: no transit height from {lowest_z:.3} m up can be reached",
        xy[0], xy[1]
    ))
}

type ActionSteps = (Vec<Step>, [f64; 2], Joints);

fn plan_action(i: usize, r: &PickPlaceRequest, from: &Joints, s: &MotionSettings) -> Result<ActionSteps, String> {
    let tallest_m = r
        .obstacle_top_z_m
        .max(r.pick_top_z_m)
        .max(r.place_xyz_m[2] + r.held_height_m / 2.0);
    let z_cap_m = (tallest_m + s.transit_above_tallest_m).min(SAFETY_BOX.max_m[2] - BOX_MARGIN_M);
    let pick_xy = [r.pick_xyz_m[0], r.pick_xyz_m[1]];
    let place_xy = [r.place_xyz_m[0], r.place_xyz_m[1]];
    let place_contact_z = r.place_xyz_m[2] + r.held_height_m / 2.0;
    // The cup is round, so the tool's yaw at the pick is free; only the turn between pick and place
    // is asked for. Wrist 3 alone turns the tool about its axis (q6 = const − yaw), so a trial pick
    // yaw tells how far to shift both yaws for wrist 3 to turn symmetrically about zero, far from
    // its limits.
    let turn_rad = wrap_to_pi(r.place_yaw_rad - r.pick_yaw_rad);
    let trial_yaw = HOME_TOOL_YAW_RAD + r.pick_yaw_rad;
    let (_, trial_pick) = contact_joints("pick", &tool_pose(pick_xy, r.pick_top_z_m, trial_yaw), from, from[5])?;
    let (_, trial_place) = contact_joints(
        "place",
        &tool_pose(place_xy, place_contact_z, trial_yaw + turn_rad),
        &trial_pick,
        trial_pick[5],
    )?;
    let shift_rad = (trial_pick[5] + trial_place[5]) / 2.0;
    let pick_yaw = trial_yaw + shift_rad;
    let place_yaw = pick_yaw + turn_rad;
    let pick_q6 = trial_pick[5] - shift_rad;
    let place_q6 = trial_place[5] - shift_rad;
    let pick = site(
        "pick",
        pick_xy,
        r.pick_top_z_m,
        r.pick_top_z_m,
        pick_yaw,
        z_cap_m,
        from,
        pick_q6,
        s,
    )?;
    let place = site(
        "place",
        place_xy,
        place_contact_z,
        r.place_clearance_z_m + r.held_height_m,
        place_yaw,
        z_cap_m,
        &pick.above_joints,
        place_q6,
        s,
    )?;

    let mut steps = Vec::new();
    let reach = |steps: &mut Vec<Step>, phase, from: &Joints, to: &Joints, lower_z| {
        joint_move(Some(i), phase, from, to, s, lower_z)
            .map(|moves| steps.extend(moves))
            .ok_or_else(|| format!("no safe joint move for {phase:?}"))
    };
    let from_z = tip_matrix(from).translation.z;
    reach(
        &mut steps,
        Phase::AbovePick,
        from,
        &pick.above_joints,
        from_z.min(pick.transit_z_m),
    )?;
    descend_grip_rise(&mut steps, i, &pick, true, s);
    reach(
        &mut steps,
        Phase::AbovePlace,
        &pick.above_joints,
        &place.above_joints,
        pick.transit_z_m.min(place.transit_z_m),
    )?;
    descend_grip_rise(&mut steps, i, &place, false, s);

    // The whole action must pass the validator's checks, or it is not carried out at all.
    let checked = check_steps(from, &steps, 0).map_err(|e| e.to_string())?;
    let end = checked.last().map_or(*from, |c| c.end_joints());
    Ok((steps, [pick.transit_z_m, place.transit_z_m], end))
}

/// Straight approach, guarded descent, suction switch, straight rise back to the transit height.
fn descend_grip_rise(steps: &mut Vec<Step>, i: usize, site: &Site, picking: bool, s: &MotionSettings) {
    let [x, y] = site.xy;
    let lowest_z = (site.contact_z_m - s.overtravel_m).max(SAFETY_BOX.min_m[2] + BOX_MARGIN_M);
    let (approach, descend, switch, rise) = if picking {
        (Phase::ApproachPick, Phase::DescendPick, Phase::Grip, Phase::Lift)
    } else {
        (
            Phase::ApproachPlace,
            Phase::DescendPlace,
            Phase::Release,
            Phase::Retreat,
        )
    };
    let straight = |phase, z: f64, guarded: bool| Step {
        action_idx: Some(i),
        phase,
        kind: StepKind::Straight {
            to_tip_m: [x, y, z],
            speed_m_s: if guarded {
                s.guarded_speed_m_s
            } else {
                s.straight_speed_m_s
            },
            accel_m_s2: if guarded {
                s.guarded_accel_m_s2
            } else {
                s.straight_accel_m_s2
            },
            stops_on_contact: guarded,
        },
    };
    steps.push(straight(approach, site.approach_z_m, false));
    steps.push(straight(descend, lowest_z, true));
    steps.push(Step {
        action_idx: Some(i),
        phase: switch,
        kind: StepKind::Suction { on: picking },
    });
    steps.push(straight(rise, site.transit_z_m, false));
}

/// A joint move from `from` to `to` that keeps the tip inside the safety box and no more than
/// `DIP_TOLERANCE_M` below `lower_z_m`, split at via poses (straight-line interpolated tool poses)
/// where it would not; `None` when even the split moves fail.
pub(crate) fn joint_move(
    action_idx: Option<usize>,
    phase: Phase,
    from: &Joints,
    to: &Joints,
    s: &MotionSettings,
    lower_z_m: f64,
) -> Option<Vec<Step>> {
    let mut out = Vec::new();
    let split = JointMoveSplit {
        action_idx,
        phase,
        s,
        lower_z_m,
    };
    split.split(from, to, MAX_SPLIT_DEPTH, &mut out).then_some(out)
}

/// What every piece of one split joint move shares: whose step it is, its phase, its speeds, and
/// the height its tip may not dip more than `DIP_TOLERANCE_M` below.
struct JointMoveSplit<'a> {
    action_idx: Option<usize>,
    phase: Phase,
    s: &'a MotionSettings,
    lower_z_m: f64,
}

impl JointMoveSplit<'_> {
    /// Pushes the move from `from` to `to` onto `out`, split in two at a via pose (at most
    /// `depth` times deep) where it fails the checks; false when even the split moves fail.
    fn split(&self, from: &Joints, to: &Joints, depth: u32, out: &mut Vec<Step>) -> bool {
        let step = Step {
            action_idx: self.action_idx,
            phase: self.phase,
            kind: StepKind::Joint {
                to: *to,
                speed_rad_s: self.s.joint_speed_rad_s,
                accel_rad_s2: self.s.joint_accel_rad_s2,
            },
        };
        let check = check_steps(from, &[step], 0);
        let low = lowest_tip_z(from, to);
        let passes = check.is_ok() && low >= self.lower_z_m - DIP_TOLERANCE_M;
        if passes {
            out.push(step);
            return true;
        }
        if depth == 0 {
            return false;
        }
        // Via pose: halfway along the straight line between the two tips, yaw halfway, nearest
        // the halfway joints.
        let (a, b) = (tip_matrix(from), tip_matrix(to));
        let mid_xyz = (a.translation.vector + b.translation.vector) / 2.0;
        let yaw_a = yaw_of(&a);
        let mid_yaw = yaw_a + wrap_to_pi(yaw_of(&b) - yaw_a) / 2.0;
        let halfway: Joints = std::array::from_fn(|k| (from[k] + to[k]) / 2.0);
        let via_pose = IsometryMatrix3::from_parts(
            Translation3::from(mid_xyz),
            tool_pose([0.0, 0.0], 0.0, mid_yaw).rotation,
        );
        let Ok((_, via)) = nearest_solution(&via_pose, &halfway) else {
            return false;
        };
        self.split(from, &via, depth - 1, out) && self.split(&via, to, depth - 1, out)
    }
}

fn yaw_of(tip: &IsometryMatrix3<f64>) -> f64 {
    let m = tip.rotation.matrix();
    m[(1, 0)].atan2(m[(0, 0)])
}

/// The lowest tip height along a joint move, sampled as finely as the validator does.
fn lowest_tip_z(from: &Joints, to: &Joints) -> f64 {
    let lead_rad = from.iter().zip(to).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    let n = (lead_rad / 0.002).ceil().max(1.0) as usize;
    (0..=n)
        .map(|k| {
            let f = k as f64 / n as f64;
            let q: Joints = std::array::from_fn(|j| from[j] + (to[j] - from[j]) * f);
            tip_matrix(&q).translation.z
        })
        .fold(f64::INFINITY, f64::min)
}
