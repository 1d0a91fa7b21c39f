//! A dense layer for the hand-written inference passes: `y = x W + b` over rows, and the
//! gradient with respect to `x`. Weights are kept in both orders so both passes are the one
//! register-tiled kernel of `matmul.rs` over contiguous rows.

use super::matmul::add_matmul;

/// Slope of LeakyReLU for negative inputs (PyTorch's default, as the reference uses).
pub const LEAKY_SLOPE: f32 = 0.01;

/// `W` is `[n_in][n_out]` (burn's `Linear` layout), `wt` its transpose.
#[derive(Debug, Clone)]
pub struct Dense {
    /// Inputs per row.
    pub n_in: usize,
    /// Outputs per row.
    pub n_out: usize,
    w: Vec<f32>,
    wt: Vec<f32>,
    b: Vec<f32>,
}

impl Dense {
    /// A layer from its weights `w` (`[n_in][n_out]`) and biases `b` (`[n_out]`).
    pub fn new(n_in: usize, n_out: usize, w: Vec<f32>, b: Vec<f32>) -> Dense {
        debug_assert_eq!(w.len(), n_in * n_out);
        debug_assert_eq!(b.len(), n_out);
        let mut wt = vec![0.0; n_in * n_out];
        for i in 0..n_in {
            for j in 0..n_out {
                wt[j * n_in + i] = w[i * n_out + j];
            }
        }
        Dense { n_in, n_out, w, wt, b }
    }

    /// `y[r] = x[r] W + b` for `n_rows` rows.
    pub fn forward(&self, x: &[f32], y: &mut [f32], n_rows: usize) {
        let (n_in, n_out) = (self.n_in, self.n_out);
        for out in y[..n_rows * n_out].chunks_exact_mut(n_out) {
            out.copy_from_slice(&self.b);
        }
        add_matmul(x, &self.w, y, n_rows, n_in, n_out);
    }

    /// `gx[r] += gy[r] Wᵀ` for `n_rows` rows (accumulates).
    pub fn backward_input(&self, gy: &[f32], gx: &mut [f32], n_rows: usize) {
        add_matmul(gy, &self.wt, gx, n_rows, self.n_out, self.n_in);
    }
}

/// LeakyReLU in place.
pub fn leaky_relu(x: &mut [f32]) {
    for v in x {
        if *v < 0.0 {
            *v *= LEAKY_SLOPE;
        }
    }
}

/// Multiplies `g` by LeakyReLU's derivative at the pre-activations `pre`.
pub fn leaky_relu_backward(pre: &[f32], g: &mut [f32]) {
    for (g, &p) in g.iter_mut().zip(pre) {
        if p < 0.0 {
            *g *= LEAKY_SLOPE;
        }
    }
}

/// An MLP with LeakyReLU between layers and a scalar output, run over rows.
#[derive(Debug, Clone)]
pub struct Mlp {
    /// The layers, input first; the last has one output.
    pub layers: Vec<Dense>,
}

/// Reusable buffers of an MLP pass over up to `n_rows` rows.
#[derive(Debug, Default)]
pub struct MlpScratch {
    /// Every layer's pre-activation, layer after layer.
    pre: Vec<f32>,
    /// The current layer's input after LeakyReLU.
    act: Vec<f32>,
    g: Vec<f32>,
    g_prev: Vec<f32>,
}

impl Mlp {
    fn max_width(&self) -> usize {
        self.layers.iter().map(|l| l.n_out.max(l.n_in)).max().unwrap_or(1)
    }

    /// Runs the MLP over `n_rows` rows of `x`; writes each row's scalar output into `out` and
    /// keeps the pre-activations in `scratch` for `backward_input`.
    pub fn forward(&self, x: &[f32], n_rows: usize, scratch: &mut MlpScratch, out: &mut [f32]) {
        let total: usize = self.layers.iter().map(|l| l.n_out).sum::<usize>() * n_rows;
        scratch.pre.resize(total, 0.0);
        scratch.act.resize(self.max_width() * n_rows, 0.0);
        let mut offset = 0;
        for (k, layer) in self.layers.iter().enumerate() {
            let len = layer.n_out * n_rows;
            let (pre_done, pre_rest) = scratch.pre.split_at_mut(offset);
            let y = &mut pre_rest[..len];
            if k == 0 {
                layer.forward(x, y, n_rows);
            } else {
                let prev_len = self.layers[k - 1].n_out * n_rows;
                let act = &mut scratch.act[..prev_len];
                act.copy_from_slice(&pre_done[offset - prev_len..offset]);
                leaky_relu(act);
                layer.forward(act, y, n_rows);
            }
            offset += len;
        }
        let last = self.layers.last().map_or(1, |l| l.n_out);
        debug_assert_eq!(last, 1);
        out[..n_rows].copy_from_slice(&scratch.pre[offset - n_rows..offset]);
    }

    /// After `forward`, adds into `gx` the gradient with respect to `x` of `Σ_r g_out[r]·out[r]`.
    pub fn backward_input(&self, g_out: &[f32], n_rows: usize, scratch: &mut MlpScratch, gx: &mut [f32]) {
        let mut ends = 0;
        for layer in &self.layers {
            ends += layer.n_out * n_rows;
        }
        let mut offset = ends;
        scratch.g.clear();
        scratch.g.extend_from_slice(&g_out[..n_rows]);
        for k in (0..self.layers.len()).rev() {
            let layer = &self.layers[k];
            offset -= layer.n_out * n_rows;
            if k == 0 {
                layer.backward_input(&scratch.g, gx, n_rows);
            } else {
                let prev_len = self.layers[k - 1].n_out * n_rows;
                scratch.g_prev.clear();
                scratch.g_prev.resize(prev_len, 0.0);
                layer.backward_input(&scratch.g, &mut scratch.g_prev, n_rows);
                leaky_relu_backward(&scratch.pre[offset - prev_len..offset], &mut scratch.g_prev);
                std::mem::swap(&mut scratch.g, &mut scratch.g_prev);
            }
        }
    }
}
