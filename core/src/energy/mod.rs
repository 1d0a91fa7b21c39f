//! Energy functions of concepts: the interface the sampler minimises, and the learned networks
//! behind it.
//!
//! Inputs are in world metres; gradients are with respect to centres in world metres. Low energy
//! means the concept holds.

use std::sync::Arc;

pub(crate) mod dense;
pub(crate) mod frame;
pub(crate) mod relation_net;
pub(crate) mod shape_net;
pub(crate) mod weights;

use crate::error::{Error, Result};
use crate::lexicon::ConceptKind;

/// One (subject, reference) pair of footprints: centres and full sizes in world metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxPair {
    /// Centre of the subject's footprint.
    pub subject_center: [f32; 2],
    /// Full extents of the subject's footprint.
    pub subject_size: [f32; 2],
    /// Centre of the reference's footprint.
    pub reference_center: [f32; 2],
    /// Full extents of the reference's footprint.
    pub reference_size: [f32; 2],
}

/// A binary concept's energy, batched over pairs.
pub trait RelationEnergy: Send + Sync {
    /// Writes the energy of each pair into `energy` (same length as `pairs`).
    fn energy(&self, pairs: &[BoxPair], energy: &mut [f32]);

    /// Writes each pair's energy and its gradient with respect to the subject's and the
    /// reference's centres (all slices as long as `pairs`).
    fn energy_and_grad(
        &self,
        pairs: &[BoxPair],
        energy: &mut [f32],
        grad_subject: &mut [[f32; 2]],
        grad_reference: &mut [[f32; 2]],
    );
}

/// A shape concept's energy, batched over sets of the same size.
pub trait ShapeEnergy: Send + Sync {
    /// `centers` holds `energy.len()` sets of `n_members` member centres each, set after set;
    /// writes each set's energy.
    fn energy(&self, centers: &[[f32; 2]], n_members: usize, energy: &mut [f32]);

    /// As `energy`, and writes the gradient with respect to every centre into `grad`
    /// (as long as `centers`).
    fn energy_and_grad(&self, centers: &[[f32; 2]], n_members: usize, energy: &mut [f32], grad: &mut [[f32; 2]]);
}

/// A concept's energy, of either kind.
#[derive(Clone)]
pub enum ConceptEnergy {
    /// Binary.
    Relation(Arc<dyn RelationEnergy>),
    /// Over a set.
    Shape(Arc<dyn ShapeEnergy>),
}

impl std::fmt::Debug for ConceptEnergy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ConceptEnergy::Relation(_) => f.write_str("ConceptEnergy::Relation"),
            ConceptEnergy::Shape(_) => f.write_str("ConceptEnergy::Shape"),
        }
    }
}

impl ConceptEnergy {
    /// A trained network from the bytes of its weights file (as `srem train` writes it),
    /// checked against the kind its card gives.
    pub fn from_bytes(kind: ConceptKind, bytes: &[u8]) -> Result<ConceptEnergy> {
        let file = weights::NetFile::from_bytes(bytes)?;
        match (kind, file.arch.as_str()) {
            (ConceptKind::Relation, relation_net::RELATION_ARCH) => Ok(ConceptEnergy::Relation(Arc::new(
                relation_net::RelationNet::from_file(&file)?,
            ))),
            (ConceptKind::Shape, shape_net::SHAPE_ARCH) => {
                Ok(ConceptEnergy::Shape(Arc::new(shape_net::ShapeNet::from_file(&file)?)))
            }
            (kind, arch) => Err(Error::invalid(format!(
                "network weights: a {} concept cannot use a network of architecture {arch:?}",
                kind.as_str()
            ))),
        }
    }

    /// The concept's kind.
    pub fn kind(&self) -> ConceptKind {
        match self {
            ConceptEnergy::Relation(_) => ConceptKind::Relation,
            ConceptEnergy::Shape(_) => ConceptKind::Shape,
        }
    }
}
