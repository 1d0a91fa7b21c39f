//! The fake rosbridge's set-up, fault switches and world: the robot with its stand-in kinematics
//! (tip at (q0, q1, q2), q3 the tool's yaw, the other joints 0, in the planning frame), trajectory
//! execution on it (MoveIt's services are in [`moveit`]), the grippers and the objects they carry,
//! and the status topics' messages.

use std::net::IpAddr;
use std::sync::{Mutex, MutexGuard};
use std::time::Duration;

use nalgebra::{Isometry3, Point3, Vector3};
use serde::Serialize;
use serde_json::{Value, json};
use srem_plan::Scene;
use srem_robot::ToolPose;
use tokio::sync::watch;
use tokio::time::Instant;

use super::held::{Held, in_footprint};
use crate::ros::adapter::{Adapter, AdapterKind, Gripper, UR_IO_STATES};
use crate::ros::bridge::{STATUS_ABORTED, STATUS_CANCELED, STATUS_SUCCEEDED};
use crate::ros::msgs::{
    self, FrankaGraspGoal, GripperCommandGoal, Header, JointState, JointTrajectory, MoveItErrorCodes, RobotState,
    RobotTrajectory, Time, names, types,
};

/// How the fake is set up.
#[derive(Debug, Clone)]
pub struct FakeRosConfig {
    /// A loopback address to bind.
    pub host: IpAddr,
    /// The port (0: the OS picks).
    pub port: u16,
    /// Which robot's names, gripper and status topics.
    pub adapter: AdapterKind,
    /// Objects on the table (table frame).
    pub scene: Scene,
    /// Where the table is in the robot's base (planning) frame.
    pub base_from_table: Isometry3<f64>,
    /// IK solves within this distance of the base axis (and for `min_z_m` ≤ z ≤ 0.6 m), metres.
    pub reach_m: f64,
    /// The lowest tip IK solves for, metres in the base frame (0: the base plane; lower stands for
    /// a MoveIt without the table as a collision object, which solves below the base).
    pub min_z_m: f64,
    /// Joints at start (as many as the adapter has).
    pub start_joints: Vec<f64>,
    /// Motion runs this many times faster than the trajectory's timing.
    pub time_scale: f64,
    /// `/joint_states` and status topics are published this often.
    pub joint_state_period: Duration,
    /// Say on stderr what is ignored (unknown ops, unread frames).
    pub verbose: bool,
}

impl FakeRosConfig {
    /// `adapter`'s robot on 127.0.0.1 (a port the OS picks), the tip 0.3 m in front of the base at
    /// 0.3 m, reach 0.85 m, real-time motion, joint states at 10 Hz, no fault on.
    pub fn loopback(adapter: AdapterKind, scene: Scene, base_from_table: Isometry3<f64>) -> Self {
        let mut start_joints = vec![0.0; Adapter::preset(adapter).joint_names.len()];
        start_joints[0] = 0.3;
        start_joints[2] = 0.3;
        FakeRosConfig {
            host: IpAddr::from([127, 0, 0, 1]),
            port: 0,
            adapter,
            scene,
            base_from_table,
            reach_m: 0.85,
            min_z_m: 0.0,
            start_joints,
            time_scale: 1.0,
            joint_state_period: Duration::from_millis(100),
            verbose: false,
        }
    }
}

/// Fault switches.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RosFaults {
    /// `/execute_trajectory` aborts (status 6, CONTROL_FAILED) at the start, or at `abort_after_s`.
    pub execute_aborts: bool,
    /// `/execute_trajectory` accepts (one feedback), never moves and never answers, not even a cancel.
    pub execute_never_answers: bool,
    /// Every goal is rejected: status 0, `result: false`, "Action goal was rejected".
    pub reject_goals: bool,
    /// `/joint_states` stops being published.
    pub stale_joint_states: bool,
    /// rosbridge 1.3: `send_action_goal` is an unknown op, ignored without an answer.
    pub old_bridge: bool,
    /// `/compute_cartesian_path` plans only this fraction of the path.
    pub cartesian_fraction: Option<f64>,
    /// The adapter's first status topic reads not-ok (UR safety mode 3 PROTECTIVE_STOP, Franka
    /// REFLEX), and executions abort.
    pub status_fault: bool,
    /// The status topics and their heartbeats stop being published (the node publishing them
    /// died); UR's mode topics are published on change only, so only the silent heartbeat shows it.
    pub status_silent: bool,
    /// Executions abort this many trajectory seconds in (also without `execute_aborts`).
    pub abort_after_s: Option<f64>,
    /// rosbridge's default `send_action_goals_in_new_thread: false`: while a goal of a connection
    /// runs, nothing else that connection sends is read (not even a cancel).
    pub goals_block_incoming: bool,
}

