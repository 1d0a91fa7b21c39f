//! `srem perceive`: an RGB-D image (from files, or rendered by the simulator's cameras) → a
//! version-1 scene of what is on the table (docs/formats.md's `srem perceive` contract).

use std::path::PathBuf;

use anyhow::Context as _;
use srem_perceive::{Camera, GeometricDetector, HeightmapGrid, View, perceive};
use srem_plan::{Scene, Workspace};
use srem_sim::{CameraView, RenderNoise, SimConfig, Simulator};

/// Arguments of `srem perceive`.
#[derive(Debug, clap::Args)]
pub(crate) struct PerceiveArgs {
    /// The colour image: an 8-bit RGB PNG.
    #[arg(long, requires_all = ["depth", "camera"], conflicts_with = "scene")]
    rgb: Option<PathBuf>,
    /// The depth image: a 16-bit PNG of depth along the optical axis in the camera's depth units.
    #[arg(long, requires = "rgb")]
    depth: Option<PathBuf>,
    /// The camera file (docs/formats.md).
    #[arg(long, requires = "rgb")]
    camera: Option<PathBuf>,
    /// Render this scene with the simulator's camera instead of reading images.
    #[arg(long, requires = "render")]
    scene: Option<PathBuf>,
    /// With `--scene`: `top`, `front`, `left`, `right` (RealSense D415 views) or `heightmap`
    /// (Ravens' top-down 640 × 320 grid at 1.5625 mm).
    #[arg(long, value_name = "VIEW", requires = "scene")]
    render: Option<String>,
    /// With `--render`: add a RealSense D415's depth and colour noise drawn from this seed.
    #[arg(long, value_name = "SEED", requires = "render")]
    noise: Option<u64>,
    /// Also write the images (and the camera file) into this folder.
    #[arg(long, value_name = "DIR")]
    save_images: Option<PathBuf>,
    /// Print the scene as JSON.
    #[arg(long)]
    pub(crate) json: bool,
}

pub(crate) fn run(args: PerceiveArgs) -> anyhow::Result<()> {
    let scene = match (&args.rgb, &args.scene) {
        (Some(rgb), _) => from_files(&args, rgb)?,
        (None, Some(scene_path)) => rendered(&args, scene_path)?,
        (None, None) => anyhow::bail!("give --rgb, --depth and --camera, or --scene and --render"),
    };
    if args.json {
        crate::outln!("{}", serde_json::to_string_pretty(&scene)?);
    } else {
        crate::outln!("{} objects", scene.objects.len());
        for o in &scene.objects {
            crate::outln!(
                "{}: {} {} at ({:.3}, {:.3}), {:.0} × {:.0} × {:.0} mm, yaw {:.1}°",
                o.id,
                o.color,
                o.category,
                o.position[0],
                o.position[1],
                1000.0 * o.size[0],
                1000.0 * o.size[1],
                1000.0 * o.size[2],
                o.yaw.to_degrees()
            );
        }
    }
    Ok(())
}

fn from_files(args: &PerceiveArgs, rgb: &std::path::Path) -> anyhow::Result<Scene> {
    let (Some(depth), Some(camera_path)) = (&args.depth, &args.camera) else {
        anyhow::bail!("--rgb needs --depth and --camera");
    };
    let camera = Camera::from_json(&crate::files::read_text(camera_path)?)
        .with_context(|| format!("in {}", camera_path.display()))?;
    let image = crate::images::read_rgbd(rgb, depth)?;
    anyhow::ensure!(
        image.size_px() == camera.size_px(),
        "the images are {:?} pixels but {} describes a {:?} camera",
        image.size_px(),
        camera_path.display(),
        camera.size_px()
    );
    if let Some(dir) = &args.save_images {
        save_camera_images(dir, &image, &camera)?;
    }
    let view = View::Camera {
        image: &image,
        camera: &camera,
    };
    Ok(perceive(&GeometricDetector::default(), &view, &Workspace::default())?)
}

