//! What the fake UR controller is and holds: its fault switches ([`Knobs`]), its config, what it
//! received, and the state its servers and its program runner share.

use std::net::IpAddr;
use std::sync::Mutex;

use nalgebra::Isometry3;
use srem_plan::Scene;
use srem_robot::Joints;

use super::held::Held;

/// Fault switches and speed of the fake.
#[derive(Debug, Clone, PartialEq)]
pub struct Knobs {
    /// Protective stop when a program writes this value to the progress register.
    pub protective_stop_at_progress: Option<i32>,
    /// The pendant is in Local mode: `is in remote control` is false and scripts are ignored.
    pub local_mode: bool,
    /// Scripts are ignored silently although the pendant says Remote (a read-only port, C210).
    pub ignore_scripts: bool,
    /// RTDE keeps the connection but sends nothing.
    pub rtde_stall: bool,
    /// Written once into the RTDE stream, as is, in place of the next data package: a controller
    /// out of step, or a stream damaged on the way.
    pub rtde_garbage: Option<Vec<u8>>,
    /// A program the driver did not send is playing.
    pub foreign_program: bool,
    /// Motion runs this many times faster than real time (< 1: slow motion).
    pub time_scale: f64,
    /// The valve switches but no vacuum builds: nothing is picked, the sensor stays low.
    pub no_vacuum: bool,
    /// How the Dashboard answers `stop`.
    pub stop_reply: StopReply,
    /// The Dashboard answers `stop` but the program keeps PLAYING (and moving).
    pub playing_after_stop: bool,
    /// Seconds (of real time) between reading a program and playing it, as a controller that
    /// compiles it first; a `stop` meanwhile does not cancel it.
    pub start_delay_s: f64,
    /// The pendant's speed slider, (0, 1]: RTDE's `speed_scaling`, and motion runs this much slower.
    pub speed_slider: f64,
}

/// How the fake Dashboard answers `stop` (whether the program stops is
/// [`Knobs::playing_after_stop`]: set both for a controller that refuses and goes on).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StopReply {
    /// "Stopped".
    #[default]
    Stopped,
    /// "Failed to execute: stop".
    Refuses,
    /// Reads the line and never answers.
    Silent,
    /// As a real controller: "Stopped" when a program plays, "Failed to execute: stop" when none
    /// does (a program read but not started yet included).
    RefusesWhenIdle,
}

impl Default for Knobs {
    fn default() -> Self {
        Self {
            protective_stop_at_progress: None,
            local_mode: false,
            ignore_scripts: false,
            rtde_stall: false,
            rtde_garbage: None,
            foreign_program: false,
            time_scale: 1.0,
            no_vacuum: false,
            stop_reply: StopReply::Stopped,
            playing_after_stop: false,
            speed_slider: 1.0,
            start_delay_s: 0.0,
        }
    }
}

/// How the fake is set up.
#[derive(Debug, Clone)]
pub struct FakeUrConfig {
    /// A loopback address to bind.
    pub host: IpAddr,
    /// Dashboard, RTDE and secondary ports (0: the OS picks).
    pub ports: [u16; 3],
    /// Where the table really is relative to the base (the truth the calibration estimates).
    pub base_from_table: Isometry3<f64>,
    /// Joints at start.
    pub start_joints: Joints,
    /// Objects on the table (table frame).
    pub scene: Scene,
    /// Flange to cup tip, metres.
    pub tcp_length_m: f64,
    /// Valve output (standard bank bit, or tool bank when `vacuum_on_tool`).
    pub vacuum_pin: u8,
    /// Vacuum sensor input pin, same bank.
    pub sensor_pin: u8,
    /// Valve and sensor on the tool bank.
    pub vacuum_on_tool: bool,
    /// Progress and run-token registers (for the protective-stop-at-phase switch).
    pub progress_register: u8,
    /// Starting knobs.
    pub knobs: Knobs,
}

impl FakeUrConfig {
    /// A UR5e with a suction cup at the robot model's tip on 127.0.0.1 (ports the OS picks), at
    /// Ravens' home, the table where `base_from_table` puts it with `scene` on it, the vacuum on
    /// standard output 0 and its sensor on input 1, progress in register 24, no fault switched on.
    pub fn loopback(scene: Scene, base_from_table: Isometry3<f64>) -> FakeUrConfig {
        FakeUrConfig {
            host: IpAddr::from([127, 0, 0, 1]),
            ports: [0, 0, 0],
            base_from_table,
            start_joints: srem_robot::HOME_JOINTS,
            scene,
            tcp_length_m: srem_robot::TIP_OFFSET_M,
            vacuum_pin: 0,
            sensor_pin: 1,
            vacuum_on_tool: false,
            progress_register: 24,
            knobs: Knobs::default(),
        }
    }
}

/// What happened to a program sent to the secondary port.
#[derive(Debug, Clone, PartialEq)]
pub enum ProgramOutcome {
    /// Parsed and started.
    Ran,
    /// Not in the subset: never ran.
    SyntaxError(String),
    /// Dropped silently (Local mode, read-only port).
    Ignored,
}

/// One program received.
#[derive(Debug, Clone)]
pub struct ReceivedProgram {
    /// The text as received.
    pub text: String,
    /// What became of it.
    pub outcome: ProgramOutcome,
}

pub(super) struct State {
    pub(super) robot_mode: i32,
    pub(super) safety_mode: i32,
    pub(super) runtime_state: u32,
    pub(super) program_name: String,
    pub(super) q: Joints,
    pub(super) tcp_base: Isometry3<f64>,
    pub(super) digital_out: u64,
    pub(super) registers: [i32; 48],
    pub(super) scene: Scene,
    pub(super) held: Option<Held>,
    pub(super) programs: Vec<ReceivedProgram>,
    pub(super) commanded_base: Vec<[f64; 6]>,
    pub(super) violations: Vec<String>,
    pub(super) dashboard_commands: Vec<String>,
    pub(super) running: Option<tokio::task::AbortHandle>,
    pub(super) knobs: Knobs,
    pub(super) rtde_generation: u64,
}

pub(super) fn lock(state: &Mutex<State>) -> std::sync::MutexGuard<'_, State> {
    // A panic elsewhere must not silence the fake; its data stay usable.
    state.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

pub(super) fn halt_program(s: &mut State, runtime: u32) {
    if let Some(r) = s.running.take() {
        r.abort();
    }
    s.runtime_state = runtime;
}
