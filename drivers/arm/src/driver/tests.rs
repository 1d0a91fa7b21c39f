//! The driver's own rules against a scripted backend that records what it was asked to send: no
//! Stop is ever lost (pressed while a run waits for the lock, while armed and idle, while arming,
//! between steps), every fault ends the run through one path, a stop or halt that is not confirmed
//! is a fault that says the arm may still be moving, and a calibration is put in force exactly as
//! saved and never tilted. Every wait is bounded.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use serde::Serialize;
use srem_plan::{Scene, Workspace};
use srem_robot::ValidatedPlan;
use tokio::sync::Notify;
use tokio::time::{Instant, timeout};

use super::{
    AuditLog, Backend, Check, Driver, Prepared, Reading, RunScope, StepCommon, StepInfo, StopAction, StopFlag,
    StopFuture, SystemClock,
};
use crate::envelope::{BaseEnvelope, EnvelopeSection};
use crate::frames::{Calibration, fit_rigid};

/// Every test ends within this.
const TEST_LIMIT: Duration = Duration::from_secs(20);

#[derive(Debug, Clone, Serialize)]
struct FakeStep {
    common: StepCommon,
    text: String,
}

impl StepInfo for FakeStep {
    fn common(&self) -> &StepCommon {
        &self.common
    }
    fn sent_text(&self) -> &str {
        &self.text
    }
}

/// What the scripted arm was asked and what it answers; shared with the test.
#[derive(Default)]
struct Script {
    /// Steps whose bytes left for the arm, in order.
    sent: Vec<usize>,
    stops: usize,
    halts: usize,
    /// The stop action's answer is an error (the stop was not confirmed).
    stop_unconfirmed: bool,
    /// The halt's answer is an error.
    halt_unconfirmed: bool,
    /// Why the arm must not be armed now (the backend's live fault).
    live_fault: Option<String>,
    /// A check that fails from the given number of sent steps on.
    fail_checks_after: Option<usize>,
    /// What `set_calibration` was given.
    calibrations: Vec<Vec<([f64; 3], [f64; 3])>>,
    /// Where the tool is, robot frame.
    tool_m: [f64; 3],
    tilt_limit_deg: Option<f64>,
    /// Pressed (once) while the next checks are read.
    stop_during_checks: Option<super::StopHandle>,
}

struct ScriptedArm {
    script: Arc<Mutex<Script>>,
    /// A step in flight waits for this (or for Stop).
    step_gate: Arc<Notify>,
    /// Steps block on `step_gate` until released.
    hold_steps: bool,
}

fn lock(s: &Arc<Mutex<Script>>) -> std::sync::MutexGuard<'_, Script> {
    s.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

struct ScriptedStop(Arc<Mutex<Script>>);

impl StopAction for ScriptedStop {
    fn stop(&self) -> StopFuture {
        let script = self.0.clone();
        Box::pin(async move {
            let mut s = lock(&script);
            s.stops += 1;
            if s.stop_unconfirmed {
                return Err(crate::error::ArmError::fault(
                    "the controller still reports PLAYING 1 s after stop",
                ));
            }
            Ok(())
        })
    }
}

const MARKS: [[f64; 3]; 4] = [[0.25, -0.5, 0.0], [0.75, -0.5, 0.0], [0.75, 0.5, 0.0], [0.25, 0.5, 0.0]];

impl Backend for ScriptedArm {
    type Step = FakeStep;

    fn reading(&self, _now: Instant) -> Reading {
        Reading {
            connected: true,
            ..Reading::default()
        }
    }

    fn live_fault(&self, _now: Instant) -> Option<String> {
        lock(&self.script).live_fault.clone()
    }

    async fn checks(&mut self, _after: Option<&FakeStep>, _next: Option<&FakeStep>) -> Vec<Check> {
        let press = lock(&self.script).stop_during_checks.take();
        if let Some(stop) = press {
            stop.stop().await.ok();
        }
        let s = lock(&self.script);
        let ok = s.fail_checks_after.is_none_or(|n| s.sent.len() < n) && s.live_fault.is_none();
        vec![Check {
            name: "arm ready",
            ok,
            detail: if ok {
                "ready".into()
            } else {
                "the arm is not where the last step ended".into()
            },
        }]
    }

