//! `srem serve`: the browser workbench. One page (embedded `web/` files, or a folder on disk while
//! editing) and a WebSocket JSON API, with one session per browser tab.
//!
//! The server binds 127.0.0.1 unless told otherwise, and answers pages of its own origin only, with
//! a token when asked (`guard`); what one request may ask is capped (`limits`), and jobs share
//! slots across tabs, one set per kind of job, batch work at a lower priority (`jobs`); the
//! allocator's arenas are capped (`malloc`). Nothing a browser sends is used as a path,
//! except a scene name, which `scenes::path_of` keeps inside the scenes folder, and a concept name
//! (checked by `srem_plan::is_concept_name`), which names its files in the library folder.

pub mod arm;
pub mod arm_chaos;
pub mod assets;
pub mod bench;
pub mod execution;
pub mod execution_types;
pub mod guard;
pub mod jobs;
pub mod limits;
pub mod live;
pub mod malloc;
pub mod offline;
pub mod planning;
pub mod protocol;
pub mod random_scene;
pub mod scenes;
mod session;
pub mod state;
pub mod stress;
pub mod teaching;
pub mod words;

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context as _;
use axum::Router;
use axum::extract::connect_info::IntoMakeServiceWithConnectInfo;
use axum::extract::{Request, State, WebSocketUpgrade};
use axum::http::{StatusCode, Uri, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use axum::routing::get;

use self::state::{AppState, ServeConfig, Shared};

/// Arguments of `srem serve`.
#[derive(Debug, Clone, clap::Args)]
pub struct ServeArgs {
    /// Address to bind (loopback unless told otherwise).
    #[arg(long, default_value = "127.0.0.1")]
    pub bind: std::net::IpAddr,
    /// Port to listen on (0 picks a free one).
    #[arg(long, default_value_t = 8080)]
    pub port: u16,
    /// The concept library folder, which the Teach mode trains into (default `scenes/concepts`:
    /// read when it exists, else the shipped library; created holding it on the first change).
    #[arg(long)]
    pub library: Option<PathBuf>,
    /// The folder of `*.scene.json` files the page lists, opens and saves into. Without this
    /// flag it is `scenes/` of the working directory (where `srem serve` was started).
    #[arg(long, default_value = "scenes")]
    pub scenes: PathBuf,
    /// Serve the page from this folder on disk instead of the embedded copy (while editing `web/`).
    #[arg(long)]
    pub web_dir: Option<PathBuf>,
    /// Require this access token on the WebSocket and the API (`auto`: a random one); the printed
    /// URL carries it. Required when `--bind` is not a loopback address.
    #[arg(long, value_name = "auto|VALUE")]
    pub token: Option<String>,
    /// A further origin whose pages may connect, as the browser writes it (`http://host:port`);
    /// repeat for several. The server's own address is always allowed.
    #[arg(long, value_name = "ORIGIN")]
    pub allow_origin: Vec<String>,
    /// Dispatch to a Universal Robots arm: its `arm.toml` (docs/real-arm.md), or `fake` for the
    /// loopback fake controller with the default scene on its table. The page gets an Arm panel.
    #[arg(long, value_name = "arm.toml|fake")]
    pub arm: Option<String>,
}

/// The whole HTTP surface: `/` and the page's files, `/api/health`, and `/ws`, behind the
/// `guard` (which needs each connection's `guard::Peer`: serve it with [`app`]).
pub fn router(config: ServeConfig) -> Router {
    let web_dir = config.web_dir.clone();
    let state = Arc::new(Shared::new(config));
    let router = Router::new()
        .route("/ws", get(websocket))
        .route("/api/health", get(health));
    let router = match web_dir {
        Some(dir) => router.fallback_service(tower_http::services::ServeDir::new(dir)),
        None => router.fallback(get(embedded_file)),
    };
    router
        .layer(axum::middleware::from_fn_with_state(state.clone(), guard_check))
        .with_state(state)
}

/// The router as `axum::serve` takes it, recording each connection's two ends for the guard.
pub fn app(config: ServeConfig) -> IntoMakeServiceWithConnectInfo<Router, guard::Peer> {
    router(config).into_make_service_with_connect_info::<guard::Peer>()
}

async fn embedded_file(uri: Uri) -> Response {
    match assets::embedded(uri.path()) {
        Some((mime, body)) => (
            [(header::CONTENT_TYPE, mime), (header::CACHE_CONTROL, "no-cache")],
            body,
        )
            .into_response(),
        None => (StatusCode::NOT_FOUND, format!("no file {}", uri.path())).into_response(),
    }
}

async fn health(State(state): State<AppState>) -> Response {
    let concepts: Vec<_> = state.library().concepts().iter().map(|c| c.card.name.clone()).collect();
    let slots = &state.jobs;
    let jobs = serde_json::json!({
        "plans_running": slots.interactive.running(), "plans_queued": slots.interactive.queued(),
        "trainings_running": slots.trainings.running(), "trainings_queued": slots.trainings.queued(),
        "executions_running": slots.executions.running(), "executions_queued": slots.executions.queued(),
        "recordings_running": slots.recordings.running(), "recordings_queued": slots.recordings.queued(),
    });
    axum::Json(serde_json::json!({ "ok": true, "concepts": concepts, "jobs": jobs })).into_response()
}

async fn websocket(ws: WebSocketUpgrade, State(state): State<AppState>) -> Response {
    ws.max_message_size(limits::SOCKET_MESSAGE_BYTES)
        .max_frame_size(limits::SOCKET_MESSAGE_BYTES)
        .on_upgrade(move |socket| session::run(socket, state))
}

/// Runs `srem serve` until interrupted.
pub fn run(args: ServeArgs) -> anyhow::Result<()> {
    malloc::bound_arenas();
    let library = crate::library_files::load_library(args.library.as_deref())?;
    let mut config = ServeConfig::new(library, args.scenes.clone())?;
    config.web_dir = args.web_dir.clone();
    config.access = guard::Access {
        token: match args.token.as_deref() {
            Some("auto") => Some(guard::random_token()),
            Some(value) => {
                anyhow::ensure!(
                    value.len() >= 8 && value.bytes().all(|b| b.is_ascii_alphanumeric() || b"-_.~".contains(&b)),
                    "--token: use `auto` or at least 8 letters, digits, '-', '_', '.' or '~'"
                );
                Some(value.to_string())
            }
            None => None,
        },
        allowed_origins: args.allow_origin.clone(),
    };
    anyhow::ensure!(
        args.bind.is_loopback() || config.access.token.is_some(),
        "--bind {}: other machines could reach the server, so it needs an access token: add --token auto",
        args.bind
    );
    config.library_dir = Some(crate::library_files::library_dir(args.library.as_deref()));
    if let Some(dir) = &config.web_dir {
        anyhow::ensure!(
            dir.join("index.html").is_file(),
            "--web-dir {}: no index.html there",
            dir.display()
        );
    }
    let runtime = tokio::runtime::Runtime::new().context("cannot start the async runtime")?;
    runtime.block_on(async move {
        if let Some(spec) = &args.arm {
            let hub = arm::ArmHub::start(spec, &config.default_scene)
                .await
                .with_context(|| format!("--arm {spec}"))?;
            eprintln!("arm: {} connected (the page's Arm panel drives it)", hub.info().kind);
            config.arm = Some(hub);
        }
        let addr = SocketAddr::new(args.bind, args.port);
        let listener = tokio::net::TcpListener::bind(addr)
            .await
            .with_context(|| format!("cannot listen on {addr}"))?;
        let local = listener.local_addr().context("cannot read the bound address")?;
        let untrained: Vec<_> = config
            .library
            .concepts()
            .iter()
            .filter(|c| c.energy.is_none())
            .map(|c| c.card.name.clone())
            .collect();
        let query = config
            .access
            .token
            .as_ref()
            .map_or_else(String::new, |t| format!("?token={t}"));
        eprintln!(
            "SREM Workbench: open http://{local}/{query} (scenes folder {}, concepts taught into {})",
            config.scenes_dir.display(),
            config.library_dir.as_deref().unwrap_or(Path::new("-")).display()
        );
        if !untrained.is_empty() {
            eprintln!(
                "note: concepts without a trained network cannot be planned: {}",
                untrained.join(", ")
            );
        }
        axum::serve(listener, app(config))
            .with_graceful_shutdown(async {
                tokio::signal::ctrl_c().await.ok();
            })
            .await
            .context("the server stopped")
    })
}

/// The middleware: refuses with 403 what `refusal` refuses.
async fn guard_check(State(state): State<AppState>, request: Request, next: Next) -> Response {
    let peer = request
        .extensions()
        .get::<axum::extract::ConnectInfo<guard::Peer>>()
        .map(|c| c.0);
    let uri = request.uri();
    if let Some(why) = guard::refusal(
        request.method(),
        uri.path(),
        uri.query(),
        request.headers(),
        peer,
        &state.config.access,
    ) {
        return guard::forbidden(why);
    }
    next.run(request).await
}
