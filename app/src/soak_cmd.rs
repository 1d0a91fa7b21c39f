//! `srem bench soak --minutes M --clients N`: starts `srem serve` as a child process on loopback
//! (or drives one already running, `--addr` and `--pid`), times plans on the idle server, then
//! lets N simulated tabs use it for M minutes (edit, plan, cancel, landscape, execute, teach,
//! record, close and reconnect, malformed messages), and reports requests and refusals per kind,
//! p50/p99 latency, and the server's resident memory, open descriptors and threads over time,
//! with a verdict per bound: RSS and descriptors flat after the warm-up (least-squares slope under
//! `--max-rss-mib-per-hour` / `--max-fds-per-hour`, judged once `JUDGED_MIN_MINUTES` follow the
//! warm-up), descriptors back where they started once the tabs left, and (when asked) the plan p99
//! within `--max-plan-p99-ratio` of the idle server's. Exits with status 1 when any request got an
//! answer it should not have, or a bound was broken.

use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use serde_json::{Value, json};

use crate::soak_tab::{self, Kind, Outcome};

/// Arguments of `srem bench soak`.
#[derive(Debug, Clone, clap::Args)]
pub(crate) struct SoakArgs {
    /// How long the tabs run, minutes.
    #[arg(long, default_value_t = 10.0)]
    minutes: f64,
    /// Simulated tabs at once.
    #[arg(long, default_value_t = 20)]
    clients: usize,
    /// A person's pause between two actions, seconds: drawn uniformly from MIN,MAX.
    #[arg(long, value_delimiter = ',', default_values_t = [0.5, 6.0])]
    think_s: Vec<f64>,
    /// Seconds between two samples of the server's memory, descriptors and threads.
    #[arg(long, default_value_t = 30.0)]
    sample_s: f64,
    /// Minutes at the start not judged for growth (caches and allocators filling).
    #[arg(long)]
    warm_up_minutes: Option<f64>,
    /// Plans timed on the idle server, before and after the soak.
    #[arg(long, default_value_t = 20)]
    idle_plans: usize,
    /// The seed of every tab's choices.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Drive the server already running here (loopback) instead of starting one.
    #[arg(long, requires = "pid")]
    addr: Option<SocketAddr>,
    /// The process id of the server at `--addr`, whose resources are sampled.
    #[arg(long)]
    pid: Option<u32>,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
    /// RSS growth after the warm-up, MiB per hour (least squares), above which the soak fails: a
    /// workbench left open for ten hours would grow by less than ten times this.
    #[arg(long, default_value_t = 10.0)]
    max_rss_mib_per_hour: f64,
    /// Growth of open descriptors after the warm-up, per hour, above which the soak fails.
    #[arg(long, default_value_t = 6.0)]
    max_fds_per_hour: f64,
    /// Fail when the soak's plan p99 is over this many times the idle server's; not judged unless
    /// given, as it depends on the machine's cores and on what else it runs.
    #[arg(long)]
    max_plan_p99_ratio: Option<f64>,
}

/// Minutes of samples after the warm-up below which growth is not judged (a slope over a few
/// minutes says little about an hour).
const JUDGED_MIN_MINUTES: f64 = 10.0;
/// Descriptors the server may hold, once the tabs left, beyond those it held before them.
const FDS_LEFT_OVER: usize = 2;

/// One sample of the server process.
#[derive(Debug, Clone, Copy)]
struct Sample {
    at_s: f64,
    rss_mib: f64,
    fds: usize,
    threads: usize,
}

impl Sample {
    /// Reads `/proc/PID` (Linux).
    fn of(pid: u32, at_s: f64) -> anyhow::Result<Sample> {
        let status = std::fs::read_to_string(format!("/proc/{pid}/status"))
            .with_context(|| format!("cannot read /proc/{pid}/status (is the server running, on Linux?)"))?;
        let field = |name: &str| -> anyhow::Result<f64> {
            status
                .lines()
                .find_map(|l| l.strip_prefix(name))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
                .with_context(|| format!("/proc/{pid}/status has no {name}"))
        };
        let fds = std::fs::read_dir(format!("/proc/{pid}/fd"))
            .with_context(|| format!("cannot list /proc/{pid}/fd"))?
            .count();
        Ok(Sample {
            at_s,
            rss_mib: field("VmRSS:")? / 1024.0,
            fds,
            threads: field("Threads:")? as usize,
        })
    }
}

