//! Perception on test cards no renderer of the project made (see `draw`): flat and tilted tables,
//! a straight and a turned camera, an orthographic heightmap on both grids, with and without
//! seeded D415-like noise. Each truth object must be found with a box IoU ≥ 0.7, its colour word
//! and its category right, and nothing else may be found.

mod draw;

use draw::{
    BLUE, BROWN, CYAN, GRAY, GREEN, Noise, ORANGE, PINK, PURPLE, RED, Solid, Table, Thing, WHITE, YELLOW, bowl, cube,
    cuboid, cylinder, draw_camera, draw_heightmap, ring, top_down_camera,
};
use rand::{Rng as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;
use srem_perceive::{Camera, GeometricDetector, HeightmapGrid, View, perceive};
use srem_plan::{Object, Scene, Workspace};

/// A thing with what perception should say about it.
struct Truth {
    thing: Thing,
    color: &'static str,
    category: &'static str,
}

fn truth(solid: Solid, rgb: [u8; 3], color: &'static str, category: &'static str) -> Truth {
    Truth {
        thing: Thing { solid, rgb },
        color,
        category,
    }
}

/// Benchmark-sized objects of every seen kind, a block, a tall cube, a cone and two touching cubes of
/// different colours.
fn table_a() -> Vec<Truth> {
    vec![
        truth(cube([0.40, -0.15], 0.04, 0.02, 0.3), RED, "red", "cube"),
        truth(cylinder([0.60, 0.10], 0.08, 0.04), BLUE, "blue", "cylinder"),
        truth(ring([0.45, 0.15]), GREEN, "green", "ring"),
        truth(bowl([0.62, -0.22]), YELLOW, "yellow", "bowl"),
        truth(
            cuboid([0.36, 0.30], [0.07, 0.05, 0.05], -0.5),
            ORANGE,
            "orange",
            "block",
        ),
        truth(cube([0.55, -0.02], 0.05, 0.05, 0.0), PURPLE, "purple", "cube"),
        truth(cube([0.30, 0.05], 0.04, 0.02, 0.0), PINK, "pink", "cube"),
        truth(cube([0.34, 0.05], 0.04, 0.02, 0.0), CYAN, "cyan", "cube"),
        truth(
            Solid::Cone {
                center: [0.50, 0.22],
                diameter: 0.05,
                height: 0.06,
            },
            BROWN,
            "brown",
            "object",
        ),
    ]
}

/// Another layout: touching objects of different heights and colours, a plate, rings and a bowl
/// near the edges of the view.
fn table_b() -> Vec<Truth> {
    vec![
        truth(cylinder([0.50, 0.20], 0.08, 0.04), GRAY, "gray", "cylinder"),
        truth(cube([0.50 + 0.06, 0.20], 0.04, 0.02, 0.0), YELLOW, "yellow", "cube"),
        truth(cube([0.32, -0.25], 0.04, 0.02, 0.7), WHITE, "white", "cube"),
        truth(ring([0.68, -0.05]), BROWN, "brown", "ring"),
        truth(ring([0.30, 0.12]), BLUE, "blue", "ring"),
        truth(bowl([0.45, -0.05]), RED, "red", "bowl"),
        truth(cylinder([0.66, -0.27], 0.16, 0.01), GREEN, "green", "plate"),
        truth(cuboid([0.68, 0.32], [0.05, 0.07, 0.05], 0.2), PINK, "pink", "block"),
    ]
}

/// The truth object in the world, and its box as the scene convention writes it.
fn truth_object(t: &Truth, table: &Table) -> Object {
    let c = t.thing.solid.center();
    let world = table.world_from_table([c[0], c[1], 0.0]);
    let (size_xy, yaw) = t.thing.solid.footprint_box();
    let h = t.thing.solid.height();
    Object {
        id: String::new(),
        category: t.category.into(),
        color: t.color.into(),
        rgb: Some(t.thing.rgb),
        size: [size_xy[0], size_xy[1], h],
        position: [world[0], world[1], 0.5 * h],
        yaw,
    }
}

fn corners(o: &Object) -> Vec<[f64; 2]> {
    let (s, c) = o.yaw.sin_cos();
    [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
        .iter()
        .map(|k| {
            let (a, b) = (0.5 * k[0] * o.size[0], 0.5 * k[1] * o.size[1]);
            [o.position[0] + c * a - s * b, o.position[1] + s * a + c * b]
        })
        .collect()
}

fn area(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    0.5 * (0..n)
        .map(|i| p[i][0] * p[(i + 1) % n][1] - p[i][1] * p[(i + 1) % n][0])
        .sum::<f64>()
        .abs()
}

/// Intersection of two convex counter-clockwise polygons (Sutherland–Hodgman).
fn clip(subject: &[[f64; 2]], clipper: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut out = subject.to_vec();
    for i in 0..clipper.len() {
        let (a, b) = (clipper[i], clipper[(i + 1) % clipper.len()]);
        let inside = |p: [f64; 2]| (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= 0.0;
        let cut = |p: [f64; 2], q: [f64; 2]| {
            let (d1, d2) = (
                (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]),
                (b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]),
            );
            let t = d1 / (d1 - d2);
            [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]
        };
        let input = std::mem::take(&mut out);
        for j in 0..input.len() {
            let (p, q) = (input[j], input[(j + 1) % input.len()]);
            match (inside(p), inside(q)) {
                (true, true) => out.push(q),
                (true, false) => out.push(cut(p, q)),
                (false, true) => {
                    out.push(cut(p, q));
                    out.push(q);
                }
                (false, false) => {}
            }
        }
        if out.is_empty() {
            break;
        }
    }
    out
}

/// IoU of two oriented boxes standing on the table.
fn box_iou(a: &Object, b: &Object) -> f64 {
    let (pa, pb) = (corners(a), corners(b));
    let overlap = clip(&pa, &pb);
    let inter = if overlap.len() >= 3 { area(&overlap) } else { 0.0 } * a.size[2].min(b.size[2]);
    let (va, vb) = (area(&pa) * a.size[2], area(&pb) * b.size[2]);
    inter / (va + vb - inter)
}

/// What was found of the truth, to be printed and checked.
#[derive(Debug, Default)]
struct Tally {
    n_truth: usize,
    n_found: usize,
    n_color: usize,
    n_category: usize,
    n_extra: usize,
    iou_sum: f64,
    iou_min: f64,
    failures: Vec<String>,
}

impl Tally {
    fn add(&mut self, name: &str, scene: &Scene, truths: &[Truth], table: &Table) {
        let mut used = vec![false; scene.objects.len()];
        for t in truths {
            self.n_truth += 1;
            let want = truth_object(t, table);
            let best = scene
                .objects
                .iter()
                .enumerate()
                .filter(|(k, _)| !used[*k])
                .map(|(k, o)| (k, box_iou(&want, o)))
                .max_by(|a, b| a.1.total_cmp(&b.1));
            let Some((k, iou)) = best.filter(|(_, iou)| *iou >= 0.7) else {
                self.failures.push(format!(
                    "{name}: {} {} not found (best IoU {:?})",
                    t.color,
                    t.category,
                    best.map(|b| b.1)
                ));
                continue;
            };
            used[k] = true;
            let got = &scene.objects[k];
            self.n_found += 1;
            self.iou_sum += iou;
            self.iou_min = if self.n_found == 1 { iou } else { self.iou_min.min(iou) };
            if got.color == t.color {
                self.n_color += 1;
            } else {
                self.failures.push(format!(
                    "{name}: {} {} seen as colour {} (rgb {:?})",
                    t.color, t.category, got.color, got.rgb
                ));
            }
            if got.category == t.category {
                self.n_category += 1;
            } else {
                self.failures
                    .push(format!("{name}: {} {} seen as a {}", t.color, t.category, got.category));
            }
        }
        for (k, o) in scene.objects.iter().enumerate() {
            if !used[k] {
                self.n_extra += 1;
                self.failures.push(format!(
                    "{name}: found an extra {} {} at {:?} size {:?}",
                    o.color, o.category, o.position, o.size
                ));
            }
        }
    }

    fn percent(&self, n: usize) -> f64 {
        100.0 * n as f64 / self.n_truth.max(1) as f64
    }

    fn check(&self, what: &str) {
        self.report(what);
        assert!(self.failures.is_empty(), "{what}:\n{}", self.failures.join("\n"));
    }

    fn report(&self, what: &str) {
        let pct = |n: usize| self.percent(n);
        eprintln!(
            "{what}: found {:.1} % (IoU ≥ 0.7, mean IoU {:.3}, least {:.3}), colour {:.1} %, category {:.1} %, extra {}",
            pct(self.n_found),
            self.iou_sum / self.n_found.max(1) as f64,
            self.iou_min,
            pct(self.n_color),
            pct(self.n_category),
            self.n_extra
        );
        for f in &self.failures {
            eprintln!("  {f}");
        }
    }
}

fn things(truths: &[Truth]) -> Vec<Thing> {
    truths.iter().map(|t| t.thing).collect()
}

fn perceive_camera(truths: &[Truth], table: &Table, camera: &Camera, noise: Noise) -> Scene {
    let image = draw_camera(&things(truths), table, camera, noise);
    perceive_image(&image, camera).expect("a valid scene")
}

/// What the geometric detector makes of `image` from `camera` over the default workspace.
fn perceive_image(image: &srem_perceive::RgbdImage, camera: &Camera) -> srem_perceive::Result<Scene> {
    perceive(
        &GeometricDetector::default(),
        &View::Camera { image, camera },
        &Workspace::default(),
    )
}

#[test]
fn a_straight_camera_over_a_flat_table_finds_every_object() {
    let camera = top_down_camera([0.5, 0.0, 0.68], 0.0, 0.0);
    check_both_tables_without_noise(&Table::flat(), &camera, "straight camera, flat table, no noise");
}

/// Tables A and B drawn on `table` through `camera` without noise must be perceived (`what`
/// names the case).
fn check_both_tables_without_noise(table: &Table, camera: &Camera, what: &str) {
    let mut tally = Tally::default();
    for (name, truths) in [("table A", table_a()), ("table B", table_b())] {
        tally.add(
            name,
            &perceive_camera(&truths, table, camera, Noise::NONE),
            &truths,
            table,
        );
    }
    tally.check(what);
}

#[test]
fn a_tilted_table_and_a_turned_camera_are_perceived_alike() {
    // The table leans 3° and sits 1 cm up; the camera looks 4° off vertical.
    let table = Table::tilted(0.7, 3f64.to_radians(), 0.01);
    let camera = top_down_camera([0.5, 0.0, 0.68], 2.0, 4f64.to_radians());
    check_both_tables_without_noise(&table, &camera, "turned camera, tilted table, no noise");
}

#[test]
fn seeded_d415_noise_changes_little() {
    let mut tally = Tally::default();
    let cases = [
        (Table::flat(), top_down_camera([0.5, 0.0, 0.68], 0.0, 0.0)),
        (
            Table::tilted(-1.0, 2f64.to_radians(), -0.005),
            top_down_camera([0.5, 0.0, 0.68], 0.5, 3f64.to_radians()),
        ),
    ];
    for (k, (table, camera)) in cases.iter().enumerate() {
        for (name, truths) in [("table A", table_a()), ("table B", table_b())] {
            let scene = perceive_camera(&truths, table, camera, Noise::d415(k as u64 + 1));
            tally.add(&format!("{name}, case {k}"), &scene, &truths, table);
        }
    }
    tally.check("D415 noise (depth 2 mm, colour 3)");
}

#[test]
fn heightmaps_on_both_grids_give_the_same_objects() {
    let table = Table::flat();
    let mut tally = Tally::default();
    for (grid, noise) in [
        (HeightmapGrid::srem(), Noise::NONE),
        (HeightmapGrid::ravens(), Noise::NONE),
        (HeightmapGrid::srem(), Noise::d415(7)),
    ] {
        for (name, truths) in [("table A", table_a()), ("table B", table_b())] {
            let map = draw_heightmap(&things(&truths), grid, table.rgb, noise);
            let scene = perceive(
                &GeometricDetector::default(),
                &View::Heightmap(&map),
                &Workspace::default(),
            )
            .expect("a valid scene");
            tally.add(&format!("{name}, {} mm", grid.pixel_m * 1e3), &scene, &truths, &table);
        }
    }
    tally.check("heightmaps");
}

#[test]
fn the_perceived_scene_is_a_valid_version_1_scene_with_p_ids() {
    let camera = top_down_camera([0.5, 0.0, 0.68], 0.0, 0.0);
    let scene = perceive_camera(&table_a(), &Table::flat(), &camera, Noise::NONE);
    let ids: Vec<&str> = scene.objects.iter().map(|o| o.id.as_str()).collect();
    let want: Vec<String> = (1..=scene.objects.len()).map(|k| format!("p{k}")).collect();
    assert_eq!(ids, want.iter().map(String::as_str).collect::<Vec<_>>());
    let again = Scene::from_json(&scene.to_json()).expect("reads back");
    assert_eq!(again, scene);
    for o in &scene.objects {
        assert!(
            (o.position[2] - 0.5 * o.size[2]).abs() < 1e-12,
            "stands on the table: {o:?}"
        );
    }
}

#[test]
fn an_empty_table_has_no_objects_and_a_blank_image_no_table() {
    let camera = top_down_camera([0.5, 0.0, 0.68], 0.0, 0.0);
    let scene = perceive_camera(&[], &Table::flat(), &camera, Noise::d415(3));
    assert!(scene.objects.is_empty(), "{:?}", scene.objects);
    let blank = srem_perceive::RgbdImage::new(640, 480, vec![[0; 3]; 640 * 480], vec![0; 640 * 480]).expect("sizes");
    let err = perceive_image(&blank, &camera).expect_err("nothing to see");
    assert!(err.to_string().contains("no table plane"), "{err}");
}

/// The catalogue's objects (srem-plan's `bench/catalog.rs`, sizes in metres) as solids, with the
/// noun their shape gives: the catalogue's 4 cm `block` is a cube, its 7 × 5 cm `box` a block, a
/// mug a cylinder, a cone and a pyramid plain objects.
fn catalogue_solid(kind: usize, center: [f64; 2], yaw: f64) -> (Solid, &'static str) {
    match kind {
        0 => (ring(center), "ring"),
        1 => (cube(center, 0.04, 0.02, yaw), "cube"),
        2 => (cylinder(center, 0.08, 0.04), "cylinder"),
        3 => (bowl(center), "bowl"),
        4 => (cube(center, 0.04, 0.04, yaw), "cube"),
        5 => (cuboid(center, [0.07, 0.05, 0.05], yaw), "block"),
        6 => (cylinder(center, 0.16, 0.01), "plate"),
        7 => (cylinder(center, 0.06, 0.08), "cylinder"),
        8 => (
            Solid::Cone {
                center,
                diameter: 0.05,
                height: 0.06,
            },
            "object",
        ),
        9 => (
            Solid::Pyramid {
                center,
                side: 0.05,
                height: 0.04,
                yaw,
            },
            "object",
        ),
        _ => (
            Solid::Tray {
                center,
                size: [0.18, 0.12, 0.02],
                yaw,
                wall: 0.006,
                floor_height: 0.004,
            },
            "tray",
        ),
    }
}

const N_KINDS: usize = 11;

const PALETTE: &[([u8; 3], &str)] = &[
    (BLUE, "blue"),
    (RED, "red"),
    (GREEN, "green"),
    (YELLOW, "yellow"),
    (BROWN, "brown"),
    (GRAY, "gray"),
    (CYAN, "cyan"),
    (ORANGE, "orange"),
    (PURPLE, "purple"),
    (PINK, "pink"),
    (WHITE, "white"),
];

/// `n` catalogue objects at seeded random places (at least 1 cm apart) and colours, wholly within
/// the part of the table the camera sees well: x ∈ [0.27, 0.73], y ∈ [−0.37, 0.37].
fn random_layout(seed: u64, n: usize) -> Vec<Truth> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut placed: Vec<Truth> = Vec::new();
    let mut reaches: Vec<f64> = Vec::new();
    for _attempt in 0..1000 {
        if placed.len() == n {
            break;
        }
        let kind = rng.random_range(0..N_KINDS);
        let yaw = rng.random_range(0.0..std::f64::consts::TAU);
        let (probe, _) = catalogue_solid(kind, [0.0, 0.0], yaw);
        let (size, _) = probe.footprint_box();
        let reach = 0.5 * (size[0] * size[0] + size[1] * size[1]).sqrt();
        // The whole footprint on the heightmap's grid and well inside the camera's view.
        let (x, y) = (0.25 + 0.02 + reach, 0.37 - reach);
        let center = [rng.random_range(x..1.0 - x), rng.random_range(-y..y)];
        let clear = placed.iter().zip(&reaches).all(|(t, r)| {
            let c = t.thing.solid.center();
            ((c[0] - center[0]).powi(2) + (c[1] - center[1]).powi(2)).sqrt() > r + reach + 0.01
        });
        if !clear {
            continue;
        }
        let (solid, category) = catalogue_solid(kind, center, yaw);
        let (rgb, color) = PALETTE[rng.random_range(0..PALETTE.len())];
        placed.push(truth(solid, rgb, color, category));
        reaches.push(reach);
    }
    placed
}

