//! The arm's safety rules, whatever the backend: preview by default, arming only when every check
//! passes and the person confirms, a token bound to the preview and the client that expires in
//! 60 s, one step per call unless "run all" was confirmed, disarm on any change, a fault ends the
//! run (nothing further is sent, the scene is unknown, a fresh preview is needed), and an
//! append-only audit log of every step sent. A [`Backend`] (UR in [`super::ur`], ROS 2 in
//! [`super::ros`]) only turns a validated plan into steps, reads its checks and runs one step.

use std::future::Future;
use std::io::Write as _;
use std::path::PathBuf;
use std::pin::Pin;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context as _, bail};
use serde::Serialize;
use serde_json::json;
use sha2::{Digest as _, Sha256};
use srem_core::Scene;
use srem_robot::ValidatedPlan;
use tokio::sync::watch;
use tokio::time::Instant;

/// How long a token lasts.
pub const TOKEN_LIFETIME: Duration = Duration::from_secs(60);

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

/// What every backend's step shows in a preview.
pub trait StepInfo: Serialize + Send + Sync + 'static {
    /// 0-based index in the preview.
    fn index(&self) -> usize;
    /// The object it moves (`None`: the way home).
    fn object_id(&self) -> Option<&str>;
    /// Predicted duration, seconds.
    fn predicted_s(&self) -> f64;
    /// The exact text of what is sent (URScript, or the trajectories and gripper commands as JSON):
    /// the preview's digest covers it.
    fn sent_text(&self) -> &str;
    /// The tool path in the table frame (start, then each waypoint), metres.
    fn path_table_m(&self) -> &[[f64; 3]];
}

/// What a page is shown of one step, whatever the backend.
#[derive(Debug, Clone, Serialize)]
pub struct StepView {
    /// 0-based index in the preview.
    pub index: usize,
    /// The object it moves (`None`: the way home).
    pub object_id: Option<String>,
    /// Predicted duration, seconds.
    pub predicted_s: f64,
    /// The tool path in the table frame, metres.
    pub path_table_m: Vec<[f64; 3]>,
    /// The exact text sent.
    pub script: String,
}

impl<S: StepInfo> Preview<S> {
    /// What a page is shown.
    pub fn view(&self) -> Preview<StepView> {
        Preview {
            digest: self.digest.clone(),
            programs: self
                .programs
                .iter()
                .map(|s| StepView {
                    index: s.index(),
                    object_id: s.object_id().map(str::to_string),
                    predicted_s: s.predicted_s(),
                    path_table_m: s.path_table_m().to_vec(),
                    script: s.sent_text().to_string(),
                })
                .collect(),
            total_s: self.total_s,
            calibration_residual_m: self.calibration_residual_m,
        }
    }
}

/// A preview: the exact steps, the tool path and the durations; nothing moves.
#[derive(Debug, Clone, Serialize)]
pub struct Preview<S> {
    /// SHA-256 of the steps' text, hex.
    pub digest: String,
    /// The steps, one per pick-and-place, then the way home (`programs` for the page's sake:
    /// URScript programs, or MoveIt trajectories with gripper commands).
    pub programs: Vec<S>,
    /// The sum of the predicted durations, seconds.
    pub total_s: f64,
    /// The calibration's largest residual, metres.
    pub calibration_residual_m: f64,
}

/// A backend's steps for a plan, before the driver digests them.
pub struct Prepared<S> {
    /// The steps.
    pub steps: Vec<S>,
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
    /// The next step only.
    Step,
    /// Every remaining step (needs a token armed with `run_all`).
    All,
}

/// What a run call did.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// Steps that ran to their end in this call.
    pub completed: Vec<usize>,
    /// Steps of the preview not yet run.
    pub remaining: usize,
}