/// The server the soak drives: a child it started, or one already running.
struct Server {
    addr: SocketAddr,
    pid: u32,
    child: Option<std::process::Child>,
    folder: Option<PathBuf>,
}

impl Server {
    /// `srem serve` (this binary) on a free loopback port, over a scenes folder and a copy of the
    /// shipped library in a temporary folder.
    async fn start() -> anyhow::Result<Server> {
        let folder = std::env::temp_dir().join(format!("srem-soak-{}", std::process::id()));
        std::fs::remove_dir_all(&folder).ok();
        let library = folder.join("concepts");
        std::fs::create_dir_all(&folder).with_context(|| format!("cannot create {}", folder.display()))?;
        crate::library_files::ensure_library_dir(&library)?;
        let port = std::net::TcpListener::bind("127.0.0.1:0")?.local_addr()?.port();
        let log = std::fs::File::create(folder.join("serve.log"))?;
        let child = std::process::Command::new(std::env::current_exe()?)
            .args(["serve", "--bind", "127.0.0.1", "--port", &port.to_string()])
            .arg("--scenes")
            .arg(&folder)
            .arg("--library")
            .arg(&library)
            .stdout(log.try_clone()?)
            .stderr(log)
            .spawn()
            .context("cannot start srem serve")?;
        let addr = SocketAddr::from(([127, 0, 0, 1], port));
        let server = Server {
            addr,
            pid: child.id(),
            child: Some(child),
            folder: Some(folder),
        };
        let started = Instant::now();
        while tokio::net::TcpStream::connect(addr).await.is_err() {
            anyhow::ensure!(
                started.elapsed() < Duration::from_secs(60),
                "srem serve did not answer within 60 s"
            );
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        Ok(server)
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        if let Some(child) = &mut self.child {
            child.kill().ok();
            child.wait().ok();
        }
        if let Some(folder) = &self.folder {
            std::fs::remove_dir_all(folder).ok();
        }
    }
}

/// Runs the soak and prints its report; an error when any request got an answer it should not
/// have, or a tab was lost.
pub(crate) fn run(args: &SoakArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.minutes > 0.0 && args.minutes.is_finite(),
        "--minutes must be positive"
    );
    anyhow::ensure!(args.clients > 0, "--clients must be at least 1");
    let &[think_min, think_max] = args.think_s.as_slice() else {
        anyhow::bail!("--think-s must be two numbers, MIN,MAX");
    };
    anyhow::ensure!(
        think_min >= 0.0 && think_max >= think_min && think_max.is_finite(),
        "--think-s must be MIN,MAX with 0 ≤ MIN ≤ MAX"
    );
    anyhow::ensure!(
        args.sample_s > 0.0 && args.sample_s.is_finite(),
        "--sample-s must be positive"
    );
    anyhow::ensure!(
        args.max_rss_mib_per_hour >= 0.0 && args.max_fds_per_hour >= 0.0,
        "--max-rss-mib-per-hour and --max-fds-per-hour must not be negative"
    );
    let runtime = tokio::runtime::Runtime::new().context("cannot start the async runtime")?;
    let (failures, broken) = runtime.block_on(soak(args))?;
    anyhow::ensure!(
        failures == 0,
        "{failures} unexpected answer(s) or lost tab(s) in the soak"
    );
    anyhow::ensure!(broken.is_empty(), "the soak broke its bounds: {}", broken.join("; "));
    Ok(())
}