    async fn prepare(
        &mut self,
        _plan: &ValidatedPlan,
        _scene: &Scene,
        _from: super::PlanStart,
    ) -> crate::error::Result<Prepared<FakeStep>> {
        let steps = (0..3)
            .map(|index| FakeStep {
                common: StepCommon {
                    index,
                    action_idx: None,
                    object_id: None,
                    path_table_m: vec![[0.5, 0.0, 0.1]],
                    predicted_s: 0.1,
                },
                text: format!("step {index}\n"),
            })
            .collect();
        Ok(Prepared {
            steps,
            calibration_residual_m: 0.0,
        })
    }

    async fn execute(&mut self, step: &FakeStep, stop: StopFlag) -> crate::error::Result<()> {
        lock(&self.script).sent.push(step.common.index);
        if self.hold_steps {
            let deadline = Instant::now() + TEST_LIMIT;
            while Instant::now() < deadline {
                if stop.requested() {
                    return Err(crate::error::ArmError::fault("stopped by the person"));
                }
                if timeout(Duration::from_millis(5), self.step_gate.notified())
                    .await
                    .is_ok()
                {
                    return Ok(());
                }
            }
            return Err(crate::error::ArmError::fault("the test never released the step"));
        }
        Ok(())
    }

    async fn halt(&mut self) -> crate::error::Result<()> {
        let mut s = lock(&self.script);
        s.halts += 1;
        if s.halt_unconfirmed {
            return Err(crate::error::ArmError::fault("the dashboard did not answer `stop`"));
        }
        Ok(())
    }

    fn stop_action(&self) -> Arc<dyn StopAction> {
        Arc::new(ScriptedStop(self.script.clone()))
    }

    fn calibration_table_points(&self) -> Vec<[f64; 3]> {
        MARKS.to_vec()
    }

    fn tool_in_robot_m(&self) -> Result<[f64; 3], String> {
        Ok(lock(&self.script).tool_m)
    }

    fn tip_in_table_for_home(&self) -> crate::error::Result<nalgebra::Isometry3<f64>> {
        let [x, y, z] = lock(&self.script).tool_m;
        Ok(srem_robot::ToolPose {
            tip_m: nalgebra::Point3::new(x, y, z),
            yaw_rad: 0.0,
        }
        .to_isometry())
    }

    fn set_calibration(&mut self, pairs: &[([f64; 3], [f64; 3])]) -> crate::error::Result<()> {
        lock(&self.script).calibrations.push(pairs.to_vec());
        Ok(())
    }

    fn calibration_in_force(&self) -> Result<Calibration, String> {
        fit_rigid(&MARKS.map(|p| (p, p))).map_err(|e| format!("{e:#}"))
    }

    fn envelope(&self) -> Result<BaseEnvelope, String> {
        let section = EnvelopeSection {
            max_table_tilt_deg: lock(&self.script).tilt_limit_deg,
            ..EnvelopeSection::default()
        };
        section.resolve(0.85, 0.12).map_err(|e| format!("{e:#}"))
    }
}

fn plan() -> ValidatedPlan {
    crate::fake::rig::one_move_plan()
}

struct Rig {
    driver: Driver<ScriptedArm>,
    script: Arc<Mutex<Script>>,
    gate: Arc<Notify>,
}

fn rig(hold_steps: bool) -> Rig {
    let script = Arc::new(Mutex::new(Script::default()));
    let gate = Arc::new(Notify::new());
    let backend = ScriptedArm {
        script: script.clone(),
        step_gate: gate.clone(),
        hold_steps,
    };
    let audit = AuditLog::new(std::env::temp_dir().join(format!("srem-driver-test-{}.jsonl", std::process::id())));
    Rig {
        driver: Driver::new(backend, Arc::new(SystemClock), audit),
        script,
        gate,
    }
}

