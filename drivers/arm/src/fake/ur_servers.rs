//! The fake UR controller's servers: the Dashboard subset with its robot state machine, RTDE with
//! UR's field names and types, and the secondary port, whose programs run in [`super::interp`]'s
//! URScript subset with the tool moving along each `movel` on a trapezoid (time-scaled) and the
//! suction cup carrying the scene's objects; every commanded pose is checked against the safety
//! box in the robot frame.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};
use srem_robot::{SAFETY_BOX, TIP_OFFSET_M, inverse_kinematics};
use tokio::io::{AsyncBufReadExt as _, AsyncReadExt as _, AsyncWriteExt as _, BufReader};
use tokio::net::{TcpListener, TcpStream};
use tokio::time::Instant;

use super::held::Held;
use super::interp::{ScriptProgram, Statement, parse_program};
use super::ur_state::{FakeUrConfig, ProgramOutcome, ReceivedProgram, State, StopReply, halt_program, lock};
use crate::config::{HARD_MAX_TOOL_ACCEL_M_S2, HARD_MAX_TOOL_SPEED_M_S};
use crate::error::{ArmError, Peer, Result};
use crate::frames::{pose_from_ur, ur_pose};
use crate::rtde::{self, FieldType, FrameReader};

#[derive(Clone, Copy)]
pub(super) enum Service {
    Dashboard,
    Rtde,
    Script,
}

pub(super) async fn accept_loop(
    listener: TcpListener,
    state: Arc<Mutex<State>>,
    config: Arc<FakeUrConfig>,
    service: Service,
    started: Instant,
) {
    while let Ok((stream, _)) = listener.accept().await {
        let (state, config) = (state.clone(), config.clone());
        tokio::spawn(async move {
            // A client going away mid-conversation is normal for a server.
            let _ = match service {
                Service::Dashboard => serve_dashboard(stream, state).await,
                Service::Rtde => serve_rtde(stream, state, started).await,
                Service::Script => serve_script(stream, state, config).await,
            };
        });
    }
}

/// One output field of a data package, big-endian, for any name UR's table has (what the fake does
/// not model reads zero).
fn field_bytes(name: &str, kind: FieldType, s: &State, started: Instant) -> Vec<u8> {
    let playing = s.knobs.foreign_program || s.runtime_state == rtde::RUNTIME_PLAYING;
    let doubles = |v: &[f64]| v.iter().flat_map(|x| x.to_be_bytes()).collect::<Vec<u8>>();
    let register = |prefix: &str| {
        name.strip_prefix(prefix)
            .and_then(|n| n.parse::<usize>().ok())
            .and_then(|n| s.registers.get(n).copied())
    };
    match name {
        "timestamp" => doubles(&[started.elapsed().as_secs_f64()]),
        "actual_TCP_pose" | "target_TCP_pose" => doubles(&ur_pose(&s.tcp_base)),
        "actual_q" | "target_q" => doubles(&s.q),
        "robot_mode" => s.robot_mode.to_be_bytes().to_vec(),
        "safety_mode" | "safety_status" => s.safety_mode.to_be_bytes().to_vec(),
        "runtime_state" => (if s.knobs.foreign_program {
            rtde::RUNTIME_PLAYING
        } else {
            s.runtime_state
        })
        .to_be_bytes()
        .to_vec(),
        "robot_status_bits" => (1u32 | if playing { 2 } else { 0 }).to_be_bytes().to_vec(),
        "safety_status_bits" => u32::from(s.safety_mode == rtde::SAFETY_MODE_NORMAL)
            .to_be_bytes()
            .to_vec(),
        "actual_digital_output_bits" => s.digital_out.to_be_bytes().to_vec(),
        "actual_digital_input_bits" => ((s.held.is_some() as u64) << 1).to_be_bytes().to_vec(),
        "speed_scaling" | "target_speed_fraction" => doubles(&[s.knobs.speed_slider]),
        _ => match register("output_int_register_") {
            Some(v) => v.to_be_bytes().to_vec(),
            None => vec![0; kind.size()],
        },
    }
}

