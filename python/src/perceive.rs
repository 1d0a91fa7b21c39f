//! `srem.perceive`, `srem.render` and `srem.Camera`: RGB-D images as numpy arrays into
//! `srem_perceive` (the CLI's `srem perceive --rgb --depth --camera`), and the simulator's cameras
//! rendering a scene, so a RealSense frame or a simulated one goes in alike.

use numpy::{PyArrayDyn, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::prelude::*;
use srem_perceive::{Camera, GeometricDetector, RgbdImage, View};
use srem_sim::{CameraView, RenderNoise, SimConfig, Simulator};

use crate::convert::{array, from_py, to_py};
use crate::errors::{Failure, input};
use crate::scene::PyScene;

/// A calibrated pinhole camera: intrinsics, depth units and pose in the world (docs/formats.md's
/// camera file; OpenCV axes, z-depth).
#[pyclass(module = "srem", name = "Camera", frozen)]
#[derive(Clone)]
pub(crate) struct PyCamera {
    camera: Camera,
}

#[pymethods]
impl PyCamera {
    /// The camera file at `path`.
    #[staticmethod]
    fn load(path: std::path::PathBuf) -> Result<PyCamera, Failure> {
        let text = srem::files::read_text(&path)?;
        Ok(PyCamera {
            camera: Camera::from_json(&text)?,
        })
    }

    /// The camera of a dict in the camera file's layout (width, height, fx, fy, cx, cy,
    /// depth_scale, camera_to_world).
    #[staticmethod]
    fn from_dict(value: &Bound<'_, PyAny>) -> PyResult<PyCamera> {
        Ok(PyCamera {
            camera: from_py(value, "camera")?,
        })
    }

    /// The simulator's RealSense D415 camera `name`: "top", "front", "left" or "right".
    #[staticmethod]
    fn view(name: &str) -> Result<PyCamera, Failure> {
        Ok(PyCamera {
            camera: camera_view(name)?.camera(),
        })
    }

    /// `(width, height)` in pixels.
    #[getter]
    fn size_px(&self) -> (u32, u32) {
        let [w, h] = self.camera.size_px();
        (w, h)
    }

    /// The camera file as a dict.
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.camera)
    }
}

fn camera_view(name: &str) -> Result<CameraView, Failure> {
    CameraView::from_name(name).ok_or_else(|| input(format!("no camera {name:?}: top, front, left or right")))
}

/// The scene of what the camera sees: `rgb` uint8 `[H, W, 3]`, `depth` float32 `[H, W]` z-depth in
/// metres (0 or NaN where unknown), `camera` its calibration. Objects get ids p1, p2, …
#[pyfunction]
pub(crate) fn perceive(
    py: Python<'_>,
    rgb: PyReadonlyArray3<'_, u8>,
    depth: PyReadonlyArray2<'_, f32>,
    camera: &PyCamera,
) -> PyResult<PyScene> {
    let (rgb, depth) = (rgb.as_array(), depth.as_array());
    let (h, w) = (rgb.shape()[0], rgb.shape()[1]);
    if rgb.shape()[2] != 3 || depth.shape() != [h, w] {
        return Err(input(format!(
            "rgb must be [H, W, 3] and depth [H, W] of the same size, got {:?} and {:?}",
            rgb.shape(),
            depth.shape()
        ))
        .into());
    }
    let camera = &camera.camera;
    let (Ok(width), Ok(height)) = (u32::try_from(w), u32::try_from(h)) else {
        return Err(input("the images are too large").into());
    };
    if [width, height] != camera.size_px() {
        return Err(input(format!(
            "the images are {w} × {h} pixels but the camera is {:?}",
            camera.size_px()
        ))
        .into());
    }
    let channels: Vec<u8> = rgb.iter().copied().collect();
    let pixels: Vec<[u8; 3]> = channels.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
    let scale = camera.depth_scale_m();
    // Depth in the camera's units, as its 16-bit PNG would hold it; 0 is unknown.
    let units: Vec<u16> = depth
        .iter()
        .map(|&d| {
            let u = (f64::from(d) / scale).round();
            if u.is_finite() && u > 0.0 {
                u.min(f64::from(u16::MAX)) as u16
            } else {
                0
            }
        })
        .collect();
    let image = RgbdImage::new(width, height, pixels, units).map_err(Failure::from)?;
    let scene = py.detach(|| {
        srem_perceive::perceive(
            &GeometricDetector::default(),
            &View::Camera { image: &image, camera },
            &srem_plan::Workspace::default(),
        )
    });
    Ok(PyScene::new(scene.map_err(Failure::from)?))
}

/// A rendered image as `render` returns it: colour `[H, W, 3]`, z-depth in metres `[H, W]`, the camera.
type RenderedArrays = (Py<PyArrayDyn<u8>>, Py<PyArrayDyn<f32>>, PyCamera);

/// The simulator's camera `view` ("top", "front", "left", "right") looking at `scene` once it has
/// settled: `(rgb uint8 [H, W, 3], depth float32 [H, W] metres, camera)`; `noise_seed` adds a
/// D415's depth and colour noise.
#[pyfunction]
#[pyo3(signature = (scene, view="top", noise_seed=None))]
pub(crate) fn render(py: Python<'_>, scene: &PyScene, view: &str, noise_seed: Option<u64>) -> PyResult<RenderedArrays> {
    let camera = camera_view(view)?.camera();
    let noise = noise_seed.map(RenderNoise::d415);
    let rendered = py.detach(|| -> Result<srem_sim::Rendered, Failure> {
        let mut sim = Simulator::new(&scene.scene, &SimConfig::default(), &srem_robot::HOME_JOINTS)?;
        sim.settle();
        Ok(sim.render(&camera, noise.as_ref())?)
    })?;
    let [w, h] = rendered.image.size_px();
    let (w, h) = (w as usize, h as usize);
    let rgb: Vec<u8> = rendered.image.rgb().iter().flatten().copied().collect();
    let scale = camera.depth_scale_m();
    let depth: Vec<f32> = rendered
        .image
        .depth()
        .iter()
        .map(|&u| (f64::from(u) * scale) as f32)
        .collect();
    Ok((
        array(py, &[h, w, 3], rgb)?,
        array(py, &[h, w], depth)?,
        PyCamera { camera },
    ))
}