fn scene() -> Scene {
    Scene {
        version: 1,
        workspace: Workspace::default(),
        objects: Vec::new(),
    }
}

/// Previews and arms `client`; returns (digest, token).
async fn armed(rig: &mut Rig, client: &str, run_all: bool) -> (String, String) {
    let preview = rig.driver.preview(&plan(), &scene(), client).await.expect("preview");
    let token = rig
        .driver
        .arm(client, &preview.digest, true, run_all)
        .await
        .expect("arms");
    (preview.digest.clone(), token.token)
}

#[tokio::test]
async fn a_stop_pressed_while_a_run_waits_for_the_driver_is_not_lost() {
    timeout(TEST_LIMIT, async {
        let mut rig = rig(false);
        let (_, token) = armed(&mut rig, "tab-1", true).await;
        let script = rig.script.clone();
        let stop = rig.driver.stop_handle();
        let driver = Arc::new(tokio::sync::Mutex::new(rig.driver));
        // Another tab's status query holds the driver while the run waits for it.
        let held = driver.clone().lock_owned().await;
        let (waiting, waits) = tokio::sync::oneshot::channel();
        let run = tokio::spawn({
            let driver = driver.clone();
            async move {
                let _ = waiting.send(());
                driver.lock().await.run("tab-1", &token, RunScope::All).await
            }
        });
        // The test's runtime has one thread: the run's task tells, then waits in `lock` before
        // this task runs again, so the Stop below is pressed while the run waits.
        waits.await.expect("the run started");
        stop.stop().await.expect("stop confirmed");
        drop(held);
        let result = run.await.expect("joins");
        let err = format!("{:#}", result.expect_err("the run refuses"));
        assert!(err.contains("Stop was pressed after arming"), "{err}");
        assert!(
            lock(&script).sent.is_empty(),
            "nothing was sent: {:?}",
            lock(&script).sent
        );
    })
    .await
    .expect("in time");
}

#[tokio::test]
async fn a_stop_while_armed_and_idle_voids_the_token_at_once() {
    timeout(TEST_LIMIT, async {
        // The server's 5 Hz poll may take the Stop up before the run arrives (the token is then
        // dropped, not merely stale): whichever check notices first, the refusal names the Stop.
        for polls in 0..3 {
            let mut rig = rig(false);
            let (_, token) = armed(&mut rig, "tab-1", false).await;
            let status = rig.driver.status();
            assert_eq!(status.borrow().armed_by.as_deref(), Some("tab-1"));
            rig.driver.stop_handle().stop().await.expect("stop confirmed");
            // The status says so before the driver is next called.
            assert_eq!(status.borrow().armed_by, None, "the Stop ended the arming");
            for _ in 0..polls {
                rig.driver.poll().await;
            }
            let refused = |r: crate::error::Result<super::RunReport>| format!("{:#}", r.expect_err("refused"));
            let err = refused(rig.driver.run("tab-1", &token, RunScope::Step).await);
            assert!(err.contains("Stop was pressed"), "after {polls} polls: {err}");
            assert!(lock(&rig.script).sent.is_empty());
            // Arming again (same preview: nothing moved) works; the old token is still the
            // Stop's, and the new one runs.
            let digest = rig
                .driver
                .preview
                .as_ref()
                .map(|p| p.digest.clone())
                .expect("the preview stays");
            let fresh = rig.driver.arm("tab-1", &digest, true, false).await.expect("re-arms");
            let err = refused(rig.driver.run("tab-1", &token, RunScope::Step).await);
            assert!(err.contains("Stop was pressed"), "re-armed: {err}");
            rig.driver
                .run("tab-1", &fresh.token, RunScope::Step)
                .await
                .expect("runs");
            assert_eq!(lock(&rig.script).sent, vec![0]);
        }
        // A token that was never armed is told so.
        let err = format!(
            "{:#}",
            rig(false)
                .driver
                .run("tab-1", "0123", RunScope::Step)
                .await
                .expect_err("refused")
        );
        assert!(err.contains("not armed"), "{err}");
    })
    .await
    .expect("in time");
}

