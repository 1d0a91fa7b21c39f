//! The Universal Robots backend of the [`Driver`]: URScript programs sent to the secondary port,
//! read back over RTDE (run token, progress register, modes, TCP), checked against the Dashboard
//! (robot mode, safety, Remote Control, no foreign program), the recorded home and the end-of-step
//! position; Stop is a Dashboard `stop` on its own connection, confirmed by its reply and by RTDE's
//! `runtime_state` ([`stop_once`], sent once more if unconfirmed); the step deadline follows the speed slider.

use std::sync::Arc;
use std::time::Duration;

use nalgebra::{Isometry3, Point3};
use srem_plan::Scene;
use srem_robot::ValidatedPlan;
use tokio::sync::watch;
use tokio::time::Instant;

use super::config::ArmConfig;
use super::dashboard::{Dashboard, Query, send_script};
use super::driver::{
    AuditLog, Backend, Check, Clock, Driver, PlanStart, Prepared, Reading, StepCommon, StepInfo, StopAction, StopFlag,
    StopFuture,
};
use super::frames::{Calibration, pose_from_ur};
use super::rtde::{self, RtdeClient, RtdeState, Telemetry};
use super::urscript::{ArmAt, PROGRESS_DONE, PROGRESS_NO_VACUUM, Program, generate_from, tcp_of_joints};
use crate::error::{ArmError, Peer, Result};
use crate::refusal::Refusal;

/// Telemetry older than this disarms.
pub const MAX_TELEMETRY_AGE: Duration = Duration::from_millis(100);
/// A sent program must show its run token within this.
pub const ACCEPT_TIMEOUT: Duration = Duration::from_secs(2);
/// After a program the tool is within this of its last waypoint, metres.
pub const END_TOLERANCE_M: f64 = 0.002;
/// At arming the tool is within this of the recorded home, metres, and every joint within
/// [`HOME_JOINT_TOLERANCE_RAD`].
pub const HOME_TOLERANCE_M: f64 = 0.005;
/// Joint tolerance of the home check, radians.
pub const HOME_JOINT_TOLERANCE_RAD: f64 = 0.05;

/// The slowest speed fraction the step deadline allows for: below a 5 % slider (or a paused
/// program, `speed_scaling` 0) wall time counts as if at 5 %, so a step still ends within
/// 20 × its full-speed allowance.
pub const DEADLINE_MIN_SPEED_FRACTION: f64 = 0.05;

/// How long a step may take at full speed: 1.5 × its predicted duration + 2 s.
pub fn step_allowance_s(predicted_s: f64) -> f64 {
    1.5 * predicted_s + 2.0
}

/// The fraction of full speed a step's deadline counts wall time at: RTDE's `speed_scaling` (the
/// slider times the controller's own slow-down), at least [`DEADLINE_MIN_SPEED_FRACTION`], at most 1
/// (a value that is not a number counts as full speed: the deadline never grows on bad data).
pub fn deadline_speed_fraction(speed_scaling: f64) -> f64 {
    if speed_scaling.is_nan() {
        return 1.0;
    }
    speed_scaling.clamp(DEADLINE_MIN_SPEED_FRACTION, 1.0)
}

/// A Dashboard answer in words, or why it was not read.
fn words(answer: &Result<String>) -> String {
    match answer {
        Ok(w) => w.clone(),
        Err(e) => format!("not read: {e:#}"),
    }
}

/// What a check shows for a value RTDE did not give.
fn not_read() -> String {
    "not read".to_string()
}

/// A UR arm under the safety rules.
pub type UrDriver = Driver<UrBackend>;

impl StepInfo for Program {
    fn common(&self) -> &StepCommon {
        &self.common
    }
    fn sent_text(&self) -> &str {
        &self.script
    }
}

/// After `stop`, the Dashboard must have answered "Stopped" and RTDE shown the program at rest
/// within this.
pub const STOP_CONFIRM_TIMEOUT: Duration = Duration::from_secs(1);
/// After a `stop` refused with no program playing, RTDE is watched this long (from the stop) before
/// the stop counts as confirmed: a program sent just before the Stop may not have started yet (the
/// controller reads and compiles it first), and a refused `stop` does not cancel it.
pub const STOP_REFUSED_WATCH: Duration = Duration::from_millis(600);
/// Connecting to the Dashboard (and its greeting) for a stop, at most this.
const STOP_CONNECT_TIMEOUT: Duration = Duration::from_secs(2);
/// What an unconfirmed stop tells the person.
pub const STOP_NOT_CONFIRMED: &str =
    "the stop was not confirmed: the arm may still be moving — press Stop (or the e-stop) on the pendant now";

