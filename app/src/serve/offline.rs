//! A tab with no socket: a client's text messages in, the server's replies out, served by the
//! same session code as a WebSocket tab. The WebSocket protocol's fuzz target drives it.

use std::sync::Arc;

use tokio::sync::mpsc;

use super::protocol::ServerMsg;
use super::session::Session;
use super::state::{ServeConfig, Shared};

/// Replies the channel holds before a job waits for them to be read.
const REPLY_BUFFER: usize = 4096;

/// One tab of a server made of its config.
pub struct OfflineTab {
    session: Session,
    replies: mpsc::Receiver<ServerMsg>,
}

impl OfflineTab {
    /// Opens a tab on a server of `config`; its first reply is the `welcome`. Call it on a tokio
    /// runtime with blocking threads (the session's jobs run on them).
    pub async fn open(config: ServeConfig) -> OfflineTab {
        let (tx, replies) = mpsc::channel(REPLY_BUFFER);
        let session = Session::new(Arc::new(Shared::new(config)), tx);
        session.welcome().await;
        OfflineTab { session, replies }
    }

    /// Handles one text message as the socket would have.
    pub async fn send(&mut self, text: &str) {
        self.session.handle(text).await;
    }

    /// Stops every job, as a closing tab does, waits until the last one has answered, and gives
    /// every reply since the tab opened that was not yet taken.
    pub async fn close(self) -> Vec<ServerMsg> {
        let OfflineTab { session, mut replies } = self;
        session.cancel_all();
        drop(session);
        let mut all = Vec::new();
        while let Some(reply) = replies.recv().await {
            all.push(reply);
        }
        all
    }
}
