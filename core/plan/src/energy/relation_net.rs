//! The relation network for inference: corner differences → MLP with LeakyReLU → energy, with a
//! hand-written batched forward and input-gradient pass for the sampler's inner loop.

use serde::{Deserialize, Serialize};

use super::dense::{Dense, Mlp, MlpScratch};
use super::frame::{N_RELATION_FEATURES, UNITS_PER_METRE, relation_features};
use super::interface::{BoxPair, RelationEnergy};
use super::weights::{NamedTensor, NetFile};
use crate::error::{Error, Result};

/// Architecture name in the weights file.
pub const RELATION_ARCH: &str = "relation-mlp";

/// Pairs per block of the batched passes (keeps the activations in cache).
const CHUNK: usize = 64;

/// Widths of a relation network's hidden layers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RelationConfig {
    /// Width of each hidden layer, input side first.
    pub hidden: Vec<usize>,
}

impl RelationConfig {
    /// `(n_in, n_out)` of every layer, input to output.
    pub fn layer_dims(&self) -> Vec<(usize, usize)> {
        let mut dims = Vec::new();
        let mut n_in = N_RELATION_FEATURES;
        for &h in &self.hidden {
            dims.push((n_in, h));
            n_in = h;
        }
        dims.push((n_in, 1));
        dims
    }
}

/// A trained relation energy.
#[derive(Debug, Clone)]
pub struct RelationNet {
    mlp: Mlp,
}

impl RelationNet {
    /// From `(weight [n_in × n_out], bias)` per layer.
    pub fn from_layers(layers: Vec<(usize, usize, Vec<f32>, Vec<f32>)>) -> RelationNet {
        RelationNet {
            mlp: Mlp {
                layers: layers.into_iter().map(|(i, o, w, b)| Dense::new(i, o, w, b)).collect(),
            },
        }
    }

    /// The network a weights file holds, checked against its architecture.
    pub fn from_file(file: &NetFile) -> Result<RelationNet> {
        let config: RelationConfig = serde_json::from_value(file.config.clone())
            .map_err(|e| Error::invalid(format!("network weights: bad relation config: {e}")))?;
        let mut index = 0;
        let mut layers = Vec::new();
        for (k, (n_in, n_out)) in config.layer_dims().into_iter().enumerate() {
            let w = file.take(&mut index, &format!("l{k}.weight"), &[n_in, n_out])?;
            let b = file.take(&mut index, &format!("l{k}.bias"), &[n_out])?;
            layers.push((n_in, n_out, w, b));
        }
        Ok(RelationNet::from_layers(layers))
    }

    /// The weights file of a relation network given per-layer weights and biases.
    pub fn file(config: &RelationConfig, layers: &[(Vec<f32>, Vec<f32>)]) -> NetFile {
        let mut tensors = Vec::new();
        for (k, ((n_in, n_out), (w, b))) in config.layer_dims().into_iter().zip(layers).enumerate() {
            tensors.push(NamedTensor {
                name: format!("l{k}.weight"),
                shape: vec![n_in, n_out],
                values: w.clone(),
            });
            tensors.push(NamedTensor {
                name: format!("l{k}.bias"),
                shape: vec![n_out],
                values: b.clone(),
            });
        }
        NetFile {
            arch: RELATION_ARCH.into(),
            config: serde_json::to_value(config).unwrap_or_default(),
            tensors,
        }
    }

    fn features(pairs: &[BoxPair], x: &mut [f32]) {
        for (p, row) in pairs.iter().zip(x.chunks_exact_mut(N_RELATION_FEATURES)) {
            row.copy_from_slice(&relation_features(
                p.subject_center,
                p.subject_size,
                p.reference_center,
                p.reference_size,
                UNITS_PER_METRE,
            ));
        }
    }
}

impl RelationEnergy for RelationNet {
    fn energy(&self, pairs: &[BoxPair], energy: &mut [f32]) {
        let mut scratch = MlpScratch::default();
        let mut x = vec![0.0; CHUNK * N_RELATION_FEATURES];
        for (block, out) in pairs.chunks(CHUNK).zip(energy.chunks_mut(CHUNK)) {
            let n = block.len();
            Self::features(block, &mut x);
            self.mlp.forward(&x, n, &mut scratch, out);
        }
    }

    fn energy_and_grad(
        &self,
        pairs: &[BoxPair],
        energy: &mut [f32],
        grad_subject: &mut [[f32; 2]],
        grad_reference: &mut [[f32; 2]],
    ) {
        let mut scratch = MlpScratch::default();
        let mut x = vec![0.0; CHUNK * N_RELATION_FEATURES];
        let mut gx = vec![0.0; CHUNK * N_RELATION_FEATURES];
        let ones = [1.0f32; CHUNK];
        for (k, block) in pairs.chunks(CHUNK).enumerate() {
            let n = block.len();
            let range = k * CHUNK..k * CHUNK + n;
            Self::features(block, &mut x);
            self.mlp.forward(&x, n, &mut scratch, &mut energy[range.clone()]);
            gx[..n * N_RELATION_FEATURES].fill(0.0);
            self.mlp.backward_input(&ones, n, &mut scratch, &mut gx);
            for (r, g) in gx[..n * N_RELATION_FEATURES]
                .chunks_exact(N_RELATION_FEATURES)
                .enumerate()
            {
                let gs = [
                    (g[0] + g[2] + g[4] + g[6]) * UNITS_PER_METRE,
                    (g[1] + g[3] + g[5] + g[7]) * UNITS_PER_METRE,
                ];
                grad_subject[range.start + r] = gs;
                grad_reference[range.start + r] = [-gs[0], -gs[1]];
            }
        }
    }
}
