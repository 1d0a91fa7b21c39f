//! Decoded image buffers: an RGB-D pair from a pinhole camera, and an orthographic top-down heightmap.
//!
//! Buffers are row-major. A heightmap's rows run along world **y** and its columns along world **x**
//! (Ravens' convention, `h[u, v]` with `y = y_min + u·px`, `x = x_min + v·px`); cell `(row, col)` has
//! its centre at `x = x_min + (col + ½)·px`, `y = y_min + (row + ½)·px`.
//!
//! # Invariant
//! Buffer lengths match the declared shape.

use crate::error::{Error, Result};

fn image_error(image: &str, message: String) -> Error {
    Error::Image {
        image: image.to_string(),
        message,
    }
}

/// An 8-bit RGB image and a 16-bit depth image of the same size, as a camera delivers them.
#[derive(Debug, Clone, PartialEq)]
pub struct RgbdImage {
    width_px: u32,
    height_px: u32,
    rgb: Vec<[u8; 3]>,
    depth: Vec<u16>,
}

impl RgbdImage {
    /// A pair of `width_px × height_px` images: `rgb` one triple per pixel, `depth` raw units
    /// (times the camera's `depth_scale` = z-depth in metres; 0 = unknown).
    pub fn new(width_px: u32, height_px: u32, rgb: Vec<[u8; 3]>, depth: Vec<u16>) -> Result<RgbdImage> {
        let n = width_px as usize * height_px as usize;
        if n == 0 {
            return Err(image_error("rgb", "the image is empty".into()));
        }
        if rgb.len() != n {
            return Err(image_error(
                "rgb",
                format!("{} pixels, expected {width_px} × {height_px} = {n}", rgb.len()),
            ));
        }
        if depth.len() != n {
            return Err(image_error(
                "depth",
                format!("{} pixels, expected {width_px} × {height_px} = {n}", depth.len()),
            ));
        }
        Ok(RgbdImage {
            width_px,
            height_px,
            rgb,
            depth,
        })
    }

    /// `[width, height]` in pixels.
    pub fn size_px(&self) -> [u32; 2] {
        [self.width_px, self.height_px]
    }

    /// Colour of every pixel, row-major.
    pub fn rgb(&self) -> &[[u8; 3]] {
        &self.rgb
    }

    /// Raw depth of every pixel, row-major.
    pub fn depth(&self) -> &[u16] {
        &self.depth
    }
}

/// Where a heightmap lies on the table: its corner, cell size and shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeightmapGrid {
    /// World `(x, y)` of the grid's corner (the lowest x and y).
    pub min_corner_m: [f64; 2],
    /// Side of one square cell.
    pub pixel_m: f64,
    /// Number of rows, along world y.
    pub n_rows: usize,
    /// Number of columns, along world x.
    pub n_cols: usize,
}

impl HeightmapGrid {
    /// The SREM grid: x ∈ [0.25, 0.75], y ∈ [−0.5, 0.5] at 1.5625 mm, 640 rows × 320 columns.
    pub fn srem() -> HeightmapGrid {
        HeightmapGrid {
            min_corner_m: [0.25, -0.5],
            pixel_m: 0.0015625,
            n_rows: 640,
            n_cols: 320,
        }
    }

    /// The Ravens/CLIPort grid: the same table at 3.125 mm, 320 rows × 160 columns.
    pub fn ravens() -> HeightmapGrid {
        HeightmapGrid {
            min_corner_m: [0.25, -0.5],
            pixel_m: 0.003125,
            n_rows: 320,
            n_cols: 160,
        }
    }

    /// World `(x, y)` of the centre of cell `(row, col)`.
    pub fn cell_center_m(&self, row: usize, col: usize) -> [f64; 2] {
        [
            self.min_corner_m[0] + (col as f64 + 0.5) * self.pixel_m,
            self.min_corner_m[1] + (row as f64 + 0.5) * self.pixel_m,
        ]
    }
}

/// An orthographic top-down view: per cell the world z of the highest surface and its colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Heightmap {
    grid: HeightmapGrid,
    z_m: Vec<f32>,
    rgb: Vec<[u8; 3]>,
}

impl Heightmap {
    /// A heightmap on `grid`: `z_m` the world z of each cell (NaN where unknown), `rgb` its colour.
    pub fn new(grid: HeightmapGrid, z_m: Vec<f32>, rgb: Vec<[u8; 3]>) -> Result<Heightmap> {
        if !(grid.pixel_m.is_finite() && grid.pixel_m > 0.0) {
            return Err(image_error(
                "heightmap",
                format!("pixel size must be positive, got {}", grid.pixel_m),
            ));
        }
        if !(grid.min_corner_m[0].is_finite() && grid.min_corner_m[1].is_finite()) {
            return Err(image_error("heightmap", "the corner must be finite".into()));
        }
        let n = grid.n_rows * grid.n_cols;
        if n == 0 {
            return Err(image_error("heightmap", "the grid is empty".into()));
        }
        for (len, what) in [(z_m.len(), "heights"), (rgb.len(), "colours")] {
            if len != n {
                let message = format!("{len} {what}, expected {} × {} = {n}", grid.n_rows, grid.n_cols);
                return Err(image_error("heightmap", message));
            }
        }
        Ok(Heightmap { grid, z_m, rgb })
    }

    /// Where the map lies.
    pub fn grid(&self) -> &HeightmapGrid {
        &self.grid
    }

    /// World z per cell, row-major (NaN = unknown).
    pub fn z_m(&self) -> &[f32] {
        &self.z_m
    }

    /// Colour per cell, row-major.
    pub fn rgb(&self) -> &[[u8; 3]] {
        &self.rgb
    }
}
