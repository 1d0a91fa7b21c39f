//! A rosbridge v2 client (rosbridge_suite ≥ 2.0) on tokio-tungstenite: `call_service`,
//! `send_action_goal` / `cancel_action_goal`, `subscribe` / `unsubscribe`, with ids correlated
//! across concurrent callers, one writer task and one reader task per connection.
//!
//! What rosbridge_suite's source says about the wire (2.1.0, `rosbridge_library`):
//! - Every reply carries the request's `id` (`capabilities/call_service.py`, `send_action_goal.py`);
//!   `publish` carries only the topic (`subscribe.py`), so several subscriptions to one topic get
//!   every message.
//! - `cancel_action_goal` takes the `id` of the `send_action_goal` it cancels, not a ROS goal UUID
//!   (`send_action_goal.py`: `client_handler_list[cid]`).
//! - An action ends with `action_result {status, values, result}`; `result` only says whether the
//!   bridge got a result at all, `status` is the `action_msgs/GoalStatus` the server ended with.
//!   With the fix of rosbridge_suite#1139 (`internal/actions.py`) a rejected goal or a missing
//!   action server answers `status` 0 (UNKNOWN), `result` false and `values` a string ("Action goal
//!   was rejected", "No action server available"); 2.1.0 never answers either.
//! - A `call_service` that fails, an unknown service included ("Service /x does not exist"), and
//!   args naming a field the message lacks (`message_conversion.py`) answer `result` false with the
//!   error text as `values`; a failing goal's args answer like a rejected goal.
//! - Errors in the frame itself (an unknown op, a missing or mistyped `service` / `action_type`, a
//!   name outside the globs) go to the bridge's own log only (`protocol.py` `log`): no answer at
//!   all. Hence every wait here is bounded and the timeout's message names the likely causes.
//! - With the bridge's default `send_action_goals_in_new_thread: false`, a goal runs on the thread
//!   that reads the connection: nothing else this client sends (a service call, a cancel) is read
//!   until the goal ends (`rosbridge_server/.../websocket_handler.py` `IncomingQueue`).
//! - A `status` message (`{"op": "status", "level": "error", "id": …}`) is not sent by the ROS 2
//!   bridge, but when one arrives with a request's id at level error it fails that request.

use std::collections::{HashMap, VecDeque};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, Weak};
use std::time::Duration;

use anyhow::{Context as _, anyhow, bail};
use futures_util::{SinkExt as _, StreamExt as _};
use serde_json::{Value, json};
use tokio::sync::{mpsc, oneshot, watch};
use tokio::time::Instant;
use tokio_tungstenite::tungstenite::Message;

/// `action_msgs/GoalStatus` UNKNOWN (also what the bridge reports when it could not run the goal).
pub const STATUS_UNKNOWN: i32 = 0;
/// `action_msgs/GoalStatus` ACCEPTED.
pub const STATUS_ACCEPTED: i32 = 1;
/// `action_msgs/GoalStatus` EXECUTING.
pub const STATUS_EXECUTING: i32 = 2;
/// `action_msgs/GoalStatus` CANCELING.
pub const STATUS_CANCELING: i32 = 3;
/// `action_msgs/GoalStatus` SUCCEEDED.
pub const STATUS_SUCCEEDED: i32 = 4;
/// `action_msgs/GoalStatus` CANCELED.
pub const STATUS_CANCELED: i32 = 5;
/// `action_msgs/GoalStatus` ABORTED.
pub const STATUS_ABORTED: i32 = 6;

/// How many sent frames [`Bridge::sent_log`] keeps (the newest; [`Bridge::sent_count`] counts all).
pub const SENT_LOG_FRAMES: usize = 1024;

/// Feedback messages buffered per goal before new ones are dropped.
const FEEDBACK_BUFFER: usize = 64;

/// How an action ended.
#[derive(Debug, Clone, PartialEq)]
pub struct ActionResult {
    /// `action_msgs/GoalStatus`: judge the outcome by this ([`STATUS_SUCCEEDED`] …).
    pub status: i32,
    /// The action's result message, or the bridge's (or this client's) error text as a string.
    pub values: Value,
    /// Whether the bridge obtained a result at all (not whether the action succeeded).
    pub result: bool,
}

impl ActionResult {
    /// Status SUCCEEDED (whatever `result` says).
    pub fn succeeded(&self) -> bool {
        self.status == STATUS_SUCCEEDED
    }

    /// The status's name, e.g. "ABORTED (6)".
    pub fn status_name(&self) -> String {
        let name = match self.status {
            STATUS_UNKNOWN => "UNKNOWN",
            STATUS_ACCEPTED => "ACCEPTED",
            STATUS_EXECUTING => "EXECUTING",
            STATUS_CANCELING => "CANCELING",
            STATUS_SUCCEEDED => "SUCCEEDED",
            STATUS_CANCELED => "CANCELED",
            STATUS_ABORTED => "ABORTED",
            _ => "not a GoalStatus",
        };
        format!("{name} ({})", self.status)
    }

