//! `srem arm check | run | fake-ur | fake-ros`: the arm from the terminal, under the same rules as
//! the page.

use std::io::BufRead as _;
use std::net::IpAddr;
use std::path::PathBuf;
use std::sync::Arc;

use anyhow::bail;
use srem_core::Scene;
use srem_robot::{HOME_JOINTS, MotionSettings, ValidatedPlan, plan_pick_places, validate};

use super::AnyConfig;
use super::driver::{Backend, Driver, RunScope, SystemClock};
use super::fake::ros::{FakeRos, FakeRosConfig};
use super::fake::{FakeUr, FakeUrConfig};
use super::ros::adapter::AdapterKind;
use super::ros::backend::RosDriver;
use super::ur::UrDriver;

/// `srem arm …`.
#[derive(Debug, clap::Subcommand)]
pub enum ArmCommand {
    /// Print the arm's state and every arming check.
    Check {
        /// The arm config (`arm.toml`: `[robot]` for UR, `[ros]` for ROS 2).
        #[arg(long)]
        config: PathBuf,
    },
    /// Plan an instruction and preview it; with --step N or --all, run it after confirmation.
    Run {
        /// The arm config (`arm.toml`: `[robot]` for UR, `[ros]` for ROS 2).
        #[arg(long)]
        config: PathBuf,
        /// The scene file.
        #[arg(long)]
        scene: PathBuf,
        /// The instruction.
        #[arg(long)]
        instruction: String,
        /// Run this many steps, one per confirmation (the default is a preview only).
        #[arg(long, conflicts_with = "all")]
        step: Option<usize>,
        /// Run every step (asks twice).
        #[arg(long)]
        all: bool,
    },
    /// A fake UR controller on loopback (Dashboard, RTDE, secondary port).
    FakeUr {
        /// Loopback address to bind.
        #[arg(long, default_value = "127.0.0.1")]
        host: IpAddr,
        /// Dashboard, RTDE and secondary ports.
        #[arg(long, num_args = 3, default_values_t = [29999u16, 30004, 30002])]
        ports: Vec<u16>,
        /// The scene on the table.
        #[arg(long)]
        scene: Option<PathBuf>,
    },
    /// A fake rosbridge with a scripted MoveIt on loopback.
    FakeRos {
        /// Loopback address to bind.
        #[arg(long, default_value = "127.0.0.1")]
        host: IpAddr,
        /// The WebSocket port.
        #[arg(long, default_value_t = 9090)]
        port: u16,
        /// The robot: ur, fr3, xarm or generic.
        #[arg(long, default_value = "ur")]
        adapter: AdapterKind,
        /// The scene on the table.
        #[arg(long)]
        scene: Option<PathBuf>,
    },
}

/// Runs `srem arm …`.
pub fn run(cmd: ArmCommand) -> anyhow::Result<()> {
    let rt = tokio::runtime::Runtime::new()?;
    rt.block_on(run_async(cmd))
}

fn confirm(question: &str) -> anyhow::Result<bool> {
    eprint!("{question} [type yes] ");
    let mut line = String::new();
    std::io::stdin().lock().read_line(&mut line)?;
    Ok(line.trim() == "yes")
}

