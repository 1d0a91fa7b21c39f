//! The shape network for inference: member centres minus their mean → per-member layer →
//! self-attention layers → mean pool → MLP → energy, with a hand-written forward and
//! input-gradient pass. Sets are evaluated at their actual size: no padding, no mask.
//!
//! A member's token (`ShapeInputs::FormScale`) is computed from its centred position divided by
//! the set's RMS distance to its mean, the second moments of that, and the log of that distance:
//! the form of the set and its size as separate inputs, so a line longer than every example is
//! still the examples' form, and the mean pool reads the form's covariance (which a line's and a
//! circle's spread are functions of) directly. Files from before keep plain positions (`Position`).
//!
//! Each attention layer is `h ← h + Wo·MHA(h)`, then `h ← h + W2·ReLU(W1·h)` (residuals, no
//! LayerNorm: with two small layers it trains as well and keeps the hand-written pass short).

use serde::{Deserialize, Serialize};

use super::dense::{Dense, Mlp, MlpScratch, leaky_relu, leaky_relu_backward};
use super::frame::UNITS_PER_METRE;
use super::interface::ShapeEnergy;
use super::weights::{NamedTensor, NetFile};
use crate::error::{Error, Result};

/// Architecture name in the weights file.
pub const SHAPE_ARCH: &str = "shape-attention";

/// What a member's token is computed from, in normalised units about the set's mean.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeInputs {
    /// `(x, y)`: the networks trained before the form inputs (their files have no field).
    #[default]
    Position,
    /// `(x, y, x², xy, y²)` of the positions divided by their RMS distance `s` to the mean, and
    /// `ln s`: the set's form and its size apart.
    FormScale,
}

/// Added to the mean square distance (normalised units²) before the root, so a set whose members
/// coincide has a finite form.
const FORM_EPS: f32 = 1e-6;

impl ShapeInputs {
    /// Features per member.
    pub fn width(self) -> usize {
        match self {
            ShapeInputs::Position => 2,
            ShapeInputs::FormScale => 6,
        }
    }

    /// The set's RMS distance to its mean (normalised units), plus a little.
    fn scale(u: &[[f32; 2]]) -> f32 {
        let n = u.len().max(1) as f32;
        (u.iter().map(|p| p[0] * p[0] + p[1] * p[1]).sum::<f32>() / n + FORM_EPS).sqrt()
    }

    /// Appends the features of a set whose members sit at centred positions `u` (normalised units).
    pub fn push_set(self, u: &[[f32; 2]], out: &mut Vec<f32>) {
        match self {
            ShapeInputs::Position => out.extend(u.iter().flatten()),
            ShapeInputs::FormScale => {
                let scale = Self::scale(u);
                let log_scale = scale.ln();
                for p in u {
                    let w = [p[0] / scale, p[1] / scale];
                    out.extend_from_slice(&[w[0], w[1], w[0] * w[0], w[0] * w[1], w[1] * w[1], log_scale]);
                }
            }
        }
    }

    /// The gradient with respect to each centred position `u`, given the gradient `d` with respect
    /// to the set's features (`u.len() × width`).
    fn backward_set(self, u: &[[f32; 2]], d: &[f32], grad_u: &mut [[f32; 2]]) {
        let width = self.width();
        if self == ShapeInputs::Position {
            for (g, d) in grad_u.iter_mut().zip(d.chunks_exact(width)) {
                *g = [d[0], d[1]];
            }
            return;
        }
        let scale = Self::scale(u);
        let n = u.len() as f32;
        // With respect to the scaled positions w = u / s first; then through w_i = u_i / s, whose
        // derivative is I/s for the member itself and −w_i·w_jᵀ/(n·s) through s, and ln s, whose
        // derivative is w_j/(n·s).
        let (mut dot, mut d_log_scale) = (0.0, 0.0);
        for ((g, p), d) in grad_u.iter_mut().zip(u).zip(d.chunks_exact(width)) {
            let w = [p[0] / scale, p[1] / scale];
            *g = [
                d[0] + 2.0 * w[0] * d[2] + w[1] * d[3],
                d[1] + w[0] * d[3] + 2.0 * w[1] * d[4],
            ];
            dot += g[0] * w[0] + g[1] * w[1];
            d_log_scale += d[5];
        }
        let through_scale = d_log_scale - dot;
        for (g, p) in grad_u.iter_mut().zip(u) {
            let w = [p[0] / scale, p[1] / scale];
            *g = [
                (g[0] + through_scale * w[0] / n) / scale,
                (g[1] + through_scale * w[1] / n) / scale,
            ];
        }
    }
}

