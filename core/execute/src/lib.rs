//! `srem-execute`: a plan carried out on the simulated UR5e, open or closed loop.

mod run;

pub use run::*;