/// What a backend reads of the arm, for the status.
#[derive(Debug, Clone, Default)]
pub struct Reading {
    /// Telemetry is streaming.
    pub connected: bool,
    /// Age of the newest telemetry, ms.
    pub age_ms: Option<f64>,
    /// The robot mode (UR `robot_mode`, or the adapter's mode topic).
    pub robot_mode: Option<i32>,
    /// The safety mode (UR `safety_mode`, or the adapter's).
    pub safety_mode: Option<i32>,
    /// The robot mode in words (`RUNNING`, `IDLE`, …).
    pub robot_mode_name: Option<String>,
    /// The safety mode in words (`NORMAL`, `PROTECTIVE_STOP`, …).
    pub safety_mode_name: Option<String>,
    /// The tool on the table, metres.
    pub tcp_table_m: Option<[f64; 3]>,
}

/// The live state for a page or terminal.
#[derive(Debug, Clone, Default, Serialize)]
pub struct ArmStatus {
    /// Telemetry is streaming.
    pub connected: bool,
    /// Age of the newest telemetry, ms.
    pub age_ms: Option<f64>,
    /// The robot mode.
    pub robot_mode: Option<i32>,
    /// The safety mode.
    pub safety_mode: Option<i32>,
    /// The robot mode in words.
    pub robot_mode_name: Option<String>,
    /// The safety mode in words.
    pub safety_mode_name: Option<String>,
    /// The TCP on the table, metres.
    pub tcp_table_m: Option<[f64; 3]>,
    /// The client holding a live token.
    pub armed_by: Option<String>,
    /// The last fault (cleared by a fresh preview).
    pub fault: Option<String>,
    /// Whether the scene is still known (false after any fault).
    pub scene_known: bool,
    /// The next step to run.
    pub next_program: usize,
    /// Steps in the preview.
    pub n_programs: usize,
}

/// A boxed future, for the stop action.
pub type StopFuture = Pin<Box<dyn Future<Output = anyhow::Result<()>> + Send>>;

/// How a backend stops what runs, from anywhere, without the driver (a Dashboard `stop`, a
/// `cancel_action_goal`).
pub trait StopAction: Send + Sync {
    /// Stops the running step (not an emergency stop).
    fn stop(&self) -> StopFuture;
}

/// Stops the running step; never needs a token or the driver.
#[derive(Clone)]
pub struct StopHandle {
    requested: Arc<AtomicBool>,
    action: Arc<dyn StopAction>,
}

impl StopHandle {
    /// Marks the run stopped (a step in flight fails at its next check) and stops the arm.
    pub async fn stop(&self) -> anyhow::Result<()> {
        self.requested.store(true, Ordering::SeqCst);
        self.action.stop().await
    }
}

/// Whether the person asked to stop, as a step in flight sees it.
#[derive(Clone)]
pub struct StopFlag(Arc<AtomicBool>);

