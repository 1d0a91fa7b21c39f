//! The append-only audit log of every preview, arming, step sent, outcome and fault.

use std::io::Write as _;
use std::path::PathBuf;

use serde_json::json;

use crate::error::{ArmError, Result};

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
    pub fn write(&self, mut event: serde_json::Value) -> Result<()> {
        let t = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64());
        event["t_unix_s"] = json!(t);
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.path)
            .map_err(|e| ArmError::io(format!("opening the audit log {}", self.path.display()), e))?;
        writeln!(f, "{event}")
            .map_err(|e| ArmError::io(format!("writing the audit log {}", self.path.display()), e))?;
        Ok(())
    }
}