/// The Cartesian speed the fake times its paths at, m/s (the client re-times them).
pub(super) const NOMINAL_SPEED_M_S: f64 = 0.1;
/// Highest reachable tip, metres above the base.
const MAX_Z_M: f64 = 0.6;
/// How far below (suction) or above an object's top the tip may be to take it, metres.
const TOP_TOLERANCE_M: f64 = 0.006;
/// MoveIt's usual `allowed_start_tolerance`, radians.
const START_TOLERANCE_RAD: f64 = 0.01;
/// The most points a Cartesian path may have.
pub(super) const MAX_PATH_POINTS: usize = 100_000;
/// Motion step of an execution.
pub(super) const TICK: Duration = Duration::from_millis(5);

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Stop {
    Run,
    Cancel,
    Preempt,
}

#[derive(Debug)]
pub(super) struct State {
    pub(super) q: Vec<f64>,
    pub(super) scene: Scene,
    pub(super) held: Option<Held>,
    pub(super) received: Vec<Value>,
    pub(super) executed: Vec<RobotTrajectory>,
    pub(super) gripper_log: Vec<(bool, [f64; 3])>,
    pub(super) applied_scenes: Vec<Value>,
    pub(super) faults: RosFaults,
    /// The running execution: its serial and its stop switch.
    pub(super) motion: Option<(u64, watch::Sender<Stop>)>,
    pub(super) motions_started: u64,
}

pub(super) struct World {
    pub(super) config: FakeRosConfig,
    pub(super) adapter: Adapter,
    pub(super) state: Mutex<State>,
    pub(super) started: Instant,
}

impl World {
    pub(super) fn lock(&self) -> MutexGuard<'_, State> {
        // A panic elsewhere must not silence the fake; its data stay usable.
        self.state.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    pub(super) fn debug(&self, what: &str) {
        if self.config.verbose {
            eprintln!("fake-ros: {what}");
        }
    }

    pub(super) fn stamp(&self) -> Time {
        let d = self.started.elapsed();
        Time {
            sec: i32::try_from(d.as_secs()).unwrap_or(i32::MAX),
            nanosec: d.subsec_nanos(),
        }
    }

    pub(super) fn joints_of(&self, tip_m: Vector3<f64>, yaw_rad: f64) -> Vec<f64> {
        let mut q = vec![0.0; self.adapter.joint_names.len()];
        q[..4].copy_from_slice(&[tip_m.x, tip_m.y, tip_m.z, yaw_rad]);
        q
    }

    pub(super) fn reachable(&self, p: &Vector3<f64>) -> bool {
        p.xy().norm() <= self.config.reach_m && (self.config.min_z_m..=MAX_Z_M).contains(&p.z)
    }

    /// Positions in the adapter's order from a joint state; joints it does not name keep `base`.
    pub(super) fn joints_from(&self, state: &JointState, base: &[f64]) -> Result<Vec<f64>, String> {
        if state.name.len() != state.position.len() {
            return Err("a joint state with as many names as positions".into());
        }
        let mut q = base.to_vec();
        for (name, p) in state.name.iter().zip(&state.position) {
            match self.adapter.joint_names.iter().position(|n| n == name) {
                Some(i) => q[i] = *p,
                None => return Err(format!("joint {name:?} is not in group {}", self.adapter.group)),
            }
        }
        Ok(q)
    }

