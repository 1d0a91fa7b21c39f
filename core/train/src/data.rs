//! Training data from an example set: positives in a table-centred metre frame, augmentation,
//! Langevin start points, and the examples' own statistics that judge sample quality.
//!
//! Nothing here knows any concept: the statistics are computed from the examples alone, so a
//! concept taught later is judged by its own examples.

use rand::Rng as _;
use rand_chacha::ChaCha8Rng;

use srem_plan::ExampleSet;
use srem_plan::energy::frame::{N_RELATION_FEATURES, UNITS_PER_METRE, relation_features};
use srem_plan::{Error, Result};

/// One (subject, reference) pair in metres relative to the table centre, with the table's
/// half extents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PairSample {
    pub(crate) subject_center: [f32; 2],
    pub(crate) subject_size: [f32; 2],
    pub(crate) reference_center: [f32; 2],
    pub(crate) reference_size: [f32; 2],
    pub(crate) table_half: [f32; 2],
}

impl PairSample {
    /// Whether the subject's and the reference's footprints overlap (touching is not overlapping).
    pub(crate) fn boxes_overlap(&self) -> bool {
        (0..2).all(|a| {
            (self.subject_center[a] - self.reference_center[a]).abs()
                < 0.5 * (self.subject_size[a] + self.reference_size[a])
        })
    }

    /// The pair's corner differences, in normalised units.
    pub(crate) fn features(&self) -> [f32; N_RELATION_FEATURES] {
        relation_features(
            self.subject_center,
            self.subject_size,
            self.reference_center,
            self.reference_size,
            UNITS_PER_METRE,
        )
    }
}

/// One set of members in metres relative to the table centre.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SetSample {
    pub(crate) centers: Vec<[f32; 2]>,
    /// Largest half extent of any member, for keeping centres on the table.
    pub(crate) half_size: f32,
    pub(crate) table_half: [f32; 2],
}

fn table_frame(scene: &srem_plan::Scene) -> ([f64; 2], [f32; 2]) {
    let ws = scene.workspace;
    let c = ws.center();
    (
        c,
        [(0.5 * (ws.x[1] - ws.x[0])) as f32, (0.5 * (ws.y[1] - ws.y[0])) as f32],
    )
}

fn rel(p: [f64; 2], c: [f64; 2]) -> [f32; 2] {
    [(p[0] - c[0]) as f32, (p[1] - c[1]) as f32]
}

/// Every subject × reference pair of every example.
pub(crate) fn relation_positives(set: &ExampleSet) -> Result<Vec<PairSample>> {
    let mut out = Vec::new();
    for ex in &set.examples {
        let (c, half) = table_frame(&ex.scene);
        for s in &ex.subjects {
            for r in &ex.references {
                let (Some(si), Some(ri)) = (ex.scene.index_of(s), ex.scene.index_of(r)) else {
                    continue;
                };
                let (fs, fr) = (ex.scene.objects[si].footprint(), ex.scene.objects[ri].footprint());
                let (ss, rs) = (fs.size(), fr.size());
                out.push(PairSample {
                    subject_center: rel(fs.center(), c),
                    subject_size: [ss[0] as f32, ss[1] as f32],
                    reference_center: rel(fr.center(), c),
                    reference_size: [rs[0] as f32, rs[1] as f32],
                    table_half: half,
                });
            }
        }
    }
    found_any(out, set, "subject-reference pair")
}

/// `out`, or an error saying `set` has no `what` when it is empty.
fn found_any<T>(out: Vec<T>, set: &ExampleSet, what: &str) -> Result<Vec<T>> {
    if out.is_empty() {
        return Err(Error::invalid(format!("example set {:?} has no {what}", set.concept)));
    }
    Ok(out)
}

/// Every example's member set.
pub(crate) fn shape_positives(set: &ExampleSet) -> Result<Vec<SetSample>> {
    let mut out = Vec::new();
    for ex in &set.examples {
        let (c, half) = table_frame(&ex.scene);
        let mut centers = Vec::new();
        let mut half_size = 0.0f32;
        for m in &ex.members {
            let Some(i) = ex.scene.index_of(m) else { continue };
            let f = ex.scene.objects[i].footprint();
            centers.push(rel(f.center(), c));
            let s = f.size();
            half_size = half_size.max(0.5 * s[0].max(s[1]) as f32);
        }
        if centers.len() >= 2 {
            out.push(SetSample {
                centers,
                half_size,
                table_half: half,
            });
        }
    }
    found_any(out, set, "member set of two or more")
}

