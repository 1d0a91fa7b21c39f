//! The arm's safety rules, whatever the backend: preview by default, arming only when every check
//! passes and the person confirms, a token bound to the preview and the client that expires in
//! 60 s, one step per call unless "run all" was confirmed, disarm on any change, a fault ends the
//! run (nothing further is sent, the scene is unknown, a fresh preview is needed), and an
//! append-only audit log of every step sent. A [`Backend`] (UR in [`super::ur`], ROS 2 in
//! [`super::ros`]) only turns a validated plan into steps, reads its checks and runs one step.

use std::future::Future;
use std::sync::Arc;
use std::time::Duration;

use serde_json::json;
use sha2::{Digest as _, Sha256};
use srem_plan::Scene;
use srem_robot::ValidatedPlan;
use tokio::sync::watch;
use tokio::time::Instant;

use crate::envelope::BaseEnvelope;
use crate::error::Result;
use crate::frames::Calibration;
use crate::refusal::Refusal;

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

mod audit;
mod calibration;
mod stop;
mod types;

pub use audit::AuditLog;
pub use calibration::{CalibrationSession, TouchedPoint};
pub use stop::{StopAction, StopFlag, StopFuture, StopHandle};
pub use types::{
    ArmStatus, ArmToken, Check, PlanStart, Prepared, Preview, Reading, RunReport, RunScope, StepCommon, StepInfo,
    StepView,
};

use stop::StopState;

#[derive(Debug, Clone)]
struct Armed {
    token: String,
    client: String,
    digest: String,
    expires: Instant,
    run_all: bool,
    /// The Stop epoch it was armed in: any Stop after it voids the token.
    stop_epoch: u64,
}

/// One arm interface: turns validated plans into steps, reads its checks, runs one step.
pub trait Backend: Send + 'static {
    /// What one step sends.
    type Step: StepInfo;
    /// What the status shows of the arm now.
    fn reading(&self, now: Instant) -> Reading;
    /// Why an armed state must end now (stale telemetry, a mode change), if it must.
    fn live_fault(&self, now: Instant) -> Option<String>;
    /// The backend's arming checks; `after` is the step that ran last (`None`: nothing ran),
    /// `next` the step that runs next, if there is a preview.
    fn checks(
        &mut self,
        after: Option<&Self::Step>,
        next: Option<&Self::Step>,
    ) -> impl Future<Output = Vec<Check>> + Send;
    /// The steps of a plan on `scene`; nothing moves. `from`: where the plan starts.
    fn prepare(
        &mut self,
        plan: &ValidatedPlan,
        scene: &Scene,
        from: PlanStart,
    ) -> impl Future<Output = Result<Prepared<Self::Step>>> + Send;
    /// Where the tool tip is now in the table frame, from fresh telemetry, for the way home
    /// ([`srem_robot::move_home_motion`]); a backend without a recorded home refuses, saying why.
    fn tip_in_table_for_home(&self) -> Result<nalgebra::Isometry3<f64>>;
    /// Runs one step to its end, watching telemetry, the deadline and `stop`.
    fn execute(&mut self, step: &Self::Step, stop: StopFlag) -> impl Future<Output = Result<()>> + Send;
    /// After a fault: stop whatever may still run, and confirm it stopped; an error says the arm
    /// may still be moving (what the person must do then).
    fn halt(&mut self) -> impl Future<Output = Result<()>> + Send;
    /// The stop action.
    fn stop_action(&self) -> Arc<dyn StopAction>;
    /// The marked table points of the calibration (from the config), table frame, metres.
    fn calibration_table_points(&self) -> Vec<[f64; 3]>;
    /// Where the tool is now in the robot's frame, from fresh telemetry, metres.
    fn tool_in_robot_m(&self) -> Result<[f64; 3], String>;
    /// Puts a new calibration in force: (table, robot) point pairs, fitted.
    fn set_calibration(&mut self, pairs: &[([f64; 3], [f64; 3])]) -> Result<()>;
    /// The calibration in force, or why there is none.
    fn calibration_in_force(&self) -> Result<Calibration, String>;
    /// The base-frame envelope of the config (its tilt limit judges a calibration).
    fn envelope(&self) -> Result<BaseEnvelope, String>;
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
    /// The last token a Stop voided, kept after it is dropped so that a run with it is told that
    /// the Stop is why, whichever check (the poll, a preview, the run itself) dropped it first.
    voided_by_stop: Option<String>,
    next_program: usize,
    fault: Option<String>,
    scene_known: bool,
    status: watch::Sender<ArmStatus>,
    stop: StopHandle,
    /// The client whose run is sending steps now.
    running_for: Option<String>,
    /// What was touched so far, per marked point.
    touched: Vec<Option<[f64; 3]>>,
}

