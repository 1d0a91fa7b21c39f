//! RTDE (port 30004), protocol version 2: the framing (`u16` big-endian size including the 3-byte
//! header, `u8` type, payload), stream reassembly, the field-type table the fake serves, and the
//! client: handshake, controller version, our output recipe, then the newest state on a watch.

use std::time::Duration;

use tokio::io::{AsyncReadExt as _, AsyncWriteExt as _};
use tokio::net::TcpStream;
use tokio::sync::watch;
use tokio::time::{Instant, timeout};

use crate::error::{ArmError, Peer, Result};

/// `V`: request protocol version.
pub const REQUEST_PROTOCOL_VERSION: u8 = b'V';
/// `v`: get the controller version.
pub const GET_URCONTROL_VERSION: u8 = b'v';
/// `M`: text message.
pub const TEXT_MESSAGE: u8 = b'M';
/// `U`: data package.
pub const DATA_PACKAGE: u8 = b'U';
/// `O`: set up outputs.
pub const CONTROL_PACKAGE_SETUP_OUTPUTS: u8 = b'O';
/// `I`: set up inputs.
pub const CONTROL_PACKAGE_SETUP_INPUTS: u8 = b'I';
/// `S`: start.
pub const CONTROL_PACKAGE_START: u8 = b'S';
/// `P`: pause.
pub const CONTROL_PACKAGE_PAUSE: u8 = b'P';

/// Largest package we accept, bytes.
const MAX_PACKAGE: usize = 4096;
const CONNECT_TIMEOUT: Duration = Duration::from_secs(2);
const REPLY_TIMEOUT: Duration = Duration::from_secs(2);

/// One package on the wire.
pub fn encode(kind: u8, payload: &[u8]) -> Vec<u8> {
    let size = (3 + payload.len()) as u16;
    let mut out = Vec::with_capacity(size as usize);
    out.extend_from_slice(&size.to_be_bytes());
    out.push(kind);
    out.extend_from_slice(payload);
    out
}

/// Reassembles packages from a byte stream fed in arbitrary pieces.
#[derive(Debug, Default)]
pub struct FrameReader {
    buffer: Vec<u8>,
}

impl FrameReader {
    /// Appends received bytes.
    pub fn push(&mut self, bytes: &[u8]) {
        self.buffer.extend_from_slice(bytes);
    }

    /// The next whole package `(type, payload)`, if one has arrived.
    pub fn next_frame(&mut self) -> Result<Option<(u8, Vec<u8>)>> {
        if self.buffer.len() < 3 {
            return Ok(None);
        }
        let size = u16::from_be_bytes([self.buffer[0], self.buffer[1]]) as usize;
        if !(3..=MAX_PACKAGE).contains(&size) {
            return Err(ArmError::protocol(
                Peer::Rtde,
                format!("package size {size} is out of range (the stream is out of step)"),
            ));
        }
        if self.buffer.len() < size {
            return Ok(None);
        }
        let kind = self.buffer[2];
        let payload = self.buffer[3..size].to_vec();
        self.buffer.drain(..size);
        Ok(Some((kind, payload)))
    }
}

/// RTDE field types (the Python client's `serialize.py` sizes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldType {
    /// 1 byte.
    Bool,
    /// 1 byte.
    Uint8,
    /// 4 bytes.
    Int32,
    /// 4 bytes.
    Uint32,
    /// 8 bytes.
    Uint64,
    /// 8 bytes.
    Double,
    /// 3 doubles.
    Vector3d,
    /// 6 doubles.
    Vector6d,
    /// 6 int32.
    Vector6Int32,
}

