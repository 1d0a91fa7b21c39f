//! The error contract every command and the server share: an error as `{"error": {kind, message, span}}`.

/// The error as docs/formats.md gives it: `{"error": {"kind", "message", "span"}}`.
pub fn error_json(err: &anyhow::Error) -> serde_json::Value {
    let core = err.chain().find_map(|e| e.downcast_ref::<srem_plan::Error>());
    let kind = match core {
        Some(e) => e.kind(),
        None if err.chain().any(|e| e.is::<std::io::Error>()) => "io",
        None => "input",
    };
    let mut body = serde_json::json!({ "kind": kind, "message": format!("{err:#}") });
    if let Some(span) = core.and_then(srem_plan::Error::span) {
        body["span"] = serde_json::json!([span.start, span.end]);
    }
    if let Some(suggestions) = core.map(srem_plan::Error::suggestions).filter(|s| !s.is_empty()) {
        body["suggestions"] = serde_json::json!(suggestions);
    }
    serde_json::json!({ "error": body })
}
