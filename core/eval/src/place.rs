//! Placing objects in free space: the generators' stand-in for the reference's eroded free-space
//! mask (facts §4.2). A centre is drawn uniformly where the footprint lies in the workspace, keeps a
//! small clearance from every occupied footprint and meets an optional constraint.

use rand::Rng as _;
use rand_chacha::ChaCha8Rng;

use crate::catalog::Kind;
use srem_plan::Aabb;
use srem_plan::Workspace;

/// Gap kept between footprints at placement, metres (the reference erodes its free-space mask by
/// 5 pixels of 1.56 mm beyond the object's diagonal, about 4 mm a side).
pub(crate) const CLEARANCE_M: f64 = 0.005;
/// The reference's goal-region margin: 65 pixels ≈ 0.10 m beyond the reference's edge.
pub(crate) const REGION_MARGIN_M: f64 = 0.10;
/// Draws per placement before giving up (the generator then restarts the episode).
const N_DRAWS: usize = 400;

/// Whether two footprints overlap (share interior), after growing `a` by `gap` on every side.
pub(crate) fn overlaps(a: &Aabb, b: &Aabb, gap: f64) -> bool {
    a.mins[0] - gap < b.maxs[0]
        && b.mins[0] < a.maxs[0] + gap
        && a.mins[1] - gap < b.maxs[1]
        && b.mins[1] < a.maxs[1] + gap
}

/// The footprint of a box of `size_xy` turned by `yaw_rad` at `center`.
pub(crate) fn footprint(center: [f64; 2], size_xy: [f64; 2], yaw_rad: f64) -> Aabb {
    Aabb::from_center_size_yaw(center, size_xy, yaw_rad)
}

/// The occupied footprints of a table being filled.
#[derive(Debug, Clone)]
pub(crate) struct Placer {
    pub(crate) workspace: Workspace,
    pub(crate) occupied: Vec<Aabb>,
}

impl Placer {
    pub(crate) fn new(workspace: Workspace) -> Self {
        Placer {
            workspace,
            occupied: Vec::new(),
        }
    }

    /// Whether a footprint is in the workspace and clear of everything occupied.
    pub(crate) fn is_free(&self, aabb: &Aabb) -> bool {
        self.workspace.contains_aabb(aabb) && !self.occupied.iter().any(|o| overlaps(aabb, o, CLEARANCE_M))
    }

    /// A free centre for a footprint of `size_xy` at `yaw_rad` where `constraint` holds, drawn
    /// uniformly; marks it occupied. `None` when no draw succeeds.
    pub(crate) fn place(
        &mut self,
        size_xy: [f64; 2],
        yaw_rad: f64,
        rng: &mut ChaCha8Rng,
        constraint: impl Fn([f64; 2], &Aabb) -> bool,
    ) -> Option<[f64; 2]> {
        let center = self.find(size_xy, yaw_rad, rng, constraint)?;
        self.occupied.push(footprint(center, size_xy, yaw_rad));
        Some(center)
    }

    /// As `place` for an object of `kind`, anywhere free: its centre and its footprint.
    pub(crate) fn place_anywhere(
        &mut self,
        kind: &Kind,
        yaw_rad: f64,
        rng: &mut ChaCha8Rng,
    ) -> Option<([f64; 2], Aabb)> {
        let center = self.place(kind.size_xy(), yaw_rad, rng, |_, _| true)?;
        Some((center, footprint(center, kind.size_xy(), yaw_rad)))
    }

    /// As `place`, without marking the footprint occupied.
    pub(crate) fn find(
        &self,
        size_xy: [f64; 2],
        yaw_rad: f64,
        rng: &mut ChaCha8Rng,
        constraint: impl Fn([f64; 2], &Aabb) -> bool,
    ) -> Option<[f64; 2]> {
        let half = footprint([0.0, 0.0], size_xy, yaw_rad).maxs;
        let (x0, x1) = (self.workspace.x[0] + half[0], self.workspace.x[1] - half[0]);
        let (y0, y1) = (self.workspace.y[0] + half[1], self.workspace.y[1] - half[1]);
        if x0 >= x1 || y0 >= y1 {
            return None;
        }
        for _ in 0..N_DRAWS {
            let center = [rng.random_range(x0..x1), rng.random_range(y0..y1)];
            let aabb = footprint(center, size_xy, yaw_rad);
            if self.is_free(&aabb) && constraint(center, &aabb) {
                return Some(center);
            }
        }
        None
    }
}

/// The centres where a subject satisfies `concept` with respect to `reference` with the
/// reference's goal-region margin: the centre lies 0.10 m beyond the reference's edge.
pub(crate) fn in_goal_region(concept: &str, center: [f64; 2], reference: &Aabb) -> bool {
    match concept {
        "left" => center[1] < reference.mins[1] - REGION_MARGIN_M,
        "right" => center[1] > reference.maxs[1] + REGION_MARGIN_M,
        "behind" => center[0] < reference.mins[0] - REGION_MARGIN_M,
        "front" => center[0] > reference.maxs[0] + REGION_MARGIN_M,
        _ => false,
    }
}

/// Where a reference may stand so that a subject at `subject` satisfies `concept` with margin:
/// the conjugate region around the subject (facts §4.4).
pub(crate) fn in_conjugate_region(concept: &str, reference_center: [f64; 2], subject: &Aabb) -> bool {
    match concept {
        "left" => reference_center[1] > subject.maxs[1] + REGION_MARGIN_M,
        "right" => reference_center[1] < subject.mins[1] - REGION_MARGIN_M,
        "behind" => reference_center[0] > subject.maxs[0] + REGION_MARGIN_M,
        "front" => reference_center[0] < subject.mins[0] - REGION_MARGIN_M,
        _ => false,
    }
}
