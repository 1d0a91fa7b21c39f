//! The ROS 2 backend of the [`Driver`]: MoveIt 2 through rosbridge. A preview plans every step
//! with MoveIt ([`super::steps`]); a step sends exactly its previewed trajectories to
//! `/execute_trajectory` and its gripper commands between, judged by the goal's status, while
//! `/joint_states` must stay fresh (≤ 0.5 s) and the adapter's status topics good and fresh (each
//! within its stated age, a change-only topic through its node's heartbeat); Stop cancels the goal
//! in flight. Every tool point that leaves for MoveIt or the controller is inside the envelope.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use nalgebra::Point3;
use serde_json::Value;
use srem_plan::Scene;
use srem_robot::ValidatedPlan;
use tokio::sync::watch;
use tokio::time::Instant;

use super::adapter::{Adapter, StatusTopic};
use super::bridge::{
    ActionGoal, Bridge, STATUS_ABORTED, STATUS_CANCELED, STATUS_SUCCEEDED, STATUS_UNKNOWN, Subscription,
};
use super::config::RosConfig;
use super::moveit::BridgeMoveIt;
use super::msgs::{JointState, MoveItErrorCodes, names, types};
use super::steps::{GripperRequest, RosOp, RosStep, StepInputs, build_steps, max_abs_diff};
use crate::driver::{
    AuditLog, Backend, Check, Clock, Driver, PlanStart, Prepared, Reading, StopAction, StopFlag, StopFuture,
};
use crate::envelope::BaseEnvelope;
use crate::error::{ArmError, Context as _, Result};
use crate::frames::Calibration;
use crate::refusal::Refusal;

/// `/joint_states` older than this disarms and cancels a goal in flight.
pub const MAX_JOINT_STATE_AGE: Duration = Duration::from_millis(500);
/// A trajectory must start within this of where the arm is, per joint, radians (MoveIt's
/// `allowed_start_tolerance`), and end within it of its last point.
pub const JOINT_TOLERANCE_RAD: f64 = 0.01;
/// An action's first feedback must come within this.
pub const FIRST_FEEDBACK_TIMEOUT: Duration = Duration::from_secs(3);
/// A service call's answer must come within this.
pub const SERVICE_TIMEOUT: Duration = Duration::from_secs(5);
/// A cancelled goal must confirm its end (a result) within this.
pub const CANCEL_TIMEOUT: Duration = Duration::from_secs(2);
/// Connecting to rosbridge must take no longer than this.
pub const CONNECT_TIMEOUT: Duration = Duration::from_secs(2);
/// Periodic status topics and heartbeats come through rosbridge at most this often, milliseconds.
const STATUS_THROTTLE_MS: u32 = 100;

/// A ROS 2 arm under the safety rules.
pub type RosDriver = Driver<RosBackend>;

/// The goal in flight, which Stop cancels.
type InFlight = Arc<Mutex<Option<(String, String)>>>;

struct CancelGoal {
    bridge: Bridge,
    in_flight: InFlight,
}

impl StopAction for CancelGoal {
    fn stop(&self) -> StopFuture {
        let bridge = self.bridge.clone();
        let goal = self.in_flight.lock().ok().and_then(|g| g.clone());
        Box::pin(async move {
            match goal {
                Some((action, id)) => bridge.cancel_action_goal(&action, &id).await,
                None => Ok(()),
            }
        })
    }
}

/// A MoveIt arm behind rosbridge.
pub struct RosBackend {
    config: RosConfig,
    adapter: Adapter,
    calibration: Result<Calibration, String>,
    clock: Arc<dyn Clock>,
    bridge: Bridge,
    joint_states: Subscription,
    /// Each status topic, its subscription, and its heartbeat's subscription if it has one.
    status_topics: Vec<(StatusTopic, Subscription, Option<Subscription>)>,
    /// Where a tool point sent may be, planning frame.
    envelope: BaseEnvelope,
    /// The tool in the planning frame, with when the joints it was read from arrived.
    tip_in_base: watch::Receiver<Option<([f64; 3], Instant)>>,
    in_flight: InFlight,
    /// Where the arm was when the preview was made.
    preview_start: Option<Vec<f64>>,
    approach_gap_m: f64,
}

