//! The UR driver and its safety rules: preview by default, arming only when every check passes and
//! the person confirms, a token bound to the preview and the client that expires in 60 s, one
//! program per call unless "run all" was confirmed, disarm on any change, a protective stop or
//! e-stop ends the run, timeouts on everything, the end-of-step position check, and an append-only
//! audit log of every program sent.

use std::io::Write as _;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context as _, bail};
use nalgebra::Point3;
use serde::Serialize;
use serde_json::json;
use sha2::{Digest as _, Sha256};
use srem_robot::ValidatedPlan;
use tokio::sync::watch;
use tokio::time::Instant;

use super::config::ArmConfig;
use super::dashboard::{Dashboard, send_script};
use super::frames::{Calibration, fit_rigid, pose_from_ur};
use super::rtde::{self, RtdeClient, RtdeState, Telemetry};
use super::urscript::{PROGRESS_DONE, PROGRESS_NO_VACUUM, Program, generate, tcp_of_joints};

/// Telemetry older than this disarms, seconds.
pub const MAX_TELEMETRY_AGE: Duration = Duration::from_millis(100);
/// How long a token lasts.
pub const TOKEN_LIFETIME: Duration = Duration::from_secs(60);
/// A sent program must show its run token within this.
pub const ACCEPT_TIMEOUT: Duration = Duration::from_secs(2);
/// After a program the tool is within this of its last waypoint, metres.
pub const END_TOLERANCE_M: f64 = 0.002;
/// At arming the tool is within this of the recorded home, metres, and every joint within
/// [`HOME_JOINT_TOLERANCE_RAD`].
pub const HOME_TOLERANCE_M: f64 = 0.005;
/// Joint tolerance of the home check, radians.
pub const HOME_JOINT_TOLERANCE_RAD: f64 = 0.05;

/// The driver's clock (injectable so token expiry can be tested).
pub trait Clock: Send + Sync {
    /// Now.
    fn now(&self) -> Instant;
}

/// Tokio's clock.
pub struct SystemClock;

impl Clock for SystemClock {
    fn now(&self) -> Instant {
        Instant::now()
    }
}

/// One arming check.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// What is checked.
    pub name: &'static str,
    /// Whether it passed.
    pub ok: bool,
    /// The value read, or why it failed.
    pub detail: String,
}

/// A preview: the exact programs, the tool path and the durations; nothing moves.
#[derive(Debug, Clone, Serialize)]
pub struct Preview {
    /// SHA-256 of the programs' text, hex.
    pub digest: String,
    /// The programs, one per pick-and-place, then the way home.
    pub programs: Vec<Program>,
    /// The sum of the predicted durations, seconds.
    pub total_s: f64,
    /// The calibration's largest residual, metres.
    pub calibration_residual_m: f64,
}

/// A token returned by arming.
#[derive(Debug, Clone, Serialize)]
pub struct ArmToken {
    /// The secret the client hands back.
    pub token: String,
    /// The preview it is bound to.
    pub digest: String,
    /// Seconds until it expires.
    pub expires_in_s: f64,
    /// Whether "run all" was confirmed.
    pub run_all: bool,
}

#[derive(Debug, Clone)]
struct Armed {
    token: String,
    client: String,
    digest: String,
    expires: Instant,
    run_all: bool,
}

/// How much a run call runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunScope {
    /// The next program only.
    Step,
    /// Every remaining program (needs a token armed with `run_all`).
    All,
}

/// What a run call did.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// Programs that ran to their end in this call.
    pub completed: Vec<usize>,
    /// Programs of the preview not yet run.
    pub remaining: usize,
}

/// The live state for a page or terminal.
#[derive(Debug, Clone, Default, Serialize)]
pub struct ArmStatus {
    /// RTDE is streaming.
    pub connected: bool,
    /// Age of the newest telemetry, ms.
    pub age_ms: Option<f64>,
    /// `robot_mode`.
    pub robot_mode: Option<i32>,
    /// `safety_mode`.
    pub safety_mode: Option<i32>,
    /// The TCP on the table, metres.
    pub tcp_table_m: Option<[f64; 3]>,
    /// The client holding a live token.
    pub armed_by: Option<String>,
    /// The last fault (cleared by a fresh preview).
    pub fault: Option<String>,
    /// Whether the scene is still known (false after any fault).
    pub scene_known: bool,
    /// The next program to run and how many the preview has.
    pub next_program: usize,
    /// Programs in the preview.
    pub n_programs: usize,
}

/// Stops the running program through its own Dashboard connection; never needs a token.
#[derive(Clone)]
pub struct StopHandle {
    host: String,
    port: u16,
    requested: Arc<AtomicBool>,
}

