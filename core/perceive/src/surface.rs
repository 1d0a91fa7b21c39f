//! The one input of table fitting and segmentation: a grid of samples with world points and colours.
//!
//! A camera image becomes a surface by back-projecting each pixel (neighbours are image neighbours);
//! a heightmap by placing each cell at its centre. Both paths then share every later step.

use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::image::{Heightmap, RgbdImage};

/// How far apart neighbouring samples lie on a surface.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Sampling {
    /// A heightmap: every cell the same size.
    Uniform { pixel_m: f64 },
    /// A pinhole camera: a sample at z-depth d covers about d / f metres.
    Pinhole {
        center_m: [f64; 3],
        axis: [f64; 3],
        inv_focal_px: f64,
    },
}

impl Sampling {
    /// How far world point `p` moves in (x, y) per metre of depth error: along its ray for a
    /// camera, not at all for a heightmap.
    pub(crate) fn lateral_per_depth(&self, p: [f64; 3]) -> [f64; 2] {
        match *self {
            Sampling::Uniform { .. } => [0.0, 0.0],
            Sampling::Pinhole { center_m, axis, .. } => {
                let r = [p[0] - center_m[0], p[1] - center_m[1], p[2] - center_m[2]];
                let depth = r[0] * axis[0] + r[1] * axis[1] + r[2] * axis[2];
                if depth.abs() < 1e-9 {
                    [0.0, 0.0]
                } else {
                    [r[0] / depth, r[1] / depth]
                }
            }
        }
    }

    /// The spacing of samples around world point `p`.
    pub(crate) fn spacing_m(&self, p: [f64; 3]) -> f64 {
        match *self {
            Sampling::Uniform { pixel_m } => pixel_m,
            Sampling::Pinhole {
                center_m,
                axis,
                inv_focal_px,
            } => {
                let depth = (0..3).map(|k| (p[k] - center_m[k]) * axis[k]).sum::<f64>();
                depth.abs() * inv_focal_px
            }
        }
    }
}

/// Samples on a grid; `points[i][0]` is NaN where the sample is unknown.
#[derive(Debug, Clone)]
pub(crate) struct Surface {
    pub(crate) n_rows: usize,
    pub(crate) n_cols: usize,
    /// World point per sample, metres.
    pub(crate) points: Vec<[f32; 3]>,
    pub(crate) rgb: Vec<[u8; 3]>,
    pub(crate) sampling: Sampling,
}

impl Surface {
    pub(crate) fn is_valid(&self, i: usize) -> bool {
        !self.points[i][0].is_nan()
    }

    /// Back-projects every pixel with a known depth to the world frame.
    pub(crate) fn from_rgbd(image: &RgbdImage, camera: &Camera) -> Result<Surface> {
        if image.size_px() != camera.size_px() {
            return Err(Error::Image {
                image: "rgb".into(),
                message: format!(
                    "the image is {} × {} but the camera's is {} × {}",
                    image.size_px()[0],
                    image.size_px()[1],
                    camera.size_px()[0],
                    camera.size_px()[1]
                ),
            });
        }
        let [w, h] = image.size_px().map(|v| v as usize);
        let scale = camera.depth_scale_m();
        let center = camera.center_in_world_m();
        let mut points = Vec::with_capacity(w * h);
        for v in 0..h {
            // The ray of pixel (u, v) is affine in u, so one step per column suffices.
            let r0 = camera.ray_in_world(0.0, v as f64);
            let r1 = camera.ray_in_world(1.0, v as f64);
            let step = [r1[0] - r0[0], r1[1] - r0[1], r1[2] - r0[2]];
            for u in 0..w {
                let raw = image.depth()[v * w + u];
                if raw == 0 {
                    points.push([f32::NAN; 3]);
                    continue;
                }
                let d = f64::from(raw) * scale;
                let uf = u as f64;
                points.push([
                    (center[0] + d * (r0[0] + uf * step[0])) as f32,
                    (center[1] + d * (r0[1] + uf * step[1])) as f32,
                    (center[2] + d * (r0[2] + uf * step[2])) as f32,
                ]);
            }
        }
        let m = camera.camera_to_world();
        let focal = camera.focal_px();
        Ok(Surface {
            n_rows: h,
            n_cols: w,
            points,
            rgb: image.rgb().to_vec(),
            sampling: Sampling::Pinhole {
                center_m: center,
                axis: [m[0][2], m[1][2], m[2][2]],
                inv_focal_px: 2.0 / (focal[0] + focal[1]),
            },
        })
    }

    /// Places every known heightmap cell at its centre.
    pub(crate) fn from_heightmap(map: &Heightmap) -> Surface {
        let grid = map.grid();
        let mut points = Vec::with_capacity(grid.n_rows * grid.n_cols);
        for row in 0..grid.n_rows {
            for col in 0..grid.n_cols {
                let z = map.z_m()[row * grid.n_cols + col];
                if z.is_finite() {
                    let [x, y] = grid.cell_center_m(row, col);
                    points.push([x as f32, y as f32, z]);
                } else {
                    points.push([f32::NAN; 3]);
                }
            }
        }
        Surface {
            n_rows: grid.n_rows,
            n_cols: grid.n_cols,
            points,
            rgb: map.rgb().to_vec(),
            sampling: Sampling::Uniform { pixel_m: grid.pixel_m },
        }
    }
}
