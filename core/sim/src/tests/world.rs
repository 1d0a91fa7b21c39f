//! The world without the arm: settling, stacks, suction with a lone kinematic cup, determinism.

use rapier3d::prelude::{Pose, Rotation};
use srem_plan::{Object, Scene};

use crate::world::{Seal, World, v3};
use crate::{DT_S, SimConfig, SimError};

pub(crate) fn object(id: &str, category: &str, size: [f64; 3], position: [f64; 3]) -> Object {
    Object {
        id: id.into(),
        category: category.into(),
        color: "red".into(),
        rgb: None,
        size,
        position,
        yaw: 0.0,
    }
}

pub(crate) fn scene(objects: Vec<Object>) -> Scene {
    Scene {
        objects,
        ..Scene::empty()
    }
}

/// The cup pointing down with its face at `p`.
fn down(p: [f64; 3]) -> Pose {
    Pose::from_parts(v3(p), Rotation::from_rotation_x(std::f32::consts::PI))
}

/// Moves the cup in a straight line with a trapezoidal speed profile (at most `speed_m_per_s`,
/// 1.2 m/s² as UR's movel), calling `each` after every step. Stops early when `stop` holds.
fn move_cup(
    world: &mut World,
    to: [f64; 3],
    speed_m_per_s: f64,
    mut each: impl FnMut(&World),
    stop: impl Fn(&World) -> bool,
) -> Option<usize> {
    let from = world.cup_pose().translation;
    let from = [from.x as f64, from.y as f64, from.z as f64];
    let d: Vec<f64> = (0..3).map(|k| to[k] - from[k]).collect();
    let length = d.iter().map(|x| x * x).sum::<f64>().sqrt();
    let accel = 1.2;
    let t_acc = (speed_m_per_s / accel).min((length / accel).sqrt());
    let v_top = accel * t_acc;
    let t_flat = ((length - accel * t_acc * t_acc) / v_top).max(0.0);
    let total = 2.0 * t_acc + t_flat;
    let n = (total / DT_S).ceil() as usize;
    let mut lost = None;
    for k in 1..=n {
        let t = (k as f64 * DT_S).min(total);
        let s = if t < t_acc {
            0.5 * accel * t * t
        } else if t < t_acc + t_flat {
            0.5 * accel * t_acc * t_acc + v_top * (t - t_acc)
        } else {
            let r = total - t;
            length - 0.5 * accel * r * r
        };
        let f = if length > 0.0 { s / length } else { 1.0 };
        world.drive_cup(down([from[0] + f * d[0], from[1] + f * d[1], from[2] + f * d[2]]));
        if let Some(i) = world.step() {
            lost = Some(i);
        }
        each(world);
        if stop(world) {
            break;
        }
    }
    lost
}

fn wait(world: &mut World, seconds: f64) {
    for _ in 0..(seconds / DT_S).round() as usize {
        world.step();
    }
}

fn never(_: &World) -> bool {
    false
}

/// Descends at 0.05 m/s to `bottom_z` until the cup touches an object; returns whether it did.
fn descend_to_contact(world: &mut World, xy: [f64; 2], bottom_z: f64) -> bool {
    move_cup(
        world,
        [xy[0], xy[1], bottom_z],
        0.05,
        |_| {},
        |w| !w.cup_touches().is_empty(),
    );
    !world.cup_touches().is_empty()
}

/// Picks the object under `xy`, lifts it to `z`, carries it to `to_xy` at 0.25 m/s, lowers it
/// until it touches something and lets go. Returns the object lost in transit, if any.
fn pick_and_place(world: &mut World, xy: [f64; 2], to_xy: [f64; 2], z: f64) -> Result<Option<usize>, Seal> {
    world.teleport_arm(down([xy[0], xy[1], z]), &[]);
    assert!(descend_to_contact(world, xy, 0.0), "no contact");
    let seal = world.suction_on();
    if !matches!(seal, Seal::Held(_)) {
        return Err(seal);
    }
    let mut lost = move_cup(world, [xy[0], xy[1], z], 0.25, |_| {}, never);
    lost = lost.or(move_cup(world, [to_xy[0], to_xy[1], z], 0.25, |_| {}, never));
    if lost.is_none() {
        lost = move_cup(
            world,
            [to_xy[0], to_xy[1], 0.0],
            0.05,
            |_| {},
            |w| w.held_touches_something(),
        );
    }
    world.release();
    move_cup(world, [to_xy[0], to_xy[1], z], 0.25, |_| {}, never);
    world.settle();
    Ok(lost)
}

