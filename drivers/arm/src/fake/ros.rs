//! A fake rosbridge (the v2 protocol subset the client uses) with a scripted MoveIt and robot on
//! loopback, for tests and `srem arm fake-ros`.
//!
//! The stand-in kinematics work in the planning (base) frame: the tip is at (q0, q1, q2), q3 is the
//! tool's yaw (the tool points down), the other joints stay 0, so FK(IK(p)) = p for 6 or 7 joints.
//! `/compute_ik` solves inside `reach_m` of the base axis for 0 ≤ z ≤ 0.6 m, `/compute_cartesian_path`
//! returns a straight line through the waypoints timed at a nominal 0.1 m/s, `/execute_trajectory`
//! moves the tip along the trajectory in (scaled) time, and the adapter's gripper carries scene
//! objects ([`super::ros_world`]). Requests are checked like the real bridge checks them
//! ([`super::ros_schema`]): a field the message lacks or a float for an integer fails the call
//! with rosbridge's words. Unknown ops get no answer at all, as from the real bridge; an unknown
//! service answers `result: false`
//! ("Service … does not exist", `internal/services.py`); an unknown action or a rejected goal
//! answers status 0 with `result: false` (rosbridge with the fix of rosbridge_suite#1139).
//! Fault switches are in [`RosFaults`].

use std::collections::HashMap;
use std::net::SocketAddr;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use futures_util::{SinkExt as _, StreamExt as _};
use nalgebra::Point3;
use serde_json::{Value, json};
use srem_plan::Scene;
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{mpsc, watch};
use tokio::time::Instant;
use tokio_tungstenite::tungstenite::Message;

use super::ros_moveit::service_outcome;
use super::ros_schema;
pub use super::ros_world::{FakeRosConfig, RosFaults};
use super::ros_world::{
    State, Stop, World, franka_grasp, grip, gripper_command, published_on_change, run_motion, set_joints, tip_of,
    topic_message, topic_type,
};
use crate::error::{ArmError, Result};
use crate::ros::adapter::{Adapter, Gripper};
use crate::ros::bridge::{STATUS_SUCCEEDED, STATUS_UNKNOWN};
use crate::ros::msgs::{ExecuteTrajectoryGoal, RobotTrajectory, names, types};

/// A running fake bridge. Dropping it stops its listener and connections.
pub struct FakeRos {
    /// The port bound.
    pub port: u16,
    world: Arc<World>,
    shutdown: watch::Sender<bool>,
    task: tokio::task::JoinHandle<()>,
}

impl Drop for FakeRos {
    fn drop(&mut self) {
        self.shutdown.send_replace(true);
        self.task.abort();
        if let Some((_, m)) = &self.world.lock().motion {
            m.send_replace(Stop::Preempt);
        }
    }
}

impl FakeRos {
    /// Binds the listener (loopback only) and serves it.
    pub async fn start(config: FakeRosConfig) -> Result<FakeRos> {
        ArmError::require_loopback("the fake rosbridge", config.host)?;
        let adapter = Adapter::preset(config.adapter);
        if config.start_joints.len() != adapter.joint_names.len() {
            return Err(ArmError::message(format!(
                "{} start joints for an adapter with {} joints",
                config.start_joints.len(),
                adapter.joint_names.len()
            )));
        }
        let listener = TcpListener::bind(SocketAddr::new(config.host, config.port))
            .await
            .map_err(|e| ArmError::io(format!("binding {}:{}", config.host, config.port), e))?;
        let port = listener
            .local_addr()
            .map_err(|e| ArmError::io("reading the bound port", e))?
            .port();
        let world = Arc::new(World {
            state: Mutex::new(State {
                q: config.start_joints.clone(),
                scene: config.scene.clone(),
                held: None,
                received: Vec::new(),
                executed: Vec::new(),
                gripper_log: Vec::new(),
                applied_scenes: Vec::new(),
                faults: RosFaults::default(),
                motion: None,
                motions_started: 0,
            }),
            config,
            adapter,
            started: Instant::now(),
        });
        let (shutdown, _) = watch::channel(false);
        let (w, s) = (world.clone(), shutdown.clone());
        let task = tokio::spawn(async move {
            while let Ok((stream, _)) = listener.accept().await {
                tokio::spawn(serve_connection(stream, w.clone(), s.subscribe()));
            }
        });
        Ok(FakeRos {
            port,
            world,
            shutdown,
            task,
        })
    }

    /// Changes the fault switches.
    pub fn set_faults(&self, f: impl FnOnce(&mut RosFaults)) {
        f(&mut self.world.lock().faults);
    }

