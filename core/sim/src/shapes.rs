//! The collider of each catalogue category, in the object's own frame (origin at the centre of its
//! `size` box, z up).
//!
//! Cubes, blocks, boxes and any unknown noun are boxes; cylinders and mugs are parry's cylinders
//! (24-sided prisms when their section is an ellipse);
//! cones and pyramids convex hulls; a ring is 16 convex segments around a real hole (inner radius
//! 0.4 of the outer); a bowl, a plate and a tray are concave compounds (a floor plus wall pieces)
//! that hold what is put in them (a round floor is parry's cylinder too). Prisms and hulls rather
//! than parry's rounded primitives give flat faces with full contact manifolds, so resting objects
//! stay put; but a load on a many-sided hull's flat top sinks through it, hence the cylinders.

use rapier3d::prelude::{Pose, SharedShape, Vector};
pub(crate) use srem_robot::ShapeKind;
use srem_robot::{RING_INNER_FRACTION, RING_SEGMENTS as SEGMENTS, wall_m};

/// Sides of the prisms that stand for round solids.
const ROUND_SIDES: usize = 24;
/// A bowl's floor radius over its rim radius.
const BOWL_FLOOR_FRACTION: f64 = 0.5;
/// A plate's floor radius over its rim radius: a flat plate with a low rim.
const PLATE_FLOOR_FRACTION: f64 = 0.85;

fn v(x: f64, y: f64, z: f64) -> Vector {
    Vector::new(x as f32, y as f32, z as f32)
}

/// The points of an elliptic ring of `n` vertices with radii `rx`, `ry` at height `z`, starting at
/// angle `phase`.
fn ellipse(rx: f64, ry: f64, z: f64, n: usize, phase: f64) -> impl Iterator<Item = Vector> {
    (0..n).map(move |k| {
        let a = phase + std::f64::consts::TAU * k as f64 / n as f64;
        v(rx * a.cos(), ry * a.sin(), z)
    })
}

fn hull(points: &[Vector]) -> SharedShape {
    // Hulls here are of well-spread prisms and wedges; a degenerate one (a size near zero, which
    // the scene reader rejects) falls back to a small box rather than failing.
    SharedShape::convex_hull(points).unwrap_or_else(|| SharedShape::cuboid(1e-3, 1e-3, 1e-3))
}

/// A straight solid of elliptic section, `2·hz` tall: parry's own cylinder (turned from its y axis
/// to z) when the section is a circle, else a prism. Something resting on a many-sided hull's flat
/// top sinks through it (a 4 cm cube through a 24- or 12-sided prism's top in about a second), so
/// every flat round face that may carry a load is a true cylinder where it can be.
fn straight_round(rx: f64, ry: f64, hz: f64) -> SharedShape {
    if (rx - ry).abs() > 1e-6 {
        return prism(rx, ry, hz, 1.0);
    }
    let z_up = Pose::from_parts(
        Vector::ZERO,
        rapier3d::prelude::Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2),
    );
    SharedShape::compound(vec![(z_up, SharedShape::cylinder(hz as f32, rx as f32))])
}

/// A prism or frustum between two elliptic rings (`r_bottom` at `-hz`, `r_top` at `+hz`).
fn prism(rx: f64, ry: f64, hz: f64, top_fraction: f64) -> SharedShape {
    let points: Vec<Vector> = ellipse(rx, ry, -hz, ROUND_SIDES, 0.0)
        .chain(ellipse(rx * top_fraction, ry * top_fraction, hz, ROUND_SIDES, 0.0))
        .collect();
    hull(&points)
}

/// One wedge of an annulus between angles `a0` and `a1`: inner and outer radii at the bottom
/// (`z0`) and at the top (`z1`), scaled by `sx`, `sy` along x and y.
#[allow(clippy::too_many_arguments)]
fn wedge(a0: f64, a1: f64, inner: [f64; 2], outer: [f64; 2], z: [f64; 2], scale: [f64; 2]) -> SharedShape {
    let mut points = Vec::with_capacity(8);
    for a in [a0, a1] {
        for (level, &zl) in z.iter().enumerate() {
            for r in [inner[level], outer[level]] {
                points.push(v(scale[0] * r * a.cos(), scale[1] * r * a.sin(), zl));
            }
        }
    }
    hull(&points)
}