    pub(super) fn full_state(&self, q: &[f64]) -> RobotState {
        RobotState {
            joint_state: JointState {
                header: Some(Header {
                    stamp: Some(Time::default()),
                    frame_id: self.adapter.planning_frame.clone(),
                }),
                ..JointState::positions(&self.adapter.joint_names, q)
            },
            is_diff: false,
        }
    }
}

/// `yaw_rad` turned by whole turns to lie within half a turn of `from_rad`.
pub(super) fn nearest_turn(from_rad: f64, yaw_rad: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    from_rad + (yaw_rad - from_rad + tau / 2.0).rem_euclid(tau) - tau / 2.0
}

pub(super) fn tip_of(q: &[f64]) -> Vector3<f64> {
    Vector3::new(q[0], q[1], q[2])
}

pub(super) fn tool_base(q: &[f64]) -> Isometry3<f64> {
    ToolPose {
        tip_m: Point3::from(tip_of(q)),
        yaw_rad: q[3],
    }
    .to_isometry()
}

pub(super) fn to_json(value: &impl Serialize) -> Value {
    serde_json::to_value(value).unwrap_or(Value::Null)
}

pub(super) fn error_values(val: i32) -> Value {
    json!({"error_code": {"val": val}})
}

pub(super) async fn run_motion(
    world: &World,
    trajectory: &JointTrajectory,
    stop: watch::Receiver<Stop>,
) -> (i32, Value) {
    let aborted = |val| (STATUS_ABORTED, error_values(val));
    let Ok(path) = trajectory_path(world, trajectory) else {
        return aborted(MoveItErrorCodes::INVALID_MOTION_PLAN);
    };
    let start_q = world.lock().q.clone();
    let first = &path[0].0;
    if first
        .iter()
        .zip(&start_q)
        .any(|(a, b)| (a - b).abs() > START_TOLERANCE_RAD)
        || path.iter().any(|(q, _)| !world.reachable(&tip_of(q)))
    {
        return aborted(MoveItErrorCodes::CONTROL_FAILED);
    }
    let end_s = path.last().map_or(0.0, |(_, t)| *t);
    let scale = world.config.time_scale.max(1e-3);
    let started = Instant::now();
    loop {
        let t_s = (started.elapsed().as_secs_f64() * scale).min(end_s);
        let faults = world.lock().faults.clone();
        let abort_at = match (faults.execute_aborts, faults.abort_after_s) {
            (_, Some(t)) => Some(t),
            (true, None) => Some(0.0),
            (false, None) => None,
        };
        if let Some(at) = abort_at
            && t_s >= at
        {
            // The arm stops where it was at the fault.
            set_joints(world, &joints_at(&path, at));
            return aborted(MoveItErrorCodes::CONTROL_FAILED);
        }
        if faults.status_fault {
            return aborted(MoveItErrorCodes::CONTROL_FAILED);
        }
        match *stop.borrow() {
            Stop::Run => {}
            Stop::Cancel => return (STATUS_CANCELED, error_values(MoveItErrorCodes::PREEMPTED)),
            Stop::Preempt => return aborted(MoveItErrorCodes::PREEMPTED),
        }
        set_joints(world, &joints_at(&path, t_s));
        if t_s >= end_s {
            return (STATUS_SUCCEEDED, error_values(MoveItErrorCodes::SUCCESS));
        }
        tokio::time::sleep(TICK).await;
    }
}

/// The trajectory as (joints in the adapter's order, seconds); refuses what MoveIt would refuse.
fn trajectory_path(world: &World, t: &JointTrajectory) -> Result<Vec<(Vec<f64>, f64)>, String> {
    let names = &world.adapter.joint_names;
    let order: Vec<usize> = names
        .iter()
        .map(|n| t.joint_names.iter().position(|m| m == n))
        .collect::<Option<_>>()
        .ok_or("the trajectory's joints are not the group's")?;
    if t.joint_names.len() != names.len() || t.points.is_empty() {
        return Err("the trajectory's joints are not the group's, or it has no points".into());
    }
    let mut path = Vec::with_capacity(t.points.len());
    let mut last_s = -1.0;
    for p in &t.points {
        let time_s = p.time_from_start.secs_f64();
        if p.positions.len() != names.len() || p.positions.iter().any(|v| !v.is_finite()) || time_s < last_s {
            return Err("a trajectory point with the wrong size, a non-finite position or going back in time".into());
        }
        last_s = time_s;
        path.push((order.iter().map(|&i| p.positions[i]).collect(), time_s));
    }
    Ok(path)
}