#[test]
fn an_overlapping_start_names_both_objects() {
    let objects = vec![
        object("a", "cube", [0.04, 0.04, 0.04], [0.5, 0.0, 0.02]),
        object("b", "cylinder", [0.08, 0.08, 0.04], [0.52, 0.0, 0.02]),
    ];
    match World::new(&scene(objects), &SimConfig::default()) {
        Err(SimError::Overlap { a, b, depth_m }) => {
            assert_eq!((a.as_str(), b.as_str()), ("a", "b"));
            assert!(depth_m > 0.01);
        }
        other => panic!("expected an overlap, got {:?}", other.map(|_| ())),
    }
}

#[test]
fn a_held_block_weighs_its_mass_times_g_on_the_joint() {
    let objects = vec![object("a", "block", [0.04, 0.04, 0.04], [0.5, 0.0, 0.02])];
    let mut world = World::new(&scene(objects), &SimConfig::default()).expect("world");
    world.settle();
    world.teleport_arm(down([0.5, 0.0, 0.1]), &[]);
    assert!(descend_to_contact(&mut world, [0.5, 0.0], 0.0));
    assert_eq!(world.suction_on(), Seal::Held(0));
    move_cup(&mut world, [0.5, 0.0, 0.15], 0.25, |_| {}, never);
    wait(&mut world, 0.5);
    let weight_n = world.object_body(0).mass() as f64 * 9.81;
    let force_n = world.suction_force_n();
    assert!(
        (force_n - weight_n).abs() < 0.15 * weight_n,
        "{force_n} N for {weight_n} N"
    );
}

#[test]
fn a_carried_block_lags_the_cup_by_at_most_2_mm() {
    let objects = vec![object("a", "block", [0.04, 0.04, 0.04], [0.4, -0.2, 0.02])];
    let mut world = World::new(&scene(objects), &SimConfig::default()).expect("world");
    world.settle();
    world.teleport_arm(down([0.4, -0.2, 0.1]), &[]);
    assert!(descend_to_contact(&mut world, [0.4, -0.2], 0.0));
    assert_eq!(world.suction_on(), Seal::Held(0));
    move_cup(&mut world, [0.4, -0.2, 0.2], 0.25, |_| {}, never);
    let offset = world.cup_pose().inverse() * *world.object_body(0).position();
    let mut worst_m: f64 = 0.0;
    move_cup(
        &mut world,
        [0.6, 0.3, 0.2],
        0.25,
        |w| {
            let expected = (w.cup_pose() * offset).translation;
            let lag = (w.object_body(0).translation() - expected).length() as f64;
            worst_m = worst_m.max(lag);
        },
        never,
    );
    assert!(worst_m <= 2e-3, "lag {worst_m} m");
    assert_eq!(world.held(), Some(0));
}

#[test]
fn a_cube_released_half_over_a_cylinder_edge_falls() {
    let objects = vec![
        object("cyl", "cylinder", [0.08, 0.08, 0.04], [0.5, 0.1, 0.02]),
        object("cube", "cube", [0.04, 0.04, 0.04], [0.5, -0.1, 0.02]),
    ];
    let mut world = World::new(&scene(objects), &SimConfig::default()).expect("world");
    world.settle();
    // The cube's centre 5 mm past the cylinder's rim: more than half of it hangs in the air.
    let lost = pick_and_place(&mut world, [0.5, -0.1], [0.5, 0.1 + 0.045], 0.2).expect("picked");
    assert_eq!(lost, None);
    let cube = &world.object_states()[1];
    assert!(cube.tilt_deg > 30.0 || cube.position[2] < 0.03, "{cube:?}");
}