impl Driver<RosBackend> {
    /// Connects to rosbridge and subscribes to the joint states and the adapter's status topics
    /// (nothing is sent that could move the arm).
    pub async fn connect_ros(config: RosConfig, clock: Arc<dyn Clock>, approach_gap_m: f64) -> Result<RosDriver> {
        let adapter = config.adapter();
        let envelope = config.envelope()?;
        let bridge = Bridge::connect(&config.ros.url, CONNECT_TIMEOUT)
            .await
            .with_context(|| format!("connecting to rosbridge at {}", config.ros.url))?;
        let joint_states = bridge.subscribe(names::JOINT_STATES, types::JOINT_STATE, 0).await?;
        let mut status_topics = Vec::new();
        for t in &adapter.status_topics {
            // A change-only topic unthrottled (rosbridge's throttle could drop a short fault);
            // a periodic one at 10 Hz at most.
            let (throttle_ms, heartbeat) = match &t.heartbeat {
                Some(h) => (
                    0,
                    Some(bridge.subscribe(&h.topic, &h.msg_type, STATUS_THROTTLE_MS).await?),
                ),
                None => (STATUS_THROTTLE_MS, None),
            };
            let s = bridge.subscribe(&t.topic, &t.msg_type, throttle_ms).await?;
            status_topics.push((t.clone(), s, heartbeat));
        }
        let calibration = config.calibration.fit();
        let (tip_tx, tip_in_base) = watch::channel(None);
        spawn_tip_reader(bridge.clone(), adapter.clone(), joint_states.latest.clone(), tip_tx);
        let audit = AuditLog::new(config.audit_log.clone());
        let backend = RosBackend {
            config,
            adapter,
            calibration,
            clock: clock.clone(),
            bridge,
            joint_states,
            status_topics,
            envelope,
            tip_in_base,
            in_flight: Arc::new(Mutex::new(None)),
            preview_start: None,
            approach_gap_m,
        };
        Ok(Driver::new(backend, clock, audit))
    }
}

/// Reads the tool's position by `/compute_fk` of the newest joints, at most 5 times a second,
/// while anyone listens.
fn spawn_tip_reader(
    bridge: Bridge,
    adapter: Adapter,
    mut joints: watch::Receiver<Option<(Value, Instant)>>,
    tip: watch::Sender<Option<([f64; 3], Instant)>>,
) {
    tokio::spawn(async move {
        let mut moveit = BridgeMoveIt::new(bridge.clone(), adapter.clone(), SERVICE_TIMEOUT);
        loop {
            if joints.changed().await.is_err() || bridge.closed().is_some() || tip.is_closed() {
                return;
            }
            let q = joints
                .borrow_and_update()
                .as_ref()
                .and_then(|(msg, received)| Some((ordered_positions(msg, &adapter.joint_names)?, *received)));
            if let Some((q, received)) = q {
                // A failed FK leaves no old reading behind.
                let p = super::steps::MoveIt::fk(&mut moveit, &q).await.ok();
                tip.send_replace(p.map(|p| (p.translation.vector.into(), received)));
            }
            tokio::time::sleep(Duration::from_millis(200)).await;
        }
    });
}

/// A `JointState` message's positions in `names`' order, if it names every one with a finite
/// number.
fn ordered_positions(msg: &Value, names: &[String]) -> Option<Vec<f64>> {
    let state: JointState = serde_json::from_value(msg.clone()).ok()?;
    state
        .positions_for(names)
        .ok()
        .filter(|q| q.iter().all(|v| v.is_finite()))
}