/// A `runtime_state` with no program moving the arm: STOPPED, or PAUSED (STOPPING and PAUSING
/// still decelerate).
fn program_at_rest(runtime_state: u32) -> bool {
    runtime_state == rtde::RUNTIME_STOPPED || runtime_state == rtde::RUNTIME_PAUSED
}

/// One Dashboard `stop` on its own connection, confirmed: the reply is "Stopped" and a package RTDE
/// received after it was sent shows the program at rest, both within [`STOP_CONFIRM_TIMEOUT`].
/// UR may answer "Failed to execute: stop" when no program runs: that counts as confirmed only when
/// RTDE showed no program playing when it was sent and shows none for [`STOP_REFUSED_WATCH`] after
/// (a program that starts meanwhile makes it unconfirmed, so it is stopped again).
async fn stop_once(host: &str, port: u16, mut state: watch::Receiver<RtdeState>) -> Result<()> {
    let mut dashboard = tokio::time::timeout(STOP_CONNECT_TIMEOUT, Dashboard::connect(host, port))
        .await
        .map_err(|_| ArmError::timeout(Peer::Dashboard, "no greeting within 2 s"))??;
    let playing_when_sent = match &*state.borrow_and_update() {
        RtdeState::Live { telemetry, .. } => !program_at_rest(telemetry.runtime_state),
        _ => true,
    };
    let sent = Instant::now();
    let deadline = sent + STOP_CONFIRM_TIMEOUT;
    let reply = tokio::time::timeout_at(deadline, dashboard.ask(Query::Stop))
        .await
        .map_err(|_| ArmError::timeout(Peer::Dashboard, "no answer to `stop` within 1 s"))??;
    if reply != "Stopped" && playing_when_sent {
        return Err(ArmError::protocol(
            Peer::Dashboard,
            format!("`stop` answered {reply:?}, not \"Stopped\""),
        ));
    }
    loop {
        let seen = match &*state.borrow_and_update() {
            RtdeState::Live { telemetry, received } if *received >= sent => Some(telemetry.runtime_state),
            RtdeState::Lost(why) => {
                return Err(ArmError::StopNotConfirmed {
                    what: format!("RTDE lost, the stop cannot be read back: {why}"),
                });
            }
            _ => None,
        };
        if let Some(runtime) = seen
            && program_at_rest(runtime)
        {
            return match reply.as_str() {
                "Stopped" => Ok(()),
                _ => still_at_rest(&mut state, sent + STOP_REFUSED_WATCH).await,
            };
        }
        let changed = tokio::time::timeout_at(deadline, state.changed()).await;
        match changed {
            Ok(Ok(())) => {}
            Ok(Err(_)) => {
                return Err(ArmError::StopNotConfirmed {
                    what: "RTDE closed, the stop cannot be read back".into(),
                });
            }
            Err(_) => {
                return Err(ArmError::protocol(
                    Peer::Rtde,
                    format!(
                        "runtime_state is {} 1 s after `stop` (not STOPPED or PAUSED)",
                        seen.map_or_else(|| "not read".to_string(), rtde::runtime_state_name)
                    ),
                ));
            }
        }
    }
}

/// Watches RTDE until `until`: every package shows the program at rest, or the stop is not
/// confirmed (a program started after the refused `stop`, or RTDE went away).
async fn still_at_rest(state: &mut watch::Receiver<RtdeState>, until: Instant) -> Result<()> {
    loop {
        match &*state.borrow_and_update() {
            RtdeState::Live { telemetry, .. } if !program_at_rest(telemetry.runtime_state) => {
                return Err(ArmError::StopNotConfirmed {
                    what: format!(
                        "a program started ({}) after `stop` was refused with none playing",
                        rtde::runtime_state_name(telemetry.runtime_state)
                    ),
                });
            }
            RtdeState::Lost(why) => {
                return Err(ArmError::StopNotConfirmed {
                    what: format!("RTDE lost, the stop cannot be read back: {why}"),
                });
            }
            _ => {}
        }
        match tokio::time::timeout_at(until, state.changed()).await {
            Ok(Ok(())) => {}
            Ok(Err(_)) => {
                return Err(ArmError::StopNotConfirmed {
                    what: "RTDE closed, the stop cannot be read back".into(),
                });
            }
            Err(_) => return Ok(()),
        }
    }
}

