//! One segmented object measured: its oriented box, its colour and a category from shape cues.
//!
//! The box is the minimum-area rectangle around the convex hull of the object's points in the table
//! plane, widened by one sample spacing (the outermost samples lie on average half a spacing inside
//! each edge) and narrowed by the spread that depth noise gives camera samples along their rays.
//! Its height is the median of the samples near the top (within the table's noise), or the peak
//! of an object without a flat top. A top-down raster of the object, aligned with that box, gives the cues:
//! - a **hole**: cells enclosed by the footprint where something low is seen (the table, or a floor
//!   at most half the object's height that the segmentation left out), or where the table itself is
//!   seen among the object's own samples but cut off from the table around it (a camera far off a
//!   ring's axis sees only a sliver of the table through its hole, beside the inner wall);
//! - **concavity**: the footprint's core (the cells farthest from its edge) well below its rim (the
//!   cells near the edge);
//! - a **flat top**: most cells near the top height;
//! - a **round** footprint: hull area ≈ π/4 of the box, sides about equal;
//! - **solidity**: the footprint fills its hull (a star does not).
//!
//! A bowl (round) or a tray (not round) is concave, or has a hole covering much of it (a concave
//! round thing much wider than tall is a plate); a ring has a small hole; a flat round solid is a cylinder, or a plate when much wider than tall; a flat box is a cube when its sides are about equal and a block otherwise;
//! anything else is an `object`.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

use crate::surface::Surface;

/// The sides of a round or a square footprint differ by less than this fraction.
const EQUAL_SIDES: f64 = 0.85;
/// Hull area over box area: π/4 ≈ 0.785 for a disc, 1 for a rectangle.
const ROUND_FILL: [f64; 2] = [0.70, 0.86];
const BOX_FILL: f64 = 0.9;
/// The footprint covers at least this much of its hull for a solid.
const MIN_SOLIDITY: f64 = 0.8;
/// A flat top: this fraction of cells reaches 3/4 of the top height.
const MIN_FLAT: f64 = 0.6;
/// A container's core lies below this fraction of its rim (the cells near its edge).
const CONCAVE_CORE: f64 = 0.6;
/// A hole covering less than this fraction of the footprint makes a ring; more, a container's floor.
const RING_HOLE: f64 = 0.4;
/// The outermost of some tens of samples with Gaussian noise lies about this many σ out.
const EXTREME_SIGMAS: f64 = 2.0;
/// A plate is at least this many times wider than tall.
const PLATE_WIDTH_PER_HEIGHT: f64 = 4.0;

/// What was measured of one object, in world metres.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Measured {
    pub(crate) center_m: [f64; 2],
    pub(crate) yaw_rad: f64,
    pub(crate) size_m: [f64; 3],
    pub(crate) rgb: [u8; 3],
    pub(crate) category: &'static str,
    pub(crate) footprint_area_m2: f64,
}