impl StopHandle {
    /// Dashboard `stop` (a program stop, not an emergency stop).
    pub async fn stop(&self) -> anyhow::Result<()> {
        self.requested.store(true, Ordering::SeqCst);
        let mut d = Dashboard::connect(&self.host, self.port).await?;
        d.stop().await
    }
}

/// The append-only audit log.
struct AuditLog {
    path: PathBuf,
}

impl AuditLog {
    fn write(&self, mut event: serde_json::Value) -> anyhow::Result<()> {
        let t = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64());
        event["t_unix_s"] = json!(t);
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.path)
            .with_context(|| format!("opening the audit log {}", self.path.display()))?;
        writeln!(f, "{event}").with_context(|| format!("writing the audit log {}", self.path.display()))?;
        Ok(())
    }
}

/// A connected UR arm.
pub struct UrDriver {
    config: ArmConfig,
    calibration: Result<Calibration, String>,
    clock: Arc<dyn Clock>,
    rtde: RtdeClient,
    dashboard: Dashboard,
    audit: AuditLog,
    preview: Option<Arc<Preview>>,
    /// The client whose plan the preview is.
    preview_client: Option<String>,
    armed: Option<Armed>,
    next_program: usize,
    fault: Option<String>,
    scene_known: bool,
    status: watch::Sender<ArmStatus>,
    stop: StopHandle,
    approach_gap_m: f64,
}

impl UrDriver {
    /// Connects the Dashboard and RTDE (nothing is sent that could move the arm).
    pub async fn connect(config: ArmConfig, clock: Arc<dyn Clock>, approach_gap_m: f64) -> anyhow::Result<UrDriver> {
        let r = &config.robot;
        let dashboard = Dashboard::connect(&r.host, r.dashboard_port).await?;
        let rtde = RtdeClient::connect(
            &r.host,
            r.rtde_port,
            r.rtde_frequency_hz,
            (config.registers.progress, config.registers.run_token),
        )
        .await?;
        let pairs: Vec<_> = config
            .calibration
            .points
            .iter()
            .map(|p| (p.table_m, p.base_m))
            .collect();
        let calibration = fit_rigid(&pairs).map_err(|e| format!("{e:#}"));
        let stop = StopHandle {
            host: r.host.clone(),
            port: r.dashboard_port,
            requested: Arc::new(AtomicBool::new(false)),
        };
        let audit = AuditLog {
            path: config.audit_log.clone(),
        };
        let (status, _) = watch::channel(ArmStatus::default());
        let mut d = UrDriver {
            config,
            calibration,
            clock,
            rtde,
            dashboard,
            audit,
            preview: None,
            preview_client: None,
            armed: None,
            next_program: 0,
            fault: None,
            scene_known: true,
            status,
            stop,
            approach_gap_m,
        };
        d.publish();
        Ok(d)
    }

    /// The live status.
    pub fn status(&self) -> watch::Receiver<ArmStatus> {
        self.status.subscribe()
    }

