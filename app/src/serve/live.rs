//! Streaming a running plan's Langevin frames to the page while the sampler works.

use std::time::{Duration, Instant};

use srem_plan::{FrameSink, LiveFrame, TermConflict};
use tokio::sync::mpsc;

use super::protocol::ServerMsg;

/// Most `live_frame` messages a second: about what the page can draw.
pub const LIVE_FRAMES_PER_SECOND: u32 = 30;

/// Streams a running plan's frames to the page, throttled to `LIVE_FRAMES_PER_SECOND`. A frame
/// that finds the connection's queue full is dropped rather than waited for, so a slow page never
/// slows the sampler; the full trajectory follows once the sampler is done.
pub struct LiveSink {
    id: u64,
    tx: mpsc::Sender<ServerMsg>,
    last_sent: Option<Instant>,
}

impl LiveSink {
    /// A sink for the plan of request `id`.
    pub fn new(id: u64, tx: mpsc::Sender<ServerMsg>) -> Self {
        LiveSink {
            id,
            tx,
            last_sent: None,
        }
    }
}

impl FrameSink for LiveSink {
    fn wants_frame(&mut self) -> bool {
        let interval = Duration::from_secs(1) / LIVE_FRAMES_PER_SECOND;
        self.last_sent.is_none_or(|t| t.elapsed() >= interval)
    }

    fn frame(&mut self, live: LiveFrame) {
        self.last_sent = Some(Instant::now());
        self.tx.try_send(ServerMsg::LiveFrame { id: self.id, live }).ok();
    }

    /// Sent whole (waiting for room, on the plan's own thread), as it comes before any frame.
    fn conflicts(&mut self, conflicts: &[TermConflict]) {
        if !conflicts.is_empty() {
            let message = ServerMsg::PlanWarning {
                id: self.id,
                conflicts: conflicts.to_vec(),
            };
            // Once the tab is gone (the send fails), no message reaches it anyway.
            self.tx.blocking_send(message).ok();
        }
    }
}