/// A data package of `fields` (recipe 1).
fn data_package(fields: &[(String, FieldType)], s: &State, started: Instant) -> Vec<u8> {
    let mut p = vec![1u8];
    for (name, kind) in fields {
        p.extend(field_bytes(name, *kind, s, started));
    }
    p
}

async fn serve_rtde(mut stream: TcpStream, state: Arc<Mutex<State>>, started: Instant) -> Result<()> {
    let io = |e: std::io::Error| ArmError::io("the fake controller's RTDE server", e);
    stream.set_nodelay(true).map_err(io)?;
    let generation = lock(&state).rtde_generation;
    let mut reader = FrameReader::default();
    let mut buf = [0u8; 4096];
    let mut frequency_hz = 0.0;
    let mut recipe: Option<Vec<(String, FieldType)>> = None;
    let mut streaming = false;
    let mut next_tick = Instant::now();
    loop {
        if lock(&state).rtde_generation != generation {
            return Ok(()); // disconnect switch: drop the socket
        }
        let wait = if streaming {
            next_tick
        } else {
            Instant::now() + Duration::from_millis(20)
        };
        tokio::select! {
            read = stream.read(&mut buf) => {
                let n = read.map_err(io)?;
                if n == 0 {
                    return Ok(());
                }
                reader.push(&buf[..n]);
                while let Some((kind, payload)) = reader.next_frame()? {
                    match kind {
                        rtde::REQUEST_PROTOCOL_VERSION => {
                            let ok = payload == 2u16.to_be_bytes();
                            stream.write_all(&rtde::encode(kind, &[ok as u8])).await.map_err(io)?;
                        }
                        rtde::GET_URCONTROL_VERSION => {
                            let mut v = Vec::new();
                            for w in [5u32, 11, 0, 108249] {
                                v.extend_from_slice(&w.to_be_bytes());
                            }
                            stream.write_all(&rtde::encode(kind, &v)).await.map_err(io)?;
                        }
                        rtde::CONTROL_PACKAGE_SETUP_OUTPUTS => {
                            if payload.len() < 8 {
                                return Err(ArmError::protocol(Peer::Rtde, "short output setup"));
                            }
                            let mut hz = [0u8; 8];
                            hz.copy_from_slice(&payload[..8]);
                            frequency_hz = f64::from_be_bytes(hz);
                            let names = String::from_utf8_lossy(&payload[8..]).to_string();
                            // ur_rtde sends a trailing comma: empty names are skipped.
                            let names: Vec<&str> = names.split(',').filter(|n| !n.is_empty()).collect();
                            let types: Vec<Option<FieldType>> = names.iter().map(|n| rtde::output_field_type(n)).collect();
                            let words: Vec<&str> = types.iter().map(|t| t.map_or("NOT_FOUND", FieldType::name)).collect();
                            let mut reply = vec![1u8];
                            reply.extend_from_slice(words.join(",").as_bytes());
                            stream.write_all(&rtde::encode(kind, &reply)).await.map_err(io)?;
                            // A recipe with an unknown name cannot start (as on a controller).
                            recipe = names
                                .iter()
                                .zip(&types)
                                .map(|(n, t)| t.map(|t| (n.to_string(), t)))
                                .collect();
                        }
                        rtde::CONTROL_PACKAGE_SETUP_INPUTS => {
                            let names = String::from_utf8_lossy(&payload).to_string();
                            let words: Vec<&str> = names.split(',').filter(|n| !n.is_empty()).map(|_| "NOT_FOUND").collect();
                            let mut reply = vec![0u8];
                            reply.extend_from_slice(words.join(",").as_bytes());
                            stream.write_all(&rtde::encode(kind, &reply)).await.map_err(io)?;
                        }
                        rtde::CONTROL_PACKAGE_START => {
                            let ok = recipe.is_some() && frequency_hz > 0.0;
                            streaming = ok;
                            next_tick = Instant::now();
                            stream.write_all(&rtde::encode(kind, &[ok as u8])).await.map_err(io)?;
                        }
                        rtde::CONTROL_PACKAGE_PAUSE => {
                            streaming = false;
                            stream.write_all(&rtde::encode(kind, &[1])).await.map_err(io)?;
                        }
                        _ => {}
                    }
                }
            }
            _ = tokio::time::sleep_until(wait) => {
                if streaming && let Some(fields) = &recipe {
                    next_tick += Duration::from_secs_f64(1.0 / frequency_hz);
                    let bytes = {
                        let mut s = lock(&state);
                        match s.knobs.rtde_garbage.take() {
                            Some(garbage) => Some(garbage),
                            None => (!s.knobs.rtde_stall)
                                .then(|| rtde::encode(rtde::DATA_PACKAGE, &data_package(fields, &s, started))),
                        }
                    };
                    if let Some(bytes) = bytes {
                        stream.write_all(&bytes).await.map_err(io)?;
                    }
                }
            }
        }
    }
}