/// Measures the object made of `members` (sample indices); `None` when it is degenerate.
/// `heights_m` are the samples' heights above the table and `foot_m` their world (x, y) moved down
/// the table's normal onto it (a tall object on a leaning table has its top off its footprint).
pub(crate) fn measure(
    surface: &Surface,
    heights_m: &[f32],
    foot_m: &[[f32; 2]],
    members: &[usize],
    min_height_m: f32,
    noise_m: f64,
) -> Option<Measured> {
    let xy: Vec<[f64; 2]> = members
        .iter()
        .map(|&i| [f64::from(foot_m[i][0]), f64::from(foot_m[i][1])])
        .collect();
    let mut spacings: Vec<f64> = members
        .iter()
        .step_by(members.len().div_ceil(64))
        .map(|&i| {
            let p = surface.points[i];
            surface
                .sampling
                .spacing_m([f64::from(p[0]), f64::from(p[1]), f64::from(p[2])])
        })
        .collect();
    spacings.sort_by(f64::total_cmp);
    let spacing_m = spacings[spacings.len() / 2];
    let hull = convex_hull(&xy);
    if hull.len() < 3 || spacing_m.is_nan() || spacing_m <= 0.0 {
        return None;
    }
    let hull_area = polygon_area(&hull);
    let rect = min_area_rect(&hull);
    let mut heights: Vec<f32> = members.iter().map(|&i| heights_m[i]).collect();
    heights.sort_by(f32::total_cmp);
    let quantile = |q: usize| f64::from(heights[(heights.len() - 1) * q / 1000]);
    // A flat top is the median of the samples near the highest ones (within the table's noise), so
    // noise neither lifts nor lowers it; a peaked object is as high as its peak.
    let near_top_m = quantile(950) - 2.5 * noise_m - 0.001;
    let first_near_top = heights.partition_point(|h| f64::from(*h) < near_top_m);
    let mut top_m = f64::from(heights[(first_near_top + heights.len() - 1) / 2]);
    // The floor of a hole or a container: the table, or anything else at most half as high.
    let low_m = min_height_m.max(0.5 * top_m as f32);
    let raster = Raster::new(surface, heights_m, foot_m, members, &rect, spacing_m, low_m);
    let mut cues = raster.cues(top_m);
    if cues.flat_fraction < MIN_FLAT && !cues.concave {
        top_m = quantile(995);
        cues = raster.cues(top_m);
    }

    // Depth noise scatters camera samples along their rays, so the hull's extremes lie out by
    // about EXTREME_SIGMAS of that scatter on each side; take it off (nothing for a heightmap).
    let mid = members[members.len() / 2];
    let p = surface.points[mid];
    let lateral = surface
        .sampling
        .lateral_per_depth([f64::from(p[0]), f64::from(p[1]), f64::from(p[2])]);
    let (s, c) = rect.angle_rad.sin_cos();
    let along = [
        (c * lateral[0] + s * lateral[1]).abs(),
        (-s * lateral[0] + c * lateral[1]).abs(),
    ];
    let [a, b] = [0, 1].map(|k| {
        let e = rect.extents_m[k];
        (e - 2.0 * EXTREME_SIGMAS * noise_m * along[k]).max(0.5 * e)
    });
    let aspect = a.min(b) / a.max(b);
    let box_fill = hull_area / (rect.extents_m[0] * rect.extents_m[1]);
    let round = aspect >= EQUAL_SIDES && (ROUND_FILL[0]..=ROUND_FILL[1]).contains(&box_fill);
    let solid = cues.footprint_area_m2 / hull_area.max(f64::MIN_POSITIVE) >= MIN_SOLIDITY
        || cues.footprint_area_m2 >= hull_area;
    let diameter_m = 0.5 * (a + b) + spacing_m;
    let flat_for_its_width = diameter_m >= PLATE_WIDTH_PER_HEIGHT * top_m;
    let category = if cues.concave || (cues.table_hole && cues.enclosed_fraction >= RING_HOLE) {
        // A plate holds things too, behind a rim low for its width.
        match (round, flat_for_its_width) {
            (true, true) => "plate",
            (true, false) => "bowl",
            (false, _) => "tray",
        }
    } else if cues.table_hole {
        "ring"
    } else if !solid || cues.flat_fraction < MIN_FLAT {
        "object"
    } else if round {
        if flat_for_its_width { "plate" } else { "cylinder" }
    } else if box_fill >= BOX_FILL {
        if aspect >= EQUAL_SIDES { "cube" } else { "block" }
    } else {
        "object"
    };

    // Colour: the best-lit quarter of the samples (sides and slopes turned from the light are darker).
    let brightness = |i: usize| surface.rgb[i].iter().map(|c| u32::from(*c)).sum::<u32>();
    let mut levels: Vec<u32> = members.iter().map(|&i| brightness(i)).collect();
    levels.sort_unstable();
    let lit = levels[levels.len() * 3 / 4];
    let mut sum = [0u64; 3];
    let mut n = 0u64;
    for &i in members {
        if brightness(i) >= lit {
            for k in 0..3 {
                sum[k] += u64::from(surface.rgb[i][k]);
            }
            n += 1;
        }
    }
    let n = n.max(1);
    let rgb = sum.map(|s| ((s + n / 2) / n).min(255) as u8);

    let (yaw_rad, size_xy) = if round {
        (0.0, [diameter_m, diameter_m])
    } else {
        normalized_yaw(rect.angle_rad, [a + spacing_m, b + spacing_m])
    };
    Some(Measured {
        center_m: rect.center_m,
        yaw_rad,
        size_m: [size_xy[0], size_xy[1], top_m],
        rgb,
        category,
        footprint_area_m2: cues.footprint_area_m2,
    })
}

