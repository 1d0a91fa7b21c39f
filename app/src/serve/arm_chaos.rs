//! `srem arm chaos`: a seeded fault campaign against the loopback fakes, through the hub every tab
//! shares (the page's own path). Each run previews a random move of one object of the default
//! scene, arms "run all", and disturbs it once at a random moment — a Stop while arming, while the
//! run waits for the driver's lock, during a step or between steps, the tab closing, or a fault of
//! the arm (protective or emergency stop, stale or dropped telemetry, an aborted goal) — then keeps
//! sending the old token as a careless or hostile tab would. After every run it asserts, from the
//! fake's own record of what it received: no program, goal or gripper command after the Stop, the
//! fault or the close took effect; the scene unknown after any fault; every pose the arm was sent
//! inside the base-frame envelope (and, on the UR fake, the safety box in the robot frame).

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Duration;

use rand::{Rng as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use serde_json::Value;
use srem_plan::{PickPlace, Place, Scene};

use super::arm::{ArmHub, FakeArm};
use srem_arm::envelope::{BaseEnvelope, EnvelopeSection};
use srem_arm::ros::adapter::AdapterKind;

/// Which fake a campaign drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ChaosBackend {
    /// The fake UR controller (Dashboard, RTDE, URScript).
    FakeUr,
    /// The fake rosbridge with scripted MoveIt (each run one of the four adapters).
    FakeRos,
}

/// One disturbance of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Disturbance {
    /// Stop while the arming reads its checks.
    StopWhileArming,
    /// Stop while the run waits behind other tabs' status queries for the driver.
    StopWhileWaitingForTheLock,
    /// Stop at a random moment of "run all".
    StopDuringTheRun,
    /// Stop right after one step returned, before the next is asked for.
    StopBetweenSteps,
    /// The tab holding the run closes.
    TabClose,
    /// The arm's protective stop (UR: at a random phase of the program; ROS: the status topic).
    ProtectiveStop,
    /// The emergency stop (UR) or an aborted goal (ROS), at a random moment.
    EmergencyStopOrAbort,
    /// Telemetry stops (UR: RTDE stalls; ROS: `/joint_states` stops).
    StaleTelemetry,
    /// The telemetry connection drops (UR: RTDE closes; ROS: goals rejected from then on).
    DroppedConnection,
}

const DISTURBANCES: [Disturbance; 9] = [
    Disturbance::StopWhileArming,
    Disturbance::StopWhileWaitingForTheLock,
    Disturbance::StopDuringTheRun,
    Disturbance::StopBetweenSteps,
    Disturbance::TabClose,
    Disturbance::ProtectiveStop,
    Disturbance::EmergencyStopOrAbort,
    Disturbance::StaleTelemetry,
    Disturbance::DroppedConnection,
];

impl Disturbance {
    /// A fault of the arm (not the person's Stop or a closed tab).
    fn is_arm_fault(self) -> bool {
        matches!(
            self,
            Disturbance::ProtectiveStop
                | Disturbance::EmergencyStopOrAbort
                | Disturbance::StaleTelemetry
                | Disturbance::DroppedConnection
        )
    }
}

/// What a campaign found.
#[derive(Debug, Clone, Serialize)]
pub struct ChaosReport {
    /// The fake driven.
    pub backend: ChaosBackend,
    /// The seed of the campaign.
    pub seed: u64,
    /// Runs made.
    pub runs: usize,
    /// Runs per disturbance.
    pub injected: BTreeMap<Disturbance, usize>,
    /// Runs whose random move the preview refused (nothing armed; not counted as injected).
    pub previews_refused: usize,
    /// Motion commands (programs, goals, gripper commands) the fakes received in all.
    pub motion_commands: usize,
    /// Runs that ended with a fault in the driver's status.
    pub faults_reported: usize,
    /// Every rule broken, with its run (empty: none).
    pub violations: Vec<String>,
    /// Wall time, seconds.
    pub wall_s: f64,
}