fn rendered(args: &PerceiveArgs, scene_path: &std::path::Path) -> anyhow::Result<Scene> {
    let truth = crate::files::read_scene(scene_path)?;
    let view_name = args.render.as_deref().unwrap_or("top");
    let noise = args.noise.map(RenderNoise::d415);
    let mut sim = Simulator::new(&truth, &SimConfig::default(), &srem_robot::HOME_JOINTS)
        .with_context(|| format!("loading {} into the simulator", scene_path.display()))?;
    sim.settle();
    if view_name == "heightmap" {
        let grid = HeightmapGrid::srem();
        let map = sim.render_heightmap(&grid, noise.as_ref())?;
        if let Some(dir) = &args.save_images {
            let bytes = crate::images::colors_png(grid.n_cols as u32, grid.n_rows as u32, map.rgb())?;
            crate::files::write_atomic(&dir.join("heightmap-rgb.png"), &bytes)?;
        }
        return Ok(perceive(
            &GeometricDetector::default(),
            &View::Heightmap(&map),
            &truth.workspace,
        )?);
    }
    let view = CameraView::from_name(view_name)
        .with_context(|| format!("--render {view_name:?}: expected top, front, left, right or heightmap"))?;
    let camera = view.camera();
    let rendered = sim.render(&camera, noise.as_ref())?;
    if let Some(dir) = &args.save_images {
        save_camera_images(dir, &rendered.image, &camera)?;
    }
    let view = View::Camera {
        image: &rendered.image,
        camera: &camera,
    };
    Ok(perceive(&GeometricDetector::default(), &view, &truth.workspace)?)
}

/// `rgb.png`, `depth.png` and `camera.json` in `dir`, ready for `srem perceive --rgb … --depth …
/// --camera …`.
fn save_camera_images(dir: &std::path::Path, image: &srem_perceive::RgbdImage, camera: &Camera) -> anyhow::Result<()> {
    crate::files::write_atomic(&dir.join("rgb.png"), &crate::images::rgb_png(image)?)?;
    crate::files::write_atomic(&dir.join("depth.png"), &crate::images::depth_png(image)?)?;
    crate::files::write_atomic(&dir.join("camera.json"), camera.to_json().as_bytes())?;
    eprintln!("wrote rgb.png, depth.png and camera.json to {}", dir.display());
    Ok(())
}

/// Arguments of `srem bench perceive`.
#[derive(Debug, clap::Args)]
pub(crate) struct BenchPerceiveArgs {
    #[command(flatten)]
    episodes: crate::suite_args::EpisodeArgs,
    /// Add a RealSense D415's seeded depth and colour noise (the episode's seed).
    #[arg(long)]
    noise: bool,
    /// Which views: `top` (the D415 above the table), `heightmap`, or both, comma-separated.
    #[arg(long, default_value = "top,heightmap")]
    views: String,
}

/// What one view found on the benchmark's scenes.
#[derive(Default)]
struct ViewTally {
    n_objects: usize,
    n_found: usize,
    /// Objects whose whole box the view sees (every corner inside the image), and of those, found.
    n_in_view: usize,
    n_found_in_view: usize,
    n_color: usize,
    n_category_known: usize,
    n_category: usize,
    n_extra: usize,
    /// (true category, perceived category) of the category mistakes, with counts.
    confusions: std::collections::BTreeMap<(String, String), usize>,
    render_s: Vec<f64>,
    perceive_s: Vec<f64>,
    /// CPU time of the rendering thread per render (the machine may be shared), when known.
    render_cpu_s: Vec<f64>,
}

/// This thread's CPU time so far, seconds (Linux's `/proc/thread-self/schedstat`; `None` elsewhere).
fn thread_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 * 1e-9)
}

