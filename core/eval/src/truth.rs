//! Oracle truth tests of the built-in concepts (docs/formats.md's table). They score results in
//! benchmarks and tests; the energy planner never uses them.
//!
//! Relations compare axis-aligned footprints strictly, with no margin: left/right on world y,
//! behind/front on world x (behind = smaller x, nearer the robot, the benchmarks' "above").
//! Inside asks that more than 80 % of the subject's footprint lie in the reference's.
//! Shapes are scored by the spread of their members: 1 below 0.03 m, falling linearly to 0 at 0.06 m.

use srem_plan::Aabb;

/// Share of the subject's footprint that must lie in the reference's for "inside".
pub const INSIDE_AREA_RATIO: f64 = 0.8;
/// Spread (metres) below which a shape scores 1.
pub const SPREAD_FULL_M: f64 = 0.03;
/// Spread (metres) from which a shape scores 0.
pub const SPREAD_ZERO_M: f64 = 0.06;

/// Whether the relation `concept` holds for `subject` with respect to `reference`.
/// `None` when there is no oracle for that concept (a taught one).
pub fn relation_holds(concept: &str, subject: &Aabb, reference: &Aabb) -> Option<bool> {
    Some(match concept {
        "left" => subject.maxs[1] < reference.mins[1],
        "right" => subject.mins[1] > reference.maxs[1],
        "behind" => subject.maxs[0] < reference.mins[0],
        "front" => subject.mins[0] > reference.maxs[0],
        "inside" => {
            let area = subject.area();
            area > 0.0 && subject.intersection_area(reference) / area > INSIDE_AREA_RATIO
        }
        _ => return None,
    })
}

/// The spread (metres) a shape is judged by: for a circle the standard deviation of the members'
/// distances to their centroid; for a line the standard deviation of their signed perpendicular
/// distances to the total-least-squares line through them. `None` without an oracle.
pub fn shape_spread_m(concept: &str, centers: &[[f64; 2]]) -> Option<f64> {
    match concept {
        "circle" => Some(circle_spread_m(centers)),
        "line" => Some(line_spread_m(centers)),
        _ => None,
    }
}

/// The reward of a shape: 1 when its spread is below 0.03 m, falling linearly to 0 at 0.06 m.
/// `None` without an oracle; 0 for fewer than two members.
pub fn shape_reward(concept: &str, centers: &[[f64; 2]]) -> Option<f64> {
    let spread = shape_spread_m(concept, centers)?;
    if centers.len() < 2 {
        return Some(0.0);
    }
    Some(spread_reward(spread))
}

/// Whether the built-in oracles know this concept (relation or shape).
pub fn has_oracle(concept: &str) -> bool {
    matches!(
        concept,
        "left" | "right" | "behind" | "front" | "inside" | "circle" | "line"
    )
}

/// 1 below `SPREAD_FULL_M`, linear to 0 at `SPREAD_ZERO_M`.
pub(crate) fn spread_reward(spread_m: f64) -> f64 {
    if !spread_m.is_finite() {
        0.0
    } else if spread_m < SPREAD_FULL_M {
        1.0
    } else if spread_m < SPREAD_ZERO_M {
        (SPREAD_ZERO_M - spread_m) / (SPREAD_ZERO_M - SPREAD_FULL_M)
    } else {
        0.0
    }
}

fn centroid(centers: &[[f64; 2]]) -> [f64; 2] {
    let n = centers.len().max(1) as f64;
    let sum = centers.iter().fold([0.0, 0.0], |acc, c| [acc[0] + c[0], acc[1] + c[1]]);
    [sum[0] / n, sum[1] / n]
}

fn std_dev(values: &[f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    (values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n).sqrt()
}

fn circle_spread_m(centers: &[[f64; 2]]) -> f64 {
    let c = centroid(centers);
    let radii: Vec<f64> = centers
        .iter()
        .map(|p| ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2)).sqrt())
        .collect();
    std_dev(&radii)
}

/// The total-least-squares line passes through the centroid along the covariance's main axis, so
/// the signed perpendicular distances have mean 0 and their standard deviation is the square root
/// of the covariance's smaller eigenvalue.
fn line_spread_m(centers: &[[f64; 2]]) -> f64 {
    if centers.is_empty() {
        return 0.0;
    }
    let c = centroid(centers);
    let n = centers.len() as f64;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in centers {
        let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    let (sxx, sxy, syy) = (sxx / n, sxy / n, syy / n);
    let half_trace = 0.5 * (sxx + syy);
    let radius = (0.25 * (sxx - syy).powi(2) + sxy * sxy).sqrt();
    (half_trace - radius).max(0.0).sqrt()
}

#[cfg(test)]
mod tests;
