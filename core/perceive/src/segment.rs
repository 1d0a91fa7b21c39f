//! Segmentation: what stands above the table, split into objects where the height jumps or the
//! colour changes.
//!
//! Foreground is every sample higher than a threshold above the plane, opened (eroded, then grown
//! back inside the foreground) so that single noisy samples and one-sample fringes vanish. Regions
//! grow breadth-first over 4-neighbours; a neighbour joins when its height is within a step of the
//! sample it is reached from and its chromaticity `(r, g, b) / (r + g + b)` is near the region's
//! mean. Chromaticity ignores shading, so a lit top and a shaded side of one object stay together,
//! while touching objects of different colours part.

use std::collections::VecDeque;

use crate::surface::Surface;

/// Samples darker than this (sum of channels) carry no usable chromaticity.
const MIN_BRIGHTNESS: u32 = 60;

/// Thresholds of the segmentation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Segmenting {
    pub(crate) min_height_m: f32,
    pub(crate) max_step_m: f32,
    pub(crate) max_chroma_step: f32,
    pub(crate) min_samples: usize,
}

fn chroma(rgb: [u8; 3]) -> Option<[f32; 2]> {
    let sum = u32::from(rgb[0]) + u32::from(rgb[1]) + u32::from(rgb[2]);
    (sum >= MIN_BRIGHTNESS).then(|| {
        let s = sum as f32;
        [f32::from(rgb[0]) / s, f32::from(rgb[1]) / s]
    })
}

/// The foreground after opening: `heights_m` above the plane (NaN = unknown).
pub(crate) fn foreground(surface: &Surface, heights_m: &[f32], min_height_m: f32) -> Vec<bool> {
    let (rows, cols) = (surface.n_rows, surface.n_cols);
    let raw: Vec<bool> = heights_m.iter().map(|h| *h > min_height_m).collect();
    let at = |mask: &[bool], r: isize, c: isize| {
        r >= 0 && c >= 0 && (r as usize) < rows && (c as usize) < cols && mask[r as usize * cols + c as usize]
    };
    let mut eroded = vec![false; raw.len()];
    for r in 0..rows as isize {
        for c in 0..cols as isize {
            eroded[r as usize * cols + c as usize] =
                at(&raw, r, c) && at(&raw, r - 1, c) && at(&raw, r + 1, c) && at(&raw, r, c - 1) && at(&raw, r, c + 1);
        }
    }
    let mut opened = vec![false; raw.len()];
    for r in 0..rows as isize {
        for c in 0..cols as isize {
            let i = r as usize * cols + c as usize;
            opened[i] = raw[i]
                && (eroded[i]
                    || at(&eroded, r - 1, c)
                    || at(&eroded, r + 1, c)
                    || at(&eroded, r, c - 1)
                    || at(&eroded, r, c + 1));
        }
    }
    opened
}

/// Seeds are taken highest first, in bands this high, so that an object grows from its top and a
/// low fragment (noise on a container's floor) cannot claim a wall by climbing it.
const SEED_BAND_M: f32 = 0.002;

/// Foreground samples ordered by height band, highest first, then row-major (a counting sort).
fn seeds_highest_first(fg: &[bool], heights_m: &[f32]) -> Vec<usize> {
    let band = |i: usize| (heights_m[i].max(0.0) / SEED_BAND_M) as usize;
    let n_bands = (0..fg.len()).filter(|&i| fg[i]).map(band).max().map_or(0, |b| b + 1);
    let mut start = vec![0usize; n_bands + 1];
    for i in (0..fg.len()).filter(|&i| fg[i]) {
        start[n_bands - 1 - band(i) + 1] += 1;
    }
    for b in 0..n_bands {
        start[b + 1] += start[b];
    }
    let mut order = vec![0usize; start[n_bands]];
    for i in (0..fg.len()).filter(|&i| fg[i]) {
        let slot = &mut start[n_bands - 1 - band(i)];
        order[*slot] = i;
        *slot += 1;
    }
    order
}

/// The objects: each a list of sample indices, grown from the highest unclaimed sample first.
pub(crate) fn segment(surface: &Surface, heights_m: &[f32], settings: &Segmenting) -> Vec<Vec<usize>> {
    let (rows, cols) = (surface.n_rows, surface.n_cols);
    let fg = foreground(surface, heights_m, settings.min_height_m);
    let mut label = vec![false; fg.len()];
    let mut regions = Vec::new();
    let mut queue = VecDeque::new();
    let max_chroma_sq = settings.max_chroma_step * settings.max_chroma_step;
    for seed in seeds_highest_first(&fg, heights_m) {
        if label[seed] {
            continue;
        }
        label[seed] = true;
        queue.clear();
        queue.push_back(seed);
        let mut members = Vec::new();
        let mut chroma_sum = [0.0f64; 2];
        let mut n_chroma = 0usize;
        while let Some(i) = queue.pop_front() {
            members.push(i);
            if let Some(c) = chroma(surface.rgb[i]) {
                chroma_sum[0] += f64::from(c[0]);
                chroma_sum[1] += f64::from(c[1]);
                n_chroma += 1;
            }
            let (r, c) = (i / cols, i % cols);
            let neighbours = [
                (r > 0).then(|| i - cols),
                (r + 1 < rows).then(|| i + cols),
                (c > 0).then(|| i - 1),
                (c + 1 < cols).then(|| i + 1),
            ];
            for j in neighbours.into_iter().flatten() {
                if !fg[j] || label[j] {
                    continue;
                }
                if (heights_m[j] - heights_m[i]).abs() > settings.max_step_m {
                    continue;
                }
                if let (Some(cj), true) = (chroma(surface.rgb[j]), n_chroma > 0) {
                    let mean = [
                        (chroma_sum[0] / n_chroma as f64) as f32,
                        (chroma_sum[1] / n_chroma as f64) as f32,
                    ];
                    let d = (cj[0] - mean[0]).powi(2) + (cj[1] - mean[1]).powi(2);
                    if d > max_chroma_sq {
                        continue;
                    }
                }
                label[j] = true;
                queue.push_back(j);
            }
        }
        if members.len() >= settings.min_samples {
            regions.push(members);
        }
    }
    regions
}