/// Whether every corner of `object`'s box (at its pose) lies inside `camera`'s image.
fn in_view(camera: &Camera, object: &srem_plan::Object) -> bool {
    let [width, height] = camera.size_px().map(f64::from);
    let (s, c) = object.yaw.sin_cos();
    let half = object.size.map(|e| 0.5 * e);
    (0..8).all(|corner| {
        let sign = |bit: usize| if corner & bit == 0 { -1.0 } else { 1.0 };
        let (dx, dy, dz) = (sign(1) * half[0], sign(2) * half[1], sign(4) * half[2]);
        let p = [
            object.position[0] + c * dx - s * dy,
            object.position[1] + s * dx + c * dy,
            object.position[2] + dz,
        ];
        camera
            .pixel_from_world(p)
            .is_some_and(|[u, v, _]| (0.0..=width).contains(&u) && (0.0..=height).contains(&v))
    })
}

/// Whether `perceived` names `truth`'s category: the same noun, or a name for the same shape. The
/// catalogue's "block" is a box with three equal sides, which is a cube by shape (perception names
/// a box with a square footprint a cube, and an oblong one a block).
fn category_right(truth: &srem_plan::Object, perceived: &str) -> bool {
    let [a, b, c] = truth.size;
    let equal_sides = (a - b).abs() < 1e-3 && (a - c).abs() < 1e-3;
    perceived == truth.category || (truth.category == "block" && equal_sides && perceived == "cube")
}

/// Categories perception can name from shape alone.
const NAMED_BY_SHAPE: [&str; 7] = ["ring", "bowl", "tray", "plate", "cylinder", "cube", "block"];

fn median_ms(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    1000.0 * v[v.len() / 2]
}

