//! Test rigs: the fake UR controller (or the fake rosbridge) on loopback, a config pointing at it,
//! a driver connected to it (the UR one under a clock tests can move forward), and the small scene
//! and plan most tests run. For the package's own tests and the app's tests of `srem arm`.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};
use srem_plan::{Object, Scene, Workspace};
use srem_robot::{HOME_JOINTS, MotionSettings, PickPlaceRequest, ValidatedPlan, plan_pick_places, validate};
use tokio::time::Instant;

use super::ros::{FakeRos, FakeRosConfig};
use super::{FakeUr, FakeUrConfig, Knobs};
use crate::config::{ArmConfig, loopback_config_text};
use crate::driver::{ArmToken, Backend, Clock, Driver, Preview, Reading, SystemClock};
use crate::ros::adapter::AdapterKind;
use crate::ros::backend::RosDriver;
use crate::ros::config::{RosConfig, loopback_ros_config_text};
use crate::ur::UrDriver;
use crate::urscript::Program;

/// Tokio's clock plus an offset a test sets (to expire a token without waiting).
#[derive(Default)]
pub struct TestClock {
    /// How far ahead of tokio's clock this one is.
    pub offset: Mutex<Duration>,
}

impl Clock for TestClock {
    fn now(&self) -> Instant {
        Instant::now() + *self.offset.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

/// Where the rig's fake puts the table in its base frame: a little off and turned, so a mapping
/// error shows.
pub fn truth() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(0.01, -0.02, 0.005),
        UnitQuaternion::from_euler_angles(0.0, 0.0, 0.03),
    )
}

/// Four marked table corners and where `base_from_table` puts them, the third `error_m` off in x.
pub fn calibration_points(base_from_table: &Isometry3<f64>, error_m: f64) -> Vec<([f64; 3], [f64; 3])> {
    [[0.25, -0.5, 0.0], [0.75, -0.5, 0.0], [0.75, 0.5, 0.0], [0.25, 0.5, 0.0]]
        .into_iter()
        .enumerate()
        .map(|(i, t)| {
            let mut b: [f64; 3] = (base_from_table * Point3::from(t)).coords.into();
            if i == 2 {
                b[0] += error_m;
            }
            (t, b)
        })
        .collect()
}

/// A red cube `size_m` wide standing on the table at `xy`, metres, turned by `yaw_rad`.
pub fn cube_at(id: &str, xy: [f64; 2], size_m: f64, yaw_rad: f64) -> Object {
    Object {
        id: id.into(),
        category: "cube".into(),
        color: "red".into(),
        rgb: None,
        size: [size_m; 3],
        position: [xy[0], xy[1], 0.5 * size_m],
        yaw: yaw_rad,
    }
}

/// A red 5 cm cube standing square on the table at `xy`, metres.
pub fn cube(id: &str, xy: [f64; 2]) -> Object {
    cube_at(id, xy, 0.05, 0.0)
}

/// One cube, `o1`, at (0.45, −0.1) m.
pub fn one_cube_scene() -> Scene {
    Scene {
        version: 1,
        workspace: Workspace::default(),
        objects: vec![cube("o1", [0.45, -0.1])],
    }
}

/// The robot model's validated motion moving `o1` of [`one_cube_scene`] to (0.55, 0.1) m.
pub fn one_move_plan() -> ValidatedPlan {
    move_plan(0.05, 0.0)
}

/// The robot model's validated motion moving a cube `size_m` wide at (0.45, −0.1) m, turned by
/// `yaw_rad`, to (0.55, 0.1) m at the same yaw.
pub fn move_plan(size_m: f64, yaw_rad: f64) -> ValidatedPlan {
    let request = PickPlaceRequest {
        object_id: "o1".into(),
        pick_xyz_m: [0.45, -0.1, 0.5 * size_m],
        pick_top_z_m: size_m,
        pick_yaw_rad: yaw_rad,
        place_xyz_m: [0.55, 0.1, 0.5 * size_m],
        place_yaw_rad: yaw_rad,
        held_height_m: size_m,
        obstacle_top_z_m: size_m,
        place_clearance_z_m: 0.0,
    };
    let plan = plan_pick_places(&HOME_JOINTS, &[request], &MotionSettings::default()).expect("plans");
    validate(&plan).expect("valid")
}

/// The fake at ten times real speed.
pub fn fast() -> Knobs {
    Knobs {
        time_scale: 10.0,
        ..Knobs::default()
    }
}

/// The fake UR controller and a driver connected to it.
pub struct UrRig {
    /// The fake controller.
    pub fake: Arc<FakeUr>,
    /// The driver under test.
    pub driver: UrDriver,
    /// The driver's clock.
    pub clock: Arc<TestClock>,
    /// The audit log the driver writes.
    pub audit: PathBuf,
    /// The config the driver was connected with.
    pub config: ArmConfig,
}

impl UrRig {
    /// [`one_cube_scene`] on a fake with `knobs`, calibrated exactly.
    pub async fn start(knobs: Knobs) -> UrRig {
        UrRig::start_with(knobs, one_cube_scene(), 0.0).await
    }