/// Linear interpolation of the joints at `t_s`.
pub(super) fn joints_at(path: &[(Vec<f64>, f64)], t_s: f64) -> Vec<f64> {
    let i = path.partition_point(|(_, t)| *t <= t_s);
    match (i.checked_sub(1).and_then(|k| path.get(k)), path.get(i)) {
        (Some((a, ta)), Some((b, tb))) if tb > ta => {
            let f = (t_s - ta) / (tb - ta);
            a.iter().zip(b).map(|(x, y)| x + (y - x) * f).collect()
        }
        (Some((a, _)), _) => a.clone(),
        (None, _) => path[0].0.clone(),
    }
}

/// The tool in the table frame.
fn tool_table(world: &World, q: &[f64]) -> Isometry3<f64> {
    world.config.base_from_table.inverse() * tool_base(q)
}

/// Moves the arm; a held object follows the tip.
pub(super) fn set_joints(world: &World, q: &[f64]) {
    let tool = tool_table(world, q);
    let mut s = world.lock();
    s.q = q.to_vec();
    if let Some(h) = s.held {
        h.follow(&mut s.scene, &tool);
    }
}

/// Closes (or switches on) the gripper and takes the highest object at the tip, or opens it and
/// puts the held object down on what is under it. `fingers`: the tip may be anywhere within the
/// object's height (a parallel gripper); else at its top (suction).
pub(super) fn grip(world: &World, close: bool, fingers: bool) -> Option<usize> {
    let tool = tool_table(world, &world.lock().q);
    let tip = tool.translation.vector;
    let mut s = world.lock();
    s.gripper_log.push((close, tip.into()));
    if !close {
        if let Some(h) = s.held.take() {
            h.put_down(&mut s.scene);
        }
        return None;
    }
    if let Some(h) = s.held {
        return Some(h.object);
    }
    let at_tip = |o: &srem_plan::Object| {
        let top = o.position[2] + o.size[2] / 2.0;
        let bottom = o.position[2] - o.size[2] / 2.0;
        let height_ok = if fingers {
            (bottom..=top + TOP_TOLERANCE_M).contains(&tip.z)
        } else {
            (tip.z - top).abs() <= TOP_TOLERANCE_M
        };
        height_ok && in_footprint(o, &tip)
    };
    let held = Held::take_highest(&s.scene, &tool, at_tip)?;
    s.held = Some(held);
    Some(held.object)
}

/// `franka_msgs/action/Grasp`: succeeds when an object as wide as asked (within epsilon) is
/// between the fingers; the fingers close either way.
pub(super) fn franka_grasp(world: &World, args: &Value) -> (i32, Value) {
    let goal: FrankaGraspGoal = serde_json::from_value(args.clone()).unwrap_or_default();
    let Some(index) = grip(world, true, true) else {
        return (
            STATUS_ABORTED,
            json!({"success": false, "error": "no object between the fingers"}),
        );
    };
    let tool_yaw = ToolPose::yaw_of(&tool_table(world, &world.lock().q));
    let mut s = world.lock();
    let o = &s.scene.objects[index];
    // The fingers close along the tool's y axis: the object's extent along it.
    let turn = tool_yaw - o.yaw;
    let across = turn.sin().abs() * o.size[0] + turn.cos().abs() * o.size[1];
    if across < goal.width - goal.epsilon.inner || across > goal.width + goal.epsilon.outer {
        s.held = None;
        let error = format!("the object is {across:.3} m across, not {:.3} m", goal.width);
        return (STATUS_ABORTED, json!({"success": false, "error": error}));
    }
    (STATUS_SUCCEEDED, json!({"success": true, "error": ""}))
}