/// Seeded random layouts of catalogue objects, seen by a straight and a turned camera over flat
/// and leaning tables, with and without noise, and as heightmaps: the figures the issue asks for.
#[test]
fn random_catalogue_layouts_are_perceived() {
    let layouts: Vec<Vec<Truth>> = (0..12).map(|k| random_layout(100 + k, 6)).collect();
    let (mut clean, mut noisy, mut maps) = (Tally::default(), Tally::default(), Tally::default());
    for (k, truths) in layouts.iter().enumerate() {
        let (table, camera) = if k % 2 == 0 {
            (Table::flat(), top_down_camera([0.5, 0.0, 0.68], 0.0, 0.0))
        } else {
            (
                Table::tilted(k as f64, 2.5f64.to_radians(), 0.004),
                top_down_camera([0.5, 0.0, 0.68], 0.3 * k as f64, 3f64.to_radians()),
            )
        };
        let name = format!("layout {k}");
        clean.add(
            &name,
            &perceive_camera(truths, &table, &camera, Noise::NONE),
            truths,
            &table,
        );
        noisy.add(
            &name,
            &perceive_camera(truths, &table, &camera, Noise::d415(k as u64)),
            truths,
            &table,
        );
        let map = draw_heightmap(
            &things(truths),
            HeightmapGrid::srem(),
            [105, 100, 95],
            Noise::d415(50 + k as u64),
        );
        let scene = perceive(
            &GeometricDetector::default(),
            &View::Heightmap(&map),
            &Workspace::default(),
        )
        .expect("a valid scene");
        maps.add(&name, &scene, truths, &Table::flat());
    }
    for (what, tally) in [
        ("random layouts, camera", &clean),
        ("random layouts, camera + D415 noise", &noisy),
        ("random layouts, heightmap + noise", &maps),
    ] {
        tally.report(what);
        assert!(
            tally.percent(tally.n_found) >= 97.0,
            "{what}: {}",
            tally.failures.join("\n")
        );
        assert!(
            tally.percent(tally.n_color) >= 97.0,
            "{what}: {}",
            tally.failures.join("\n")
        );
        assert!(
            tally.percent(tally.n_category) >= 95.0,
            "{what}: {}",
            tally.failures.join("\n")
        );
        assert!(tally.n_extra == 0, "{what}: {}", tally.failures.join("\n"));
    }
}

