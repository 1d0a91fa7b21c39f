//! `srem`: the command line, the web server and the file handling of SREM Workbench.
//!
//! Everything that touches files, sockets, threads or the terminal lives here; the planning itself
//! is `srem-core`.

pub mod arm;
pub mod cli;
#[cfg(feature = "rerun")]
mod colors;
pub mod errors;
pub mod files;
pub mod images;
pub mod library_files;
#[cfg(feature = "rerun")]
pub mod record;
#[cfg(feature = "rerun")]
pub mod record_execution;
pub mod serve;
pub mod teach_bench;

mod bench_cmd;
mod concepts_cmd;
pub mod execute;
mod latency_cmd;
mod parse_cmd;
mod perceive_cmd;
mod plan_cmd;
mod sampler_args;
mod suite_args;
mod train_cmd;

pub use plan_cmd::{PlanOutput, plan};
