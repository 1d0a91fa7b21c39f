//! Energy functions of concepts: the interface the sampler minimises, and the learned networks
//! behind it. The network modules are public for `srem-train`, which trains the same
//! architectures and writes their weights files.
//!
//! Inputs are in world metres; gradients are with respect to centres in world metres. Low energy
//! means the concept holds.

use std::sync::Arc;

pub mod dense;
pub mod frame;
mod interface;
mod matmul;
pub mod relation_net;
pub mod shape_net;
mod shape_pass;
pub mod weights;

pub use interface::{BoxPair, RelationEnergy, ShapeEnergy};

use crate::error::{Error, Result};
use crate::lexicon::ConceptKind;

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