    /// `scene` on a fake with `knobs`; the calibration's third point is `calibration_error_m` off.
    /// Once the driver is connected, the rig waits until telemetry streams, unless `knobs` stall
    /// RTDE (a test of what a silent RTDE does starts it so).
    pub async fn start_with(knobs: Knobs, scene: Scene, calibration_error_m: f64) -> UrRig {
        let rtde_stalled = knobs.rtde_stall;
        let fake = FakeUr::start(FakeUrConfig {
            knobs,
            ..FakeUrConfig::loopback(scene, truth())
        })
        .await
        .expect("fake starts");
        let audit = std::env::temp_dir().join(format!(
            "srem-arm-audit-{}-{}.jsonl",
            std::process::id(),
            rand::random::<u64>()
        ));
        let text = loopback_config_text(
            fake.ports,
            &calibration_points(&truth(), calibration_error_m),
            HOME_JOINTS,
            &audit,
        );
        let config = ArmConfig::parse(&text).expect("config");
        let clock = Arc::new(TestClock::default());
        let driver = UrDriver::connect(config.clone(), clock.clone(), MotionSettings::default().approach_gap_m)
            .await
            .expect("driver connects");
        let mut driver = driver;
        if !rtde_stalled {
            until_telemetry_streams(&mut driver).await;
        }
        UrRig {
            fake: Arc::new(fake),
            driver,
            clock,
            audit,
            config,
        }
    }
}

impl UrRig {
    /// The preview for `client` of [`one_move_plan`] on [`one_cube_scene`].
    pub async fn preview_one_move(&mut self, client: &str) -> Arc<Preview<Program>> {
        self.driver
            .preview(&one_move_plan(), &one_cube_scene(), client)
            .await
            .expect("preview")
    }

    /// [`Self::preview_one_move`], then `client` armed for it (with "run all" confirmed or not):
    /// the preview and the token.
    pub async fn arm_one_move(&mut self, client: &str, run_all: bool) -> (Arc<Preview<Program>>, ArmToken) {
        let preview = self.preview_one_move(client).await;
        let token = self
            .driver
            .arm(client, &preview.digest, true, run_all)
            .await
            .expect("arms");
        (preview, token)
    }
}

/// The fake rosbridge with scripted MoveIt and a ROS driver connected to it.
pub struct RosRig {
    /// The fake bridge.
    pub fake: Arc<FakeRos>,
    /// The driver under test.
    pub driver: RosDriver,
}

/// The table corners the rigs mark, each touched where it is (robot frame = table frame).
pub fn identity_points() -> Vec<([f64; 3], [f64; 3])> {
    [[0.25, -0.5, 0.0], [0.75, -0.5, 0.0], [0.75, 0.5, 0.0], [0.25, 0.5, 0.0]]
        .into_iter()
        .map(|p| (p, p))
        .collect()
}

impl RosRig {
    /// `scene` on a fake bridge for `adapter` whose planning frame is the table frame, 20 times
    /// faster than real time.
    pub async fn start(adapter: AdapterKind, scene: Scene) -> RosRig {
        RosRig::start_with(adapter, scene, Isometry3::identity(), |_| {}).await
    }

    /// A rig whose table is at `base_from_table` in the fake's planning frame, calibrated to it
    /// (the table points touched where they truly are), the fake set up by `tweak`.
    pub async fn start_with(
        adapter: AdapterKind,
        scene: Scene,
        base_from_table: Isometry3<f64>,
        tweak: impl FnOnce(&mut FakeRosConfig),
    ) -> RosRig {
        let mut config = FakeRosConfig::loopback(adapter, scene, base_from_table);
        config.time_scale = 20.0;
        tweak(&mut config);
        let fake = FakeRos::start(config).await.expect("fake bridge");
        let points: Vec<([f64; 3], [f64; 3])> = identity_points()
            .into_iter()
            .map(|(t, _)| (t, (base_from_table * Point3::from(t)).coords.into()))
            .collect();
        let text = loopback_ros_config_text(fake.port, adapter, &points, std::path::Path::new("/dev/null"));
        let config = RosConfig::parse(&text).expect("config");
        let driver = RosDriver::connect_ros(config, Arc::new(SystemClock), MotionSettings::default().approach_gap_m)
            .await
            .expect("connects");
        let mut driver = driver;
        until_telemetry_streams(&mut driver).await;
        RosRig {
            fake: Arc::new(fake),
            driver,
        }
    }
}

/// Polls `driver` until its status shows the arm's telemetry streaming (the first RTDE package,
/// the first joint state), as a person opening the page would find it.
pub async fn until_telemetry_streams<B: Backend>(driver: &mut Driver<B>) {
    until_reading(driver, "the fake's telemetry streams", |r| r.connected).await;
}

/// Polls `driver` until what it reads of the arm satisfies `ok` (a change made on the fake shows
/// once telemetry carries it, which takes longer on a loaded machine); the status changes only
/// when the driver is called, so waiting on it alone would wait for nothing. Panics after 10 s,
/// naming `what` was waited for.
pub async fn until_reading<B: Backend>(driver: &mut Driver<B>, what: &str, ok: impl Fn(&Reading) -> bool) {
    let status = driver.status();
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        driver.poll().await;
        if ok(&status.borrow().reading) {
            return;
        }
        assert!(Instant::now() < deadline, "waited 10 s for: {what}");
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
}

/// Waits (bounded, 10 s) until the fake has received `programs` programs, and a little more.
pub async fn wait_for_progress(fake: &FakeUr, programs: usize) {
    let deadline = Instant::now() + Duration::from_secs(10);
    while Instant::now() < deadline && fake.programs().len() < programs {
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    tokio::time::sleep(Duration::from_millis(60)).await;
}
