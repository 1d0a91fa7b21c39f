//! The workbench server: every HTTP route through `srem::serve::router` with no socket (axum's
//! `oneshot`), and the WebSocket protocol over loopback with tokio-tungstenite.
//!
//! Planning here uses small analytic energies standing in for trained networks (test fixtures
//! only), so these tests check the server, not the concepts.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use axum::body::Body;
use axum::http::{Request, StatusCode};
use futures_util::{SinkExt as _, StreamExt as _};
use http_body_util::BodyExt as _;
use serde_json::{Value, json};
use srem::serve::state::ServeConfig;
use srem::serve::{assets, router};
use srem_plan::{BoxPair, Concept, ConceptEnergy, ConceptKind, Library, RelationEnergy};
use tokio_tungstenite::tungstenite::Message;
use tower::ServiceExt as _;

use crate::energies::{Spread, card};

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

/// Smooth hinge: small when the subject's y_max is below the reference's y_min by 2 cm.
struct LeftOf;

impl RelationEnergy for LeftOf {
    fn energy_and_grad(&self, pairs: &[BoxPair], energy: &mut [f32], gs: &mut [[f32; 2]], gr: &mut [[f32; 2]]) {
        for (k, p) in pairs.iter().enumerate() {
            let gap = (p.subject_center[1] + 0.5 * p.subject_size[1])
                - (p.reference_center[1] - 0.5 * p.reference_size[1])
                + 0.02;
            let z = 50.0 * gap;
            let softplus = if z > 20.0 { z } else { z.exp().ln_1p() };
            energy[k] = softplus;
            let sig = 50.0 / (1.0 + (-z).exp());
            gs[k] = [0.0, sig];
            gr[k] = [0.0, -sig];
        }
    }
}

pub(crate) fn test_library() -> Library {
    Library::new(vec![
        Concept {
            card: card("left", ConceptKind::Relation, &["left of", "to the left of"], 0.5),
            energy: Some(ConceptEnergy::Relation(Arc::new(LeftOf))),
        },
        Concept {
            card: card("cluster", ConceptKind::Shape, &["cluster", "a cluster"], 0.5),
            energy: Some(ConceptEnergy::Shape(Arc::new(Spread))),
        },
    ])
    .expect("test library")
}

