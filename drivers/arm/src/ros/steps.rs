//! A ROS 2 arm's steps: one per pick-and-place (then the way home), each a list of operations sent
//! in order — MoveIt trajectories (IK for every waypoint, a straight Cartesian path per segment,
//! checked and re-timed by us) and the adapter's gripper commands — with the exact JSON that will
//! be sent, which the preview's digest covers.

use nalgebra::{Isometry3, Point3, Vector3};
use serde::Serialize;
use serde_json::{Value, json};
use srem_plan::Scene;
use srem_robot::{Phase, SAFETY_BOX, ToolPose, ValidatedPlan};

use super::adapter::{Adapter, Gripper};
use super::config::RosConfig;
use super::msgs::{Duration, ExecuteTrajectoryGoal, JointTrajectory, JointTrajectoryPoint, RobotTrajectory, types};
use super::retime::{Caps, Timed, retime};
use crate::driver::{StepCommon, StepInfo};
use crate::envelope::BaseEnvelope;
use crate::error::{ArmError, Result};
use crate::frames::Calibration;
use crate::toolpath::{Pace, ToolGroup, ToolMove, tool_groups};

/// A returned Cartesian path's tool may leave the straight segment by at most this, metres.
pub const PATH_TOLERANCE_M: f64 = 0.002;
/// Cartesian paths are asked with points at most this far apart, metres.
pub const CARTESIAN_MAX_STEP_M: f64 = 0.005;
/// MoveIt's joint-jump detection (`jump_threshold`; 0 would disable it).
pub const JUMP_THRESHOLD: f64 = 2.0;
/// Time a vacuum takes to build or release, seconds.
const VACUUM_SETTLE_S: f64 = 0.3;

/// What a step does, in order.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "op", rename_all = "snake_case")]
pub enum RosOp {
    /// `/execute_trajectory` with this goal.
    Trajectory {
        /// The goal's `args` (a `moveit_msgs/action/ExecuteTrajectory` goal), exactly as sent.
        goal: Value,
        /// Its duration, seconds.
        duration_s: f64,
        /// The joints it starts at.
        first_joints_rad: Vec<f64>,
        /// The joints it ends at.
        last_joints_rad: Vec<f64>,
        /// Its fastest joint at a point or over an interval, rad/s (under the cap).
        max_joint_speed_rad_s: f64,
        /// The tool's fastest sampled speed, m/s.
        max_tool_speed_m_s: f64,
    },
    /// The gripper: a service call or an action goal.
    Gripper {
        /// Closing (grip / vacuum on) or opening.
        close: bool,
        /// What is sent.
        request: GripperRequest,
        /// How long it is given, seconds.
        duration_s: f64,
    },
}

/// A gripper command as sent.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum GripperRequest {
    /// `call_service`.
    Service {
        /// The service.
        service: String,
        /// Its arguments.
        args: Value,
    },
    /// `send_action_goal`.
    Action {
        /// The action.
        action: String,
        /// Its type.
        action_type: String,
        /// The goal.
        args: Value,
    },
}

/// One step of a ROS 2 arm.
#[derive(Debug, Clone, Serialize)]
pub struct RosStep {
    /// Its index, action, object, tool path and predicted duration.
    #[serde(flatten)]
    pub common: StepCommon,
    /// What is sent, in order.
    pub ops: Vec<RosOp>,
    /// One line per operation: a comment, then the exact JSON sent.
    #[serde(skip)]
    pub text: String,
}

impl StepInfo for RosStep {
    fn common(&self) -> &StepCommon {
        &self.common
    }
    fn sent_text(&self) -> &str {
        &self.text
    }
}

