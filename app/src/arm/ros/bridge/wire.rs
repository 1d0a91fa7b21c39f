//! rosbridge's wire: the request frames this client sends (`call_service`, `send_action_goal`,
//! `cancel_action_goal`, `subscribe`, `unsubscribe`), the frames it reads ([`Incoming`], parsed
//! without panics), and the words of a request that got no answer.

use std::time::Duration;

use anyhow::{Context as _, anyhow, bail};
use serde_json::{Value, json};

use super::ActionResult;

/// The error for a request rosbridge never answered.
pub fn no_answer(op: &str, name: &str, timeout: Duration) -> anyhow::Error {
    anyhow!(
        "no answer from rosbridge within {} s to {op} {name}: rosbridge < 2.0, a missing server, or a bad \
         request (see the bridge's log)",
        seconds_text(timeout)
    )
}

pub(super) fn seconds_text(d: Duration) -> String {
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
