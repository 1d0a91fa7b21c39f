//! Times `perceive_image` on one 640 × 480 test card (the tests' table A, D415 noise), and a 640 × 320
//! heightmap of the same objects, until
//! `srem bench perceive` can render one with the simulator: `cargo run --release -p srem-perceive
//! --example bench_perceive`.

#[path = "../tests/draw/mod.rs"]
mod draw;

use std::time::Instant;

use draw::{
    BLUE, GREEN, Noise, ORANGE, PURPLE, RED, Table, Thing, YELLOW, bowl, cube, cuboid, cylinder, draw_camera,
    draw_heightmap, ring, top_down_camera,
};
use srem_perceive::{GeometricDetector, HeightmapGrid, View, perceive};
use srem_plan::Workspace;

fn main() {
    let thing = |solid, rgb| Thing { solid, rgb };
    let things = vec![
        thing(cube([0.40, -0.15], 0.04, 0.02, 0.3), RED),
        thing(cylinder([0.60, 0.10], 0.08, 0.04), BLUE),
        thing(ring([0.45, 0.15]), GREEN),
        thing(bowl([0.62, -0.22]), YELLOW),
        thing(cuboid([0.36, 0.30], [0.07, 0.05, 0.05], -0.5), ORANGE),
        thing(cube([0.55, -0.02], 0.05, 0.05, 0.0), PURPLE),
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
    let cpu_ms = cpu_ms_per_run(cpu_before, n_runs);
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
    let cpu_ms = cpu_ms_per_run(cpu_before, n_runs);
    println!(
        "perceive 640 × 320 heightmap: {n_objects} objects, CPU {} ms per map",
        cpu_ms.map_or("unknown".to_string(), |c| format!("{c:.1}"))
    );
}

/// CPU milliseconds per run of the `n_runs` since `cpu_before` (`cpu_ticks`), when known.
fn cpu_ms_per_run(cpu_before: Option<u64>, n_runs: usize) -> Option<f64> {
    cpu_ticks()
        .zip(cpu_before)
        .map(|(after, before)| (after - before) as f64 * 10.0 / n_runs as f64)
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