async fn run_async(cmd: ArmCommand) -> anyhow::Result<()> {
    let gap = MotionSettings::default().approach_gap_m;
    match cmd {
        ArmCommand::Check { config } => match super::load_config(&config)? {
            AnyConfig::Ur(c) => check(&mut UrDriver::connect(c, Arc::new(SystemClock), gap).await?).await,
            AnyConfig::Ros(c) => check(&mut RosDriver::connect_ros(c, Arc::new(SystemClock), gap).await?).await,
        },
        ArmCommand::Run {
            config,
            scene,
            instruction,
            step,
            all,
        } => {
            let config = super::load_config(&config)?;
            let scene = crate::files::read_scene(&scene)?;
            let library = crate::library_files::load_library(None)?;
            let plan = crate::plan(&scene, &instruction, library, srem_core::SamplerSettings::default())?;
            let actions = plan.plan.actions;
            let requests = super::pick_place_requests(&scene, &actions)?;
            let motion = plan_pick_places(&HOME_JOINTS, &requests, &MotionSettings::default())?;
            let validated = validate(&motion)?;
            let run = RunAsked { step, all };
            match config {
                AnyConfig::Ur(c) => {
                    let mut d = UrDriver::connect(c, Arc::new(SystemClock), gap).await?;
                    preview_and_run(&mut d, &validated, &scene, run).await
                }
                AnyConfig::Ros(c) => {
                    let mut d = RosDriver::connect_ros(c, Arc::new(SystemClock), gap).await?;
                    preview_and_run(&mut d, &validated, &scene, run).await
                }
            }
        }
        ArmCommand::FakeUr { host, ports, scene } => {
            let scene = match scene {
                Some(p) => crate::files::read_scene(&p)?,
                None => srem_core::Scene::empty(),
            };
            let [d, r, s] = ports[..] else {
                bail!("--ports takes three ports: dashboard, RTDE, secondary");
            };
            let fake = FakeUr::start(FakeUrConfig {
                host,
                ports: [d, r, s],
                ..FakeUrConfig::loopback(scene, nalgebra::Isometry3::identity())
            })
            .await?;
            eprintln!(
                "fake UR on {host}: dashboard {}, RTDE {}, secondary {} (Ctrl-C ends)",
                fake.ports[0], fake.ports[1], fake.ports[2]
            );
            tokio::signal::ctrl_c().await?;
            Ok(())
        }
        ArmCommand::FakeRos {
            host,
            port,
            adapter,
            scene,
        } => {
            let scene = match scene {
                Some(p) => crate::files::read_scene(&p)?,
                None => srem_core::Scene::empty(),
            };
            let fake = FakeRos::start(FakeRosConfig {
                host,
                port,
                verbose: true,
                ..FakeRosConfig::loopback(adapter, scene, nalgebra::Isometry3::identity())
            })
            .await?;
            eprintln!("fake rosbridge ({adapter}) on ws://{host}:{} (Ctrl-C ends)", fake.port);
            tokio::signal::ctrl_c().await?;
            Ok(())
        }
    }
}

async fn check<B: Backend>(driver: &mut Driver<B>) -> anyhow::Result<()> {
    let status = driver.status().borrow().clone();
    crate::outln!("{}", serde_json::to_string_pretty(&status)?);
    for c in driver.checks(None).await {
        crate::outln!("{} {:<32} {}", if c.ok { "ok  " } else { "FAIL" }, c.name, c.detail);
    }
    Ok(())
}

/// What `srem arm run` was asked to run after the preview.
struct RunAsked {
    step: Option<usize>,
    all: bool,
}

async fn preview_and_run<B: Backend>(
    driver: &mut Driver<B>,
    validated: &ValidatedPlan,
    scene: &Scene,
    asked: RunAsked,
) -> anyhow::Result<()> {
    let preview = driver.preview(validated, scene, "terminal").await?.view();
    for p in &preview.programs {
        crate::outln!(
            "# step {} ({}), predicted {:.1} s",
            p.index,
            p.object_id.as_deref().unwrap_or("home"),
            p.predicted_s
        );
        crate::outln!("{}", p.script);
    }
    crate::outln!("digest {}  total {:.1} s", preview.digest, preview.total_s);
    let all = asked.all;
    let steps = match (asked.step, all) {
        (None, false) => return Ok(()),
        (Some(n), _) => n,
        (None, true) => preview.programs.len(),
    };
    if !confirm("Is the cell clear, the speed slider low, and a hand on the e-stop?")? {
        bail!("not confirmed; nothing was sent");
    }
    if all && !confirm("Run ALL steps without stopping between them?")? {
        bail!("run all not confirmed; nothing was sent");
    }
    let mut token = driver.arm("terminal", &preview.digest, true, all).await?;
    let scope = if all { RunScope::All } else { RunScope::Step };
    for k in 0..steps {
        if k > 0 && !all {
            if !confirm(&format!("Run step {k}?"))? {
                break;
            }
            driver.poll().await;
            if driver.status().borrow().armed_by.is_none() {
                token = driver.arm("terminal", &preview.digest, true, false).await?;
            }
        }
        let report = driver.run("terminal", &token.token, scope).await?;
        crate::outln!("ran {:?}, {} left", report.completed, report.remaining);
        if report.remaining == 0 || all {
            break;
        }
    }
    Ok(())
}
