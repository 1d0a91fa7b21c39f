//! Whole pick-and-places: the robot model's validated plan run on the simulated arm.

use srem_plan::{PickPlace, Place, Scene};
use srem_robot::{HOME_JOINTS, MotionSettings, motion_for, pick_place_requests, plan_pick_places, validate};

use super::world::{object, scene};
use crate::{Execution, Hooks, Outcome, SimConfig, Simulator};

fn action(id: &str, to: [f64; 3]) -> PickPlace {
    PickPlace {
        pick: id.into(),
        place: Place { position: to, yaw: 0.0 },
        temporary: false,
    }
}

fn run(scene: &Scene, actions: &[PickPlace], config: &SimConfig) -> Execution {
    let plan = motion_for(scene, actions, &HOME_JOINTS).expect("plan");
    let mut sim = Simulator::new(scene, config, &HOME_JOINTS).expect("world");
    let settle = sim.settle();
    assert!(settle.settled, "{settle:?}");
    let reports = sim.execute(&plan, actions, &mut Hooks::default()).expect("run");
    sim.finish(reports)
}

fn two_cubes() -> Scene {
    scene(vec![
        object("a", "cube", [0.04, 0.04, 0.02], [0.40, -0.15, 0.01]),
        object("b", "cylinder", [0.08, 0.08, 0.04], [0.55, 0.20, 0.02]),
    ])
}

/// Moves the cube of [`two_cubes`] to `to` with the default settings; its action must be `placed`.
fn place_the_cube(to: [f64; 3]) -> Execution {
    let e = run(&two_cubes(), &[action("a", to)], &SimConfig::default());
    assert_eq!(e.actions[0].outcome, Outcome::Placed, "{:?}", e.actions[0]);
    e
}

#[test]
fn a_cube_is_picked_and_placed_within_a_centimetre() {
    let e = place_the_cube([0.50, 0.05, 0.01]);
    let r = &e.actions[0];
    assert!(r.error_xy_m < 0.01 && r.tilt_deg < 5.0, "{r:?}");
    assert!(r.disturbed.is_empty(), "{r:?}");
    assert_eq!(e.scene.objects.len(), 2);
    assert!(e.final_objects.iter().all(|o| o.on_table));
}

#[test]
fn a_ring_is_gripped_on_its_annulus_and_placed() {
    let scene = scene(vec![object("r", "ring", [0.08, 0.08, 0.02], [0.45, 0.1, 0.01])]);
    let actions = [action("r", [0.55, -0.1, 0.01])];
    let e = run(&scene, &actions, &SimConfig::default());
    assert_eq!(e.actions[0].outcome, Outcome::Placed, "{:?}", e.actions[0]);
}

#[test]
fn a_small_ring_is_gripped_at_any_yaw() {
    for yaw in [0.0, 0.2, 1.0, std::f64::consts::FRAC_PI_2, 3.0] {
        let mut ring = object("r", "ring", [0.04, 0.04, 0.02], [0.6, 0.2, 0.01]);
        ring.yaw = yaw;
        let scene = scene(vec![ring]);
        let actions = [action("r", [0.5, -0.2, 0.01])];
        let e = run(&scene, &actions, &SimConfig::default());
        assert_eq!(e.actions[0].outcome, Outcome::Placed, "yaw {yaw}: {:?}", e.actions[0]);
    }
}

#[test]
fn a_cube_put_on_a_cylinders_centre_stays_on_it() {
    // The cube (2 cm tall) on the cylinder (4 cm tall): its centre 5 cm up.
    let e = place_the_cube([0.55, 0.20, 0.05]);
    let cube = &e.final_objects[0];
    assert!((cube.position[2] - 0.05).abs() < 0.002, "{cube:?}");
}

#[test]
fn with_suction_disabled_no_action_is_placed() {
    let scene = two_cubes();
    let actions = [action("a", [0.50, 0.05, 0.01]), action("b", [0.40, 0.25, 0.02])];
    let mut config = SimConfig::default();
    config.suction.enabled = false;
    let e = run(&scene, &actions, &config);
    for r in &e.actions {
        assert_eq!(r.outcome, Outcome::PickFailed, "{r:?}");
    }
    // Nothing was carried: both objects are still near their start.
    for (o, s) in scene.objects.iter().zip(&e.final_objects) {
        assert!(
            (o.position[0] - s.position[0]).hypot(o.position[1] - s.position[1]) < 0.01,
            "{s:?}"
        );
    }
}

#[test]
fn a_heavy_object_on_weak_suction_is_dropped_in_transit() {
    let scene = two_cubes();
    let actions = [action("b", [0.45, -0.25, 0.02])];
    let mut config = SimConfig::default();
    // The cylinder weighs about 1.5 N; the cup holds 1 N.
    config.suction.force_limit_n = 1.0;
    let e = run(&scene, &actions, &config);
    let r = &e.actions[0];
    assert_eq!(r.outcome, Outcome::Dropped, "{r:?}");
    assert_eq!(r.reason.as_deref(), Some("lost_in_transit"));
    assert!(r.error_xy_m > 0.05, "{r:?}");
}