/// The Stop of one controller: a Dashboard `stop` on its own connection, confirmed ([`stop_once`]);
/// an unconfirmed stop is sent once more, and if that is not confirmed either, the error says the
/// arm may still be moving. The backend's halt and every Stop handle share one, and its stops take
/// turns: two `stop`s in flight at once would each read the program as playing, and the one the
/// controller reads second is refused ("none playing") by a controller the first one already
/// stopped — a refusal that, for a program seen playing, may not count as confirmed.
#[derive(Clone)]
struct DashboardStop {
    host: String,
    port: u16,
    state: watch::Receiver<RtdeState>,
    one_at_a_time: Arc<tokio::sync::Mutex<()>>,
}

impl DashboardStop {
    async fn stop_and_confirm(&self) -> Result<()> {
        let _turn = self.one_at_a_time.lock().await;
        let first = match stop_once(&self.host, self.port, self.state.clone()).await {
            Ok(()) => return Ok(()),
            Err(e) => e,
        };
        match stop_once(&self.host, self.port, self.state.clone()).await {
            Ok(()) => Ok(()),
            Err(again) => Err(ArmError::StopNotConfirmed {
                what: format!("{STOP_NOT_CONFIRMED} (stop: {first}; sent again: {again})"),
            }),
        }
    }
}

impl StopAction for DashboardStop {
    fn stop(&self) -> StopFuture {
        let this = self.clone();
        Box::pin(async move { this.stop_and_confirm().await })
    }
}

/// A connected UR controller.
pub struct UrBackend {
    config: ArmConfig,
    calibration: Result<Calibration, String>,
    clock: Arc<dyn Clock>,
    rtde: RtdeClient,
    dashboard: Dashboard,
    stop: DashboardStop,
    approach_gap_m: f64,
}

impl Driver<UrBackend> {
    /// Connects the Dashboard and RTDE (nothing is sent that could move the arm).
    pub async fn connect(config: ArmConfig, clock: Arc<dyn Clock>, approach_gap_m: f64) -> Result<UrDriver> {
        let audit = AuditLog::new(config.audit_log.clone());
        let backend = UrBackend::connect(config, clock.clone(), approach_gap_m).await?;
        Ok(Driver::new(backend, clock, audit))
    }
}

impl UrBackend {
    /// Connects the Dashboard and RTDE (nothing is sent that could move the arm); the driver puts it
    /// under the rules ([`Driver::connect`]).
    pub async fn connect(config: ArmConfig, clock: Arc<dyn Clock>, approach_gap_m: f64) -> Result<UrBackend> {
        let r = &config.robot;
        let dashboard = Dashboard::connect(&r.host, r.dashboard_port).await?;
        let rtde = RtdeClient::connect(
            &r.host,
            r.rtde_port,
            r.rtde_frequency_hz,
            (config.registers.progress, config.registers.run_token),
        )
        .await?;
        let calibration = config.calibration.fit();
        let stop = DashboardStop {
            host: r.host.clone(),
            port: r.dashboard_port,
            state: rtde.state.clone(),
            one_at_a_time: Arc::default(),
        };
        Ok(UrBackend {
            config,
            calibration,
            clock,
            rtde,
            dashboard,
            stop,
            approach_gap_m,
        })
    }

    /// What RTDE delivers, as it arrives (for whoever waits on the arm's state, such as a test
    /// that must press Stop only once the driver has seen the program play).
    pub fn rtde_state(&self) -> watch::Receiver<RtdeState> {
        self.rtde.state.clone()
    }

    /// The calibration in force, or why there is none.
    pub fn calibration(&self) -> Result<&Calibration, &str> {
        self.calibration.as_ref().map_err(String::as_str)
    }

    fn telemetry(&self) -> Result<Telemetry, String> {
        match &*self.rtde.state.borrow() {
            RtdeState::Connecting => Err("RTDE has not sent a package yet".into()),
            RtdeState::Lost(why) => Err(format!("RTDE lost: {why}")),
            RtdeState::Live { telemetry, received } => {
                let age = self.clock.now().saturating_duration_since(*received);
                if age > MAX_TELEMETRY_AGE {
                    Err(format!("telemetry is {} ms old (> 100 ms)", age.as_millis()))
                } else {
                    Ok(*telemetry)
                }
            }
        }
    }