/// Sizes of a shape network.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShapeConfig {
    /// Per-member input features.
    #[serde(default)]
    pub inputs: ShapeInputs,
    /// Token width.
    pub width: usize,
    /// Attention heads (divides `width`).
    pub heads: usize,
    /// Attention layers.
    pub layers: usize,
    /// Hidden width of each layer's feed-forward part.
    pub ffn: usize,
    /// Hidden widths of the MLP after pooling.
    pub g_hidden: Vec<usize>,
}

impl ShapeConfig {
    /// Every tensor's name and shape, in file order.
    pub fn tensor_shapes(&self) -> Vec<(String, Vec<usize>)> {
        let (d, f) = (self.width, self.ffn);
        let mut out = vec![
            ("f.weight".to_string(), vec![self.inputs.width(), d]),
            ("f.bias".to_string(), vec![d]),
        ];
        for l in 0..self.layers {
            for p in ["q", "k", "v", "o"] {
                out.push((format!("a{l}.{p}.weight"), vec![d, d]));
                out.push((format!("a{l}.{p}.bias"), vec![d]));
            }
            out.push((format!("a{l}.ff1.weight"), vec![d, f]));
            out.push((format!("a{l}.ff1.bias"), vec![f]));
            out.push((format!("a{l}.ff2.weight"), vec![f, d]));
            out.push((format!("a{l}.ff2.bias"), vec![d]));
        }
        let mut n_in = d;
        for (k, &h) in self.g_hidden.iter().chain(std::iter::once(&1)).enumerate() {
            out.push((format!("g{k}.weight"), vec![n_in, h]));
            out.push((format!("g{k}.bias"), vec![h]));
            n_in = h;
        }
        out
    }
}

#[derive(Debug, Clone)]
struct AttentionLayer {
    q: Dense,
    k: Dense,
    v: Dense,
    o: Dense,
    ff1: Dense,
    ff2: Dense,
}

/// A trained shape energy.
#[derive(Debug, Clone)]
pub struct ShapeNet {
    config: ShapeConfig,
    f: Dense,
    layers: Vec<AttentionLayer>,
    g: Mlp,
}

/// Buffers of one set's pass.
#[derive(Debug, Default)]
struct Scratch {
    /// Centred member positions, normalised units.
    u: Vec<[f32; 2]>,
    /// Member features: `n × inputs.width()`.
    c: Vec<f32>,
    f_pre: Vec<f32>,
    /// Token states: `layers + 1` blocks of `n × width`.
    h: Vec<f32>,
    /// After attention, before the feed-forward part, per layer.
    h_mid: Vec<f32>,
    q: Vec<f32>,
    k: Vec<f32>,
    v: Vec<f32>,
    /// Attention weights per layer: `heads × n × n`.
    att: Vec<f32>,
    o: Vec<f32>,
    ff_pre: Vec<f32>,
    tmp: Vec<f32>,
    pooled: Vec<f32>,
    mlp: MlpScratch,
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

impl ShapeNet {
    /// The network from its tensors in `ShapeConfig::tensor_shapes` order.
    pub fn from_tensors(config: ShapeConfig, mut values: Vec<Vec<f32>>) -> Result<ShapeNet> {
        let shapes = config.tensor_shapes();
        if values.len() != shapes.len() || config.heads == 0 || !config.width.is_multiple_of(config.heads) {
            return Err(Error::invalid(
                "network weights: shape network tensors do not match its config",
            ));
        }
        values.reverse();
        let mut next = |n_in: usize, n_out: usize| -> Dense {
            let w = values.pop().unwrap_or_default();
            let b = values.pop().unwrap_or_default();
            Dense::new(n_in, n_out, w, b)
        };
        let (d, f) = (config.width, config.ffn);
        let f_layer = next(config.inputs.width(), d);
        let mut layers = Vec::new();
        for _ in 0..config.layers {
            layers.push(AttentionLayer {
                q: next(d, d),
                k: next(d, d),
                v: next(d, d),
                o: next(d, d),
                ff1: next(d, f),
                ff2: next(f, d),
            });
        }
        let mut g = Vec::new();
        let mut n_in = d;
        for &h in config.g_hidden.iter().chain(std::iter::once(&1)) {
            g.push(next(n_in, h));
            n_in = h;
        }
        Ok(ShapeNet {
            config,
            f: f_layer,
            layers,
            g: Mlp { layers: g },
        })
    }

    /// The network a weights file holds, checked against its architecture.
    pub fn from_file(file: &NetFile) -> Result<ShapeNet> {
        let config: ShapeConfig = serde_json::from_value(file.config.clone())
            .map_err(|e| Error::invalid(format!("network weights: bad shape config: {e}")))?;
        let mut index = 0;
        let mut values = Vec::new();
        for (name, shape) in config.tensor_shapes() {
            values.push(file.take(&mut index, &name, &shape)?);
        }
        ShapeNet::from_tensors(config, values)
    }

