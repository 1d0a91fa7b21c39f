//! `srem arm check | run | fake-ur | fake-ros`: the arm from the terminal, under the same rules as
//! the page.

use std::future::Future;
use std::io::BufRead as _;
use std::net::IpAddr;
use std::path::PathBuf;
use std::pin::Pin;
use std::sync::Arc;
use std::time::Duration;

use anyhow::bail;
use srem_plan::Scene;
use srem_robot::{HOME_JOINTS, ValidatedPlan, motion_for};

use srem_arm::AnyConfig;
use srem_arm::driver::{Backend, Driver, RunReport, RunScope, SystemClock};
use srem_arm::fake::ros::{FakeRos, FakeRosConfig};
use srem_arm::fake::{FakeUr, FakeUrConfig};
use srem_arm::ros::adapter::AdapterKind;
use srem_arm::ros::backend::RosDriver;
use srem_arm::ur::UrDriver;

/// `srem arm …`.
#[derive(Debug, clap::Subcommand)]
pub enum ArmCommand {
    /// Print the arm's state and every arming check, then a verdict; exits non-zero when any check
    /// fails. Waits up to 2 s for fresh telemetry first. UR: telemetry fresh, robot mode RUNNING and
    /// safety mode NORMAL or REDUCED (Dashboard and RTDE agree), Remote Control, no program playing,
    /// a valid calibration, the arm at its recorded home, no fault. ROS 2: the backend's own checks
    /// (rosbridge, joint states, the adapter's status). The preview's digest is checked when
    /// `srem arm run` arms.
    Check {
        /// The arm config (`arm.toml`: `[robot]` for UR, `[ros]` for ROS 2).
        #[arg(long)]
        config: PathBuf,
    },
    /// Plan an instruction and preview it; with --step N or --all, run it after confirmation.
    /// Ctrl-C or SIGTERM while a step runs stops the arm (Dashboard `stop` / goal cancel), waits for
    /// the stop to be confirmed, says whether it was, and exits non-zero.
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

/// How long `srem arm check` waits for fresh telemetry before it reads the checks.
pub const CHECK_TELEMETRY_WAIT: Duration = Duration::from_secs(2);
/// Telemetry at most this old counts as fresh for `srem arm check`'s wait, ms.
const CHECK_FRESH_MS: f64 = 100.0;
/// After a stop, the step is given this long to end (and the driver to halt) before exiting.
pub const RUN_END_AFTER_STOP: Duration = Duration::from_secs(10);
/// Checks of a preview, which `srem arm check` does not make (arming checks them).
const PREVIEW_CHECKS: [&str; 2] = ["preview digest matches", "steps left"];

/// Runs `srem arm …`.
pub fn run(cmd: ArmCommand) -> anyhow::Result<()> {
    let rt = tokio::runtime::Runtime::new()?;
    let result = rt.block_on(run_async(cmd));
    // A prompt's reading thread may still wait on the terminal: do not wait for it.
    rt.shutdown_background();
    result
}

/// A question for the person, answered yes or no (the terminal's, or a test's answers).
pub(super) type Ask = Box<dyn FnMut(String) -> Pin<Box<dyn Future<Output = anyhow::Result<bool>> + Send>> + Send>;

/// Asks on the terminal: only `yes` is yes.
fn terminal_ask() -> Ask {
    Box::new(|question| {
        Box::pin(async move {
            tokio::task::spawn_blocking(move || -> anyhow::Result<bool> {
                eprint!("{question} [type yes] ");
                let mut line = String::new();
                std::io::stdin().lock().read_line(&mut line)?;
                Ok(line.trim() == "yes")
            })
            .await?
        })
    })
}

/// Ctrl-C or SIGTERM, named. Signals are caught from the first poll on (a prompt races them too).
pub async fn shutdown_signal() -> &'static str {
    let ctrl_c = async {
        if tokio::signal::ctrl_c().await.is_err() {
            std::future::pending::<()>().await;
        }
    };
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    tokio::select! {
        () = ctrl_c => "Ctrl-C",
        () = term => "SIGTERM",
    }
}

/// Asks, unless the shutdown comes first (then nothing more is sent).
async fn ask_or_shutdown(
    ask: &mut Ask,
    question: &str,
    shutdown: &mut Pin<&mut impl Future<Output = &'static str>>,
) -> anyhow::Result<bool> {
    tokio::select! {
        answer = ask(question.to_string()) => answer,
        why = shutdown.as_mut() => bail!("{why} at a prompt: nothing more was sent"),
    }
}

