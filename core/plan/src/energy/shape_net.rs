//! The shape network for inference: member centres minus their mean → per-member layer →
//! self-attention layers → mean pool → MLP → energy, with a hand-written forward and
//! input-gradient pass (`shape_pass.rs`, batched over blocks of sets). Sets are evaluated at
//! their actual size: no padding, no mask.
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

use super::dense::{Dense, Mlp};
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
    pub(super) fn backward_set(self, u: &[[f32; 2]], d: &[f32], grad_u: &mut [[f32; 2]]) {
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
pub(super) struct AttentionLayer {
    pub(super) q: Dense,
    pub(super) k: Dense,
    pub(super) v: Dense,
    pub(super) o: Dense,
    pub(super) ff1: Dense,
    pub(super) ff2: Dense,
}

/// A trained shape energy.
#[derive(Debug, Clone)]
pub struct ShapeNet {
    config: ShapeConfig,
    pub(super) f: Dense,
    pub(super) layers: Vec<AttentionLayer>,
    pub(super) g: Mlp,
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

    /// The network's sizes.
    pub fn config(&self) -> &ShapeConfig {
        &self.config
    }
}