/// What MoveIt answers, behind a trait so the step builder is pure and testable.
pub trait MoveIt {
    /// `/compute_ik` of a tip pose (planning frame), seeded with `seed`; the joints.
    fn ik(&mut self, pose: &Isometry3<f64>, seed: &[f64]) -> impl Future<Output = Result<Vec<f64>>> + Send;
    /// `/compute_cartesian_path` from `start` straight to `pose`: the points' joints, and the
    /// fraction achieved.
    fn cartesian(
        &mut self,
        start: &[f64],
        pose: &Isometry3<f64>,
    ) -> impl Future<Output = Result<(Vec<Vec<f64>>, f64)>> + Send;
    /// `/compute_fk` of the tip for joints: its pose in the planning frame.
    fn fk(&mut self, joints: &[f64]) -> impl Future<Output = Result<Isometry3<f64>>> + Send;
}

/// Everything the step builder needs besides MoveIt.
pub struct StepInputs<'a> {
    /// The config (limits, grasp).
    pub config: &'a RosConfig,
    /// The adapter (joint names, gripper).
    pub adapter: &'a Adapter,
    /// Table ↔ planning frame.
    pub calibration: &'a Calibration,
    /// Where a tool point sent to MoveIt or the controller may be, planning frame.
    pub envelope: &'a BaseEnvelope,
    /// The planner's approach gap, metres.
    pub approach_gap_m: f64,
    /// The joints now.
    pub start_joints: Vec<f64>,
}

/// One straight segment, checked and re-timed: the joints of its points, their tool points by FK
/// (planning frame), its timing and fastest tool speed, and what it is called in a refusal.
struct Segment {
    points: Vec<Vec<f64>>,
    tool_base_m: Vec<[f64; 3]>,
    timed: Timed,
    tool_speed_m_s: f64,
    what: String,
}