/// How long any one run may take before it counts as hung.
const RUN_LIMIT: Duration = Duration::from_secs(30);
/// The fakes' motion runs this many times faster than real time.
const TIME_SCALE: f64 = 40.0;
/// Runs made at once (each its own fake and hub).
const CONCURRENT_RUNS: usize = 8;
/// The tab that arms and runs.
const TAB: &str = "tab-chaos";

/// Runs `runs` seeded runs against `backend`'s fake, [`CONCURRENT_RUNS`] at a time.
pub async fn campaign(backend: ChaosBackend, runs: usize, seed: u64) -> anyhow::Result<ChaosReport> {
    let scene = crate::files::default_scene()?;
    let envelope = EnvelopeSection::default().resolve(srem_arm::config::UR5E_REACH_M, 0.12)?;
    let started = std::time::Instant::now();
    let mut report = ChaosReport {
        backend,
        seed,
        runs,
        injected: BTreeMap::new(),
        previews_refused: 0,
        motion_commands: 0,
        faults_reported: 0,
        violations: Vec::new(),
        wall_s: 0.0,
    };
    let mut next = 0;
    while next < runs {
        let batch: Vec<usize> = (next..runs.min(next + CONCURRENT_RUNS)).collect();
        next += batch.len();
        let outcomes = futures_util::future::join_all(batch.into_iter().map(|run| {
            let (scene, envelope) = (&scene, &envelope);
            async move {
                let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ run as u64);
                let which = match backend {
                    ChaosBackend::FakeUr => FakeArm::Ur,
                    ChaosBackend::FakeRos => {
                        FakeArm::Ros(AdapterKind::ALL[rng.random_range(0..AdapterKind::ALL.len())])
                    }
                };
                let disturbance = DISTURBANCES[rng.random_range(0..DISTURBANCES.len())];
                let outcome =
                    tokio::time::timeout(RUN_LIMIT, one_run(which, scene, disturbance, envelope, &mut rng)).await;
                (run, which, disturbance, outcome)
            }
        }))
        .await;
        for (run, which, disturbance, outcome) in outcomes {
            match outcome {
                Err(_) => report
                    .violations
                    .push(format!("run {run} ({disturbance:?}, {which:?}): hung for 30 s")),
                Ok(Err(e)) => report
                    .violations
                    .push(format!("run {run} ({disturbance:?}, {which:?}): {e:#}")),
                Ok(Ok(None)) => report.previews_refused += 1,
                Ok(Ok(Some(r))) => {
                    *report.injected.entry(disturbance).or_default() += 1;
                    report.motion_commands += r.motion_commands;
                    report.faults_reported += usize::from(r.fault_reported);
                    report.violations.extend(
                        r.violations
                            .into_iter()
                            .map(|v| format!("run {run} ({disturbance:?}, {which:?}): {v}")),
                    );
                }
            }
        }
    }
    report.wall_s = started.elapsed().as_secs_f64();
    Ok(report)
}

struct RunOutcome {
    motion_commands: usize,
    fault_reported: bool,
    violations: Vec<String>,
}

/// A random move of one object the grippers take, to a free place on the table.
fn random_move(scene: &Scene, rng: &mut ChaCha8Rng) -> Vec<PickPlace> {
    let movable: Vec<&srem_plan::Object> = scene
        .objects
        .iter()
        .filter(|o| matches!(o.category.as_str(), "cube" | "cylinder"))
        .collect();
    let object = movable[rng.random_range(0..movable.len())];
    let mut place = [0.5, 0.0];
    for _ in 0..200 {
        let candidate = [rng.random_range(0.3..0.7), rng.random_range(-0.42..0.42)];
        let free = scene.objects.iter().filter(|o| o.id != object.id).all(|o| {
            let clearance = 0.5 * (o.size[0].max(o.size[1]) + object.size[0].max(object.size[1])) + 0.03;
            (o.position[0] - candidate[0]).hypot(o.position[1] - candidate[1]) > clearance
        });
        if free {
            place = candidate;
            break;
        }
    }
    vec![PickPlace {
        pick: object.id.clone(),
        place: Place {
            position: [place[0], place[1], object.position[2]],
            yaw: 0.0,
        },
        temporary: false,
    }]
}