/// A detector that reports what it was given: `perceive` must work with any `Detector`.
struct Fixed(Vec<srem_perceive::Detection>);

impl srem_perceive::Detector for Fixed {
    fn detect(&self, _view: &View<'_>) -> srem_perceive::Result<Vec<srem_perceive::Detection>> {
        Ok(self.0.clone())
    }
}

#[test]
fn any_detector_makes_a_scene_and_detections_off_the_workspace_are_left_out() {
    let detection = |x: f64, category: &str| srem_perceive::Detection {
        category: category.into(),
        color: "red".into(),
        rgb: [250, 90, 90],
        center_in_world_m: [x, 0.1],
        yaw_rad: 0.2,
        size_m: [0.04, 0.03, 0.02],
    };
    let detector = Fixed(vec![
        detection(0.4, "mug"),
        detection(0.9, "cube"),
        detection(0.6, "cube"),
    ]);
    let map = draw_heightmap(&[], HeightmapGrid::ravens(), [105, 100, 95], Noise::NONE);
    let scene = perceive(&detector, &View::Heightmap(&map), &Workspace::default()).expect("valid");
    let summary: Vec<(&str, &str, f64, f64)> = scene
        .objects
        .iter()
        .map(|o| (o.id.as_str(), o.category.as_str(), o.position[0], o.position[2]))
        .collect();
    assert_eq!(summary, vec![("p1", "mug", 0.4, 0.01), ("p2", "cube", 0.6, 0.01)]);
    let broken = Fixed(vec![srem_perceive::Detection {
        size_m: [0.0, 0.03, 0.02],
        ..detection(0.5, "cube")
    }]);
    let err = perceive(&broken, &View::Heightmap(&map), &Workspace::default()).expect_err("a zero size");
    assert!(err.to_string().contains("size[0]"), "{err}");
}

#[test]
fn mismatched_buffers_are_refused_with_the_image_named() {
    let err = srem_perceive::RgbdImage::new(4, 3, vec![[0; 3]; 12], vec![0; 11]).expect_err("short depth");
    assert!(err.to_string().starts_with("depth:"), "{err}");
    let camera = top_down_camera([0.5, 0.0, 0.68], 0.0, 0.0);
    let small = srem_perceive::RgbdImage::new(4, 3, vec![[0; 3]; 12], vec![680; 12]).expect("sizes");
    let err = perceive_image(&small, &camera).expect_err("not the camera's size");
    assert!(err.to_string().contains("640 × 480"), "{err}");
}