/// The steps of `plan` on `scene`: every waypoint inside the envelope (before MoveIt hears of
/// it) and through IK, every segment a straight Cartesian path, each checked (complete, no joint
/// jump, straight within 2 mm, inside the safety box) and re-timed under the caps, every joint set
/// of a trajectory goal inside the envelope by FK; gripper commands between.
pub async fn build_steps(
    moveit: &mut impl MoveIt,
    inputs: &StepInputs<'_>,
    plan: &ValidatedPlan,
    scene: &Scene,
) -> Result<Vec<RosStep>> {
    let cfg = inputs.config;
    let cal = inputs.calibration;
    let to_table = |base: &Isometry3<f64>| cal.base_from_table.inverse() * base;
    let start_tip_base = moveit.fk(&inputs.start_joints).await?;
    let start_tip_table = to_table(&start_tip_base);
    // The tool point of `joints`, planning frame (the joint set a trajectory starts at).
    let mut joints_tip_base_m: [f64; 3] = point(&start_tip_base);
    let groups = tool_groups(plan, inputs.approach_gap_m, cfg.limits.press_m);
    let mut joints = inputs.start_joints.clone();
    let mut at_table = start_tip_table;
    let mut steps = Vec::with_capacity(groups.len());
    for (index, group) in groups.iter().enumerate() {
        let object = group
            .action_idx
            .and_then(|a| plan.actions().get(a))
            .map(|a| a.object_id.clone());
        let grasp = match (&inputs.adapter.gripper, &object) {
            (Gripper::FrankaHand { .. } | Gripper::GripperCommand { .. }, Some(id)) => {
                Some(parallel_grasp(cfg, scene, id, group)?)
            }
            _ => None,
        };
        let mut ops = Vec::new();
        let mut path_table_m = vec![point(&at_table)];
        let mut segments: Vec<Segment> = Vec::new();
        if let Some(g) = &grasp {
            ops.push(gripper_op(inputs, false, g.open_width_m));
        }
        for m in &group.moves {
            match m {
                ToolMove::Grip { on } => {
                    flush(&mut ops, &mut segments, inputs)?;
                    let width = grasp
                        .as_ref()
                        .map_or(0.0, |g| if *on { g.width_m } else { g.open_width_m });
                    ops.push(gripper_op(inputs, *on, width));
                }
                ToolMove::To {
                    tip_in_table,
                    pace,
                    phase,
                } => {
                    let target_table = if *phase == Phase::Home {
                        start_tip_table
                    } else {
                        let mut t = ToolPose {
                            tip_m: Point3::from(tip_in_table.translation.vector),
                            yaw_rad: ToolPose::yaw_of(tip_in_table),
                        };
                        if let Some(g) = &grasp {
                            t.yaw_rad += g.yaw_offset_rad;
                            if matches!(phase, Phase::DescendPick | Phase::DescendPlace) {
                                t.tip_m.z -= g.depth_m;
                            }
                        }
                        t.to_isometry()
                    };
                    let target_base = cal.base_from_table * target_table;
                    let what = format!("step {index} ({phase:?})");
                    // The envelope, before any request carrying the pose leaves.
                    inputs.envelope.check(point(&target_base)).map_err(|e| {
                        ArmError::path(
                            &what,
                            format!(
                                "the waypoint for /compute_ik and /compute_cartesian_path is outside the envelope: {e}"
                            ),
                        )
                    })?;
                    // Reachability of the waypoint itself, seeded with where the arm will be.
                    moveit
                        .ik(&target_base, &joints)
                        .await
                        .map_err(|e| e.context(format!("{what}: no IK solution for the waypoint")))?;
                    let (mut points, fraction) = moveit.cartesian(&joints, &target_base).await?;
                    if fraction < 1.0 {
                        return Err(ArmError::path(
                            &what,
                            format!(
                                "MoveIt's Cartesian path covers {:.1} % of the straight segment (refused below 100 %)",
                                fraction * 100.0
                            ),
                        ));
                    }
                    let mut tool_m = check_path(moveit, &points, &joints, &at_table, &target_table, cal, &what).await?;
                    // The path starts exactly where the previous one ended (it is within 0.01 rad
                    // of it): the trajectories join without a gap.
                    if let Some(first) = points.first_mut() {
                        first.clone_from(&joints);
                    }
                    if let Some(first) = tool_m.first_mut() {
                        *first = joints_tip_base_m;
                    }
                    let end = points.last().cloned().unwrap_or_else(|| joints.clone());
                    let caps = Caps {
                        joint_speed_rad_s: vec![cfg.ros.joint_speed_rad_s; joints.len()],
                        tool_speed_m_s: match pace {
                            Pace::Travel => cfg.limits.travel_speed_m_s,
                            Pace::Approach => cfg.limits.approach_speed_m_s,
                        },
                        tool_accel_m_s2: cfg.limits.accel_m_s2,
                    };
                    let timed = retime(&points, &tool_m, &caps).map_err(|e| e.context(what.clone()))?;
                    let speed = max_tool_speed(&tool_m, &timed);
                    joints_tip_base_m = tool_m.last().copied().unwrap_or(joints_tip_base_m);
                    segments.push(Segment {
                        points,
                        tool_base_m: tool_m,
                        timed,
                        tool_speed_m_s: speed,
                        what,
                    });
                    joints = end;
                    at_table = target_table;
                    path_table_m.push(point(&at_table));
                }
            }
        }
        flush(&mut ops, &mut segments, inputs)?;
        let predicted_s = ops
            .iter()
            .map(|o| match o {
                RosOp::Trajectory { duration_s, .. } | RosOp::Gripper { duration_s, .. } => *duration_s,
            })
            .sum();
        let text = step_text(index, object.as_deref(), &ops);
        steps.push(RosStep {
            common: StepCommon {
                index,
                action_idx: group.action_idx,
                object_id: object,
                path_table_m,
                predicted_s,
            },
            ops,
            text,
        });
    }
    Ok(steps)
}

fn point(p: &Isometry3<f64>) -> [f64; 3] {
    p.translation.vector.into()
}