    fn failed(why: String) -> ActionResult {
        ActionResult {
            status: STATUS_UNKNOWN,
            values: Value::String(why),
            result: false,
        }
    }
}

/// A goal sent: its id (for `cancel_action_goal`), its feedback, and its one result.
#[derive(Debug)]
pub struct ActionGoal {
    /// The `send_action_goal` id.
    pub id: String,
    /// Each `action_feedback`'s `values`, in order (ends after the result).
    pub feedback: mpsc::Receiver<Value>,
    /// The `action_result`; a closed connection or an error status gives status UNKNOWN with the
    /// reason as `values`.
    pub result: oneshot::Receiver<ActionResult>,
}

/// A subscription; dropping it unsubscribes.
#[derive(Debug)]
pub struct Subscription {
    /// The newest message and when it arrived (`None` before the first).
    pub latest: watch::Receiver<Option<(Value, Instant)>>,
    id: String,
    topic: String,
    inner: Weak<Inner>,
}

impl Subscription {
    /// The subscription's id.
    pub fn id(&self) -> &str {
        &self.id
    }
}

impl Drop for Subscription {
    fn drop(&mut self) {
        if let Some(inner) = self.inner.upgrade() {
            {
                let mut s = inner.shared.lock();
                if let Some(subs) = s.topics.get_mut(&self.topic) {
                    subs.retain(|(id, _)| *id != self.id);
                    if subs.is_empty() {
                        s.topics.remove(&self.topic);
                    }
                }
            }
            // Nothing to do when the connection is gone already.
            let _ = inner.send(unsubscribe_frame(&self.id, &self.topic));
        }
    }
}

/// A rosbridge connection; clones share it.
#[derive(Debug, Clone)]
pub struct Bridge {
    inner: Arc<Inner>,
}

#[derive(Debug)]
struct Inner {
    url: String,
    out: mpsc::UnboundedSender<Message>,
    shared: Arc<SharedLock>,
    next_id: AtomicU64,
    tasks: [tokio::task::AbortHandle; 2],
}

impl Drop for Inner {
    fn drop(&mut self) {
        for t in &self.tasks {
            t.abort();
        }
    }
}

#[derive(Debug, Default)]
struct SharedLock(Mutex<Shared>);

