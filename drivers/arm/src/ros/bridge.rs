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

use futures_util::{SinkExt as _, StreamExt as _};
use serde_json::Value;
use tokio::sync::{mpsc, oneshot, watch};
use tokio::time::Instant;
use tokio_tungstenite::tungstenite::Message;

pub use super::wire::{
    ActionResult, Incoming, STATUS_ABORTED, STATUS_ACCEPTED, STATUS_CANCELED, STATUS_CANCELING, STATUS_EXECUTING,
    STATUS_SUCCEEDED, STATUS_UNKNOWN, call_service_frame, cancel_action_goal_frame, no_answer, parse_incoming,
    send_action_goal_frame, subscribe_frame, unsubscribe_frame,
};
use crate::error::{ArmError, Result, seconds_text};

/// How many sent frames [`Bridge::sent_log`] keeps (the newest; [`Bridge::sent_count`] counts all).
pub const SENT_LOG_FRAMES: usize = 1024;

/// Feedback messages buffered per goal before new ones are dropped.
const FEEDBACK_BUFFER: usize = 64;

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
    services: HashMap<String, (String, oneshot::Sender<Result<Value>>)>,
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
            let _ = tx.send(Err(ArmError::bridge(format!(
                "rosbridge connection closed during call_service {service}: {reason}"
            ))));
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

impl Inner {
    fn send(&self, frame: Value) -> Result<()> {
        let text = frame.to_string();
        {
            let mut s = self.shared.lock();
            if let Some(reason) = &s.closed {
                return Err(ArmError::bridge(format!(
                    "the rosbridge connection to {} is closed: {reason}",
                    self.url
                )));
            }
            s.sent_count += 1;
            if s.sent.len() == SENT_LOG_FRAMES {
                s.sent.pop_front();
            }
            s.sent.push_back(frame);
        }
        self.out
            .send(Message::text(text))
            .map_err(|_| ArmError::bridge(format!("the rosbridge connection to {} is closed", self.url)))
    }

    fn next_id(&self, op: &str, name: &str) -> String {
        format!("{op}:{name}:{}", self.next_id.fetch_add(1, Ordering::Relaxed))
    }
}

impl Bridge {
    /// Connects to rosbridge at `url` (ws:// only: the config gives it; never a browser) within
    /// `timeout`.
    pub async fn connect(url: &str, timeout: Duration) -> Result<Bridge> {
        if !url.starts_with("ws://") {
            return Err(ArmError::bridge(format!(
                "the rosbridge address {url:?} is not a ws:// URL"
            )));
        }
        let (ws, _) = tokio::time::timeout(timeout, tokio_tungstenite::connect_async(url))
            .await
            .map_err(|_| {
                ArmError::bridge(format!(
                    "rosbridge at {url} did not accept a connection within {} s",
                    seconds_text(timeout)
                ))
            })?
            .map_err(|e| ArmError::bridge(format!("cannot connect to rosbridge at {url}: {e}")))?;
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
    pub async fn call_service(&self, service: &str, args: Value, timeout: Duration) -> Result<Value> {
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
    pub async fn send_action_goal(&self, action: &str, action_type: &str, args: Value) -> Result<ActionGoal> {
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
    pub async fn cancel_action_goal(&self, action: &str, goal_id: &str) -> Result<()> {
        self.inner.send(cancel_action_goal_frame(goal_id, action))
    }

    /// Subscribes (queue length 1, at most one message per `throttle_ms`).
    pub async fn subscribe(&self, topic: &str, msg_type: &str, throttle_ms: u32) -> Result<Subscription> {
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

    fn closed_error(&self, op: &str, name: &str) -> ArmError {
        let reason = self.closed().unwrap_or_else(|| "no reason known".to_string());
        ArmError::bridge(format!("rosbridge connection closed during {op} {name}: {reason}"))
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
                    Err(ArmError::bridge(format!(
                        "rosbridge: call_service {service} failed: {why}"
                    )))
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
                let _ = tx.send(Err(ArmError::bridge(format!(
                    "rosbridge error for call_service {service}: {msg}"
                ))));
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
    let why = parse_incoming(text).err().map_or_else(String::new, |e| e.to_string());
    let mut s = shared.lock();
    if let Some((service, tx)) = s.services.remove(id) {
        let _ = tx.send(Err(ArmError::bridge(format!(
            "unreadable answer to call_service {service}: {why}"
        ))));
    } else if let Some(goal) = s.goals.remove(id) {
        let _ = goal.result.send(ActionResult::failed(format!(
            "unreadable answer to send_action_goal {}: {why}",
            goal.action
        )));
    }
}

#[cfg(test)]
mod tests;