/// Why a status topic's value may no longer hold, if it may not: the topic (or, for a topic
/// published on change only, its node's heartbeat) is older than its stated age.
fn stale_status(
    t: &StatusTopic,
    topic: &Subscription,
    heartbeat: Option<&Subscription>,
    now: Instant,
) -> Option<String> {
    let max_age = Duration::from_millis(t.max_age_ms);
    let age_of = |s: &Subscription| {
        s.latest
            .borrow()
            .as_ref()
            .map(|(_, received)| now.saturating_duration_since(*received))
    };
    match (heartbeat, &t.heartbeat) {
        (Some(h), Some(beat)) => match age_of(h) {
            None => Some(format!(
                "no message on {} yet, which shows that {} on {} (published on change only) still holds",
                beat.topic, t.name, t.topic
            )),
            Some(age) if age > max_age => Some(format!(
                "{} is silent for {} ms (> {} ms): the node publishing {} on {} may have died",
                beat.topic,
                age.as_millis(),
                t.max_age_ms,
                t.name,
                t.topic
            )),
            Some(_) => None,
        },
        _ => age_of(topic).filter(|age| *age > max_age).map(|age| {
            format!(
                "{} on {} is {} ms old (> {} ms): its publisher may have died",
                t.name,
                t.topic,
                age.as_millis(),
                t.max_age_ms
            )
        }),
    }
}

impl RosBackend {
    /// The joints now, if `/joint_states` is fresh and names every joint of the group.
    fn joints(&self) -> Result<Vec<f64>, String> {
        let latest = self.joint_states.latest.borrow();
        let Some((msg, received)) = latest.as_ref() else {
            return Err("no /joint_states message yet".into());
        };
        let age = self.clock.now().saturating_duration_since(*received);
        if age > MAX_JOINT_STATE_AGE {
            return Err(format!("/joint_states is {} ms old (> 500 ms)", age.as_millis()));
        }
        ordered_positions(msg, &self.adapter.joint_names).ok_or_else(|| {
            format!(
                "/joint_states does not name every joint of the group ({}) with a finite position",
                self.adapter.joint_names.join(", ")
            )
        })
    }

    /// The joints by the first `/joint_states` message received after `moment` (within the 0.5 s a
    /// joint state may be old).
    async fn joints_after(&self, moment: Instant) -> Result<Vec<f64>> {
        let mut latest = self.joint_states.latest.clone();
        // `wait_for` hands back a read lock of the watch: it is let go at once (`is_ok_and`), since
        // reading the watch again while holding it deadlocks against the bridge's waiting writer.
        let fresh = tokio::time::timeout(
            MAX_JOINT_STATE_AGE,
            latest.wait_for(|m| m.as_ref().is_some_and(|(_, received)| *received > moment)),
        )
        .await
        .is_ok_and(|r| r.is_ok());
        if !fresh {
            return Err(ArmError::fault(
                "/joint_states is silent since the move ended (> 500 ms): the arm's position is unknown",
            ));
        }
        self.joints().map_err(ArmError::fault)
    }

    /// Each status topic's value, or why it is not good (a value, or a stale topic).
    fn status_faults(&self) -> Vec<(String, Result<i64, String>)> {
        let now = self.clock.now();
        self.status_topics
            .iter()
            .map(|(t, s, heartbeat)| {
                // Read before the value is borrowed: one watch lock at a time.
                let stale = stale_status(t, s, heartbeat.as_ref(), now);
                let v = match (s.latest.borrow().as_ref(), stale) {
                    (None, _) => Err(format!("no message on {} yet", t.topic)),
                    (Some(_), Some(stale)) => Err(stale),
                    (Some((msg, _)), None) => match t.read(msg) {
                        None => Err(format!("{} has no integer field {:?}", t.topic, t.field)),
                        Some(v) if t.is_ok(v) => Ok(v),
                        Some(v) => Err(format!(
                            "{} on {} is {}: not one that may move",
                            t.name,
                            t.topic,
                            t.describe(v)
                        )),
                    },
                };
                (t.name.clone(), v)
            })
            .collect()
    }

