//! The concept networks in burn (flex backend), for training: the same architectures as the
//! hand-written inference passes in `energy/`, initialised from a seeded RNG and exported to the
//! weights file those passes load.

use burn::module::Param;
use burn::nn::Linear;
use burn::prelude::*;
use burn::tensor::activation::{leaky_relu, relu, softmax};
use rand::Rng as _;
use rand_chacha::ChaCha8Rng;

use srem_plan::energy::dense::LEAKY_SLOPE;
use srem_plan::energy::relation_net::{RelationConfig, RelationNet};
use srem_plan::energy::shape_net::{ShapeConfig, ShapeNet};
use srem_plan::energy::weights::NetFile;

/// A linear layer with PyTorch's default initialisation, `U(−1/√n_in, 1/√n_in)`, drawn from `rng`.
fn linear(n_in: usize, n_out: usize, rng: &mut ChaCha8Rng, device: &Device) -> Linear {
    let bound = 1.0 / (n_in as f32).sqrt();
    let w: Vec<f32> = (0..n_in * n_out).map(|_| rng.random_range(-bound..bound)).collect();
    let b: Vec<f32> = (0..n_out).map(|_| rng.random_range(-bound..bound)).collect();
    Linear {
        weight: Param::from_data(TensorData::new(w, [n_in, n_out]), device),
        bias: Some(Param::from_data(TensorData::new(b, [n_out]), device)),
    }
}

fn export_linear(layer: &Linear) -> (Vec<f32>, Vec<f32>) {
    let w = layer.weight.val().into_data().try_to_vec::<f32>().unwrap_or_default();
    let b = match &layer.bias {
        Some(b) => b.val().into_data().try_to_vec::<f32>().unwrap_or_default(),
        None => Vec::new(),
    };
    (w, b)
}

/// Relation network: `[B, 8]` corner differences → `[B, 1]` energies.
#[derive(Module, Debug)]
pub(crate) struct RelationModel {
    layers: Vec<Linear>,
}

impl RelationModel {
    pub(crate) fn new(config: &RelationConfig, rng: &mut ChaCha8Rng, device: &Device) -> RelationModel {
        let layers = config
            .layer_dims()
            .into_iter()
            .map(|(i, o)| linear(i, o, rng, device))
            .collect();
        RelationModel { layers }
    }

    pub(crate) fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let n = self.layers.len();
        let mut h = x;
        for (k, layer) in self.layers.iter().enumerate() {
            h = layer.forward(h);
            if k + 1 < n {
                h = leaky_relu(h, f64::from(LEAKY_SLOPE));
            }
        }
        h
    }

    pub(crate) fn export(&self, config: &RelationConfig) -> NetFile {
        let layers: Vec<_> = self.layers.iter().map(export_linear).collect();
        RelationNet::file(config, &layers)
    }

    pub(crate) fn to_inference(&self) -> RelationNet {
        let layers = self
            .layers
            .iter()
            .map(|l| {
                let [n_in, n_out] = l.weight.val().dims();
                let (w, b) = export_linear(l);
                (n_in, n_out, w, b)
            })
            .collect();
        RelationNet::from_layers(layers)
    }
}

#[derive(Module, Debug)]
struct AttentionBlock {
    q: Linear,
    k: Linear,
    v: Linear,
    o: Linear,
    ff1: Linear,
    ff2: Linear,
}

/// Shape network: `[B, N, F]` member features (`ShapeInputs`: the set's form and size, or plain
/// centred positions) → `[B, 1]` energies.
#[derive(Module, Debug)]
pub(crate) struct ShapeModel {
    f: Linear,
    blocks: Vec<AttentionBlock>,
    g: Vec<Linear>,
    heads: usize,
}

impl ShapeModel {
    pub(crate) fn new(config: &ShapeConfig, rng: &mut ChaCha8Rng, device: &Device) -> ShapeModel {
        let (d, f) = (config.width, config.ffn);
        let f_layer = linear(config.inputs.width(), d, rng, device);
        let blocks = (0..config.layers)
            .map(|_| AttentionBlock {
                q: linear(d, d, rng, device),
                k: linear(d, d, rng, device),
                v: linear(d, d, rng, device),
                o: linear(d, d, rng, device),
                ff1: linear(d, f, rng, device),
                ff2: linear(f, d, rng, device),
            })
            .collect();
        let mut g = Vec::new();
        let mut n_in = d;
        for &h in config.g_hidden.iter().chain(std::iter::once(&1)) {
            g.push(linear(n_in, h, rng, device));
            n_in = h;
        }
        ShapeModel {
            f: f_layer,
            blocks,
            g,
            heads: config.heads,
        }
    }

    pub(crate) fn forward(&self, x: Tensor<3>) -> Tensor<2> {
        let [b, n, _] = x.dims();
        let mut h = leaky_relu(self.f.forward(x), f64::from(LEAKY_SLOPE));
        let d = h.dims()[2];
        let heads = self.heads;
        let dh = d / heads;
        let scale = 1.0 / (dh as f64).sqrt();
        for block in &self.blocks {
            let split = |t: Tensor<3>| t.reshape([b, n, heads, dh]).swap_dims(1, 2);
            let q = split(block.q.forward(h.clone()));
            let k = split(block.k.forward(h.clone()));
            let v = split(block.v.forward(h.clone()));
            let att = softmax(q.matmul(k.swap_dims(2, 3)).mul_scalar(scale), 3);
            let o = att.matmul(v).swap_dims(1, 2).reshape([b, n, d]);
            let h_mid = h + block.o.forward(o);
            h = h_mid.clone() + block.ff2.forward(relu(block.ff1.forward(h_mid)));
        }
        let mut p: Tensor<2> = h.mean_dim(1).reshape([b, d]);
        let n_g = self.g.len();
        for (k, layer) in self.g.iter().enumerate() {
            p = layer.forward(p);
            if k + 1 < n_g {
                p = leaky_relu(p, f64::from(LEAKY_SLOPE));
            }
        }
        p
    }

    fn tensors(&self) -> Vec<Vec<f32>> {
        let mut out = Vec::new();
        let mut push = |l: &Linear| {
            let (w, b) = export_linear(l);
            out.push(w);
            out.push(b);
        };
        push(&self.f);
        for block in &self.blocks {
            for l in [&block.q, &block.k, &block.v, &block.o, &block.ff1, &block.ff2] {
                push(l);
            }
        }
        for l in &self.g {
            push(l);
        }
        out
    }

    pub(crate) fn export(&self, config: &ShapeConfig) -> NetFile {
        ShapeNet::file(config, &self.tensors())
    }

    pub(crate) fn to_inference(&self, config: &ShapeConfig) -> srem_plan::Result<ShapeNet> {
        ShapeNet::from_tensors(config.clone(), self.tensors())
    }
}
