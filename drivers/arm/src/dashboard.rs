//! The Dashboard server client (port 29999): one `\n`-terminated line per command, one reply line.
//! Only reads and `stop`: it never powers on, releases brakes or unlocks a protective stop.
//! Also the script sender for the secondary interface (30002).

use std::time::Duration;

use anyhow::{Context as _, bail};
use tokio::io::{AsyncBufReadExt as _, AsyncWriteExt as _, BufReader};
use tokio::net::TcpStream;
use tokio::net::tcp::{OwnedReadHalf, OwnedWriteHalf};
use tokio::time::timeout;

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
    fn line(self) -> &'static str {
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
    pub async fn connect(host: &str, port: u16) -> anyhow::Result<Dashboard> {
        let stream = timeout(CONNECT_TIMEOUT, TcpStream::connect((host, port)))
            .await
            .with_context(|| format!("Dashboard: connecting to {host}:{port} timed out after 2 s"))?
            .with_context(|| format!("Dashboard: connecting to {host}:{port}"))?;
        let (r, w) = stream.into_split();
        let mut d = Dashboard {
            reader: BufReader::new(r),
            writer: w,
        };
        let greeting = d.read_line(GREETING_TIMEOUT).await?;
        if !greeting.starts_with("Connected: Universal Robots Dashboard Server") {
            bail!("Dashboard: unexpected greeting {greeting:?}");
        }
        Ok(d)
    }

    async fn read_line(&mut self, wait: Duration) -> anyhow::Result<String> {
        let mut line = String::new();
        let n = timeout(wait, self.reader.read_line(&mut line))
            .await
            .context("Dashboard: no reply within the timeout")??;
        if n == 0 {
            bail!("Dashboard: the controller closed the connection");
        }
        Ok(line.trim_end().to_string())
    }

    /// Sends one command and returns the reply line.
    pub async fn ask(&mut self, q: Query) -> anyhow::Result<String> {
        self.writer.write_all(format!("{}\n", q.line()).as_bytes()).await?;
        self.read_line(REPLY_TIMEOUT).await
    }

    /// `is in remote control` → true/false.
    pub async fn is_in_remote_control(&mut self) -> anyhow::Result<bool> {
        match self.ask(Query::IsInRemoteControl).await?.as_str() {
            "true" => Ok(true),
            "false" => Ok(false),
            other => bail!("Dashboard: `is in remote control` answered {other:?} (PolyScope < 5.6?)"),
        }
    }

    /// `robotmode` → the mode word (`RUNNING`, …).
    pub async fn robot_mode(&mut self) -> anyhow::Result<String> {
        let reply = self.ask(Query::RobotMode).await?;
        reply
            .strip_prefix("Robotmode: ")
            .map(str::to_string)
            .with_context(|| format!("Dashboard: `robotmode` answered {reply:?}"))
    }

    /// `safetystatus` → the status word (`NORMAL`, …).
    pub async fn safety_status(&mut self) -> anyhow::Result<String> {
        let reply = self.ask(Query::SafetyStatus).await?;
        reply
            .strip_prefix("Safetystatus: ")
            .map(str::to_string)
            .with_context(|| format!("Dashboard: `safetystatus` answered {reply:?}"))
    }

    /// `programState` → (state word, program name).
    pub async fn program_state(&mut self) -> anyhow::Result<(String, String)> {
        let reply = self.ask(Query::ProgramState).await?;
        let (state, name) = reply.split_once(' ').unwrap_or((reply.as_str(), ""));
        if !["STOPPED", "PLAYING", "PAUSED"].contains(&state) {
            bail!("Dashboard: `programState` answered {reply:?}");
        }
        Ok((state.to_string(), name.to_string()))
    }

    /// `stop`: stops the running program (not an emergency stop).
    pub async fn stop(&mut self) -> anyhow::Result<()> {
        let reply = self.ask(Query::Stop).await?;
        if reply != "Stopped" {
            bail!("Dashboard: `stop` answered {reply:?}");
        }
        Ok(())
    }
}

/// Sends one program to the secondary interface and closes the connection.
pub async fn send_script(host: &str, port: u16, script: &str) -> anyhow::Result<()> {
    let mut stream = timeout(CONNECT_TIMEOUT, TcpStream::connect((host, port)))
        .await
        .with_context(|| format!("script: connecting to {host}:{port} timed out after 2 s"))?
        .with_context(|| format!("script: connecting to {host}:{port}"))?;
    timeout(REPLY_TIMEOUT, async {
        stream.write_all(script.as_bytes()).await?;
        stream.flush().await?;
        stream.shutdown().await
    })
    .await
    .context("script: sending timed out after 2 s")??;
    Ok(())
}
