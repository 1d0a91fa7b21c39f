//! The shape families a category noun stands for (box, cylinder, ring, bowl, …) and the few
//! measures of them that grasping and the simulator's colliders share: a ring's segments and hole,
//! a container's floor.

/// Segments of a ring and wall slabs of a bowl or plate (the simulator's colliders).
pub const RING_SEGMENTS: usize = 16;
/// The direction, in a ring's own frame, of the middle of its first segment, radians: a seal point
/// there lies inside one convex piece, never on the seam between two.
pub const RING_SEGMENT_MIDDLE_RAD: f64 = std::f64::consts::PI / RING_SEGMENTS as f64;
/// A ring's inner radius over its outer radius (the facts' Hanoi-disk proportion).
pub const RING_INNER_FRACTION: f64 = 0.4;
/// Thickness of a container's floor and walls, metres (capped at a third of the height).
const WALL_M: f64 = 0.004;

/// The shape family a category noun stands for (and is simulated as).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShapeKind {
    /// Cube, block, box, and every noun without a shape of its own.
    Box,
    /// Cylinder, mug: a solid prism.
    Cylinder,
    /// Cone: a hull of a base polygon and an apex.
    Cone,
    /// Pyramid: a hull of four base corners and an apex.
    Pyramid,
    /// Ring: an annulus with a hole through it.
    Ring,
    /// Bowl: a floor and walls tilted outward.
    Bowl,
    /// Plate: a wide floor and a low rim.
    Plate,
    /// Tray: a rectangular floor and four straight walls.
    Tray,
}

impl ShapeKind {
    /// The shape family of a category noun (case-insensitive, singular or regular plural).
    pub fn of(category: &str) -> ShapeKind {
        let noun = category.trim().to_ascii_lowercase();
        let noun = noun.strip_suffix('s').filter(|n| !n.is_empty()).unwrap_or(&noun);
        match noun {
            "cylinder" | "mug" | "can" | "disk" | "disc" => ShapeKind::Cylinder,
            "cone" => ShapeKind::Cone,
            "pyramid" => ShapeKind::Pyramid,
            "ring" => ShapeKind::Ring,
            "bowl" => ShapeKind::Bowl,
            "plate" => ShapeKind::Plate,
            "tray" => ShapeKind::Tray,
            _ => ShapeKind::Box,
        }
    }

    /// Whether its footprint is round (drawn as a cylinder).
    pub fn is_round(self) -> bool {
        matches!(
            self,
            ShapeKind::Cylinder | ShapeKind::Cone | ShapeKind::Ring | ShapeKind::Bowl | ShapeKind::Plate
        )
    }

    /// Whether it looks the same upside down (boxes and straight prisms).
    pub fn is_flip_symmetric(self) -> bool {
        matches!(self, ShapeKind::Box | ShapeKind::Cylinder | ShapeKind::Ring)
    }

    /// Whether other objects are put into it.
    pub fn is_container(self) -> bool {
        matches!(self, ShapeKind::Bowl | ShapeKind::Plate | ShapeKind::Tray)
    }

    /// The yaw period of its footprint, radians: `None` for round things (yaw does not matter),
    /// π/2 for square boxes and pyramids, π for other boxes and trays.
    pub fn yaw_period_rad(self, size: [f64; 3]) -> Option<f64> {
        let square = (size[0] - size[1]).abs() < 1e-3;
        match self {
            ShapeKind::Cylinder | ShapeKind::Cone | ShapeKind::Ring | ShapeKind::Bowl | ShapeKind::Plate if square => {
                None
            }
            ShapeKind::Box | ShapeKind::Pyramid if square => Some(std::f64::consts::FRAC_PI_2),
            _ => Some(std::f64::consts::PI),
        }
    }

    /// Height of a container's floor top above its bottom, metres (0 for solids).
    pub fn floor_m(self, size: [f64; 3]) -> f64 {
        if self.is_container() { wall_m(size) } else { 0.0 }
    }
}

/// Thickness of a container's floor and walls for an object of full extents `size`, metres.
pub fn wall_m(size: [f64; 3]) -> f64 {
    WALL_M.min(size[2] / 3.0)
}

/// Whether objects of this category have a round footprint (cylinders, cones, rings, bowls,
/// plates), for viewers that draw them.
pub fn is_round(category: &str) -> bool {
    ShapeKind::of(category).is_round()
}
