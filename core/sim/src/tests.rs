//! Physics tests: each outcome comes out of the simulation, not out of a rule. They run at a
//! usable speed in the dev profile (rapier is optimised there); `--release` is faster still.

mod executor;
mod render;
mod world;
