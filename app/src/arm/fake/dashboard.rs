//! The fake controller's Dashboard server (port 29999): the subset the driver reads, `stop` with
//! the [`StopReply`] and [`Knobs::playing_after_stop`](super::Knobs) switches, and a log of every
//! line received.

use std::sync::{Arc, Mutex};

use tokio::io::{AsyncBufReadExt as _, AsyncWriteExt as _, BufReader};
use tokio::net::TcpStream;

use super::{State, StopReply, halt_program, lock};
use crate::arm::rtde;

/// The reply to one Dashboard line (`None`: the line is read and never answered).
fn reply_to(s: &mut State, line: &str) -> Option<String> {
    s.dashboard_commands.push(line.to_string());
    let reply = match line {
        "PolyscopeVersion" => "URSoftware 5.11.0.108249 (fake)".to_string(),
        "is in remote control" => (!s.knobs.local_mode).to_string(),
        "robotmode" => format!("Robotmode: {}", rtde::robot_mode_name(s.robot_mode)),
        "safetystatus" => format!("Safetystatus: {}", rtde::safety_mode_name(s.safety_mode)),
        "programState" => {
            if s.knobs.foreign_program {
                "PLAYING foreign.urp".to_string()
            } else {
                let word = match s.runtime_state {
                    rtde::RUNTIME_PLAYING => "PLAYING",
                    rtde::RUNTIME_PAUSED => "PAUSED",
                    _ => "STOPPED",
                };
                format!("{word} {}", s.program_name)
            }
        }
        "stop" => {
            // Whether the program stops and what the Dashboard says are separate switches, so each
            // of the driver's two confirmations (the reply, RTDE) is tested on its own.
            if !s.knobs.playing_after_stop {
                halt_program(s, rtde::RUNTIME_STOPPED);
            }
            match s.knobs.stop_reply {
                StopReply::Silent => return None,
                StopReply::Refuses => "Failed to execute: stop".to_string(),
                StopReply::Stopped => "Stopped".to_string(),
            }
        }
        "power on" if s.robot_mode == 3 => {
            s.robot_mode = 5;
            "Powering on".to_string()
        }
        "brake release" if s.robot_mode == 5 => {
            s.robot_mode = 7;
            "Brake releasing".to_string()
        }
        "quit" => "Disconnected".to_string(),
        other => format!("could not understand: '{other}'"),
    };
    Some(reply)
}

/// Serves one Dashboard connection: the greeting, then one reply line per line.
pub(super) async fn serve_dashboard(stream: TcpStream, state: Arc<Mutex<State>>) -> anyhow::Result<()> {
    let (r, mut w) = stream.into_split();
    w.write_all(b"Connected: Universal Robots Dashboard Server\n").await?;
    let mut lines = BufReader::new(r).lines();
    while let Some(line) = lines.next_line().await? {
        let reply = reply_to(&mut lock(&state), line.trim());
        let Some(reply) = reply else { continue };
        w.write_all(format!("{reply}\n").as_bytes()).await?;
        if reply == "Disconnected" {
            return Ok(());
        }
    }
    Ok(())
}
