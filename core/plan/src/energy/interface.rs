//! The interface the sampler minimises: batched energies (and their gradients) of a relation
//! over box pairs and of a shape over sets of member centres, in world metres.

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
    /// Writes the energy of each pair into `energy` (same length as `pairs`). By default through
    /// `energy_and_grad`, the gradients thrown away; a network overrides it with a cheaper pass.
    fn energy(&self, pairs: &[BoxPair], energy: &mut [f32]) {
        let mut grad_subject = vec![[0.0; 2]; pairs.len()];
        let mut grad_reference = vec![[0.0; 2]; pairs.len()];
        self.energy_and_grad(pairs, energy, &mut grad_subject, &mut grad_reference);
    }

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
    /// writes each set's energy. By default through `energy_and_grad`, the gradient thrown away;
    /// a network overrides it with a cheaper pass.
    fn energy(&self, centers: &[[f32; 2]], n_members: usize, energy: &mut [f32]) {
        let mut grad = vec![[0.0; 2]; centers.len()];
        self.energy_and_grad(centers, n_members, energy, &mut grad);
    }

    /// As `energy`, and writes the gradient with respect to every centre into `grad`
    /// (as long as `centers`).
    fn energy_and_grad(&self, centers: &[[f32; 2]], n_members: usize, energy: &mut [f32], grad: &mut [[f32; 2]]);
}
