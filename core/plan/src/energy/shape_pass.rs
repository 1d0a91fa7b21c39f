//! The shape network's forward and input-gradient passes over a block of sets at once.
//!
//! Every per-member layer (the input layer, each attention layer's q, k, v, o and feed-forward
//! parts) runs as one matrix product over all members of all sets of the block (`sets × n` rows,
//! set after set, each row `width` contiguous f32), so a layer's weights are read once per block
//! rather than once per set; only the attention itself (n × n per head) and the mean pool run set
//! by set. Each row is computed exactly as a set of its own would be, so the energies and
//! gradients are the same bit for bit as one set at a time. The buffers live in a per-thread
//! scratch, reused from call to call.

use std::cell::RefCell;

use super::dense::{MlpScratch, leaky_relu, leaky_relu_backward};
use super::frame::UNITS_PER_METRE;
use super::interface::ShapeEnergy;
use super::shape_net::ShapeNet;

/// Sets per block: the activations of a block stay in the core's cache.
const SETS_PER_BLOCK: usize = 8;

/// Buffers of one block's pass; rows are members, set after set.
#[derive(Debug, Default)]
struct Scratch {
    /// Centred member positions, normalised units.
    u: Vec<[f32; 2]>,
    /// Member features: `rows × inputs.width()`.
    c: Vec<f32>,
    f_pre: Vec<f32>,
    /// Token states: `layers + 1` blocks of `rows × width`.
    h: Vec<f32>,
    /// After attention, before the feed-forward part, per layer.
    h_mid: Vec<f32>,
    q: Vec<f32>,
    k: Vec<f32>,
    v: Vec<f32>,
    /// Attention weights per layer: `sets × heads × n × n`.
    att: Vec<f32>,
    o: Vec<f32>,
    ff_pre: Vec<f32>,
    relu: Vec<f32>,
    /// Per set: the mean of its last token states.
    pooled: Vec<f32>,
    mlp: MlpScratch,
    dpool: Vec<f32>,
    dh: Vec<f32>,
    dh1: Vec<f32>,
    dff: Vec<f32>,
    dq: Vec<f32>,
    dk: Vec<f32>,
    dv: Vec<f32>,
    d_o: Vec<f32>,
    da: Vec<f32>,
    dc: Vec<f32>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// Runs `f` with this thread's scratch.
fn with_scratch<T>(f: impl FnOnce(&mut Scratch) -> T) -> T {
    SCRATCH.with(|s| match s.try_borrow_mut() {
        Ok(mut s) => f(&mut s),
        // Re-entered (a pass inside a pass cannot happen today): a scratch of its own.
        Err(_) => f(&mut Scratch::default()),
    })
}

impl ShapeNet {
    /// Forward pass of `energy.len()` sets of `n` centres each (world metres), set after set;
    /// writes each set's energy and keeps the intermediates in `s` for `backward_block`.
    fn forward_block(&self, centers: &[[f32; 2]], n: usize, s: &mut Scratch, energy: &mut [f32]) {
        let n_sets = energy.len();
        let rows = n_sets * n;
        let config = self.config();
        let (d, heads, ffn) = (config.width, config.heads, config.ffn);
        let dh = d / heads;
        let n_layers = self.layers.len();
        let inv_sqrt = 1.0 / (dh as f32).sqrt();
        s.u.clear();
        s.c.clear();
        for set in centers[..rows].chunks_exact(n) {
            let mean = set.iter().fold([0.0f32; 2], |m, c| [m[0] + c[0], m[1] + c[1]]);
            let mean = [mean[0] / n as f32, mean[1] / n as f32];
            let start = s.u.len();
            s.u.extend(
                set.iter()
                    .map(|c| [(c[0] - mean[0]) * UNITS_PER_METRE, (c[1] - mean[1]) * UNITS_PER_METRE]),
            );
            config.inputs.push_set(&s.u[start..], &mut s.c);
        }
        let rd = rows * d;
        s.f_pre.resize(rd, 0.0);
        self.f.forward(&s.c, &mut s.f_pre, rows);
        s.h.resize((n_layers + 1) * rd, 0.0);
        s.h[..rd].copy_from_slice(&s.f_pre);
        leaky_relu(&mut s.h[..rd]);
        s.h_mid.resize(n_layers * rd, 0.0);
        s.q.resize(n_layers * rd, 0.0);
        s.k.resize(n_layers * rd, 0.0);
        s.v.resize(n_layers * rd, 0.0);
        s.o.resize(n_layers * rd, 0.0);
        let att_len = n_sets * heads * n * n;
        s.att.resize(n_layers * att_len, 0.0);
        s.ff_pre.resize(n_layers * rows * ffn, 0.0);
        s.relu.resize(rows * ffn, 0.0);
        for (l, layer) in self.layers.iter().enumerate() {
            let (h_in, h_rest) = s.h.split_at_mut((l + 1) * rd);
            let h_in = &h_in[l * rd..];
            let h_out = &mut h_rest[..rd];
            let q = &mut s.q[l * rd..(l + 1) * rd];
            let k = &mut s.k[l * rd..(l + 1) * rd];
            let v = &mut s.v[l * rd..(l + 1) * rd];
            layer.q.forward(h_in, q, rows);
            layer.k.forward(h_in, k, rows);
            layer.v.forward(h_in, v, rows);
            let att = &mut s.att[l * att_len..(l + 1) * att_len];
            let o = &mut s.o[l * rd..(l + 1) * rd];
            o.fill(0.0);
            for b in 0..n_sets {
                let nd = n * d;
                let (q, k, v) = (
                    &q[b * nd..(b + 1) * nd],
                    &k[b * nd..(b + 1) * nd],
                    &v[b * nd..(b + 1) * nd],
                );
                let o = &mut o[b * nd..(b + 1) * nd];
                let att = &mut att[b * heads * n * n..(b + 1) * heads * n * n];
                for hd in 0..heads {
                    let cols = hd * dh..(hd + 1) * dh;
                    for i in 0..n {
                        let a = &mut att[(hd * n + i) * n..(hd * n + i + 1) * n];
                        let qi = &q[i * d + cols.start..i * d + cols.end];
                        let mut max = f32::NEG_INFINITY;
                        for (j, aj) in a.iter_mut().enumerate() {
                            let kj = &k[j * d + cols.start..j * d + cols.end];
                            let dot: f32 = qi.iter().zip(kj).map(|(x, y)| x * y).sum();
                            *aj = dot * inv_sqrt;
                            max = max.max(*aj);
                        }
                        let mut sum = 0.0;
                        for aj in a.iter_mut() {
                            *aj = (*aj - max).exp();
                            sum += *aj;
                        }
                        for aj in a.iter_mut() {
                            *aj /= sum;
                        }
                        let oi = &mut o[i * d + cols.start..i * d + cols.end];
                        for (j, &aj) in a.iter().enumerate() {
                            let vj = &v[j * d + cols.start..j * d + cols.end];
                            for (x, &y) in oi.iter_mut().zip(vj) {
                                *x += aj * y;
                            }
                        }
                    }
                }
            }
            let h_mid = &mut s.h_mid[l * rd..(l + 1) * rd];
            layer.o.forward(o, h_mid, rows);
            for (m, &x) in h_mid.iter_mut().zip(h_in) {
                *m += x;
            }
            let ff_pre = &mut s.ff_pre[l * rows * ffn..(l + 1) * rows * ffn];
            layer.ff1.forward(h_mid, ff_pre, rows);
            for (r, &p) in s.relu.iter_mut().zip(ff_pre.iter()) {
                *r = p.max(0.0);
            }
            layer.ff2.forward(&s.relu, h_out, rows);
            for (y, &x) in h_out.iter_mut().zip(h_mid.iter()) {
                *y += x;
            }
        }
        let last = &s.h[n_layers * rd..(n_layers + 1) * rd];
        s.pooled.clear();
        s.pooled.resize(n_sets * d, 0.0);
        for (pooled, set) in s.pooled.chunks_exact_mut(d).zip(last.chunks_exact(n * d)) {
            for row in set.chunks_exact(d) {
                for (p, &x) in pooled.iter_mut().zip(row) {
                    *p += x;
                }
            }
            for p in pooled.iter_mut() {
                *p /= n as f32;
            }
        }
        self.g.forward(&s.pooled, n_sets, &mut s.mlp, energy);
    }

