//! The driver's safety rules, each as the refusal it gives: what was asked that the rule does not
//! allow, and what the person can do about it.

use thiserror::Error;

/// A request one of the driver's safety rules refuses. Nothing was sent to the arm.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum Refusal {
    /// The backend has no calibration in force.
    #[error("no calibration: {why}")]
    NoCalibration {
        /// Why there is none.
        why: String,
    },
    /// The config's base-frame envelope cannot be resolved.
    #[error("{why}")]
    NoEnvelope {
        /// Why.
        why: String,
    },
    /// A calibration tilts the table, has too large a residual or too few points.
    #[error("{why}")]
    BadCalibration {
        /// What is wrong with it.
        why: String,
    },
    /// Another client held a live token: both are disarmed.
    #[error("another client ({other}) was armed; both are disarmed now")]
    OtherClientArmed {
        /// The client that held it.
        other: String,
    },
    /// The preview in force was made for another client.
    #[error("the preview in force is another client's: preview this plan first")]
    OtherClientsPreview,
    /// The person did not confirm that the cell is clear.
    #[error("confirm that the cell is clear before arming")]
    CellNotClear,
    /// An arming check failed.
    #[error("cannot arm: {failed}")]
    ChecksFailed {
        /// The failed checks in words.
        failed: String,
    },
    /// Stop was pressed while the arming checks were read.
    #[error("Stop was pressed while arming: arm again")]
    StopWhileArming,
    /// A run without a token in force.
    #[error("not armed: preview, then arm")]
    NotArmed,
    /// A run with a token other than the one in force.
    #[error("the token does not match")]
    TokenMismatch,
    /// Stop was pressed after the arming: the token is void.
    #[error("Stop was pressed after arming: nothing is sent; arm again")]
    StopAfterArming,
    /// The token was used by another client than the one it was given to.
    #[error("the token belongs to another client; disarmed")]
    OtherClientsToken,
    /// The token's lifetime ran out.
    #[error("the token expired (60 s); arm again")]
    TokenExpired,
    /// The preview changed since the arming.
    #[error("the preview changed since arming; preview and arm again")]
    PreviewChanged,
    /// "Run all" was asked of a token armed for one step at a time.
    #[error("run all needs its own confirmation: arm again with run all")]
    RunAllNotConfirmed,
    /// A run without a preview.
    #[error("no preview")]
    NoPreview,
    /// Stop was pressed (or the token dropped) before step `step` was sent.
    #[error("step {step} not sent: stopped by the person; arm again to go on")]
    StoppedBeforeStep {
        /// The step that was not sent.
        step: usize,
    },
    /// A check failed right before step `step` would have been sent.
    #[error("step {step} not sent: {failed}")]
    CheckFailedBeforeStep {
        /// The step that was not sent.
        step: usize,
        /// The failed checks in words.
        failed: String,
    },
    /// Stop was pressed before this send: nothing is sent.
    #[error("stopped by the person: not sent")]
    StoppedNotSent,
    /// A touch names a marked point the config does not have.
    #[error("there is no marked point {index}: the config marks {marked}")]
    NoMarkedPoint {
        /// The point asked for.
        index: usize,
        /// How many the config marks.
        marked: usize,
    },
    /// Where the tool is cannot be read now.
    #[error("{why}")]
    ToolUnknown {
        /// Why.
        why: String,
    },
    /// A way home asked of a backend that keeps no recorded home.
    #[error("{why}")]
    NoRecordedHome {
        /// Why, and what to do instead.
        why: String,
    },
}