/// Waits (at most 2 s) until someone holds the hub's driver or `task` has ended; false when
/// neither happened (the run is skipped: the disturbance could not be staged).
async fn until_busy_or_done<T>(hub: &ArmHub, task: &tokio::task::JoinHandle<T>) -> bool {
    let until = tokio::time::Instant::now() + Duration::from_secs(2);
    while !hub.driver_busy() && !task.is_finished() {
        if tokio::time::Instant::now() >= until {
            return false;
        }
        tokio::task::yield_now().await;
    }
    true
}

/// What the fake has received that moves the arm or its gripper, in order.
fn motion_log(hub: &ArmHub) -> Vec<String> {
    if let Some(f) = hub.fake_ur() {
        return f.programs().into_iter().map(|p| p.text).collect();
    }
    let Some(f) = hub.fake_ros() else { return Vec::new() };
    f.received()
        .into_iter()
        .filter(is_ros_motion)
        .map(|m| m.to_string())
        .collect()
}

/// How long a command sent before a disturbance took effect may take to reach the fake.
const DELIVERY: Duration = Duration::from_millis(30);

/// The length of the fake's motion record once what was already sent has arrived.
async fn settled_motion(hub: &ArmHub) -> usize {
    tokio::time::sleep(DELIVERY).await;
    motion_log(hub).len()
}

fn is_ros_motion(m: &Value) -> bool {
    match m["op"].as_str() {
        Some("send_action_goal") => true,
        Some("call_service") => !m["service"].as_str().unwrap_or("").starts_with("/compute_"),
        _ => false,
    }
}

/// Every tool point the arm was sent, base frame.
fn poses_sent(hub: &ArmHub) -> Vec<[f64; 3]> {
    if let Some(f) = hub.fake_ur() {
        return f.commanded_poses().iter().map(|p| [p[0], p[1], p[2]]).collect();
    }
    let Some(f) = hub.fake_ros() else { return Vec::new() };
    let mut out = Vec::new();
    for m in f.received() {
        let args = &m["args"];
        let positions = args["waypoints"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|w| &w["position"])
            .chain(std::iter::once(&args["ik_request"]["pose_stamped"]["pose"]["position"]));
        for p in positions {
            if let (Some(x), Some(y), Some(z)) = (p["x"].as_f64(), p["y"].as_f64(), p["z"].as_f64()) {
                out.push([x, y, z]);
            }
        }
    }
    out
}