pub(crate) fn bench(args: &BenchPerceiveArgs) -> anyhow::Result<()> {
    let (suites, splits) = args.episodes.suites_and_splits()?;
    let views: Vec<String> = args
        .views
        .split(',')
        .map(|v| v.trim().to_string())
        .filter(|v| !v.is_empty())
        .collect();
    for v in &views {
        anyhow::ensure!(
            v == "heightmap" || CameraView::from_name(v).is_some(),
            "--views {v:?}: expected top, front, left, right or heightmap"
        );
    }
    let mut tallies: Vec<ViewTally> = views.iter().map(|_| ViewTally::default()).collect();
    for &suite in &suites {
        for &split in &splits {
            for index in 0..args.episodes.episodes {
                let episode = srem_eval::generate(suite, split, index, args.episodes.seed)?;
                let mut sim = Simulator::new(&episode.scene, &SimConfig::default(), &srem_robot::HOME_JOINTS)?;
                sim.settle();
                // The truth is where the physics let each object come to rest.
                let mut truth = episode.scene.clone();
                for (o, s) in truth.objects.iter_mut().zip(sim.object_states()) {
                    o.position = s.position;
                    o.yaw = s.yaw;
                }
                let noise = args.noise.then(|| RenderNoise::d415(episode.seed));
                for (view_name, tally) in views.iter().zip(&mut tallies) {
                    let cpu_started = thread_cpu_s();
                    let started = std::time::Instant::now();
                    let (seen, render_s) = if view_name == "heightmap" {
                        let map = sim.render_heightmap(&HeightmapGrid::srem(), noise.as_ref())?;
                        let render_s = started.elapsed().as_secs_f64();
                        if let (Some(a), Some(b)) = (cpu_started, thread_cpu_s()) {
                            tally.render_cpu_s.push(b - a);
                        }
                        (
                            perceive(&GeometricDetector::default(), &View::Heightmap(&map), &truth.workspace)?,
                            render_s,
                        )
                    } else {
                        let camera = CameraView::from_name(view_name).context("checked above")?.camera();
                        let rendered = sim.render(&camera, noise.as_ref())?;
                        let render_s = started.elapsed().as_secs_f64();
                        if let (Some(a), Some(b)) = (cpu_started, thread_cpu_s()) {
                            tally.render_cpu_s.push(b - a);
                        }
                        let view = View::Camera {
                            image: &rendered.image,
                            camera: &camera,
                        };
                        (
                            perceive(&GeometricDetector::default(), &view, &truth.workspace)?,
                            render_s,
                        )
                    };
                    tally.render_s.push(render_s);
                    tally.perceive_s.push(started.elapsed().as_secs_f64() - render_s);
                    let mut matched = vec![false; seen.objects.len()];
                    let camera = CameraView::from_name(view_name).map(CameraView::camera);
                    for o in &truth.objects {
                        tally.n_objects += 1;
                        // A heightmap sees the whole workspace.
                        let whole = camera.as_ref().is_none_or(|c| in_view(c, o));
                        tally.n_in_view += usize::from(whole);
                        let best = seen
                            .objects
                            .iter()
                            .enumerate()
                            .map(|(k, s)| (k, o.footprint().iou(&s.footprint())))
                            .max_by(|a, b| a.1.total_cmp(&b.1));
                        let Some((k, _)) = best.filter(|(_, overlap)| *overlap >= 0.7) else {
                            continue;
                        };
                        matched[k] = true;
                        let s = &seen.objects[k];
                        tally.n_found += 1;
                        tally.n_found_in_view += usize::from(whole);
                        tally.n_color += usize::from(s.color == o.color);
                        if NAMED_BY_SHAPE.contains(&o.category.as_str()) {
                            tally.n_category_known += 1;
                            let right = category_right(o, &s.category);
                            tally.n_category += usize::from(right);
                            if !right {
                                *tally
                                    .confusions
                                    .entry((o.category.clone(), s.category.clone()))
                                    .or_default() += 1;
                            }
                        }
                    }
                    tally.n_extra += matched.iter().filter(|m| !**m).count();
                }
            }
        }
    }
    let pct = |a: usize, b: usize| if b == 0 { 0.0 } else { 100.0 * a as f64 / b as f64 };
    crate::outln!(
        "{} episodes per suite and split, seed {}, {}",
        args.episodes.episodes,
        args.episodes.seed,
        if args.noise { "D415 noise" } else { "no noise" }
    );
    crate::outln!(
        "{:<10} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9} {:>7} {:>10} {:>14} {:>11}",
        "view",
        "objects",
        "found %",
        "in view",
        "found %",
        "colour %",
        "category %",
        "extra",
        "render ms",
        "cpu ms (mean)",
        "perceive ms"
    );
    for (view_name, t) in views.iter().zip(&mut tallies) {
        let cpu = if t.render_cpu_s.is_empty() {
            "-".to_string()
        } else {
            // The kernel counts a thread's time at scheduler ticks: the mean, not a median of ticks.
            format!(
                "{:.1}",
                1000.0 * t.render_cpu_s.iter().sum::<f64>() / t.render_cpu_s.len() as f64
            )
        };
        crate::outln!(
            "{:<10} {:>8} {:>8.1} {:>8} {:>8.1} {:>8.1} {:>9.1} {:>7} {:>10.1} {:>14} {:>11.1}",
            view_name,
            t.n_objects,
            pct(t.n_found, t.n_objects),
            t.n_in_view,
            pct(t.n_found_in_view, t.n_in_view),
            pct(t.n_color, t.n_found),
            pct(t.n_category, t.n_category_known),
            t.n_extra,
            median_ms(&mut t.render_s),
            cpu,
            median_ms(&mut t.perceive_s)
        );
    }
    for (view_name, t) in views.iter().zip(&tallies) {
        let mut confusions: Vec<_> = t.confusions.iter().collect();
        confusions.sort_by(|a, b| b.1.cmp(a.1));
        let text: Vec<String> = confusions
            .iter()
            .take(6)
            .map(|((a, b), n)| format!("{a} as {b} ×{n}"))
            .collect();
        if !text.is_empty() {
            crate::outln!("{view_name} category mistakes: {}", text.join(", "));
        }
    }
    crate::outln!(
        "found: true objects with a detection of footprint IoU ≥ 0.7, of all and of those whose whole box is in view; \
         colour, category: of those found (category of the catalogue's shapes; a block with three equal sides is a \
         cube); extra: detections matching no object; times: medians per image, one thread (wall; and the \
         mean of the rendering thread's CPU time, which a shared machine inflates less)"
    );
    Ok(())
}
