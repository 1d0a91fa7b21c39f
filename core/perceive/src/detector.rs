//! The `Detector` trait (a view in, detections out) and its first implementation, the geometric
//! detector: table plane, segmentation, and per-object box, colour and category.
//!
//! A learned open-vocabulary detector can implement the same trait; `perceive` turns any detector's
//! output into a scene.

use crate::camera::Camera;
use crate::color::Palette;
use crate::error::{Error, Result};
use crate::image::{Heightmap, RgbdImage};
use crate::plane::{PlaneSearch, fit_table};
use crate::segment::{Segmenting, segment};
use crate::shape::measure;
use crate::surface::Surface;

/// What a detector looks at.
#[derive(Debug, Clone, Copy)]
pub enum View<'a> {
    /// A colour and depth image from a pinhole camera.
    Camera {
        /// The decoded images.
        image: &'a RgbdImage,
        /// The camera that took them.
        camera: &'a Camera,
    },
    /// An orthographic top-down heightmap.
    Heightmap(&'a Heightmap),
}

/// One object found, in world metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// A catalogue noun, or `object` when the shape says nothing.
    pub category: String,
    /// A colour word.
    pub color: String,
    /// The measured colour: the mean of the object's best-lit quarter of samples.
    pub rgb: [u8; 3],
    /// Centre of the footprint in world (x, y).
    pub center_in_world_m: [f64; 2],
    /// Turn of the box about the table normal.
    pub yaw_rad: f64,
    /// Full extents along the box's axes and its height above the table.
    pub size_m: [f64; 3],
}

/// Anything that finds objects in a view.
pub trait Detector {
    /// The objects in `view`, in a deterministic order.
    fn detect(&self, view: &View<'_>) -> Result<Vec<Detection>>;
}

/// The geometric detector's thresholds; `Default` suits a D415 at 0.7 m and both heightmap grids.
#[derive(Debug, Clone, PartialEq)]
pub struct GeometricSettings {
    /// Samples higher than this above the table are foreground.
    pub min_height_m: f64,
    /// Neighbours whose heights differ by more belong to different objects.
    pub max_step_m: f64,
    /// Neighbours whose chromaticity differs from the region's mean by more belong to different objects.
    pub max_chroma_step: f64,
    /// Objects with a smaller footprint are dropped.
    pub min_footprint_m2: f64,
    /// Seed of the table plane's RANSAC.
    pub plane_seed: u64,
    /// Planes RANSAC tries.
    pub n_plane_hypotheses: usize,
    /// Samples this close to a plane support it.
    pub plane_inlier_m: f64,
    /// The table leans at most this far from world horizontal.
    pub max_table_tilt_rad: f64,
    /// The colour words to name.
    pub palette: Palette,
}

impl Default for GeometricSettings {
    fn default() -> Self {
        GeometricSettings {
            min_height_m: 0.004,
            max_step_m: 0.012,
            max_chroma_step: 0.045,
            min_footprint_m2: 2e-4,
            plane_seed: 0,
            n_plane_hypotheses: 128,
            plane_inlier_m: 0.006,
            max_table_tilt_rad: 20f64.to_radians(),
            palette: Palette::default(),
        }
    }
}

/// Table plane, height and colour segmentation, and shape cues (see the crate's docs).
///
/// # Invariant
/// Its settings are valid (checked by `new`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GeometricDetector {
    settings: GeometricSettings,
}

fn option_error(field: &str, message: String) -> Error {
    Error::Option {
        field: field.to_string(),
        message,
    }
}

impl GeometricDetector {
    /// A detector with these settings, each checked.
    pub fn new(settings: GeometricSettings) -> Result<GeometricDetector> {
        for (name, v) in [
            ("min_height_m", settings.min_height_m),
            ("max_step_m", settings.max_step_m),
            ("max_chroma_step", settings.max_chroma_step),
            ("min_footprint_m2", settings.min_footprint_m2),
            ("plane_inlier_m", settings.plane_inlier_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(option_error(name, format!("must be a positive number, got {v}")));
            }
        }
        if !(0.0..std::f64::consts::FRAC_PI_2).contains(&settings.max_table_tilt_rad) {
            return Err(option_error(
                "max_table_tilt_rad",
                format!("must lie in [0, π/2), got {}", settings.max_table_tilt_rad),
            ));
        }
        if settings.n_plane_hypotheses == 0 {
            return Err(option_error("n_plane_hypotheses", "must be positive".into()));
        }
        if settings.palette.is_empty() {
            return Err(option_error("palette", "names no colour".into()));
        }
        Ok(GeometricDetector { settings })
    }