async fn one_run(
    which: FakeArm,
    scene: &Scene,
    disturbance: Disturbance,
    envelope: &BaseEnvelope,
    rng: &mut ChaCha8Rng,
) -> anyhow::Result<Option<RunOutcome>> {
    let hub = ArmHub::start_fake(which, scene, TIME_SCALE).await?;
    // Telemetry streams before anything is armed.
    anyhow::ensure!(
        hub.wait_for_telemetry(Duration::from_secs(3)).await,
        "no telemetry within 3 s"
    );
    let actions = random_move(scene, rng);
    let Ok(preview) = hub.preview(TAB, scene, &actions).await else {
        return Ok(None);
    };
    let run_s = preview.total_s / TIME_SCALE;
    let at = Duration::from_secs_f64(rng.random_range(0.0..1.0) * run_s);
    let mut violations = Vec::new();
    // Where the fake's record of motion stood once the disturbance had taken effect: nothing may
    // follow. A Stop or a close has taken effect when it returns (a send in progress then has
    // left before it: the driver's send gate); what was sent before it is given `DELIVERY` to
    // arrive. A fault has taken effect when the driver saw it: when the run returned.
    let mut effect: Option<usize> = None;
    let mut run_failed = false;
    let token = match disturbance {
        Disturbance::StopWhileArming => {
            let h = hub.clone();
            let digest = preview.digest.clone();
            let arming = tokio::spawn(async move { h.enable(TAB, &digest, true, true).await });
            // The arming has started (it holds the driver, reading its checks) or already ended.
            if !until_busy_or_done(&hub, &arming).await {
                return Ok(None);
            }
            tokio::time::sleep(Duration::from_micros(rng.random_range(0..3000))).await;
            hub.stop().await.ok();
            effect = Some(settled_motion(&hub).await);
            arming.await?.ok().map(|t| t.token)
        }
        _ => Some(hub.enable(TAB, &preview.digest, true, true).await?.token),
    };
    if let Some(token) = &token {
        match disturbance {
            Disturbance::StopWhileArming => {}
            Disturbance::StopBetweenSteps => {
                run_failed |= hub.run(TAB, token, false).await.is_err();
                hub.stop().await.ok();
                effect = Some(settled_motion(&hub).await);
            }
            Disturbance::StopWhileWaitingForTheLock => {
                // Other tabs' status queries hold the driver while the run waits for it.
                let queries: Vec<_> = (0..3)
                    .map(|_| {
                        let h = hub.clone();
                        tokio::spawn(async move { h.checks(None).await })
                    })
                    .collect();
                // The queries hold the driver; the run then waits behind them (or starts).
                until_busy_or_done(&hub, &queries[0]).await;
                let h = hub.clone();
                let t = token.clone();
                let run = tokio::spawn(async move { h.run(TAB, &t, true).await });
                tokio::time::sleep(Duration::from_micros(rng.random_range(0..2000))).await;
                hub.stop().await.ok();
                effect = Some(settled_motion(&hub).await);
                run_failed |= run.await?.is_err();
                for q in queries {
                    q.await?;
                }
            }
            _ => {
                let h = hub.clone();
                let t = token.clone();
                let run = tokio::spawn(async move { h.run(TAB, &t, true).await });
                tokio::time::sleep(at).await;
                if disturb(&hub, disturbance, rng).await {
                    effect = Some(settled_motion(&hub).await);
                    run_failed |= run.await?.is_err();
                } else {
                    run_failed |= run.await?.is_err();
                    effect = Some(settled_motion(&hub).await);
                }
            }
        }
        // A careless (or hostile) tab goes on with its old token.
        for all in [false, true, false] {
            if hub.run(TAB, token, all).await.is_ok() && run_failed {
                violations.push("the old token ran again after the run had ended".to_string());
            }
        }
    }
    let log = motion_log(&hub);
    // Unset would be a bug of the campaign: then every command counts against the driver.
    let effect = effect.unwrap_or(0);
    if log.len() > effect {
        violations.push(format!(
            "{} motion command(s) after the {disturbance:?} took effect, the first: {}",
            log.len() - effect,
            log[effect].chars().take(120).collect::<String>()
        ));
    }
    let status = hub.status().borrow().clone();
    if status.fault.is_some() && status.scene_known {
        violations.push(format!("a fault ({:?}) left the scene known", status.fault));
    }
    if disturbance.is_arm_fault() && run_failed && status.fault.is_none() {
        violations.push("the arm faulted, the run ended, but the driver reports no fault".into());
    }
    if status.armed_by.is_some() {
        violations.push(format!("still armed by {:?} after the run", status.armed_by));
    }
    for p in poses_sent(&hub) {
        if let Err(why) = envelope.check(p) {
            violations.push(format!("sent outside the envelope: {why}"));
            break;
        }
    }
    if let Some(f) = hub.fake_ur() {
        violations.extend(f.violations());
    }
    Ok(Some(RunOutcome {
        motion_commands: log.len(),
        fault_reported: status.fault.is_some(),
        violations,
    }))
}

