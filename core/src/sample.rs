//! The Langevin sampler: goal layouts by minimising the sum of a goal's energies and the physical priors.
