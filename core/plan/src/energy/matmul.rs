//! The one matrix kernel of the hand-written passes: `y += x W` over rows.
//!
//! Where the CPU has AVX2, a tile of 4 rows × 16 (or 8) columns of `y` is held in registers while
//! the inner dimension runs, so each row of `W` is loaded once per four rows and no partial sum
//! goes through memory. Elsewhere (and for the rows and columns a tile does not cover) a plain
//! loop runs. Both sum every element in the same order (its starting value, then `x[r][k]·W[k][c]`
//! for `k` ascending, a multiply then an add: never fused), so the result is the same bit for bit
//! on any machine, with or without AVX2.

/// Rows of a register tile.
const TILE_ROWS: usize = 4;
/// Columns of a wide register tile (two AVX2 registers; a narrow one has eight).
const TILE_COLS: usize = 16;

/// `y[r] += x[r] W` for `n_rows` rows: `x` is `n_rows × n_k`, `w` is `n_k × n_cols`, `y` is
/// `n_rows × n_cols`, all row-major. A step `k` whose `x` values are all zero is skipped (it
/// would add zeros).
pub(super) fn add_matmul(x: &[f32], w: &[f32], y: &mut [f32], n_rows: usize, n_k: usize, n_cols: usize) {
    let x = &x[..n_rows * n_k];
    let w = &w[..n_k * n_cols];
    let y = &mut y[..n_rows * n_cols];
    let (mut tiled_rows, mut tiled_cols) = (0, 0);
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            tiled_rows = n_rows - n_rows % TILE_ROWS;
            let wide_cols = n_cols - n_cols % TILE_COLS;
            tiled_cols = n_cols - n_cols % 8;
            for r0 in (0..tiled_rows).step_by(TILE_ROWS) {
                for c0 in (0..wide_cols).step_by(TILE_COLS) {
                    // SAFETY: the CPU was just seen to have AVX2, the only feature it enables.
                    unsafe { avx2_tile::<2>(x, w, y, r0, c0, n_k, n_cols) };
                }
                if wide_cols < tiled_cols {
                    // SAFETY: as above.
                    unsafe { avx2_tile::<1>(x, w, y, r0, wide_cols, n_k, n_cols) };
                }
            }
        }
    }
    // What the tiles left: the columns past them in the tiled rows, then every column of the rest.
    for r in 0..n_rows {
        let c_start = if r < tiled_rows { tiled_cols } else { 0 };
        if c_start == n_cols {
            continue;
        }
        let yr = &mut y[r * n_cols + c_start..(r + 1) * n_cols];
        for (&xv, wrow) in x[r * n_k..(r + 1) * n_k].iter().zip(w.chunks_exact(n_cols)) {
            if xv == 0.0 {
                continue;
            }
            for (o, &wv) in yr.iter_mut().zip(&wrow[c_start..]) {
                *o += xv * wv;
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::{__m256, _mm256_add_ps, _mm256_loadu_ps, _mm256_mul_ps, _mm256_set1_ps, _mm256_storeu_ps};

/// Eight lanes of `s` from `at` (bounds checked).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn load(s: &[f32], at: usize) -> __m256 {
    let lanes = &s[at..at + 8];
    // SAFETY: `lanes` holds the eight f32 read; loadu has no alignment requirement.
    unsafe { _mm256_loadu_ps(lanes.as_ptr()) }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn store(s: &mut [f32], at: usize, v: __m256) {
    let lanes = &mut s[at..at + 8];
    // SAFETY: `lanes` holds the eight f32 written; storeu has no alignment requirement.
    unsafe { _mm256_storeu_ps(lanes.as_mut_ptr(), v) }
}

/// Rows `r0 .. r0 + 4`, columns `c0 .. c0 + 8 · L` of `y += x W` (`L` registers a row).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn avx2_tile<const L: usize>(x: &[f32], w: &[f32], y: &mut [f32], r0: usize, c0: usize, n_k: usize, n_cols: usize) {
    let zero = _mm256_set1_ps(0.0);
    let mut acc = [[zero; L]; TILE_ROWS];
    for r in 0..TILE_ROWS {
        for l in 0..L {
            acc[r][l] = load(y, (r0 + r) * n_cols + c0 + 8 * l);
        }
    }
    let rows = &x[r0 * n_k..(r0 + TILE_ROWS) * n_k];
    for k in 0..n_k {
        let xs = [rows[k], rows[n_k + k], rows[2 * n_k + k], rows[3 * n_k + k]];
        if xs == [0.0; TILE_ROWS] {
            continue;
        }
        let mut wk = [zero; L];
        for l in 0..L {
            wk[l] = load(w, k * n_cols + c0 + 8 * l);
        }
        for r in 0..TILE_ROWS {
            let b = _mm256_set1_ps(xs[r]);
            for l in 0..L {
                acc[r][l] = _mm256_add_ps(acc[r][l], _mm256_mul_ps(b, wk[l]));
            }
        }
    }
    for r in 0..TILE_ROWS {
        for l in 0..L {
            store(y, (r0 + r) * n_cols + c0 + 8 * l, acc[r][l]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plain loop the kernel must match bit for bit.
    fn reference(x: &[f32], w: &[f32], y: &mut [f32], n_rows: usize, n_k: usize, n_cols: usize) {
        for r in 0..n_rows {
            for k in 0..n_k {
                for c in 0..n_cols {
                    y[r * n_cols + c] += x[r * n_k + k] * w[k * n_cols + c];
                }
            }
        }
    }

    fn values(n: usize, seed: u32) -> Vec<f32> {
        (0..n as u32)
            .map(|i| {
                let h = (i.wrapping_mul(2_654_435_761) ^ seed.wrapping_mul(40_503)) % 2001;
                if h.is_multiple_of(7) {
                    0.0
                } else {
                    h as f32 / 1000.0 - 1.0
                }
            })
            .collect()
    }

    #[test]
    fn every_shape_matches_the_plain_loop_bit_for_bit() {
        for &(n_rows, n_k, n_cols) in &[
            (1, 8, 64),
            (7, 64, 64),
            (9, 64, 1),
            (56, 6, 64),
            (5, 3, 17),
            (4, 64, 33),
        ] {
            let x = values(n_rows * n_k, 1);
            let w = values(n_k * n_cols, 2);
            let start = values(n_rows * n_cols, 3);
            let mut want = start.clone();
            reference(&x, &w, &mut want, n_rows, n_k, n_cols);
            let mut got = start.clone();
            add_matmul(&x, &w, &mut got, n_rows, n_k, n_cols);
            for (a, b) in got.iter().zip(&want) {
                assert_eq!(a.to_bits(), b.to_bits(), "{n_rows}×{n_k}×{n_cols}");
            }
        }
    }
}
