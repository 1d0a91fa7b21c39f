//! The cameras: what they render is what perception reads back, from above and as a heightmap.

use srem_perceive::{GeometricDetector, HeightmapGrid, View, perceive};
use srem_plan::Scene;
use srem_robot::HOME_JOINTS;

use super::world::{object, scene};
use crate::{CameraView, RenderNoise, SimConfig, Simulator};

fn table() -> Scene {
    let mut objects = vec![
        object("c", "cube", [0.04, 0.04, 0.04], [0.35, -0.25, 0.02]),
        object("y", "cylinder", [0.08, 0.08, 0.04], [0.55, 0.25, 0.02]),
        object("r", "ring", [0.08, 0.08, 0.02], [0.62, -0.1, 0.01]),
        object("b", "bowl", [0.15, 0.15, 0.05], [0.45, 0.0, 0.025]),
    ];
    for (o, color) in objects.iter_mut().zip(["red", "blue", "yellow", "green"]) {
        o.color = color.into();
    }
    objects[0].yaw = 0.4;
    scene(objects)
}

/// Every object of `truth` is found once, within 1 cm, with its colour and category.
fn check(truth: &Scene, seen: &Scene) {
    assert_eq!(seen.objects.len(), truth.objects.len(), "{:#?}", seen.objects);
    for t in &truth.objects {
        let found = seen
            .objects
            .iter()
            .find(|s| (s.position[0] - t.position[0]).hypot(s.position[1] - t.position[1]) < 0.01)
            .unwrap_or_else(|| panic!("{} not found in {:#?}", t.id, seen.objects));
        assert_eq!(found.color, t.color, "{found:?} for {t:?}");
        assert_eq!(found.category, t.category, "{found:?} for {t:?}");
        for k in 0..3 {
            assert!((found.size[k] - t.size[k]).abs() < 0.01, "{found:?} for {t:?}");
        }
    }
}

fn settled(scene: &Scene) -> Simulator {
    let mut sim = Simulator::new(scene, &SimConfig::default(), &HOME_JOINTS).expect("world");
    sim.settle();
    sim
}

#[test]
fn the_top_camera_sees_every_object_with_its_colour_category_and_size() {
    let truth = table();
    let sim = settled(&truth);
    for noise in [None, Some(RenderNoise::d415(7))] {
        let camera = CameraView::Top.camera();
        let rendered = sim.render(&camera, noise.as_ref()).expect("render");
        assert!(rendered.object_idx.contains(&Some(3)), "the bowl is in view");
        let view = View::Camera {
            image: &rendered.image,
            camera: &camera,
        };
        let seen = perceive(&GeometricDetector::default(), &view, &truth.workspace).expect("perceive");
        check(&truth, &seen);
    }
}

#[test]
fn the_heightmap_sees_every_object() {
    let truth = table();
    let sim = settled(&truth);
    let map = sim.render_heightmap(&HeightmapGrid::srem(), None).expect("render");
    let seen = perceive(&GeometricDetector::default(), &View::Heightmap(&map), &truth.workspace).expect("perceive");
    check(&truth, &seen);
}

#[test]
fn the_same_seed_gives_the_same_noisy_image() {
    let sim = settled(&table());
    let camera = CameraView::Front.camera();
    let a = sim.render(&camera, Some(&RenderNoise::d415(3))).expect("render");
    let b = sim.render(&camera, Some(&RenderNoise::d415(3))).expect("render");
    let c = sim.render(&camera, Some(&RenderNoise::d415(4))).expect("render");
    assert_eq!(a.image.depth(), b.image.depth());
    assert_ne!(a.image.depth(), c.image.depth());
    // The front camera looks down at the table from beyond its far edge: much of its view is the
    // table; past the table's edges it sees nothing (depth 0).
    let seen = a.image.depth().iter().filter(|d| **d > 0).count();
    assert!(
        seen > a.image.depth().len() / 3 && seen < a.image.depth().len(),
        "{seen}"
    );
}

#[test]
fn culling_gives_the_image_that_testing_every_surface_gives() {
    let sim = settled(&table());
    for view in [CameraView::Top, CameraView::Front, CameraView::Left, CameraView::Right] {
        let camera = view.camera();
        let culled = sim.render_culled(&camera, None, true).expect("render");
        let every = sim.render_culled(&camera, None, false).expect("render");
        assert_eq!(culled.image, every.image, "{view:?}");
        assert_eq!(culled.object_idx, every.object_idx, "{view:?}");
    }
    for grid in [HeightmapGrid::srem(), HeightmapGrid::ravens()] {
        let culled = sim.render_heightmap_culled(&grid, None, true).expect("render");
        let every = sim.render_heightmap_culled(&grid, None, false).expect("render");
        // NaN cells (nothing below) compare by their bits.
        let bits = |m: &srem_perceive::Heightmap| m.z_m().iter().map(|z| z.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&culled), bits(&every));
        assert_eq!(culled.rgb(), every.rgb());
    }
}