    /// A handle that stops the program from anywhere.
    pub fn stop_handle(&self) -> StopHandle {
        self.stop.clone()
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

    fn publish(&mut self) {
        let t = match &*self.rtde.state.borrow() {
            RtdeState::Live { telemetry, received } => Some((*telemetry, *received)),
            _ => None,
        };
        let now = self.clock.now();
        let tcp_table_m = match (&t, &self.calibration) {
            (Some((t, _)), Ok(c)) => {
                let p = c.to_table(&Point3::new(t.tcp_pose_base[0], t.tcp_pose_base[1], t.tcp_pose_base[2]));
                Some([p.x, p.y, p.z])
            }
            _ => None,
        };
        let armed_by = self
            .armed
            .as_ref()
            .filter(|a| a.expires > now)
            .map(|a| a.client.clone());
        self.status.send_replace(ArmStatus {
            connected: t.is_some(),
            age_ms: t.map(|(_, r)| now.saturating_duration_since(r).as_secs_f64() * 1000.0),
            robot_mode: t.map(|(t, _)| t.robot_mode),
            safety_mode: t.map(|(t, _)| t.safety_mode),
            tcp_table_m,
            armed_by,
            fault: self.fault.clone(),
            scene_known: self.scene_known,
            next_program: self.next_program,
            n_programs: self.preview.as_ref().map_or(0, |p| p.programs.len()),
        });
    }

    /// Generates the preview of a plan: the exact programs, path and durations. Any earlier
    /// preview and any token are dropped (a new plan disarms).
    pub fn preview(&mut self, plan: &ValidatedPlan, client: &str) -> anyhow::Result<Arc<Preview>> {
        self.disarm("a new preview");
        self.preview = None;
        let calibration = self
            .calibration
            .as_ref()
            .map_err(|e| anyhow::anyhow!("no calibration: {e}"))?;
        let mut tokens = || (rand::random::<u32>() & 0x7fff_ffff).max(1) as i32;
        let programs = generate(plan, &self.config, calibration, self.approach_gap_m, &mut tokens)?;
        let mut hasher = Sha256::new();
        for p in &programs {
            hasher.update(p.script.as_bytes());
        }
        let digest: String = hasher.finalize().iter().map(|b| format!("{b:02x}")).collect();
        let preview = Arc::new(Preview {
            digest,
            total_s: programs.iter().map(|p| p.predicted_s).sum(),
            programs,
            calibration_residual_m: calibration.max_residual_m,
        });
        self.preview = Some(preview.clone());
        self.preview_client = Some(client.to_string());
        self.next_program = 0;
        self.fault = None;
        self.scene_known = true;
        self.audit.write(
            json!({"event": "preview", "client": client, "digest": preview.digest, "programs": preview.programs.len()}),
        )?;
        self.publish();
        Ok(preview)
    }

    /// The client whose plan the preview in force is, if there is one.
    pub fn preview_client(&self) -> Option<&str> {
        self.preview_client.as_deref()
    }

    /// Drops the token, if any.
    pub fn disarm(&mut self, why: &str) {
        if let Some(a) = self.armed.take() {
            // The audit log failing must not keep a token alive.
            let _ = self
                .audit
                .write(json!({"event": "disarmed", "client": a.client, "why": why}));
        }
        self.publish();
    }

    /// Something the preview depended on changed (a scene edit, a new plan): disarm and drop it.
    pub fn invalidate(&mut self, why: &str) {
        self.disarm(why);
        self.preview = None;
        self.preview_client = None;
        self.publish();
    }

    /// Checks the conditions that end an armed state (telemetry, modes, token expiry) and disarms
    /// when one fails; call it often (the server at 5 Hz).
    pub fn poll(&mut self) {
        if let Some(a) = &self.armed {
            let why = if self.clock.now() >= a.expires {
                Some("the token expired".to_string())
            } else {
                match self.telemetry() {
                    Err(e) => Some(e),
                    Ok(t) if t.robot_mode != rtde::ROBOT_MODE_RUNNING || t.safety_mode != rtde::SAFETY_MODE_NORMAL => {
                        Some(format!(
                            "mode changed: robot {}, safety {}",
                            t.robot_mode, t.safety_mode
                        ))
                    }
                    Ok(_) => None,
                }
            };
            if let Some(why) = why {
                self.disarm(&why);
            }
        }
        self.publish();
    }

    /// Every arming check, read now (`digest`: the preview the person saw).
    pub async fn checks(&mut self, digest: Option<&str>) -> Vec<Check> {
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
            format!("dashboard {mode:?}, RTDE {rtde_mode:?}"),
        );
        let safety = d.safety_status().await;
        let rtde_safety = t.as_ref().map(|t| t.safety_mode).ok();
        let ok = matches!(&safety, Ok(m) if m == "NORMAL") && rtde_safety == Some(rtde::SAFETY_MODE_NORMAL);
        check(
            "safety mode normal",
            ok,
            format!("dashboard {safety:?}, RTDE {rtde_safety:?}"),
        );
        let remote = d.is_in_remote_control().await;
        check(
            "remote control",
            matches!(remote, Ok(true)),
            format!("{remote:?} (switch to Remote on the pendant)"),
        );
        let program = d.program_state().await;
        let rtde_runtime = t.as_ref().map(|t| t.runtime_state).ok();
        let ok = matches!(&program, Ok((s, _)) if s != "PLAYING") && rtde_runtime != Some(rtde::RUNTIME_PLAYING);
        check(
            "no program playing",
            ok,
            format!("dashboard {program:?}, RTDE runtime {rtde_runtime:?}"),
        );
        match &self.calibration {
            Ok(c) => check(
                "calibration valid",
                c.is_valid(),
                format!("largest residual {:.1} mm (≤ 5 mm)", c.max_residual_m * 1000.0),
            ),
            Err(e) => check("calibration valid", false, e.clone()),
        }
        let tcp_l = self.config.tool.tcp_length_m;
        let (name, ok, detail) = match (&t, self.next_program) {
            (Err(_), _) => ("arm at its start", false, "no telemetry".to_string()),
            (Ok(t), 0) => {
                let home = tcp_of_joints(&self.config.home.joints_rad, tcp_l);
                let off_m = (pose_from_ur(&t.tcp_pose_base).translation.vector - home.translation.vector).norm();
                let off_rad = t
                    .q_rad
                    .iter()
                    .zip(&self.config.home.joints_rad)
                    .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
                (
                    "arm at its recorded home",
                    off_m <= HOME_TOLERANCE_M && off_rad <= HOME_JOINT_TOLERANCE_RAD,
                    format!("{:.1} mm, {:.3} rad from home", off_m * 1000.0, off_rad),
                )
            }
            (Ok(t), k) => {
                let end = self
                    .preview
                    .as_ref()
                    .and_then(|p| p.programs.get(k - 1))
                    .and_then(Program::last_pose_base);
                match end {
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
                }
            }
        };
        check(name, ok, detail);
        check(
            "no fault since the preview",
            self.fault.is_none(),
            self.fault.clone().unwrap_or_else(|| "none".into()),
        );
        let preview_digest = self.preview.as_ref().map(|p| p.digest.clone());
        let ok = preview_digest.is_some() && preview_digest.as_deref() == digest;
        check(
            "preview digest matches",
            ok,
            match (&preview_digest, digest) {
                (None, _) => "no preview".into(),
                (Some(_), None) => "no digest given".into(),
                (Some(p), Some(d)) if p == d => "matches".into(),
                (Some(_), Some(_)) => "the preview changed since it was shown".into(),
            },
        );
        if let Some(p) = &self.preview {
            let left = p.programs.len() - self.next_program.min(p.programs.len());
            check("steps left", left > 0, format!("{left} of {}", p.programs.len()));
        }
        out
    }