#[tokio::test]
async fn a_stop_during_a_step_ends_run_all_and_nothing_more_is_sent() {
    timeout(TEST_LIMIT, async {
        let mut rig = rig(true);
        let (_, token) = armed(&mut rig, "tab-1", true).await;
        let stop = rig.driver.stop_handle();
        let script = rig.script.clone();
        let status = rig.driver.status();
        let gate = rig.gate.clone();
        let run = tokio::spawn(async move {
            let r = rig.driver.run("tab-1", &token, RunScope::All).await;
            (r, rig)
        });
        // Let step 0 finish, then stop during step 1.
        while lock(&script).sent.is_empty() {
            tokio::time::sleep(Duration::from_millis(2)).await;
        }
        assert_eq!(status.borrow().running_for.as_deref(), Some("tab-1"));
        gate.notify_one();
        while lock(&script).sent.len() < 2 {
            tokio::time::sleep(Duration::from_millis(2)).await;
        }
        stop.stop().await.expect("stop confirmed");
        let (result, rig) = run.await.expect("joins");
        assert!(result.is_err());
        assert_eq!(lock(&script).sent, vec![0, 1], "step 2 never left");
        let s = rig.driver.status().borrow().clone();
        assert!(!s.scene_known && s.fault.is_some() && s.running_for.is_none(), "{s:?}");
    })
    .await
    .expect("in time");
}

#[tokio::test]
async fn a_stop_pressed_while_arming_voids_that_arming() {
    timeout(TEST_LIMIT, async {
        let mut rig = rig(false);
        let preview = rig.driver.preview(&plan(), &scene(), "tab-1").await.expect("preview");
        let digest = preview.digest.clone();
        // The person presses Stop while the arming reads the arm's checks.
        lock(&rig.script).stop_during_checks = Some(rig.driver.stop_handle());
        let err = format!(
            "{:#}",
            rig.driver.arm("tab-1", &digest, true, false).await.expect_err("void")
        );
        assert!(err.contains("Stop was pressed while arming"), "{err}");
        assert_eq!(rig.driver.status().borrow().armed_by, None);
    })
    .await
    .expect("in time");
}

#[tokio::test]
async fn a_fault_while_armed_ends_the_run_the_scene_unknown_and_a_fresh_preview_needed() {
    timeout(TEST_LIMIT, async {
        let mut rig = rig(false);
        let (digest, token) = armed(&mut rig, "tab-1", false).await;
        lock(&rig.script).live_fault = Some("telemetry is 300 ms old".into());
        rig.driver.poll().await;
        let s = rig.driver.status().borrow().clone();
        assert!(s.armed_by.is_none() && !s.scene_known, "{s:?}");
        assert!(s.fault.as_deref().is_some_and(|f| f.contains("while armed")), "{s:?}");
        assert_eq!(lock(&rig.script).halts, 1, "the arm was halted");
        lock(&rig.script).live_fault = None;
        assert!(rig.driver.run("tab-1", &token, RunScope::Step).await.is_err());
        let err = format!(
            "{:#}",
            rig.driver
                .arm("tab-1", &digest, true, false)
                .await
                .expect_err("no preview")
        );
        assert!(err.contains("preview digest matches: no preview"), "{err}");
        assert!(lock(&rig.script).sent.is_empty());
    })
    .await
    .expect("in time");
}

#[tokio::test]
async fn a_check_failing_between_steps_is_a_fault_not_only_a_disarm() {
    timeout(TEST_LIMIT, async {
        let mut rig = rig(false);
        let (_, token) = armed(&mut rig, "tab-1", true).await;
        lock(&rig.script).fail_checks_after = Some(1);
        let err = format!(
            "{:#}",
            rig.driver.run("tab-1", &token, RunScope::All).await.expect_err("ends")
        );
        assert!(err.contains("step 1 not sent"), "{err}");
        assert_eq!(lock(&rig.script).sent, vec![0]);
        let s = rig.driver.status().borrow().clone();
        assert!(!s.scene_known && s.fault.is_some() && s.n_programs == 0, "{s:?}");
        assert_eq!(lock(&rig.script).halts, 1);
    })
    .await
    .expect("in time");
}