    /// The weights file of a shape network given its tensors in `tensor_shapes` order.
    pub fn file(config: &ShapeConfig, values: &[Vec<f32>]) -> NetFile {
        let tensors = config
            .tensor_shapes()
            .into_iter()
            .zip(values)
            .map(|((name, shape), v)| NamedTensor {
                name,
                shape,
                values: v.clone(),
            })
            .collect();
        NetFile {
            arch: SHAPE_ARCH.into(),
            config: serde_json::to_value(config).unwrap_or_default(),
            tensors,
        }
    }

    /// Forward pass of one set of `n` centres (world metres); returns the energy and keeps
    /// intermediates in `s`.
    fn forward_set(&self, centers: &[[f32; 2]], s: &mut Scratch) -> f32 {
        let n = centers.len();
        let (d, heads, ffn) = (self.config.width, self.config.heads, self.config.ffn);
        let dh = d / heads;
        let n_layers = self.layers.len();
        let inv_sqrt = 1.0 / (dh as f32).sqrt();
        let mean = centers.iter().fold([0.0f32; 2], |m, c| [m[0] + c[0], m[1] + c[1]]);
        let mean = [mean[0] / n as f32, mean[1] / n as f32];
        s.u.clear();
        s.u.extend(
            centers
                .iter()
                .map(|c| [(c[0] - mean[0]) * UNITS_PER_METRE, (c[1] - mean[1]) * UNITS_PER_METRE]),
        );
        s.c.clear();
        self.config.inputs.push_set(&s.u, &mut s.c);
        s.f_pre.resize(n * d, 0.0);
        self.f.forward(&s.c, &mut s.f_pre, n);
        s.h.resize((n_layers + 1) * n * d, 0.0);
        s.h[..n * d].copy_from_slice(&s.f_pre);
        leaky_relu(&mut s.h[..n * d]);
        s.h_mid.resize(n_layers * n * d, 0.0);
        s.q.resize(n_layers * n * d, 0.0);
        s.k.resize(n_layers * n * d, 0.0);
        s.v.resize(n_layers * n * d, 0.0);
        s.o.resize(n_layers * n * d, 0.0);
        s.att.resize(n_layers * heads * n * n, 0.0);
        s.ff_pre.resize(n_layers * n * ffn, 0.0);
        s.tmp.resize(n * d.max(ffn), 0.0);
        for (l, layer) in self.layers.iter().enumerate() {
            let nd = n * d;
            let (h_in, h_rest) = s.h.split_at_mut((l + 1) * nd);
            let h_in = &h_in[l * nd..];
            let h_out = &mut h_rest[..nd];
            let q = &mut s.q[l * nd..(l + 1) * nd];
            let k = &mut s.k[l * nd..(l + 1) * nd];
            let v = &mut s.v[l * nd..(l + 1) * nd];
            layer.q.forward(h_in, q, n);
            layer.k.forward(h_in, k, n);
            layer.v.forward(h_in, v, n);
            let att = &mut s.att[l * heads * n * n..(l + 1) * heads * n * n];
            let o = &mut s.o[l * nd..(l + 1) * nd];
            o.fill(0.0);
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
            let h_mid = &mut s.h_mid[l * nd..(l + 1) * nd];
            layer.o.forward(o, h_mid, n);
            for (m, &x) in h_mid.iter_mut().zip(h_in) {
                *m += x;
            }
            let ff_pre = &mut s.ff_pre[l * n * ffn..(l + 1) * n * ffn];
            layer.ff1.forward(h_mid, ff_pre, n);
            let r = &mut s.tmp[..n * ffn];
            r.copy_from_slice(ff_pre);
            for x in r.iter_mut() {
                *x = x.max(0.0);
            }
            layer.ff2.forward(r, h_out, n);
            for (y, &x) in h_out.iter_mut().zip(h_mid.iter()) {
                *y += x;
            }
        }
        let last = &s.h[n_layers * n * d..(n_layers + 1) * n * d];
        s.pooled.clear();
        s.pooled.resize(d, 0.0);
        for row in last.chunks_exact(d) {
            for (p, &x) in s.pooled.iter_mut().zip(row) {
                *p += x;
            }
        }
        for p in &mut s.pooled {
            *p /= n as f32;
        }
        let mut e = [0.0f32];
        self.g.forward(&s.pooled, 1, &mut s.mlp, &mut e);
        e[0]
    }

