//! `srem bench serve-limits`: the server under big requests and many tabs, over loopback with the
//! shipped (or a given) library: what a 10,000-object scene, a 5,000-member shape and a
//! `steps: 2000, chains: 64` plan on a 60-object scene get, 50 tabs planning at once, and how long
//! a core stays busy after a tab closes in the middle of the largest plan the caps allow. Prints
//! the peak resident memory of the process (server and clients) after each part.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use futures_util::{SinkExt as _, StreamExt as _};
use serde_json::{Value, json};
use tokio::io::{AsyncReadExt as _, AsyncWriteExt as _};
use tokio_tungstenite::tungstenite::Message;

use super::state::ServeConfig;

/// Arguments of `srem bench serve-limits`.
#[derive(Debug, Clone, clap::Args)]
pub struct BenchLimitsArgs {
    /// The concept library folder (default: the shipped library).
    #[arg(long)]
    pub library: Option<PathBuf>,
    /// Tabs planning at once.
    #[arg(long, default_value_t = 50)]
    pub tabs: usize,
    /// Times a tab is closed mid-plan.
    #[arg(long, default_value_t = 5)]
    pub closes: usize,
}

type Socket = tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// Peak resident memory of this process so far, MiB (Linux `VmHWM`; NaN elsewhere).
fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