impl FieldType {
    /// The name on the wire.
    pub fn name(self) -> &'static str {
        match self {
            FieldType::Bool => "BOOL",
            FieldType::Uint8 => "UINT8",
            FieldType::Int32 => "INT32",
            FieldType::Uint32 => "UINT32",
            FieldType::Uint64 => "UINT64",
            FieldType::Double => "DOUBLE",
            FieldType::Vector3d => "VECTOR3D",
            FieldType::Vector6d => "VECTOR6D",
            FieldType::Vector6Int32 => "VECTOR6INT32",
        }
    }

    /// Bytes on the wire.
    pub fn size(self) -> usize {
        match self {
            FieldType::Bool | FieldType::Uint8 => 1,
            FieldType::Int32 | FieldType::Uint32 => 4,
            FieldType::Uint64 | FieldType::Double => 8,
            FieldType::Vector3d => 24,
            FieldType::Vector6d => 48,
            FieldType::Vector6Int32 => 24,
        }
    }
}

/// The controller's type of an output field (a subset of UR's table), `None` for unknown names.
pub fn output_field_type(name: &str) -> Option<FieldType> {
    use FieldType::*;
    let t = match name {
        "timestamp"
        | "speed_scaling"
        | "target_speed_fraction"
        | "actual_momentum"
        | "actual_main_voltage"
        | "actual_robot_voltage"
        | "actual_robot_current"
        | "actual_execution_time"
        | "standard_analog_input0"
        | "standard_analog_input1"
        | "standard_analog_output0"
        | "standard_analog_output1"
        | "tool_analog_input0"
        | "tool_analog_input1"
        | "tool_output_current"
        | "tool_temperature"
        | "io_current"
        | "payload" => Double,
        "target_q"
        | "target_qd"
        | "target_qdd"
        | "target_current"
        | "target_moment"
        | "actual_q"
        | "actual_qd"
        | "actual_current"
        | "joint_control_output"
        | "actual_TCP_pose"
        | "actual_TCP_speed"
        | "actual_TCP_force"
        | "target_TCP_pose"
        | "target_TCP_speed"
        | "joint_temperatures"
        | "actual_joint_voltage"
        | "ft_raw_wrench"
        | "payload_inertia" => Vector6d,
        "actual_tool_accelerometer" | "elbow_position" | "elbow_velocity" | "payload_cog" => Vector3d,
        "joint_mode" => Vector6Int32,
        "robot_mode" | "safety_mode" | "tool_mode" | "tool_output_voltage" => Int32,
        "runtime_state"
        | "robot_status_bits"
        | "safety_status_bits"
        | "analog_io_types"
        | "tool_analog_input_types"
        | "output_bit_registers0_to_31"
        | "output_bit_registers32_to_63" => Uint32,
        "actual_digital_input_bits" | "actual_digital_output_bits" => Uint64,
        "safety_status" => Int32,
        _ => {
            if let Some(n) = name.strip_prefix("output_int_register_") {
                return n.parse::<u8>().ok().filter(|n| *n <= 47).map(|_| Int32);
            }
            if let Some(n) = name.strip_prefix("output_double_register_") {
                return n.parse::<u8>().ok().filter(|n| *n <= 47).map(|_| Double);
            }
            return None;
        }
    };
    Some(t)
}

/// The newest controller state we read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Telemetry {
    /// Controller clock, seconds.
    pub timestamp_s: f64,
    /// TCP pose in the base frame.
    pub tcp_pose_base: [f64; 6],
    /// Joint angles, radians.
    pub q_rad: [f64; 6],
    /// `robot_mode` (7 RUNNING).
    pub robot_mode: i32,
    /// `safety_mode` (1 NORMAL, 2 REDUCED, 3 PROTECTIVE_STOP, 6/7 emergency stops: [`safety_mode_name`]).
    pub safety_mode: i32,
    /// `runtime_state` (0 STOPPING, 1 STOPPED, 2 PLAYING, 4 PAUSED: [`runtime_state_name`]).
    pub runtime_state: u32,
    /// `robot_status_bits` (bit 1: program running).
    pub robot_status_bits: u32,
    /// `actual_digital_output_bits` (tool outputs at bits 16–17).
    pub digital_out_bits: u64,
    /// `actual_digital_input_bits`.
    pub digital_in_bits: u64,
    /// Our progress register.
    pub progress: i32,
    /// Our run-token register.
    pub run_token: i32,
    /// `speed_scaling` (the slider times the controller's slow-down).
    pub speed_scaling: f64,
}

