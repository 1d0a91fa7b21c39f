//! The workbench's real arm (`srem serve --arm arm.toml`, or `--arm fake` / `--arm fake-ros` for
//! the loopback fakes): one driver, UR or ROS 2, that every tab shares, under the driver's own rules (preview → arm
//! with a token bound to that preview and tab → run one step or all; Stop always; disarm on any
//! change). A tab can only preview its own last plan of its current scene: nothing it sends names
//! a host, a port, a limit or a pose.

use std::sync::Arc;
use std::time::Duration;

use serde::Serialize;
use srem_plan::Scene;
use tokio::sync::{Mutex, watch};

use anyhow::Context as _;
use srem_arm::AnyDriver;
use srem_arm::config::{ArmConfig, loopback_config_text};
use srem_arm::driver::{
    ArmStatus, ArmToken, CalibrationSession, Check, Preview, RunReport, RunScope, StepView, StopHandle, SystemClock,
};
use srem_arm::fake::ros::{FakeRos, FakeRosConfig};
use srem_arm::fake::{FakeUr, FakeUrConfig};
use srem_arm::ros::adapter::AdapterKind;
use srem_arm::ros::backend::RosDriver;
use srem_arm::ros::config::{RosConfig, loopback_ros_config_text};
use srem_arm::ur::UrDriver;

/// How often the driver is polled for the conditions that end an armed state.
const POLL_PERIOD: Duration = Duration::from_millis(200);

/// What the page is told of the arm in `welcome`.
#[derive(Debug, Clone, Serialize)]
pub struct ArmInfo {
    /// `fake` (the loopback fake UR controller), `fake-ros` (the loopback fake rosbridge), `ur`
    /// or `ros` (a configured arm).
    pub kind: &'static str,
    /// What it is, in words, for the panel's heading.
    pub description: String,
}

impl std::fmt::Debug for ArmHub {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ArmHub")
            .field("kind", &self.kind)
            .finish_non_exhaustive()
    }
}

/// Which loopback fake [`ArmHub::start_fake`] starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FakeArm {
    /// The fake UR controller.
    Ur,
    /// The fake rosbridge with scripted MoveIt, for an adapter.
    Ros(AdapterKind),
}

/// A fake serving while the hub lives.
enum Fake {
    Ur(FakeUr),
    Ros(FakeRos),
}

/// The arm every tab shares.
pub struct ArmHub {
    driver: Mutex<AnyDriver>,
    /// Tabs whose scene or plan changed, with why: applied (their preview and token void) by the
    /// next holder of the driver before anything else, so a tab's later request never sees the
    /// preview its own change voided, whichever task reaches the driver first.
    invalidated: std::sync::Mutex<Vec<(String, String)>>,
    status: watch::Receiver<ArmStatus>,
    stop: StopHandle,
    kind: &'static str,
    description: String,
    /// The config file, for saving a new calibration (none for a fake).
    config_path: Option<std::path::PathBuf>,
    /// The fake controller or bridge, while it serves (`--arm fake`, `--arm fake-ros`).
    fake: Option<Fake>,
}

/// Calibration points of a fake whose robot frame is the table frame.
fn identity_points() -> Vec<([f64; 3], [f64; 3])> {
    let corners = [[0.25, -0.5, 0.0], [0.75, -0.5, 0.0], [0.75, 0.5, 0.0], [0.25, 0.5, 0.0]];
    corners.into_iter().map(|p| (p, p)).collect()
}

fn fake_audit_log() -> std::path::PathBuf {
    std::env::temp_dir().join(format!("srem-fake-arm-audit-{}.jsonl", std::process::id()))
}

