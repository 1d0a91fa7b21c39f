//! rosbridge v2's wire, as this client reads and writes it: the request frames, the frames that
//! come back ([`Incoming`], read by [`parse_incoming`] without ever panicking), an action's
//! [`ActionResult`] and its `action_msgs/GoalStatus` codes, and the error of a request never
//! answered. What rosbridge_suite's source says about the wire is in [`super::bridge`].

use std::time::Duration;

use serde_json::{Value, json};

use crate::error::{ArmError, Result};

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

    /// A result this client makes up for a goal that cannot end otherwise: status UNKNOWN, `why`
    /// as the values.
    pub(crate) fn failed(why: String) -> ActionResult {
        ActionResult {
            status: STATUS_UNKNOWN,
            values: Value::String(why),
            result: false,
        }
    }
}

/// The error for a request rosbridge never answered.
pub fn no_answer(op: &str, name: &str, timeout: Duration) -> ArmError {
    ArmError::NoAnswer {
        op: op.to_string(),
        name: name.to_string(),
        timeout,
    }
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
pub fn parse_incoming(text: &str) -> Result<Incoming> {
    let v: Value = serde_json::from_str(text).map_err(|error| ArmError::Json {
        context: "a frame from rosbridge is not JSON".into(),
        error,
    })?;
    let op = v
        .get("op")
        .and_then(Value::as_str)
        .ok_or_else(|| ArmError::bridge("a frame from rosbridge has no op"))?;
    let id = || -> Result<String> {
        match v.get("id") {
            Some(Value::String(s)) => Ok(s.clone()),
            Some(other) => Err(ArmError::bridge(format!("{op} with a non-string id {other}"))),
            None => Err(ArmError::bridge(format!("{op} without an id"))),
        }
    };
    let flag = |name: &str| -> Result<bool> {
        v.get(name)
            .and_then(Value::as_bool)
            .ok_or_else(|| ArmError::bridge(format!("{op} without a boolean {name}")))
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
                    None => return Err(ArmError::bridge(format!("action_result for {id} without a status"))),
                },
            };
            let status = status.as_i64().and_then(|s| i32::try_from(s).ok()).ok_or_else(|| {
                ArmError::bridge(format!("action_result for {id} with status {status}, not an integer"))
            })?;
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
                .ok_or_else(|| ArmError::bridge("publish without a topic"))?
                .to_string(),
            msg: v
                .get("msg")
                .cloned()
                .ok_or_else(|| ArmError::bridge("publish without a msg"))?,
        },
        "status" => Incoming::Status {
            id: v.get("id").and_then(Value::as_str).map(str::to_string),
            level: v.get("level").and_then(Value::as_str).unwrap_or("").to_string(),
            msg: v.get("msg").and_then(Value::as_str).unwrap_or("").to_string(),
        },
        other => Incoming::Other(other.to_string()),
    })
}
