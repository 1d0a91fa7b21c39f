//! One optimiser step's loss, shared by both kinds: contrastive divergence with the L2 energy
//! regulariser, plus the first-order KL term as a weighted central difference.

use burn::prelude::*;

/// The loss of one step, from the network's energies of its four blocks of `b` rows.
pub(crate) struct StepLoss {
    /// Contrastive divergence with the L2 regulariser: what the progress report shows.
    pub(crate) contrastive: Tensor<1>,
    /// `contrastive` plus the KL term: what the optimiser minimises.
    pub(crate) total: Tensor<1>,
    /// Energies of the positives.
    pub(crate) energy_positive: Tensor<1>,
    /// Energies of the negatives.
    pub(crate) energy_negative: Tensor<1>,
}

/// `energies` holds `4·b` rows: positives, negatives, then the KL term's points displaced by
/// `+ε·v` and by `−ε·v`; `kl_coef` (one per row of a block) weighs their difference.
pub(crate) fn step_loss(energies: Tensor<1>, kl_coef: Vec<f32>, l2_weight: f32, device: &Device) -> StepLoss {
    let b = kl_coef.len();
    let positive = energies.clone().narrow(0, 0, b);
    let negative = energies.clone().narrow(0, b, b);
    let kl_plus = energies.clone().narrow(0, 2 * b, b);
    let kl_minus = energies.narrow(0, 3 * b, b);
    let coef = Tensor::<1>::from_data(TensorData::new(kl_coef, [b]), device);
    let contrastive = positive.clone().mean() - negative.clone().mean()
        + (positive.clone().square().mean() + negative.clone().square().mean()).mul_scalar(l2_weight);
    let total = contrastive.clone() + ((kl_plus - kl_minus) * coef).sum();
    StepLoss {
        contrastive,
        total,
        energy_positive: positive,
        energy_negative: negative,
    }
}
