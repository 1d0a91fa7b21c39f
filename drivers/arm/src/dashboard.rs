//! The Dashboard server client (port 29999): one `\n`-terminated line per command, one reply line.
//! Only reads and `stop`: it never powers on, releases brakes or unlocks a protective stop.
//! Also the script sender for the secondary interface (30002).

use std::time::Duration;

use tokio::io::{AsyncBufReadExt as _, AsyncWriteExt as _, BufReader};
use tokio::net::TcpStream;
use tokio::net::tcp::{OwnedReadHalf, OwnedWriteHalf};
use tokio::time::timeout;

use crate::error::{ArmError, Peer, Result};

const CONNECT_TIMEOUT: Duration = Duration::from_secs(2);
const GREETING_TIMEOUT: Duration = Duration::from_secs(10);
const REPLY_TIMEOUT: Duration = Duration::from_secs(2);

/// The only commands this client can send.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Query {
    /// `PolyscopeVersion`.
    PolyscopeVersion,
    /// `is in remote control`.
    IsInRemoteControl,
    /// `robotmode`.
    RobotMode,
    /// `safetystatus`.
    SafetyStatus,
    /// `programState`.
    ProgramState,
    /// `stop`.
    Stop,
}

impl Query {
    pub fn line(self) -> &'static str {
        match self {
            Query::PolyscopeVersion => "PolyscopeVersion",
            Query::IsInRemoteControl => "is in remote control",
            Query::RobotMode => "robotmode",
            Query::SafetyStatus => "safetystatus",
            Query::ProgramState => "programState",
            Query::Stop => "stop",
        }
    }
}

/// A connected Dashboard client.
pub struct Dashboard {
    reader: BufReader<OwnedReadHalf>,
    writer: OwnedWriteHalf,
}

impl Dashboard {
    /// Connects and reads the greeting.
    pub async fn connect(host: &str, port: u16) -> Result<Dashboard> {
        let stream = timeout(CONNECT_TIMEOUT, TcpStream::connect((host, port)))
            .await
            .map_err(|_| {
                ArmError::timeout(
                    Peer::Dashboard,
                    format!("connecting to {host}:{port} timed out after 2 s"),
                )
            })?
            .map_err(|e| ArmError::io(format!("Dashboard: connecting to {host}:{port}"), e))?;
        let (r, w) = stream.into_split();
        let mut d = Dashboard {
            reader: BufReader::new(r),
            writer: w,
        };
        let greeting = d.read_line(GREETING_TIMEOUT).await?;
        if !greeting.starts_with("Connected: Universal Robots Dashboard Server") {
            return Err(ArmError::protocol(
                Peer::Dashboard,
                format!("unexpected greeting {greeting:?}"),
            ));
        }
        Ok(d)
    }

    async fn read_line(&mut self, wait: Duration) -> Result<String> {
        let mut line = String::new();
        let n = timeout(wait, self.reader.read_line(&mut line))
            .await
            .map_err(|_| ArmError::timeout(Peer::Dashboard, "no reply within the timeout"))?
            .map_err(|e| ArmError::io("Dashboard: reading a reply", e))?;
        if n == 0 {
            return Err(ArmError::protocol(
                Peer::Dashboard,
                "the controller closed the connection",
            ));
        }
        Ok(line.trim_end().to_string())
    }

    /// Sends one command and returns the reply line.
    pub async fn ask(&mut self, q: Query) -> Result<String> {
        self.writer
            .write_all(format!("{}\n", q.line()).as_bytes())
            .await
            .map_err(|e| ArmError::io(format!("Dashboard: sending `{}`", q.line()), e))?;
        self.read_line(REPLY_TIMEOUT).await
    }

    /// `is in remote control` → true/false.
    pub async fn is_in_remote_control(&mut self) -> Result<bool> {
        read_remote_control(&self.ask(Query::IsInRemoteControl).await?)
    }

    /// `robotmode` → the mode word (`RUNNING`, …).
    pub async fn robot_mode(&mut self) -> Result<String> {
        read_word(Query::RobotMode, "Robotmode: ", &self.ask(Query::RobotMode).await?)
    }

    /// `safetystatus` → the status word (`NORMAL`, …).
    pub async fn safety_status(&mut self) -> Result<String> {
        read_word(
            Query::SafetyStatus,
            "Safetystatus: ",
            &self.ask(Query::SafetyStatus).await?,
        )
    }

    /// `programState` → (state word, program name).
    pub async fn program_state(&mut self) -> Result<(String, String)> {
        read_program_state(&self.ask(Query::ProgramState).await?)
    }

    /// `stop`: stops the running program (not an emergency stop).
    pub async fn stop(&mut self) -> Result<()> {
        read_stop(&self.ask(Query::Stop).await?)
    }
}

/// The reply to `is in remote control`.
pub fn read_remote_control(reply: &str) -> Result<bool> {
    match reply {
        "true" => Ok(true),
        "false" => Ok(false),
        other => Err(ArmError::protocol(
            Peer::Dashboard,
            format!("`is in remote control` answered {other:?} (PolyScope < 5.6?)"),
        )),
    }
}

/// The word of a reply to `q`, which is `prefix` and a word.
pub fn read_word(q: Query, prefix: &str, reply: &str) -> Result<String> {
    reply
        .strip_prefix(prefix)
        .map(str::to_string)
        .ok_or_else(|| ArmError::protocol(Peer::Dashboard, format!("`{}` answered {reply:?}", q.line())))
}

/// The reply to `programState`: (state word, program name).
pub fn read_program_state(reply: &str) -> Result<(String, String)> {
    let (state, name) = reply.split_once(' ').unwrap_or((reply, ""));
    if !["STOPPED", "PLAYING", "PAUSED"].contains(&state) {
        return Err(ArmError::protocol(
            Peer::Dashboard,
            format!("`programState` answered {reply:?}"),
        ));
    }
    Ok((state.to_string(), name.to_string()))
}

/// The reply to `stop`.
pub fn read_stop(reply: &str) -> Result<()> {
    if reply != "Stopped" {
        return Err(ArmError::protocol(
            Peer::Dashboard,
            format!("`stop` answered {reply:?}"),
        ));
    }
    Ok(())
}

/// Sends one program to the secondary interface and closes the connection.
pub async fn send_script(host: &str, port: u16, script: &str) -> Result<()> {
    let mut stream = timeout(CONNECT_TIMEOUT, TcpStream::connect((host, port)))
        .await
        .map_err(|_| ArmError::timeout(Peer::Script, format!("connecting to {host}:{port} timed out after 2 s")))?
        .map_err(|e| ArmError::io(format!("script: connecting to {host}:{port}"), e))?;
    timeout(REPLY_TIMEOUT, async {
        stream.write_all(script.as_bytes()).await?;
        stream.flush().await?;
        stream.shutdown().await
    })
    .await
    .map_err(|_| ArmError::timeout(Peer::Script, "sending timed out after 2 s"))?
    .map_err(|e| ArmError::io("script: sending", e))?;
    Ok(())
}