async fn serve_script(mut stream: TcpStream, state: Arc<Mutex<State>>, config: Arc<FakeUrConfig>) -> Result<()> {
    let io = |e: std::io::Error| ArmError::io("the fake controller's script server", e);
    let mut text = String::new();
    tokio::time::timeout(Duration::from_secs(2), stream.read_to_string(&mut text))
        .await
        .map_err(|_| ArmError::timeout(Peer::Script, "script read timed out"))?
        .map_err(io)?;
    let mut s = lock(&state);
    if s.knobs.local_mode || s.knobs.ignore_scripts {
        s.programs.push(ReceivedProgram {
            text,
            outcome: ProgramOutcome::Ignored,
        });
        return Ok(());
    }
    match parse_program(&text) {
        Err(e) => s.programs.push(ReceivedProgram {
            text,
            outcome: ProgramOutcome::SyntaxError(format!("{e:#}")),
        }),
        Ok(program) => {
            s.programs.push(ReceivedProgram {
                text,
                outcome: ProgramOutcome::Ran,
            });
            // A new `def` program stops the running one, as on a real controller.
            halt_program(&mut s, rtde::RUNTIME_STOPPED);
            if !rtde::safety_mode_allows_motion(s.safety_mode) || s.robot_mode != rtde::ROBOT_MODE_RUNNING {
                return Ok(());
            }
            let delay_s = s.knobs.start_delay_s;
            if delay_s > 0.0 {
                // Read, not yet playing: nothing the Dashboard does now cancels it.
                let state = state.clone();
                tokio::spawn(async move {
                    tokio::time::sleep(Duration::from_secs_f64(delay_s.min(60.0))).await;
                    let mut s = lock(&state);
                    if rtde::safety_mode_allows_motion(s.safety_mode) && s.robot_mode == rtde::ROBOT_MODE_RUNNING {
                        start_playing(&mut s, program, &state, config);
                    }
                });
                return Ok(());
            }
            start_playing(&mut s, program, &state, config);
        }
    }
    Ok(())
}

/// Plays `program` from now on.
fn start_playing(s: &mut State, program: ScriptProgram, state: &Arc<Mutex<State>>, config: Arc<FakeUrConfig>) {
    halt_program(s, rtde::RUNTIME_STOPPED);
    s.runtime_state = rtde::RUNTIME_PLAYING;
    s.program_name = program.name.clone();
    let task = tokio::spawn(run_program(program, state.clone(), config));
    s.running = Some(task.abort_handle());
}

/// Runs a program; returns when it ends, halts, or is stopped.
async fn run_program(program: ScriptProgram, state: Arc<Mutex<State>>, config: Arc<FakeUrConfig>) {
    let finished = run_block(&program.body, &state, &config).await;
    let mut s = lock(&state);
    if finished.is_some() && s.runtime_state == rtde::RUNTIME_PLAYING {
        s.runtime_state = rtde::RUNTIME_STOPPED;
        s.running = None;
    }
}

