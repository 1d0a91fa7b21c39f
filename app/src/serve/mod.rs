//! `srem serve`: the browser workbench. One page (embedded `web/` files, or a folder on disk while
//! editing) and a WebSocket JSON API, with one session per browser tab.
//!
//! The server binds 127.0.0.1 unless told otherwise. Nothing a browser sends is used as a path,
//! except a scene name, which `scenes::path_of` keeps inside the scenes folder, and a concept name
//! (checked by `srem_core::is_concept_name`), which names its files in the library folder.

pub mod assets;
pub mod bench;
pub mod planning;
pub mod protocol;
pub mod random_scene;
pub mod scenes;
mod session;
pub mod state;
pub mod teaching;

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, RwLock};

use anyhow::Context as _;
use axum::Router;
use axum::extract::{State, WebSocketUpgrade};
use axum::http::{StatusCode, Uri, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;

use self::state::{AppState, ServeConfig, Shared};

/// The tungstenite frame limit: far above `protocol::MAX_MESSAGE_BYTES`, so an oversized message
/// is read and answered with an error instead of closing the connection.
const SOCKET_MESSAGE_LIMIT: usize = 64 << 20;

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
    /// The folder of `*.scene.json` files the page lists, opens and saves into.
    #[arg(long, default_value = "scenes")]
    pub scenes: PathBuf,
    /// Serve the page from this folder on disk instead of the embedded copy (while editing `web/`).
    #[arg(long)]
    pub web_dir: Option<PathBuf>,
}

/// The whole HTTP surface: `/` and the page's files, `/api/health`, and `/ws`.
pub fn router(config: ServeConfig) -> Router {
    let web_dir = config.web_dir.clone();
    let router = Router::new()
        .route("/ws", get(websocket))
        .route("/api/health", get(health));
    let router = match web_dir {
        Some(dir) => router.fallback_service(tower_http::services::ServeDir::new(dir)),
        None => router.fallback(get(embedded_file)),
    };
    router.with_state(Arc::new(Shared::new(config)))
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
    axum::Json(serde_json::json!({ "ok": true, "concepts": concepts })).into_response()
}

async fn websocket(ws: WebSocketUpgrade, State(state): State<AppState>) -> Response {
    ws.max_message_size(SOCKET_MESSAGE_LIMIT)
        .max_frame_size(SOCKET_MESSAGE_LIMIT)
        .on_upgrade(move |socket| session::run(socket, state))
}

/// Runs `srem serve` until interrupted.
pub fn run(args: ServeArgs) -> anyhow::Result<()> {
    let library = crate::library_files::load_library(args.library.as_deref())?;
    let mut config = ServeConfig::new(library, args.scenes.clone())?;
    config.web_dir = args.web_dir.clone();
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
        eprintln!(
            "SREM Workbench: open http://{local}/ (scenes folder {}, concepts taught into {})",
            config.scenes_dir.display(),
            config.library_dir.as_deref().unwrap_or(Path::new("-")).display()
        );
        if !untrained.is_empty() {
            eprintln!(
                "note: concepts without a trained network cannot be planned: {}",
                untrained.join(", ")
            );
        }
        axum::serve(listener, router(config))
            .with_graceful_shutdown(async {
                tokio::signal::ctrl_c().await.ok();
            })
            .await
            .context("the server stopped")
    })
}
