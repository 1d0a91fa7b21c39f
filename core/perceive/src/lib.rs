//! `srem-perceive`: an RGB-D image (or a top-down heightmap) of the table → a version-1 scene of the
//! objects on it.
//!
//! The pipeline: back-project the depth to world points (`Camera`), fit the table plane robustly
//! (RANSAC, then least squares; never an assumed z = 0), segment what stands above it by height
//! and colour discontinuities, and measure each object's oriented box, colour word (nearest in
//! CIELAB, measured RGB kept) and category from shape cues. A `Detector` is anything that does the
//! image-to-detections part; `perceive` makes the scene.
//!
//! No I/O: callers decode files into `RgbdImage`/`Heightmap` and parse the camera file text.

#![warn(missing_docs)]

mod camera;
mod color;
mod detector;
mod error;
mod image;
mod matching;
mod plane;
mod segment;
mod shape;
mod surface;

pub use camera::Camera;
pub use color::{Palette, PaletteEntry};
pub use detector::{Detection, Detector, GeometricDetector, GeometricSettings, View};
pub use error::{Error, Result};
pub use image::{Heightmap, HeightmapGrid, RgbdImage};
pub use matching::{
    CATEGORY_MISMATCH_M, KnownMatch, MATCH_GATE_M, MatchedObject, UNKNOWN_CATEGORY, assign_cheapest_first, match_known,
};

use srem_plan::{Object, Scene, Workspace};

/// The scene of what `detector` finds in `view`: ids `p1`, `p2`, … in the detector's order, each
/// object standing on the table (z = half its height); detections centred outside `workspace` are
/// left out. The scene is validated.
pub fn perceive(detector: &dyn Detector, view: &View<'_>, workspace: &Workspace) -> Result<Scene> {
    let objects = detector
        .detect(view)?
        .into_iter()
        .filter(|d| workspace.contains(d.center_in_world_m))
        .enumerate()
        .map(|(k, d)| Object {
            id: format!("p{}", k + 1),
            category: d.category,
            color: d.color,
            rgb: Some(d.rgb),
            size: d.size_m,
            position: [d.center_in_world_m[0], d.center_in_world_m[1], 0.5 * d.size_m[2]],
            yaw: d.yaw_rad,
        })
        .collect();
    let scene = Scene {
        version: 1,
        workspace: *workspace,
        objects,
    };
    scene.validate()?;
    Ok(scene)
}

/// Perceives one camera image with the default geometric detector on the default workspace: the
/// entry point `srem bench perceive` times.
pub fn perceive_image(image: &RgbdImage, camera: &Camera) -> Result<Scene> {
    perceive(
        &GeometricDetector::default(),
        &View::Camera { image, camera },
        &Workspace::default(),
    )
}