    fn position_check(&self, t: &Result<Telemetry, String>, after: Option<&Program>, next: Option<&Program>) -> Check {
        let tcp_l = self.config.tool.tcp_length_m;
        let from_here = next.and_then(|p| p.from_pose_base);
        let (name, ok, detail) = match (t, after) {
            (Err(_), _) => ("arm at its start", false, "no telemetry".to_string()),
            (Ok(t), None) if from_here.is_some() => {
                let start = from_here
                    .map(|p| pose_from_ur(&p).translation.vector)
                    .unwrap_or_default();
                let off = (pose_from_ur(&t.tcp_pose_base).translation.vector - start).norm();
                (
                    "arm where the way home starts",
                    off <= END_TOLERANCE_M,
                    if off <= END_TOLERANCE_M {
                        format!("{:.1} mm off", off * 1000.0)
                    } else {
                        format!(
                            "{:.1} mm off: the arm moved since Move home was previewed; press Move home again",
                            off * 1000.0
                        )
                    },
                )
            }
            (Ok(t), None) => {
                let home = tcp_of_joints(&self.config.home.joints_rad, tcp_l);
                let off_m = (pose_from_ur(&t.tcp_pose_base).translation.vector - home.translation.vector).norm();
                let off_rad = t
                    .q_rad
                    .iter()
                    .zip(&self.config.home.joints_rad)
                    .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
                let ok = off_m <= HOME_TOLERANCE_M && off_rad <= HOME_JOINT_TOLERANCE_RAD;
                let off = format!("{:.1} mm, {:.3} rad from home", off_m * 1000.0, off_rad);
                (
                    "arm at its recorded home",
                    ok,
                    if ok {
                        off
                    } else {
                        format!("{off}: press Move home (previewed, armed and stepped like a plan) to bring it back")
                    },
                )
            }
            (Ok(t), Some(last)) => match last.last_pose_base() {
                Some(end) => {
                    let off = (pose_from_ur(&t.tcp_pose_base).translation.vector
                        - pose_from_ur(&end).translation.vector)
                        .norm();
                    (
                        "arm where the last step ended",
                        off <= END_TOLERANCE_M,
                        format!("{:.1} mm off", off * 1000.0),
                    )
                }
                None => ("arm where the last step ended", false, "no previous step".into()),
            },
        };
        Check { name, ok, detail }
    }
}

impl Backend for UrBackend {
    type Step = Program;

    fn reading(&self, now: Instant) -> Reading {
        let t = match &*self.rtde.state.borrow() {
            RtdeState::Live { telemetry, received } => Some((*telemetry, *received)),
            _ => None,
        };
        let tcp_table_m = match (&t, &self.calibration) {
            (Some((t, _)), Ok(c)) => {
                let p = c.to_table(&Point3::new(t.tcp_pose_base[0], t.tcp_pose_base[1], t.tcp_pose_base[2]));
                Some([p.x, p.y, p.z])
            }
            _ => None,
        };
        Reading {
            connected: t.is_some(),
            age_ms: t.map(|(_, r)| now.saturating_duration_since(r).as_secs_f64() * 1000.0),
            robot_mode: t.map(|(t, _)| t.robot_mode),
            safety_mode: t.map(|(t, _)| t.safety_mode),
            robot_mode_name: t.map(|(t, _)| rtde::robot_mode_name(t.robot_mode)),
            safety_mode_name: t.map(|(t, _)| rtde::safety_mode_name(t.safety_mode)),
            tcp_table_m,
        }
    }

    fn live_fault(&self, _now: Instant) -> Option<String> {
        match self.telemetry() {
            Err(e) => Some(e),
            Ok(t) if t.robot_mode != rtde::ROBOT_MODE_RUNNING || !rtde::safety_mode_allows_motion(t.safety_mode) => {
                Some(format!(
                    "mode changed: robot {}, safety {}",
                    rtde::robot_mode_name(t.robot_mode),
                    rtde::safety_mode_name(t.safety_mode)
                ))
            }
            Ok(_) => None,
        }
    }