/// Standard normal draw (Box–Muller).
pub(crate) fn normal(rng: &mut ChaCha8Rng) -> f32 {
    let u1: f32 = rng.random_range(f32::EPSILON..1.0);
    let u2: f32 = rng.random::<f32>();
    (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
}

/// Scale range of the augmentation.
const SCALE_RANGE: (f32, f32) = (0.8, 1.25);

/// A positive pair scaled about its midpoint and moved as a whole, staying on the table.
pub(crate) fn augment_pair(p: &PairSample, rng: &mut ChaCha8Rng) -> PairSample {
    let k = rng.random_range(SCALE_RANGE.0..SCALE_RANGE.1);
    let mid = [
        0.5 * (p.subject_center[0] + p.reference_center[0]),
        0.5 * (p.subject_center[1] + p.reference_center[1]),
    ];
    let mut q = *p;
    for a in 0..2 {
        q.subject_center[a] = mid[a] + k * (p.subject_center[a] - mid[a]);
        q.reference_center[a] = mid[a] + k * (p.reference_center[a] - mid[a]);
        q.subject_size[a] = k * p.subject_size[a];
        q.reference_size[a] = k * p.reference_size[a];
    }
    for a in 0..2 {
        let lo = (q.subject_center[a] - 0.5 * q.subject_size[a]).min(q.reference_center[a] - 0.5 * q.reference_size[a]);
        let hi = (q.subject_center[a] + 0.5 * q.subject_size[a]).max(q.reference_center[a] + 0.5 * q.reference_size[a]);
        let (t_min, t_max) = (-p.table_half[a] - lo, p.table_half[a] - hi);
        if t_min >= t_max {
            return *p;
        }
        let t = rng.random_range(t_min..t_max);
        q.subject_center[a] += t;
        q.reference_center[a] += t;
    }
    q
}

/// A pair whose x extents (centres and sizes along x) are `a`'s and whose y extents are `b`'s.
/// A relation's even corner differences depend on x extents only and its odd ones on y extents
/// only, so the mixed pair has `a`'s x features and `b`'s y features.
pub(crate) fn mix_axes(a: &PairSample, b: &PairSample) -> PairSample {
    PairSample {
        subject_center: [a.subject_center[0], b.subject_center[1]],
        subject_size: [a.subject_size[0], b.subject_size[1]],
        reference_center: [a.reference_center[0], b.reference_center[1]],
        reference_size: [a.reference_size[0], b.reference_size[1]],
        table_half: [a.table_half[0], b.table_half[1]],
    }
}

/// The smallest and largest extent of any box of the pairs, along either axis.
pub(crate) fn size_range(pairs: &[PairSample]) -> [f32; 2] {
    pairs
        .iter()
        .flat_map(|p| p.subject_size.into_iter().chain(p.reference_size))
        .fold([f32::INFINITY, 0.0f32], |r, s| [r[0].min(s), r[1].max(s)])
}

/// A pair whose boxes take new extents, each box and axis apart, drawn log-uniformly from
/// `range`, with the pair's arrangement along each axis kept. Where the two extents are apart,
/// their facing edges stay put, so the gap between them is kept; where they overlap, each box is
/// resized about its centre, and the axis keeps its old extents if that would change the order of
/// any subject edge and reference edge (the signs of its corner differences). An axis whose new
/// extents would not fit on the table keeps its old ones too.
pub(crate) fn resize_boxes(p: &PairSample, range: [f32; 2], rng: &mut ChaCha8Rng) -> PairSample {
    let (ln_lo, ln_hi) = (range[0].max(1e-3).ln(), range[1].max(1e-3).ln());
    let mut draw = || {
        if ln_hi > ln_lo {
            rng.random_range(ln_lo..ln_hi).exp()
        } else {
            range[1]
        }
    };
    let mut q = *p;
    for a in 0..2 {
        let (s_size, r_size) = (draw(), draw());
        let (sc, ss, rc, rs) = (
            p.subject_center[a],
            p.subject_size[a],
            p.reference_center[a],
            p.reference_size[a],
        );
        let edges = |c: f32, size: f32| [c - 0.5 * size, c + 0.5 * size];
        let (s, r) = (edges(sc, ss), edges(rc, rs));
        let (new_sc, new_rc) = if s[1] <= r[0] {
            (s[1] - 0.5 * s_size, r[0] + 0.5 * r_size)
        } else if r[1] <= s[0] {
            (s[0] + 0.5 * s_size, r[1] - 0.5 * r_size)
        } else {
            (sc, rc)
        };
        let (new_s, new_r) = (edges(new_sc, s_size), edges(new_rc, r_size));
        let order = |s: [f32; 2], r: [f32; 2]| [s[0] < r[0], s[1] < r[1], s[0] < r[1], s[1] < r[0]];
        let fits = new_s[1].max(new_r[1]) - new_s[0].min(new_r[0]) <= 2.0 * p.table_half[a];
        if fits && order(new_s, new_r) == order(s, r) {
            q.subject_center[a] = new_sc;
            q.subject_size[a] = s_size;
            q.reference_center[a] = new_rc;
            q.reference_size[a] = r_size;
        }
    }
    q
}

/// A start point for a negative just past the nearest edge that every example keeps to: of the
/// corner differences with the same sign in every example (`signs`, from `RelationStats`), the one
/// nearest zero for `p`, the subject moved along its axis until it has the other sign, by `past_m`
/// metres. None when the examples share no sign or the table has no room past the edge.
pub(crate) fn edge_start(p: &PairSample, signs: &[i8; 8], past_m: f32) -> Option<[f32; 2]> {
    let f = p.features();
    let k = (0..8)
        .filter(|&k| signs[k] != 0)
        .min_by(|&i, &j| f[i].abs().total_cmp(&f[j].abs()))?;
    let (a, sign) = (k % 2, f32::from(signs[k]));
    let f_m = f[k] / UNITS_PER_METRE;
    let mut c = p.subject_center;
    c[a] -= f_m + sign * past_m;
    clamp_center(&mut c, p.subject_size, p.table_half);
    let moved = PairSample {
        subject_center: c,
        ..*p
    };
    (moved.features()[k] * sign < 0.0).then_some(c)
}

/// Clamps a centre so a box of `size` stays on the table.
pub(crate) fn clamp_center(c: &mut [f32; 2], size: [f32; 2], table_half: [f32; 2]) {
    for a in 0..2 {
        let m = (table_half[a] - 0.5 * size[a]).max(0.0);
        c[a] = c[a].clamp(-m, m);
    }
}

/// A start point for a negative: the positive's subject, uniform over the table (half the time)
/// or the positive's subject perturbed.
pub(crate) fn relation_start(p: &PairSample, rng: &mut ChaCha8Rng) -> [f32; 2] {
    let mut c = if rng.random::<f32>() < 0.5 {
        let mut c = [0.0; 2];
        for (a, ca) in c.iter_mut().enumerate() {
            let m = (p.table_half[a] - 0.5 * p.subject_size[a]).max(1e-4);
            *ca = rng.random_range(-m..m);
        }
        c
    } else {
        let sigma = rng.random_range(0.02..0.2f32);
        [
            p.subject_center[0] + sigma * normal(rng),
            p.subject_center[1] + sigma * normal(rng),
        ]
    };
    clamp_center(&mut c, p.subject_size, p.table_half);
    c
}

/// A positive set turned about its centroid, scaled and moved, staying on the table.
pub(crate) fn augment_set(s: &SetSample, rotate: bool, rng: &mut ChaCha8Rng) -> SetSample {
    let n = s.centers.len() as f32;
    let mean = s
        .centers
        .iter()
        .fold([0.0f32; 2], |m, c| [m[0] + c[0] / n, m[1] + c[1] / n]);
    let angle = if rotate {
        rng.random_range(-std::f32::consts::PI..std::f32::consts::PI)
    } else {
        0.0
    };
    let (sin, cos) = angle.sin_cos();
    let mut k = rng.random_range(SCALE_RANGE.0..SCALE_RANGE.1);
    let rel: Vec<[f32; 2]> = s
        .centers
        .iter()
        .map(|c| {
            let d = [c[0] - mean[0], c[1] - mean[1]];
            [cos * d[0] - sin * d[1], sin * d[0] + cos * d[1]]
        })
        .collect();
    // Shrink the scale if the turned set would not fit on the table.
    for a in 0..2 {
        let span = rel.iter().map(|d| d[a].abs()).fold(0.0f32, f32::max);
        let room = (s.table_half[a] - s.half_size).max(1e-3);
        if span * k > room {
            k = room / span.max(1e-6);
        }
    }
    let mut out = s.clone();
    let mut shift = [0.0f32; 2];
    for a in 0..2 {
        let lo = rel.iter().map(|d| d[a] * k).fold(f32::INFINITY, f32::min);
        let hi = rel.iter().map(|d| d[a] * k).fold(f32::NEG_INFINITY, f32::max);
        let m = s.table_half[a] - s.half_size;
        let (t_min, t_max) = (-m - lo, m - hi);
        shift[a] = if t_min < t_max {
            rng.random_range(t_min..t_max)
        } else {
            0.5 * (t_min + t_max)
        };
    }
    for (o, d) in out.centers.iter_mut().zip(&rel) {
        *o = [shift[0] + k * d[0], shift[1] + k * d[1]];
    }
    out
}

/// Start points for a shape negative: every member uniform over the table (half the time) or
/// the positive's members perturbed.
pub(crate) fn set_start(s: &SetSample, rng: &mut ChaCha8Rng) -> Vec<[f32; 2]> {
    let m = [
        (s.table_half[0] - s.half_size).max(1e-3),
        (s.table_half[1] - s.half_size).max(1e-3),
    ];
    if rng.random::<f32>() < 0.5 {
        s.centers
            .iter()
            .map(|_| [rng.random_range(-m[0]..m[0]), rng.random_range(-m[1]..m[1])])
            .collect()
    } else {
        let sigma = rng.random_range(0.02..0.15f32);
        s.centers
            .iter()
            .map(|c| {
                [
                    (c[0] + sigma * normal(rng)).clamp(-m[0], m[0]),
                    (c[1] + sigma * normal(rng)).clamp(-m[1], m[1]),
                ]
            })
            .collect()
    }
}

/// What the examples of a relation share: the sign of each corner difference that has the same
/// sign in every example (0 where the examples disagree). A sample "looks like the examples" when
/// it has every shared sign.
#[derive(Debug, Clone)]
pub(crate) struct RelationStats {
    signs: [i8; 8],
}

impl RelationStats {
    pub(crate) fn new(positives: &[PairSample]) -> RelationStats {
        let mut signs = [0i8; 8];
        for (k, s) in signs.iter_mut().enumerate() {
            let f = |p: &PairSample| p.features()[k];
            if positives.iter().all(|p| f(p) > 0.0) {
                *s = 1;
            } else if positives.iter().all(|p| f(p) < 0.0) {
                *s = -1;
            }
        }
        RelationStats { signs }
    }

    pub(crate) fn looks_satisfied(&self, p: &PairSample) -> bool {
        let f = p.features();
        self.signs
            .iter()
            .zip(f)
            .all(|(&s, v)| s == 0 || (s > 0 && v > 0.0) || (s < 0 && v < 0.0))
    }

    /// The shared signs, for the card.
    pub(crate) fn signs(&self) -> [i8; 8] {
        self.signs
    }
}

/// Scale- and rotation-free statistics of a point set: spread of the distances to the centroid
/// (relative to their mean), thinness (√(λ_min/λ_max) of the covariance) and spread of the
/// nearest-neighbour distances (relative to their mean).
pub(crate) fn set_statistics(centers: &[[f32; 2]]) -> [f32; 3] {
    let n = centers.len() as f32;
    let mean = centers
        .iter()
        .fold([0.0f32; 2], |m, c| [m[0] + c[0] / n, m[1] + c[1] / n]);
    let cv = |v: &[f32]| {
        let m = v.iter().sum::<f32>() / v.len() as f32;
        let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f32>() / v.len() as f32;
        var.sqrt() / m.max(1e-6)
    };
    let radii: Vec<f32> = centers
        .iter()
        .map(|c| ((c[0] - mean[0]).powi(2) + (c[1] - mean[1]).powi(2)).sqrt())
        .collect();
    let (mut sxx, mut syy, mut sxy) = (0.0f32, 0.0f32, 0.0f32);
    for c in centers {
        let d = [c[0] - mean[0], c[1] - mean[1]];
        sxx += d[0] * d[0];
        syy += d[1] * d[1];
        sxy += d[0] * d[1];
    }
    let tr = sxx + syy;
    let det = sxx * syy - sxy * sxy;
    let disc = (0.25 * tr * tr - det).max(0.0).sqrt();
    let (l_max, l_min) = (0.5 * tr + disc, (0.5 * tr - disc).max(0.0));
    let thin = (l_min / l_max.max(1e-12)).sqrt();
    let nn: Vec<f32> = centers
        .iter()
        .enumerate()
        .map(|(i, c)| {
            centers
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, o)| ((c[0] - o[0]).powi(2) + (c[1] - o[1]).powi(2)).sqrt())
                .fold(f32::INFINITY, f32::min)
        })
        .collect();
    [cv(&radii), thin, cv(&nn)]
}

/// The range of `set_statistics` over the examples, widened a little; a sample "looks like the
/// examples" when each of its statistics is in range.
#[derive(Debug, Clone)]
pub(crate) struct SetStats {
    lo: [f32; 3],
    hi: [f32; 3],
}

impl SetStats {
    pub(crate) fn new(positives: &[SetSample]) -> SetStats {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in positives {
            let s = set_statistics(&p.centers);
            for k in 0..3 {
                lo[k] = lo[k].min(s[k]);
                hi[k] = hi[k].max(s[k]);
            }
        }
        for k in 0..3 {
            let m = 0.05 + 0.25 * (hi[k] - lo[k]);
            lo[k] -= m;
            hi[k] += m;
        }
        SetStats { lo, hi }
    }

    pub(crate) fn looks_satisfied(&self, centers: &[[f32; 2]]) -> bool {
        let s = set_statistics(centers);
        (0..3).all(|k| s[k] >= self.lo[k] && s[k] <= self.hi[k])
    }

    pub(crate) fn ranges(&self) -> ([f32; 3], [f32; 3]) {
        (self.lo, self.hi)
    }
}
