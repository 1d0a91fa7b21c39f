//! Loopback tests of the driver against the fake controller: the happy path, one test per fault
//! switch (no program after the fault, re-arming needed), token expiry, a second client; [`motion`]
//! checks what the generator sends (mapping, box, envelope, reach, joint speeds), [`stop`] the
//! confirmed Stop, `srem arm run`'s Ctrl-C and `srem arm check`, [`pace`] the speed slider and
//! reduced mode. Every wait is bounded.

mod garbled;
mod home;
mod motion;
mod pace;
mod stop;

use std::sync::Arc;
use std::time::Duration;

use nalgebra::Isometry3;
use srem_plan::{Scene, Term};
use srem_robot::{HOME_JOINTS, PickPlaceRequest, ValidatedPlan};
use tokio::task::JoinHandle;
use tokio::time::{Instant, timeout};

use super::driver::{Backend, Driver, Preview, RunScope};
use super::fake::rig::{UrRig, until_reading};
pub(crate) use super::fake::rig::{calibration_points, fast, one_cube_scene, one_move_plan, wait_for_progress};
use super::fake::{FakeUr, FakeUrConfig, Knobs, ProgramOutcome};

/// Every test ends within this: generous, as some run the fake's motion in real time, which a
/// machine busy with other builds slows several times over (a hang still fails).
const TEST_LIMIT: Duration = Duration::from_secs(180);

/// Runs `test` to its end; fails it when it takes longer than [`TEST_LIMIT`].
pub(super) async fn bounded<T>(test: impl Future<Output = T>) -> T {
    timeout(TEST_LIMIT, test).await.expect("bounded")
}

/// A plan of the default scene ("put the red cube right of the green bowl") down to its validated
/// motion, for the happy paths of every backend.
pub(super) struct PlannedRun {
    pub(super) scene: Scene,
    pub(super) planned: srem_plan::Planned,
    pub(super) actions: Vec<srem_plan::PickPlace>,
    pub(super) requests: Vec<PickPlaceRequest>,
    pub(super) validated: ValidatedPlan,
}

/// The shipped library, read from `scenes/concepts/` as the app embeds it.
fn shipped_library() -> srem_plan::Library {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/concepts");
    let concepts = ["left", "right", "behind", "front", "inside", "circle", "line"]
        .iter()
        .map(|name| {
            let card_text = std::fs::read_to_string(dir.join(format!("{name}.card.json"))).expect("card");
            let card = srem_plan::ConceptCard::from_json(&card_text).expect("a valid card");
            let weights = std::fs::read(dir.join(format!("{name}.net"))).expect("weights");
            let energy = Some(srem_plan::ConceptEnergy::from_bytes(card.kind, &weights).expect("valid weights"));
            srem_plan::Concept { card, energy }
        })
        .collect();
    srem_plan::Library::new(concepts).expect("library")
}

impl PlannedRun {
    /// Plans the default scene's happy-path instruction.
    pub(super) fn on_default_scene() -> PlannedRun {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/default.scene.json"))
            .expect("scene file");
        let scene = Scene::from_json(&text).expect("scene");
        let planned = srem_plan::plan_instruction(
            &scene,
            "put the red cube right of the green bowl",
            &shipped_library(),
            &Default::default(),
            &|| false,
            &mut srem_plan::NoFrames,
        )
        .expect("plans")
        .expect("not stopped");
        let actions = planned.plan.actions.clone();
        assert!(!actions.is_empty());
        let requests = srem_robot::pick_place_requests(&scene, &actions);
        let validated = srem_robot::motion_for(&scene, &actions, &HOME_JOINTS).expect("validated");
        PlannedRun {
            scene,
            planned,
            actions,
            requests,
            validated,
        }
    }

    /// The preview of the plan on `driver` for `tab-a`: one step per action and the way home.
    pub(super) async fn preview_on<B: Backend>(&self, driver: &mut Driver<B>) -> Arc<Preview<B::Step>> {
        let preview = driver
            .preview(&self.validated, &self.scene, "tab-a")
            .await
            .expect("preview");
        assert_eq!(
            preview.programs.len(),
            self.actions.len() + 1,
            "one step per action and the way home"
        );
        preview
    }