/// `robot_mode` RUNNING.
pub const ROBOT_MODE_RUNNING: i32 = 7;
/// `safety_mode` NORMAL.
pub const SAFETY_MODE_NORMAL: i32 = 1;
/// `safety_mode` REDUCED: the safety system's reduced limits are in force (a safeguard input or a
/// trigger plane switched them on); the arm may be armed and run in it.
pub const SAFETY_MODE_REDUCED: i32 = 2;
/// `safety_mode` PROTECTIVE_STOP.
pub const SAFETY_MODE_PROTECTIVE_STOP: i32 = 3;
/// `safety_mode` ROBOT_EMERGENCY_STOP.
pub const SAFETY_MODE_ROBOT_EMERGENCY_STOP: i32 = 7;
/// `runtime_state` STOPPING: a stop was asked, the program is still decelerating.
pub const RUNTIME_STOPPING: u32 = 0;
/// `runtime_state` STOPPED.
pub const RUNTIME_STOPPED: u32 = 1;
/// `runtime_state` PLAYING.
pub const RUNTIME_PLAYING: u32 = 2;
/// `runtime_state` PAUSED.
pub const RUNTIME_PAUSED: u32 = 4;

/// Whether a safety mode lets the arm be armed and a step run: NORMAL, or REDUCED (stricter limits
/// of the robot's own safety system; the commissioning checklist allows a first run in it).
pub fn safety_mode_allows_motion(safety_mode: i32) -> bool {
    safety_mode == SAFETY_MODE_NORMAL || safety_mode == SAFETY_MODE_REDUCED
}

/// `robot_mode` in words (UR's RTDE guide), `UNKNOWN_ROBOT_MODE(n)` for a value it does not list.
pub fn robot_mode_name(robot_mode: i32) -> String {
    let name = match robot_mode {
        -1 => "NO_CONTROLLER",
        0 => "DISCONNECTED",
        1 => "CONFIRM_SAFETY",
        2 => "BOOTING",
        3 => "POWER_OFF",
        4 => "POWER_ON",
        5 => "IDLE",
        6 => "BACKDRIVE",
        7 => "RUNNING",
        8 => "UPDATING_FIRMWARE",
        other => return format!("UNKNOWN_ROBOT_MODE({other})"),
    };
    name.to_string()
}

/// `safety_mode` in words (UR's RTDE guide), `UNKNOWN_SAFETY_MODE(n)` for a value it does not list.
pub fn safety_mode_name(safety_mode: i32) -> String {
    let name = match safety_mode {
        1 => "NORMAL",
        2 => "REDUCED",
        3 => "PROTECTIVE_STOP",
        4 => "RECOVERY",
        5 => "SAFEGUARD_STOP",
        6 => "SYSTEM_EMERGENCY_STOP",
        7 => "ROBOT_EMERGENCY_STOP",
        8 => "VIOLATION",
        9 => "FAULT",
        10 => "VALIDATE_JOINT_ID",
        11 => "UNDEFINED_SAFETY_MODE",
        12 => "AUTOMATIC_MODE_SAFEGUARD_STOP",
        13 => "SYSTEM_THREE_POSITION_ENABLING_STOP",
        other => return format!("UNKNOWN_SAFETY_MODE({other})"),
    };
    name.to_string()
}