/// `Some(())` when the block ran to its end or halted normally; `None` when the program stopped.
async fn run_block(body: &[Statement], state: &Arc<Mutex<State>>, config: &FakeUrConfig) -> Option<()> {
    for st in body {
        match st {
            Statement::WriteRegister(r, v) => {
                let mut s = lock(state);
                if let Some(slot) = s.registers.get_mut(*r as usize) {
                    *slot = *v;
                }
                if *r == config.progress_register && s.knobs.protective_stop_at_progress == Some(*v) {
                    s.safety_mode = rtde::SAFETY_MODE_PROTECTIVE_STOP;
                    s.runtime_state = rtde::RUNTIME_PAUSED;
                    s.running = None;
                    return None;
                }
            }
            Statement::SetTcp(_) | Statement::SetPayload(..) => {}
            Statement::MoveL {
                pose,
                accel_m_s2,
                speed_m_s,
            } => {
                record_command(state, config, pose, *speed_m_s, *accel_m_s2);
                move_linear(state, config, &pose_from_ur(pose), *speed_m_s, *accel_m_s2).await?;
            }
            Statement::SetOutput { tool, pin, on } => {
                let mut s = lock(state);
                let bit = if *tool { 16 + *pin } else { *pin };
                if *on {
                    s.digital_out |= 1 << bit;
                } else {
                    s.digital_out &= !(1 << bit);
                }
                if *tool == config.vacuum_on_tool && *pin == config.vacuum_pin {
                    if *on {
                        grip(&mut s, config);
                    } else {
                        release(&mut s, config);
                    }
                }
            }
            Statement::Sleep(seconds) => {
                let scale = lock(state).knobs.time_scale.max(1e-3);
                tokio::time::sleep(Duration::from_secs_f64((seconds / scale).min(60.0))).await;
                if lock(state).runtime_state != rtde::RUNTIME_PLAYING {
                    return None;
                }
            }
            Statement::Halt => {
                let mut s = lock(state);
                s.runtime_state = rtde::RUNTIME_STOPPED;
                s.running = None;
                return None;
            }
            Statement::IfNotInput { tool, pin, body } => {
                let high = {
                    let s = lock(state);
                    *tool == config.vacuum_on_tool && *pin == config.sensor_pin && s.held.is_some()
                };
                if !high {
                    run_guard_body(body, state)?;
                }
            }
        }
    }
    Some(())
}

/// The body of an `if`: register writes and `halt` only (the parser allows nothing else there).
fn run_guard_body(body: &[Statement], state: &Mutex<State>) -> Option<()> {
    let mut s = lock(state);
    for st in body {
        match st {
            Statement::WriteRegister(r, v) => {
                if let Some(slot) = s.registers.get_mut(*r as usize) {
                    *slot = *v;
                }
            }
            _ => {
                s.runtime_state = rtde::RUNTIME_STOPPED;
                s.running = None;
                return None;
            }
        }
    }
    Some(())
}

fn record_command(state: &Mutex<State>, config: &FakeUrConfig, pose: &[f64; 6], v: f64, a: f64) {
    let mut s = lock(state);
    s.commanded_base.push(*pose);
    let table = config
        .base_from_table
        .inverse_transform_point(&Point3::new(pose[0], pose[1], pose[2]));
    if !SAFETY_BOX.contains(&table) {
        s.violations.push(format!(
            "movel to ({:.4}, {:.4}, {:.4}) m on the table is outside the safety box",
            table.x, table.y, table.z
        ));
    }
    if v > HARD_MAX_TOOL_SPEED_M_S || a > HARD_MAX_TOOL_ACCEL_M_S2 {
        s.violations
            .push(format!("movel at v={v}, a={a} exceeds the hard caps"));
    }
}

