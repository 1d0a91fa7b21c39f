//! Stop: a handle that ends the arming and stops the arm from anywhere, without the driver's lock,
//! and the flag a step in flight reads. Every Stop bumps an epoch that nothing resets: a token and
//! a run remember the epoch they were armed in, so no Stop can be lost to a run that starts later.

use std::future::Future;
use std::pin::Pin;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use tokio::sync::watch;

use super::types::ArmStatus;
use crate::error::{ArmError, Result};
use crate::refusal::Refusal;

/// A boxed future, for the stop action.
pub type StopFuture = Pin<Box<dyn Future<Output = Result<()>> + Send>>;

/// How a backend stops what runs, from anywhere, without the driver (a Dashboard `stop`, a
/// `cancel_action_goal`).
pub trait StopAction: Send + Sync {
    /// Stops the running step (not an emergency stop).
    fn stop(&self) -> StopFuture;
}

/// What every Stop leaves for the driver, shared without the driver's lock.
#[derive(Default)]
pub(super) struct StopState {
    /// Counts the Stops ever pressed. A token and a run remember the epoch they were armed in, so
    /// a Stop pressed at any moment (while a run waits for the driver's lock, between steps, while
    /// armed and idle) voids them: nothing resets it.
    pub(super) epoch: AtomicU64,
    /// A Stop whose end was not confirmed: why (a fault the driver takes up at its next call).
    pub(super) unconfirmed: std::sync::Mutex<Option<String>>,
    /// Held while bytes that move the arm leave ([`StopFlag::send`]) and while a Stop bumps the
    /// epoch, so that every such send happens either before the Stop (and the Stop's own command
    /// follows it) or not at all.
    send_gate: tokio::sync::Mutex<()>,
}

/// How long a Stop waits for a send in progress before it goes ahead anyway.
const SEND_GATE_WAIT: Duration = Duration::from_secs(1);

/// Stops the running step and ends the arming; never needs a token or the driver.
#[derive(Clone)]
pub struct StopHandle {
    pub(super) state: Arc<StopState>,
    pub(super) action: Arc<dyn StopAction>,
    pub(super) status: watch::Sender<ArmStatus>,
}

impl StopHandle {
    /// Ends the arming at once (the token is void, a step in flight fails at its next check, a run
    /// sends no further step), then stops the arm and waits for the backend's confirmation. An
    /// error means the stop was not confirmed: the arm may still be moving, and the driver ends
    /// the run with that fault.
    pub async fn stop(&self) -> Result<()> {
        {
            // A send in progress finishes first (bounded): the stop command then follows it.
            let _gate = tokio::time::timeout(SEND_GATE_WAIT, self.state.send_gate.lock()).await;
            self.state.epoch.fetch_add(1, Ordering::SeqCst);
        }
        self.status.send_modify(|s| s.armed_by = None);
        match self.action.stop().await {
            Ok(()) => Ok(()),
            Err(e) => {
                let why = format!("Stop was not confirmed, the arm may still be moving: {e:#}");
                if let Ok(mut u) = self.state.unconfirmed.lock() {
                    *u = Some(why.clone());
                }
                self.status.send_modify(|s| {
                    s.fault = Some(why.clone());
                    s.scene_known = false;
                });
                Err(ArmError::StopNotConfirmed {
                    what: format!(
                        "Stop was not confirmed: the arm may still be moving; use the pendant's or the e-stop: {e}"
                    ),
                })
            }
        }
    }

    /// The number of Stops pressed so far.
    pub fn epoch(&self) -> u64 {
        self.state.epoch.load(Ordering::SeqCst)
    }
}

/// Whether the person asked to stop, as a step in flight sees it.
#[derive(Clone)]
pub struct StopFlag {
    pub(super) state: Arc<StopState>,
    pub(super) since: u64,
}

impl StopFlag {
    /// Whether Stop was pressed since the run was armed.
    pub fn requested(&self) -> bool {
        self.state.epoch.load(Ordering::SeqCst) != self.since
    }

    /// Sends what moves the arm (a program, a goal, a gripper command) unless Stop was pressed
    /// since the run was armed, with no Stop in between the check and the send: a Stop waits for
    /// the send to finish, so its own command reaches the arm after it.
    pub async fn send<T>(&self, send: impl Future<Output = Result<T>>) -> Result<T> {
        let _gate = self.state.send_gate.lock().await;
        if self.requested() {
            return Err(Refusal::StoppedNotSent.into());
        }
        send.await
    }
}
