//! Training a concept's energy network from its example set (contrastive divergence).
