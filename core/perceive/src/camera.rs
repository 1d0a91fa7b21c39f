//! A pinhole camera (docs/formats.md's camera file) and the back-projection of its depth pixels.
//!
//! Axes are OpenCV's: x right, y down, z forward along the optical axis. Pixel `(u, v)` (column,
//! row) has its centre at image coordinates `(u, v)`, so its ray is `((u − cx)/fx, (v − cy)/fy, 1)`.
//! Depth is z-depth (along the optical axis), not range.
//!
//! # Invariant
//! A `Camera` that exists is valid: positive size, focal lengths and depth scale, finite centre, and a
//! rigid `camera_to_world` (orthonormal rotation with determinant +1, last row `[0, 0, 0, 1]`).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// How far `camera_to_world`'s rotation may be from orthonormal (calibration files round).
const RIGID_TOLERANCE: f64 = 1e-3;

/// A calibrated pinhole camera: intrinsics, depth encoding and pose in the world frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "CameraFile", into = "CameraFile")]
pub struct Camera {
    width_px: u32,
    height_px: u32,
    fx_px: f64,
    fy_px: f64,
    cx_px: f64,
    cy_px: f64,
    depth_scale_m: f64,
    camera_to_world: [[f64; 4]; 4],
}

/// The camera file exactly as docs/formats.md spells it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    width: u32,
    height: u32,
    fx: f64,
    fy: f64,
    cx: f64,
    cy: f64,
    depth_scale: f64,
    camera_to_world: [[f64; 4]; 4],
}

impl TryFrom<CameraFile> for Camera {
    type Error = Error;
    fn try_from(f: CameraFile) -> Result<Camera> {
        Camera::new(
            [f.width, f.height],
            [f.fx, f.fy],
            [f.cx, f.cy],
            f.depth_scale,
            f.camera_to_world,
        )
    }
}

impl From<Camera> for CameraFile {
    fn from(c: Camera) -> CameraFile {
        CameraFile {
            width: c.width_px,
            height: c.height_px,
            fx: c.fx_px,
            fy: c.fy_px,
            cx: c.cx_px,
            cy: c.cy_px,
            depth_scale: c.depth_scale_m,
            camera_to_world: c.camera_to_world,
        }
    }
}

fn field(field: impl Into<String>, message: impl Into<String>) -> Error {
    Error::Camera {
        field: field.into(),
        message: message.into(),
    }
}