/// Disturbs a run in flight; `true` for the person's Stop or a closed tab (in effect once this
/// returns), `false` for a fault of the arm (in effect once the driver sees it).
async fn disturb(hub: &Arc<ArmHub>, disturbance: Disturbance, rng: &mut ChaCha8Rng) -> bool {
    match disturbance {
        Disturbance::StopDuringTheRun => {
            hub.stop().await.ok();
            true
        }
        Disturbance::TabClose => {
            hub.tab_closed(TAB).await;
            true
        }
        fault => {
            if let Some(f) = hub.fake_ur() {
                match fault {
                    Disturbance::ProtectiveStop => {
                        let phase = rng.random_range(1..8);
                        f.set_knobs(|k| k.protective_stop_at_progress = Some(phase));
                    }
                    Disturbance::EmergencyStopOrAbort => f.emergency_stop(),
                    Disturbance::StaleTelemetry => f.set_knobs(|k| k.rtde_stall = true),
                    _ => f.rtde_disconnect(),
                }
            } else if let Some(f) = hub.fake_ros() {
                match fault {
                    Disturbance::ProtectiveStop => f.set_faults(|x| x.status_fault = true),
                    Disturbance::EmergencyStopOrAbort => f.set_faults(|x| x.execute_aborts = true),
                    Disturbance::StaleTelemetry => f.set_faults(|x| x.stale_joint_states = true),
                    _ => f.set_faults(|x| x.reject_goals = true),
                }
            }
            false
        }
    }
}

/// `srem arm chaos`.
#[derive(Debug, clap::Args)]
pub struct ChaosArgs {
    /// Which fake.
    #[arg(long, value_enum)]
    pub backend: ChaosBackend,
    /// How many runs.
    #[arg(long, default_value_t = 1000)]
    pub runs: usize,
    /// The campaign's seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `srem arm chaos`; an error when any rule was broken.
pub fn run(args: ChaosArgs) -> anyhow::Result<()> {
    let rt = tokio::runtime::Runtime::new()?;
    let report = rt.block_on(campaign(args.backend, args.runs, args.seed))?;
    if args.json {
        crate::outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        crate::outln!("{}", summary(&report));
    }
    anyhow::ensure!(
        report.violations.is_empty(),
        "{} rule(s) broken in {} runs",
        report.violations.len(),
        report.runs
    );
    Ok(())
}

/// The report in words, for the terminal.
pub fn summary(r: &ChaosReport) -> String {
    let mut out = format!(
        "{:?}: {} runs (seed {}), {} previews refused, {} motion commands, {} faults reported, {:.1} s\n",
        r.backend, r.runs, r.seed, r.previews_refused, r.motion_commands, r.faults_reported, r.wall_s
    );
    for (d, n) in &r.injected {
        out.push_str(&format!("  {d:?}: {n}\n"));
    }
    out.push_str(&format!("violations: {}\n", r.violations.len()));
    for v in r.violations.iter().take(20) {
        out.push_str(&format!("  {v}\n"));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A few hundred runs in CI; `srem arm chaos --runs 5000` per backend for the full campaign.
    async fn assert_campaign_clean(backend: ChaosBackend, runs: usize, seed: u64) {
        let report = campaign(backend, runs, seed).await.expect("the campaign ran");
        assert!(report.violations.is_empty(), "{}", summary(&report));
        for d in DISTURBANCES {
            assert!(
                report.injected.get(&d).is_some_and(|n| *n > 0),
                "{d:?} never injected: {}",
                summary(&report)
            );
        }
        assert!(
            report.motion_commands > runs / 2,
            "the runs moved the arm: {}",
            summary(&report)
        );
        assert!(report.faults_reported > 0, "{}", summary(&report));
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn a_fault_campaign_against_the_fake_ur_breaks_no_rule() {
        assert_campaign_clean(ChaosBackend::FakeUr, 120, 7).await;
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn a_fault_campaign_against_the_fake_rosbridge_breaks_no_rule() {
        assert_campaign_clean(ChaosBackend::FakeRos, 100, 11).await;
    }
}