impl ArmHub {
    /// Connects the arm `spec` names: `fake` starts the fake UR controller on loopback with
    /// `scene` on its table (calibrated as the table frame), `fake-ros` (or `fake-ros:fr3`,
    /// `:xarm`, `:generic`; `:ur` by default) the fake rosbridge with scripted MoveIt, anything
    /// else is an `arm.toml` path (a UR arm, or a ROS 2 arm when it has a `[ros]` table). Call
    /// inside the runtime; it spawns the 5 Hz poll.
    pub async fn start(spec: &str, scene: &Scene) -> anyhow::Result<Arc<ArmHub>> {
        if spec == "fake" {
            return ArmHub::start_fake(FakeArm::Ur, scene, 1.0).await;
        }
        if let Some(rest) = spec.strip_prefix("fake-ros") {
            let adapter = match rest
                .strip_prefix(':')
                .unwrap_or(if rest.is_empty() { "ur" } else { rest })
            {
                "ur" => AdapterKind::Ur,
                "fr3" => AdapterKind::Fr3,
                "xarm" => AdapterKind::Xarm,
                "generic" => AdapterKind::Generic,
                other => anyhow::bail!("--arm fake-ros:{other}: the adapters are ur, fr3, xarm and generic"),
            };
            return ArmHub::start_fake(FakeArm::Ros(adapter), scene, 1.0).await;
        }
        let gap = srem_robot::MotionSettings::default().approach_gap_m;
        let clock = Arc::new(SystemClock);
        let path = Some(std::path::PathBuf::from(spec));
        let config = srem_arm::load_config(std::path::Path::new(spec))?;
        let (kind, description) = match &config {
            srem_arm::AnyConfig::Ur(_) => ("ur", "a Universal Robots arm".to_string()),
            srem_arm::AnyConfig::Ros(c) => (
                "ros",
                format!(
                    "a ROS 2 arm through rosbridge and MoveIt ({} adapter)",
                    c.ros.adapter.name()
                ),
            ),
        };
        let d = AnyDriver::connect(config, clock, gap).await?;
        Ok(ArmHub::assemble(d, kind, description, path, None))
    }

    /// Starts a loopback fake of `which` with `scene` on its table (calibrated as the table frame),
    /// its motion `time_scale` times faster than real time, and connects the hub to it.
    pub async fn start_fake(which: FakeArm, scene: &Scene, time_scale: f64) -> anyhow::Result<Arc<ArmHub>> {
        let gap = srem_robot::MotionSettings::default().approach_gap_m;
        let clock = Arc::new(SystemClock);
        let identity = nalgebra::Isometry3::identity();
        Ok(match which {
            FakeArm::Ur => {
                let mut config = FakeUrConfig::loopback(scene.clone(), identity);
                config.knobs.time_scale = time_scale;
                let fake = FakeUr::start(config).await?;
                let text = loopback_config_text(
                    fake.ports,
                    &identity_points(),
                    srem_robot::HOME_JOINTS,
                    &fake_audit_log(),
                );
                let d = UrDriver::connect(ArmConfig::parse(&text)?, clock, gap).await?;
                let description = "the loopback fake UR controller".to_string();
                ArmHub::assemble(d.into(), "fake", description, None, Some(Fake::Ur(fake)))
            }
            FakeArm::Ros(adapter) => {
                let mut config = FakeRosConfig::loopback(adapter, scene.clone(), identity);
                config.time_scale = time_scale;
                // Faster motion, faster joint states (10 Hz in real time, at most 100 Hz).
                config.joint_state_period = config
                    .joint_state_period
                    .div_f64(time_scale.max(1.0))
                    .max(Duration::from_millis(10));
                let fake = FakeRos::start(config).await?;
                let text = loopback_ros_config_text(fake.port, adapter, &identity_points(), &fake_audit_log());
                let d = RosDriver::connect_ros(RosConfig::parse(&text)?, clock, gap).await?;
                let description = format!(
                    "the loopback fake rosbridge with scripted MoveIt ({} adapter)",
                    adapter.name()
                );
                ArmHub::assemble(d.into(), "fake-ros", description, None, Some(Fake::Ros(fake)))
            }
        })
    }

    /// The hub of a connected driver; spawns the 5 Hz poll.
    fn assemble(
        driver: AnyDriver,
        kind: &'static str,
        description: String,
        config_path: Option<std::path::PathBuf>,
        fake: Option<Fake>,
    ) -> Arc<ArmHub> {
        let (status, stop) = (driver.status(), driver.stop_handle());
        let hub = Arc::new(ArmHub {
            driver: Mutex::new(driver),
            invalidated: std::sync::Mutex::new(Vec::new()),
            status,
            stop,
            kind,
            description,
            config_path,
            fake,
        });
        let weak = Arc::downgrade(&hub);
        tokio::spawn(async move {
            while let Some(hub) = weak.upgrade() {
                // A run holds the driver; the poll waits for it rather than race it.
                hub.driver().await.poll().await;
                drop(hub);
                tokio::time::sleep(POLL_PERIOD).await;
            }
        });
        hub
    }