/// The largest difference of two joint vectors, radians (infinite when their lengths differ).
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    if a.len() != b.len() {
        return f64::INFINITY;
    }
    a.iter().zip(b).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
}

/// Checks a returned path: it starts at `start`, every point's tool (by FK) stays within
/// [`PATH_TOLERANCE_M`] of the straight segment and inside the safety box, and it ends at the
/// target. Returns the tool positions in the planning frame.
pub(super) async fn check_path(
    moveit: &mut impl MoveIt,
    points: &[Vec<f64>],
    start: &[f64],
    from_table: &Isometry3<f64>,
    to_table: &Isometry3<f64>,
    cal: &Calibration,
    what: &str,
) -> Result<Vec<[f64; 3]>> {
    let Some(first) = points.first() else {
        return Err(ArmError::path(what, "MoveIt returned an empty Cartesian path"));
    };
    if first.len() != start.len() || max_abs_diff(first, start) > 0.01 {
        return Err(ArmError::path(
            what,
            "the Cartesian path does not start where the arm is (> 0.01 rad off)",
        ));
    }
    let a = from_table.translation.vector;
    let b = to_table.translation.vector;
    let mut tool_m = Vec::with_capacity(points.len());
    for (i, q) in points.iter().enumerate() {
        let tip_base = moveit.fk(q).await?;
        let tip_table = cal.base_from_table.inverse() * tip_base;
        let p = tip_table.translation.vector;
        let off = distance_to_segment(&p, &a, &b);
        if off > PATH_TOLERANCE_M {
            return Err(ArmError::path(
                what,
                format!(
                    "point {i} of MoveIt's Cartesian path leaves the straight segment by {:.1} mm (> 2 mm)",
                    off * 1000.0
                ),
            ));
        }
        if !SAFETY_BOX.contains(&Point3::from(p)) {
            return Err(ArmError::path(
                what,
                format!(
                    "point {i} passes ({:.3}, {:.3}, {:.3}) m on the table, outside the safety box",
                    p.x, p.y, p.z
                ),
            ));
        }
        tool_m.push(tip_base.translation.vector.into());
    }
    if let Some(last) = tool_m.last() {
        let off = (Vector3::from(*last) - (cal.base_from_table * to_table).translation.vector).norm();
        if off > PATH_TOLERANCE_M {
            return Err(ArmError::path(
                what,
                format!("the Cartesian path ends {:.1} mm from its waypoint", off * 1000.0),
            ));
        }
    }
    Ok(tool_m)
}

fn distance_to_segment(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}

fn max_tool_speed(tool_m: &[[f64; 3]], timed: &Timed) -> f64 {
    (1..tool_m.len())
        .map(|i| {
            (Vector3::from(tool_m[i]) - Vector3::from(tool_m[i - 1])).norm() / (timed.time_s[i] - timed.time_s[i - 1])
        })
        .fold(0.0, f64::max)
}

/// Refuses a trajectory goal with a joint set whose tool point (by FK, planning frame) is outside
/// the envelope, naming the segment and the point.
fn check_goal_envelope(segments: &[Segment], envelope: &BaseEnvelope) -> Result<()> {
    for s in segments {
        for (i, p) in s.tool_base_m.iter().enumerate() {
            if let Err(e) = envelope.check(*p) {
                return Err(ArmError::path(
                    &s.what,
                    format!("point {i} of the /execute_trajectory goal puts the tool outside the envelope: {e}"),
                ));
            }
        }
    }
    Ok(())
}

