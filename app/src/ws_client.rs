//! A WebSocket client of the workbench server (`/ws`), as the benchmarks that drive one over
//! loopback use it: connect, send a JSON message, wait for the reply of a request.

use std::net::SocketAddr;
use std::time::Duration;

use anyhow::Context as _;
use futures_util::{SinkExt as _, StreamExt as _};
use serde_json::Value;
use tokio_tungstenite::tungstenite::Message;

/// One connection to `/ws`.
pub type Socket = tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// Connects to the server at `addr` and returns the socket and its `welcome`.
pub async fn connect(addr: SocketAddr, wait: Duration) -> anyhow::Result<(Socket, Value)> {
    let (mut socket, _) = tokio::time::timeout(wait, tokio_tungstenite::connect_async(format!("ws://{addr}/ws")))
        .await
        .with_context(|| format!("no connection to ws://{addr}/ws in {wait:?}"))?
        .with_context(|| format!("cannot connect to ws://{addr}/ws"))?;
    let welcome = reply(&mut socket, None, &["welcome"], wait).await?;
    Ok((socket, welcome))
}

/// Sends `message` as one text message.
pub async fn send(socket: &mut Socket, message: &Value) -> anyhow::Result<()> {
    send_text(socket, message.to_string()).await
}

/// Sends `text` as one text message, whatever it holds.
pub async fn send_text(socket: &mut Socket, text: String) -> anyhow::Result<()> {
    socket.send(Message::Text(text.into())).await.context("cannot send")
}

/// The next message of one of `kinds` for request `id` (or with no id, as the server's answer to
/// a message it could not read has), within `wait`; other messages are skipped.
pub async fn reply(socket: &mut Socket, id: Option<u64>, kinds: &[&str], wait: Duration) -> anyhow::Result<Value> {
    let deadline = tokio::time::Instant::now() + wait;
    loop {
        let message = tokio::time::timeout_at(deadline, socket.next())
            .await
            .with_context(|| format!("no {} in {wait:?}", kinds.join(" or ")))?
            .context("the server closed the connection")?
            .context("the connection failed")?;
        let Message::Text(text) = message else { continue };
        let value: Value = serde_json::from_str(text.as_str()).context("the server sent a message that is not JSON")?;
        let for_us = id.is_none_or(|id| value["id"].as_u64() == Some(id) || value["id"].is_null());
        if for_us && kinds.iter().any(|kind| value["type"] == *kind) {
            return Ok(value);
        }
    }
}

/// Sends `message` and waits for its reply of one of `kinds`.
pub async fn ask(socket: &mut Socket, message: &Value, kinds: &[&str], wait: Duration) -> anyhow::Result<Value> {
    send(socket, message).await?;
    reply(socket, message["id"].as_u64(), kinds, wait).await
}