    /// The driver, once every invalidation asked before is applied.
    async fn driver(&self) -> tokio::sync::MutexGuard<'_, AnyDriver> {
        let mut d = self.driver.lock().await;
        let invalidated = std::mem::take(
            &mut *self
                .invalidated
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner),
        );
        for (client, why) in invalidated {
            let armed_by_client = self.status.borrow().armed_by.as_deref() == Some(client.as_str());
            if d.preview_client() == Some(client.as_str()) || armed_by_client {
                d.invalidate(&why);
            }
        }
        d
    }

    /// Tab `client`'s scene or plan changed: its preview and token are void for every request
    /// after this call (applied when one next holds the driver; [`Self::invalidate_for`] waits
    /// for that).
    pub fn invalidate_soon(&self, client: &str, why: &str) {
        self.invalidated
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .push((client.to_string(), why.to_string()));
    }

    /// Whether someone holds the driver now (a preview, an arming, a run, a status query).
    pub fn driver_busy(&self) -> bool {
        self.driver.try_lock().is_err()
    }

    /// Waits (at most `limit`) until the arm's telemetry streams; whether it does.
    pub async fn wait_for_telemetry(&self, limit: Duration) -> bool {
        let until = tokio::time::Instant::now() + limit;
        loop {
            self.driver().await.poll().await;
            if self.status.borrow().reading.connected {
                return true;
            }
            if tokio::time::Instant::now() >= until {
                return false;
            }
            tokio::time::sleep(Duration::from_millis(5)).await;
        }
    }

    /// The fake UR controller this hub drives, if it drives one.
    pub fn fake_ur(&self) -> Option<&FakeUr> {
        match &self.fake {
            Some(Fake::Ur(f)) => Some(f),
            _ => None,
        }
    }

    /// The fake rosbridge this hub drives, if it drives one.
    pub fn fake_ros(&self) -> Option<&FakeRos> {
        match &self.fake {
            Some(Fake::Ros(f)) => Some(f),
            _ => None,
        }
    }

    /// What `welcome` says of the arm.
    pub fn info(&self) -> ArmInfo {
        ArmInfo {
            kind: self.kind,
            description: self.description.clone(),
        }
    }

    /// The live status.
    pub fn status(&self) -> watch::Receiver<ArmStatus> {
        self.status.clone()
    }

    /// Every arming check, read now, for the preview with `digest`.
    pub async fn checks(&self, digest: Option<&str>) -> Vec<Check> {
        self.driver().await.checks(digest).await
    }

    /// The preview for tab `client` of a plan's `actions` in `scene`: the robot model's validated
    /// motion, then the driver's programs. Nothing moves.
    pub async fn preview(
        &self,
        client: &str,
        scene: &Scene,
        actions: &[srem_plan::PickPlace],
    ) -> anyhow::Result<Preview<StepView>> {
        Ok(self.driver().await.preview_actions(scene, actions, client).await?)
    }

    /// The preview for tab `client` of the way home from where the arm is: the robot model's
    /// validated motion from the tool's pose to the recorded home, then the driver's steps. A
    /// backend without a recorded home (ROS 2) refuses, saying what to do. Nothing moves.
    pub async fn preview_home(&self, client: &str, scene: &Scene) -> anyhow::Result<Preview<StepView>> {
        Ok(self.driver().await.preview_home(scene, client).await?)
    }

    /// Arms tab `client` for the preview with `digest`.
    pub async fn enable(
        &self,
        client: &str,
        digest: &str,
        cell_clear: bool,
        run_all: bool,
    ) -> anyhow::Result<ArmToken> {
        Ok(self.driver().await.arm(client, digest, cell_clear, run_all).await?)
    }

    /// Runs the next program (or all) with `token`; with the fake, the scene its table now holds.
    pub async fn run(&self, client: &str, token: &str, all: bool) -> anyhow::Result<(RunReport, Option<Scene>)> {
        let scope = if all { RunScope::All } else { RunScope::Step };
        let report = self.driver().await.run(client, token, scope).await?;
        let scene = match &self.fake {
            Some(Fake::Ur(f)) => Some(f.scene()),
            Some(Fake::Ros(f)) => Some(f.scene()),
            None => None,
        };
        Ok((report, scene))
    }

    /// Stops what runs (UR: a Dashboard `stop`; ROS 2: the goal in flight cancelled), not an
    /// emergency stop; never waits for the driver.
    pub async fn stop(&self) -> anyhow::Result<()> {
        Ok(self.stop.stop().await?)
    }

    /// The calibration being touched.
    pub async fn calibration(&self) -> CalibrationSession {
        self.driver().await.calibration_session()
    }

    /// Records where the tool is as touching marked point `index`.
    pub async fn touch(&self, index: usize) -> anyhow::Result<CalibrationSession> {
        Ok(self.driver().await.touch(index)?)
    }

    /// Puts the touched calibration in force and writes it to the config file (a fake has none:
    /// it stays in memory). Returns what is in force and where it went. The driver is held from
    /// reading the touched pairs to putting them in force, so what is in force is exactly what was
    /// written, whatever another tab touches meanwhile.
    pub async fn save_calibration(&self) -> anyhow::Result<(CalibrationSession, String)> {
        let saved = {
            let mut d = self.driver().await;
            let pairs = d.touched_pairs()?;
            // The file first: a calibration in force is always the one on disk.
            let saved = match &self.config_path {
                Some(path) => {
                    let old = crate::files::read_text(path)?;
                    let new = srem_arm::config::calibrated_config(&old, &pairs, |text| d.check_config_text(text))
                        .with_context(|| format!("in {}", path.display()))?;
                    // Whole or not at all, even if the server is killed while it writes.
                    crate::files::write_atomic(path, new.as_bytes())?;
                    format!("written to {}", path.display())
                }
                None => "in force in memory (a fake arm has no config file)".to_string(),
            };
            d.apply_calibration(&pairs)?;
            saved
        };
        Ok((self.calibration().await, saved))
    }

    /// Moves a fake arm's tool onto marked point `index` (its true place), or back to its start
    /// (*Jog home*: the recorded home). A real arm is refused: it goes home only by Move home.
    pub async fn fake_jog(&self, index: Option<usize>) -> anyhow::Result<CalibrationSession> {
        let table_points = self.driver().await.calibration_session().points;
        let target = match index {
            None => None,
            Some(i) => Some(
                table_points
                    .get(i)
                    .map(|p| p.table_m)
                    .with_context(|| format!("there is no marked point {i}"))?,
            ),
        };
        if self.fake.is_none() {
            anyhow::bail!("only a fake arm is jogged from the page; move a real one by hand");
        }
        let before = {
            let mut d = self.driver().await;
            d.disarm("the fake arm was jogged");
            d.tool_in_robot_m().ok()
        };
        match &self.fake {
            Some(Fake::Ur(f)) => f.freedrive(target),
            Some(Fake::Ros(f)) => f.freedrive(target),
            None => anyhow::bail!("only a fake arm is jogged from the page; move a real one by hand"),
        }
        // Until the telemetry shows the tool moved (or 2 s), so that a touch reads where it went.
        let until = tokio::time::Instant::now() + Duration::from_secs(2);
        while tokio::time::Instant::now() < until {
            tokio::time::sleep(Duration::from_millis(50)).await;
            let now = self.driver().await.tool_in_robot_m().ok();
            if now.is_some() && now != before {
                break;
            }
        }
        Ok(self.calibration().await)
    }

    /// Tab `client` closed (or its socket dropped): when it holds the token or a run is sending
    /// its steps, the arm stops at once, through the Stop button's own path (no driver lock);
    /// then its preview and token are void.
    pub async fn tab_closed(&self, client: &str) {
        let holds = {
            let s = self.status.borrow();
            s.armed_by.as_deref() == Some(client) || s.running_for.as_deref() == Some(client)
        };
        if holds {
            // A Stop not confirmed is the driver's fault now; nobody is left to tell.
            let _ = self.stop.stop().await;
        }
        self.invalidate_for(client, "the tab closed").await;
    }

    /// Drops the token when tab `client` holds it.
    pub async fn disarm_for(&self, client: &str, why: &str) {
        if self.status.borrow().armed_by.as_deref() == Some(client) {
            self.driver().await.disarm(why);
        }
    }

    /// Tab `client`'s scene or plan changed: a preview and a token of its are void, applied
    /// before this returns.
    pub async fn invalidate_for(&self, client: &str, why: &str) {
        self.invalidate_soon(client, why);
        self.apply_invalidations().await;
    }

    /// Applies the invalidations asked so far (waiting for the driver).
    pub async fn apply_invalidations(&self) {
        drop(self.driver().await);
    }
}