impl SharedLock {
    fn lock(&self) -> MutexGuard<'_, Shared> {
        // A panicking holder cannot leave the maps inconsistent for long; keep serving.
        self.0.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

type LatestSender = watch::Sender<Option<(Value, Instant)>>;

#[derive(Debug, Default)]
struct Shared {
    closed: Option<String>,
    services: HashMap<String, (String, oneshot::Sender<anyhow::Result<Value>>)>,
    goals: HashMap<String, Goal>,
    topics: HashMap<String, Vec<(String, LatestSender)>>,
    sent: VecDeque<Value>,
    sent_count: u64,
}

#[derive(Debug)]
struct Goal {
    action: String,
    feedback: mpsc::Sender<Value>,
    result: oneshot::Sender<ActionResult>,
}

impl Shared {
    /// Marks the connection closed and fails everything pending with the reason.
    fn close(&mut self, reason: String) {
        if self.closed.is_some() {
            return;
        }
        for (_, (service, tx)) in self.services.drain() {
            let _ = tx.send(Err(anyhow!(
                "rosbridge connection closed during call_service {service}: {reason}"
            )));
        }
        for (_, goal) in self.goals.drain() {
            let _ = goal.result.send(ActionResult::failed(format!(
                "rosbridge connection closed during send_action_goal {}: {reason}",
                goal.action
            )));
        }
        self.closed = Some(reason);
    }
}

/// The error for a request rosbridge never answered.
pub fn no_answer(op: &str, name: &str, timeout: Duration) -> anyhow::Error {
    anyhow!(
        "no answer from rosbridge within {} s to {op} {name}: rosbridge < 2.0, a missing server, or a bad \
         request (see the bridge's log)",
        seconds_text(timeout)
    )
}

fn seconds_text(d: Duration) -> String {
    let s = format!("{:.3}", d.as_secs_f64());
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// `call_service`.
pub fn call_service_frame(id: &str, service: &str, args: &Value) -> Value {
    json!({"op": "call_service", "id": id, "service": service, "args": args})
}

/// `send_action_goal` with feedback.
pub fn send_action_goal_frame(id: &str, action: &str, action_type: &str, args: &Value) -> Value {
    json!({
        "op": "send_action_goal", "id": id, "action": action, "action_type": action_type,
        "args": args, "feedback": true,
    })
}

/// `cancel_action_goal` of the goal sent with `goal_id`.
pub fn cancel_action_goal_frame(goal_id: &str, action: &str) -> Value {
    json!({"op": "cancel_action_goal", "id": goal_id, "action": action})
}

/// `subscribe`, newest message only.
pub fn subscribe_frame(id: &str, topic: &str, msg_type: &str, throttle_ms: u32) -> Value {
    json!({
        "op": "subscribe", "id": id, "topic": topic, "type": msg_type,
        "throttle_rate": throttle_ms, "queue_length": 1,
    })
}

/// `unsubscribe` of one subscription.
pub fn unsubscribe_frame(id: &str, topic: &str) -> Value {
    json!({"op": "unsubscribe", "id": id, "topic": topic})
}

/// A frame from the bridge, as far as this client reads it.
#[derive(Debug, Clone, PartialEq)]
pub enum Incoming {
    /// `service_response`.
    ServiceResponse {
        /// The request's id.
        id: String,
        /// `values` (a string when `result` is false; `null` when left out).
        values: Value,
        /// Whether the call succeeded.
        result: bool,
    },
    /// `action_feedback`.
    ActionFeedback {
        /// The goal's id.
        id: String,
        /// The feedback message.
        values: Value,
    },
    /// `action_result`.
    ActionResult {
        /// The goal's id.
        id: String,
        /// How it ended.
        result: ActionResult,
    },
    /// `publish`.
    Publish {
        /// The topic.
        topic: String,
        /// The message.
        msg: Value,
    },
    /// `status`.
    Status {
        /// The request's id, if it names one.
        id: Option<String>,
        /// `error`, `warning`, `info`, …
        level: String,
        /// The text.
        msg: String,
    },
    /// Any other op (fragments, png, …): not read.
    Other(String),
}

/// Reads one text frame; a frame that is not a rosbridge message is an error, never a panic.
pub fn parse_incoming(text: &str) -> anyhow::Result<Incoming> {
    let v: Value = serde_json::from_str(text).context("a frame from rosbridge is not JSON")?;
    let op = v
        .get("op")
        .and_then(Value::as_str)
        .context("a frame from rosbridge has no op")?;
    let id = || -> anyhow::Result<String> {
        match v.get("id") {
            Some(Value::String(s)) => Ok(s.clone()),
            Some(other) => bail!("{op} with a non-string id {other}"),
            None => bail!("{op} without an id"),
        }
    };
    let flag = |name: &str| -> anyhow::Result<bool> {
        v.get(name)
            .and_then(Value::as_bool)
            .with_context(|| format!("{op} without a boolean {name}"))
    };
    Ok(match op {
        "service_response" => Incoming::ServiceResponse {
            id: id()?,
            values: v.get("values").cloned().unwrap_or(Value::Null),
            result: flag("result")?,
        },
        "action_feedback" => Incoming::ActionFeedback {
            id: id()?,
            values: v.get("values").cloned().unwrap_or(Value::Null),
        },
        "action_result" => {
            let id = id()?;
            let values = v.get("values").cloned().unwrap_or(Value::Null);
            // Builds before rosbridge_suite#953 put the status inside `values`.
            let (status, values) = match v.get("status") {
                Some(s) => (s.clone(), values),
                None => match values.get("status") {
                    Some(s) => (s.clone(), values.get("result").cloned().unwrap_or(Value::Null)),
                    None => bail!("action_result for {id} without a status"),
                },
            };
            let status = status
                .as_i64()
                .and_then(|s| i32::try_from(s).ok())
                .with_context(|| format!("action_result for {id} with status {status}, not an integer"))?;
            Incoming::ActionResult {
                id,
                result: ActionResult {
                    status,
                    values,
                    result: flag("result")?,
                },
            }
        }
        "publish" => Incoming::Publish {
            topic: v
                .get("topic")
                .and_then(Value::as_str)
                .context("publish without a topic")?
                .to_string(),
            msg: v.get("msg").cloned().context("publish without a msg")?,
        },
        "status" => Incoming::Status {
            id: v.get("id").and_then(Value::as_str).map(str::to_string),
            level: v.get("level").and_then(Value::as_str).unwrap_or("").to_string(),
            msg: v.get("msg").and_then(Value::as_str).unwrap_or("").to_string(),
        },
        other => Incoming::Other(other.to_string()),
    })
}

impl Inner {
    fn send(&self, frame: Value) -> anyhow::Result<()> {
        let text = frame.to_string();
        {
            let mut s = self.shared.lock();
            if let Some(reason) = &s.closed {
                bail!("the rosbridge connection to {} is closed: {reason}", self.url);
            }
            s.sent_count += 1;
            if s.sent.len() == SENT_LOG_FRAMES {
                s.sent.pop_front();
            }
            s.sent.push_back(frame);
        }
        self.out
            .send(Message::text(text))
            .map_err(|_| anyhow!("the rosbridge connection to {} is closed", self.url))
    }

    fn next_id(&self, op: &str, name: &str) -> String {
        format!("{op}:{name}:{}", self.next_id.fetch_add(1, Ordering::Relaxed))
    }
}

impl Bridge {
    /// Connects to rosbridge at `url` (ws:// only: the config gives it; never a browser) within
    /// `timeout`.
    pub async fn connect(url: &str, timeout: Duration) -> anyhow::Result<Bridge> {
        if !url.starts_with("ws://") {
            bail!("the rosbridge address {url:?} is not a ws:// URL");
        }
        let (ws, _) = tokio::time::timeout(timeout, tokio_tungstenite::connect_async(url))
            .await
            .map_err(|_| {
                anyhow!(
                    "rosbridge at {url} did not accept a connection within {} s",
                    seconds_text(timeout)
                )
            })?
            .with_context(|| format!("cannot connect to rosbridge at {url}"))?;
        let (mut sink, mut stream) = ws.split();
        let shared = Arc::new(SharedLock::default());
        let (out, mut rx) = mpsc::unbounded_channel::<Message>();
        let writer_shared = shared.clone();
        let writer = tokio::spawn(async move {
            while let Some(msg) = rx.recv().await {
                let closing = matches!(msg, Message::Close(_));
                if let Err(e) = sink.send(msg).await {
                    writer_shared.lock().close(format!("sending to rosbridge failed: {e}"));
                    return;
                }
                if closing {
                    return;
                }
            }
            let _ = sink.close().await;
        });
        let reader_shared = shared.clone();
        let reader = tokio::spawn(async move {
            let reason = loop {
                match stream.next().await {
                    None => break "rosbridge closed the connection".to_string(),
                    Some(Err(e)) => break format!("reading from rosbridge failed: {e}"),
                    Some(Ok(Message::Text(text))) => dispatch(&reader_shared, text.as_str()),
                    Some(Ok(Message::Close(frame))) => {
                        break match frame {
                            Some(f) if !f.reason.is_empty() => format!("rosbridge closed the connection: {}", f.reason),
                            _ => "rosbridge closed the connection".to_string(),
                        };
                    }
                    // Pings are answered by tungstenite; binary (CBOR/BSON) is never asked for.
                    Some(Ok(_)) => {}
                }
            };
            reader_shared.lock().close(reason);
        });
        Ok(Bridge {
            inner: Arc::new(Inner {
                url: url.to_string(),
                out,
                shared,
                next_id: AtomicU64::new(1),
                tasks: [writer.abort_handle(), reader.abort_handle()],
            }),
        })
    }

    /// Calls a service; `Ok(values)` when the bridge says `result: true`, else the bridge's text.
    pub async fn call_service(&self, service: &str, args: Value, timeout: Duration) -> anyhow::Result<Value> {
        let id = self.inner.next_id("call_service", service);
        let (tx, rx) = oneshot::channel();
        self.inner
            .shared
            .lock()
            .services
            .insert(id.clone(), (service.to_string(), tx));
        if let Err(e) = self.inner.send(call_service_frame(&id, service, &args)) {
            self.inner.shared.lock().services.remove(&id);
            return Err(e);
        }
        match tokio::time::timeout(timeout, rx).await {
            Ok(Ok(answer)) => answer,
            Ok(Err(_)) => Err(self.closed_error("call_service", service)),
            Err(_) => {
                self.inner.shared.lock().services.remove(&id);
                Err(no_answer("call_service", service, timeout))
            }
        }
    }

    /// Sends a goal with feedback on; returns once it is queued (nothing is awaited on the wire).
    pub async fn send_action_goal(&self, action: &str, action_type: &str, args: Value) -> anyhow::Result<ActionGoal> {
        let id = self.inner.next_id("send_action_goal", action);
        let (feedback_tx, feedback) = mpsc::channel(FEEDBACK_BUFFER);
        let (result_tx, result) = oneshot::channel();
        self.inner.shared.lock().goals.insert(
            id.clone(),
            Goal {
                action: action.to_string(),
                feedback: feedback_tx,
                result: result_tx,
            },
        );
        if let Err(e) = self.inner.send(send_action_goal_frame(&id, action, action_type, &args)) {
            self.inner.shared.lock().goals.remove(&id);
            return Err(e);
        }
        Ok(ActionGoal { id, feedback, result })
    }

    /// Asks the bridge to cancel the goal sent with `goal_id` (its result then ends the goal).
    pub async fn cancel_action_goal(&self, action: &str, goal_id: &str) -> anyhow::Result<()> {
        self.inner.send(cancel_action_goal_frame(goal_id, action))
    }

    /// Subscribes (queue length 1, at most one message per `throttle_ms`).
    pub async fn subscribe(&self, topic: &str, msg_type: &str, throttle_ms: u32) -> anyhow::Result<Subscription> {
        let id = self.inner.next_id("subscribe", topic);
        let (tx, latest) = watch::channel(None);
        self.inner
            .shared
            .lock()
            .topics
            .entry(topic.to_string())
            .or_default()
            .push((id.clone(), tx));
        let subscription = Subscription {
            latest,
            id: id.clone(),
            topic: topic.to_string(),
            inner: Arc::downgrade(&self.inner),
        };
        // On failure the subscription's drop takes it out again.
        self.inner.send(subscribe_frame(&id, topic, msg_type, throttle_ms))?;
        Ok(subscription)
    }

    /// `None` while the socket is open; else why it closed.
    pub fn closed(&self) -> Option<String> {
        self.inner.shared.lock().closed.clone()
    }

    /// Closes the connection: pending requests fail with "closed by this client".
    pub fn close(&self) {
        let _ = self.inner.out.send(Message::Close(None));
        self.inner.shared.lock().close("closed by this client".to_string());
    }

    /// The frames this client sent, oldest first (the newest [`SENT_LOG_FRAMES`]).
    pub fn sent_log(&self) -> Vec<Value> {
        self.inner.shared.lock().sent.iter().cloned().collect()
    }

    /// How many frames this client sent in all.
    pub fn sent_count(&self) -> u64 {
        self.inner.shared.lock().sent_count
    }

    fn closed_error(&self, op: &str, name: &str) -> anyhow::Error {
        let reason = self.closed().unwrap_or_else(|| "no reason known".to_string());
        anyhow!("rosbridge connection closed during {op} {name}: {reason}")
    }
}

/// Routes one frame to whoever waits for it; unknown ids and unreadable frames are dropped.
fn dispatch(shared: &SharedLock, text: &str) {
    let Ok(frame) = parse_incoming(text) else {
        // A reply that cannot be read and names a pending id fails that request.
        fail_unreadable(shared, text);
        return;
    };
    let mut s = shared.lock();
    match frame {
        Incoming::ServiceResponse { id, values, result } => {
            if let Some((service, tx)) = s.services.remove(&id) {
                let answer = if result {
                    Ok(values)
                } else {
                    let why = values.as_str().map_or_else(|| values.to_string(), str::to_string);
                    Err(anyhow!("rosbridge: call_service {service} failed: {why}"))
                };
                let _ = tx.send(answer);
            }
        }
        Incoming::ActionFeedback { id, values } => {
            if let Some(goal) = s.goals.get(&id) {
                // A full buffer drops the newest feedback: the result still arrives.
                let _ = goal.feedback.try_send(values);
            }
        }
        Incoming::ActionResult { id, result } => {
            if let Some(goal) = s.goals.remove(&id) {
                let _ = goal.result.send(result);
            }
        }
        Incoming::Publish { topic, msg } => {
            if let Some(subs) = s.topics.get(&topic) {
                let now = Instant::now();
                for (_, tx) in subs {
                    tx.send_replace(Some((msg.clone(), now)));
                }
            }
        }
        Incoming::Status {
            id: Some(id),
            level,
            msg,
        } if level == "error" => {
            if let Some((service, tx)) = s.services.remove(&id) {
                let _ = tx.send(Err(anyhow!("rosbridge error for call_service {service}: {msg}")));
            } else if let Some(goal) = s.goals.remove(&id) {
                let _ = goal.result.send(ActionResult::failed(format!(
                    "rosbridge error for send_action_goal {}: {msg}",
                    goal.action
                )));
            }
        }
        Incoming::Status { .. } | Incoming::Other(_) => {}
    }
}

fn fail_unreadable(shared: &SharedLock, text: &str) {
    let Ok(v) = serde_json::from_str::<Value>(text) else {
        return;
    };
    let Some(id) = v.get("id").and_then(Value::as_str) else {
        return;
    };
    let why = parse_incoming(text)
        .err()
        .map_or_else(String::new, |e| format!("{e:#}"));
    let mut s = shared.lock();
    if let Some((service, tx)) = s.services.remove(id) {
        let _ = tx.send(Err(anyhow!("unreadable answer to call_service {service}: {why}")));
    } else if let Some(goal) = s.goals.remove(id) {
        let _ = goal.result.send(ActionResult::failed(format!(
            "unreadable answer to send_action_goal {}: {why}",
            goal.action
        )));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tokio::net::TcpListener;
    use tokio::time::timeout;

    const LIMIT: Duration = Duration::from_secs(20);

    #[test]
    fn request_frames_golden() {
        let args = json!({"a": 1});
        assert_eq!(
            call_service_frame("call_service:/compute_ik:1", "/compute_ik", &args).to_string(),
            r#"{"args":{"a":1},"id":"call_service:/compute_ik:1","op":"call_service","service":"/compute_ik"}"#
        );
        assert_eq!(
            send_action_goal_frame(
                "g1",
                "/execute_trajectory",
                "moveit_msgs/action/ExecuteTrajectory",
                &args
            ),
            json!({"op": "send_action_goal", "id": "g1", "action": "/execute_trajectory",
                   "action_type": "moveit_msgs/action/ExecuteTrajectory", "args": {"a": 1}, "feedback": true})
        );
        assert_eq!(
            cancel_action_goal_frame("g1", "/execute_trajectory"),
            json!({"op": "cancel_action_goal", "id": "g1", "action": "/execute_trajectory"})
        );
        assert_eq!(
            subscribe_frame("s1", "/joint_states", "sensor_msgs/msg/JointState", 50),
            json!({"op": "subscribe", "id": "s1", "topic": "/joint_states", "type": "sensor_msgs/msg/JointState",
                   "throttle_rate": 50, "queue_length": 1})
        );
        assert_eq!(
            unsubscribe_frame("s1", "/joint_states"),
            json!({"op": "unsubscribe", "id": "s1", "topic": "/joint_states"})
        );
    }

    #[test]
    fn replies_parse() {
        assert_eq!(
            parse_incoming(r#"{"op":"service_response","id":"a","service":"/s","values":{"x":1},"result":true}"#)
                .unwrap(),
            Incoming::ServiceResponse {
                id: "a".into(),
                values: json!({"x": 1}),
                result: true
            }
        );
        assert_eq!(
            parse_incoming(
                r#"{"op":"service_response","id":"a","service":"/s","values":"Service /s does not exist",
                    "result":false}"#
            )
            .unwrap(),
            Incoming::ServiceResponse {
                id: "a".into(),
                values: json!("Service /s does not exist"),
                result: false
            }
        );
        assert_eq!(
            parse_incoming(r#"{"op":"action_feedback","id":"g","action":"/a","values":{"state":"MONITOR"}}"#).unwrap(),
            Incoming::ActionFeedback {
                id: "g".into(),
                values: json!({"state": "MONITOR"})
            }
        );
        // result true with status ABORTED is a failure: the status decides.
        let Incoming::ActionResult { id, result } = parse_incoming(
            r#"{"op":"action_result","id":"g","action":"/a","values":{"error_code":{"val":-4}},"status":6,
                "result":true}"#,
        )
        .unwrap() else {
            panic!("not an action result")
        };
        assert_eq!(id, "g");
        assert!(!result.succeeded());
        assert_eq!(result.status_name(), "ABORTED (6)");
        assert!(result.result);
        let Incoming::ActionResult { result, .. } = parse_incoming(
            r#"{"op":"action_result","id":"g","action":"/a","values":"Action goal was rejected","status":0,
                "result":false}"#,
        )
        .unwrap() else {
            panic!("not an action result")
        };
        assert_eq!(result.status, STATUS_UNKNOWN);
        assert_eq!(result.values, json!("Action goal was rejected"));
        // The pre-#953 shape: status inside values.
        let Incoming::ActionResult { result, .. } = parse_incoming(
            r#"{"op":"action_result","id":"g","action":"/a","values":{"status":4,"result":{"error_code":{"val":1}}},
                "result":true}"#,
        )
        .unwrap() else {
            panic!("not an action result")
        };
        assert!(result.succeeded());
        assert_eq!(result.values, json!({"error_code": {"val": 1}}));
        assert_eq!(
            parse_incoming(r#"{"op":"publish","topic":"/t","msg":{"mode":1}}"#).unwrap(),
            Incoming::Publish {
                topic: "/t".into(),
                msg: json!({"mode": 1})
            }
        );
        assert_eq!(
            parse_incoming(r#"{"op":"status","level":"error","msg":"call_service: bad","id":"a"}"#).unwrap(),
            Incoming::Status {
                id: Some("a".into()),
                level: "error".into(),
                msg: "call_service: bad".into()
            }
        );
        assert_eq!(
            parse_incoming(r#"{"op":"png","data":"x"}"#).unwrap(),
            Incoming::Other("png".into())
        );
        for bad in [
            "not json",
            "[1]",
            r#"{"id":"a"}"#,
            r#"{"op":"service_response","id":"a","values":{}}"#,
            r#"{"op":"service_response","id":7,"result":true}"#,
            r#"{"op":"action_result","id":"g","status":"4","result":true}"#,
            r#"{"op":"action_result","id":"g","status":1e40,"result":true}"#,
            r#"{"op":"publish","msg":{}}"#,
        ] {
            assert!(parse_incoming(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_timeout_names_the_causes() {
        assert_eq!(
            no_answer("call_service", "/compute_ik", Duration::from_millis(2500)).to_string(),
            "no answer from rosbridge within 2.5 s to call_service /compute_ik: rosbridge < 2.0, a missing server, \
             or a bad request (see the bridge's log)"
        );
        assert_eq!(seconds_text(Duration::from_secs(5)), "5");
    }

    /// A scripted server: for each text frame, `answer` gives the frames to send back.
    async fn script_server(
        answer: impl Fn(&Value) -> Vec<Value> + Send + 'static,
    ) -> (String, tokio::task::JoinHandle<()>) {
        let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
        let url = format!("ws://{}", listener.local_addr().unwrap());
        let task = tokio::spawn(async move {
            let (stream, _) = listener.accept().await.unwrap();
            let mut ws = tokio_tungstenite::accept_async(stream).await.unwrap();
            while let Some(Ok(msg)) = ws.next().await {
                let Message::Text(text) = msg else { continue };
                let v: Value = serde_json::from_str(text.as_str()).unwrap();
                for reply in answer(&v) {
                    if reply == json!("close") {
                        let _ = ws.close(None).await;
                        return;
                    }
                    ws.send(Message::text(reply.to_string())).await.unwrap();
                }
            }
        });
        (url, task)
    }

    #[tokio::test]
    async fn concurrent_calls_get_their_own_answers() {
        // Answers every call in reverse order of arrival, after three have come, plus a stray one.
        let pending = Arc::new(Mutex::new(Vec::<Value>::new()));
        let (url, _server) = script_server(move |v| {
            let mut p = pending.lock().unwrap();
            p.push(v.clone());
            if p.len() < 3 {
                return vec![];
            }
            let mut out =
                vec![json!({"op": "service_response", "id": "nobody", "service": "/x", "values": {}, "result": true})];
            for r in p.drain(..).rev() {
                out.push(json!({"op": "service_response", "id": r["id"], "service": r["service"],
                                "values": {"echo": r["args"]["n"]}, "result": true}));
            }
            out
        })
        .await;
        let bridge = timeout(LIMIT, Bridge::connect(&url, LIMIT)).await.unwrap().unwrap();
        let calls: Vec<_> = (0..3)
            .map(|n| {
                let b = bridge.clone();
                tokio::spawn(async move { b.call_service("/echo", json!({"n": n}), LIMIT).await })
            })
            .collect();
        for (n, call) in calls.into_iter().enumerate() {
            let values = timeout(LIMIT, call).await.unwrap().unwrap().unwrap();
            assert_eq!(values, json!({"echo": n}));
        }
        let ids: Vec<Value> = bridge.sent_log().iter().map(|f| f["id"].clone()).collect();
        assert_eq!(ids.len(), 3);
        assert!(ids[0] != ids[1] && ids[1] != ids[2] && ids[0] != ids[2]);
        assert_eq!(bridge.sent_count(), 3);
    }

    #[tokio::test]
    async fn failures_timeouts_and_status_errors() {
        let (url, _server) = script_server(|v| match v["service"].as_str() {
            Some("/fails") => vec![json!({"op": "service_response", "id": v["id"], "service": "/fails",
                                          "values": "Service /fails does not exist", "result": false})],
            Some("/status") => vec![json!({"op": "status", "level": "error", "id": v["id"], "msg": "bad args"})],
            Some("/garbled") => vec![json!({"op": "service_response", "id": v["id"], "values": {}})],
            _ => vec![],
        })
        .await;
        let bridge = timeout(LIMIT, Bridge::connect(&url, LIMIT)).await.unwrap().unwrap();
        let e = bridge.call_service("/fails", json!({}), LIMIT).await.unwrap_err();
        assert_eq!(
            e.to_string(),
            "rosbridge: call_service /fails failed: Service /fails does not exist"
        );
        let e = bridge.call_service("/status", json!({}), LIMIT).await.unwrap_err();
        assert_eq!(e.to_string(), "rosbridge error for call_service /status: bad args");
        let e = bridge.call_service("/garbled", json!({}), LIMIT).await.unwrap_err();
        assert!(
            e.to_string().contains("unreadable answer to call_service /garbled"),
            "{e}"
        );
        let started = Instant::now();
        let e = bridge
            .call_service("/silent", json!({}), Duration::from_millis(200))
            .await
            .unwrap_err();
        assert!(started.elapsed() < Duration::from_secs(5));
        assert_eq!(
            e.to_string(),
            no_answer("call_service", "/silent", Duration::from_millis(200)).to_string()
        );
        assert!(bridge.closed().is_none());
    }

    #[tokio::test]
    async fn a_closed_socket_fails_everything_pending_at_once() {
        let (url, _server) = script_server(|v| {
            if v["service"] == "/close" {
                vec![json!("close")]
            } else {
                vec![]
            }
        })
        .await;
        let bridge = timeout(LIMIT, Bridge::connect(&url, LIMIT)).await.unwrap().unwrap();
        let waiting = {
            let b = bridge.clone();
            tokio::spawn(async move { b.call_service("/slow", json!({}), Duration::from_secs(600)).await })
        };
        let goal = bridge
            .send_action_goal("/execute_trajectory", "moveit_msgs/action/ExecuteTrajectory", json!({}))
            .await
            .unwrap();
        // Let the first two reach the server before the one that closes it.
        tokio::time::sleep(Duration::from_millis(100)).await;
        let e = timeout(
            LIMIT,
            bridge.call_service("/close", json!({}), Duration::from_secs(600)),
        )
        .await
        .unwrap()
        .unwrap_err();
        assert!(e.to_string().contains("rosbridge closed the connection"), "{e}");
        let e = timeout(LIMIT, waiting).await.unwrap().unwrap().unwrap_err();
        assert!(e.to_string().contains("closed during call_service /slow"), "{e}");
        let result = timeout(LIMIT, goal.result).await.unwrap().unwrap();
        assert_eq!(result.status, STATUS_UNKNOWN);
        assert!(!result.result);
        assert!(
            result
                .values
                .as_str()
                .unwrap()
                .contains("closed during send_action_goal")
        );
        assert!(bridge.closed().unwrap().contains("rosbridge closed the connection"));
        let e = bridge.call_service("/after", json!({}), LIMIT).await.unwrap_err();
        assert!(e.to_string().contains("is closed"), "{e}");
        assert!(bridge.subscribe("/t", "std_msgs/msg/String", 0).await.is_err());
    }

    #[tokio::test]
    async fn goals_and_subscriptions_route_by_id_and_topic() {
        let (url, _server) = script_server(|v| match v["op"].as_str() {
            Some("send_action_goal") => vec![
                json!({"op": "action_feedback", "id": v["id"], "action": v["action"], "values": {"state": "MONITOR"}}),
                json!({"op": "action_result", "id": "someone else", "action": v["action"], "values": {},
                       "status": 4, "result": true}),
                json!({"op": "action_result", "id": v["id"], "action": v["action"],
                       "values": {"error_code": {"val": -4}}, "status": 6, "result": true}),
            ],
            Some("subscribe") => vec![json!({"op": "publish", "topic": v["topic"], "msg": {"mode": 7}})],
            _ => vec![],
        })
        .await;
        let bridge = timeout(LIMIT, Bridge::connect(&url, LIMIT)).await.unwrap().unwrap();
        let mut goal = bridge
            .send_action_goal(
                "/execute_trajectory",
                "moveit_msgs/action/ExecuteTrajectory",
                json!({"trajectory": {}}),
            )
            .await
            .unwrap();
        let feedback = timeout(LIMIT, goal.feedback.recv()).await.unwrap().unwrap();
        assert_eq!(feedback, json!({"state": "MONITOR"}));
        let result = timeout(LIMIT, goal.result).await.unwrap().unwrap();
        assert_eq!(result.status, STATUS_ABORTED);
        assert!(!result.succeeded());
        assert_eq!(timeout(LIMIT, goal.feedback.recv()).await.unwrap(), None);
        bridge
            .cancel_action_goal("/execute_trajectory", &goal.id)
            .await
            .unwrap();
        let mut sub = bridge
            .subscribe(
                "/io_and_status_controller/robot_mode",
                "ur_dashboard_msgs/msg/RobotMode",
                100,
            )
            .await
            .unwrap();
        timeout(LIMIT, sub.latest.wait_for(Option::is_some))
            .await
            .unwrap()
            .unwrap();
        let (msg, _) = sub.latest.borrow().clone().unwrap();
        assert_eq!(msg, json!({"mode": 7}));
        let sub_id = sub.id().to_string();
        drop(sub);
        let log = bridge.sent_log();
        assert_eq!(log.len(), 4);
        assert_eq!(log[1], cancel_action_goal_frame(&goal.id, "/execute_trajectory"));
        assert_eq!(
            log[3],
            unsubscribe_frame(&sub_id, "/io_and_status_controller/robot_mode")
        );
    }

    #[tokio::test]
    async fn connect_refuses_other_schemes_and_dead_ports() {
        let e = Bridge::connect("wss://example.org:9090", LIMIT).await.unwrap_err();
        assert!(e.to_string().contains("not a ws:// URL"));
        let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
        let url = format!("ws://{}", listener.local_addr().unwrap());
        drop(listener);
        assert!(timeout(LIMIT, Bridge::connect(&url, LIMIT)).await.unwrap().is_err());
    }
}