    /// What an arm left on its table (`after`) satisfies the plan: every satisfied relation still
    /// holds by the oracle and every moved object is within 5 mm of its goal.
    pub(super) fn assert_satisfied_by(&self, after: &Scene, arm: &str) {
        for (term, report) in self.planned.goal.terms.iter().zip(&self.planned.plan.terms) {
            if !report.satisfied {
                continue;
            }
            if let Term::Relation {
                concept,
                subjects,
                references,
            } = term
            {
                for &s in subjects {
                    for &r in references {
                        let holds = srem_eval::relation_holds(
                            concept,
                            &after.objects[s].footprint(),
                            &after.objects[r].footprint(),
                        );
                        assert_ne!(holds, Some(false), "{arm}: {concept}({s}, {r}) fails after the run");
                    }
                }
            }
        }
        for (a, goal) in self.actions.iter().zip(&self.requests) {
            let o = after.objects.iter().find(|o| o.id == a.pick).expect("object");
            let off = (o.position[0] - goal.place_xyz_m[0]).hypot(o.position[1] - goal.place_xyz_m[1]);
            assert!(off < 0.005, "{arm}: {} ended {off} m from its goal", a.pick);
        }
    }
}

/// Arms the preview `digest` for `tab-a`, the cell confirmed clear and run-all confirmed, and runs
/// all of it: nothing remains.
pub(super) async fn arm_and_run_all<B: Backend>(driver: &mut Driver<B>, digest: &str) {
    let token = driver.arm("tab-a", digest, true, true).await.expect("arms");
    let report = driver.run("tab-a", &token.token, RunScope::All).await.expect("runs");
    assert_eq!(report.remaining, 0);
}

/// Runs all of `token`'s preview on `driver` while `trigger` turns a fault on: the fault must end
/// the run. Returns the error with every cause.
pub(super) async fn run_all_into_fault<B: Backend>(
    driver: &mut Driver<B>,
    token: &str,
    trigger: JoinHandle<()>,
) -> String {
    let err = driver
        .run("tab-a", token, RunScope::All)
        .await
        .expect_err("the fault ends the run");
    trigger.abort();
    format!("{err:#}")
}

/// The shared rig ([`crate::fake::rig`]) under the name these tests use.
type Rig = UrRig;

async fn rig_with(knobs: Knobs, scene: Scene, calibration_error_m: f64) -> Rig {
    UrRig::start_with(knobs, scene, calibration_error_m).await
}

async fn rig(knobs: Knobs) -> Rig {
    UrRig::start(knobs).await
}

fn ran(fake: &FakeUr) -> usize {
    fake.programs()
        .iter()
        .filter(|p| p.outcome == ProgramOutcome::Ran)
        .count()
}