async fn move_linear(
    state: &Arc<Mutex<State>>,
    config: &FakeUrConfig,
    target: &Isometry3<f64>,
    v: f64,
    a: f64,
) -> Option<()> {
    let from = lock(state).tcp_base;
    let length = (target.translation.vector - from.translation.vector).norm();
    let duration = crate::urscript::trapezoid_duration_s(length, v, a);
    let peak = v.min((length * a).sqrt());
    let ta = if a > 0.0 { peak / a } else { 0.0 };
    let tick = Duration::from_millis(4);
    let mut t_s = 0.0;
    loop {
        tokio::time::sleep(tick).await;
        let mut s = lock(state);
        if s.runtime_state != rtde::RUNTIME_PLAYING || !rtde::safety_mode_allows_motion(s.safety_mode) {
            return None;
        }
        t_s += tick.as_secs_f64() * s.knobs.time_scale * s.knobs.speed_slider.clamp(0.0, 1.0);
        let t = t_s.min(duration);
        let distance = if duration <= 0.0 {
            length
        } else if t < ta {
            0.5 * a * t * t
        } else if t <= duration - ta {
            0.5 * a * ta * ta + peak * (t - ta)
        } else {
            length - 0.5 * a * (duration - t) * (duration - t)
        };
        let f = if length > 0.0 {
            (distance / length).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let p = from.translation.vector.lerp(&target.translation.vector, f);
        let r: UnitQuaternion<f64> = from.rotation.slerp(&target.rotation, f);
        set_tcp(&mut s, config, Isometry3::from_parts(Translation3::from(p), r));
        if t_s >= duration {
            set_tcp(&mut s, config, *target);
            return Some(());
        }
    }
}

pub(super) fn set_tcp(s: &mut State, config: &FakeUrConfig, tcp_base: Isometry3<f64>) {
    s.tcp_base = tcp_base;
    let model_tip = tcp_base * Translation3::new(0.0, 0.0, TIP_OFFSET_M - config.tcp_length_m);
    if let Ok(q) = inverse_kinematics(&model_tip, &s.q) {
        s.q = q;
    }
    if let Some(h) = s.held {
        h.follow(&mut s.scene, &(config.base_from_table.inverse() * tcp_base));
    }
}

fn grip(s: &mut State, config: &FakeUrConfig) {
    if s.knobs.no_vacuum || s.held.is_some() {
        return;
    }
    let tool_table = config.base_from_table.inverse() * s.tcp_base;
    let tip = tool_table.translation.vector;
    s.held = Held::take_highest(&s.scene, &tool_table, |o| {
        let top = o.position[2] + o.size[2] / 2.0;
        (tip.x - o.position[0]).abs() <= o.size[0] / 2.0
            && (tip.y - o.position[1]).abs() <= o.size[1] / 2.0
            && (tip.z - top).abs() <= 0.01
    });
}

fn release(s: &mut State, _config: &FakeUrConfig) {
    // It rests on what is under it (or the table), never where it was let go in the air.
    if let Some(h) = s.held.take() {
        h.put_down(&mut s.scene);
    }
}

// The Dashboard server (port 29999): the subset the driver reads, `stop` with the [`StopReply`]
// and `Knobs::playing_after_stop` switches, and a log of every line received.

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
            let was_playing = s.runtime_state == rtde::RUNTIME_PLAYING;
            if !s.knobs.playing_after_stop {
                halt_program(s, rtde::RUNTIME_STOPPED);
            }
            match s.knobs.stop_reply {
                StopReply::RefusesWhenIdle if was_playing => "Stopped".to_string(),
                StopReply::RefusesWhenIdle => "Failed to execute: stop".to_string(),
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
async fn serve_dashboard(stream: TcpStream, state: Arc<Mutex<State>>) -> Result<()> {
    let io = |e: std::io::Error| ArmError::io("the fake controller's Dashboard server", e);
    let (r, mut w) = stream.into_split();
    w.write_all(b"Connected: Universal Robots Dashboard Server\n")
        .await
        .map_err(io)?;
    let mut lines = BufReader::new(r).lines();
    while let Some(line) = lines.next_line().await.map_err(io)? {
        let reply = reply_to(&mut lock(&state), line.trim());
        let Some(reply) = reply else { continue };
        w.write_all(format!("{reply}\n").as_bytes()).await.map_err(io)?;
        if reply == "Disconnected" {
            return Ok(());
        }
    }
    Ok(())
}