/// The soak; how many requests got an unexpected answer, plus the tabs lost, and the bounds broken.
async fn soak(args: &SoakArgs) -> anyhow::Result<(usize, Vec<String>)> {
    let server = match (args.addr, args.pid) {
        (Some(addr), Some(pid)) => {
            anyhow::ensure!(addr.ip().is_loopback(), "--addr must be a loopback address");
            Server {
                addr,
                pid,
                child: None,
                folder: None,
            }
        }
        _ => Server::start().await?,
    };
    let started = Instant::now();
    let at_s = || started.elapsed().as_secs_f64();
    let before = Sample::of(server.pid, at_s())?;
    let idle_before = idle_plan_ms(server.addr, args.idle_plans, args.seed).await?;

    let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel::<Outcome>();
    let until = Instant::now() + Duration::from_secs_f64(args.minutes * 60.0);
    let think_s = (args.think_s[0], args.think_s[1]);
    let mut tabs = Vec::new();
    for index in 0..args.clients {
        let tx = tx.clone();
        let (addr, seed) = (server.addr, args.seed);
        tabs.push(tokio::spawn(async move {
            soak_tab::run(addr, index, seed, think_s, until, tx).await
        }));
    }
    drop(tx);

    let soak_started = at_s();
    let mut samples = vec![Sample::of(server.pid, soak_started)?];
    let mut outcomes: Vec<Outcome> = Vec::new();
    let mut tick = tokio::time::interval(Duration::from_secs_f64(args.sample_s));
    tick.tick().await;
    loop {
        tokio::select! {
            got = rx.recv() => match got {
                Some(outcome) => {
                    if let Err(message) = &outcome.result {
                        eprintln!("soak: {:>6.1} min: unexpected ({}): {message}", (at_s() - soak_started) / 60.0, outcome.kind.name());
                    }
                    outcomes.push(outcome);
                }
                None => break,
            },
            _ = tick.tick() => {
                let sample = Sample::of(server.pid, at_s())?;
                let unexpected = outcomes.iter().filter(|o| o.result.is_err()).count();
                eprintln!(
                    "soak: {:>6.1} min, {} requests, {unexpected} unexpected, RSS {:.1} MiB, {} fds, {} threads",
                    (sample.at_s - soak_started) / 60.0, outcomes.len(), sample.rss_mib, sample.fds, sample.threads
                );
                samples.push(sample);
            }
        }
    }
    let mut tab_failures = Vec::new();
    for (index, tab) in tabs.into_iter().enumerate() {
        match tab.await {
            Ok(Ok(())) => {}
            Ok(Err(err)) => tab_failures.push(format!("tab {index}: {err:#}")),
            Err(err) => tab_failures.push(format!("tab {index} panicked: {err}")),
        }
    }
    // The tabs are gone: this last sample is shown in the curve but not judged for growth.
    let tabs_left_s = at_s();
    samples.push(Sample::of(server.pid, tabs_left_s)?);
    let idle_after = idle_plan_ms(server.addr, args.idle_plans, args.seed).await?;
    // The tabs are gone: what the server holds for them should be too, once the runtime's idle
    // blocking threads have timed out (tokio keeps them 10 s).
    tokio::time::sleep(Duration::from_secs(12)).await;
    let after = Sample::of(server.pid, at_s())?;

    let warm_up_s = 60.0 * args.warm_up_minutes.unwrap_or((args.minutes / 6.0).min(5.0));
    let report = Report {
        args,
        before,
        after,
        idle_before,
        idle_after,
        samples: &samples,
        soak_started,
        tabs_left_s,
        warm_up_s,
        outcomes: &outcomes,
        tab_failures: &tab_failures,
    };
    let failures = report.print()?;
    drop(server);
    Ok(failures)
}

