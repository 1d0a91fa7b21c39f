//! Axis-aligned footprints on the table, in world metres.

use serde::{Deserialize, Serialize};

/// An axis-aligned rectangle in the table plane (world x and y, metres).
///
/// # Invariant
/// `mins[k] <= maxs[k]` for both axes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    /// Smallest x and y.
    pub mins: [f64; 2],
    /// Largest x and y.
    pub maxs: [f64; 2],
}

impl Aabb {
    /// The footprint of a box of full extents `size_xy` centred at `center`, turned by `yaw_rad`
    /// about z: the axis-aligned bounds of the turned rectangle.
    pub fn from_center_size_yaw(center: [f64; 2], size_xy: [f64; 2], yaw_rad: f64) -> Self {
        let (s, c) = yaw_rad.sin_cos();
        let half = [
            0.5 * (c.abs() * size_xy[0] + s.abs() * size_xy[1]),
            0.5 * (s.abs() * size_xy[0] + c.abs() * size_xy[1]),
        ];
        Aabb {
            mins: [center[0] - half[0], center[1] - half[1]],
            maxs: [center[0] + half[0], center[1] + half[1]],
        }
    }

    /// Centre of the rectangle.
    pub fn center(&self) -> [f64; 2] {
        [0.5 * (self.mins[0] + self.maxs[0]), 0.5 * (self.mins[1] + self.maxs[1])]
    }

    /// Full extents along x and y.
    pub fn size(&self) -> [f64; 2] {
        [self.maxs[0] - self.mins[0], self.maxs[1] - self.mins[1]]
    }

    /// Area in square metres.
    pub fn area(&self) -> f64 {
        let [w, h] = self.size();
        w * h
    }

    /// Area of the intersection with `other` (0 when they do not meet).
    pub fn intersection_area(&self, other: &Aabb) -> f64 {
        let w = (self.maxs[0].min(other.maxs[0]) - self.mins[0].max(other.mins[0])).max(0.0);
        let h = (self.maxs[1].min(other.maxs[1]) - self.mins[1].max(other.mins[1])).max(0.0);
        w * h
    }

    /// Intersection over union of the two boxes (0 when both are empty).
    pub fn iou(&self, other: &Aabb) -> f64 {
        let inter = self.intersection_area(other);
        let union = self.area() + other.area() - inter;
        if union > 0.0 { inter / union } else { 0.0 }
    }

    /// The same rectangle moved so that its centre is `center`.
    pub fn with_center(&self, center: [f64; 2]) -> Self {
        let [w, h] = self.size();
        Aabb {
            mins: [center[0] - 0.5 * w, center[1] - 0.5 * h],
            maxs: [center[0] + 0.5 * w, center[1] + 0.5 * h],
        }
    }
}