/// Appends the segments gathered so far as one trajectory (rest-to-rest at every waypoint), once
/// every joint set's tool point is inside the envelope.
fn flush(ops: &mut Vec<RosOp>, segments: &mut Vec<Segment>, inputs: &StepInputs<'_>) -> Result<()> {
    if segments.is_empty() {
        return Ok(());
    }
    check_goal_envelope(segments, inputs.envelope)?;
    let mut points = Vec::new();
    let mut t0 = 0.0;
    let mut max_joint = 0.0_f64;
    let mut max_tool = 0.0_f64;
    for (k, s) in segments.drain(..).enumerate() {
        let (positions, timed) = (s.points, s.timed);
        max_tool = max_tool.max(s.tool_speed_m_s);
        for w in 1..positions.len() {
            let dt = timed.time_s[w] - timed.time_s[w - 1];
            max_joint = positions[w]
                .iter()
                .zip(&positions[w - 1])
                .fold(max_joint, |m, (a, b)| m.max((a - b).abs() / dt));
        }
        for (i, q) in positions.iter().enumerate() {
            // A segment's first point is the previous one's last.
            if k > 0 && i == 0 {
                continue;
            }
            let v = &timed.velocity_rad_s[i];
            max_joint = v.iter().fold(max_joint, |m, x| m.max(x.abs()));
            points.push((q.clone(), v.clone(), t0 + timed.time_s[i]));
        }
        t0 += timed.duration_s();
    }
    let first = points.first().map(|p| p.0.clone()).unwrap_or_default();
    let last = points.last().map(|p| p.0.clone()).unwrap_or_default();
    let points = points
        .into_iter()
        .map(|(positions, velocities, t)| {
            Ok(JointTrajectoryPoint {
                positions,
                velocities,
                accelerations: Vec::new(),
                time_from_start: Duration::from_secs_f64(t)?,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let goal = ExecuteTrajectoryGoal {
        trajectory: RobotTrajectory {
            joint_trajectory: JointTrajectory {
                header: None,
                joint_names: inputs.adapter.joint_names.clone(),
                points,
            },
        },
    };
    let goal = serde_json::to_value(&goal).map_err(|error| ArmError::Json {
        context: "encoding the /execute_trajectory goal".into(),
        error,
    })?;
    ops.push(RosOp::Trajectory {
        goal,
        duration_s: t0,
        first_joints_rad: first,
        last_joints_rad: last,
        max_joint_speed_rad_s: max_joint,
        max_tool_speed_m_s: max_tool,
    });
    Ok(())
}

/// A parallel gripper's grasp of one object.
struct Grasp {
    width_m: f64,
    open_width_m: f64,
    depth_m: f64,
    yaw_offset_rad: f64,
}

/// Closes across the object's narrower side, `grasp.depth_m` below its top (at most half its
/// height); the tool turns by `yaw_offset_rad` from the plan's yaw for the whole action.
fn parallel_grasp(cfg: &RosConfig, scene: &Scene, id: &str, group: &ToolGroup) -> Result<Grasp> {
    let g = &cfg.grasp;
    let Some(o) = scene.objects.iter().find(|o| o.id == id) else {
        return Err(ArmError::Grasp {
            problem: format!("the plan moves {id:?}, which is not in the scene"),
        });
    };
    let (narrow, along_y) = if o.size[0] <= o.size[1] {
        (o.size[0], false)
    } else {
        (o.size[1], true)
    };
    let open = narrow + 2.0 * g.clearance_m;
    if open > g.max_width_m {
        return Err(ArmError::Grasp {
            problem: format!(
                "{id:?} is {:.0} mm across its narrower side: the gripper opens {:.0} mm, which leaves no {:.0} mm clearance each side",
                narrow * 1000.0,
                g.max_width_m * 1000.0,
                g.clearance_m * 1000.0
            ),
        });
    }
    // The fingers close along the tool's y axis, which points at yaw − π/2 when the tool points
    // down: line it up with the object's narrower axis.
    let narrow_axis = o.yaw + if along_y { std::f64::consts::FRAC_PI_2 } else { 0.0 };
    let wanted = narrow_axis + std::f64::consts::FRAC_PI_2;
    let plan_yaw = group
        .moves
        .iter()
        .find_map(|m| match m {
            ToolMove::To { tip_in_table, .. } => Some(ToolPose::yaw_of(tip_in_table)),
            ToolMove::Grip { .. } => None,
        })
        .unwrap_or(0.0);
    // Fingers are symmetric: the offset is taken modulo π, the smaller turn.
    let mut offset = (wanted - plan_yaw).rem_euclid(std::f64::consts::PI);
    if offset > std::f64::consts::FRAC_PI_2 {
        offset -= std::f64::consts::PI;
    }
    Ok(Grasp {
        width_m: narrow,
        open_width_m: open,
        depth_m: g.depth_m.min(0.5 * o.size[2]),
        yaw_offset_rad: offset,
    })
}

fn gripper_op(inputs: &StepInputs<'_>, close: bool, width_m: f64) -> RosOp {
    let g = &inputs.config.grasp;
    let (request, duration_s) = match &inputs.adapter.gripper {
        Gripper::UrSetIo { service, pin } => (
            GripperRequest::Service {
                service: service.clone(),
                args: json!({"fun": 1, "pin": pin, "state": if close { 1.0 } else { 0.0 }}),
            },
            VACUUM_SETTLE_S,
        ),
        Gripper::XarmVacuum { service } => (
            GripperRequest::Service {
                service: service.clone(),
                args: json!({"on": close, "wait": true, "timeout": 3.0, "delay_sec": 0.0}),
            },
            VACUUM_SETTLE_S,
        ),
        Gripper::FrankaHand {
            grasp_action,
            move_action,
        } => {
            let travel_s = inputs.config.grasp.max_width_m / g.speed_m_s;
            if close {
                (
                    GripperRequest::Action {
                        action: grasp_action.clone(),
                        action_type: types::FRANKA_GRASP.into(),
                        args: json!({"width": width_m, "epsilon": {"inner": 0.01, "outer": 0.01}, "speed": g.speed_m_s, "force": g.force_n}),
                    },
                    travel_s,
                )
            } else {
                (
                    GripperRequest::Action {
                        action: move_action.clone(),
                        action_type: types::FRANKA_MOVE.into(),
                        args: json!({"width": width_m, "speed": g.speed_m_s}),
                    },
                    travel_s,
                )
            }
        }
        Gripper::GripperCommand {
            action,
            closed_position,
            open_position,
            max_effort,
        } => (
            GripperRequest::Action {
                action: action.clone(),
                action_type: types::GRIPPER_COMMAND.into(),
                args: json!({"command": {"position": if close { *closed_position } else { *open_position }, "max_effort": max_effort}}),
            },
            1.0,
        ),
    };
    RosOp::Gripper {
        close,
        request,
        duration_s,
    }
}

fn step_text(index: usize, object: Option<&str>, ops: &[RosOp]) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(s, "# step {} ({})", index + 1, object.unwrap_or("home"));
    for op in ops {
        match op {
            RosOp::Trajectory {
                goal,
                duration_s,
                max_joint_speed_rad_s,
                max_tool_speed_m_s,
                ..
            } => {
                let n = goal["trajectory"]["joint_trajectory"]["points"]
                    .as_array()
                    .map_or(0, Vec::len);
                let _ = writeln!(
                    s,
                    "# /execute_trajectory: {n} points, {duration_s:.2} s, fastest joint {max_joint_speed_rad_s:.3} rad/s, fastest tool {max_tool_speed_m_s:.3} m/s"
                );
                let _ = writeln!(s, "{goal}");
            }
            RosOp::Gripper { close, request, .. } => {
                let word = if *close { "close" } else { "open" };
                match request {
                    GripperRequest::Service { service, args } => {
                        let _ = writeln!(s, "# gripper {word}: call {service}\n{args}");
                    }
                    GripperRequest::Action { action, args, .. } => {
                        let _ = writeln!(s, "# gripper {word}: goal to {action}\n{args}");
                    }
                }
            }
        }
    }
    s
}
