//! Times `perceive_image` on one 640 × 480 test card (the tests' table A, D415 noise), and a 640 × 320
//! heightmap of the same objects, until
//! `srem bench perceive` can render one with the simulator: `cargo run --release -p srem-perceive
//! --example bench_perceive`.

#[path = "../tests/draw/mod.rs"]
mod draw;

use std::time::Instant;

use draw::{Noise, Solid, Table, Thing, draw_camera, draw_heightmap, top_down_camera};
use srem_core::Workspace;
use srem_perceive::{GeometricDetector, HeightmapGrid, View, perceive};

fn main() {
    let thing = |solid, rgb| Thing { solid, rgb };
    let things = vec![
        thing(
            Solid::Cuboid {
                center: [0.40, -0.15],
                size: [0.04, 0.04, 0.02],
                yaw: 0.3,
            },
            [255, 87, 89],
        ),
        thing(
            Solid::Cylinder {
                center: [0.60, 0.10],
                diameter: 0.08,
                height: 0.04,
            },
            [78, 121, 167],
        ),
        thing(
            Solid::Ring {
                center: [0.45, 0.15],
                diameter: 0.04,
                inner_diameter: 0.016,
                height: 0.02,
            },
            [89, 169, 79],
        ),
        thing(
            Solid::Bowl {
                center: [0.62, -0.22],
                diameter: 0.15,
                height: 0.05,
                floor_diameter: 0.08,
                floor_height: 0.008,
                rim_width: 0.005,
            },
            [237, 201, 72],
        ),
        thing(
            Solid::Cuboid {
                center: [0.36, 0.30],
                size: [0.07, 0.05, 0.05],
                yaw: -0.5,
            },
            [242, 142, 43],
        ),
        thing(
            Solid::Cuboid {
                center: [0.55, -0.02],
                size: [0.05, 0.05, 0.05],
                yaw: 0.0,
            },
            [176, 122, 161],
        ),
    ];
    let camera = top_down_camera([0.5, 0.0, 0.68], 0.0, 0.0);
    let image = draw_camera(&things, &Table::flat(), &camera, Noise::d415(1));
    let n_runs = 50;
    let cpu_before = cpu_ticks();
    let mut ms = Vec::with_capacity(n_runs);
    let mut n_objects = 0;
    for _ in 0..n_runs {
        let start = Instant::now();
        let scene = srem_perceive::perceive_image(&image, &camera).expect("a scene");
        ms.push(start.elapsed().as_secs_f64() * 1e3);
        n_objects = scene.objects.len();
    }
    let cpu_ms = cpu_ticks()
        .zip(cpu_before)
        .map(|(after, before)| (after - before) as f64 * 10.0 / n_runs as f64);
    ms.sort_by(f64::total_cmp);
    println!(
        "perceive 640 × 480: {n_objects} objects, wall median {:.2} ms, min {:.2} ms, max {:.2} ms over {n_runs} runs; \
         CPU {} ms per image",
        ms[n_runs / 2],
        ms[0],
        ms[n_runs - 1],
        cpu_ms.map_or("unknown".to_string(), |c| format!("{c:.1}"))
    );

    let map = draw_heightmap(&things, HeightmapGrid::srem(), [105, 100, 95], Noise::d415(2));
    let detector = GeometricDetector::default();
    let cpu_before = cpu_ticks();
    for _ in 0..n_runs {
        let scene = perceive(&detector, &View::Heightmap(&map), &Workspace::default()).expect("a scene");
        n_objects = scene.objects.len();
    }
    let cpu_ms = cpu_ticks()
        .zip(cpu_before)
        .map(|(after, before)| (after - before) as f64 * 10.0 / n_runs as f64);
    println!(
        "perceive 640 × 320 heightmap: {n_objects} objects, CPU {} ms per map",
        cpu_ms.map_or("unknown".to_string(), |c| format!("{c:.1}"))
    );
}

/// User + system CPU time of this process in clock ticks (1/100 s on Linux), from `/proc/self/stat`:
/// on a shared machine, wall time says more about the neighbours than about perception.
fn cpu_ticks() -> Option<u64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name (which is in parentheses and may hold spaces).
    let rest = stat.rsplit_once(')')?.1;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let utime: u64 = fields.get(11)?.parse().ok()?;
    let stime: u64 = fields.get(12)?.parse().ok()?;
    Some(utime + stime)
}