    /// Arms: every check must pass and the person must confirm the cell is clear. A token held by
    /// another client is dropped and this request refused (one owner at a time).
    pub async fn arm(
        &mut self,
        client: &str,
        digest: &str,
        cell_clear: bool,
        run_all: bool,
    ) -> anyhow::Result<ArmToken> {
        let now = self.clock.now();
        if let Some(a) = &self.armed
            && a.client != client
            && a.expires > now
        {
            let other = a.client.clone();
            self.disarm(&format!("client {client} asked to arm"));
            bail!("another client ({other}) was armed; both are disarmed now");
        }
        if !cell_clear {
            bail!("confirm that the cell is clear before arming");
        }
        let checks = self.checks(Some(digest)).await;
        let failed: Vec<String> = checks
            .iter()
            .filter(|c| !c.ok)
            .map(|c| format!("{}: {}", c.name, c.detail))
            .collect();
        if !failed.is_empty() {
            self.disarm("a check failed");
            bail!("cannot arm: {}", failed.join("; "));
        }
        let token = format!("{:016x}{:016x}", rand::random::<u64>(), rand::random::<u64>());
        self.armed = Some(Armed {
            token: token.clone(),
            client: client.to_string(),
            digest: digest.to_string(),
            expires: now + TOKEN_LIFETIME,
            run_all,
        });
        self.audit
            .write(json!({"event": "armed", "client": client, "digest": digest, "run_all": run_all}))?;
        self.publish();
        Ok(ArmToken {
            token,
            digest: digest.to_string(),
            expires_in_s: TOKEN_LIFETIME.as_secs_f64(),
            run_all,
        })
    }

    fn check_token(&mut self, client: &str, token: &str, scope: RunScope) -> anyhow::Result<()> {
        let Some(a) = self.armed.clone() else {
            bail!("not armed: preview, then arm");
        };
        if a.token != token {
            bail!("the token does not match");
        }
        if a.client != client {
            self.disarm("another client used the token");
            bail!("the token belongs to another client; disarmed");
        }
        if self.clock.now() >= a.expires {
            self.disarm("the token expired");
            bail!("the token expired (60 s); arm again");
        }
        if self.preview.as_ref().map(|p| &p.digest) != Some(&a.digest) {
            self.disarm("the preview changed");
            bail!("the preview changed since arming; preview and arm again");
        }
        if scope == RunScope::All && !a.run_all {
            bail!("run all needs its own confirmation: arm again with run all");
        }
        Ok(())
    }

