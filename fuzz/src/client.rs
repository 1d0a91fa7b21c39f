//! Every WebSocket client message, decoded and dispatched to a tab with no socket: each reply is
//! JSON, answers one of the ids asked or none, a message the server does not know is answered
//! with a protocol error, every request with an id is answered before its tab has closed (a
//! job that panicked would answer nothing), and the tab still serves after all of them.

use std::path::PathBuf;
use std::sync::OnceLock;

use serde_json::Value;
use srem::serve::offline::OfflineTab;
use srem::serve::protocol::{ClientMsg, MAX_MESSAGE_BYTES};
use srem::serve::state::ServeConfig;

use crate::instruction::library;

/// Messages read from one input.
const MAX_MESSAGES: usize = 8;

/// How long a closed tab's jobs may take to stop (they ask their stop flag every few ms).
const CLOSE_LIMIT: std::time::Duration = std::time::Duration::from_secs(60);

/// The protocol's messages that are never answered: they stop jobs, whose own replies say so.
const UNANSWERED: [&str; 2] = ["cancel", "cancel_training"];

fn runtime() -> &'static tokio::runtime::Runtime {
    static RUNTIME: OnceLock<tokio::runtime::Runtime> = OnceLock::new();
    RUNTIME.get_or_init(|| {
        tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .enable_all()
            .build()
            .expect("a tokio runtime starts")
    })
}

/// The folders a fuzzed tab saves into: fresh for each process, under the system's temporary
/// folder, so nothing a fuzz input asks to write lands in a checkout.
fn folders() -> &'static (PathBuf, PathBuf) {
    static FOLDERS: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    FOLDERS.get_or_init(|| {
        let root = std::env::temp_dir().join(format!("srem-fuzz-client-{}", std::process::id()));
        let (scenes, concepts) = (root.join("scenes"), root.join("concepts"));
        for dir in [&scenes, &concepts] {
            std::fs::create_dir_all(dir).expect("the fuzz folders can be made");
        }
        (scenes, concepts)
    })
}

/// Input: client messages, one a line.
pub fn check(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let lines: Vec<&str> = text.lines().take(MAX_MESSAGES).collect();
    check_messages(&lines);
}

/// Sends `lines` to a fresh tab, then one more request, and checks every reply.
pub fn check_messages(lines: &[&str]) {
    let (scenes, concepts) = folders().clone();
    let mut config = ServeConfig::new(library().clone(), scenes).expect("a server config");
    config.library_dir = Some(concepts);
    config.plan_slots = 1;
    let mut asked: Vec<u64> = Vec::new();
    let mut unknown = 0;
    for line in lines {
        // An over-long message is refused before it is read, so its id is not known.
        match serde_json::from_str::<Value>(line) {
            Ok(value) if line.len() <= MAX_MESSAGE_BYTES => {
                let id = value.get("id").and_then(Value::as_u64);
                let kind = value
                    .get("type")
                    .and_then(Value::as_str)
                    .unwrap_or_default()
                    .to_string();
                let known = serde_json::from_value::<ClientMsg>(value).is_ok();
                if !known {
                    unknown += 1;
                }
                if let Some(id) = id
                    && !(known && UNANSWERED.contains(&kind.as_str()))
                {
                    asked.push(id);
                }
            }
            _ => unknown += 1,
        }
    }
    let last_id = asked.iter().max().map_or(1, |m| m.saturating_add(1));
    let replies = runtime().block_on(async {
        let mut tab = OfflineTab::open(config).await;
        for line in lines {
            tab.send(line).await;
        }
        tab.send(&format!(r#"{{"type":"list_concepts","id":{last_id}}}"#)).await;
        tokio::time::timeout(CLOSE_LIMIT, tab.close())
            .await
            .unwrap_or_else(|_| panic!("a job of {lines:?} did not stop within {CLOSE_LIMIT:?} of its tab closing"))
    });
    let replies: Vec<Value> = replies
        .iter()
        .map(|r| serde_json::to_value(r).expect("a reply serialises"))
        .collect();
    let kind = |r: &Value| r["type"].as_str().unwrap_or_default().to_string();
    // What the failures print: each reply's type and id, not its whole text.
    let seen: Vec<String> = replies.iter().map(|r| format!("{}:{}", kind(r), r["id"])).collect();
    assert_eq!(
        replies.first().map(kind).as_deref(),
        Some("welcome"),
        "a tab opens with a welcome"
    );
    let protocol_errors = replies
        .iter()
        .filter(|r| kind(r) == "error" && r["error"]["kind"] == "protocol")
        .count();
    assert!(
        protocol_errors >= unknown,
        "{unknown} unknown messages, {protocol_errors} protocol errors: {seen:?}"
    );
    for reply in &replies {
        if let Some(id) = reply.get("id").and_then(Value::as_u64) {
            assert!(
                id == 0 || id == last_id || asked.contains(&id),
                "a reply to id {id}, never asked: {reply}"
            );
        }
    }
    let answered = |id: u64| replies.iter().any(|r| r.get("id").and_then(Value::as_u64) == Some(id));
    assert!(answered(last_id), "the tab stopped serving: {seen:?}");
    for &id in &asked {
        assert!(answered(id), "request {id} was never answered: {lines:?} → {seen:?}");
    }
}