#[test]
fn a_heavy_object_on_weak_suction_is_dropped_in_transit() {
    let objects = vec![object("heavy", "cylinder", [0.08, 0.08, 0.04], [0.4, 0.0, 0.02])];
    let mut config = SimConfig::default();
    // The cylinder weighs about 1.5 N; the cup holds 1 N.
    config.suction.force_limit_n = 1.0;
    let mut world = World::new(&scene(objects), &config).expect("world");
    world.settle();
    let lost = pick_and_place(&mut world, [0.4, 0.0], [0.6, 0.2], 0.2).expect("sealed");
    assert_eq!(lost, Some(0));
    let state = &world.object_states()[0];
    let moved_to = ((state.position[0] - 0.6).powi(2) + (state.position[1] - 0.2).powi(2)).sqrt();
    assert!(moved_to > 0.05, "{state:?}");
}

#[test]
fn the_same_object_on_the_default_suction_is_carried() {
    let objects = vec![object("heavy", "cylinder", [0.08, 0.08, 0.04], [0.4, 0.0, 0.02])];
    let mut world = World::new(&scene(objects), &SimConfig::default()).expect("world");
    world.settle();
    let lost = pick_and_place(&mut world, [0.4, 0.0], [0.6, 0.2], 0.2).expect("sealed");
    assert_eq!(lost, None);
    let state = &world.object_states()[0];
    assert!(
        ((state.position[0] - 0.6).powi(2) + (state.position[1] - 0.2).powi(2)).sqrt() < 0.01,
        "{state:?}"
    );
}

#[test]
fn a_block_put_in_a_bowl_ends_inside_it() {
    let objects = vec![
        object("bowl", "bowl", [0.15, 0.15, 0.05], [0.55, 0.15, 0.025]),
        object("block", "block", [0.04, 0.04, 0.04], [0.4, -0.15, 0.02]),
    ];
    let mut world = World::new(&scene(objects), &SimConfig::default()).expect("world");
    world.settle();
    pick_and_place(&mut world, [0.4, -0.15], [0.56, 0.16], 0.25).expect("picked");
    let scene = world.scene_now();
    let (bowl, block) = (&scene.objects[0], &scene.objects[1]);
    let inside = block.footprint().intersection_area(&bowl.footprint()) / block.footprint().area();
    assert!(inside > 0.8, "{inside}: {block:?}");
    // It rests in the bowl, on its 4 mm floor or against the foot of its wall: not on the rim
    // (0.05 up), and not sunk through the floor to the table (centre 0.02 up).
    assert!(block.position[2] > 0.0225 && block.position[2] < 0.03, "{block:?}");
}

#[test]
fn with_suction_disabled_nothing_is_held() {
    let objects = vec![object("a", "block", [0.04, 0.04, 0.04], [0.5, 0.0, 0.02])];
    let mut config = SimConfig::default();
    config.suction.enabled = false;
    let mut world = World::new(&scene(objects), &config).expect("world");
    world.settle();
    assert_eq!(
        pick_and_place(&mut world, [0.5, 0.0], [0.6, 0.1], 0.2),
        Err(Seal::Refused)
    );
}