impl StopFlag {
    /// Whether Stop was pressed since the step began.
    pub fn requested(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

/// One arm interface: turns validated plans into steps, reads its checks, runs one step.
pub trait Backend: Send + 'static {
    /// What one step sends.
    type Step: StepInfo;
    /// What the status shows of the arm now.
    fn reading(&self, now: Instant) -> Reading;
    /// Why an armed state must end now (stale telemetry, a mode change), if it must.
    fn live_fault(&self, now: Instant) -> Option<String>;
    /// The backend's arming checks; `after` is the step that ran last (`None`: nothing ran).
    fn checks(&mut self, after: Option<&Self::Step>) -> impl Future<Output = Vec<Check>> + Send;
    /// The steps of a plan on `scene`; nothing moves.
    fn prepare(
        &mut self,
        plan: &ValidatedPlan,
        scene: &Scene,
    ) -> impl Future<Output = anyhow::Result<Prepared<Self::Step>>> + Send;
    /// Runs one step to its end, watching telemetry, the deadline and `stop`.
    fn execute(&mut self, step: &Self::Step, stop: StopFlag) -> impl Future<Output = anyhow::Result<()>> + Send;
    /// After a fault: stop whatever may still run, and confirm it stopped; an error says the arm
    /// may still be moving (what the person must do then).
    fn halt(&mut self) -> impl Future<Output = anyhow::Result<()>> + Send;
    /// The stop action.
    fn stop_action(&self) -> Arc<dyn StopAction>;
    /// The marked table points of the calibration (from the config), table frame, metres.
    fn calibration_table_points(&self) -> Vec<[f64; 3]>;
    /// Where the tool is now in the robot's frame, from fresh telemetry, metres.
    fn tool_in_robot_m(&self) -> Result<[f64; 3], String>;
    /// Puts a new calibration in force: (table, robot) point pairs, fitted.
    fn set_calibration(&mut self, pairs: &[([f64; 3], [f64; 3])]) -> anyhow::Result<()>;
}

/// One marked table point of a calibration and where the tool was read when it touched it.
#[derive(Debug, Clone, Serialize)]
pub struct TouchedPoint {
    /// The marked point, table frame, metres.
    pub table_m: [f64; 3],
    /// The tool read when touching it, robot frame, metres (`None`: not touched yet).
    pub robot_m: Option<[f64; 3]>,
    /// Its residual under the fit, metres.
    pub residual_m: Option<f64>,
}

/// A calibration being touched from the page or the terminal.
#[derive(Debug, Clone, Serialize)]
pub struct CalibrationSession {
    /// The config's marked points, in order, with what was read.
    pub points: Vec<TouchedPoint>,
    /// The fit of the touched points (at least 3): its largest residual, metres.
    pub max_residual_m: Option<f64>,
    /// Whether the fit is good enough to use (largest residual ≤ 5 mm).
    pub valid: bool,
}

/// The append-only audit log.
pub struct AuditLog {
    path: PathBuf,
}

impl AuditLog {
    /// The log at `path` (created on first write).
    pub fn new(path: PathBuf) -> AuditLog {
        AuditLog { path }
    }