/// Plans on the idle server, one at a time, over a fixed set of generated scenes: their wall
/// times, ms.
async fn idle_plan_ms(addr: SocketAddr, n: usize, seed: u64) -> anyhow::Result<Vec<f64>> {
    let wait = Duration::from_secs(120);
    let (mut socket, welcome) = crate::ws_client::connect(addr, wait).await?;
    let suites: Vec<String> = welcome["suites"]
        .as_array()
        .map(|s| s.iter().filter_map(|s| s.as_str().map(str::to_string)).collect())
        .unwrap_or_default();
    let mut times = Vec::new();
    for k in 0..n as u64 {
        let Some(suite) = suites.get(k as usize % suites.len().max(1)) else {
            break;
        };
        let scene = crate::ws_client::ask(
            &mut socket,
            &json!({ "type": "random_scene", "id": 2 * k + 1, "suite": suite, "seed": seed + k }),
            &["scene"],
            wait,
        )
        .await?;
        let text = scene["instruction"].as_str().unwrap_or_default();
        let t0 = Instant::now();
        let done = crate::ws_client::ask(
            &mut socket,
            &json!({ "type": "plan", "id": 2 * k + 2, "text": text }),
            &["plan_done", "error", "cancelled"],
            wait,
        )
        .await?;
        anyhow::ensure!(done["type"] == "plan_done", "an idle plan of {text:?} got {}", done);
        times.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    Ok(times)
}

/// The `q`-quantile of `values` (nearest rank), NaN when empty.
fn quantile(values: &[f64], q: f64) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    match sorted.len() {
        0 => f64::NAN,
        n => sorted[((q * n as f64).ceil() as usize).clamp(1, n) - 1],
    }
}

/// Least-squares slope of `y` over `x`, per hour of `x` seconds.
fn slope_per_hour(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    if points.len() < 2 {
        return 0.0;
    }
    let (mx, my) = (
        points.iter().map(|p| p.0).sum::<f64>() / n,
        points.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if sxx == 0.0 { 0.0 } else { 3600.0 * sxy / sxx }
}

/// One bound of the verdict: what it says, and whether it held (`None`: not judged).
struct Check {
    what: String,
    held: Option<bool>,
}

impl Check {
    fn judged(held: bool, what: String) -> Check {
        Check { what, held: Some(held) }
    }

    fn line(&self) -> String {
        let verdict = match self.held {
            Some(true) => "holds",
            Some(false) => "BROKEN",
            None => "not judged",
        };
        format!("{verdict}: {}", self.what)
    }
}

/// Everything the soak measured.
struct Report<'a> {
    args: &'a SoakArgs,
    before: Sample,
    after: Sample,
    idle_before: Vec<f64>,
    idle_after: Vec<f64>,
    samples: &'a [Sample],
    soak_started: f64,
    /// When the last tab left; samples from then on are not judged.
    tabs_left_s: f64,
    warm_up_s: f64,
    outcomes: &'a [Outcome],
    tab_failures: &'a [String],
}

