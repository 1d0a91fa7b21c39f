//! `srem bench serve`: how fast the workbench's server streams a plan's frames to a WebSocket
//! client on loopback, how long a landscape takes, and how many sim frames an execution of the
//! plan sends a second at 1× and 8×.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use futures_util::{SinkExt as _, StreamExt as _};
use serde_json::{Value, json};
use tokio_tungstenite::tungstenite::Message;

use super::state::ServeConfig;

/// Arguments of `srem bench serve`.
#[derive(Debug, Clone, clap::Args)]
pub struct BenchServeArgs {
    /// The scene to plan in (default: the embedded default scene).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// The instruction to plan.
    #[arg(long)]
    pub instruction: String,
    /// The concept library folder (default: the shipped library).
    #[arg(long)]
    pub library: Option<PathBuf>,
    /// Plans (and landscapes) to time.
    #[arg(long, default_value_t = 10)]
    pub repeats: usize,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs the benchmark and prints its figures.
pub fn run(args: BenchServeArgs) -> anyhow::Result<()> {
    let library = crate::library_files::load_library(args.library.as_deref())?;
    let mut config = ServeConfig::new(library.clone(), std::env::temp_dir().join("srem-bench-scenes"))?;
    if let Some(path) = &args.scene {
        config.default_scene = crate::files::read_scene(path)?;
    }
    let scene = config.default_scene.clone();
    let goal = srem_plan::Instruction::read(&args.instruction, &library)
        .and_then(|instruction| instruction.ground(&scene))
        .context("in --instruction")?;
    let repeats = args.repeats.max(1);

    // Landscapes in-process: the server's own computation, without the socket.
    let binary_term = goal
        .terms
        .iter()
        .position(|t| matches!(t, srem_plan::Term::Relation { .. }));
    let mut landscape_ms = Vec::new();
    if let Some(term_idx) = binary_term {
        let object_idx = goal.terms[term_idx].movers()[0];
        let query = srem_plan::LandscapeQuery {
            object_idx,
            term_idx: Some(term_idx),
            n_cells: 64,
        };
        for _ in 0..repeats {
            let t0 = Instant::now();
            srem_plan::landscape(&scene, &scene.centers(), &goal, &library, query, &|| false)?;
            landscape_ms.push(t0.elapsed().as_secs_f64() * 1e3);
        }
    }

    // Plans over a real loopback WebSocket.
    let runtime = tokio::runtime::Runtime::new().context("cannot start the async runtime")?;
    let (plans, executions) = runtime.block_on(time_plans(config, &args.instruction, repeats))?;

    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    let mut rates: Vec<f64> = plans.iter().map(|p| p.n_frames as f64 / p.wall.as_secs_f64()).collect();
    let mut walls: Vec<f64> = plans.iter().map(|p| p.wall.as_secs_f64() * 1e3).collect();
    let n_frames = plans.first().map_or(0, |p| p.n_frames);
    let report = json!({
        "instruction": args.instruction,
        "repeats": repeats,
        "frames_per_plan": n_frames,
        "plan_wall_ms_median": median(&mut walls),
        "frames_per_second_median": median(&mut rates),
        "landscape_64x64_binary_ms_median": if landscape_ms.is_empty() { Value::Null } else { json!(median(&mut landscape_ms)) },
        "executions": executions.iter().map(|e| json!({
            "speed": e.speed,
            "sim_frames": e.n_frames,
            "sim_frames_per_wall_second": e.frames_per_wall_s(),
            "sim_seconds_per_wall_second": e.achieved_speed(),
            "bytes_per_frame_mean": e.frame_bytes as f64 / e.n_frames.max(1) as f64,
        })).collect::<Vec<_>>(),
    });
    if args.json {
        crate::outln!("{report}");
    } else {
        crate::outln!("instruction: {}", args.instruction);
        crate::outln!("frames per plan: {n_frames}");
        crate::outln!(
            "plan wall time (request to plan_done), median: {:.1} ms",
            report["plan_wall_ms_median"].as_f64().unwrap_or(f64::NAN)
        );
        crate::outln!(
            "frames reaching the client, median: {:.0} per second",
            report["frames_per_second_median"].as_f64().unwrap_or(f64::NAN)
        );
        match report["landscape_64x64_binary_ms_median"].as_f64() {
            Some(ms) => crate::outln!("64 x 64 landscape of a binary term, median: {ms:.1} ms"),
            None => crate::outln!("64 x 64 landscape: the instruction has no binary term"),
        }
        for e in &executions {
            crate::outln!(
                "execution at {}×: {} sim frames, {:.1} sent per wall second, {:.2} simulated s per wall s, {:.0} bytes a frame",
                e.speed,
                e.n_frames,
                e.frames_per_wall_s(),
                e.achieved_speed(),
                e.frame_bytes as f64 / e.n_frames.max(1) as f64
            );
        }
    }
    Ok(())
}

struct PlanTiming {
    n_frames: usize,
    wall: Duration,
}

/// One execution of the last plan, as the client received it.
struct ExecutionTiming {
    speed: f64,
    n_frames: usize,
    frame_bytes: usize,
    /// From the first sim frame to the last.
    wall: Duration,
    /// Simulated seconds from the first sim frame to the last.
    sim_s: f64,
}

impl ExecutionTiming {
    fn frames_per_wall_s(&self) -> f64 {
        (self.n_frames.saturating_sub(1)) as f64 / self.wall.as_secs_f64()
    }