    /// The settings in use.
    pub fn settings(&self) -> &GeometricSettings {
        &self.settings
    }

    fn detect_on(&self, surface: &Surface) -> Result<Vec<Detection>> {
        let s = &self.settings;
        let table = fit_table(
            surface,
            &PlaneSearch {
                seed: s.plane_seed,
                n_hypotheses: s.n_plane_hypotheses,
                inlier_m: s.plane_inlier_m,
                max_tilt_rad: s.max_table_tilt_rad,
            },
        )?;
        let n = table.plane.normal;
        let mut heights_m = Vec::with_capacity(surface.points.len());
        let mut foot_m = Vec::with_capacity(surface.points.len());
        for p in &surface.points {
            if p[0].is_nan() {
                heights_m.push(f32::NAN);
                foot_m.push([f32::NAN; 2]);
            } else {
                let h = table
                    .plane
                    .height_m([f64::from(p[0]), f64::from(p[1]), f64::from(p[2])]);
                heights_m.push(h as f32);
                foot_m.push([(f64::from(p[0]) - h * n[0]) as f32, (f64::from(p[1]) - h * n[1]) as f32]);
            }
        }
        let min_height_m = s.min_height_m as f32;
        let regions = segment(
            surface,
            &heights_m,
            &Segmenting {
                min_height_m,
                max_step_m: s.max_step_m as f32,
                max_chroma_step: s.max_chroma_step as f32,
                min_samples: 12,
            },
        );
        let mut found: Vec<Detection> = regions
            .iter()
            .filter_map(|members| measure(surface, &heights_m, &foot_m, members, min_height_m, table.noise_m))
            .filter(|m| m.footprint_area_m2 >= s.min_footprint_m2)
            .map(|m| Detection {
                category: m.category.to_string(),
                // The palette is never empty (checked by `new`).
                color: s.palette.nearest_word(m.rgb).unwrap_or("object").to_string(),
                rgb: m.rgb,
                center_in_world_m: m.center_m,
                yaw_rad: m.yaw_rad,
                size_m: m.size_m,
            })
            .collect();
        drop_container_floors(&mut found);
        // World order (x, then y), whatever the view.
        found.sort_by(|a, b| {
            a.center_in_world_m[0]
                .total_cmp(&b.center_in_world_m[0])
                .then(a.center_in_world_m[1].total_cmp(&b.center_in_world_m[1]))
        });
        Ok(found)
    }
}

/// Whether a detection of this category holds things (its floor may be seen apart from its walls).
fn is_container(category: &str) -> bool {
    matches!(category, "bowl" | "tray" | "plate")
}

/// A camera looking into a bowl can see its floor as a region of its own, cut from the walls by
/// the height step: a flat region of the container's colour that lies inside its footprint and is
/// lower than a third of its height is that floor, not an object. Something standing in the
/// container is taller or of another colour, and stays.
fn drop_container_floors(found: &mut Vec<Detection>) {
    let is_floor = |d: &Detection, found: &[Detection]| {
        found.iter().any(|c| {
            let reach_m = 0.5 * c.size_m[0].max(c.size_m[1]);
            let half_m = 0.5 * d.size_m[0].max(d.size_m[1]);
            let offset_m = (d.center_in_world_m[0] - c.center_in_world_m[0])
                .hypot(d.center_in_world_m[1] - c.center_in_world_m[1]);
            !std::ptr::eq(c, d)
                && is_container(&c.category)
                && c.color == d.color
                && d.size_m[2] < c.size_m[2] / 3.0
                && offset_m + half_m <= reach_m
        })
    };
    let keep: Vec<bool> = found.iter().map(|d| !is_floor(d, found)).collect();
    let mut k = 0;
    found.retain(|_| {
        k += 1;
        keep[k - 1]
    });
}

impl Detector for GeometricDetector {
    fn detect(&self, view: &View<'_>) -> Result<Vec<Detection>> {
        let surface = match view {
            View::Camera { image, camera } => Surface::from_rgbd(image, camera)?,
            View::Heightmap(map) => Surface::from_heightmap(map),
        };
        self.detect_on(&surface)
    }
}
