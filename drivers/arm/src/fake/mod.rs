//! A fake UR controller on loopback: the Dashboard subset (`serve_dashboard`) with a robot state machine, RTDE with
//! UR's field names and types, and the secondary port running [`interp`]'s URScript subset. The
//! tool moves along each `movel` on a trapezoid (time-scaled), the suction cup carries objects of a
//! scene, and every program and commanded pose is recorded and checked against the safety box in
//! the robot frame. Fault switches in [`Knobs`] and [`FakeUr`]'s methods. [`ros`] is the fake
//! rosbridge with a scripted MoveIt, for the ROS 2 backend.

mod held;
pub mod interp;
pub mod rig;
pub mod ros;
mod ros_moveit;
mod ros_schema;
mod ros_world;
mod ur_servers;
mod ur_state;

use std::net::SocketAddr;
use std::sync::{Arc, Mutex};

use nalgebra::{Isometry3, Vector3};
use srem_plan::Scene;
use tokio::net::TcpListener;
use tokio::time::Instant;

use super::rtde::{self};
use super::urscript::tcp_of_joints;
use crate::error::{ArmError, Result};
use ur_servers::{Service, accept_loop, set_tcp};
pub use ur_state::{FakeUrConfig, Knobs, ProgramOutcome, ReceivedProgram, StopReply};
use ur_state::{State, halt_program, lock};

/// A running fake controller. Dropping it stops its servers.
pub struct FakeUr {
    /// Dashboard, RTDE and secondary ports actually bound.
    pub ports: [u16; 3],
    state: Arc<Mutex<State>>,
    config: Arc<FakeUrConfig>,
    tasks: Vec<tokio::task::JoinHandle<()>>,
}

impl Drop for FakeUr {
    fn drop(&mut self) {
        for t in &self.tasks {
            t.abort();
        }
        if let Ok(s) = self.state.lock()
            && let Some(r) = &s.running
        {
            r.abort();
        }
    }
}

impl FakeUr {
    /// Binds the three listeners (loopback only) and serves them.
    pub async fn start(config: FakeUrConfig) -> Result<FakeUr> {
        ArmError::require_loopback("the fake controller", config.host)?;
        let tcp_base = tcp_of_joints(&config.start_joints, config.tcp_length_m);
        let state = Arc::new(Mutex::new(State {
            robot_mode: rtde::ROBOT_MODE_RUNNING,
            safety_mode: rtde::SAFETY_MODE_NORMAL,
            runtime_state: rtde::RUNTIME_STOPPED,
            program_name: "<unnamed>".into(),
            q: config.start_joints,
            tcp_base,
            digital_out: 0,
            registers: [0; 48],
            scene: config.scene.clone(),
            held: None,
            programs: Vec::new(),
            commanded_base: Vec::new(),
            violations: Vec::new(),
            dashboard_commands: Vec::new(),
            running: None,
            knobs: config.knobs.clone(),
            rtde_generation: 0,
        }));
        let mut listeners = Vec::new();
        for port in config.ports {
            let l = TcpListener::bind(SocketAddr::new(config.host, port))
                .await
                .map_err(|e| ArmError::io(format!("binding {}:{port}", config.host), e))?;
            listeners.push(l);
        }
        let port_of = |l: &TcpListener| {
            l.local_addr()
                .map(|a| a.port())
                .map_err(|e| ArmError::io("reading a bound port", e))
        };
        let ports = [
            port_of(&listeners[0])?,
            port_of(&listeners[1])?,
            port_of(&listeners[2])?,
        ];
        let config = Arc::new(config);
        let mut it = listeners.into_iter();
        let (Some(dash), Some(rtde_l), Some(script)) = (it.next(), it.next(), it.next()) else {
            return Err(ArmError::fault("three listeners expected"));
        };
        let started = Instant::now();
        let tasks = vec![
            tokio::spawn(accept_loop(
                dash,
                state.clone(),
                config.clone(),
                Service::Dashboard,
                started,
            )),
            tokio::spawn(accept_loop(
                rtde_l,
                state.clone(),
                config.clone(),
                Service::Rtde,
                started,
            )),
            tokio::spawn(accept_loop(
                script,
                state.clone(),
                config.clone(),
                Service::Script,
                started,
            )),
        ];
        Ok(FakeUr {
            ports,
            state,
            config,
            tasks,
        })
    }

    /// Changes the knobs.
    pub fn set_knobs(&self, f: impl FnOnce(&mut Knobs)) {
        f(&mut lock(&self.state).knobs);
    }

    /// Presses the emergency stop: motion halts, the program pauses.
    pub fn emergency_stop(&self) {
        let mut s = lock(&self.state);
        s.safety_mode = rtde::SAFETY_MODE_ROBOT_EMERGENCY_STOP;
        halt_program(&mut s, rtde::RUNTIME_PAUSED);
    }

    /// Sets the safety mode (`rtde::SAFETY_MODE_*`), as the robot's safety system would: a
    /// reduced-mode trigger, a safeguard stop. Nothing else changes.
    pub fn set_safety_mode(&self, safety_mode: i32) {
        lock(&self.state).safety_mode = safety_mode;
    }

    /// Every line the Dashboard received, in order (`stop`, `robotmode`, …).
    pub fn dashboard_commands(&self) -> Vec<String> {
        lock(&self.state).dashboard_commands.clone()
    }

    /// Closes every RTDE connection.
    pub fn rtde_disconnect(&self) {
        lock(&self.state).rtde_generation += 1;
    }

    /// Every program received, in order.
    pub fn programs(&self) -> Vec<ReceivedProgram> {
        lock(&self.state).programs.clone()
    }

    /// Every commanded `movel` pose, base frame.
    pub fn commanded_poses(&self) -> Vec<[f64; 6]> {
        lock(&self.state).commanded_base.clone()
    }

    /// Commanded poses outside the safety box (in the true table frame) or rates over the caps.
    pub fn violations(&self) -> Vec<String> {
        lock(&self.state).violations.clone()
    }

    /// The scene as the fake's suction left it.
    pub fn scene(&self) -> Scene {
        lock(&self.state).scene.clone()
    }

    /// The current TCP in the base frame.
    pub fn tcp_base(&self) -> Isometry3<f64> {
        lock(&self.state).tcp_base
    }

    /// Moves the tool by hand (freedrive), with nothing running: onto a point of the table (its
    /// true place, tool down as it is), or back to the start joints.
    pub fn freedrive(&self, onto_table_m: Option<[f64; 3]>) {
        let mut s = lock(&self.state);
        if s.running.is_some() {
            return;
        }
        match onto_table_m {
            Some(p) => {
                let mut tcp_table = self.config.base_from_table.inverse() * s.tcp_base;
                tcp_table.translation.vector = Vector3::from(p);
                set_tcp(&mut s, &self.config, self.config.base_from_table * tcp_table);
            }
            None => {
                // A held object comes along, as it would on a real arm.
                set_tcp(
                    &mut s,
                    &self.config,
                    tcp_of_joints(&self.config.start_joints, self.config.tcp_length_m),
                );
                s.q = self.config.start_joints;
            }
        }
    }

    /// The table frame of the fake (its truth).
    pub fn base_from_table(&self) -> Isometry3<f64> {
        self.config.base_from_table
    }
}