    fn achieved_speed(&self) -> f64 {
        self.sim_s / self.wall.as_secs_f64()
    }
}

/// The WebSocket client's end of the connection.
trait Socket:
    futures_util::Stream<Item = Result<Message, tokio_tungstenite::tungstenite::Error>>
    + futures_util::Sink<Message, Error = tokio_tungstenite::tungstenite::Error>
    + Unpin
{
}

impl<S> Socket for S where
    S: futures_util::Stream<Item = Result<Message, tokio_tungstenite::tungstenite::Error>>
        + futures_util::Sink<Message, Error = tokio_tungstenite::tungstenite::Error>
        + Unpin
{
}

/// The next message of request `id` within `within_s` seconds, and its length in bytes.
async fn next_for(socket: &mut impl Socket, id: u64, within_s: u64) -> anyhow::Result<(Value, usize)> {
    loop {
        let msg = tokio::time::timeout(Duration::from_secs(within_s), socket.next())
            .await
            .with_context(|| format!("no reply from the server in {within_s} s"))?
            .context("the server closed the connection")??;
        let Message::Text(text) = msg else { continue };
        let value: Value = serde_json::from_str(text.as_str())?;
        if value["id"].as_u64() == Some(id) {
            return Ok((value, text.len()));
        }
    }
}

/// Executes this connection's last plan at `speed` and times the frames.
async fn time_execution(socket: &mut impl Socket, id: u64, speed: f64) -> anyhow::Result<ExecutionTiming> {
    let request = json!({ "type": "execute", "id": id, "settings": { "speed": speed } });
    socket.send(Message::Text(request.to_string().into())).await?;
    let (mut n_frames, mut frame_bytes) = (0, 0);
    let mut first: Option<(Instant, f64)> = None;
    let mut last = (Instant::now(), 0.0);
    loop {
        let (value, n_bytes) = next_for(socket, id, 300).await?;
        match value["type"].as_str() {
            Some("sim_frame") => {
                let sim_s = value["sim_s"].as_f64().unwrap_or(0.0);
                first.get_or_insert((Instant::now(), sim_s));
                last = (Instant::now(), sim_s);
                n_frames += 1;
                frame_bytes += n_bytes;
            }
            Some("executed") => break,
            Some("error") => anyhow::bail!("the execution failed: {}", value["error"]["message"]),
            _ => {}
        }
    }
    let (t0, sim0) = first.context("the execution sent no frames")?;
    Ok(ExecutionTiming {
        speed,
        n_frames,
        frame_bytes,
        wall: last.0 - t0,
        sim_s: last.1 - sim0,
    })
}

async fn time_plans(
    config: ServeConfig,
    instruction: &str,
    repeats: usize,
) -> anyhow::Result<(Vec<PlanTiming>, Vec<ExecutionTiming>)> {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
        .await
        .context("cannot bind loopback")?;
    let addr = listener.local_addr()?;
    let server = tokio::spawn(async move { axum::serve(listener, super::app(config)).await });
    let (mut socket, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/ws"))
        .await
        .context("cannot connect to the server")?;
    let mut timings = Vec::new();
    for id in 1..=repeats as u64 {
        let request = json!({ "type": "plan", "id": id, "text": instruction });
        let t0 = Instant::now();
        socket.send(Message::Text(request.to_string().into())).await?;
        let mut n_frames = 0;
        loop {
            let (value, _) = next_for(&mut socket, id, 120).await?;
            match value["type"].as_str() {
                Some("frames") => n_frames += value["frames"].as_array().map_or(0, Vec::len),
                Some("plan_done") => break,
                Some("error") => anyhow::bail!("the plan failed: {}", value["error"]["message"]),
                _ => {}
            }
        }
        timings.push(PlanTiming {
            n_frames,
            wall: t0.elapsed(),
        });
    }
    let mut executions = Vec::new();
    for (k, speed) in [1.0, 8.0].into_iter().enumerate() {
        executions.push(time_execution(&mut socket, repeats as u64 + 1 + k as u64, speed).await?);
    }
    server.abort();
    Ok((timings, executions))
}
