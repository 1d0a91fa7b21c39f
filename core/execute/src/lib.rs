//! `srem-execute`: a plan carried out on the simulated UR5e, open or closed loop, with no I/O, so
//! the command line, the server, the benchmark or another front end run it alike.
//!
//! The plan's actions become one validated motion plan, srem-sim runs it ([`execute_sim`]), and the
//! result is docs/formats.md's `execution` object ([`ExecutionOutput`]). A closed loop then looks
//! (the physics' poses, or the rendered top-down heightmap perceived), judges the round by the
//! instruction's terms on what it saw ([`Check`]), and picks and places again what missed, knowing
//! each object by its first look and where the arm put it, never by the truth. [`SimExecutor`] is
//! the benchmark's executor and [`RenderPerceiver`] its camera; only they see srem-eval.
#![warn(missing_docs)]

mod benchmark;
mod check;
mod error;
mod perceived;
mod run;
mod settings;
mod tracker;

pub use benchmark::{RenderPerceiver, SimExecutor};
pub use check::{Check, GoalTerms, LookedTerm};
pub use error::Error;
pub use perceived::{Perceived, perceive_rendered};
pub use run::{ExecuteRequest, ExecutionOutput, RoundSink, Watch, execute_sim, execute_sim_watched};
pub use settings::{ClosedLoop, Loop, Perception};