/// An annulus (or a frustum's wall) as `SEGMENTS` wedges.
fn annulus(inner: [f64; 2], outer: [f64; 2], z: [f64; 2], scale: [f64; 2]) -> Vec<(Pose, SharedShape)> {
    (0..SEGMENTS)
        .map(|k| {
            let a0 = std::f64::consts::TAU * k as f64 / SEGMENTS as f64;
            let a1 = std::f64::consts::TAU * (k + 1) as f64 / SEGMENTS as f64;
            (Pose::IDENTITY, wedge(a0, a1, inner, outer, z, scale))
        })
        .collect()
}

/// A round container: a floor disc of `floor_fraction` of the rim radius and walls from the
/// floor's edge out to the rim.
fn round_container(size: [f64; 3], floor_fraction: f64) -> SharedShape {
    let hz = size[2] / 2.0;
    let t = wall_m(size);
    // Unit radii, scaled to the ellipse of the footprint.
    let scale = [size[0] / 2.0, size[1] / 2.0];
    let t_rel = t / scale[0].min(scale[1]);
    let floor_rx = scale[0] * floor_fraction;
    let floor_ry = scale[1] * floor_fraction;
    let floor_at = Pose::from_translation(v(0.0, 0.0, -hz + t / 2.0));
    let mut parts = if (floor_rx - floor_ry).abs() > 1e-6 {
        vec![(floor_at, prism(floor_rx, floor_ry, t / 2.0, 1.0))]
    } else {
        // parry's cylinder, turned from its y axis to z (see `straight_round`).
        let z_up = rapier3d::prelude::Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2);
        vec![(
            Pose::from_parts(floor_at.translation, z_up),
            SharedShape::cylinder((t / 2.0) as f32, floor_rx as f32),
        )]
    };
    parts.extend(annulus(
        [floor_fraction - t_rel, 1.0 - t_rel],
        [floor_fraction, 1.0],
        [-hz, hz],
        scale,
    ));
    SharedShape::compound(parts)
}

/// A tray: a floor box and four walls along its edges.
fn tray(size: [f64; 3]) -> SharedShape {
    let [hx, hy, hz] = [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0];
    let t = wall_m(size);
    let box_at = |c: [f64; 3], h: [f64; 3]| {
        (
            Pose::from_translation(v(c[0], c[1], c[2])),
            SharedShape::cuboid(h[0] as f32, h[1] as f32, h[2] as f32),
        )
    };
    SharedShape::compound(vec![
        box_at([0.0, 0.0, -hz + t / 2.0], [hx, hy, t / 2.0]),
        box_at([hx - t / 2.0, 0.0, 0.0], [t / 2.0, hy, hz]),
        box_at([-hx + t / 2.0, 0.0, 0.0], [t / 2.0, hy, hz]),
        box_at([0.0, hy - t / 2.0, 0.0], [hx - t, t / 2.0, hz]),
        box_at([0.0, -hy + t / 2.0, 0.0], [hx - t, t / 2.0, hz]),
    ])
}

/// The collider shape of an object of this family and full extents `size` (metres).
pub(crate) fn shape(kind: ShapeKind, size: [f64; 3]) -> SharedShape {
    let [hx, hy, hz] = [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0];
    match kind {
        ShapeKind::Box => SharedShape::cuboid(hx as f32, hy as f32, hz as f32),
        ShapeKind::Cylinder => straight_round(hx, hy, hz),
        ShapeKind::Cone => {
            let mut points: Vec<Vector> = ellipse(hx, hy, -hz, ROUND_SIDES, 0.0).collect();
            points.push(v(0.0, 0.0, hz));
            hull(&points)
        }
        ShapeKind::Pyramid => hull(&[
            v(-hx, -hy, -hz),
            v(hx, -hy, -hz),
            v(hx, hy, -hz),
            v(-hx, hy, -hz),
            v(0.0, 0.0, hz),
        ]),
        ShapeKind::Ring => SharedShape::compound(annulus([RING_INNER_FRACTION; 2], [1.0; 2], [-hz, hz], [hx, hy])),
        ShapeKind::Bowl => round_container(size, BOWL_FLOOR_FRACTION),
        ShapeKind::Plate => round_container(size, PLATE_FLOOR_FRACTION),
        ShapeKind::Tray => tray(size),
    }
}

#[cfg(test)]
mod tests;