impl Report<'_> {
    /// The verdict on the soak's bounds, given its figures.
    fn checks(&self, rss_slope: f64, fds_slope: f64, judged_min: f64, ratio: f64) -> Vec<Check> {
        let args = self.args;
        let growth = |name: &str, slope: f64, bound: f64, unit: &str| {
            let what = format!(
                "{name} flat after the warm-up: {slope:+.2} {unit}/h over {judged_min:.1} min, bound {bound} {unit}/h"
            );
            if judged_min < JUDGED_MIN_MINUTES {
                Check {
                    what: format!("{what} (fewer than {JUDGED_MIN_MINUTES} min after the warm-up)"),
                    held: None,
                }
            } else {
                Check::judged(slope <= bound, what)
            }
        };
        let mut checks = vec![
            growth("RSS", rss_slope, args.max_rss_mib_per_hour, "MiB"),
            growth("descriptors", fds_slope, args.max_fds_per_hour, "fds"),
            Check::judged(
                self.after.fds <= self.before.fds + FDS_LEFT_OVER,
                format!(
                    "descriptors back once the tabs left: {} → {} (at most {FDS_LEFT_OVER} more)",
                    self.before.fds, self.after.fds
                ),
            ),
        ];
        let ratio_what = format!("plan p99 over the idle server's: {ratio:.2}×");
        checks.push(match args.max_plan_p99_ratio {
            Some(bound) => Check::judged(ratio <= bound, format!("{ratio_what}, bound {bound}×")),
            None => Check {
                what: format!("{ratio_what} (no --max-plan-p99-ratio given)"),
                held: None,
            },
        });
        checks
    }

    /// Prints the report; the unexpected answers plus the tabs lost, and the bounds broken.
    fn print(&self) -> anyhow::Result<(usize, Vec<String>)> {
        let mut per_kind: BTreeMap<Kind, Vec<&Outcome>> = BTreeMap::new();
        for outcome in self.outcomes {
            per_kind.entry(outcome.kind).or_default().push(outcome);
        }
        let kinds: Vec<Value> = per_kind
            .iter()
            .map(|(kind, outcomes)| {
                let ms: Vec<f64> = outcomes.iter().map(|o| o.latency.as_secs_f64() * 1e3).collect();
                let unexpected: Vec<&String> = outcomes.iter().filter_map(|o| o.result.as_ref().err()).collect();
                let mut first: Vec<&String> = unexpected.clone();
                first.dedup();
                first.truncate(5);
                json!({
                    "kind": kind.name(),
                    "requests": outcomes.len(),
                    "refused_as_expected": outcomes.iter().filter(|o| matches!(o.result, Ok(true))).count(),
                    "unexpected": unexpected.len(),
                    "unexpected_first": first,
                    "p50_ms": quantile(&ms, 0.5),
                    "p99_ms": quantile(&ms, 0.99),
                })
            })
            .collect();
        let plan_ms: Vec<f64> = per_kind
            .get(&Kind::Plan)
            .map(|o| o.iter().map(|o| o.latency.as_secs_f64() * 1e3).collect())
            .unwrap_or_default();
        let judged: Vec<&Sample> = self
            .samples
            .iter()
            .filter(|s| s.at_s - self.soak_started >= self.warm_up_s && s.at_s < self.tabs_left_s)
            .collect();
        let rss_slope = slope_per_hour(&judged.iter().map(|s| (s.at_s, s.rss_mib)).collect::<Vec<_>>());
        let fds_slope = slope_per_hour(&judged.iter().map(|s| (s.at_s, s.fds as f64)).collect::<Vec<_>>());
        let peak_rss = self
            .samples
            .iter()
            .map(|s| s.rss_mib)
            .fold(self.before.rss_mib, f64::max);
        let unexpected: usize = self.outcomes.iter().filter(|o| o.result.is_err()).count();
        let idle_p99 = quantile(&self.idle_before, 0.99);
        let judged_min = match (judged.first(), judged.last()) {
            (Some(first), Some(last)) => (last.at_s - first.at_s) / 60.0,
            _ => 0.0,
        };
        let checks = self.checks(rss_slope, fds_slope, judged_min, quantile(&plan_ms, 0.99) / idle_p99);
        let report = json!({
            "minutes": self.args.minutes,
            "clients": self.args.clients,
            "think_s": self.args.think_s,
            "requests": self.outcomes.len(),
            "unexpected": unexpected,
            "tabs_lost": self.tab_failures,
            "kinds": kinds,
            "idle_plan_ms": { "before": { "p50": quantile(&self.idle_before, 0.5), "p99": idle_p99 },
                              "after": { "p50": quantile(&self.idle_after, 0.5), "p99": quantile(&self.idle_after, 0.99) } },
            "soak_plan_p99_over_idle_p99": quantile(&plan_ms, 0.99) / idle_p99,
            "server": {
                "before": { "rss_mib": self.before.rss_mib, "fds": self.before.fds, "threads": self.before.threads },
                "after": { "rss_mib": self.after.rss_mib, "fds": self.after.fds, "threads": self.after.threads },
                "peak_rss_mib": peak_rss,
                "after_warm_up": { "rss_mib_per_hour": rss_slope, "fds_per_hour": fds_slope, "samples": judged.len() },
                "judged_minutes": judged_min,
                "curve": self.samples.iter().map(|s| json!([((s.at_s - self.soak_started) / 60.0 * 10.0).round() / 10.0, (s.rss_mib * 10.0).round() / 10.0, s.fds, s.threads])).collect::<Vec<_>>(),
            },
            "verdict": checks.iter().map(|c| json!({ "check": c.what, "held": c.held })).collect::<Vec<_>>(),
        });
        if self.args.json {
            crate::outln!("{report}");
        } else {
            self.print_text(&report, &kinds)?;
            for check in &checks {
                crate::outln!("verdict: {}", check.line());
            }
        }
        let broken = checks
            .iter()
            .filter(|c| c.held == Some(false))
            .map(|c| c.what.clone())
            .collect();
        Ok((unexpected + self.tab_failures.len(), broken))
    }

    fn print_text(&self, report: &Value, kinds: &[Value]) -> anyhow::Result<()> {
        let f = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
        crate::outln!(
            "soak: {} tabs for {} min (a pause of {}–{} s between actions), {} requests, {} unexpected answers",
            self.args.clients,
            self.args.minutes,
            self.args.think_s[0],
            self.args.think_s[1],
            report["requests"],
            report["unexpected"]
        );
        crate::outln!(
            "{:<13} {:>8} {:>9} {:>10} {:>9} {:>9}",
            "kind",
            "requests",
            "refused*",
            "unexpected",
            "p50 ms",
            "p99 ms"
        );
        for k in kinds {
            crate::outln!(
                "{:<13} {:>8} {:>9} {:>10} {:>9.1} {:>9.1}",
                k["kind"].as_str().unwrap_or_default(),
                k["requests"].as_u64().unwrap_or(0),
                k["refused_as_expected"].as_u64().unwrap_or(0),
                k["unexpected"].as_u64().unwrap_or(0),
                f(&k["p50_ms"]),
                f(&k["p99_ms"])
            );
            for message in k["unexpected_first"].as_array().into_iter().flatten() {
                crate::outln!("    unexpected: {}", message.as_str().unwrap_or_default());
            }
        }
        crate::outln!("* refused as they should be: malformed messages; `cancel` times the cancel itself");
        for failure in self.tab_failures {
            crate::outln!("lost: {failure}");
        }
        let idle = &report["idle_plan_ms"];
        crate::outln!(
            "plan on the idle server: p50 {:.1} ms, p99 {:.1} ms (after the soak: p50 {:.1}, p99 {:.1}); soak p99 / idle p99 = {:.2}",
            f(&idle["before"]["p50"]),
            f(&idle["before"]["p99"]),
            f(&idle["after"]["p50"]),
            f(&idle["after"]["p99"]),
            f(&report["soak_plan_p99_over_idle_p99"])
        );
        let server = &report["server"];
        crate::outln!(
            "server: RSS {:.1} → {:.1} MiB (peak {:.1}), fds {} → {}, threads {} → {} (before the tabs, and 12 s after they left)",
            self.before.rss_mib,
            self.after.rss_mib,
            f(&server["peak_rss_mib"]),
            self.before.fds,
            self.after.fds,
            self.before.threads,
            self.after.threads
        );
        crate::outln!(
            "after {:.1} min of warm-up: RSS {:+.2} MiB/h, fds {:+.2}/h (least squares over {} samples)",
            self.warm_up_s / 60.0,
            f(&server["after_warm_up"]["rss_mib_per_hour"]),
            f(&server["after_warm_up"]["fds_per_hour"]),
            server["after_warm_up"]["samples"]
        );
        crate::outln!("curve (min, RSS MiB, fds, threads):");
        for point in self.samples {
            crate::outln!(
                "  {:>6.1} {:>8.1} {:>5} {:>4}",
                (point.at_s - self.soak_started) / 60.0,
                point.rss_mib,
                point.fds,
                point.threads
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_are_nearest_rank() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(quantile(&v, 0.5), 50.0);
        assert_eq!(quantile(&v, 0.99), 99.0);
        assert_eq!(quantile(&[3.0], 0.99), 3.0);
        assert!(quantile(&[], 0.5).is_nan());
    }

    #[test]
    fn a_line_rising_one_a_minute_has_a_slope_of_sixty_an_hour() {
        let points: Vec<(f64, f64)> = (0..10).map(|k| (60.0 * f64::from(k), 5.0 + f64::from(k))).collect();
        assert!((slope_per_hour(&points) - 60.0).abs() < 1e-9);
        assert_eq!(slope_per_hour(&[(0.0, 1.0)]), 0.0);
    }
}
