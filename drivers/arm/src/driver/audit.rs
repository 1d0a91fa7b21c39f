//! The append-only audit log of every preview, arming, step sent, outcome and fault.

use std::io::Write as _;
use std::path::PathBuf;

use anyhow::Context as _;
use serde_json::json;

/// The append-only audit log.
pub struct AuditLog {
    path: PathBuf,
}

impl AuditLog {
    /// The log at `path` (created on first write).
    pub fn new(path: PathBuf) -> AuditLog {
        AuditLog { path }
    }

    /// Appends one event with its time.
    pub fn write(&self, mut event: serde_json::Value) -> anyhow::Result<()> {
        let t = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64());
        event["t_unix_s"] = json!(t);
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.path)
            .with_context(|| format!("opening the audit log {}", self.path.display()))?;
        writeln!(f, "{event}").with_context(|| format!("writing the audit log {}", self.path.display()))?;
        Ok(())
    }
}