#[test]
fn a_cup_over_a_ring_hole_does_not_seal_but_over_its_body_does() {
    let objects = vec![object("r", "ring", [0.08, 0.08, 0.02], [0.5, 0.0, 0.01])];
    let mut world = World::new(&scene(objects), &SimConfig::default()).expect("world");
    world.settle();
    world.teleport_arm(down([0.5, 0.0, 0.1]), &[]);
    // Through the hole to the table: no object under the cup.
    move_cup(&mut world, [0.5, 0.0, 0.0], 0.05, |_| {}, |w| w.cup_touches_table());
    assert!(world.cup_touches_table());
    assert_ne!(world.suction_on(), Seal::Held(0));
    let objects = vec![object("r", "ring", [0.08, 0.08, 0.02], [0.5, 0.0, 0.01])];
    let mut world = World::new(&scene(objects), &SimConfig::default()).expect("world");
    world.settle();
    world.teleport_arm(down([0.5, 0.028, 0.1]), &[]);
    assert!(descend_to_contact(&mut world, [0.5, 0.028], 0.0));
    assert_eq!(world.suction_on(), Seal::Held(0));
}

fn episode() -> (String, Vec<crate::ObjectState>) {
    let objects = vec![
        object("cyl", "cylinder", [0.08, 0.08, 0.04], [0.5, 0.1, 0.02]),
        object("cube", "cube", [0.04, 0.04, 0.02], [0.45, -0.1, 0.01]),
        object("ring", "ring", [0.04, 0.04, 0.02], [0.35, 0.3, 0.01]),
    ];
    let mut world = World::new(&scene(objects), &SimConfig::default()).expect("world");
    world.settle();
    pick_and_place(&mut world, [0.45, -0.1], [0.5, 0.13], 0.2).expect("picked");
    (world.state_hash(), world.object_states())
}

#[test]
fn the_same_episode_twice_gives_the_same_state_hash() {
    let (h1, s1) = episode();
    let (h2, s2) = episode();
    assert_eq!(h1, h2);
    assert_eq!(s1, s2);
    assert_eq!(h1.len(), 16);
}

#[test]
fn tilt_is_measured_modulo_the_objects_symmetry() {
    use crate::shapes::ShapeKind;
    use crate::world::yaw_tilt;
    let on_its_side = Rotation::from_axis_angle(rapier3d::prelude::Vector::X, std::f32::consts::FRAC_PI_2);
    let upside_down = Rotation::from_axis_angle(rapier3d::prelude::Vector::X, std::f32::consts::PI);
    let cube = [0.04, 0.04, 0.04];
    assert!(yaw_tilt(on_its_side, ShapeKind::Box, cube).1 < 0.05);
    // A flat block on its side stands on a face of another height: that is a tilt.
    assert!((yaw_tilt(on_its_side, ShapeKind::Box, [0.04, 0.04, 0.02]).1 - 90.0).abs() < 0.05);
    assert!(yaw_tilt(upside_down, ShapeKind::Cylinder, [0.08, 0.08, 0.04]).1 < 0.05);
    assert!((yaw_tilt(upside_down, ShapeKind::Bowl, [0.15, 0.15, 0.05]).1 - 180.0).abs() < 0.05);
    assert!((yaw_tilt(on_its_side, ShapeKind::Cylinder, [0.04, 0.04, 0.04]).1 - 90.0).abs() < 0.05);
}

#[test]
fn a_stack_of_three_cubes_rests_ten_seconds_with_under_half_a_millimetre_of_drift() {
    let cube = [0.04, 0.04, 0.04];
    let objects = vec![
        object("bottom", "cube", cube, [0.5, 0.1, 0.02]),
        object("middle", "cube", cube, [0.5, 0.1, 0.06]),
        object("top", "cube", cube, [0.5, 0.1, 0.10]),
    ];
    let mut world = World::new(&scene(objects), &SimConfig::default()).expect("world");
    let settle = world.settle();
    assert!(settle.settled, "{settle:?}");
    let rested: Vec<[f64; 3]> = world.object_states().iter().map(|s| s.position).collect();
    wait(&mut world, 10.0);
    for (s, before) in world.object_states().iter().zip(&rested) {
        let drift_m = ((s.position[0] - before[0]).powi(2)
            + (s.position[1] - before[1]).powi(2)
            + (s.position[2] - before[2]).powi(2))
        .sqrt();
        assert!(drift_m < 5e-4, "{} drifted {drift_m} m in 10 s", s.id);
    }
}