/// `runtime_state` in words (UR's RTDE guide), `UNKNOWN_RUNTIME_STATE(n)` for a value it does not
/// list.
pub fn runtime_state_name(runtime_state: u32) -> String {
    let name = match runtime_state {
        0 => "STOPPING",
        1 => "STOPPED",
        2 => "PLAYING",
        3 => "PAUSING",
        4 => "PAUSED",
        5 => "RESUMING",
        other => return format!("UNKNOWN_RUNTIME_STATE({other})"),
    };
    name.to_string()
}

/// Our recipe: names with the types we require, registers from the config.
pub fn recipe(progress_register: u8, token_register: u8) -> Vec<(String, FieldType)> {
    use FieldType::*;
    vec![
        ("timestamp".into(), Double),
        ("actual_TCP_pose".into(), Vector6d),
        ("actual_q".into(), Vector6d),
        ("robot_mode".into(), Int32),
        ("safety_mode".into(), Int32),
        ("runtime_state".into(), Uint32),
        ("robot_status_bits".into(), Uint32),
        ("actual_digital_output_bits".into(), Uint64),
        ("actual_digital_input_bits".into(), Uint64),
        (format!("output_int_register_{progress_register}"), Int32),
        (format!("output_int_register_{token_register}"), Int32),
        ("speed_scaling".into(), Double),
    ]
}

/// A cursor over big-endian fields.
struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Cursor<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8]> {
        let end = self.at + n;
        let Some(s) = self.bytes.get(self.at..end) else {
            return Err(ArmError::protocol(Peer::Rtde, "data package shorter than its recipe"));
        };
        self.at = end;
        Ok(s)
    }
    fn bytes<const N: usize>(&mut self) -> Result<[u8; N]> {
        let mut out = [0u8; N];
        out.copy_from_slice(self.take(N)?);
        Ok(out)
    }
    fn f64(&mut self) -> Result<f64> {
        Ok(f64::from_be_bytes(self.bytes()?))
    }
    fn v6(&mut self) -> Result<[f64; 6]> {
        let mut out = [0.0; 6];
        for v in &mut out {
            *v = self.f64()?;
        }
        Ok(out)
    }
    fn i32(&mut self) -> Result<i32> {
        Ok(i32::from_be_bytes(self.bytes()?))
    }
    fn u32(&mut self) -> Result<u32> {
        Ok(u32::from_be_bytes(self.bytes()?))
    }
    fn u64(&mut self) -> Result<u64> {
        Ok(u64::from_be_bytes(self.bytes()?))
    }
}

/// Decodes a data package of our recipe (payload after the type byte).
pub fn decode_telemetry(payload: &[u8], recipe_id: u8) -> Result<Telemetry> {
    let Some((&id, rest)) = payload.split_first() else {
        return Err(ArmError::protocol(Peer::Rtde, "empty data package"));
    };
    if id != recipe_id {
        return Err(ArmError::protocol(
            Peer::Rtde,
            format!("data package for recipe {id}, ours is {recipe_id}"),
        ));
    }
    let mut c = Cursor { bytes: rest, at: 0 };
    let t = Telemetry {
        timestamp_s: c.f64()?,
        tcp_pose_base: c.v6()?,
        q_rad: c.v6()?,
        robot_mode: c.i32()?,
        safety_mode: c.i32()?,
        runtime_state: c.u32()?,
        robot_status_bits: c.u32()?,
        digital_out_bits: c.u64()?,
        digital_in_bits: c.u64()?,
        progress: c.i32()?,
        run_token: c.i32()?,
        speed_scaling: c.f64()?,
    };
    if c.at != rest.len() {
        return Err(ArmError::protocol(Peer::Rtde, "data package longer than its recipe"));
    }
    // A NaN or infinite reading is a controller out of step, never a place the arm is at.
    let reals = [t.timestamp_s, t.speed_scaling]
        .into_iter()
        .chain(t.tcp_pose_base)
        .chain(t.q_rad);
    if let Some(bad) = reals.into_iter().find(|v| !v.is_finite()) {
        return Err(ArmError::protocol(
            Peer::Rtde,
            format!("data package with a reading of {bad}: not a finite number"),
        ));
    }
    Ok(t)
}