/// A transit the plan believes clear: the requests say nothing stands taller than 4 cm, but a
/// 35 cm tower stands on the arc the tool sweeps between pick and place.
#[test]
fn a_transit_that_crosses_a_tall_object_knocks_it() {
    let scene = scene(vec![
        object("a", "cube", [0.04, 0.04, 0.04], [0.40, -0.20, 0.02]),
        object("tower", "box", [0.06, 0.06, 0.35], [0.447, 0.0, 0.175]),
    ]);
    let actions = [action("a", [0.40, 0.20, 0.02])];
    let mut requests = pick_place_requests(&scene, &actions);
    requests[0].obstacle_top_z_m = 0.04;
    let plan =
        validate(&plan_pick_places(&HOME_JOINTS, &requests, &MotionSettings::default()).expect("plan")).expect("valid");
    let mut sim = Simulator::new(&scene, &SimConfig::default(), &HOME_JOINTS).expect("world");
    sim.settle();
    let reports = sim.execute(&plan, &actions, &mut Hooks::default()).expect("run");
    let knocked = reports[0].disturbed.iter().find(|d| d.id == "tower");
    assert!(knocked.is_some_and(|d| d.moved_m > 0.005), "{:?}", reports[0]);
}

#[test]
fn frames_stream_and_cancel_stops_the_run() {
    let scene = two_cubes();
    let actions = [action("a", [0.50, 0.05, 0.01])];
    let plan = motion_for(&scene, &actions, &HOME_JOINTS).expect("plan");
    let mut sim = Simulator::new(&scene, &SimConfig::default(), &HOME_JOINTS).expect("world");
    let mut frames = Vec::new();
    let mut sink = |f: &crate::Frame| frames.push(f.clone());
    let cancel_after = std::cell::Cell::new(0u32);
    let cancel = || {
        cancel_after.set(cancel_after.get() + 1);
        cancel_after.get() > 400
    };
    let mut hooks = Hooks {
        on_frame: Some(&mut sink),
        frame_every_n_steps: 10,
        on_action: None,
        cancel: Some(&cancel),
    };
    let result = sim.execute(&plan, &actions, &mut hooks);
    assert!(matches!(result, Err(crate::SimError::Cancelled { .. })), "{result:?}");
    assert!(frames.len() >= 39 && frames.len() <= 41, "{}", frames.len());
    assert!(frames.windows(2).all(|w| w[1].sim_s > w[0].sim_s));
    assert_eq!(frames[0].objects.len(), 2);
}

#[test]
fn each_action_is_announced_once_as_it_ends_and_unreachable_ones_after() {
    let scene = two_cubes();
    // The second target is far outside the arm's reach: the robot model gives it no motion.
    let actions = [action("a", [0.50, 0.05, 0.01]), action("b", [3.0, 0.0, 0.02])];
    let plan = motion_for(&scene, &actions, &HOME_JOINTS).expect("plan");
    let mut sim = Simulator::new(&scene, &SimConfig::default(), &HOME_JOINTS).expect("world");
    let mut announced = Vec::new();
    let mut frames_before = Vec::new();
    let n_frames = std::cell::Cell::new(0usize);
    let mut count = |_: &crate::Frame| n_frames.set(n_frames.get() + 1);
    let mut on_action = |r: &crate::ActionReport| {
        announced.push(r.clone());
        frames_before.push(n_frames.get());
    };
    let mut hooks = Hooks {
        on_frame: Some(&mut count),
        frame_every_n_steps: 10,
        on_action: Some(&mut on_action),
        cancel: None,
    };
    let reports = sim.execute(&plan, &actions, &mut hooks).expect("run");
    assert_eq!(announced, reports);
    assert_eq!(reports[0].outcome, Outcome::Placed, "{:?}", reports[0]);
    assert_eq!(reports[1].outcome, Outcome::Unreachable, "{:?}", reports[1]);
    // The placed action was told while the arm was still to move (frames came after it).
    assert!(
        frames_before[0] > 0 && frames_before[0] < n_frames.get(),
        "{frames_before:?}"
    );
}

fn episode_hash() -> String {
    let scene = two_cubes();
    let actions = [action("a", [0.50, 0.05, 0.01]), action("b", [0.40, 0.25, 0.02])];
    run(&scene, &actions, &SimConfig::default()).state_hash
}

#[test]
fn the_same_episode_twice_gives_the_same_state_hash() {
    assert_eq!(episode_hash(), episode_hash());
}

/// Runs this test binary twice more, each printing the episode's hash: two processes, one hash.
#[test]
fn the_same_episode_in_two_processes_gives_the_same_state_hash() {
    const PRINT: &str = "SREM_SIM_PRINT_STATE_HASH";
    if std::env::var_os(PRINT).is_some() {
        println!("state_hash={}", episode_hash());
        return;
    }
    let exe = std::env::current_exe().expect("test binary");
    let name = "tests::executor::the_same_episode_in_two_processes_gives_the_same_state_hash";
    let hash_of_a_process = || {
        let out = std::process::Command::new(&exe)
            .args([name, "--exact", "--nocapture", "--test-threads=1"])
            .env(PRINT, "1")
            .output()
            .expect("run the test binary");
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        text.lines()
            .find_map(|l| l.split("state_hash=").nth(1).map(|h| h.trim().to_string()))
            .unwrap_or_else(|| panic!("no hash printed: {text}"))
    };
    let first = hash_of_a_process();
    assert_eq!(first, hash_of_a_process());
    assert_eq!(first, episode_hash());
}