    /// The value of the status topic named `name` ("robot mode", "safety mode") and its name in
    /// words where the message type's enum is known, if the topic has a value.
    fn mode(&self, name: &str) -> Option<(i32, Option<String>)> {
        self.status_topics
            .iter()
            .find(|(t, _, _)| t.name == name)
            .and_then(|(t, s, _)| {
                let v = s.latest.borrow().as_ref().and_then(|(m, _)| t.read(m))?;
                let value = i32::try_from(v).ok()?;
                Some((value, t.value_name(v).map(str::to_string)))
            })
    }

    /// Why the run must stop now, if it must.
    fn watch_fault(&self) -> Option<String> {
        if let Some(why) = self.bridge.closed() {
            return Some(format!("rosbridge closed: {why}"));
        }
        if let Err(e) = self.joints() {
            return Some(e);
        }
        self.status_faults().into_iter().find_map(|(_, v)| v.err())
    }

    async fn run_trajectory(&mut self, op: &RosOp, stop: &StopFlag) -> Result<()> {
        let RosOp::Trajectory {
            goal,
            duration_s,
            first_joints_rad,
            last_joints_rad,
            ..
        } = op
        else {
            return Err(ArmError::fault("not a trajectory"));
        };
        let now = self.joints().map_err(ArmError::fault)?;
        let off = max_abs_diff(&now, first_joints_rad);
        if off > JOINT_TOLERANCE_RAD {
            return Err(ArmError::fault(format!(
                "the arm is {off:.3} rad from where the previewed trajectory starts (> {JOINT_TOLERANCE_RAD} rad): preview again"
            )));
        }
        let action = names::EXECUTE_TRAJECTORY;
        let g = stop
            .send(
                self.bridge
                    .send_action_goal(action, types::EXECUTE_TRAJECTORY, goal.clone()),
            )
            .await?;
        let deadline = Duration::from_secs_f64(1.5 * duration_s + 2.0);
        let values = self.follow_goal(action, g, deadline, stop).await?;
        let code = values["error_code"]["val"].as_i64();
        if code != Some(i64::from(MoveItErrorCodes::SUCCESS)) {
            return Err(ArmError::fault(format!(
                "/execute_trajectory reported MoveIt error code {}",
                super::msgs::MoveItErrorCodes {
                    val: code.unwrap_or(0) as i32
                }
                .describe()
            )));
        }
        // Post-condition: the arm is where the trajectory ends, by a joint state read after it did.
        let end = self.joints_after(Instant::now()).await?;
        let off = max_abs_diff(&end, last_joints_rad);
        if off > JOINT_TOLERANCE_RAD {
            return Err(ArmError::fault(format!(
                "the arm ended {off:.3} rad from the trajectory's last point (> {JOINT_TOLERANCE_RAD} rad)"
            )));
        }
        Ok(())
    }