/// What the client's watch holds: the newest telemetry with its arrival time, or why there is none.
#[derive(Debug, Clone, PartialEq)]
pub enum RtdeState {
    /// Not yet streaming.
    Connecting,
    /// The newest package and when it arrived.
    Live {
        /// The state.
        telemetry: Telemetry,
        /// When it arrived (tokio's clock).
        received: Instant,
    },
    /// The stream ended.
    Lost(String),
}

/// The controller's version from the handshake.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ControllerVersion {
    /// 3 CB3, 5 e-Series.
    pub major: u32,
    /// Minor.
    pub minor: u32,
    /// Bugfix.
    pub bugfix: u32,
    /// Build.
    pub build: u32,
}

/// A connected RTDE client streaming our recipe.
pub struct RtdeClient {
    /// The newest state.
    pub state: watch::Receiver<RtdeState>,
    /// The controller's version.
    pub version: ControllerVersion,
    task: tokio::task::JoinHandle<()>,
}

impl Drop for RtdeClient {
    fn drop(&mut self) {
        self.task.abort();
    }
}

async fn read_reply(stream: &mut TcpStream, reader: &mut FrameReader, want: u8) -> Result<Vec<u8>> {
    let deadline = Instant::now() + REPLY_TIMEOUT;
    let mut buf = [0u8; 1024];
    loop {
        while let Some((kind, payload)) = reader.next_frame()? {
            if kind == want {
                return Ok(payload);
            }
            // Text messages and stray packages during the handshake are skipped.
        }
        let n = tokio::time::timeout_at(deadline, stream.read(&mut buf))
            .await
            .map_err(|_| ArmError::timeout(Peer::Rtde, format!("no reply of type {:?} within 2 s", want as char)))?
            .map_err(|e| ArmError::io("RTDE: reading the handshake", e))?;
        if n == 0 {
            return Err(ArmError::protocol(
                Peer::Rtde,
                "the controller closed the connection during the handshake",
            ));
        }
        reader.push(&buf[..n]);
    }
}

