//! The workbench's real arm (`srem serve --arm arm.toml`, or `--arm fake` for the loopback fake
//! controller): one UR driver that every tab shares, under the driver's own rules (preview → arm
//! with a token bound to that preview and tab → run one step or all; Stop always; disarm on any
//! change). A tab can only preview its own last plan of its current scene: nothing it sends names
//! a host, a port, a limit or a pose.

use std::sync::Arc;
use std::time::Duration;

use serde::Serialize;
use srem_core::Scene;
use tokio::sync::{Mutex, watch};

use crate::arm::config::{ArmConfig, loopback_config_text};
use crate::arm::driver::{ArmStatus, ArmToken, Check, Preview, RunReport, RunScope, StopHandle, SystemClock, UrDriver};
use crate::arm::fake::{FakeUr, FakeUrConfig};

/// How often the driver is polled for the conditions that end an armed state.
const POLL_PERIOD: Duration = Duration::from_millis(200);

/// What the page is told of the arm in `welcome`.
#[derive(Debug, Clone, Serialize)]
pub struct ArmInfo {
    /// `fake` (the loopback fake controller) or `ur` (a configured arm).
    pub kind: &'static str,
}

impl std::fmt::Debug for ArmHub {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ArmHub")
            .field("kind", &self.kind)
            .finish_non_exhaustive()
    }
}

/// The arm every tab shares.
pub struct ArmHub {
    driver: Mutex<UrDriver>,
    status: watch::Receiver<ArmStatus>,
    stop: StopHandle,
    kind: &'static str,
    /// The fake controller, while it serves (`--arm fake`).
    fake: Option<FakeUr>,
}

impl ArmHub {
    /// Connects the arm `spec` names: `fake` starts the fake controller on loopback with `scene` on
    /// its table (calibrated as the table frame), anything else is an `arm.toml` path. Call inside
    /// the runtime; it spawns the 5 Hz poll.
    pub async fn start(spec: &str, scene: &Scene) -> anyhow::Result<Arc<ArmHub>> {
        let approach_gap_m = srem_robot::MotionSettings::default().approach_gap_m;
        let (config, fake, kind) = if spec == "fake" {
            let fake = FakeUr::start(FakeUrConfig::loopback(scene.clone(), nalgebra::Isometry3::identity())).await?;
            let corners = [[0.25, -0.5, 0.0], [0.75, -0.5, 0.0], [0.75, 0.5, 0.0], [0.25, 0.5, 0.0]];
            let points: Vec<_> = corners.into_iter().map(|p| (p, p)).collect();
            let audit = std::env::temp_dir().join(format!("srem-fake-arm-audit-{}.jsonl", std::process::id()));
            let text = loopback_config_text(fake.ports, &points, srem_robot::HOME_JOINTS, &audit);
            (ArmConfig::parse(&text)?, Some(fake), "fake")
        } else {
            (ArmConfig::load(std::path::Path::new(spec))?, None, "ur")
        };
        let driver = UrDriver::connect(config, Arc::new(SystemClock), approach_gap_m).await?;
        let hub = Arc::new(ArmHub {
            status: driver.status(),
            stop: driver.stop_handle(),
            driver: Mutex::new(driver),
            kind,
            fake,
        });
        let weak = Arc::downgrade(&hub);
        tokio::spawn(async move {
            while let Some(hub) = weak.upgrade() {
                // A run holds the driver; the poll waits for it rather than race it.
                hub.driver.lock().await.poll();
                drop(hub);
                tokio::time::sleep(POLL_PERIOD).await;
            }
        });
        Ok(hub)
    }

    /// What `welcome` says of the arm.
    pub fn info(&self) -> ArmInfo {
        ArmInfo { kind: self.kind }
    }

    /// The live status.
    pub fn status(&self) -> watch::Receiver<ArmStatus> {
        self.status.clone()
    }

    /// Every arming check, read now, for the preview with `digest`.
    pub async fn checks(&self, digest: Option<&str>) -> Vec<Check> {
        self.driver.lock().await.checks(digest).await
    }

    /// The preview for tab `client` of a plan's `actions` in `scene`: the robot model's validated
    /// motion, then the driver's programs. Nothing moves.
    pub async fn preview(
        &self,
        client: &str,
        scene: &Scene,
        actions: &[srem_core::PickPlace],
    ) -> anyhow::Result<Arc<Preview>> {
        let requests = crate::arm::pick_place_requests(scene, actions)?;
        let motion = srem_robot::plan_pick_places(
            &srem_robot::HOME_JOINTS,
            &requests,
            &srem_robot::MotionSettings::default(),
        )?;
        let validated = srem_robot::validate(&motion)?;
        self.driver.lock().await.preview(&validated, client)
    }

    /// Arms tab `client` for the preview with `digest`.
    pub async fn enable(
        &self,
        client: &str,
        digest: &str,
        cell_clear: bool,
        run_all: bool,
    ) -> anyhow::Result<ArmToken> {
        self.driver.lock().await.arm(client, digest, cell_clear, run_all).await
    }

    /// Runs the next program (or all) with `token`; with the fake, the scene its table now holds.
    pub async fn run(&self, client: &str, token: &str, all: bool) -> anyhow::Result<(RunReport, Option<Scene>)> {
        let scope = if all { RunScope::All } else { RunScope::Step };
        let report = self.driver.lock().await.run(client, token, scope).await?;
        Ok((report, self.fake.as_ref().map(FakeUr::scene)))
    }

    /// Dashboard `stop` (a program stop, not an emergency stop); never waits for the driver.
    pub async fn stop(&self) -> anyhow::Result<()> {
        self.stop.stop().await
    }

    /// Drops the token when tab `client` holds it.
    pub async fn disarm_for(&self, client: &str, why: &str) {
        if self.status.borrow().armed_by.as_deref() == Some(client) {
            self.driver.lock().await.disarm(why);
        }
    }

    /// Tab `client`'s scene or plan changed: a preview and a token of its are void.
    pub async fn invalidate_for(&self, client: &str, why: &str) {
        let mut driver = self.driver.lock().await;
        if driver.preview_client() == Some(client) || self.status.borrow().armed_by.as_deref() == Some(client) {
            driver.invalidate(why);
        }
    }
}
