//! The category colliders: holes, hollows and masses from the geometry.

use rapier3d::parry::query::Ray;
use rapier3d::prelude::{Pose, Vector};

use super::{ShapeKind, shape};

fn hits_from_above(kind: ShapeKind, size: [f64; 3], x: f32, y: f32) -> Option<f32> {
    let s = shape(kind, size);
    let ray = Ray::new(Vector::new(x, y, 1.0), Vector::new(0.0, 0.0, -1.0));
    s.cast_ray(&Pose::IDENTITY, &ray, 2.0, true).map(|toi| 1.0 - toi)
}

#[test]
fn a_ring_has_a_hole_through_it() {
    let size = [0.08, 0.08, 0.02];
    assert_eq!(hits_from_above(ShapeKind::Ring, size, 0.0, 0.0), None);
    let top = hits_from_above(ShapeKind::Ring, size, 0.028, 0.0);
    assert!(top.is_some_and(|z| (z - 0.01).abs() < 1e-4), "{top:?}");
}

#[test]
fn a_bowl_is_hollow_with_a_floor() {
    let size = [0.15, 0.15, 0.05];
    let floor = hits_from_above(ShapeKind::Bowl, size, 0.0, 0.0);
    // The floor is 4 mm thick at the bottom of the 5 cm box.
    assert!(floor.is_some_and(|z| (z - (-0.025 + 0.004)).abs() < 1e-4), "{floor:?}");
    let s = shape(ShapeKind::Bowl, size);
    let inside_the_hollow = Vector::new(0.0, 0.0, 0.0);
    assert!(!s.contains_local_point(inside_the_hollow));
}

#[test]
fn kinds_follow_the_noun() {
    assert_eq!(ShapeKind::of("Cylinders"), ShapeKind::Cylinder);
    assert_eq!(ShapeKind::of("bowl"), ShapeKind::Bowl);
    assert_eq!(ShapeKind::of("teapot"), ShapeKind::Box);
    assert!(ShapeKind::of("tray").is_container());
    assert_eq!(ShapeKind::Ring.yaw_period_rad([0.04, 0.04, 0.02]), None);
}

#[test]
fn a_block_of_4_cm_weighs_50_g_at_the_default_density() {
    let s = shape(ShapeKind::Box, [0.04, 0.04, 0.04]);
    let mass_kg = s
        .mass_properties(crate::SimConfig::default().density_kg_per_m3 as f32)
        .mass();
    assert!((mass_kg - 0.05).abs() < 0.002, "{mass_kg}");
}

#[test]
fn a_ring_top_faces_straight_up_everywhere_on_its_annulus() {
    for size in [[0.04, 0.04, 0.02], [0.08, 0.08, 0.02], [0.06, 0.04, 0.03]] {
        let s = shape(ShapeKind::Ring, size);
        for k in 0..64 {
            let a = std::f32::consts::TAU * k as f32 / 64.0;
            let r = 0.7;
            let (x, y) = (r * a.cos() * size[0] as f32 / 2.0, r * a.sin() * size[1] as f32 / 2.0);
            let ray = Ray::new(Vector::new(x, y, 1.0), Vector::new(0.0, 0.0, -1.0));
            let hit = s.cast_ray_and_get_normal(&Pose::IDENTITY, &ray, 2.0, true);
            assert!(
                hit.is_some_and(|h| h.normal.z > 0.999),
                "size {size:?} at ({x}, {y}): {hit:?}"
            );
        }
    }
}