#[tokio::test]
async fn a_stop_not_confirmed_is_a_fault_that_says_the_arm_may_still_be_moving() {
    timeout(TEST_LIMIT, async {
        let mut rig = rig(false);
        let (digest, _) = armed(&mut rig, "tab-1", false).await;
        lock(&rig.script).stop_unconfirmed = true;
        let err = format!("{:#}", rig.driver.stop_handle().stop().await.expect_err("unconfirmed"));
        assert!(err.contains("may still be moving") && err.contains("pendant"), "{err}");
        // The status says so before the driver is next called, and the driver takes it up.
        let status = rig.driver.status();
        assert!(
            status
                .borrow()
                .fault
                .as_deref()
                .is_some_and(|f| f.contains("may still be moving"))
        );
        assert!(rig.driver.arm("tab-1", &digest, true, false).await.is_err());
        let s = status.borrow().clone();
        assert!(!s.scene_known && s.n_programs == 0, "{s:?}");
        assert!(lock(&rig.script).halts >= 1, "the fault halted the arm again");
    })
    .await
    .expect("in time");
}

#[tokio::test]
async fn a_halt_not_confirmed_is_named_in_the_fault() {
    timeout(TEST_LIMIT, async {
        let mut rig = rig(false);
        armed(&mut rig, "tab-1", false).await;
        {
            let mut s = lock(&rig.script);
            s.halt_unconfirmed = true;
            s.live_fault = Some("protective stop".into());
        }
        rig.driver.poll().await;
        let fault = rig.driver.fault().map(str::to_string).unwrap_or_default();
        assert!(
            fault.contains("protective stop") && fault.contains("may still be moving"),
            "{fault}"
        );
    })
    .await
    .expect("in time");
}

/// Touches every marked point with the tool at `robot(mark)`.
fn touch_all(rig: &mut Rig, robot: impl Fn([f64; 3]) -> [f64; 3]) {
    for (i, mark) in MARKS.iter().enumerate() {
        lock(&rig.script).tool_m = robot(*mark);
        rig.driver.touch(i).expect("touched");
    }
}

#[test]
fn a_tilted_touched_calibration_is_refused_unless_the_config_allows_it() {
    let mut rig = rig(false);
    // The table 6° off level about the y axis.
    let tilt = nalgebra::UnitQuaternion::from_euler_angles(0.0, 6f64.to_radians(), 0.0);
    touch_all(&mut rig, |m| (tilt * nalgebra::Point3::from(m)).coords.into());
    let session = rig.driver.calibration_session();
    assert!(!session.valid, "{session:?}");
    let why = session.problem.expect("a reason");
    assert!(why.contains("tilted 6.0°"), "{why}");
    assert!(rig.driver.touched_pairs().is_err());
    let pairs: Vec<_> = MARKS
        .iter()
        .map(|m| (*m, (tilt * nalgebra::Point3::from(*m)).coords.into()))
        .collect();
    assert!(
        rig.driver.apply_calibration(&pairs).is_err(),
        "nor put in force directly"
    );
    assert!(lock(&rig.script).calibrations.is_empty());
    lock(&rig.script).tilt_limit_deg = Some(10.0);
    assert!(
        rig.driver.calibration_session().valid,
        "a config that says the table is tilted takes it"
    );
}

#[test]
fn the_calibration_put_in_force_is_exactly_the_one_saved() {
    let mut rig = rig(false);
    touch_all(&mut rig, |m| [m[0] + 0.01, m[1], m[2]]);
    let saved = rig.driver.touched_pairs().expect("good");
    // Another tab touches a point again between the write and putting it in force.
    lock(&rig.script).tool_m = [0.9, 0.9, 0.0];
    rig.driver.touch(0).expect("touched");
    rig.driver.apply_calibration(&saved).expect("applied");
    assert_eq!(lock(&rig.script).calibrations, vec![saved]);
}