pub(crate) fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("srem-it-server-{tag}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

pub(crate) fn config(scenes_dir: PathBuf) -> ServeConfig {
    ServeConfig::new(test_library(), scenes_dir).expect("config")
}

async fn get(router: axum::Router, path: &str) -> (StatusCode, String, String) {
    let response = router
        .oneshot(Request::get(path).body(Body::empty()).expect("request"))
        .await
        .expect("infallible");
    let status = response.status();
    let mime = response
        .headers()
        .get("content-type")
        .and_then(|v| v.to_str().ok())
        .unwrap_or_default()
        .to_string();
    let body = response.into_body().collect().await.expect("body").to_bytes();
    (status, mime, String::from_utf8_lossy(&body).into_owned())
}

#[tokio::test]
async fn every_embedded_file_is_served_with_its_type() {
    let app = router(config(temp_dir("files")));
    let (status, mime, body) = get(app.clone(), "/").await;
    assert_eq!(status, StatusCode::OK);
    assert!(mime.starts_with("text/html"));
    assert!(
        body.contains("<script type=\"module\""),
        "index.html loads the page as an ES module"
    );
    for (path, expected_mime, content) in assets::ASSETS {
        let (status, mime, body) = get(app.clone(), path).await;
        assert_eq!(status, StatusCode::OK, "{path}");
        assert_eq!(&mime, expected_mime, "{path}");
        assert_eq!(&body, content, "{path}");
    }
}

#[test]
fn every_web_file_is_in_the_embedded_table() {
    let web = repo_root().join("web");
    let mut on_disk = Vec::new();
    for entry in std::fs::read_dir(&web).expect("web/ exists") {
        let entry = entry.expect("entry");
        // package.json only tells `node --test` the modules are ES modules; the page does not load it.
        if entry.file_type().expect("type").is_file() && entry.file_name() != "package.json" {
            on_disk.push(format!("/{}", entry.file_name().to_string_lossy()));
        }
    }
    // Vendored libraries: every script (their licences and notes stay on disk).
    let vendor = web.join("vendor");
    for library in std::fs::read_dir(&vendor).expect("web/vendor/ exists") {
        let library = library.expect("entry").path();
        for entry in std::fs::read_dir(&library).expect("a vendored library's folder") {
            let path = entry.expect("entry").path();
            if path.extension().is_some_and(|e| e == "js") {
                let relative = path.strip_prefix(&web).expect("under web/");
                on_disk.push(format!("/{}", relative.to_string_lossy()));
            }
        }
    }
    on_disk.sort();
    let mut table: Vec<String> = assets::ASSETS.iter().map(|(p, _, _)| p.to_string()).collect();
    table.sort();
    assert_eq!(
        on_disk, table,
        "web/ files (tests aside) and the embedded table must match"
    );
    for (path, _, content) in assets::ASSETS {
        let disk = std::fs::read_to_string(web.join(&path[1..])).expect("readable");
        assert_eq!(&disk, content, "{path} is embedded as it is on disk");
    }
}

#[tokio::test]
async fn unknown_paths_traversal_health_and_websocket_routes() {
    let app = router(config(temp_dir("routes")));
    assert_eq!(get(app.clone(), "/nope.js").await.0, StatusCode::NOT_FOUND);
    // Browsers ask for /favicon.ico unprompted: it is the page's embedded icon, not a 404.
    let (status, mime, body) = get(app.clone(), "/favicon.ico").await;
    assert_eq!((status, mime.as_str()), (StatusCode::OK, "image/svg+xml"));
    assert!(body.starts_with("<svg"), "{body}");
    assert_eq!(get(app.clone(), "/../Cargo.toml").await.0, StatusCode::NOT_FOUND);
    assert_eq!(get(app.clone(), "/%2e%2e/Cargo.toml").await.0, StatusCode::NOT_FOUND);
    let (status, mime, body) = get(app.clone(), "/api/health").await;
    assert_eq!(status, StatusCode::OK);
    assert!(mime.starts_with("application/json"));
    let health: Value = serde_json::from_str(&body).expect("json");
    assert_eq!(health["ok"], true);
    assert_eq!(health["concepts"], json!(["left", "cluster"]));
    // A plain GET without the upgrade handshake is refused, not served.
    let (status, _, _) = get(app, "/ws").await;
    assert!(status.is_client_error(), "{status}");
}

#[tokio::test]
async fn web_dir_serves_from_disk() {
    let mut cfg = config(temp_dir("webdir"));
    cfg.web_dir = Some(repo_root().join("web"));
    let app = router(cfg);
    let (status, _, body) = get(app.clone(), "/main.js").await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(
        body,
        std::fs::read_to_string(repo_root().join("web/main.js")).expect("main.js")
    );
    let (status, _, body) = get(app.clone(), "/").await;
    assert_eq!(status, StatusCode::OK);
    assert!(body.contains("<html"));
    assert_eq!(get(app, "/missing.css").await.0, StatusCode::NOT_FOUND);
}

pub(crate) struct Client {
    pub(crate) socket: tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>,
}

impl Client {
    pub(crate) async fn connect(addr: std::net::SocketAddr) -> (Client, Value) {
        let (socket, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/ws"))
            .await
            .expect("connect");
        let mut client = Client { socket };
        let welcome = client.recv().await;
        assert_eq!(welcome["type"], "welcome");
        (client, welcome)
    }

    pub(crate) async fn send(&mut self, value: Value) {
        self.send_text(value.to_string()).await;
    }

    async fn send_text(&mut self, text: String) {
        self.socket.send(Message::Text(text.into())).await.expect("send");
    }

    pub(crate) async fn recv(&mut self) -> Value {
        loop {
            let msg = tokio::time::timeout(Duration::from_secs(60), self.socket.next())
                .await
                .expect("a reply within 60 s")
                .expect("connection open")
                .expect("no socket error");
            if let Message::Text(text) = msg {
                return serde_json::from_str(text.as_str()).expect("server sends JSON");
            }
        }
    }

    /// Sets the tab's scene to `three_cubes` (request 1) and waits for the server to take it.
    pub(crate) async fn set_three_cubes(&mut self) {
        self.send(json!({ "type": "set_scene", "id": 1, "scene": three_cubes() }))
            .await;
        self.recv_for(1, &["scene"]).await;
    }

    /// The last messages of two requests whose replies interleave: each request's first message
    /// of one of its `ends` types, read until both have come.
    pub(crate) async fn ends_of(&mut self, a: (u64, &[&str]), b: (u64, &[&str])) -> (Value, Value) {
        let (mut first, mut second) = (None, None);
        while first.is_none() || second.is_none() {
            let msg = self.recv().await;
            let ends =
                |(id, kinds): (u64, &[&str])| msg["id"].as_u64() == Some(id) && kinds.iter().any(|k| msg["type"] == *k);
            if first.is_none() && ends(a) {
                first = Some(msg);
            } else if second.is_none() && ends(b) {
                second = Some(msg);
            }
        }
        (first.unwrap_or_default(), second.unwrap_or_default())
    }

    /// The next message of type `kind` for request `id`, skipping others.
    pub(crate) async fn recv_for(&mut self, id: u64, kinds: &[&str]) -> Value {
        loop {
            let v = self.recv().await;
            if v["id"].as_u64() == Some(id) && kinds.iter().any(|k| v["type"] == *k) {
                return v;
            }
        }
    }
}

pub(crate) async fn start(cfg: ServeConfig) -> std::net::SocketAddr {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
        .await
        .expect("bind loopback");
    let addr = listener.local_addr().expect("addr");
    tokio::spawn(async move { axum::serve(listener, srem::serve::app(cfg)).await });
    addr
}

#[tokio::test]
async fn bad_messages_get_errors_and_the_connection_stays_up() {
    let addr = start(config(temp_dir("bad"))).await;
    let (mut client, welcome) = Client::connect(addr).await;
    assert_eq!(welcome["scene"]["version"], 1);
    assert!(welcome["settings"]["steps"].as_u64().is_some());
    client.send_text("this is not json".into()).await;
    assert_eq!(client.recv().await["error"]["kind"], "protocol");
    client.send(json!({ "type": "launch_rockets", "id": 7 })).await;
    let reply = client.recv().await;
    assert_eq!((reply["type"].as_str(), reply["id"].as_u64()), (Some("error"), Some(7)));
    client.send(json!({ "type": "parse", "id": 8 })).await;
    assert_eq!(client.recv().await["id"], 8, "a missing field names the request");
    client
        .send_text(format!(r#"{{"type":"parse","id":9,"text":"{}"}}"#, "a".repeat(2 << 20)))
        .await;
    let reply = client.recv().await;
    assert_eq!(reply["type"], "error");
    assert!(
        reply["error"]["message"]
            .as_str()
            .expect("message")
            .contains("over the limit")
    );
    client
        .socket
        .send(Message::Binary(vec![1, 2, 3].into()))
        .await
        .expect("send");
    assert_eq!(client.recv().await["type"], "error");
    client
        .send(json!({ "type": "set_scene", "id": 10, "scene": { "version": 2 } }))
        .await;
    let reply = client.recv().await;
    assert_eq!(reply["type"], "error");
    assert!(reply["error"]["message"].as_str().expect("message").contains("version"));
    client.send(json!({ "type": "plan", "id": 11, "text": "x", "settings": { "steps": 0, "chains": 1, "noise": 0.0, "step_size": 0.1, "seed": 1 } })).await;
    assert_eq!(client.recv_for(11, &["error"]).await["type"], "error");
    // Still up: a good request is answered.
    client.send(json!({ "type": "list_scenes", "id": 12 })).await;
    assert_eq!(client.recv_for(12, &["scenes"]).await["names"], json!([]));
}

#[tokio::test]
async fn scenes_are_saved_opened_and_listed_by_checked_names_only() {
    let dir = temp_dir("scenes");
    let addr = start(config(dir.clone())).await;
    let (mut client, welcome) = Client::connect(addr).await;
    let scene = welcome["scene"].clone();
    for (id, bad) in [(1, "../escape"), (2, "a/b"), (3, ""), (4, "..")] {
        client
            .send(json!({ "type": "save_scene", "id": id, "name": bad, "scene": scene }))
            .await;
        let reply = client.recv_for(id, &["error", "saved"]).await;
        assert_eq!(reply["type"], "error", "{bad:?} must be refused");
        client
            .send(json!({ "type": "open_scene", "id": id + 100, "name": bad }))
            .await;
        assert_eq!(client.recv_for(id + 100, &["error", "scene"]).await["type"], "error");
    }
    assert!(!dir.parent().expect("parent").join("escape.scene.json").exists());
    client
        .send(json!({ "type": "save_scene", "id": 5, "name": "my-table_1", "scene": scene }))
        .await;
    assert_eq!(client.recv_for(5, &["saved", "error"]).await["name"], "my-table_1");
    assert!(dir.join("my-table_1.scene.json").is_file());
    // Saving over it again is refused unless the request says to replace it.
    let mut moved = scene.clone();
    moved["objects"][0]["position"][0] = json!(0.31);
    client
        .send(json!({ "type": "save_scene", "id": 50, "name": "my-table_1", "scene": moved }))
        .await;
    let refused = client.recv_for(50, &["saved", "error"]).await;
    assert_eq!(refused["error"]["kind"], "exists", "{refused}");
    client
        .send(json!({ "type": "open_scene", "id": 51, "name": "my-table_1" }))
        .await;
    assert_eq!(
        client.recv_for(51, &["scene", "error"]).await["scene"],
        scene,
        "the refused save changed nothing"
    );
    client
        .send(json!({ "type": "save_scene", "id": 52, "name": "my-table_1", "scene": moved, "overwrite": true }))
        .await;
    assert_eq!(client.recv_for(52, &["saved", "error"]).await["type"], "saved");
    client
        .send(json!({ "type": "save_scene", "id": 53, "name": "my-table_1", "scene": scene, "overwrite": true }))
        .await;
    assert_eq!(client.recv_for(53, &["saved", "error"]).await["type"], "saved");
    client.send(json!({ "type": "list_scenes", "id": 6 })).await;
    assert_eq!(client.recv_for(6, &["scenes"]).await["names"], json!(["my-table_1"]));
    client
        .send(json!({ "type": "open_scene", "id": 7, "name": "my-table_1" }))
        .await;
    let opened = client.recv_for(7, &["scene", "error"]).await;
    assert_eq!(opened["name"], "my-table_1");
    assert_eq!(opened["scene"], scene);
    client
        .send(json!({ "type": "save_scene", "id": 8, "name": "broken", "scene": { "version": 1 } }))
        .await;
    assert_eq!(client.recv_for(8, &["saved", "error"]).await["type"], "error");
}

/// The names of the concepts in a `concepts` reply.
fn concept_names(reply: &Value) -> Vec<Value> {
    let concepts = reply["concepts"].as_array().expect("concepts");
    concepts.iter().map(|c| c["name"].clone()).collect()
}

/// Five examples of the novel concept "near", drawn with `seed`, as the JSON a tab sends.
pub(crate) fn near_examples(seed: u64) -> Value {
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(seed);
    let set = srem_eval::novel_example_set(srem_eval::NovelConcept::Near, 5, &mut rng).expect("examples");
    serde_json::from_str(&set.to_json()).expect("json")
}

/// A scene of three cubes for the planning tests.
/// Asserts that `reply` is an `error` whose message says `naming`.
pub(crate) fn assert_refused(reply: &Value, naming: &str) {
    assert_eq!(reply["type"], "error", "{reply}");
    let message = reply["error"]["message"].as_str().unwrap_or("");
    assert!(message.contains(naming), "{naming:?} is not in {reply}");
}

pub(crate) fn three_cubes() -> Value {
    let cube = |id: &str, color: &str, y: f64| json!({ "id": id, "category": "cube", "color": color, "size": [0.04, 0.04, 0.04], "position": [0.5, y, 0.02], "yaw": 0.0 });
    json!({ "version": 1, "workspace": { "x": [0.25, 0.75], "y": [-0.5, 0.5] },
            "objects": [cube("r", "red", 0.3), cube("b", "blue", 0.0), cube("g", "green", -0.3)] })
}

#[tokio::test]
async fn parse_reports_groundings_and_error_spans() {
    let addr = start(config(temp_dir("parse"))).await;
    let (mut client, _) = Client::connect(addr).await;
    client.set_three_cubes().await;
    client
        .send(json!({ "type": "parse", "id": 2, "text": "put the red cube left of the blue cube" }))
        .await;
    let parsed = client.recv_for(2, &["parsed"]).await;
    assert_eq!(parsed["error"], Value::Null, "{parsed}");
    let ids: Vec<&Value> = parsed["phrases"]
        .as_array()
        .expect("phrases")
        .iter()
        .map(|p| &p["ids"])
        .collect();
    assert_eq!(ids, [&json!(["r"]), &json!(["b"])]);
    assert_eq!(parsed["terms"][0]["concept"], "left");
    let text = "put the purple cube left of the blue cube";
    client.send(json!({ "type": "parse", "id": 3, "text": text })).await;
    let parsed = client.recv_for(3, &["parsed"]).await;
    assert_eq!(parsed["error"]["kind"], "grounding");
    let span = &parsed["error"]["span"];
    assert_eq!(
        &text[span[0].as_u64().expect("start") as usize..span[1].as_u64().expect("end") as usize],
        "the purple cube"
    );
    client
        .send(json!({ "type": "parse", "id": 4, "text": "put the red cube zorgle the blue cube" }))
        .await;
    let parsed = client.recv_for(4, &["parsed"]).await;
    assert_eq!(parsed["error"]["kind"], "parse");
    assert!(parsed["error"]["span"].is_array());
}

#[tokio::test]
async fn a_plan_streams_every_frame_and_a_newer_plan_cancels_it() {
    let addr = start(config(temp_dir("plan"))).await;
    let (mut client, _) = Client::connect(addr).await;
    client.set_three_cubes().await;
    let settings = json!({ "steps": 60, "chains": 3, "noise": 0.005, "step_size": 0.03, "seed": 3 });
    let text = "put the red cube left of the blue cube";
    client
        .send(json!({ "type": "plan", "id": 2, "text": text, "settings": settings }))
        .await;
    let started = client.recv_for(2, &["plan_started", "error"]).await;
    assert_eq!(started["type"], "plan_started", "{started}");
    assert_eq!(started["movable"], json!(["r"]));
    let (mut steps, mut live) = (Vec::new(), Vec::new());
    let done = loop {
        let msg = client
            .recv_for(2, &["live_frame", "frames", "plan_done", "error"])
            .await;
        match msg["type"].as_str() {
            Some("live_frame") => {
                assert!(
                    steps.is_empty(),
                    "live frames come while sampling, before the trajectory"
                );
                live.push(msg);
            }
            Some("frames") => steps.extend(
                msg["frames"]
                    .as_array()
                    .expect("frames")
                    .iter()
                    .map(|f| f["step"].clone()),
            ),
            _ => break msg,
        }
    };
    assert_eq!(done["type"], "plan_done", "{done}");
    assert_eq!(
        steps,
        (0..60).map(|s| json!(s)).collect::<Vec<_>>(),
        "every frame, in order"
    );
    // The first step of a run always comes live; every live frame is a step of a chain.
    assert!(!live.is_empty(), "frames arrive while the sampler runs");
    assert_eq!(live[0]["round"], 0);
    assert_eq!(live[0]["frame"]["step"], 0);
    for msg in &live {
        assert_eq!(msg["n_steps"], 60);
        assert!(msg["chain"].as_u64().is_some_and(|c| c < 3), "{msg}");
        assert_eq!(msg["frame"]["centers"].as_array().map(Vec::len), Some(3), "{msg}");
    }
    let plan = &done["plan"];
    assert_eq!(done["n_frames"], 60);
    assert!(plan.get("frames").is_none(), "the frames came before plan_done");
    assert_eq!(plan["chains"].as_array().expect("chains").len(), 3);
    assert_eq!(plan["terms"][0]["satisfied"], true, "{done}");
    assert_eq!(plan["terms"][0]["subjects"], json!(["r"]));
    assert_eq!(plan["moved"], json!(["r"]));
    assert_eq!(plan["actions"][0]["pick"], "r", "{plan}");
    let goal = plan["goal"]["objects"].as_array().expect("goal objects");
    let ids: Vec<_> = goal.iter().map(|o| o["id"].clone()).collect();
    assert_eq!(
        ids,
        vec![json!("r"), json!("b"), json!("g")],
        "every object, in scene order"
    );
    let r_y = goal[0]["position"][1].as_f64().expect("y");
    assert!(r_y < -0.04, "the red cube ends left of the blue one: y = {r_y}");
    let start = three_cubes();
    for k in 1..3 {
        assert_eq!(
            goal[k]["position"], start["objects"][k]["position"],
            "an object not moved stays"
        );
    }

    // A long plan, then a newer one: the first is cancelled, the second completes.
    let long = json!({ "steps": 2000, "chains": 64, "noise": 0.005, "step_size": 0.03, "seed": 1 });
    client
        .send(json!({ "type": "plan", "id": 3, "text": text, "settings": long }))
        .await;
    client
        .send(json!({ "type": "plan", "id": 4, "text": text, "settings": settings }))
        .await;
    // The two plans run side by side, so their replies interleave: read until both have ended.
    // The sampler asks before every step whether it is still wanted, so the older plan ends
    // cancelled; the newer one completes.
    let ends = ["cancelled", "plan_done", "error"];
    let (first, second) = client.ends_of((3, &ends), (4, &ends)).await;
    assert_eq!(first["type"], "cancelled", "{first}");
    assert_eq!(second["type"], "plan_done", "{second}");
}

#[tokio::test]
async fn landscapes_follow_given_centres_and_tabs_keep_their_own_scenes() {
    let addr = start(config(temp_dir("landscape"))).await;
    let (mut a, _) = Client::connect(addr).await;
    let (mut b, welcome_b) = Client::connect(addr).await;
    a.set_three_cubes().await;
    let text = "put the red cube left of the blue cube";
    a.send(json!({ "type": "landscape", "id": 2, "text": text, "object": "r", "term": 0, "cells": 16 }))
        .await;
    let l = a.recv_for(2, &["landscape", "error"]).await;
    assert_eq!(l["type"], "landscape", "{l}");
    let energy: Vec<f64> = l["energy"]
        .as_array()
        .expect("energy")
        .iter()
        .map(|v| v.as_f64().expect("f"))
        .collect();
    assert_eq!(energy.len(), 256);
    // Low on the left (small y, low column), high on the right.
    assert!(energy[8 * 16] < energy[8 * 16 + 15]);
    assert!(l["grad"][8 * 16 + 15][1].as_f64().expect("g") > 0.0);
    // Moving the reference moves the landscape.
    let mut centers = vec![json!([0.5, 0.3]), json!([0.5, -0.4]), json!([0.5, -0.3])];
    a.send(json!({ "type": "landscape", "id": 3, "text": text, "object": "r", "term": null, "cells": 16, "centers": centers, "step": 5 })).await;
    let moved = a.recv_for(3, &["landscape", "error"]).await;
    assert_eq!(moved["step"], 5);
    assert_ne!(moved["energy"], l["energy"]);
    centers.pop();
    a.send(json!({ "type": "landscape", "id": 4, "text": text, "object": "r", "centers": centers }))
        .await;
    assert_eq!(a.recv_for(4, &["landscape", "error"]).await["type"], "error");
    a.send(json!({ "type": "landscape", "id": 5, "text": text, "object": "nobody" }))
        .await;
    assert_eq!(a.recv_for(5, &["landscape", "error"]).await["type"], "error");
    // Tab b still has the default scene: the red cube there is another object.
    b.send(json!({ "type": "parse", "id": 1, "text": "put the red cube left of the blue cube" }))
        .await;
    let parsed = b.recv_for(1, &["parsed"]).await;
    let default_red = welcome_b["scene"]["objects"]
        .as_array()
        .expect("objects")
        .iter()
        .find(|o| o["color"] == "red" && o["category"] == "cube")
        .map(|o| o["id"].clone())
        .expect("the default scene has a red cube");
    assert_eq!(parsed["phrases"][0]["ids"], json!([default_red]));
}

fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .expect("read dir")
        .map(|e| {
            let path = e.expect("entry").path();
            let name = path.file_name().expect("name").to_string_lossy().into_owned();
            (name, std::fs::read(&path).expect("read"))
        })
        .collect();
    files.sort();
    files
}

#[tokio::test]
async fn a_concept_is_taught_used_at_once_renamed_and_removed_and_a_cancelled_run_changes_nothing() {
    let dir = temp_dir("teach");
    let library = dir.join("library");
    let mut cfg = config(dir.clone());
    cfg.library_dir = Some(library.clone());
    let addr = start(cfg).await;
    let (mut client, welcome) = Client::connect(addr).await;
    let (mut other_tab, _) = Client::connect(addr).await;
    assert_eq!(welcome["teach"]["writable"], true, "{}", welcome["teach"]);
    assert_eq!(
        welcome["teach"]["examples"],
        json!([3, 20]),
        "the page learns the server's rule"
    );
    assert_eq!(
        welcome["scenes_folder"],
        dir.display().to_string(),
        "the page shows the scenes folder"
    );
    client.set_three_cubes().await;

    let examples = near_examples(1);
    client
        .send(json!({ "type": "train", "id": 2, "examples": examples, "steps": 30 }))
        .await;
    let started = client.recv_for(2, &["train_started", "error"]).await;
    assert_eq!(started["type"], "train_started", "{started}");
    assert_eq!(started["n_steps"], 30);
    let (mut last_step, mut saw_samples) = (0, false);
    let trained = loop {
        let msg = client.recv_for(2, &["train_progress", "trained", "error"]).await;
        if msg["type"] != "train_progress" {
            break msg;
        }
        let step = msg["step"].as_u64().expect("step");
        assert!(step > last_step, "progress moves forward");
        last_step = step;
        if let Some(sample) = msg["samples"].as_array().and_then(|s| s.first()) {
            saw_samples = true;
            assert_eq!(sample[0]["role"], "subject", "{sample}");
            assert_eq!(sample[1]["role"], "reference", "{sample}");
        }
    };
    assert_eq!(trained["type"], "trained", "{trained}");
    assert_eq!(last_step, 30);
    assert!(saw_samples, "the last report carries samples");
    assert_eq!(trained["concept"]["name"], "near");
    // Another tab's concept list follows.
    let told = other_tab.recv_for(0, &["concepts"]).await;
    assert!(concept_names(&told).contains(&json!("near")), "{told}");
    for file in ["near.card.json", "near.net", "near.examples.json", "left.card.json"] {
        assert!(library.join(file).is_file(), "{file}");
    }
    // Its words parse at once.
    client
        .send(json!({ "type": "parse", "id": 3, "text": "put the red cube close to the blue cube" }))
        .await;
    let parsed = client.recv_for(3, &["parsed"]).await;
    assert_eq!(parsed["terms"][0]["concept"], "near", "{parsed}");
    // Samples and a landscape of the new concept.
    client
        .send(json!({ "type": "concept_samples", "id": 4, "name": "near", "count": 3 }))
        .await;
    let samples = client.recv_for(4, &["concept_samples", "error"]).await;
    assert_eq!(samples["samples"].as_array().map(Vec::len), Some(3), "{samples}");
    client
        .send(
            json!({ "type": "concept_landscape", "id": 5, "name": "near", "scene": three_cubes(),
            "subjects": ["r"], "references": ["b"], "object": "r", "cells": 16 }),
        )
        .await;
    let landscape = client.recv_for(5, &["landscape", "error"]).await;
    assert_eq!(landscape["energy"].as_array().map(Vec::len), Some(256), "{landscape}");

    // A long run cancelled, and a run whose words clash: the library does not change.
    let before = snapshot(&library);
    let mut longer = examples.clone();
    longer["concept"] = json!("near2");
    longer["words"] = json!(["nearish"]);
    client
        .send(json!({ "type": "train", "id": 6, "examples": longer, "steps": 20000 }))
        .await;
    client.recv_for(6, &["train_progress"]).await;
    client.send(json!({ "type": "cancel_training" })).await;
    let ended = client.recv_for(6, &["cancelled", "trained", "error"]).await;
    assert_eq!(ended["type"], "cancelled", "{ended}");
    let mut clash = examples.clone();
    clash["concept"] = json!("near3");
    clash["words"] = json!(["left of"]);
    client
        .send(json!({ "type": "train", "id": 7, "examples": clash }))
        .await;
    let refused = client.recv_for(7, &["error", "train_started"]).await;
    assert_eq!(refused["type"], "error", "{refused}");
    assert!(
        refused["error"]["message"].as_str().unwrap_or("").contains("left of"),
        "{refused}"
    );
    // One rule for the number of examples: 3 to 20, for training and for saving alike.
    let mut two = examples.clone();
    two["concept"] = json!("near5");
    two["words"] = json!(["nearly5"]);
    two["examples"] = json!(examples["examples"].as_array().expect("examples")[..2]);
    for (id, kind) in [(11, "train"), (12, "save_examples")] {
        client.send(json!({ "type": kind, "id": id, "examples": two })).await;
        let refused = client.recv_for(id, &["error", "train_started", "examples_saved"]).await;
        assert_refused(&refused, "give 3 to 20");
    }
    // A run whose example set cannot be saved (a folder is in the way): all or nothing, so
    // neither its weights nor its card stay, and the loaded library does not have it.
    let mut blocked = examples.clone();
    blocked["concept"] = json!("near4");
    blocked["words"] = json!(["nearby4"]);
    let in_the_way = library.join("near4.examples.json");
    std::fs::create_dir_all(&in_the_way).expect("a folder in the way");
    client
        .send(json!({ "type": "train", "id": 13, "examples": blocked, "steps": 10 }))
        .await;
    let failed = client.recv_for(13, &["trained", "error"]).await;
    assert_eq!(failed["type"], "error", "{failed}");
    std::fs::remove_dir(&in_the_way).expect("the folder is still there");
    assert_eq!(snapshot(&library), before, "the library is exactly as it was");
    client.send(json!({ "type": "list_concepts", "id": 14 })).await;
    let listed = client.recv_for(14, &["concepts"]).await;
    assert!(!concept_names(&listed).contains(&json!("near4")), "{listed}");

    // Rename, then remove.
    client
        .send(json!({ "type": "rename_concept", "id": 8, "name": "near", "new_name": "close", "words": ["close by"] }))
        .await;
    let renamed = client.recv_for(8, &["concepts", "error"]).await;
    let names = concept_names(&renamed);
    assert!(
        names.contains(&json!("close")) && !names.contains(&json!("near")),
        "{renamed}"
    );
    client
        .send(json!({ "type": "remove_concept", "id": 9, "name": "close" }))
        .await;
    let removed = client.recv_for(9, &["concepts", "error"]).await;
    assert!(!concept_names(&removed).contains(&json!("close")), "{removed}");
    client
        .send(json!({ "type": "remove_concept", "id": 10, "name": "close" }))
        .await;
    assert_eq!(client.recv_for(10, &["concepts", "error"]).await["type"], "error");
    std::fs::remove_dir_all(&dir).ok();
}