impl<B: Backend> Driver<B> {
    /// Puts a connected backend under the rules.
    pub fn new(backend: B, clock: Arc<dyn Clock>, audit: AuditLog) -> Driver<B> {
        let (status, _) = watch::channel(ArmStatus::default());
        let stop = StopHandle {
            state: Arc::new(StopState::default()),
            action: backend.stop_action(),
            status: status.clone(),
        };
        let mut d = Driver {
            backend,
            clock,
            audit,
            preview: None,
            preview_client: None,
            armed: None,
            voided_by_stop: None,
            next_program: 0,
            fault: None,
            scene_known: true,
            status,
            stop,
            running_for: None,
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
        let reading = self.backend.reading(now);
        let epoch = self.stop.epoch();
        let armed_by = self
            .armed
            .as_ref()
            .filter(|a| a.expires > now && a.stop_epoch == epoch)
            .map(|a| a.client.clone());
        self.status.send_replace(ArmStatus {
            reading,
            armed_by,
            running_for: self.running_for.clone(),
            // A Stop not confirmed since the driver last looked is a fault already.
            fault: self.fault.clone().or_else(|| self.unconfirmed_stop()),
            scene_known: self.scene_known && self.unconfirmed_stop().is_none(),
            next_program: self.next_program,
            n_programs: self.preview.as_ref().map_or(0, |p| p.programs.len()),
        });
    }

    fn unconfirmed_stop(&self) -> Option<String> {
        self.stop.state.unconfirmed.lock().ok().and_then(|u| u.clone())
    }

    /// Takes up what Stops left while the driver was busy or idle: a Stop whose end was not
    /// confirmed is a fault; any Stop since the arming voids the token.
    async fn take_up_stops(&mut self) {
        let unconfirmed = self.stop.state.unconfirmed.lock().ok().and_then(|mut u| u.take());
        if let Some(why) = unconfirmed {
            self.fail(&why).await;
        }
        if self.armed.as_ref().is_some_and(|a| a.stop_epoch != self.stop.epoch()) {
            self.disarm("stopped by the person");
        }
    }

    /// The preview of a plan on `scene`: the exact steps, path and durations. Any earlier preview
    /// and any token are dropped (a new plan disarms).
    pub async fn preview(
        &mut self,
        plan: &ValidatedPlan,
        scene: &Scene,
        client: &str,
    ) -> Result<Arc<Preview<B::Step>>> {
        self.preview_from(plan, scene, client, PlanStart::Home).await
    }

    /// The preview of the way home from where the arm is now (after a Stop or an unfinished run):
    /// [`srem_robot::move_home_motion`] from the tool's pose, validated like any plan, then the
    /// backend's steps from where the arm is; it is armed and stepped like any preview. It moves
    /// no object, so it leaves the scene as known or unknown as it was. A backend without a
    /// recorded home refuses.
    pub async fn preview_home(&mut self, scene: &Scene, client: &str) -> Result<Arc<Preview<B::Step>>> {
        self.take_up_stops().await;
        let tip = self.backend.tip_in_table_for_home()?;
        let plan = srem_robot::move_home_motion(&tip)?;
        let scene_known = self.scene_known && self.unconfirmed_stop().is_none();
        let preview = self
            .preview_from(&plan, scene, client, PlanStart::WhereTheArmIs)
            .await?;
        self.scene_known = scene_known;
        self.publish();
        Ok(preview)
    }

    async fn preview_from(
        &mut self,
        plan: &ValidatedPlan,
        scene: &Scene,
        client: &str,
        from: PlanStart,
    ) -> Result<Arc<Preview<B::Step>>> {
        self.take_up_stops().await;
        self.disarm("a new preview");
        // A calibration that tilts the table previews nothing, whatever the backend (a residual
        // over 5 mm still previews, for the person to see; it fails the arming).
        let calibration = self
            .backend
            .calibration_in_force()
            .map_err(|why| Refusal::NoCalibration { why })?;
        let envelope = self.backend.envelope().map_err(|why| Refusal::NoEnvelope { why })?;
        if let Some(why) = calibration.tilt_problem(envelope.max_table_tilt_rad) {
            return Err(Refusal::BadCalibration { why }.into());
        }
        self.preview = None;
        self.preview_client = None;
        self.publish();
        let prepared = self.backend.prepare(plan, scene, from).await?;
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

    /// Drops the token, if any; a token armed before the latest Stop is remembered as the Stop's.
    pub fn disarm(&mut self, why: &str) {
        if let Some(a) = self.armed.take() {
            if a.stop_epoch != self.stop.epoch() {
                self.voided_by_stop = Some(a.token.clone());
            }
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

    /// Checks the conditions that end an armed state and acts on them: a Stop (disarms), a token
    /// that expired (disarms), a fault of the arm while armed — stale telemetry, a mode change —
    /// and a Stop not confirmed (each ends the run through [`Self::fail`]); call it often (the
    /// server at 5 Hz).
    pub async fn poll(&mut self) {
        self.take_up_stops().await;
        if let Some(a) = &self.armed {
            let now = self.clock.now();
            if now >= a.expires {
                self.disarm("the token expired");
            } else if let Some(why) = self.backend.live_fault(now) {
                self.fail(&format!("while armed: {why}")).await;
            }
        }
        self.publish();
    }

    /// Every arming check, read now (`digest`: the preview the person saw).
    pub async fn checks(&mut self, digest: Option<&str>) -> Vec<Check> {
        self.take_up_stops().await;
        let (after, next) = match (&self.preview, self.next_program) {
            (Some(p), 0) => (None, p.programs.first()),
            (Some(p), k) => (p.programs.get(k - 1), p.programs.get(k)),
            (None, _) => (None, None),
        };
        let mut out = self.backend.checks(after, next).await;
        let mut check = |name, ok, detail: String| out.push(Check { name, ok, detail });
        check(
            "no fault since the preview",
            self.fault.is_none(),
            self.fault.clone().unwrap_or_else(|| "none".into()),
        );
        let level = self.backend.calibration_in_force().and_then(|c| {
            let envelope = self.backend.envelope()?;
            match c.problem(envelope.max_table_tilt_rad) {
                None => Ok(format!(
                    "table tilted {:.2}° (≤ {:.1}°), marks spanning {:.0} mm",
                    c.tilt_rad.to_degrees(),
                    envelope.max_table_tilt_rad.to_degrees(),
                    c.span_m * 1000.0
                )),
                Some(why) => Err(why),
            }
        });
        check(
            "calibration level and spread",
            level.is_ok(),
            level.unwrap_or_else(|e| e),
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
    pub async fn arm(&mut self, client: &str, digest: &str, cell_clear: bool, run_all: bool) -> Result<ArmToken> {
        self.take_up_stops().await;
        // A Stop pressed while the checks below are read voids this arming too.
        let stop_epoch = self.stop.epoch();
        let now = self.clock.now();
        if let Some(a) = &self.armed
            && a.client != client
            && a.expires > now
        {
            let other = a.client.clone();
            self.disarm(&format!("client {client} asked to arm"));
            return Err(Refusal::OtherClientArmed { other }.into());
        }
        if self.preview.is_some() && self.preview_client.as_deref() != Some(client) {
            return Err(Refusal::OtherClientsPreview.into());
        }
        if !cell_clear {
            return Err(Refusal::CellNotClear.into());
        }
        let failed = failed_checks(&self.checks(Some(digest)).await);
        if !failed.is_empty() {
            self.disarm("a check failed");
            return Err(Refusal::ChecksFailed { failed }.into());
        }
        if self.stop.epoch() != stop_epoch {
            return Err(Refusal::StopWhileArming.into());
        }
        let token = format!("{:016x}{:016x}", rand::random::<u64>(), rand::random::<u64>());
        self.armed = Some(Armed {
            token: token.clone(),
            client: client.to_string(),
            digest: digest.to_string(),
            expires: now + TOKEN_LIFETIME,
            run_all,
            stop_epoch,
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

    /// The token's Stop epoch, when `token` may run `scope` now.
    fn check_token(&mut self, client: &str, token: &str, scope: RunScope) -> Result<u64> {
        // A token a Stop voided names the Stop, even once something else dropped it.
        if self.voided_by_stop.as_deref() == Some(token) {
            return Err(Refusal::StopAfterArming.into());
        }
        let Some(a) = self.armed.clone() else {
            return Err(Refusal::NotArmed.into());
        };
        if a.token != token {
            return Err(Refusal::TokenMismatch.into());
        }
        if a.stop_epoch != self.stop.epoch() {
            self.disarm("stopped by the person");
            return Err(Refusal::StopAfterArming.into());
        }
        if a.client != client {
            self.disarm("another client used the token");
            return Err(Refusal::OtherClientsToken.into());
        }
        if self.clock.now() >= a.expires {
            self.disarm("the token expired");
            return Err(Refusal::TokenExpired.into());
        }
        if self.preview.as_ref().map(|p| &p.digest) != Some(&a.digest) {
            self.disarm("the preview changed");
            return Err(Refusal::PreviewChanged.into());
        }
        if scope == RunScope::All && !a.run_all {
            return Err(Refusal::RunAllNotConfirmed.into());
        }
        Ok(a.stop_epoch)
    }

    /// Runs the next step (or all remaining ones) of the armed preview. A Stop pressed since the
    /// arming — before this call, while it waited for the driver, between steps or during one —
    /// ends it: nothing further is sent.
    pub async fn run(&mut self, client: &str, token: &str, scope: RunScope) -> Result<RunReport> {
        // The token first, so that a refusal names the Stop that voided it.
        let since = self.check_token(client, token, scope);
        self.take_up_stops().await;
        let since = since?;
        let preview = self.preview.clone().ok_or(Refusal::NoPreview)?;
        self.running_for = Some(client.to_string());
        self.publish();
        let report = self.run_steps(client, scope, &preview, since).await;
        self.running_for = None;
        if report.is_ok() && preview.programs.len() == self.next_program {
            self.disarm("the preview has run to its end");
            self.preview = None;
        }
        self.publish();
        report
    }

    async fn run_steps(
        &mut self,
        client: &str,
        scope: RunScope,
        preview: &Preview<B::Step>,
        since: u64,
    ) -> Result<RunReport> {
        let stop = StopFlag {
            state: self.stop.state.clone(),
            since,
        };
        let mut completed = Vec::new();
        loop {
            let k = self.next_program;
            let Some(step) = preview.programs.get(k) else {
                break;
            };
            // Every condition again, right before sending.
            let failed = failed_checks(&self.checks(Some(&preview.digest)).await);
            if stop.requested() || self.armed.is_none() {
                self.disarm("stopped by the person between steps");
                return Err(Refusal::StoppedBeforeStep { step: k }.into());
            }
            if !failed.is_empty() {
                let refusal = Refusal::CheckFailedBeforeStep { step: k, failed };
                self.fail(&refusal.to_string()).await;
                return Err(refusal.into());
            }
            self.audit.write(json!({
                "event": "program_sent", "client": client, "preview": preview.digest, "program": k,
                "object": step.object_id(), "sha256": sha256_hex(step.sent_text().as_bytes()),
            }))?;
            if let Err(e) = self.backend.execute(step, stop.clone()).await {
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
        Ok(RunReport { completed, remaining })
    }

    /// Ends the run after a fault, the one path every fault takes: the token and the preview are
    /// void (a fresh preview is needed), the scene is unknown, and the arm is halted; a halt that
    /// is not confirmed is added to the fault.
    async fn fail(&mut self, why: &str) {
        self.armed = None;
        self.preview = None;
        self.preview_client = None;
        self.scene_known = false;
        let mut fault = why.to_string();
        let unconfirmed = self.stop.state.unconfirmed.lock().ok().and_then(|mut u| u.take());
        if let Some(u) = unconfirmed
            && u != fault
        {
            fault = format!("{fault}; {u}");
        }
        if let Err(e) = self.backend.halt().await {
            fault = format!(
                "{fault}; the halt after it was not confirmed, the arm may still be moving: {e:#} (use the pendant's or the e-stop)"
            );
        }
        self.fault = Some(fault.clone());
        let _ = self.audit.write(json!({"event": "fault", "why": fault}));
        self.publish();
    }

    /// The last fault, if any (cleared by a fresh preview).
    pub fn fault(&self) -> Option<&str> {
        self.fault.as_deref()
    }
}

impl<B: Backend> Driver<B> {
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
        let fitted = (pairs.len() >= 3).then(|| crate::frames::fit_rigid(&pairs));
        let problem = match (&fitted, self.backend.envelope()) {
            (None, _) => Some(format!("touch at least 3 marked points ({} touched)", pairs.len())),
            (Some(Err(e)), _) => Some(format!("{e:#}")),
            (Some(Ok(_)), Err(e)) => Some(e),
            (Some(Ok(f)), Ok(envelope)) => f.problem(envelope.max_table_tilt_rad),
        };
        let fit = fitted.and_then(Result::ok);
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
            tilt_deg: fit.as_ref().map(|f| f.tilt_rad.to_degrees()),
            valid: problem.is_none(),
            problem,
        }
    }

    /// Records where the tool is now as touching marked point `index`. The arm is moved by hand
    /// for this: any token is dropped first.
    pub fn touch(&mut self, index: usize) -> Result<CalibrationSession> {
        let n = self.backend.calibration_table_points().len();
        if index >= n {
            return Err(Refusal::NoMarkedPoint { index, marked: n }.into());
        }
        self.disarm("a calibration point was touched");
        let at = self
            .backend
            .tool_in_robot_m()
            .map_err(|why| Refusal::ToolUnknown { why })?;
        self.touched.resize(n, None);
        self.touched[index] = Some(at);
        Ok(self.calibration_session())
    }

    /// Puts exactly `pairs` in force — the pairs [`Self::touched_pairs`] gave and the caller wrote
    /// to the config file, not the touches as they are now — after checking them as a touched
    /// calibration is checked: any preview and token are void.
    pub fn apply_calibration(&mut self, pairs: &[([f64; 3], [f64; 3])]) -> Result<()> {
        let fit = crate::frames::fit_rigid(pairs)?;
        let envelope = self.backend.envelope().map_err(|why| Refusal::NoEnvelope { why })?;
        if let Some(why) = fit.problem(envelope.max_table_tilt_rad) {
            return Err(Refusal::BadCalibration { why }.into());
        }
        self.backend.set_calibration(pairs)?;
        self.invalidate("the calibration changed");
        self.touched.clear();
        self.audit.write(json!({
            "event": "calibration", "pairs": pairs, "max_residual_m": fit.max_residual_m,
            "tilt_deg": fit.tilt_rad.to_degrees(),
        }))?;
        Ok(())
    }

    /// The touched (table, robot) pairs, when they make a calibration good enough to use (at least
    /// 3 points spanning the table, largest residual ≤ 5 mm, the table level within the config's
    /// tilt).
    pub fn touched_pairs(&self) -> Result<Vec<([f64; 3], [f64; 3])>> {
        let session = self.calibration_session();
        if let Some(why) = session.problem {
            return Err(Refusal::BadCalibration { why }.into());
        }
        Ok(session
            .points
            .iter()
            .filter_map(|p| p.robot_m.map(|r| (p.table_m, r)))
            .collect())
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

#[cfg(test)]
mod tests;