    async fn checks(&mut self, after: Option<&Program>, next: Option<&Program>) -> Vec<Check> {
        let mut out = Vec::new();
        let mut check = |name, ok, detail: String| out.push(Check { name, ok, detail });
        let t = self.telemetry();
        check(
            "telemetry fresh",
            t.is_ok(),
            t.as_ref().map_or_else(Clone::clone, |_| "ok".into()),
        );
        let d = &mut self.dashboard;
        let mode = d.robot_mode().await;
        let rtde_mode = t.as_ref().map(|t| t.robot_mode).ok();
        let ok = matches!(&mode, Ok(m) if m == "RUNNING") && rtde_mode == Some(rtde::ROBOT_MODE_RUNNING);
        check(
            "robot mode running",
            ok,
            format!(
                "dashboard {}, RTDE {}",
                words(&mode),
                rtde_mode.map_or_else(not_read, rtde::robot_mode_name)
            ),
        );
        let safety = d.safety_status().await;
        let rtde_safety = t.as_ref().map(|t| t.safety_mode).ok();
        let ok = matches!(&safety, Ok(m) if m == "NORMAL" || m == "REDUCED")
            && rtde_safety.is_some_and(rtde::safety_mode_allows_motion);
        check(
            "safety mode normal or reduced",
            ok,
            format!(
                "dashboard {}, RTDE {}",
                words(&safety),
                rtde_safety.map_or_else(not_read, rtde::safety_mode_name)
            ),
        );
        let remote = d.is_in_remote_control().await;
        check(
            "remote control",
            matches!(remote, Ok(true)),
            match &remote {
                Ok(true) => "yes".to_string(),
                Ok(false) => "no (switch to Remote on the pendant)".to_string(),
                Err(e) => format!("not read: {e:#} (switch to Remote on the pendant)"),
            },
        );
        let program = d.program_state().await;
        let rtde_runtime = t.as_ref().map(|t| t.runtime_state).ok();
        let ok = matches!(&program, Ok((s, _)) if s != "PLAYING")
            && rtde_runtime.is_some_and(|r| r != rtde::RUNTIME_PLAYING);
        check(
            "no program playing",
            ok,
            format!(
                "dashboard {}, RTDE runtime {}",
                match &program {
                    Ok((state, name)) => format!("{state} {name}"),
                    Err(e) => format!("not read: {e:#}"),
                },
                rtde_runtime.map_or_else(not_read, rtde::runtime_state_name)
            ),
        );
        let calibration = Check::calibration(&self.calibration);
        check(calibration.name, calibration.ok, calibration.detail);
        out.push(self.position_check(&t, after, next));
        out
    }

    async fn prepare(&mut self, plan: &ValidatedPlan, _scene: &Scene, from: PlanStart) -> Result<Prepared<Program>> {
        let calibration = self
            .calibration
            .as_ref()
            .map_err(|why| Refusal::NoCalibration { why: why.clone() })?;
        let start = match from {
            PlanStart::Home => None,
            PlanStart::WhereTheArmIs => {
                let t = self.telemetry().map_err(|why| Refusal::ToolUnknown { why })?;
                Some(ArmAt {
                    tcp_base: pose_from_ur(&t.tcp_pose_base),
                    joints: t.q_rad,
                })
            }
        };
        let mut tokens = || (rand::random::<u32>() & 0x7fff_ffff).max(1) as i32;
        let steps = generate_from(plan, &self.config, calibration, self.approach_gap_m, start, &mut tokens)?;
        Ok(Prepared {
            steps,
            calibration_residual_m: calibration.max_residual_m,
        })
    }

    async fn halt(&mut self) -> Result<()> {
        self.stop.stop_and_confirm().await
    }

    fn stop_action(&self) -> Arc<dyn StopAction> {
        Arc::new(self.stop.clone())
    }

    fn calibration_table_points(&self) -> Vec<[f64; 3]> {
        self.config.calibration.table_points()
    }

    fn tip_in_table_for_home(&self) -> Result<Isometry3<f64>> {
        let calibration = self
            .calibration
            .as_ref()
            .map_err(|why| Refusal::NoCalibration { why: why.clone() })?;
        let t = self.telemetry().map_err(|why| Refusal::ToolUnknown { why })?;
        Ok(calibration.base_from_table.inverse() * pose_from_ur(&t.tcp_pose_base))
    }

