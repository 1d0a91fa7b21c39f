//! `srem perceive`: an RGB-D image (from files, or rendered by the simulator's cameras) → a
//! version-1 scene of what is on the table (docs/formats.md's `srem perceive` contract).

use std::path::PathBuf;

use anyhow::Context as _;
use srem_core::{Scene, Workspace};
use srem_perceive::{Camera, GeometricDetector, HeightmapGrid, View, perceive};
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