    /// After a failed goal, what the status topics say (they may lag the result a little: read
    /// for up to 0.3 s), if anything is wrong.
    async fn cause_of_failure(&self) -> Option<String> {
        let until = Instant::now() + Duration::from_millis(300);
        loop {
            if let Some(f) = self.watch_fault() {
                return Some(f);
            }
            if Instant::now() >= until {
                return None;
            }
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    /// Waits for a goal's result, cancelling it on a fault, on Stop, without first feedback in
    /// 3 s or past `deadline`; Ok with the result's values when it succeeded.
    async fn follow_goal(
        &mut self,
        action: &str,
        mut g: ActionGoal,
        deadline: Duration,
        stop: &StopFlag,
    ) -> Result<Value> {
        if let Ok(mut f) = self.in_flight.lock() {
            *f = Some((action.to_string(), g.id.clone()));
        }
        let started = Instant::now();
        let mut fed_back = false;
        let outcome = loop {
            let why = tokio::select! {
                r = &mut g.result => match r {
                    Ok(r) if r.status == STATUS_SUCCEEDED => break Ok(r.values),
                    Ok(r) if r.status == STATUS_CANCELED && stop.requested() => break Err(ArmError::fault(format!("stopped by the person ({action} cancelled)"))),
                    Ok(r) if r.status == STATUS_CANCELED => break Err(ArmError::fault(format!("{action} was cancelled (status 5)"))),
                    Ok(r) => {
                        let what = match r.status {
                            STATUS_UNKNOWN => "was rejected or not run",
                            STATUS_ABORTED => "was aborted",
                            _ => "failed",
                        };
                        let cause = self.cause_of_failure().await.map(|f| format!("; {f}")).unwrap_or_default();
                        break Err(ArmError::fault(format!("{action} {what} (status {}): {}{cause}", r.status, r.values)));
                    }
                    Err(_) => break Err(ArmError::fault(format!("rosbridge closed while {action} ran: {}", self.bridge.closed().unwrap_or_default()))),
                },
                f = g.feedback.recv() => {
                    fed_back |= f.is_some();
                    None
                }
                () = tokio::time::sleep(Duration::from_millis(20)) => None,
            };
            let why = why
                .or_else(|| stop.requested().then(|| "stopped by the person".to_string()))
                .or_else(|| self.watch_fault())
                .or_else(|| {
                    (!fed_back && started.elapsed() > FIRST_FEEDBACK_TIMEOUT).then(|| {
                        format!(
                            "no feedback from {action} within 3 s: rosbridge < 2.0 (no actions), a missing server, or a bad request (see the bridge's log)"
                        )
                    })
                })
                .or_else(|| {
                    (started.elapsed() > deadline)
                        .then(|| format!("timeout: {action} took longer than {:.1} s", deadline.as_secs_f64()))
                });
            if let Some(why) = why {
                break Err(ArmError::fault(why));
            }
        };
        let ended = match &outcome {
            Ok(_) => true,
            // A result came (the goal is over) unless the loop left on its own account.
            Err(_) if g.result.is_terminated() => true,
            Err(_) => self.cancel_and_wait(action, &mut g).await,
        };
        if ended && let Ok(mut f) = self.in_flight.lock() {
            *f = None;
        }
        match (outcome, ended) {
            (Err(e), false) => Err(e.context(format!(
                "{action} did not confirm the cancel within {} s: the goal may still be running — use the robot's emergency stop",
                CANCEL_TIMEOUT.as_secs()
            ))),
            (outcome, _) => outcome,
        }
    }

    /// Cancels a goal and waits (bounded) for its result, sending the cancel again once (rosbridge
    /// drops a cancel that arrives before the goal is accepted). Whether the goal is over.
    async fn cancel_and_wait(&self, action: &str, g: &mut ActionGoal) -> bool {
        for _ in 0..2 {
            // Best effort: the goal may be gone already.
            let _ = self.bridge.cancel_action_goal(action, &g.id).await;
            if tokio::time::timeout(CANCEL_TIMEOUT / 2, &mut g.result).await.is_ok() {
                return true;
            }
        }
        false
    }

    async fn run_gripper(&mut self, op: &RosOp, stop: &StopFlag) -> Result<()> {
        let RosOp::Gripper {
            request, duration_s, ..
        } = op
        else {
            return Err(ArmError::fault("not a gripper command"));
        };
        match request {
            GripperRequest::Service { service, args } => {
                let values = stop
                    .send(self.bridge.call_service(service, args.clone(), SERVICE_TIMEOUT))
                    .await?;
                let ok = values
                    .get("success")
                    .and_then(Value::as_bool)
                    .or_else(|| values.get("ret").and_then(Value::as_i64).map(|r| r == 0));
                if ok != Some(true) {
                    return Err(ArmError::fault(format!(
                        "the gripper service {service} answered {values}"
                    )));
                }
                tokio::time::sleep(Duration::from_secs_f64(*duration_s)).await;
            }
            GripperRequest::Action {
                action,
                action_type,
                args,
            } => {
                let g = stop
                    .send(self.bridge.send_action_goal(action, action_type, args.clone()))
                    .await?;
                let values = self
                    .follow_goal(action, g, Duration::from_secs_f64(2.0 * duration_s + 3.0), stop)
                    .await?;
                if values.get("success").and_then(Value::as_bool) == Some(false) {
                    return Err(ArmError::fault(format!(
                        "the gripper {action} did not succeed: {values}"
                    )));
                }
            }
        }
        Ok(())
    }
}

impl Backend for RosBackend {
    type Step = RosStep;

    fn reading(&self, now: Instant) -> Reading {
        // The watch's read lock is let go at once: the bridge's reader takes the bridge's own
        // lock before it writes this watch, so holding both the other way round deadlocks.
        let received = self.joint_states.latest.borrow().as_ref().map(|(_, r)| *r);
        let age_ms = received.map(|r| now.saturating_duration_since(r).as_secs_f64() * 1000.0);
        let tcp_table_m = match (*self.tip_in_base.borrow(), &self.calibration) {
            (Some((p, _)), Ok(c)) => {
                let t = c.to_table(&Point3::from(p));
                Some([t.x, t.y, t.z])
            }
            _ => None,
        };
        let (robot_mode, robot_mode_name) = self.mode("robot mode").unzip();
        let (safety_mode, safety_mode_name) = self.mode("safety mode").unzip();
        Reading {
            connected: self.bridge.closed().is_none() && received.is_some(),
            age_ms,
            robot_mode,
            safety_mode,
            robot_mode_name: robot_mode_name.flatten(),
            safety_mode_name: safety_mode_name.flatten(),
            tcp_table_m,
        }
    }

    fn live_fault(&self, _now: Instant) -> Option<String> {
        self.watch_fault()
    }

    async fn checks(&mut self, after: Option<&RosStep>, _next: Option<&RosStep>) -> Vec<Check> {
        let mut out = Vec::new();
        let mut check = |name, ok, detail: String| out.push(Check { name, ok, detail });
        let closed = self.bridge.closed();
        check(
            "rosbridge connected",
            closed.is_none(),
            closed.unwrap_or_else(|| self.config.ros.url.clone()),
        );
        let joints = self.joints();
        check(
            "joint states fresh",
            joints.is_ok(),
            joints.as_ref().map_or_else(Clone::clone, |_| "ok".into()),
        );
        let describe: Vec<StatusTopic> = self.status_topics.iter().map(|(t, _, _)| t.clone()).collect();
        for ((name, v), t) in self.status_faults().into_iter().zip(&describe) {
            let (ok, detail) = match v {
                Ok(v) => (true, format!("{name} is {} on {}", t.describe(v), t.topic)),
                Err(e) => (false, e),
            };
            check("robot status good", ok, detail);
        }
        let calibration = Check::calibration(&self.calibration);
        check(calibration.name, calibration.ok, calibration.detail);
        let expected = match after {
            None => self.preview_start.clone(),
            Some(s) => s.ops.iter().rev().find_map(|o| match o {
                RosOp::Trajectory { last_joints_rad, .. } => Some(last_joints_rad.clone()),
                RosOp::Gripper { .. } => None,
            }),
        };
        let (ok, detail) = match (&joints, &expected) {
            (Err(_), _) => (false, "no joint states".to_string()),
            (Ok(_), None) => (false, "no preview".to_string()),
            (Ok(q), Some(e)) => {
                let off = max_abs_diff(q, e);
                (
                    off <= JOINT_TOLERANCE_RAD,
                    format!("{off:.4} rad off (≤ {JOINT_TOLERANCE_RAD})"),
                )
            }
        };
        check("arm where the next step starts", ok, detail);
        out
    }

    async fn prepare(&mut self, plan: &ValidatedPlan, scene: &Scene, _from: PlanStart) -> Result<Prepared<RosStep>> {
        // Every ROS preview starts where the arm is: `from` changes nothing.
        self.preview_start = None;
        let calibration = *self
            .calibration
            .as_ref()
            .map_err(|why| Refusal::NoCalibration { why: why.clone() })?;
        let start_joints = self.joints().map_err(ArmError::fault)?;
        let mut moveit = BridgeMoveIt::new(self.bridge.clone(), self.adapter.clone(), SERVICE_TIMEOUT);
        let inputs = StepInputs {
            config: &self.config,
            adapter: &self.adapter,
            calibration: &calibration,
            envelope: &self.envelope,
            approach_gap_m: self.approach_gap_m,
            start_joints: start_joints.clone(),
        };
        let steps = build_steps(&mut moveit, &inputs, plan, scene).await?;
        self.preview_start = Some(start_joints);
        Ok(Prepared {
            steps,
            calibration_residual_m: calibration.max_residual_m,
        })
    }

    async fn execute(&mut self, step: &RosStep, stop: StopFlag) -> Result<()> {
        for (k, op) in step.ops.iter().enumerate() {
            if stop.requested() {
                return Err(ArmError::fault("stopped by the person"));
            }
            if let Some(why) = self.watch_fault() {
                return Err(ArmError::fault(why));
            }
            match op {
                RosOp::Trajectory { .. } => self.run_trajectory(op, &stop).await,
                RosOp::Gripper { .. } => self.run_gripper(op, &stop).await,
            }
            .with_context(|| format!("operation {k}"))?;
        }
        Ok(())
    }

    async fn halt(&mut self) -> Result<()> {
        // A goal whose end was never confirmed: cancel it once more.
        let goal = self.in_flight.lock().ok().and_then(|g| g.clone());
        if let Some((action, id)) = goal {
            self.bridge.cancel_action_goal(&action, &id).await?;
        }
        Ok(())
    }

    fn calibration_table_points(&self) -> Vec<[f64; 3]> {
        self.config.calibration.table_points()
    }

    fn tip_in_table_for_home(&self) -> Result<nalgebra::Isometry3<f64>> {
        Err(Refusal::NoRecordedHome {
            why: "a ROS 2 arm keeps no recorded home: every preview starts where the arm is (and its way home \
                  returns there), so after a Stop preview the plan again and arm it"
                .into(),
        }
        .into())
    }

    fn tool_in_robot_m(&self) -> Result<[f64; 3], String> {
        self.joints()?;
        match *self.tip_in_base.borrow() {
            Some((p, read)) if self.clock.now().saturating_duration_since(read) <= MAX_JOINT_STATE_AGE => Ok(p),
            Some(_) => {
                Err("the tool's position (by /compute_fk) is older than 500 ms: hold still and touch again".into())
            }
            None => Err("/compute_fk has not placed the tool yet".into()),
        }
    }

    fn set_calibration(&mut self, pairs: &[([f64; 3], [f64; 3])]) -> Result<()> {
        self.calibration = Ok(self.config.calibration.replace(pairs)?);
        Ok(())
    }

    fn calibration_in_force(&self) -> Result<Calibration, String> {
        self.calibration.clone()
    }

    fn envelope(&self) -> Result<crate::envelope::BaseEnvelope, String> {
        // The one `connect_ros` resolved from the config, which previews check against.
        Ok(self.envelope)
    }

    fn stop_action(&self) -> Arc<dyn StopAction> {
        Arc::new(CancelGoal {
            bridge: self.bridge.clone(),
            in_flight: self.in_flight.clone(),
        })
    }
}