    /// After `forward_block` of `n_sets` sets of `n`, the gradient of each set's energy with
    /// respect to each of its centres (world metres), set after set.
    fn backward_block(&self, n_sets: usize, n: usize, s: &mut Scratch, grad: &mut [[f32; 2]]) {
        let config = self.config();
        let (d, heads, ffn) = (config.width, config.heads, config.ffn);
        let dhw = d / heads;
        let rows = n_sets * n;
        let rd = rows * d;
        let nd = n * d;
        let inv_sqrt = 1.0 / (dhw as f32).sqrt();
        let ones = vec![1.0f32; n_sets];
        s.dpool.clear();
        s.dpool.resize(n_sets * d, 0.0);
        self.g.backward_input(&ones, n_sets, &mut s.mlp, &mut s.dpool);
        s.dh.clear();
        s.dh.resize(rd, 0.0);
        for (set, dpool) in s.dh.chunks_exact_mut(nd).zip(s.dpool.chunks_exact(d)) {
            for row in set.chunks_exact_mut(d) {
                for (x, &g) in row.iter_mut().zip(dpool) {
                    *x = g / n as f32;
                }
            }
        }
        s.dh1.resize(rd, 0.0);
        s.dff.resize(rows * ffn, 0.0);
        s.dq.resize(rd, 0.0);
        s.dk.resize(rd, 0.0);
        s.dv.resize(rd, 0.0);
        s.d_o.resize(rd, 0.0);
        s.da.resize(n, 0.0);
        let att_len = n_sets * heads * n * n;
        for (l, layer) in self.layers.iter().enumerate().rev() {
            let ff_pre = &s.ff_pre[l * rows * ffn..(l + 1) * rows * ffn];
            s.dff.fill(0.0);
            layer.ff2.backward_input(&s.dh, &mut s.dff, rows);
            for (g, &p) in s.dff.iter_mut().zip(ff_pre) {
                if p <= 0.0 {
                    *g = 0.0;
                }
            }
            s.dh1.copy_from_slice(&s.dh);
            layer.ff1.backward_input(&s.dff, &mut s.dh1, rows);
            s.d_o.fill(0.0);
            layer.o.backward_input(&s.dh1, &mut s.d_o, rows);
            s.dq.fill(0.0);
            s.dk.fill(0.0);
            s.dv.fill(0.0);
            for b in 0..n_sets {
                let set = b * nd..(b + 1) * nd;
                let q = &s.q[l * rd..(l + 1) * rd][set.clone()];
                let k = &s.k[l * rd..(l + 1) * rd][set.clone()];
                let v = &s.v[l * rd..(l + 1) * rd][set.clone()];
                let att = &s.att[l * att_len..(l + 1) * att_len][b * heads * n * n..(b + 1) * heads * n * n];
                let d_o = &s.d_o[set.clone()];
                let dq = &mut s.dq[set.clone()];
                let dk = &mut s.dk[set.clone()];
                let dv = &mut s.dv[set];
                for hd in 0..heads {
                    let c0 = hd * dhw;
                    for i in 0..n {
                        let a = &att[(hd * n + i) * n..(hd * n + i + 1) * n];
                        let doi = &d_o[i * d + c0..i * d + c0 + dhw];
                        let mut weighted = 0.0;
                        for j in 0..n {
                            let vj = &v[j * d + c0..j * d + c0 + dhw];
                            let da: f32 = doi.iter().zip(vj).map(|(x, y)| x * y).sum();
                            s.da[j] = da;
                            weighted += a[j] * da;
                            let dvj = &mut dv[j * d + c0..j * d + c0 + dhw];
                            for (x, &g) in dvj.iter_mut().zip(doi) {
                                *x += a[j] * g;
                            }
                        }
                        let qi = &q[i * d + c0..i * d + c0 + dhw];
                        for j in 0..n {
                            let ds = a[j] * (s.da[j] - weighted) * inv_sqrt;
                            if ds == 0.0 {
                                continue;
                            }
                            let kj = &k[j * d + c0..j * d + c0 + dhw];
                            let dqi = &mut dq[i * d + c0..i * d + c0 + dhw];
                            for (x, &y) in dqi.iter_mut().zip(kj) {
                                *x += ds * y;
                            }
                            let dkj = &mut dk[j * d + c0..j * d + c0 + dhw];
                            for (x, &y) in dkj.iter_mut().zip(qi) {
                                *x += ds * y;
                            }
                        }
                    }
                }
            }
            s.dh.copy_from_slice(&s.dh1);
            layer.q.backward_input(&s.dq, &mut s.dh, rows);
            layer.k.backward_input(&s.dk, &mut s.dh, rows);
            layer.v.backward_input(&s.dv, &mut s.dh, rows);
        }
        leaky_relu_backward(&s.f_pre, &mut s.dh);
        let width = config.inputs.width();
        s.dc.clear();
        s.dc.resize(rows * width, 0.0);
        self.f.backward_input(&s.dh, &mut s.dc, rows);
        for ((grad, u), dc) in grad[..rows]
            .chunks_exact_mut(n)
            .zip(s.u.chunks_exact(n))
            .zip(s.dc.chunks_exact(n * width))
        {
            config.inputs.backward_set(u, dc, grad);
            let mut mean = [0.0f32; 2];
            for g in grad.iter() {
                mean[0] += g[0] / n as f32;
                mean[1] += g[1] / n as f32;
            }
            for g in grad.iter_mut() {
                *g = [(g[0] - mean[0]) * UNITS_PER_METRE, (g[1] - mean[1]) * UNITS_PER_METRE];
            }
        }
    }
}

impl ShapeEnergy for ShapeNet {
    fn energy(&self, centers: &[[f32; 2]], n_members: usize, energy: &mut [f32]) {
        if n_members == 0 {
            energy.fill(0.0);
            return;
        }
        with_scratch(|s| {
            for (sets, e) in centers
                .chunks(n_members * SETS_PER_BLOCK)
                .zip(energy.chunks_mut(SETS_PER_BLOCK))
            {
                self.forward_block(sets, n_members, s, e);
            }
        });
    }

    fn energy_and_grad(&self, centers: &[[f32; 2]], n_members: usize, energy: &mut [f32], grad: &mut [[f32; 2]]) {
        if n_members == 0 {
            energy.fill(0.0);
            return;
        }
        with_scratch(|s| {
            for ((sets, e), g) in centers
                .chunks(n_members * SETS_PER_BLOCK)
                .zip(energy.chunks_mut(SETS_PER_BLOCK))
                .zip(grad.chunks_mut(n_members * SETS_PER_BLOCK))
            {
                self.forward_block(sets, n_members, s, e);
                self.backward_block(e.len(), n_members, s, g);
            }
        });
    }
}