/// After a fault: the token is gone, the scene unknown, and the old preview cannot be armed again.
async fn assert_rearm_needed(rig: &mut Rig, digest: &str, token: &str) {
    let again = rig.driver.run("tab-a", token, RunScope::Step).await;
    assert!(again.is_err(), "the old token still runs");
    let status = rig.driver.status().borrow().clone();
    assert!(!status.scene_known, "the scene is still marked known");
    assert!(
        rig.driver.arm("tab-a", digest, true, true).await.is_err(),
        "re-armed without a fresh preview"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn happy_path_preview_arm_run_all_leaves_the_scene_the_plan_asked_for() {
    bounded(async {
        let run = PlannedRun::on_default_scene();
        let mut rig = rig_with(fast(), run.scene.clone(), 0.0).await;
        let preview = run.preview_on(&mut rig.driver).await;
        tokio::time::sleep(Duration::from_millis(100)).await;
        assert!(rig.fake.programs().is_empty(), "a preview sent something");
        arm_and_run_all(&mut rig.driver, &preview.digest).await;
        assert_eq!(ran(&rig.fake), preview.programs.len());
        assert!(rig.fake.violations().is_empty(), "{:?}", rig.fake.violations());
        // The fake's scene satisfies the plan's terms, by the oracle.
        run.assert_satisfied_by(&rig.fake.scene(), "UR");
        let log = std::fs::read_to_string(&rig.audit).expect("audit log");
        assert_eq!(
            log.lines().filter(|l| l.contains("\"program_sent\"")).count(),
            preview.programs.len()
        );
        assert!(
            log.lines()
                .all(|l| serde_json::from_str::<serde_json::Value>(l).is_ok())
        );
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn one_step_per_call_and_run_all_needs_its_own_confirmation() {
    bounded(async {
        let mut rig = rig(fast()).await;
        let (_preview, token) = rig.arm_one_move("tab-a", false).await;
        assert!(rig.driver.run("tab-a", &token.token, RunScope::All).await.is_err());
        assert!(rig.fake.programs().is_empty());
        let report = rig
            .driver
            .run("tab-a", &token.token, RunScope::Step)
            .await
            .expect("one step");
        assert_eq!((report.completed, report.remaining), (vec![0], 1));
        assert_eq!(ran(&rig.fake), 1);
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn arming_needs_confirmation_a_matching_digest_and_a_good_calibration() {
    bounded(async {
        let mut rig = rig(fast()).await;
        let preview = rig.preview_one_move("tab-a").await;
        assert!(rig.driver.arm("tab-a", &preview.digest, false, false).await.is_err());
        let err = rig
            .driver
            .arm("tab-a", "0000", true, false)
            .await
            .expect_err("wrong digest");
        assert!(format!("{err:#}").contains("preview digest"), "{err:#}");
        let mut bad = rig_with(fast(), one_cube_scene(), 0.03).await;
        let preview = bad.preview_one_move("tab-a").await;
        let err = bad
            .driver
            .arm("tab-a", &preview.digest, true, false)
            .await
            .expect_err("bad calibration");
        assert!(format!("{err:#}").contains("calibration valid"), "{err:#}");
        assert!(bad.fake.programs().is_empty());
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_token_expires_after_60_seconds() {
    bounded(async {
        let mut rig = rig(fast()).await;
        let (_preview, token) = rig.arm_one_move("tab-a", true).await;
        *rig.clock.offset.lock().expect("clock") = Duration::from_secs(61);
        let err = rig
            .driver
            .run("tab-a", &token.token, RunScope::All)
            .await
            .expect_err("expired");
        assert!(format!("{err:#}").contains("expired"), "{err:#}");
        assert!(rig.fake.programs().is_empty());
        assert!(rig.driver.status().borrow().armed_by.is_none());
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_cannot_arm_for_another_clients_preview() {
    bounded(async {
        let mut rig = rig(fast()).await;
        let preview = rig.preview_one_move("tab-a").await;
        let err = rig
            .driver
            .arm("tab-b", &preview.digest, true, false)
            .await
            .expect_err("armed for another tab's preview");
        assert!(format!("{err:#}").contains("another client's"), "{err:#}");
        assert!(rig.driver.status().borrow().armed_by.is_none());
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_second_client_cannot_arm_and_disarms_the_first() {
    bounded(async {
        let mut rig = rig(fast()).await;
        let (preview, token) = rig.arm_one_move("tab-a", true).await;
        assert!(rig.driver.arm("tab-b", &preview.digest, true, true).await.is_err());
        assert!(rig.driver.run("tab-a", &token.token, RunScope::All).await.is_err());
        assert!(rig.driver.run("tab-b", &token.token, RunScope::All).await.is_err());
        assert!(rig.fake.programs().is_empty());
    })
    .await;
}

/// Arms for the one-move plan and runs all; returns the error and the token and digest.
async fn run_into_fault(rig: &mut Rig, during: impl FnOnce(Arc<FakeUr>) + Send + 'static) -> (String, String, String) {
    let (preview, token) = rig.arm_one_move("tab-a", true).await;
    let fake = rig.fake.clone();
    let trigger = tokio::spawn(async move {
        wait_for_progress(&fake, 1).await;
        during(fake);
    });
    let err = run_all_into_fault(&mut rig.driver, &token.token, trigger).await;
    (err, token.token, preview.digest.clone())
}

/// A fault (the fake's `knobs`, and `during` once the first program runs) ends the run with an
/// error that `names` accepts; no program follows the one it stopped, and re-arming needs a fresh
/// preview. Returns how long the run took; bounded by [`TEST_LIMIT`].
async fn assert_fault_ends_the_run(
    knobs: Knobs,
    during: impl FnOnce(Arc<FakeUr>) + Send + 'static,
    names: impl Fn(&str) -> bool,
) -> Duration {
    bounded(async {
        let mut rig = rig(knobs).await;
        let started = Instant::now();
        let (err, token, digest) = run_into_fault(&mut rig, during).await;
        let took = started.elapsed();
        assert!(names(&err), "{err}");
        assert_eq!(rig.fake.programs().len(), 1, "a program was sent after the fault");
        assert_rearm_needed(&mut rig, &digest, &token).await;
        took
    })
    .await
}

/// The fake at twice real speed: slow enough for a fault to land mid-program.
fn twice_speed() -> Knobs {
    Knobs {
        time_scale: 2.0,
        ..Knobs::default()
    }
}

/// One test per fault switch, each by its name: `name: the fake's knobs, what happens once the
/// first program runs, what the error says[, within n s];` runs [`assert_fault_ends_the_run`],
/// and where a bound is given the run must end within it.
macro_rules! fault_tests {
    ($($name:ident: $knobs:expr, $during:expr, $names:expr $(, within $limit_s:literal s)?;)*) => {
        $(
            #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
            async fn $name() {
                let _took = assert_fault_ends_the_run($knobs, $during, $names).await;
                $(assert!(_took < Duration::from_secs($limit_s), "the run took {_took:?}");)?
            }
        )*
    };
}

fault_tests! {
    a_protective_stop_ends_the_run:
        Knobs { protective_stop_at_progress: Some(3), ..fast() },
        |_| {},
        |err: &str| err.contains("protective stop");
    an_emergency_stop_ends_the_run:
        twice_speed(),
        |f| f.emergency_stop(),
        |err: &str| err.contains("safety mode 7");
    an_rtde_stall_ends_the_run:
        twice_speed(),
        |f| f.set_knobs(|k| k.rtde_stall = true),
        |err: &str| err.contains("ms old");
    an_rtde_disconnect_ends_the_run:
        twice_speed(),
        |f| f.rtde_disconnect(),
        |err: &str| err.contains("RTDE lost") || err.contains("ms old");
    no_vacuum_ends_the_run:
        Knobs { no_vacuum: true, ..fast() },
        |_| {},
        |err: &str| err.contains("vacuum");
    slow_motion_times_the_step_out:
        Knobs { time_scale: 0.05, ..Knobs::default() },
        |_| {},
        |err: &str| err.contains("timeout"),
        within 40 s;
    a_silently_ignored_script_is_detected_within_two_seconds:
        Knobs { ignore_scripts: true, ..fast() },
        |_| {},
        |err: &str| err.contains("not accepted"),
        within 4 s;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn local_mode_or_a_foreign_program_stop_the_next_step() {
    bounded(async {
        for knob in [
            (|k: &mut Knobs| k.local_mode = true) as fn(&mut Knobs),
            |k: &mut Knobs| k.foreign_program = true,
        ] {
            let mut rig = rig(fast()).await;
            let (preview, token) = rig.arm_one_move("tab-a", false).await;
            rig.driver
                .run("tab-a", &token.token, RunScope::Step)
                .await
                .expect("step 0");
            rig.fake.set_knobs(knob);
            assert!(rig.driver.run("tab-a", &token.token, RunScope::Step).await.is_err());
            assert_eq!(rig.fake.programs().len(), 1, "a program was sent after the switch");
            assert!(rig.driver.arm("tab-a", &preview.digest, true, false).await.is_err());
            // And arming from scratch is refused too.
            let mut fresh = rig_with(fast(), one_cube_scene(), 0.0).await;
            fresh.fake.set_knobs(knob);
            let p = fresh.preview_one_move("tab-a").await;
            assert!(fresh.driver.arm("tab-a", &p.digest, true, false).await.is_err());
        }
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_mode_change_disarms() {
    bounded(async {
        let mut rig = rig(fast()).await;
        let (_preview, token) = rig.arm_one_move("tab-a", true).await;
        rig.fake.emergency_stop();
        until_reading(&mut rig.driver, "the emergency stop", |r| {
            r.safety_mode == Some(crate::rtde::SAFETY_MODE_ROBOT_EMERGENCY_STOP)
        })
        .await;
        rig.driver.poll().await;
        assert!(rig.driver.status().borrow().armed_by.is_none());
        assert!(rig.driver.run("tab-a", &token.token, RunScope::All).await.is_err());
        assert!(rig.fake.programs().is_empty());
    })
    .await;
}

#[tokio::test]
async fn the_fake_refuses_a_non_loopback_address() {
    let err = FakeUr::start(FakeUrConfig {
        host: "0.0.0.0".parse().expect("address"),
        ..FakeUrConfig::loopback(Scene::empty(), Isometry3::identity())
    })
    .await;
    assert!(err.is_err());
}