    fn tool_in_robot_m(&self) -> Result<[f64; 3], String> {
        let t = self.telemetry()?;
        Ok([t.tcp_pose_base[0], t.tcp_pose_base[1], t.tcp_pose_base[2]])
    }

    fn set_calibration(&mut self, pairs: &[([f64; 3], [f64; 3])]) -> Result<()> {
        self.calibration = Ok(self.config.calibration.replace(pairs)?);
        Ok(())
    }

    fn calibration_in_force(&self) -> Result<Calibration, String> {
        self.calibration.clone()
    }

    fn envelope(&self) -> Result<crate::envelope::BaseEnvelope, String> {
        self.config.envelope().map_err(|e| format!("{e:#}"))
    }

    async fn execute(&mut self, program: &Program, stop: StopFlag) -> Result<()> {
        let r = &self.config.robot;
        stop.send(send_script(&r.host, r.script_port, &program.script)).await?;
        let sent = Instant::now();
        let allowed_s = step_allowance_s(program.common.predicted_s);
        // Seconds of the step at full speed so far: wall time weighted by the slider.
        let mut full_speed_s = 0.0;
        let mut last_tick = sent;
        let mut accepted = false;
        let mut state = self.rtde.state.clone();
        loop {
            // Wake at least every 20 ms to check staleness and the deadline.
            let _ = tokio::time::timeout(Duration::from_millis(20), state.changed()).await;
            let t = self.telemetry().map_err(ArmError::fault)?;
            let now = Instant::now();
            full_speed_s += now.duration_since(last_tick).as_secs_f64() * deadline_speed_fraction(t.speed_scaling);
            last_tick = now;
            if t.safety_mode == rtde::SAFETY_MODE_PROTECTIVE_STOP {
                return Err(ArmError::fault(
                    "protective stop read back: clear the cause and unlock on the pendant",
                ));
            }
            if !rtde::safety_mode_allows_motion(t.safety_mode) {
                return Err(ArmError::fault(format!(
                    "safety mode {} ({}) read back (emergency stop or safeguard): recovery is manual",
                    t.safety_mode,
                    rtde::safety_mode_name(t.safety_mode)
                )));
            }
            if t.robot_mode != rtde::ROBOT_MODE_RUNNING {
                return Err(ArmError::fault(format!(
                    "robot mode changed to {}",
                    rtde::robot_mode_name(t.robot_mode)
                )));
            }
            if stop.requested() {
                return Err(ArmError::fault("stopped by the person"));
            }
            if !accepted {
                if t.run_token == program.run_token {
                    accepted = true;
                } else if sent.elapsed() > ACCEPT_TIMEOUT {
                    let remote = self.dashboard.is_in_remote_control().await;
                    return Err(ArmError::fault(format!(
                        "program not accepted within 2 s — is the robot in Remote Control? (dashboard `is in remote control` = {remote:?})"
                    )));
                }
                continue;
            }
            if t.progress == PROGRESS_NO_VACUUM {
                return Err(ArmError::fault(
                    "the vacuum sensor did not confirm the grip; the program halted",
                ));
            }
            if t.progress == PROGRESS_DONE && t.runtime_state != rtde::RUNTIME_PLAYING {
                let end = program
                    .last_pose_base()
                    .ok_or_else(|| ArmError::fault("a program without motion"))?;
                let off =
                    (pose_from_ur(&t.tcp_pose_base).translation.vector - pose_from_ur(&end).translation.vector).norm();
                if off > END_TOLERANCE_M {
                    return Err(ArmError::fault(format!(
                        "the tool ended {:.1} mm from the last waypoint (> 2 mm)",
                        off * 1000.0
                    )));
                }
                return Ok(());
            }
            if t.runtime_state != rtde::RUNTIME_PLAYING && t.progress != PROGRESS_DONE {
                return Err(ArmError::fault(format!(
                    "the program stopped at phase {} before its end",
                    t.progress
                )));
            }
            if full_speed_s > allowed_s {
                return Err(ArmError::fault(format!(
                    "timeout: the step took longer than 1.5 × {:.1} s + 2 s at full speed \
                     (wall time scaled by the speed slider, counted at {:.0} % at least; {:.1} s so far)",
                    program.common.predicted_s,
                    DEADLINE_MIN_SPEED_FRACTION * 100.0,
                    sent.elapsed().as_secs_f64()
                )));
            }
        }
    }
}