/// The same box turned by a multiple of π/2 so that the yaw lies in (−π/4, π/4].
fn normalized_yaw(angle_rad: f64, extents_m: [f64; 2]) -> (f64, [f64; 2]) {
    let quarter_turns = ((angle_rad - FRAC_PI_4) / FRAC_PI_2).ceil();
    let yaw = angle_rad - quarter_turns * FRAC_PI_2;
    let odd = (quarter_turns as i64).rem_euclid(2) == 1;
    (yaw, if odd { [extents_m[1], extents_m[0]] } else { extents_m })
}

/// A rectangle: centre, the direction of its first side, and its side lengths.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rect {
    pub(crate) center_m: [f64; 2],
    pub(crate) angle_rad: f64,
    pub(crate) extents_m: [f64; 2],
}

/// The convex hull, counter-clockwise, by Andrew's monotone chain.
pub(crate) fn convex_hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p = points.to_vec();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0 {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

/// Area of a simple polygon (shoelace).
pub(crate) fn polygon_area(polygon: &[[f64; 2]]) -> f64 {
    let n = polygon.len();
    let twice: f64 = (0..n)
        .map(|i| {
            let (a, b) = (polygon[i], polygon[(i + 1) % n]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum();
    0.5 * twice.abs()
}

/// The minimum-area rectangle around a convex polygon: one of its sides lies on a hull edge.
pub(crate) fn min_area_rect(hull: &[[f64; 2]]) -> Rect {
    let mut best: Option<(f64, Rect)> = None;
    for i in 0..hull.len() {
        let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
        let angle = (b[1] - a[1]).atan2(b[0] - a[0]);
        let (s, c) = angle.sin_cos();
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in hull {
            let q = [c * p[0] + s * p[1], -s * p[0] + c * p[1]];
            for k in 0..2 {
                lo[k] = lo[k].min(q[k]);
                hi[k] = hi[k].max(q[k]);
            }
        }
        let ext = [hi[0] - lo[0], hi[1] - lo[1]];
        let area = ext[0] * ext[1];
        if best.as_ref().is_none_or(|(a, _)| area < *a) {
            let m = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
            best = Some((
                area,
                Rect {
                    center_m: [c * m[0] - s * m[1], s * m[0] + c * m[1]],
                    angle_rad: angle,
                    extents_m: ext,
                },
            ));
        }
    }
    best.map_or(
        Rect {
            center_m: [0.0; 2],
            angle_rad: 0.0,
            extents_m: [0.0; 2],
        },
        |(_, r)| r,
    )
}

/// A top-down grid of one object aligned with its box: per cell the highest sample, and whether
/// the table is seen there.
struct Raster {
    n_i: usize,
    n_j: usize,
    cell_m: f64,
    top_m: Vec<f32>,
    table: Vec<bool>,
    /// Cells where a low sample that is not the object's own was seen: the table beyond it.
    beyond: Vec<bool>,
}

/// The shape cues a raster gives.
#[derive(Debug, Clone, Copy)]
struct Cues {
    footprint_area_m2: f64,
    enclosed_fraction: f64,
    table_hole: bool,
    concave: bool,
    flat_fraction: f64,
}

/// Cells of padding around the box.
const PAD: usize = 3;

impl Raster {
    fn new(
        surface: &Surface,
        heights_m: &[f32],
        foot_m: &[[f32; 2]],
        members: &[usize],
        rect: &Rect,
        spacing_m: f64,
        low_m: f32,
    ) -> Raster {
        // A little coarser than the samples, so a continuous surface leaves no empty cell.
        let cell_m = 1.25 * spacing_m;
        let n_i = (rect.extents_m[0] / cell_m).ceil() as usize + 2 * PAD + 1;
        let n_j = (rect.extents_m[1] / cell_m).ceil() as usize + 2 * PAD + 1;
        let (s, c) = rect.angle_rad.sin_cos();
        let half = [0.5 * n_i as f64 * cell_m, 0.5 * n_j as f64 * cell_m];
        let cell_of = |p: [f32; 2]| -> Option<usize> {
            let d = [f64::from(p[0]) - rect.center_m[0], f64::from(p[1]) - rect.center_m[1]];
            let q = [c * d[0] + s * d[1] + half[0], -s * d[0] + c * d[1] + half[1]];
            let (i, j) = ((q[0] / cell_m).floor(), (q[1] / cell_m).floor());
            (i >= 0.0 && j >= 0.0 && (i as usize) < n_i && (j as usize) < n_j).then(|| i as usize * n_j + j as usize)
        };
        let mut top_m = vec![f32::NEG_INFINITY; n_i * n_j];
        for &k in members {
            if let Some(cell) = cell_of(foot_m[k]) {
                top_m[cell] = top_m[cell].max(heights_m[k]);
            }
        }
        // The table seen around and inside the object: other samples of its image box that are low.
        let cols = surface.n_cols;
        let (mut r0, mut r1, mut c0, mut c1) = (usize::MAX, 0, usize::MAX, 0);
        for &k in members {
            let (r, c) = (k / cols, k % cols);
            r0 = r0.min(r);
            r1 = r1.max(r);
            c0 = c0.min(c);
            c1 = c1.max(c);
        }
        let n_box_cols = c1 + 1 - c0;
        let mut member = vec![false; (r1 + 1 - r0) * n_box_cols];
        for &k in members {
            member[(k / cols - r0) * n_box_cols + k % cols - c0] = true;
        }
        let mut table = vec![false; n_i * n_j];
        let mut beyond = vec![false; n_i * n_j];
        for r in r0..=r1 {
            for c in c0..=c1 {
                let k = r * cols + c;
                if heights_m[k] <= low_m
                    && let Some(cell) = cell_of(foot_m[k])
                {
                    table[cell] = true;
                    beyond[cell] |= !member[(r - r0) * n_box_cols + c - c0];
                }
            }
        }
        Raster {
            n_i,
            n_j,
            cell_m,
            top_m,
            table,
            beyond,
        }
    }

    fn neighbours(&self, cell: usize) -> impl Iterator<Item = usize> {
        let (i, j) = (cell / self.n_j, cell % self.n_j);
        let n_j = self.n_j;
        [
            (i > 0).then(|| cell - n_j),
            (i + 1 < self.n_i).then(|| cell + n_j),
            (j > 0).then(|| cell - 1),
            (j + 1 < n_j).then(|| cell + 1),
        ]
        .into_iter()
        .flatten()
    }

    /// The cells reachable from the raster's border through `passable` cells.
    fn flood_from_border(&self, passable: &[bool]) -> Vec<bool> {
        let n = self.n_i * self.n_j;
        let mut reached = vec![false; n];
        let mut stack: Vec<usize> = (0..n)
            .filter(|&k| {
                let (i, j) = (k / self.n_j, k % self.n_j);
                (i == 0 || j == 0 || i + 1 == self.n_i || j + 1 == self.n_j) && passable[k]
            })
            .collect();
        for &k in &stack {
            reached[k] = true;
        }
        while let Some(k) = stack.pop() {
            for m in self.neighbours(k) {
                if passable[m] && !reached[m] {
                    reached[m] = true;
                    stack.push(m);
                }
            }
        }
        reached
    }

    fn cues(&self, top_m: f64) -> Cues {
        let n = self.n_i * self.n_j;
        let seen: Vec<bool> = self.top_m.iter().map(|h| h.is_finite()).collect();
        // Closing (grow one cell, then shrink one) fills gaps between samples, but not where the
        // table itself was seen: a hole seen at a slant shows only a sliver of the table.
        let grown: Vec<bool> = (0..n).map(|k| seen[k] || self.neighbours(k).any(|m| seen[m])).collect();
        let occupied: Vec<bool> = (0..n)
            .map(|k| seen[k] || (!self.table[k] && grown[k] && self.neighbours(k).all(|m| grown[m])))
            .collect();
        // Empty cells reachable from the border are outside; the rest are enclosed.
        let empty: Vec<bool> = occupied.iter().map(|o| !o).collect();
        let outside = self.flood_from_border(&empty);
        let footprint: Vec<bool> = (0..n).map(|k| !outside[k]).collect();
        let n_footprint = footprint.iter().filter(|f| **f).count().max(1);
        let enclosed: Vec<usize> = (0..n).filter(|&k| footprint[k] && !occupied[k]).collect();
        // City-block distance to the outside, two passes.
        let mut dist = vec![0u32; n];
        for k in 0..n {
            if footprint[k] {
                let (i, j) = (k / self.n_j, k % self.n_j);
                let up = if i > 0 { dist[k - self.n_j] } else { 0 };
                let left = if j > 0 { dist[k - 1] } else { 0 };
                dist[k] = up.min(left) + 1;
            }
        }
        for k in (0..n).rev() {
            if footprint[k] {
                let (i, j) = (k / self.n_j, k % self.n_j);
                let down = if i + 1 < self.n_i { dist[k + self.n_j] } else { 0 };
                let right = if j + 1 < self.n_j { dist[k + 1] } else { 0 };
                dist[k] = dist[k].min(down.min(right) + 1);
            }
        }
        // The table seen through the object: low samples in an enclosed empty cell, or the table
        // itself seen in the object's cells but cut off from the table around it by its high
        // parts (a hole seen at a slant shows a sliver of the table next to the inner wall, in the
        // same cells; the low part of an outer wall cuts nothing off).
        let passable: Vec<bool> = (0..n).map(|k| !occupied[k] || self.table[k]).collect();
        let reached = self.flood_from_border(&passable);
        let n_table_hole = (0..n)
            .filter(|&k| footprint[k] && ((self.table[k] && !occupied[k]) || (self.beyond[k] && !reached[k])))
            .count();
        let table_hole = n_table_hole >= 3 && n_table_hole * 100 >= n_footprint;
        let d_max = dist.iter().copied().max().unwrap_or(0);
        let median = |keep: &dyn Fn(u32) -> bool| {
            let mut h: Vec<f32> = (0..n)
                .filter(|&k| seen[k] && keep(dist[k]))
                .map(|k| self.top_m[k])
                .collect();
            h.sort_by(f32::total_cmp);
            (h.len() >= 5).then(|| f64::from(h[h.len() / 2]))
        };
        let rim_cells = (d_max / 6).max(2);
        let core = median(&|d| 2 * d >= d_max);
        let rim = median(&|d| d > 0 && d <= rim_cells);
        let concave = match (core, rim) {
            (Some(core), Some(rim)) => rim >= 0.75 * top_m && core < CONCAVE_CORE * rim,
            _ => false,
        };
        let seen_cells: Vec<f32> = self.top_m.iter().copied().filter(|h| h.is_finite()).collect();
        let flat_fraction = seen_cells.iter().filter(|h| f64::from(**h) >= 0.75 * top_m).count() as f64
            / seen_cells.len().max(1) as f64;
        Cues {
            footprint_area_m2: n_footprint as f64 * self.cell_m * self.cell_m,
            enclosed_fraction: enclosed.len() as f64 / n_footprint as f64,
            table_hole,
            concave,
            flat_fraction,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tightest_rectangle_of_a_turned_square_is_that_square() {
        let (s, c) = 0.3f64.sin_cos();
        let corners: Vec<[f64; 2]> = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0], [0.2, 0.1]]
            .iter()
            .map(|p| [0.5 + 0.02 * (c * p[0] - s * p[1]), 0.1 + 0.02 * (s * p[0] + c * p[1])])
            .collect();
        let hull = convex_hull(&corners);
        assert_eq!(hull.len(), 4);
        assert!((polygon_area(&hull) - 0.0016).abs() < 1e-12);
        let rect = min_area_rect(&hull);
        assert!((rect.extents_m[0] - 0.04).abs() < 1e-12 && (rect.extents_m[1] - 0.04).abs() < 1e-12);
        assert!((rect.center_m[0] - 0.5).abs() < 1e-12 && (rect.center_m[1] - 0.1).abs() < 1e-12);
        let (yaw, _) = normalized_yaw(rect.angle_rad, rect.extents_m);
        assert!((yaw - 0.3).abs() < 1e-12, "{yaw}");
    }

    #[test]
    fn yaw_is_brought_into_a_quarter_turn_with_the_sides_swapped() {
        let (yaw, ext) = normalized_yaw(0.3 + FRAC_PI_2, [0.07, 0.05]);
        assert!((yaw - 0.3).abs() < 1e-12);
        assert_eq!(ext, [0.05, 0.07]);
        let (yaw, ext) = normalized_yaw(0.3 - std::f64::consts::PI, [0.07, 0.05]);
        assert!((yaw - 0.3).abs() < 1e-12);
        assert_eq!(ext, [0.07, 0.05]);
    }
}