async fn run_async(cmd: ArmCommand) -> anyhow::Result<()> {
    let gap = srem_robot::MotionSettings::default().approach_gap_m;
    match cmd {
        ArmCommand::Check { config } => match srem_arm::load_config(&config)? {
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
            let config = srem_arm::load_config(&config)?;
            let scene = crate::files::read_scene(&scene)?;
            let library = crate::library_files::load_library(None)?;
            let plan = crate::plan(&scene, &instruction, library, srem_plan::SamplerSettings::default())?;
            let actions = plan.plan.actions;
            let validated = motion_for(&scene, &actions, &HOME_JOINTS)?;
            let run = RunAsked { step, all };
            let mut ask = terminal_ask();
            match config {
                AnyConfig::Ur(c) => {
                    let mut d = UrDriver::connect(c, Arc::new(SystemClock), gap).await?;
                    preview_and_run(&mut d, &validated, &scene, run, shutdown_signal(), &mut ask).await
                }
                AnyConfig::Ros(c) => {
                    let mut d = RosDriver::connect_ros(c, Arc::new(SystemClock), gap).await?;
                    preview_and_run(&mut d, &validated, &scene, run, shutdown_signal(), &mut ask).await
                }
            }
        }
        ArmCommand::FakeUr { host, ports, scene } => {
            let scene = match scene {
                Some(p) => crate::files::read_scene(&p)?,
                None => srem_plan::Scene::empty(),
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
                None => srem_plan::Scene::empty(),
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
    let (lines, failed) = check_report(driver).await?;
    for l in &lines {
        crate::outln!("{l}");
    }
    if failed > 0 {
        bail!("not ready: {failed} checks failed");
    }
    Ok(())
}

/// `srem arm check`'s lines (the status, each check, the verdict) and how many checks failed: the
/// checks are read once telemetry is fresh, or after [`CHECK_TELEMETRY_WAIT`] (they then say why).
pub(super) async fn check_report<B: Backend>(driver: &mut Driver<B>) -> anyhow::Result<(Vec<String>, usize)> {
    let deadline = tokio::time::Instant::now() + CHECK_TELEMETRY_WAIT;
    loop {
        driver.poll().await;
        let fresh = {
            let s = driver.status();
            let s = s.borrow();
            s.reading.connected && s.reading.age_ms.is_some_and(|a| a <= CHECK_FRESH_MS)
        };
        if fresh || tokio::time::Instant::now() >= deadline {
            break;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let status = driver.status().borrow().clone();
    let mut lines = vec![serde_json::to_string_pretty(&status)?];
    let checks: Vec<_> = driver
        .checks(None)
        .await
        .into_iter()
        .filter(|c| !PREVIEW_CHECKS.contains(&c.name))
        .collect();
    for c in &checks {
        lines.push(format!(
            "{} {:<32} {}",
            if c.ok { "ok  " } else { "FAIL" },
            c.name,
            c.detail
        ));
    }
    let failed = checks.iter().filter(|c| !c.ok).count();
    lines.push(if failed == 0 {
        "ready to arm (the preview's digest is checked when `srem arm run` arms)".to_string()
    } else {
        format!("not ready: {failed} checks failed")
    });
    Ok((lines, failed))
}

/// What `srem arm run` was asked to run after the preview.
pub(super) struct RunAsked {
    /// Run this many steps, one per confirmation.
    pub(super) step: Option<usize>,
    /// Run every step.
    pub(super) all: bool,
}

/// Previews, asks, arms and runs; `shutdown` (Ctrl-C, SIGTERM) during a prompt ends the command,
/// during a step stops the arm ([`run_or_stop`]).
pub(super) async fn preview_and_run<B: Backend>(
    driver: &mut Driver<B>,
    validated: &ValidatedPlan,
    scene: &Scene,
    asked: RunAsked,
    shutdown: impl Future<Output = &'static str>,
    ask: &mut Ask,
) -> anyhow::Result<()> {
    let shutdown = std::pin::pin!(shutdown);
    let mut shutdown = shutdown;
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
    let question = "Is the cell clear, the speed slider low, and a hand on the e-stop?";
    if !ask_or_shutdown(ask, question, &mut shutdown).await? {
        bail!("not confirmed; nothing was sent");
    }
    if all && !ask_or_shutdown(ask, "Run ALL steps without stopping between them?", &mut shutdown).await? {
        bail!("run all not confirmed; nothing was sent");
    }
    let mut token = driver.arm("terminal", &preview.digest, true, all).await?;
    let scope = if all { RunScope::All } else { RunScope::Step };
    for k in 0..steps {
        if k > 0 && !all {
            if !ask_or_shutdown(ask, &format!("Run step {k}?"), &mut shutdown).await? {
                break;
            }
            driver.poll().await;
            if driver.status().borrow().armed_by.is_none() {
                token = driver.arm("terminal", &preview.digest, true, false).await?;
            }
        }
        let report = run_or_stop(driver, &token.token, scope, shutdown.as_mut()).await?;
        crate::outln!("ran {:?}, {} left", report.completed, report.remaining);
        if report.remaining == 0 || all {
            break;
        }
    }
    Ok(())
}

/// Runs the armed preview, unless `shutdown` comes first: then the arm is stopped through the
/// driver's [`StopHandle`](srem_arm::driver::StopHandle) (no driver lock needed), the stop's
/// confirmation awaited and printed, the step let end (bounded by [`RUN_END_AFTER_STOP`]), and an
/// error returned either way (the command exits non-zero).
pub(super) async fn run_or_stop<B: Backend>(
    driver: &mut Driver<B>,
    token: &str,
    scope: RunScope,
    shutdown: Pin<&mut impl Future<Output = &'static str>>,
) -> anyhow::Result<RunReport> {
    let stop = driver.stop_handle();
    let run = std::pin::pin!(driver.run("terminal", token, scope));
    let mut run = run;
    let why = tokio::select! {
        report = run.as_mut() => return Ok(report?),
        why = shutdown => why,
    };
    eprintln!("{why}: stopping the arm…");
    let stopped = stop.stop().await;
    // The step sees the stop at its next check and ends (the driver halts and records a fault).
    let ended = tokio::time::timeout(RUN_END_AFTER_STOP, run).await;
    if let Ok(Err(e)) = &ended {
        eprintln!("the step ended: {e:#}");
    }
    match stopped {
        Ok(()) => {
            crate::outln!("{why}: stop confirmed — the program stopped; nothing more is sent");
            bail!("{why}: the run was stopped (stop confirmed)")
        }
        Err(e) => {
            crate::outln!("{why}: STOP NOT CONFIRMED — {e:#}");
            bail!("{why}: {e:#}")
        }
    }
}

#[cfg(test)]
mod tests;