    /// What is on the table now (table frame).
    pub fn scene(&self) -> Scene {
        self.world.lock().scene.clone()
    }

    /// Every frame a client sent, in order (a frame that is not JSON as a string).
    pub fn received(&self) -> Vec<Value> {
        self.world.lock().received.clone()
    }

    /// The trajectories it ran or began to run.
    pub fn executed(&self) -> Vec<RobotTrajectory> {
        self.world.lock().executed.clone()
    }

    /// Each gripper command: closed (or suction on), and the tip then in the table frame.
    pub fn gripper_log(&self) -> Vec<(bool, [f64; 3])> {
        self.world.lock().gripper_log.clone()
    }

    /// The scenes given to `/apply_planning_scene`.
    pub fn applied_scenes(&self) -> Vec<Value> {
        self.world.lock().applied_scenes.clone()
    }

    /// The joints now.
    pub fn joints(&self) -> Vec<f64> {
        self.world.lock().q.clone()
    }

    /// The tip in the base frame now, metres.
    pub fn tip_in_base(&self) -> [f64; 3] {
        tip_of(&self.world.lock().q).into()
    }

    /// Moves the tool by hand (freedrive): the tip onto a point of the table (its true place, the
    /// tool's turn kept), or back to the start joints.
    pub fn freedrive(&self, onto_table_m: Option<[f64; 3]>) {
        let q = match onto_table_m {
            Some(p) => {
                let tip = self.world.config.base_from_table * Point3::from(p);
                let mut q = self.world.lock().q.clone();
                q[..3].copy_from_slice(&[tip.x, tip.y, tip.z]);
                q
            }
            None => self.world.config.start_joints.clone(),
        };
        set_joints(&self.world, &q);
    }

    /// The tip in the table frame now, metres.
    pub fn tip_in_table(&self) -> [f64; 3] {
        let tip = Point3::from(tip_of(&self.world.lock().q));
        self.world
            .config
            .base_from_table
            .inverse_transform_point(&tip)
            .coords
            .into()
    }
}

/// One client's socket: what to send it, its goals, its subscriptions.
struct Conn {
    out: mpsc::UnboundedSender<Message>,
    goals: Mutex<HashMap<String, watch::Sender<Stop>>>,
    subs: Mutex<HashMap<String, Sub>>,
}

struct Sub {
    ids: Vec<Option<String>>,
    throttle: Duration,
    last: Option<Instant>,
    /// The last message sent (for a topic published on change only).
    last_msg: Option<Value>,
}

impl Conn {
    fn send(&self, frame: Value) {
        // A client that went away is no error for a server.
        let _ = self.out.send(Message::text(frame.to_string()));
    }