impl Camera {
    /// A validated camera: `size_px` = (width, height), `focal_px` = (fx, fy), `center_px` = (cx, cy),
    /// `depth_scale_m` metres per depth unit, and the 4 × 4 pose of the camera in the world.
    pub fn new(
        size_px: [u32; 2],
        focal_px: [f64; 2],
        center_px: [f64; 2],
        depth_scale_m: f64,
        camera_to_world: [[f64; 4]; 4],
    ) -> Result<Camera> {
        for (name, v) in [("width", size_px[0]), ("height", size_px[1])] {
            if v == 0 {
                return Err(field(name, "must be positive"));
            }
        }
        for (name, v) in [("fx", focal_px[0]), ("fy", focal_px[1]), ("depth_scale", depth_scale_m)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(field(name, format!("must be a positive finite number, got {v}")));
            }
        }
        for (name, v) in [("cx", center_px[0]), ("cy", center_px[1])] {
            if !v.is_finite() {
                return Err(field(name, format!("must be finite, got {v}")));
            }
        }
        for (i, row) in camera_to_world.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                if !v.is_finite() {
                    return Err(field(
                        format!("camera_to_world[{i}][{j}]"),
                        format!("must be finite, got {v}"),
                    ));
                }
            }
        }
        if camera_to_world[3] != [0.0, 0.0, 0.0, 1.0] {
            return Err(field(
                "camera_to_world[3]",
                format!("the last row must be [0, 0, 0, 1], got {:?}", camera_to_world[3]),
            ));
        }
        for i in 0..3 {
            for j in 0..3 {
                let dot: f64 = (0..3).map(|k| camera_to_world[k][i] * camera_to_world[k][j]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                if (dot - want).abs() > RIGID_TOLERANCE {
                    return Err(field(
                        "camera_to_world",
                        format!(
                            "the rotation is not orthonormal (column {i} · column {j} = {dot:.4}, expected {want})"
                        ),
                    ));
                }
            }
        }
        let r = &camera_to_world;
        let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
            + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
        if det < 0.0 {
            return Err(field(
                "camera_to_world",
                "the rotation is a reflection (determinant −1)",
            ));
        }
        Ok(Camera {
            width_px: size_px[0],
            height_px: size_px[1],
            fx_px: focal_px[0],
            fy_px: focal_px[1],
            cx_px: center_px[0],
            cy_px: center_px[1],
            depth_scale_m,
            camera_to_world,
        })
    }

    /// Reads and validates a camera file (docs/formats.md's JSON, with its rules).
    pub fn from_json(text: &str) -> Result<Camera> {
        let file: CameraFile = serde_json::from_str(text).map_err(|e| {
            let message = e.to_string();
            // serde names the field in its message ("missing field `fx`", "unknown field `f`").
            let name = message
                .split('`')
                .nth(1)
                .map_or_else(|| "(root)".to_string(), str::to_string);
            field(name, format!("{message} (line {}, column {})", e.line(), e.column()))
        })?;
        Camera::try_from(file)
    }

    /// The camera file as pretty JSON.
    pub fn to_json(&self) -> String {
        // Plain data with finite numbers always serialises.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Image size `[width, height]` in pixels.
    pub fn size_px(&self) -> [u32; 2] {
        [self.width_px, self.height_px]
    }

    /// Metres per unit of the depth image.
    pub fn depth_scale_m(&self) -> f64 {
        self.depth_scale_m
    }

    /// Focal lengths `[fx, fy]` in pixels.
    pub fn focal_px(&self) -> [f64; 2] {
        [self.fx_px, self.fy_px]
    }

    /// The 4 × 4 pose of the camera in the world.
    pub fn camera_to_world(&self) -> [[f64; 4]; 4] {
        self.camera_to_world
    }

    /// The camera centre in world metres.
    pub fn center_in_world_m(&self) -> [f64; 3] {
        let m = &self.camera_to_world;
        [m[0][3], m[1][3], m[2][3]]
    }

    /// The world point seen at pixel `(u, v)` (column, row) at z-depth `depth_m`.
    pub fn world_from_pixel(&self, u_px: f64, v_px: f64, depth_m: f64) -> [f64; 3] {
        let p = [
            (u_px - self.cx_px) / self.fx_px * depth_m,
            (v_px - self.cy_px) / self.fy_px * depth_m,
            depth_m,
        ];
        let m = &self.camera_to_world;
        let mut out = [0.0; 3];
        for i in 0..3 {
            out[i] = m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2] + m[i][3];
        }
        out
    }

    /// Where the world point `p_m` is seen: `[u, v, depth]`, the pixel coordinates (column, row;
    /// pixel `i` spans `i..i + 1`) and the z-depth in metres; `None` unless it lies in front of
    /// the camera (depth above a micrometre).
    pub fn pixel_from_world(&self, p_m: [f64; 3]) -> Option<[f64; 3]> {
        let m = &self.camera_to_world;
        let d = [p_m[0] - m[0][3], p_m[1] - m[1][3], p_m[2] - m[2][3]];
        // The camera's axes are the columns of the pose's rotation.
        let q = [0, 1, 2].map(|j| m[0][j] * d[0] + m[1][j] * d[1] + m[2][j] * d[2]);
        (q[2] > 1e-6).then(|| {
            [
                self.fx_px * q[0] / q[2] + self.cx_px,
                self.fy_px * q[1] / q[2] + self.cy_px,
                q[2],
            ]
        })
    }

    /// The ray through pixel `(u, v)` in world axes, scaled so that its component along the optical
    /// axis is 1 (a point at z-depth `d` is `center + d · ray`).
    pub fn ray_in_world(&self, u_px: f64, v_px: f64) -> [f64; 3] {
        let p = [(u_px - self.cx_px) / self.fx_px, (v_px - self.cy_px) / self.fy_px, 1.0];
        let m = &self.camera_to_world;
        let mut out = [0.0; 3];
        for i in 0..3 {
            out[i] = m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2];
        }
        out
    }
}

#[cfg(test)]
mod tests;
