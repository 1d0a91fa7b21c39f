//! The server under hostile pages, big requests and many tabs: the `Origin` check and the token,
//! the caps (each refusal naming its limit), the job slots shared by every tab (a plan never waiting
//! for an execution's slot), prompt
//! cancellation when a tab closes, and scenes saved whole when tabs save at once.

use std::sync::Arc;
use std::time::{Duration, Instant};

use serde_json::{Value, json};
use srem::serve::guard;
use srem::serve::state::ServeConfig;
use srem::serve::stress::grid_of_cubes;
use srem_plan::{BoxPair, Concept, ConceptEnergy, ConceptKind, Library, RelationEnergy};
use tokio::io::{AsyncReadExt as _, AsyncWriteExt as _};
use tokio_tungstenite::tungstenite::client::IntoClientRequest as _;

use crate::energies::card;
use crate::server::{Client, config, near_examples, start, temp_dir};

/// Status of a WebSocket upgrade to `url` with these extra headers: 101 when it went through.
async fn upgrade_status(url: &str, headers: &[(&'static str, &str)]) -> u16 {
    let mut request = url.into_client_request().expect("request");
    for (k, v) in headers {
        request.headers_mut().insert(*k, v.parse().expect("header"));
    }
    match tokio_tungstenite::connect_async(request).await {
        Ok((_, response)) => response.status().as_u16(),
        Err(tokio_tungstenite::tungstenite::Error::Http(response)) => response.status().as_u16(),
        Err(err) => panic!("unexpected failure: {err}"),
    }
}

/// A raw HTTP/1.1 request over loopback: the status and the body.
async fn http(addr: std::net::SocketAddr, head: &str) -> (u16, String) {
    let mut stream = tokio::net::TcpStream::connect(addr).await.expect("connect");
    stream
        .write_all(format!("{head}\r\nHost: {addr}\r\nConnection: close\r\n\r\n").as_bytes())
        .await
        .expect("write");
    let mut text = String::new();
    tokio::time::timeout(Duration::from_secs(30), stream.read_to_string(&mut text))
        .await
        .expect("an answer within 30 s")
        .expect("read");
    let status = text
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .expect("a status line");
    let body = text.split_once("\r\n\r\n").map_or("", |(_, b)| b).to_string();
    (status, body)
}

/// The job counts of `/api/health`.
async fn jobs(addr: std::net::SocketAddr) -> Value {
    let (status, body) = http(addr, "GET /api/health HTTP/1.1").await;
    assert_eq!(status, 200, "{body}");
    serde_json::from_str::<Value>(&body).expect("json")["jobs"].clone()
}

/// Polls `/api/health` until `done(jobs)` holds; the time it took, or `None` after `limit`.
async fn wait_for_jobs(addr: std::net::SocketAddr, limit: Duration, done: impl Fn(&Value) -> bool) -> Option<Duration> {
    let t0 = Instant::now();
    while t0.elapsed() < limit {
        if done(&jobs(addr).await) {
            return Some(t0.elapsed());
        }
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    None
}

#[tokio::test]
async fn an_upgrade_from_another_site_is_refused_and_one_from_the_page_succeeds() {
    let addr = start(config(temp_dir("origin"))).await;
    let url = format!("ws://{addr}/ws");
    assert_eq!(upgrade_status(&url, &[("origin", "http://evil.example")]).await, 403);
    assert_eq!(
        upgrade_status(&url, &[("origin", &format!("http://{addr}"))]).await,
        101
    );
    let localhost = format!("http://localhost:{}", addr.port());
    assert_eq!(upgrade_status(&url, &[("origin", &localhost)]).await, 101);
    // A program on this machine sends no Origin.
    assert_eq!(upgrade_status(&url, &[]).await, 101);
    // Any request that could change something is checked too.
    let (status, _) = http(
        addr,
        "POST /api/health HTTP/1.1\r\nOrigin: http://evil.example\r\nContent-Length: 0",
    )
    .await;
    assert_eq!(status, 403);
    // The page itself is served to anyone (it holds nothing secret).
    assert_eq!(http(addr, "GET / HTTP/1.1\r\nOrigin: http://evil.example").await.0, 200);

    // --allow-origin adds origins; a token is needed on the socket and the API once set.
    let mut cfg = config(temp_dir("token"));
    cfg.access = guard::Access {
        token: Some("s3cret-token".into()),
        allowed_origins: vec!["http://tablet.lan:8080".into()],
    };
    let addr = start(cfg).await;
    let url = format!("ws://{addr}/ws");
    let tablet = [("origin", "http://tablet.lan:8080")];
    assert_eq!(upgrade_status(&url, &tablet).await, 403, "no token");
    assert_eq!(upgrade_status(&format!("{url}?token=wrong-token1"), &tablet).await, 403);
    assert_eq!(upgrade_status(&format!("{url}?token=s3cret-token"), &tablet).await, 101);
    assert_eq!(http(addr, "GET /api/health HTTP/1.1").await.0, 403);
    assert_eq!(http(addr, "GET /api/health?token=s3cret-token HTTP/1.1").await.0, 200);
}

/// The test server's config with a library folder of its own, both named after `tag`.
fn config_with_library(tag: &str) -> ServeConfig {
    let mut cfg = config(temp_dir(tag));
    cfg.library_dir = Some(temp_dir(&format!("{tag}-library")));
    cfg
}

fn message(reply: &Value) -> &str {
    reply["error"]["message"].as_str().unwrap_or_default()
}

#[tokio::test]
async fn requests_over_the_caps_get_errors_naming_the_limit() {
    let addr = start(config_with_library("caps")).await;
    let (mut client, _) = Client::connect(addr).await;

    // 10,000 objects are over the message size; 65 are over the scene cap, by set or by save.
    client
        .send(json!({ "type": "set_scene", "id": 1, "scene": grid_of_cubes(10_000) }))
        .await;
    let reply = client.recv().await;
    assert!(message(&reply).contains("over the limit of 1048576 bytes"), "{reply}");
    client
        .send(json!({ "type": "set_scene", "id": 2, "scene": grid_of_cubes(65) }))
        .await;
    let reply = client.recv_for(2, &["error", "scene"]).await;
    assert!(
        message(&reply).contains("65 is over the limit of 64 (MAX_SCENE_OBJECTS)"),
        "{reply}"
    );
    // The page's words beside the machine form.
    assert_eq!(
        reply["error"]["human"], "The scene has 65 objects; a scene can have at most 64",
        "{reply}"
    );
    client
        .send(json!({ "type": "save_scene", "id": 3, "name": "big", "scene": grid_of_cubes(65) }))
        .await;
    let reply = client.recv_for(3, &["error", "saved"]).await;
    assert!(message(&reply).contains("MAX_SCENE_OBJECTS"), "{reply}");

    // A shape of 59 members is over the sampler's member cap (its attention is quadratic).
    client
        .send(json!({ "type": "set_scene", "id": 4, "scene": grid_of_cubes(60) }))
        .await;
    assert_eq!(client.recv_for(4, &["error", "scene"]).await["type"], "scene");
    let big = json!({ "steps": 2000, "chains": 64, "noise": 0.005, "step_size": 0.03, "seed": 1 });
    client
        .send(json!({ "type": "plan", "id": 5, "text": "arrange the green cubes in a cluster", "settings": big }))
        .await;
    let reply = client.recv_for(5, &["error", "plan_started"]).await;
    assert!(message(&reply).contains("MAX_MOVABLE_OBJECTS"), "{reply}");
    assert_eq!(
        reply["error"]["human"], "This plan would move 58 objects; one plan can move at most 32",
        "{reply}"
    );
    // A landscape of that shape is refused too.
    client
        .send(json!({ "type": "landscape", "id": 6, "text": "arrange the green cubes in a cluster", "object": "g2" }))
        .await;
    let reply = client.recv_for(6, &["error", "landscape"]).await;
    assert!(message(&reply).contains("over the limit"), "{reply}");

    // `steps: 2000, chains: 64` on the 60-object scene, one cube moved: within the trajectory cap; it runs.
    client
        .send(json!({ "type": "plan", "id": 7, "text": "put the red cube left of the blue cube", "settings": big }))
        .await;
    let done = loop {
        let msg = client.recv_for(7, &["frames", "plan_done", "error"]).await;
        if msg["type"] != "frames" {
            break msg;
        }
    };
    assert_eq!(done["type"], "plan_done", "{done}");
    assert_eq!(done["n_frames"], 2000);

    // Example sets: too many members in a shape example, too many steps.
    let member_ids: Vec<String> = (2..15).map(|i| format!("g{i}")).collect();
    let scene = grid_of_cubes(15);
    let example = json!({ "scene": scene, "members": member_ids });
    let set = json!({ "version": 1, "concept": "blob", "kind": "shape", "words": ["blob"], "examples": [example, example, example] });
    client.send(json!({ "type": "train", "id": 8, "examples": set })).await;
    let reply = client.recv_for(8, &["error", "train_started", "queued"]).await;
    assert!(
        message(&reply).contains("13 is over the limit of 12 (MAX_EXAMPLE_MEMBERS)"),
        "{reply}"
    );
    let near = near_examples(1);
    client
        .send(json!({ "type": "train", "id": 9, "examples": near, "steps": 20_001 }))
        .await;
    let reply = client.recv_for(9, &["error", "train_started", "queued"]).await;
    assert!(message(&reply).contains("MAX_TRAIN_STEPS"), "{reply}");
    // Still up.
    client.send(json!({ "type": "list_scenes", "id": 10 })).await;
    assert_eq!(client.recv_for(10, &["scenes"]).await["type"], "scenes");
}

#[tokio::test]
async fn fifty_tabs_each_plan_and_get_their_answer() {
    let addr = start(config(temp_dir("fifty"))).await;
    let mut tabs = Vec::new();
    for k in 0..50u64 {
        tabs.push(tokio::spawn(async move {
            let (mut client, _) = Client::connect(addr).await;
            client.set_three_cubes().await;
            let settings = json!({ "steps": 40, "chains": 4, "noise": 0.005, "step_size": 0.03, "seed": k });
            client
                .send(json!({ "type": "plan", "id": 2, "text": "put the red cube left of the blue cube", "settings": settings }))
                .await;
            let mut n_frames = 0;
            loop {
                let msg = client.recv_for(2, &["frames", "plan_done", "error", "cancelled"]).await;
                match msg["type"].as_str() {
                    Some("frames") => n_frames += msg["frames"].as_array().map_or(0, Vec::len),
                    _ => return (msg, n_frames),
                }
            }
        }));
    }
    for tab in tabs {
        let (done, n_frames) = tab.await.expect("tab");
        assert_eq!(done["type"], "plan_done", "{done}");
        assert_eq!(n_frames, 40);
    }
    let idle = wait_for_jobs(addr, Duration::from_secs(10), |j| j["plans_running"] == 0).await;
    assert!(idle.is_some(), "every slot is free again");
}

#[tokio::test]
async fn two_tabs_training_at_once_queue_and_a_closed_tab_leaves_the_queue() {
    let addr = start(config_with_library("train-queue")).await;
    let (mut a, _) = Client::connect(addr).await;
    let (mut b, _) = Client::connect(addr).await;
    let (mut c, _) = Client::connect(addr).await;
    let set = near_examples(2);
    let named = |name: &str, word: &str| {
        let mut s = set.clone();
        s["concept"] = json!(name);
        s["words"] = json!([word]);
        s
    };
    a.send(json!({ "type": "train", "id": 1, "examples": named("near", "close to"), "steps": 300 }))
        .await;
    assert_eq!(
        a.recv_for(1, &["train_started", "queued", "error"]).await["type"],
        "train_started"
    );
    b.send(json!({ "type": "train", "id": 1, "examples": named("nigh", "nigh"), "steps": 20 }))
        .await;
    let queued = b.recv_for(1, &["train_started", "queued", "error"]).await;
    assert_eq!(
        (queued["type"].as_str(), queued["position"].as_u64()),
        (Some("queued"), Some(1)),
        "{queued}"
    );
    c.send(json!({ "type": "train", "id": 1, "examples": named("beside", "alongside"), "steps": 20 }))
        .await;
    let queued = c.recv_for(1, &["train_started", "queued", "error"]).await;
    assert_eq!(queued["position"], 2, "{queued}");
    let j = jobs(addr).await;
    assert_eq!(
        (j["trainings_running"].as_u64(), j["trainings_queued"].as_u64()),
        (Some(1), Some(2)),
        "{j}"
    );
    // The third tab closes: its queued training goes with it.
    c.socket.close(None).await.expect("close");
    let left = wait_for_jobs(addr, Duration::from_secs(10), |j| j["trainings_queued"] == 1).await;
    assert!(left.is_some(), "a closed tab's queued training leaves the queue");
    // The first finishes, then the second runs.
    assert_eq!(a.recv_for(1, &["trained", "error"]).await["type"], "trained");
    assert_eq!(
        b.recv_for(1, &["train_started", "error"]).await["type"],
        "train_started"
    );
    assert_eq!(b.recv_for(1, &["trained", "error"]).await["type"], "trained");
}

/// A relation energy that takes `delay` per pair, standing in for a large network.
struct SlowLeftOf {
    delay: Duration,
}

impl RelationEnergy for SlowLeftOf {
    fn energy_and_grad(&self, pairs: &[BoxPair], energy: &mut [f32], gs: &mut [[f32; 2]], gr: &mut [[f32; 2]]) {
        let until = Instant::now() + self.delay * pairs.len() as u32;
        while Instant::now() < until {
            std::hint::spin_loop();
        }
        for (k, p) in pairs.iter().enumerate() {
            let gap = p.subject_center[1] - p.reference_center[1] + 0.05;
            energy[k] = gap.max(0.0);
            gs[k] = [0.0, if gap > 0.0 { 1.0 } else { 0.0 }];
            gr[k] = [0.0, -gs[k][1]];
        }
    }
}

fn slow_config(tag: &str) -> ServeConfig {
    let card = card("left", ConceptKind::Relation, &["left of"], -1.0);
    let energy = ConceptEnergy::Relation(Arc::new(SlowLeftOf {
        delay: Duration::from_micros(200),
    }));
    let library = Library::new(vec![Concept {
        card,
        energy: Some(energy),
    }])
    .expect("library");
    ServeConfig::new(library, temp_dir(tag)).expect("config")
}

#[tokio::test]
async fn a_tab_that_closes_mid_plan_frees_its_core_at_once() {
    let addr = start(slow_config("close-mid-plan")).await;
    let (mut client, _) = Client::connect(addr).await;
    client.set_three_cubes().await;
    // 64 chains × 200 µs: a step takes about 13 ms, the plan about 26 s.
    let long = json!({ "steps": 2000, "chains": 64, "noise": 0.005, "step_size": 0.03, "seed": 1 });
    client
        .send(json!({ "type": "plan", "id": 2, "text": "put the red cube left of the blue cube", "settings": long }))
        .await;
    client.recv_for(2, &["plan_started"]).await;
    let running = wait_for_jobs(addr, Duration::from_secs(10), |j| j["plans_running"] == 1).await;
    assert!(running.is_some(), "the plan runs");
    tokio::time::sleep(Duration::from_millis(200)).await;
    assert_eq!(jobs(addr).await["plans_running"], 1, "still running");
    client.socket.close(None).await.expect("close");
    drop(client);
    // Measured in `srem bench serve`; here with generous slack for a loaded machine.
    let freed = wait_for_jobs(addr, Duration::from_secs(5), |j| j["plans_running"] == 0).await;
    assert!(freed.is_some(), "the closed tab's plan stopped");
}

#[tokio::test]
async fn one_scene_saved_from_eight_tabs_at_once_is_one_whole_version() {
    let dir = temp_dir("eight-saves");
    let addr = start(config(dir.clone())).await;
    let versions: Vec<Value> = (0..8)
        .map(|k| {
            let mut scene = grid_of_cubes(60);
            scene["objects"][0]["position"][0] = json!(0.3 + 0.01 * k as f64);
            scene
        })
        .collect();
    let mut tabs = Vec::new();
    for scene in versions.clone() {
        tabs.push(tokio::spawn(async move {
            let (mut client, _) = Client::connect(addr).await;
            for round in 0..5 {
                client
                    .send(json!({ "type": "save_scene", "id": round, "name": "shared", "scene": scene, "overwrite": true }))
                    .await;
                let reply = client.recv_for(round, &["saved", "error"]).await;
                assert_eq!(reply["type"], "saved", "{reply}");
            }
        }));
    }
    for tab in tabs {
        tab.await.expect("tab");
    }
    let (mut client, _) = Client::connect(addr).await;
    client
        .send(json!({ "type": "open_scene", "id": 1, "name": "shared" }))
        .await;
    let opened = client.recv_for(1, &["scene", "error"]).await;
    assert_eq!(opened["type"], "scene", "{opened}");
    assert!(versions.contains(&opened["scene"]), "one whole version");
    let names: Vec<String> = std::fs::read_dir(&dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["shared.scene.json"], "no temporary file is left");
}

#[tokio::test]
async fn a_plan_runs_while_an_execution_holds_its_slot_on_a_one_core_server() {
    // One core: before plans and executions had slots of their own, the second tab's plan waited
    // for the first tab's execution to end.
    let mut cfg = config(temp_dir("plan-beside-execution"));
    cfg.plan_slots = 1;
    let addr = start(cfg).await;
    let (mut a, _) = Client::connect(addr).await;
    let (mut b, _) = Client::connect(addr).await;
    let small = json!({ "steps": 60, "chains": 3, "noise": 0.005, "step_size": 0.03, "seed": 3 });
    let text = "put the red cube left of the blue cube";
    a.set_three_cubes().await;
    a.send(json!({ "type": "plan", "id": 2, "text": text, "settings": small }))
        .await;
    assert_eq!(a.recv_for(2, &["plan_done", "error"]).await["type"], "plan_done");
    // A quarter speed: the execution lasts many seconds.
    a.send(json!({ "type": "execute", "id": 3, "settings": { "speed": 0.25 } }))
        .await;
    assert_eq!(
        a.recv_for(3, &["execute_started", "error"]).await["type"],
        "execute_started"
    );
    let running = wait_for_jobs(addr, Duration::from_secs(10), |j| j["executions_running"] == 1).await;
    assert!(running.is_some(), "the execution holds its slot");

    b.set_three_cubes().await;
    b.send(json!({ "type": "plan", "id": 2, "text": text, "settings": small }))
        .await;
    let done = b.recv_for(2, &["plan_done", "error", "cancelled"]).await;
    assert_eq!(done["type"], "plan_done", "{done}");
    let j = jobs(addr).await;
    assert_eq!(
        j["executions_running"], 1,
        "the plan finished while the execution still ran: {j}"
    );
    assert_eq!(j["plans_queued"], 0, "{j}");
    a.send(json!({ "type": "cancel", "id": 4 })).await;
    assert_eq!(
        a.recv_for(3, &["cancelled", "executed", "error"]).await["type"],
        "cancelled"
    );
}