    fn goals(&self) -> MutexGuard<'_, HashMap<String, watch::Sender<Stop>>> {
        self.goals.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    fn subs(&self) -> MutexGuard<'_, HashMap<String, Sub>> {
        self.subs.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

async fn serve_connection(stream: TcpStream, world: Arc<World>, mut shutdown: watch::Receiver<bool>) {
    let Ok(ws) = tokio_tungstenite::accept_async(stream).await else {
        return;
    };
    let (mut sink, mut source) = ws.split();
    let (out, mut rx) = mpsc::unbounded_channel::<Message>();
    let writer = tokio::spawn(async move {
        while let Some(m) = rx.recv().await {
            if sink.send(m).await.is_err() {
                return;
            }
        }
    });
    let conn = Arc::new(Conn {
        out,
        goals: Mutex::new(HashMap::new()),
        subs: Mutex::new(HashMap::new()),
    });
    let publisher = tokio::spawn(publish_loop(conn.clone(), world.clone()));
    loop {
        tokio::select! {
            frame = source.next() => match frame {
                Some(Ok(Message::Text(text))) => handle(&conn, &world, text.as_str()).await,
                Some(Ok(Message::Close(_))) | Some(Err(_)) | None => break,
                Some(Ok(_)) => {}
            },
            _ = shutdown.changed() => break,
        }
    }
    publisher.abort();
    writer.abort();
}

async fn handle(conn: &Arc<Conn>, world: &Arc<World>, text: &str) {
    let Ok(frame) = serde_json::from_str::<Value>(text) else {
        world.lock().received.push(Value::String(text.to_string()));
        world.debug("a frame that is not JSON");
        return;
    };
    world.lock().received.push(frame.clone());
    let op = frame.get("op").and_then(Value::as_str).unwrap_or("");
    match op {
        "call_service" => call_service(conn, world, &frame),
        "send_action_goal" if !world.lock().faults.old_bridge => {
            let task = send_action_goal(conn, world, &frame);
            let blocks = world.lock().faults.goals_block_incoming;
            if let (Some(task), true) = (task, blocks) {
                let _ = task.await;
            }
        }
        "cancel_action_goal" => {
            let id = frame.get("id").and_then(Value::as_str).unwrap_or("");
            if let Some(stop) = conn.goals().get(id) {
                stop.send_replace(Stop::Cancel);
            }
        }
        "subscribe" => subscribe(conn, world, &frame),
        "unsubscribe" => {
            let topic = frame.get("topic").and_then(Value::as_str).unwrap_or("");
            let id = frame.get("id").and_then(Value::as_str).map(str::to_string);
            let mut subs = conn.subs();
            if let Some(sub) = subs.get_mut(topic) {
                match id {
                    Some(id) => sub.ids.retain(|i| i.as_deref() != Some(id.as_str())),
                    None => sub.ids.clear(),
                }
                if sub.ids.is_empty() {
                    subs.remove(topic);
                }
            }
        }
        "advertise" | "unadvertise" | "publish" => {}
        other => world.debug(&format!("Unknown operation: {other} (no answer)")),
    }
}

fn with_id(mut frame: Value, id: Option<&Value>) -> Value {
    if let (Some(id), Some(o)) = (id, frame.as_object_mut()) {
        o.insert("id".into(), id.clone());
    }
    frame
}

fn call_service(conn: &Conn, world: &World, frame: &Value) {
    let Some(service) = frame.get("service").and_then(Value::as_str) else {
        world.debug("call_service without a service (no answer)");
        return;
    };
    let args = frame.get("args").cloned().unwrap_or_else(|| json!({}));
    let (values, result) = match service_outcome(world, service, &args) {
        Ok(values) => (values, true),
        Err(text) => (Value::String(text), false),
    };
    conn.send(with_id(
        json!({"op": "service_response", "service": service, "values": values, "result": result}),
        frame.get("id"),
    ));
}

fn action_result(conn: &Conn, action: &str, id: Option<&Value>, status: i32, values: Value, result: bool) {
    conn.send(with_id(
        json!({"op": "action_result", "action": action, "values": values, "status": status, "result": result}),
        id,
    ));
}

/// Starts a goal; returns its task (the caller may wait for it), or `None` when it was answered at
/// once or not at all.
fn send_action_goal(conn: &Arc<Conn>, world: &Arc<World>, frame: &Value) -> Option<tokio::task::JoinHandle<()>> {
    let (Some(action), Some(action_type)) = (
        frame.get("action").and_then(Value::as_str),
        frame.get("action_type").and_then(Value::as_str),
    ) else {
        world.debug("send_action_goal without an action or action_type (no answer)");
        return None;
    };
    let id = frame.get("id").cloned();
    let args = frame.get("args").cloned().unwrap_or_else(|| json!({}));
    let fail = |text: &str| {
        action_result(
            conn,
            action,
            id.as_ref(),
            STATUS_UNKNOWN,
            Value::String(text.into()),
            false,
        );
        None
    };
    let kind = match &world.adapter.gripper {
        _ if action == names::EXECUTE_TRAJECTORY && action_type == types::EXECUTE_TRAJECTORY => GoalKind::Execute,
        Gripper::FrankaHand { grasp_action, .. } if action == grasp_action && action_type == types::FRANKA_GRASP => {
            GoalKind::Grasp
        }
        Gripper::FrankaHand { move_action, .. } if action == move_action && action_type == types::FRANKA_MOVE => {
            GoalKind::Open
        }
        Gripper::GripperCommand { action: a, .. } if action == a && action_type == types::GRIPPER_COMMAND => {
            GoalKind::GripperCommand
        }
        _ => return fail("No action server available"),
    };
    let (root, schema) = match kind {
        GoalKind::Execute => (types::EXECUTE_TRAJECTORY, &ros_schema::EXECUTE_TRAJECTORY),
        GoalKind::Grasp => (types::FRANKA_GRASP, &ros_schema::GRASP),
        GoalKind::Open => (types::FRANKA_MOVE, &ros_schema::MOVE),
        GoalKind::GripperCommand => (types::GRIPPER_COMMAND, &ros_schema::GRIPPER_COMMAND),
    };
    if let Err(text) = ros_schema::check(&format!("{root}_Goal"), &args, schema) {
        return fail(&text);
    }
    if world.lock().faults.reject_goals {
        return fail("Action goal was rejected");
    }
    let (stop_tx, stop) = watch::channel(Stop::Run);
    let key = id.as_ref().and_then(Value::as_str).unwrap_or("").to_string();
    conn.goals().insert(key.clone(), stop_tx.clone());
    let (conn, world, action) = (conn.clone(), world.clone(), action.to_string());
    Some(tokio::spawn(async move {
        let outcome = match kind {
            GoalKind::Execute => execute(&conn, &world, &action, id.as_ref(), &args, stop_tx, stop).await,
            GoalKind::Grasp => Some(franka_grasp(&world, &args)),
            GoalKind::Open => {
                grip(&world, false, true);
                Some((STATUS_SUCCEEDED, json!({"success": true, "error": ""})))
            }
            GoalKind::GripperCommand => Some(gripper_command(&world, &args)),
        };
        conn.goals().remove(&key);
        if let Some((status, values)) = outcome {
            action_result(&conn, &action, id.as_ref(), status, values, true);
        }
    }))
}

#[derive(Debug, Clone, Copy)]
enum GoalKind {
    Execute,
    Grasp,
    Open,
    GripperCommand,
}

/// Runs an `ExecuteTrajectory` goal; `None` when it never answers.
async fn execute(
    conn: &Conn,
    world: &World,
    action: &str,
    id: Option<&Value>,
    args: &Value,
    stop_tx: watch::Sender<Stop>,
    stop: watch::Receiver<Stop>,
) -> Option<(i32, Value)> {
    let goal: ExecuteTrajectoryGoal = serde_json::from_value(args.clone()).unwrap_or_default();
    let serial = {
        let mut s = world.lock();
        s.executed.push(goal.trajectory.clone());
        s.motions_started += 1;
        let serial = s.motions_started;
        // MoveIt runs one trajectory at a time: a new goal preempts the running one.
        if let Some((_, previous)) = s.motion.replace((serial, stop_tx)) {
            previous.send_replace(Stop::Preempt);
        }
        serial
    };
    conn.send(with_id(
        json!({"op": "action_feedback", "action": action, "values": {"state": "MONITOR"}}),
        id,
    ));
    if world.lock().faults.execute_never_answers {
        return None;
    }
    let outcome = run_motion(world, &goal.trajectory.joint_trajectory, stop).await;
    let mut s = world.lock();
    if s.motion.as_ref().is_some_and(|(n, _)| *n == serial) {
        s.motion = None;
    }
    Some(outcome)
}

fn subscribe(conn: &Conn, world: &World, frame: &Value) {
    let Some(topic) = frame.get("topic").and_then(Value::as_str) else {
        world.debug("subscribe without a topic (no answer)");
        return;
    };
    let asked = frame.get("type").and_then(Value::as_str);
    match topic_type(world, topic) {
        Some(t) if asked.is_none_or(|a| a == t) => {}
        Some(t) => {
            world.debug(&format!(
                "subscribe to {topic} as {asked:?}, but it is {t} (no messages)"
            ));
            return;
        }
        None => {
            world.debug(&format!("subscribe to {topic}, which nobody publishes (no messages)"));
            return;
        }
    }
    let throttle_ms = frame.get("throttle_rate").and_then(Value::as_u64).unwrap_or(0);
    let id = frame.get("id").and_then(Value::as_str).map(str::to_string);
    let mut subs = conn.subs();
    let sub = subs.entry(topic.to_string()).or_insert(Sub {
        ids: Vec::new(),
        throttle: Duration::from_millis(throttle_ms),
        last: None,
        last_msg: None,
    });
    // Several subscriptions to a topic: messages at the lowest throttle rate, as in rosbridge.
    sub.throttle = sub.throttle.min(Duration::from_millis(throttle_ms));
    sub.ids.push(id);
}

async fn publish_loop(conn: Arc<Conn>, world: Arc<World>) {
    let period = world.config.joint_state_period.max(Duration::from_millis(5));
    let mut ticker = tokio::time::interval(period);
    loop {
        ticker.tick().await;
        let now = Instant::now();
        let due: Vec<String> = conn
            .subs()
            .iter_mut()
            .filter(|(_, sub)| sub.last.is_none_or(|l| now.duration_since(l) >= sub.throttle))
            .map(|(topic, sub)| {
                sub.last = Some(now);
                topic.clone()
            })
            .collect();
        for topic in due {
            let Some(msg) = topic_message(&world, &topic) else {
                continue;
            };
            if published_on_change(&world, &topic) {
                let mut subs = conn.subs();
                let Some(sub) = subs.get_mut(&topic) else {
                    continue;
                };
                if sub.last_msg.as_ref() == Some(&msg) {
                    continue;
                }
                sub.last_msg = Some(msg.clone());
            }
            conn.send(json!({"op": "publish", "topic": topic, "msg": msg}));
        }
    }
}