impl RtdeClient {
    /// Connects, negotiates protocol 2, reads the version, sets up our recipe and starts streaming.
    pub async fn connect(host: &str, port: u16, frequency_hz: f64, registers: (u8, u8)) -> Result<RtdeClient> {
        let mut stream = timeout(CONNECT_TIMEOUT, TcpStream::connect((host, port)))
            .await
            .map_err(|_| ArmError::timeout(Peer::Rtde, format!("connecting to {host}:{port} timed out after 2 s")))?
            .map_err(|e| ArmError::io(format!("RTDE: connecting to {host}:{port}"), e))?;
        stream
            .set_nodelay(true)
            .map_err(|e| ArmError::io("RTDE: setting TCP_NODELAY", e))?;
        let sent = |e: std::io::Error| ArmError::io("RTDE: sending the handshake", e);
        let mut reader = FrameReader::default();
        stream
            .write_all(&encode(REQUEST_PROTOCOL_VERSION, &2u16.to_be_bytes()))
            .await
            .map_err(sent)?;
        let accepted = read_reply(&mut stream, &mut reader, REQUEST_PROTOCOL_VERSION).await?;
        if accepted.first() != Some(&1) {
            return Err(ArmError::protocol(
                Peer::Rtde,
                "the controller refused protocol version 2 (needs CB3 ≥ 3.2.19171 or any e-Series)",
            ));
        }
        stream
            .write_all(&encode(GET_URCONTROL_VERSION, &[]))
            .await
            .map_err(sent)?;
        let v = read_reply(&mut stream, &mut reader, GET_URCONTROL_VERSION).await?;
        if v.len() != 16 {
            return Err(ArmError::protocol(
                Peer::Rtde,
                format!("controller version reply has {} bytes, not 16", v.len()),
            ));
        }
        let word = |i: usize| u32::from_be_bytes([v[4 * i], v[4 * i + 1], v[4 * i + 2], v[4 * i + 3]]);
        let version = ControllerVersion {
            major: word(0),
            minor: word(1),
            bugfix: word(2),
            build: word(3),
        };
        if version.major < 5 && frequency_hz > 125.0 {
            return Err(ArmError::protocol(
                Peer::Rtde,
                format!(
                    "a CB3 controller ({}.{}) streams at most 125 Hz, the config asks {frequency_hz}",
                    version.major, version.minor
                ),
            ));
        }
        let fields = recipe(registers.0, registers.1);
        let names: Vec<&str> = fields.iter().map(|(n, _)| n.as_str()).collect();
        let mut payload = frequency_hz.to_be_bytes().to_vec();
        payload.extend_from_slice(names.join(",").as_bytes());
        stream
            .write_all(&encode(CONTROL_PACKAGE_SETUP_OUTPUTS, &payload))
            .await
            .map_err(sent)?;
        let reply = read_reply(&mut stream, &mut reader, CONTROL_PACKAGE_SETUP_OUTPUTS).await?;
        let Some((&recipe_id, types)) = reply.split_first() else {
            return Err(ArmError::protocol(Peer::Rtde, "empty output setup reply"));
        };
        let types = String::from_utf8_lossy(types);
        let got: Vec<&str> = types.split(',').collect();
        if got.len() != fields.len() {
            return Err(ArmError::protocol(
                Peer::Rtde,
                format!("{} types for {} fields ({types})", got.len(), fields.len()),
            ));
        }
        for ((name, want), got) in fields.iter().zip(&got) {
            if *got != want.name() {
                return Err(ArmError::protocol(
                    Peer::Rtde,
                    format!(
                        "field {name} is {got}, expected {} (old controller, or register taken?)",
                        want.name()
                    ),
                ));
            }
        }
        stream
            .write_all(&encode(CONTROL_PACKAGE_START, &[]))
            .await
            .map_err(sent)?;
        let started = read_reply(&mut stream, &mut reader, CONTROL_PACKAGE_START).await?;
        if started.first() != Some(&1) {
            return Err(ArmError::protocol(
                Peer::Rtde,
                "the controller refused to start streaming",
            ));
        }
        let (tx, rx) = watch::channel(RtdeState::Connecting);
        let task = tokio::spawn(stream_loop(stream, reader, recipe_id, tx));
        Ok(RtdeClient {
            state: rx,
            version,
            task,
        })
    }
}