#[test]
fn the_table_top_cast_once_gives_the_image_that_casting_every_ray_gives() {
    // Objects at the workspace's corners and edges, and cells past the table's edges: the cached
    // table hit must be parry's wherever it is used.
    let mut objects = table().objects;
    objects.extend([
        object("e1", "cube", [0.04, 0.04, 0.04], [0.27, -0.48, 0.02]),
        object("e2", "cylinder", [0.05, 0.05, 0.03], [0.73, 0.48, 0.015]),
        object("e3", "block", [0.06, 0.03, 0.03], [0.74, -0.2, 0.015]),
    ]);
    let sim = settled(&scene(objects));
    assert!(sim.heightmap_casts_table_once());
    let bits = |m: &srem_perceive::Heightmap| m.z_m().iter().map(|z| z.to_bits()).collect::<Vec<_>>();
    // A grid wider than the table: some rays miss it, some graze its edges.
    let wide = HeightmapGrid {
        min_corner_m: [0.18, -0.58],
        ..HeightmapGrid::ravens()
    };
    for grid in [HeightmapGrid::srem(), HeightmapGrid::ravens(), wide] {
        for noise in [None, Some(RenderNoise::d415(9))] {
            let once = sim
                .render_heightmap_with(&grid, noise.as_ref(), true, true)
                .expect("render");
            let every = sim
                .render_heightmap_with(&grid, noise.as_ref(), true, false)
                .expect("render");
            assert_eq!(bits(&once), bits(&every), "{grid:?} {noise:?}");
            assert_eq!(once.rgb(), every.rgb(), "{grid:?} {noise:?}");
        }
    }
    let wide_map = sim.render_heightmap(&wide, None).expect("render");
    assert!(
        wide_map.z_m().iter().any(|z| z.is_nan()),
        "the wide grid sees past the table"
    );
}

#[test]
fn the_noise_has_the_sigma_it_is_given() {
    let sim = settled(&table());
    let grid = HeightmapGrid::srem();
    let clean = sim.render_heightmap(&grid, None).expect("render");
    let noisy = sim
        .render_heightmap(&grid, Some(&RenderNoise::d415(5)))
        .expect("render");
    let d: Vec<f64> = clean
        .z_m()
        .iter()
        .zip(noisy.z_m())
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(a, b)| f64::from(*b) - f64::from(*a))
        .collect();
    let mean = d.iter().sum::<f64>() / d.len() as f64;
    let sigma = (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / d.len() as f64).sqrt();
    assert!(mean.abs() < 1e-4, "{mean}");
    assert!((sigma - 0.002).abs() < 0.0001, "{sigma}");
}

#[test]
fn rounding_without_libm_rounds_as_round_does() {
    let mut x = -300.0;
    while x < 300.0 {
        for v in [x, x + 0.5, x - 0.5, x + 0.49999999999999994, x + 1e-9] {
            assert_eq!(crate::render::round_half_away(v), v.round(), "{v}");
        }
        x += 0.25;
    }
    assert_eq!(crate::render::round_half_away(f64::NAN).clamp(0.0, 255.0) as u8, 0);
}

#[test]
fn issue_15_a_ring_far_off_the_top_cameras_axis_is_a_ring_and_a_cylinder_a_cylinder() {
    // Seen 0.4 m off the axis, the ring's 16 mm hole shows only a sliver of the table; the
    // cylinder's edge beside the table must not pass for one.
    let mut objects = vec![
        object("r", "ring", [0.04, 0.04, 0.02], [0.5, 0.4, 0.01]),
        object("y", "cylinder", [0.08, 0.08, 0.04], [0.54, -0.41, 0.02]),
        object("c", "cube", [0.04, 0.04, 0.02], [0.45, 0.3, 0.01]),
    ];
    for (o, color) in objects.iter_mut().zip(["red", "blue", "green"]) {
        o.color = color.into();
    }
    let truth = scene(objects);
    let sim = settled(&truth);
    let camera = CameraView::Top.camera();
    for seed in [None, Some(1), Some(2), Some(3)] {
        let noise = seed.map(RenderNoise::d415);
        let rendered = sim.render(&camera, noise.as_ref()).expect("render");
        let view = View::Camera {
            image: &rendered.image,
            camera: &camera,
        };
        let seen = perceive(&GeometricDetector::default(), &view, &truth.workspace).expect("perceive");
        check(&truth, &seen);
    }
}