/// `control_msgs/action/GripperCommand`: nearer the closed position closes.
pub(super) fn gripper_command(world: &World, args: &Value) -> (i32, Value) {
    let goal: GripperCommandGoal = serde_json::from_value(args.clone()).unwrap_or_default();
    let Gripper::GripperCommand {
        closed_position,
        open_position,
        ..
    } = world.adapter.gripper
    else {
        return (STATUS_ABORTED, json!({}));
    };
    let p = goal.command.position;
    let close = (p - closed_position).abs() < (p - open_position).abs();
    let holding = grip(world, close, true).is_some();
    let result = msgs::GripperCommandResult {
        position: p,
        effort: if holding { goal.command.max_effort } else { 0.0 },
        stalled: holding,
        reached_goal: !holding,
    };
    (STATUS_SUCCEEDED, to_json(&result))
}

/// The type of a topic the fake publishes.
pub(super) fn topic_type(world: &World, topic: &str) -> Option<String> {
    if topic == names::JOINT_STATES {
        return Some(types::JOINT_STATE.to_string());
    }
    if topic == UR_IO_STATES && world.adapter.kind == AdapterKind::Ur {
        return Some(types::UR_IO_STATES.to_string());
    }
    world
        .adapter
        .status_topics
        .iter()
        .find(|t| t.topic == topic)
        .map(|t| t.msg_type.clone())
}

/// Whether the driver publishes `topic` only when its value changes (UR's latched mode topics;
/// `ur_controllers`' GPIOController::publishRobotMode / publishSafetyMode).
pub(super) fn published_on_change(world: &World, topic: &str) -> bool {
    world
        .adapter
        .status_topics
        .iter()
        .any(|t| t.topic == topic && (t.msg_type == types::UR_SAFETY_MODE || t.msg_type == types::UR_ROBOT_MODE))
}

/// The message on a topic now.
pub(super) fn topic_message(world: &World, topic: &str) -> Option<Value> {
    let s = world.lock();
    let header = json!({"stamp": world.stamp(), "frame_id": ""});
    if topic == names::JOINT_STATES {
        if s.faults.stale_joint_states {
            return None;
        }
        let zeros = vec![0.0; s.q.len()];
        return Some(
            json!({"header": header, "name": world.adapter.joint_names, "position": s.q,
                           "velocity": zeros, "effort": zeros}),
        );
    }
    if s.faults.status_silent {
        return None;
    }
    if topic == UR_IO_STATES {
        return Some(
            json!({"digital_in_states": [], "digital_out_states": [], "flag_states": [],
                           "analog_in_states": [], "analog_out_states": []}),
        );
    }
    let (index, t) = world
        .adapter
        .status_topics
        .iter()
        .enumerate()
        .find(|(_, t)| t.topic == topic)?;
    let ok = t.ok_values.first().copied().unwrap_or(0);
    let value = if s.faults.status_fault && index == 0 {
        match t.msg_type.as_str() {
            types::UR_SAFETY_MODE => 3,
            types::FRANKA_ROBOT_STATE => 4,
            _ => t.ok_values.iter().max().map_or(1, |m| m + 1),
        }
    } else {
        ok
    };
    let mut msg = serde_json::Map::new();
    msg.insert(t.field.clone(), json!(value));
    // The UR mode messages have no header; the others do.
    if t.msg_type != types::UR_SAFETY_MODE && t.msg_type != types::UR_ROBOT_MODE {
        msg.insert("header".into(), header);
    }
    Some(Value::Object(msg))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turns_take_the_short_way() {
        assert!((nearest_turn(3.1, -3.1) - (2.0 * std::f64::consts::PI - 3.1)).abs() < 1e-12);
        assert!((nearest_turn(0.0, 0.5) - 0.5).abs() < 1e-12);
        assert!((nearest_turn(-3.0, 3.0) - (3.0 - 2.0 * std::f64::consts::PI)).abs() < 1e-12);
    }
}