async fn stream_loop(mut stream: TcpStream, mut reader: FrameReader, recipe_id: u8, tx: watch::Sender<RtdeState>) {
    let mut buf = [0u8; 4096];
    let why = loop {
        let n = match stream.read(&mut buf).await {
            Ok(0) => break "the controller closed the RTDE connection".to_string(),
            Ok(n) => n,
            Err(e) => break format!("RTDE read failed: {e}"),
        };
        reader.push(&buf[..n]);
        // Keep only the newest package of what arrived together.
        let mut newest = None;
        loop {
            match reader.next_frame() {
                Ok(Some((DATA_PACKAGE, payload))) => newest = Some(payload),
                Ok(Some(_)) => {}
                Ok(None) => break,
                Err(e) => {
                    tx.send_replace(RtdeState::Lost(e.to_string()));
                    return;
                }
            }
        }
        if let Some(payload) = newest {
            match decode_telemetry(&payload, recipe_id) {
                Ok(telemetry) => {
                    tx.send_replace(RtdeState::Live {
                        telemetry,
                        received: Instant::now(),
                    });
                }
                Err(e) => break e.to_string(),
            }
        }
    };
    tx.send_replace(RtdeState::Lost(why));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Encodes a telemetry record as a data package payload of the driver's recipe.
    fn encode_telemetry(t: &Telemetry, recipe_id: u8) -> Vec<u8> {
        let mut p = vec![recipe_id];
        p.extend_from_slice(&t.timestamp_s.to_be_bytes());
        for v in t.tcp_pose_base.iter().chain(&t.q_rad) {
            p.extend_from_slice(&v.to_be_bytes());
        }
        p.extend_from_slice(&t.robot_mode.to_be_bytes());
        p.extend_from_slice(&t.safety_mode.to_be_bytes());
        p.extend_from_slice(&t.runtime_state.to_be_bytes());
        p.extend_from_slice(&t.robot_status_bits.to_be_bytes());
        p.extend_from_slice(&t.digital_out_bits.to_be_bytes());
        p.extend_from_slice(&t.digital_in_bits.to_be_bytes());
        p.extend_from_slice(&t.progress.to_be_bytes());
        p.extend_from_slice(&t.run_token.to_be_bytes());
        p.extend_from_slice(&t.speed_scaling.to_be_bytes());
        p
    }

    fn hex(bytes: &[u8]) -> String {
        bytes.iter().map(|b| format!("{b:02x}")).collect::<Vec<_>>().join(" ")
    }

    #[test]
    fn frames_match_the_official_clients_bytes() {
        assert_eq!(
            hex(&encode(REQUEST_PROTOCOL_VERSION, &2u16.to_be_bytes())),
            "00 05 56 00 02"
        );
        assert_eq!(hex(&encode(REQUEST_PROTOCOL_VERSION, &[1])), "00 04 56 01");
        assert_eq!(hex(&encode(GET_URCONTROL_VERSION, &[])), "00 03 76");
        let mut v = Vec::new();
        for w in [5u32, 11, 0, 0] {
            v.extend_from_slice(&w.to_be_bytes());
        }
        assert_eq!(
            hex(&encode(GET_URCONTROL_VERSION, &v)),
            "00 13 76 00 00 00 05 00 00 00 0b 00 00 00 00 00 00 00 00"
        );
        assert_eq!(hex(&encode(CONTROL_PACKAGE_START, &[])), "00 03 53");
        assert_eq!(hex(&encode(CONTROL_PACKAGE_PAUSE, &[])), "00 03 50");
        let mut m = vec![5];
        m.extend_from_slice(b"hello");
        m.push(6);
        m.extend_from_slice(b"client");
        m.push(3);
        assert_eq!(
            hex(&encode(TEXT_MESSAGE, &m)),
            "00 11 4d 05 68 65 6c 6c 6f 06 63 6c 69 65 6e 74 03"
        );
        let mut o = 10.0f64.to_be_bytes().to_vec();
        o.extend_from_slice(b"times");
        assert!(
            hex(&encode(CONTROL_PACKAGE_SETUP_OUTPUTS, &o))
                .starts_with("00 10 4f 40 24 00 00 00 00 00 00 74 69 6d 65 73")
        );
        assert_eq!(
            [CONTROL_PACKAGE_SETUP_INPUTS, CONTROL_PACKAGE_PAUSE, DATA_PACKAGE],
            [73, 80, 85],
            "the official values, not urd's"
        );
    }

    fn sample() -> Telemetry {
        Telemetry {
            timestamp_s: 12.5,
            tcp_pose_base: [0.5, 0.1, 0.3, std::f64::consts::PI, 0.0, 0.0],
            q_rad: [-3.1, -1.5, 1.5, -1.5, -1.5, 0.0],
            robot_mode: 7,
            safety_mode: 1,
            runtime_state: 2,
            robot_status_bits: 3,
            digital_out_bits: 1 << 16,
            digital_in_bits: 2,
            progress: 4,
            run_token: 123456,
            speed_scaling: 0.5,
        }
    }

    #[test]
    fn a_data_package_fed_one_byte_at_a_time_reassembles_and_decodes() {
        let wire = encode(DATA_PACKAGE, &encode_telemetry(&sample(), 1));
        let mut wire2 = wire.clone();
        wire2.extend_from_slice(&wire);
        let mut reader = FrameReader::default();
        let mut frames = Vec::new();
        for b in &wire2 {
            reader.push(std::slice::from_ref(b));
            while let Some(f) = reader.next_frame().expect("in step") {
                frames.push(f);
            }
        }
        assert_eq!(frames.len(), 2);
        assert_eq!(frames[0].0, DATA_PACKAGE);
        assert_eq!(decode_telemetry(&frames[1].1, 1).expect("decodes"), sample());
        // 1 + 8 + 48 + 48 + 4·4 + 8·2 + 4·2 + 8 payload bytes.
        assert_eq!(frames[0].1.len(), 1 + 8 + 48 + 48 + 16 + 16 + 8 + 8);
        assert!(decode_telemetry(&frames[1].1, 2).is_err(), "another recipe's package");
    }

    #[test]
    fn a_data_package_with_a_reading_that_is_not_finite_is_refused() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let joints = Telemetry {
                q_rad: [0.0, bad, 0.0, 0.0, 0.0, 0.0],
                ..sample()
            };
            let pose = Telemetry {
                tcp_pose_base: [bad, 0.1, 0.3, 0.0, 0.0, 0.0],
                ..sample()
            };
            for t in [joints, pose] {
                let err = decode_telemetry(&encode_telemetry(&t, 1), 1).expect_err("a non-finite reading");
                assert!(err.to_string().contains("not a finite number"), "{err}");
            }
        }
    }

    #[test]
    fn mode_names_follow_urs_rtde_guide_and_the_constants() {
        assert_eq!(robot_mode_name(-1), "NO_CONTROLLER");
        assert_eq!(robot_mode_name(ROBOT_MODE_RUNNING), "RUNNING");
        assert_eq!(robot_mode_name(8), "UPDATING_FIRMWARE");
        assert_eq!(robot_mode_name(9), "UNKNOWN_ROBOT_MODE(9)");
        assert_eq!(safety_mode_name(SAFETY_MODE_NORMAL), "NORMAL");
        assert_eq!(safety_mode_name(SAFETY_MODE_REDUCED), "REDUCED");
        assert_eq!(safety_mode_name(SAFETY_MODE_PROTECTIVE_STOP), "PROTECTIVE_STOP");
        assert_eq!(
            safety_mode_name(SAFETY_MODE_ROBOT_EMERGENCY_STOP),
            "ROBOT_EMERGENCY_STOP"
        );
        assert_eq!(safety_mode_name(13), "SYSTEM_THREE_POSITION_ENABLING_STOP");
        assert_eq!(safety_mode_name(0), "UNKNOWN_SAFETY_MODE(0)");
        assert_eq!(runtime_state_name(RUNTIME_STOPPING), "STOPPING");
        assert_eq!(runtime_state_name(RUNTIME_STOPPED), "STOPPED");
        assert_eq!(runtime_state_name(RUNTIME_PLAYING), "PLAYING");
        assert_eq!(runtime_state_name(RUNTIME_PAUSED), "PAUSED");
        assert_eq!(runtime_state_name(5), "RESUMING");
        assert!(safety_mode_allows_motion(SAFETY_MODE_REDUCED));
        assert!(!safety_mode_allows_motion(SAFETY_MODE_PROTECTIVE_STOP));
    }

    #[test]
    fn field_types_follow_urs_table_and_unknown_names_have_none() {
        assert_eq!(output_field_type("actual_TCP_pose"), Some(FieldType::Vector6d));
        assert_eq!(output_field_type("runtime_state"), Some(FieldType::Uint32));
        assert_eq!(output_field_type("output_int_register_25"), Some(FieldType::Int32));
        assert_eq!(output_field_type("output_int_register_48"), None);
        assert_eq!(output_field_type("actual_tcp_pose"), None);
    }
}