async fn connect(addr: SocketAddr) -> anyhow::Result<Socket> {
    let (mut socket, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/ws"))
        .await
        .context("cannot connect")?;
    reply(&mut socket, None, &["welcome"]).await?;
    Ok(socket)
}

/// The next message of one of `kinds` (for request `id`, when given).
async fn reply(socket: &mut Socket, id: Option<u64>, kinds: &[&str]) -> anyhow::Result<Value> {
    loop {
        let msg = tokio::time::timeout(Duration::from_secs(600), socket.next())
            .await
            .context("no reply in 600 s")?
            .context("the server closed the connection")??;
        let Message::Text(text) = msg else { continue };
        let value: Value = serde_json::from_str(text.as_str())?;
        let wanted = id.is_none_or(|id| value["id"].as_u64() == Some(id) || value["id"].is_null());
        if wanted && kinds.iter().any(|k| value["type"] == *k) {
            return Ok(value);
        }
    }
}

/// Sends `message` and waits for its reply of one of `kinds`.
async fn ask(socket: &mut Socket, message: Value, kinds: &[&str]) -> anyhow::Result<Value> {
    let id = message["id"].as_u64();
    send(socket, message).await?;
    reply(socket, id, kinds).await
}

/// Sampler settings of 64 chains of `steps` steps.
fn big_settings(steps: usize) -> Value {
    json!({ "steps": steps, "chains": 64, "noise": 0.01, "step_size": 0.03, "seed": 0 })
}

/// Asks for a circle of the green cubes with `settings` (request `id`): the reply that it
/// started, or its error.
async fn plan_circle(socket: &mut Socket, id: u64, settings: &Value) -> anyhow::Result<Value> {
    let text = "arrange the green cubes in a circle";
    let request = json!({ "type": "plan", "id": id, "text": text, "settings": settings });
    ask(socket, request, &["plan_started", "error"]).await
}

async fn send(socket: &mut Socket, value: Value) -> anyhow::Result<()> {
    socket.send(Message::Text(value.to_string().into())).await?;
    Ok(())
}

/// What a request got: the error message, or the type of its reply.
fn outcome(value: &Value) -> String {
    match value["type"].as_str() {
        Some("error") => format!("error: {}", value["error"]["message"].as_str().unwrap_or("")),
        Some(kind) => kind.to_string(),
        None => value.to_string(),
    }
}

/// Plans running now, from `/api/health`.
async fn plans_running(addr: SocketAddr) -> anyhow::Result<u64> {
    let mut stream = tokio::net::TcpStream::connect(addr).await?;
    stream
        .write_all(format!("GET /api/health HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n").as_bytes())
        .await?;
    let mut text = String::new();
    stream.read_to_string(&mut text).await?;
    let body = text.split_once("\r\n\r\n").map_or("", |(_, b)| b);
    let health: Value = serde_json::from_str(body).context("health is JSON")?;
    health["jobs"]["plans_running"]
        .as_u64()
        .context("health has the job counts")
}

/// A scene of `n` 3 cm cubes on a grid of 16-cube rows: one red (`r`), one blue (`b`), the rest
/// green (`g2`, `g3`, …). The stress bench and the server's limit tests load it.
pub fn grid_of_cubes(n: usize) -> Value {
    let objects: Vec<Value> = (0..n)
        .map(|i| {
            let (id, color) = match i {
                0 => ("r".to_string(), "red"),
                1 => ("b".to_string(), "blue"),
                _ => (format!("g{i}"), "green"),
            };
            let (x, y) = (0.28 + 0.055 * (i / 16) as f64, -0.45 + 0.06 * (i % 16) as f64);
            json!({ "id": id, "category": "cube", "color": color, "size": [0.03, 0.03, 0.03],
                    "position": [x, y, 0.015], "yaw": 0.0 })
        })
        .collect();
    json!({ "version": 1, "workspace": { "x": [0.25, 0.75], "y": [-0.5, 0.5] }, "objects": objects })
}

/// Runs the measurements and prints them.
pub fn run(args: BenchLimitsArgs) -> anyhow::Result<()> {
    let library = crate::library_files::load_library(args.library.as_deref())?;
    let config = ServeConfig::new(library, std::env::temp_dir().join("srem-bench-limits-scenes"))?;
    let runtime = tokio::runtime::Runtime::new().context("cannot start the async runtime")?;
    runtime.block_on(measure(config, &args))
}

async fn measure(config: ServeConfig, args: &BenchLimitsArgs) -> anyhow::Result<()> {
    let cores = config.plan_slots;
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await?;
    let addr = listener.local_addr()?;
    let server = tokio::spawn(async move { axum::serve(listener, super::app(config)).await });
    crate::outln!(
        "plan slots (cores): {cores}; peak RSS at the start: {:.0} MiB",
        peak_rss_mib()
    );

    let mut socket = connect(addr).await?;
    let got = ask(
        &mut socket,
        json!({ "type": "set_scene", "id": 1, "scene": grid_of_cubes(10_000) }),
        &["scene", "error"],
    )
    .await?;
    crate::outln!(
        "10,000-object scene: {}; peak RSS {:.0} MiB",
        outcome(&got),
        peak_rss_mib()
    );
    let mut scene = grid_of_cubes(64);
    scene["objects"] = json!(
        (0..5000)
            .map(|i| json!({ "id": format!("m{i}"), "category": "cube", "color": "green", "size": [0.005, 0.005, 0.005],
                             "position": [0.3 + 0.0001 * (i / 100) as f64, -0.4 + 0.0001 * (i % 100) as f64, 0.0025], "yaw": 0.0 }))
            .collect::<Vec<_>>()
    );
    let got = ask(
        &mut socket,
        json!({ "type": "set_scene", "id": 2, "scene": scene }),
        &["scene", "error"],
    )
    .await?;
    crate::outln!("5,000-member shape (its scene): {}", outcome(&got));
    let got = ask(
        &mut socket,
        json!({ "type": "concept_samples", "id": 3, "name": "circle", "count": 1, "n_members": 5000 }),
        &["concept_samples", "error"],
    )
    .await?;
    crate::outln!("5,000-member shape (concept samples): {}", outcome(&got));
    ask(
        &mut socket,
        json!({ "type": "set_scene", "id": 4, "scene": grid_of_cubes(60) }),
        &["scene", "error"],
    )
    .await?;
    let big = big_settings(2000);
    let got = plan_circle(&mut socket, 5, &big).await?;
    crate::outln!(
        "steps 2000, chains 64, a 58-member circle on 60 objects: {}",
        outcome(&got)
    );
    let t0 = Instant::now();
    send(
        &mut socket,
        json!({ "type": "plan", "id": 6, "text": "put the red cube left of the blue cube", "settings": big }),
    )
    .await?;
    let mut n_frames = 0;
    let got = loop {
        let msg = reply(&mut socket, Some(6), &["frames", "plan_done", "error"]).await?;
        if msg["type"] != "frames" {
            break msg;
        }
        n_frames += msg["frames"].as_array().map_or(0, Vec::len);
    };
    crate::outln!(
        "steps 2000, chains 64, one cube moved on 60 objects: {} ({n_frames} frames in {:.1} s); peak RSS {:.0} MiB",
        outcome(&got),
        t0.elapsed().as_secs_f64(),
        peak_rss_mib()
    );
    drop(socket);

    // Many tabs at once.
    let t0 = Instant::now();
    let mut tabs = Vec::new();
    for k in 0..args.tabs as u64 {
        tabs.push(tokio::spawn(async move {
            let mut socket = connect(addr).await?;
            let text = "put the red cube left of the blue bowl";
            send(&mut socket, json!({ "type": "plan", "id": 1, "text": text, "settings": { "steps": 100, "chains": 8, "noise": 0.01, "step_size": 0.03, "seed": k } })).await?;
            let got = loop {
                let msg = reply(&mut socket, Some(1), &["frames", "plan_done", "error", "cancelled"]).await?;
                if msg["type"] != "frames" {
                    break msg;
                }
            };
            anyhow::Ok(got["type"] == "plan_done")
        }));
    }
    let mut answered = 0;
    for tab in tabs {
        if tab.await.context("a tab failed")?? {
            answered += 1;
        }
    }
    crate::outln!(
        "{} tabs planning at once: {answered} got their plan in {:.1} s; peak RSS {:.0} MiB",
        args.tabs,
        t0.elapsed().as_secs_f64(),
        peak_rss_mib()
    );

    // The largest plan the caps allow: a 32-member circle, 64 chains, as many steps as the
    // trajectory holds; closed after a second.
    let members = srem_plan::MAX_SHAPE_MEMBERS;
    let steps = srem_plan::MAX_TRAJECTORY_VALUES / (64 * (members + 1));
    let mut freed_ms = Vec::new();
    for _ in 0..args.closes.max(1) {
        let mut socket = connect(addr).await?;
        ask(
            &mut socket,
            json!({ "type": "set_scene", "id": 1, "scene": grid_of_cubes(members + 2) }),
            &["scene"],
        )
        .await?;
        let got = plan_circle(&mut socket, 2, &big_settings(steps)).await?;
        anyhow::ensure!(
            got["type"] == "plan_started",
            "the largest plan was refused: {}",
            outcome(&got)
        );
        tokio::time::sleep(Duration::from_secs(1)).await;
        anyhow::ensure!(plans_running(addr).await? == 1, "the plan should still be running");
        let t0 = Instant::now();
        socket.close(None).await.ok();
        drop(socket);
        while plans_running(addr).await? != 0 {
            anyhow::ensure!(t0.elapsed() < Duration::from_secs(60), "the plan did not stop");
            tokio::time::sleep(Duration::from_millis(1)).await;
        }
        freed_ms.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    freed_ms.sort_by(f64::total_cmp);
    crate::outln!(
        "tab closed mid-plan ({members}-member circle, 64 chains, {steps} steps): core freed in {:.1} ms median, {:.1} ms worst of {}",
        freed_ms[freed_ms.len() / 2],
        freed_ms[freed_ms.len() - 1],
        freed_ms.len()
    );
    crate::outln!("peak RSS at the end: {:.0} MiB", peak_rss_mib());
    server.abort();
    Ok(())
}