    /// After `forward_set`, the gradient of the energy with respect to each centre (world metres).
    fn backward_set(&self, n: usize, s: &mut Scratch, grad: &mut [[f32; 2]]) {
        let (d, heads, ffn) = (self.config.width, self.config.heads, self.config.ffn);
        let dhw = d / heads;
        let nd = n * d;
        let inv_sqrt = 1.0 / (dhw as f32).sqrt();
        let mut dpool = std::mem::take(&mut s.tmp);
        dpool.clear();
        dpool.resize(d.max(ffn) * n, 0.0);
        self.g.backward_input(&[1.0], 1, &mut s.mlp, &mut dpool[..d]);
        s.dh.clear();
        s.dh.resize(nd, 0.0);
        for row in s.dh.chunks_exact_mut(d) {
            for (x, &g) in row.iter_mut().zip(&dpool[..d]) {
                *x = g / n as f32;
            }
        }
        s.dh1.resize(nd, 0.0);
        s.dff.resize(n * ffn, 0.0);
        s.dq.resize(nd, 0.0);
        s.dk.resize(nd, 0.0);
        s.dv.resize(nd, 0.0);
        s.d_o.resize(nd, 0.0);
        s.da.resize(n, 0.0);
        for (l, layer) in self.layers.iter().enumerate().rev() {
            let ff_pre = &s.ff_pre[l * n * ffn..(l + 1) * n * ffn];
            s.dff.fill(0.0);
            layer.ff2.backward_input(&s.dh, &mut s.dff, n);
            for (g, &p) in s.dff.iter_mut().zip(ff_pre) {
                if p <= 0.0 {
                    *g = 0.0;
                }
            }
            s.dh1.copy_from_slice(&s.dh);
            layer.ff1.backward_input(&s.dff, &mut s.dh1, n);
            s.d_o.fill(0.0);
            layer.o.backward_input(&s.dh1, &mut s.d_o, n);
            let q = &s.q[l * nd..(l + 1) * nd];
            let k = &s.k[l * nd..(l + 1) * nd];
            let v = &s.v[l * nd..(l + 1) * nd];
            let att = &s.att[l * heads * n * n..(l + 1) * heads * n * n];
            s.dq.fill(0.0);
            s.dk.fill(0.0);
            s.dv.fill(0.0);
            for hd in 0..heads {
                let c0 = hd * dhw;
                for i in 0..n {
                    let a = &att[(hd * n + i) * n..(hd * n + i + 1) * n];
                    let doi = &s.d_o[i * d + c0..i * d + c0 + dhw];
                    let mut weighted = 0.0;
                    for j in 0..n {
                        let vj = &v[j * d + c0..j * d + c0 + dhw];
                        let da: f32 = doi.iter().zip(vj).map(|(x, y)| x * y).sum();
                        s.da[j] = da;
                        weighted += a[j] * da;
                        let dvj = &mut s.dv[j * d + c0..j * d + c0 + dhw];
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
                        let dqi = &mut s.dq[i * d + c0..i * d + c0 + dhw];
                        for (x, &y) in dqi.iter_mut().zip(kj) {
                            *x += ds * y;
                        }
                        let dkj = &mut s.dk[j * d + c0..j * d + c0 + dhw];
                        for (x, &y) in dkj.iter_mut().zip(qi) {
                            *x += ds * y;
                        }
                    }
                }
            }
            s.dh.copy_from_slice(&s.dh1);
            layer.q.backward_input(&s.dq, &mut s.dh, n);
            layer.k.backward_input(&s.dk, &mut s.dh, n);
            layer.v.backward_input(&s.dv, &mut s.dh, n);
        }
        leaky_relu_backward(&s.f_pre, &mut s.dh);
        let width = self.config.inputs.width();
        s.dc.clear();
        s.dc.resize(n * width, 0.0);
        self.f.backward_input(&s.dh, &mut s.dc, n);
        self.config.inputs.backward_set(&s.u, &s.dc, &mut grad[..n]);
        let mut mean = [0.0f32; 2];
        for g in grad.iter().take(n) {
            mean[0] += g[0] / n as f32;
            mean[1] += g[1] / n as f32;
        }
        for g in grad.iter_mut().take(n) {
            *g = [(g[0] - mean[0]) * UNITS_PER_METRE, (g[1] - mean[1]) * UNITS_PER_METRE];
        }
        s.tmp = dpool;
    }
}

impl ShapeEnergy for ShapeNet {
    fn energy(&self, centers: &[[f32; 2]], n_members: usize, energy: &mut [f32]) {
        let mut s = Scratch::default();
        if n_members == 0 {
            energy.fill(0.0);
            return;
        }
        for (set, e) in centers.chunks_exact(n_members).zip(energy.iter_mut()) {
            *e = self.forward_set(set, &mut s);
        }
    }

    fn energy_and_grad(&self, centers: &[[f32; 2]], n_members: usize, energy: &mut [f32], grad: &mut [[f32; 2]]) {
        let mut s = Scratch::default();
        if n_members == 0 {
            energy.fill(0.0);
            return;
        }
        for ((set, e), g) in centers
            .chunks_exact(n_members)
            .zip(energy.iter_mut())
            .zip(grad.chunks_exact_mut(n_members))
        {
            *e = self.forward_set(set, &mut s);
            self.backward_set(n_members, &mut s, g);
        }
    }
}