    /// Runs the next program (or all remaining ones) of the armed preview.
    pub async fn run(&mut self, client: &str, token: &str, scope: RunScope) -> anyhow::Result<RunReport> {
        self.check_token(client, token, scope)?;
        let preview = self.preview.clone().context("no preview")?;
        let mut completed = Vec::new();
        loop {
            let k = self.next_program;
            let Some(program) = preview.programs.get(k) else {
                break;
            };
            // Every condition again, right before sending.
            let digest = preview.digest.clone();
            let failed: Vec<String> = self
                .checks(Some(&digest))
                .await
                .into_iter()
                .filter(|c| !c.ok)
                .map(|c| format!("{}: {}", c.name, c.detail))
                .collect();
            if !failed.is_empty() {
                self.disarm("a check failed before a step");
                bail!("step {k} not sent: {}", failed.join("; "));
            }
            self.stop.requested.store(false, Ordering::SeqCst);
            if let Err(e) = self.execute(program, client, &digest).await {
                self.fail(&format!("step {k}: {e:#}")).await;
                return Err(e.context(format!("step {k}")));
            }
            completed.push(k);
            self.next_program = k + 1;
            self.publish();
            if scope == RunScope::Step {
                break;
            }
        }
        let remaining = preview.programs.len() - self.next_program;
        if remaining == 0 {
            self.disarm("the preview has run to its end");
            self.preview = None;
        }
        self.publish();
        Ok(RunReport { completed, remaining })
    }

    /// Ends the run after a fault: no further program, scene unknown, fresh preview needed.
    async fn fail(&mut self, why: &str) {
        self.armed = None;
        self.preview = None;
        self.fault = Some(why.to_string());
        self.scene_known = false;
        // Best effort: the program may already be stopped or the controller unreachable.
        let _ = self.dashboard.stop().await;
        let _ = self.audit.write(json!({"event": "fault", "why": why}));
        self.publish();
    }

    async fn execute(&mut self, program: &Program, client: &str, digest: &str) -> anyhow::Result<()> {
        let mut hasher = Sha256::new();
        hasher.update(program.script.as_bytes());
        let sha: String = hasher.finalize().iter().map(|b| format!("{b:02x}")).collect();
        self.audit.write(json!({
            "event": "program_sent", "client": client, "preview": digest, "program": program.index,
            "object": program.object_id, "script_sha256": sha, "run_token": program.run_token,
        }))?;
        let r = &self.config.robot;
        send_script(&r.host, r.script_port, &program.script).await?;
        let sent = Instant::now();
        let deadline = sent + Duration::from_secs_f64(1.5 * program.predicted_s + 2.0);
        let mut accepted = false;
        let mut state = self.rtde.state.clone();
        loop {
            // Wake at least every 20 ms to check staleness and the deadline.
            let _ = tokio::time::timeout(Duration::from_millis(20), state.changed()).await;
            let t = self.telemetry().map_err(|e| anyhow::anyhow!(e))?;
            if t.safety_mode == rtde::SAFETY_MODE_PROTECTIVE_STOP {
                bail!("protective stop read back: clear the cause and unlock on the pendant");
            }
            if t.safety_mode != rtde::SAFETY_MODE_NORMAL {
                bail!(
                    "safety mode {} read back (emergency stop or safeguard): recovery is manual",
                    t.safety_mode
                );
            }
            if t.robot_mode != rtde::ROBOT_MODE_RUNNING {
                bail!("robot mode changed to {}", t.robot_mode);
            }
            if self.stop.requested.load(Ordering::SeqCst) {
                bail!("stopped by the person");
            }
            if !accepted {
                if t.run_token == program.run_token {
                    accepted = true;
                } else if sent.elapsed() > ACCEPT_TIMEOUT {
                    let remote = self.dashboard.is_in_remote_control().await;
                    bail!(
                        "program not accepted within 2 s — is the robot in Remote Control? (dashboard `is in remote control` = {remote:?})"
                    );
                }
                continue;
            }
            if t.progress == PROGRESS_NO_VACUUM {
                bail!("the vacuum sensor did not confirm the grip; the program halted");
            }
            if t.progress == PROGRESS_DONE && t.runtime_state != rtde::RUNTIME_PLAYING {
                let end = program.last_pose_base().context("a program without motion")?;
                let off =
                    (pose_from_ur(&t.tcp_pose_base).translation.vector - pose_from_ur(&end).translation.vector).norm();
                if off > END_TOLERANCE_M {
                    bail!("the tool ended {:.1} mm from the last waypoint (> 2 mm)", off * 1000.0);
                }
                self.audit.write(
                    json!({"event": "outcome", "client": client, "program": program.index, "outcome": "done"}),
                )?;
                return Ok(());
            }
            if t.runtime_state != rtde::RUNTIME_PLAYING && t.progress != PROGRESS_DONE {
                bail!("the program stopped at phase {} before its end", t.progress);
            }
            if Instant::now() > deadline {
                bail!(
                    "timeout: the step took longer than 1.5 × {:.1} s + 2 s",
                    program.predicted_s
                );
            }
        }
    }
}
