//! The command line: argument parsing, dispatch to the commands (`*_cmd.rs`, `teach_bench`,
//! `serve::bench`, `serve::stress`, `arm_cmd`; none imports another), and the error contract
//! (status 2 on bad input, JSON errors with `--json`).

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// `println!` that hands a failed write back as an error instead of panicking, so a closed pipe
/// (`srem plan --json | head`) ends the command quietly; use it in functions returning `Result`.
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*)?
    }};
}

/// SREM Workbench: language instructions to goal layouts by summing learned energies.
#[derive(Debug, Parser)]
#[command(name = "srem", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Parse an instruction into a program, and ground it in a scene.
    Parse(crate::parse_cmd::ParseArgs),
    /// Generate benchmark episodes, or run a planner on them.
    #[command(subcommand)]
    Bench(BenchCommand),
    /// Plan a goal layout for an instruction in a scene.
    Plan(crate::plan_cmd::PlanArgs),
    /// Find the objects on the table in an RGB-D image (or in the simulator's camera view of a scene).
    Perceive(crate::perceive_cmd::PerceiveArgs),
    /// Train a concept from an example set into the library.
    Train(crate::train_cmd::TrainArgs),
    /// List, show, remove or rename the concepts of a library.
    #[command(subcommand)]
    Concepts(crate::concepts_cmd::ConceptsCommand),
    /// Serve the browser workbench.
    Serve(crate::serve::ServeArgs),
    /// Drive a Universal Robots or ROS 2 arm (or a loopback fake), safely.
    #[command(subcommand)]
    Arm(ArmCommand),
}

/// `srem arm …`: the driver's commands, and the fault campaign over the server's hub.
#[derive(Debug, Subcommand)]
enum ArmCommand {
    #[command(flatten)]
    Driver(crate::arm_cmd::ArmCommand),
    /// A seeded fault campaign against a loopback fake: Stops, closed tabs and faults at random
    /// moments; reports the runs, the disturbances per kind and every rule broken (exit status 1
    /// when one was).
    Chaos(crate::serve::arm_chaos::ChaosArgs),
}

/// Subcommands of `srem bench`.
#[derive(Debug, clap::Subcommand)]
enum BenchCommand {
    /// Time the workbench server: frames streamed per second during a plan, landscape latency.
    Serve(crate::serve::bench::BenchServeArgs),
    /// The workbench server under big requests and many tabs: what the caps answer, peak memory,
    /// 50 tabs planning at once, how soon a closed tab's plan frees its core.
    ServeLimits(crate::serve::stress::BenchLimitsArgs),
    /// A running server used by many simulated tabs for minutes or hours: requests and refusals
    /// per kind, latency, and the server's memory, descriptors and threads over time (exit status 1
    /// on any unexpected answer).
    Soak(crate::soak_cmd::SoakArgs),
    /// Time training runs: wall time per concept and optimiser steps per second.
    Train(crate::train_cmd::BenchTrainArgs),
    /// Write benchmark episodes as JSON files, one per episode.
    Generate(crate::bench_cmd::GenerateArgs),
    /// Write the training example sets of the built-in concepts.
    Examples(crate::bench_cmd::ExamplesArgs),
    /// Run a planner on generated episodes and print Task Progress and Task Completion (with
    /// `--execute sim`, also of the executed plans).
    Run(crate::bench_cmd::RunArgs),
    /// Render benchmark scenes with the simulator's cameras and perceive them: objects found,
    /// colours and categories right, render and perception times.
    Perceive(crate::perceive_cmd::BenchPerceiveArgs),
    /// Time the simulator: physics steps per second with the arm moving and without, and the wall
    /// time of one pick-and-place on the default scene.
    Sim(crate::bench_cmd::SimBenchArgs),
    /// Time goal generation of the energy planner per instruction: p50 and p95 per suite.
    Latency(crate::latency_cmd::LatencyArgs),
    /// Teach concepts the library lacks from generated examples and score them composed with
    /// built-in relations.
    Teach(crate::teach_bench::TeachArgs),
}

fn run_bench(cmd: BenchCommand) -> anyhow::Result<()> {
    match cmd {
        BenchCommand::Serve(args) => crate::serve::bench::run(args),
        BenchCommand::ServeLimits(args) => crate::serve::stress::run(args),
        BenchCommand::Soak(args) => crate::soak_cmd::run(&args),
        BenchCommand::Train(args) => crate::train_cmd::bench_train(args),
        BenchCommand::Generate(args) => crate::bench_cmd::generate(&args),
        BenchCommand::Examples(args) => crate::bench_cmd::examples(&args),
        BenchCommand::Run(args) => crate::bench_cmd::run_bench(&args),
        BenchCommand::Sim(args) => crate::bench_cmd::sim_bench(&args),
        BenchCommand::Perceive(args) => crate::perceive_cmd::bench(&args),
        BenchCommand::Latency(args) => crate::latency_cmd::run(&args),
        BenchCommand::Teach(args) => crate::teach_bench::run(&args),
    }
}

/// Runs the command line and returns the process status.
pub fn main() -> ExitCode {
    main_from(std::env::args_os())
}

/// Runs the command line on these arguments (the first is the program name), as `main` does.
pub fn main_from<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(err) => {
            let code = if err.use_stderr() { 2 } else { 0 };
            err.print().ok();
            return ExitCode::from(code);
        }
    };
    let json = cli.wants_json();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // The reader went away (`| head`): what it wanted, it got.
        Err(err) if is_broken_pipe(&err) => ExitCode::SUCCESS,
        Err(err) => report(&err, json),
    }
}

impl Cli {
    fn wants_json(&self) -> bool {
        match &self.command {
            Command::Parse(a) => a.json,
            Command::Plan(a) => a.json,
            Command::Perceive(a) => a.json,
            Command::Bench(_) | Command::Train(_) | Command::Concepts(_) | Command::Serve(_) | Command::Arm(_) => false,
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Parse(args) => crate::parse_cmd::run(args),
        Command::Bench(cmd) => run_bench(cmd),
        Command::Plan(args) => crate::plan_cmd::run(args),
        Command::Perceive(args) => crate::perceive_cmd::run(args),
        Command::Train(args) => crate::train_cmd::run(args),
        Command::Concepts(cmd) => crate::concepts_cmd::run(cmd),
        Command::Serve(args) => crate::serve::run(args),
        Command::Arm(ArmCommand::Driver(cmd)) => crate::arm_cmd::run(cmd),
        Command::Arm(ArmCommand::Chaos(args)) => crate::serve::arm_chaos::run(args),
    }
}

fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain()
        .filter_map(|e| e.downcast_ref::<std::io::Error>())
        .any(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
}

fn report(err: &anyhow::Error, json: bool) -> ExitCode {
    if json {
        use std::io::Write as _;
        // Nothing more can be said if stdout is gone.
        writeln!(std::io::stdout().lock(), "{}", crate::errors::error_json(err)).ok();
    } else {
        eprintln!("error: {err:#}");
    }
    ExitCode::from(2)
}