    /// Appends one event with its time.
    pub fn write(&self, mut event: serde_json::Value) -> anyhow::Result<()> {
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

fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// A connected arm under the safety rules.
pub struct Driver<B: Backend> {
    backend: B,
    clock: Arc<dyn Clock>,
    audit: AuditLog,
    preview: Option<Arc<Preview<B::Step>>>,
    /// The client whose plan the preview is.
    preview_client: Option<String>,
    armed: Option<Armed>,
    next_program: usize,
    fault: Option<String>,
    scene_known: bool,
    status: watch::Sender<ArmStatus>,
    stop: StopHandle,
    /// What was touched so far, per marked point.
    touched: Vec<Option<[f64; 3]>>,
}

impl<B: Backend> Driver<B> {
    /// Puts a connected backend under the rules.
    pub fn new(backend: B, clock: Arc<dyn Clock>, audit: AuditLog) -> Driver<B> {
        let stop = StopHandle {
            requested: Arc::new(AtomicBool::new(false)),
            action: backend.stop_action(),
        };
        let (status, _) = watch::channel(ArmStatus::default());
        let mut d = Driver {
            backend,
            clock,
            audit,
            preview: None,
            preview_client: None,
            armed: None,
            next_program: 0,
            fault: None,
            scene_known: true,
            status,
            stop,
            touched: Vec::new(),
        };
        d.publish();
        d
    }

    /// The backend.
    pub fn backend(&self) -> &B {
        &self.backend
    }

    /// The live status.
    pub fn status(&self) -> watch::Receiver<ArmStatus> {
        self.status.subscribe()
    }

    /// A handle that stops the arm from anywhere.
    pub fn stop_handle(&self) -> StopHandle {
        self.stop.clone()
    }

    fn publish(&mut self) {
        let now = self.clock.now();
        let r = self.backend.reading(now);
        let armed_by = self
            .armed
            .as_ref()
            .filter(|a| a.expires > now)
            .map(|a| a.client.clone());
        self.status.send_replace(ArmStatus {
            connected: r.connected,
            age_ms: r.age_ms,
            robot_mode: r.robot_mode,
            safety_mode: r.safety_mode,
            robot_mode_name: r.robot_mode_name,
            safety_mode_name: r.safety_mode_name,
            tcp_table_m: r.tcp_table_m,
            armed_by,
            fault: self.fault.clone(),
            scene_known: self.scene_known,
            next_program: self.next_program,
            n_programs: self.preview.as_ref().map_or(0, |p| p.programs.len()),
        });
    }

    /// The preview of a plan on `scene`: the exact steps, path and durations. Any earlier preview
    /// and any token are dropped (a new plan disarms).
    pub async fn preview(
        &mut self,
        plan: &ValidatedPlan,
        scene: &Scene,
        client: &str,
    ) -> anyhow::Result<Arc<Preview<B::Step>>> {
        self.disarm("a new preview");
        self.preview = None;
        self.preview_client = None;
        self.publish();
        let prepared = self.backend.prepare(plan, scene).await?;
        let mut text = Vec::new();
        for s in &prepared.steps {
            text.extend_from_slice(s.sent_text().as_bytes());
        }
        let preview = Arc::new(Preview {
            digest: sha256_hex(&text),
            total_s: prepared.steps.iter().map(StepInfo::predicted_s).sum(),
            programs: prepared.steps,
            calibration_residual_m: prepared.calibration_residual_m,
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
            let now = self.clock.now();
            let why = if now >= a.expires {
                Some("the token expired".to_string())
            } else {
                self.backend.live_fault(now)
            };
            if let Some(why) = why {
                self.disarm(&why);
            }
        }
        self.publish();
    }

    /// Every arming check, read now (`digest`: the preview the person saw).
    pub async fn checks(&mut self, digest: Option<&str>) -> Vec<Check> {
        let after = match (&self.preview, self.next_program) {
            (_, 0) => None,
            (Some(p), k) => p.programs.get(k - 1),
            (None, _) => None,
        };
        let mut out = self.backend.checks(after).await;
        let mut check = |name, ok, detail: String| out.push(Check { name, ok, detail });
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
        if self.preview.is_some() && self.preview_client.as_deref() != Some(client) {
            bail!("the preview in force is another client's: preview this plan first");
        }
        if !cell_clear {
            bail!("confirm that the cell is clear before arming");
        }
        let failed = failed_checks(&self.checks(Some(digest)).await);
        if !failed.is_empty() {
            self.disarm("a check failed");
            bail!("cannot arm: {failed}");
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

    /// Runs the next step (or all remaining ones) of the armed preview.
    pub async fn run(&mut self, client: &str, token: &str, scope: RunScope) -> anyhow::Result<RunReport> {
        self.check_token(client, token, scope)?;
        let preview = self.preview.clone().context("no preview")?;
        let mut completed = Vec::new();
        // A Stop pressed from here on, between steps too, ends this run.
        self.stop.requested.store(false, Ordering::SeqCst);
        loop {
            let k = self.next_program;
            let Some(step) = preview.programs.get(k) else {
                break;
            };
            // Every condition again, right before sending.
            let failed = failed_checks(&self.checks(Some(&preview.digest)).await);
            if !failed.is_empty() {
                self.disarm("a check failed before a step");
                bail!("step {k} not sent: {failed}");
            }
            if self.stop.requested.load(Ordering::SeqCst) {
                self.disarm("stopped by the person between steps");
                bail!("step {k} not sent: stopped by the person; arm again to go on");
            }
            self.audit.write(json!({
                "event": "program_sent", "client": client, "preview": preview.digest, "program": k,
                "object": step.object_id(), "sha256": sha256_hex(step.sent_text().as_bytes()),
            }))?;
            let flag = StopFlag(self.stop.requested.clone());
            if let Err(e) = self.backend.execute(step, flag).await {
                self.fail(&format!("step {k}: {e:#}")).await;
                return Err(e.context(format!("step {k}")));
            }
            completed.push(k);
            self.next_program = k + 1;
            self.publish();
            let logged = self
                .audit
                .write(json!({"event": "outcome", "client": client, "program": k, "outcome": "done"}));
            if let Err(e) = logged {
                // Nothing more runs unlogged.
                self.fail(&format!("after step {k}: {e:#}")).await;
                return Err(e.context(format!("after step {k}")));
            }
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

    /// The calibration being touched.
    pub fn calibration_session(&self) -> CalibrationSession {
        let table = self.backend.calibration_table_points();
        let touched: Vec<Option<[f64; 3]>> = (0..table.len())
            .map(|i| self.touched.get(i).copied().flatten())
            .collect();
        let pairs: Vec<([f64; 3], [f64; 3])> = table
            .iter()
            .zip(&touched)
            .filter_map(|(t, r)| r.map(|r| (*t, r)))
            .collect();
        let fit = (pairs.len() >= 3)
            .then(|| super::frames::fit_rigid(&pairs).ok())
            .flatten();
        let points = table
            .iter()
            .zip(&touched)
            .map(|(t, r)| TouchedPoint {
                table_m: *t,
                robot_m: *r,
                residual_m: match (&fit, r) {
                    (Some(f), Some(r)) => {
                        let p = f.to_base(&nalgebra::Point3::from(*t));
                        Some((p - nalgebra::Point3::from(*r)).norm())
                    }
                    _ => None,
                },
            })
            .collect();
        CalibrationSession {
            points,
            max_residual_m: fit.as_ref().map(|f| f.max_residual_m),
            valid: fit.as_ref().is_some_and(super::frames::Calibration::is_valid),
        }
    }

    /// Records where the tool is now as touching marked point `index`. The arm is moved by hand
    /// for this: any token is dropped first.
    pub fn touch(&mut self, index: usize) -> anyhow::Result<CalibrationSession> {
        let n = self.backend.calibration_table_points().len();
        if index >= n {
            bail!("there is no marked point {index}: the config marks {n}");
        }
        self.disarm("a calibration point was touched");
        let at = self.backend.tool_in_robot_m().map_err(anyhow::Error::msg)?;
        self.touched.resize(n, None);
        self.touched[index] = Some(at);
        Ok(self.calibration_session())
    }

    /// Puts the touched calibration in force ([`Self::touched_pairs`]): any preview and token are
    /// void. Returns the (table, robot) pairs.
    pub fn apply_calibration(&mut self) -> anyhow::Result<Vec<([f64; 3], [f64; 3])>> {
        let pairs = self.touched_pairs()?;
        self.backend.set_calibration(&pairs)?;
        self.invalidate("the calibration changed");
        self.audit
            .write(json!({"event": "calibration", "pairs": pairs, "max_residual_m": self.calibration_session().max_residual_m}))?;
        self.touched.clear();
        Ok(pairs)
    }

    /// The touched (table, robot) pairs, when they make a calibration good enough to use (at least
    /// 3 points, largest residual ≤ 5 mm).
    pub fn touched_pairs(&self) -> anyhow::Result<Vec<([f64; 3], [f64; 3])>> {
        let session = self.calibration_session();
        let pairs: Vec<([f64; 3], [f64; 3])> = session
            .points
            .iter()
            .filter_map(|p| p.robot_m.map(|r| (p.table_m, r)))
            .collect();
        if pairs.len() < 3 {
            bail!("touch at least 3 marked points first ({} touched)", pairs.len());
        }
        if !session.valid {
            bail!(
                "the fit's largest residual is {:.1} mm (> 5 mm): touch the points again",
                session.max_residual_m.unwrap_or(f64::NAN) * 1000.0
            );
        }
        Ok(pairs)
    }

    /// Ends the run after a fault: no further step, scene unknown, fresh preview needed.
    async fn fail(&mut self, why: &str) {
        self.armed = None;
        self.preview = None;
        self.fault = Some(why.to_string());
        self.scene_known = false;
        // Best effort: the arm may already be stopped or unreachable.
        let _ = self.backend.halt().await;
        let _ = self.audit.write(json!({"event": "fault", "why": why}));
        self.publish();
    }
}

/// The failed checks in words, `;`-separated (empty when all passed).
fn failed_checks(checks: &[Check]) -> String {
    checks
        .iter()
        .filter(|c| !c.ok)
        .map(|c| format!("{}: {}", c.name, c.detail))
        .collect::<Vec<_>>()
        .join("; ")
}
