//! Executing from the workbench over its WebSocket: the server carries out the plan it made (the
//! page names no pose, joint, limit or address), streams paced frames with the arm's links, a
//! report per action and the executed scene judged term by term; Cancel stops the arm where it is.

use serde_json::{Value, json};

use crate::server::{Client, assert_refused, config, start, temp_dir};

const TEXT: &str = "put the red cube left of the blue cube";

/// Plans `TEXT` on the three cubes (request 2) and returns `plan_done`.
async fn plan(client: &mut Client) -> Value {
    client.set_three_cubes().await;
    let settings = json!({ "steps": 60, "chains": 3, "noise": 0.005, "step_size": 0.03, "seed": 3 });
    client
        .send(json!({ "type": "plan", "id": 2, "text": TEXT, "settings": settings }))
        .await;
    let done = client.recv_for(2, &["plan_done", "error"]).await;
    assert_eq!(done["type"], "plan_done", "{done}");
    done
}

/// Every message of request `id` until one of `ends`: (the messages before it, the last one).
async fn until(client: &mut Client, id: u64, ends: &[&str]) -> (Vec<Value>, Value) {
    let mut seen = Vec::new();
    loop {
        let msg = client.recv().await;
        if msg["id"].as_u64() != Some(id) {
            continue;
        }
        if ends.iter().any(|k| msg["type"] == *k) {
            return (seen, msg);
        }
        seen.push(msg);
    }
}

/// A tab on a server of its own that planned `TEXT` (request 2) and executes it (request 3) at a
/// quarter speed, so the run lasts long enough to be stopped in the middle.
async fn running_slowly(name: &str) -> Client {
    let addr = start(config(temp_dir(name))).await;
    let (mut client, _) = Client::connect(addr).await;
    plan(&mut client).await;
    client
        .send(json!({ "type": "execute", "id": 3, "settings": { "speed": 0.25 } }))
        .await;
    client
}

fn of_type<'a>(messages: &'a [Value], kind: &str) -> Vec<&'a Value> {
    messages.iter().filter(|m| m["type"] == kind).collect()
}

#[tokio::test]
async fn the_plan_is_executed_frames_and_badges_stream_and_the_terms_are_judged_on_the_result() {
    let addr = start(config(temp_dir("execute"))).await;
    let (mut client, welcome) = Client::connect(addr).await;
    let robot = &welcome["robot"];
    assert_eq!(robot["home_links"].as_array().map(Vec::len), Some(9), "{robot}");
    assert_eq!(robot["camera"]["width"], 640);

    // Nothing to execute before a plan.
    client.send(json!({ "type": "execute", "id": 3 })).await;
    let refused = client.recv_for(3, &["error"]).await;
    assert!(
        refused["error"]["message"].as_str().unwrap_or("").contains("plan"),
        "{refused}"
    );

    let planned = plan(&mut client).await;
    client
        .send(json!({ "type": "execute", "id": 4, "settings": { "loop": "closed", "speed": 8.0 } }))
        .await;
    let (messages, executed) = until(&mut client, 4, &["executed", "error", "cancelled"]).await;
    assert_eq!(executed["type"], "executed", "{executed}");
    let started = of_type(&messages, "execute_started");
    assert_eq!(started.len(), 1);
    assert_eq!(started[0]["plan_id"], 2, "it names the plan it carries out");
    assert_eq!(executed["plan_id"], 2);
    assert_eq!(
        started[0]["actions"], planned["plan"]["actions"],
        "it carries out the plan it made"
    );
    assert_eq!(started[0]["settings"]["loop"], "closed");

    let frames = of_type(&messages, "sim_frame");
    assert!(frames.len() > 10, "{} frames", frames.len());
    assert_eq!(executed["n_frames"], frames.len());
    let times: Vec<f64> = frames.iter().map(|f| f["sim_s"].as_f64().unwrap()).collect();
    assert!(
        times.windows(2).all(|w| w[1] > w[0]),
        "frames come in simulated-time order"
    );
    let interval = started[0]["frame_interval_sim_s"].as_f64().unwrap();
    assert!(
        (interval - 8.0 / 30.0).abs() < 0.01,
        "8× speed: 30 frames a wall second, {interval} s apart"
    );
    for f in &frames {
        assert_eq!(f["links"].as_array().map(Vec::len), Some(9), "{f}");
        assert_eq!(f["objects"].as_array().map(Vec::len), Some(3), "{f}");
    }
    assert!(
        frames.iter().any(|f| f["suction_on"] == true),
        "the cup held the cube at some point"
    );

    // One badge per action, as the final report has them.
    let badges: Vec<Value> = of_type(&messages, "action_done")
        .iter()
        .map(|m| m["report"].clone())
        .collect();
    let actions = executed["execution"]["actions"].as_array().unwrap();
    assert_eq!(&badges, actions);
    assert_eq!(actions[0]["outcome"], "placed", "{executed}");
    assert_eq!(executed["execution"]["backend"], "sim");
    assert_eq!(executed["execution"]["loop"], "closed");

    // The cube is where the plan wanted it, and the plan's term still holds there.
    let goal_r = &planned["plan"]["goal"]["objects"][0]["position"];
    let final_r = executed["execution"]["final"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["id"] == "r")
        .unwrap();
    let off = (final_r["position"][0].as_f64().unwrap() - goal_r[0].as_f64().unwrap())
        .hypot(final_r["position"][1].as_f64().unwrap() - goal_r[1].as_f64().unwrap());
    assert!(off < 0.01, "{off} m from its goal");
    let terms = executed["terms"].as_array().unwrap();
    assert_eq!(terms.len(), 1);
    assert_eq!(terms[0]["concept"], "left");
    assert_eq!(terms[0]["holds"], true, "{terms:?}");
    assert_eq!(terms[0]["held_on_plan"], true);

    // The `.rrd` button records the execution with its plan.
    #[cfg(feature = "rerun")]
    {
        client.send(json!({ "type": "record_execution", "id": 40 })).await;
        let recording = client.recv_for(40, &["recording", "error"]).await;
        assert_eq!(recording["type"], "recording", "{recording}");
        let rrd = recording["rrd_base64"].as_str().unwrap();
        // A Rerun file starts with "RRF2"; its first three bytes are four base64 characters.
        assert!(
            rrd.starts_with(&srem::files::base64(b"RRF")) && rrd.len() > 1000,
            "{}",
            &rrd[..16]
        );
    }

    // What the cameras see of the scene, perceived: the three cubes, boxed on the image.
    for camera in ["heightmap", "top"] {
        client.send(json!({ "type": "look", "id": 41, "camera": camera })).await;
        let seen = client.recv_for(41, &["seen", "error"]).await;
        assert_eq!(seen["type"], "seen", "{seen}");
        let perceived = seen["perceived"]["objects"].as_array().unwrap();
        assert_eq!(perceived.len(), 3, "{camera}: {perceived:?}");
        assert!(
            perceived.iter().all(|o| o["category"] == "cube"),
            "{camera}: {perceived:?}"
        );
        // Matched to the tab's scene (the three cubes r, g, b): each keeps its id, none is unmatched.
        let matching = &seen["matching"];
        let mut ids: Vec<&str> = matching["scene"]["objects"]
            .as_array()
            .unwrap()
            .iter()
            .map(|o| o["id"].as_str().unwrap())
            .collect();
        ids.sort_unstable();
        assert_eq!(ids, ["b", "g", "r"], "{camera}: {matching}");
        assert_eq!(
            matching["matched"].as_array().map(Vec::len),
            Some(3),
            "{camera}: {matching}"
        );
        assert_eq!((&matching["not_seen"], &matching["added"]), (&json!([]), &json!([])));
        let (w, h) = (seen["width"].as_f64().unwrap(), seen["height"].as_f64().unwrap());
        for corners in seen["boxes_px"].as_array().unwrap() {
            for c in corners.as_array().unwrap() {
                let (u, v) = (c[0].as_f64().unwrap(), c[1].as_f64().unwrap());
                assert!(
                    (0.0..w).contains(&u) && (0.0..h).contains(&v),
                    "{camera}: corner {c} off the image"
                );
            }
        }
    }
    client
        .send(json!({ "type": "look", "id": 42, "camera": "sideways" }))
        .await;
    let refused = client.recv_for(42, &["error"]).await;
    assert!(
        refused["error"]["message"].as_str().unwrap_or("").contains("sideways"),
        "{refused}"
    );

    // The executed scene is a version-1 scene the tab can take.
    let scene = executed["execution"]["scene"].clone();
    client
        .send(json!({ "type": "set_scene", "id": 5, "scene": scene }))
        .await;
    client.recv_for(5, &["scene"]).await;
    // A new scene has no plan: executing again is refused until it is planned.
    client.send(json!({ "type": "execute", "id": 6 })).await;
    let again = client.recv_for(6, &["error"]).await;
    assert!(
        again["error"]["message"].as_str().unwrap_or("").contains("plan"),
        "{again}"
    );
}

#[tokio::test]
async fn cancel_stops_the_arm_and_nothing_more_is_sent() {
    let mut client = running_slowly("execute-cancel").await;
    let mut n_frames = 0;
    while n_frames < 5 {
        let msg = client.recv_for(3, &["sim_frame", "executed", "error"]).await;
        assert_eq!(msg["type"], "sim_frame", "{msg}");
        n_frames += 1;
    }
    client.send(json!({ "type": "cancel" })).await;
    let (_, ended) = until(&mut client, 3, &["cancelled", "executed", "error"]).await;
    assert_eq!(ended["type"], "cancelled", "{ended}");
    // After `cancelled`, the execution sends nothing: a parse round-trip comes back with nothing of
    // request 3 before it.
    client.send(json!({ "type": "parse", "id": 4, "text": TEXT })).await;
    loop {
        let msg = client.recv().await;
        assert_ne!(
            msg["id"], 3,
            "a message of the cancelled execution came after `cancelled`: {msg}"
        );
        if msg["id"] == 4 {
            break;
        }
    }
}

#[tokio::test]
async fn a_run_belongs_to_its_plan_a_new_plan_cancels_it_and_each_run_names_its_plan() {
    // Plan A (request 2) runs slowly; plan B (request 4) is asked while it runs.
    let mut client = running_slowly("execute-two-plans").await;
    let started = client.recv_for(3, &["execute_started", "error"]).await;
    assert_eq!(
        started["plan_id"], 2,
        "the run names the plan it carries out: {started}"
    );
    client.recv_for(3, &["sim_frame"]).await;
    let settings = json!({ "steps": 60, "chains": 3, "noise": 0.005, "step_size": 0.03, "seed": 3 });
    let text_b = "put the blue cube left of the green cube";
    client
        .send(json!({ "type": "plan", "id": 4, "text": text_b, "settings": settings }))
        .await;
    // A's run ends `cancelled` (never `executed`, which would be judged after B was planned), and B is planned.
    let (run_end, plan_end) = client
        .ends_of(
            (3, &["cancelled", "executed", "error"]),
            (4, &["plan_done", "error", "cancelled"]),
        )
        .await;
    assert_eq!(
        run_end["type"], "cancelled",
        "a new plan cancels the run of the plan before: {run_end}"
    );
    assert_eq!(plan_end["type"], "plan_done", "{plan_end}");

    // The page may name the plan it means: plan A is no longer the tab's plan.
    client.send(json!({ "type": "execute", "id": 5, "plan_id": 2 })).await;
    let refused = client.recv_for(5, &["error", "execute_started"]).await;
    assert_refused(&refused, "plan_id: 2");
    // Plan B's run names B and is judged by B's term.
    client
        .send(json!({ "type": "execute", "id": 6, "plan_id": 4, "settings": { "speed": 8.0 } }))
        .await;
    let (messages, executed) = until(&mut client, 6, &["executed", "error", "cancelled"]).await;
    assert_eq!(executed["type"], "executed", "{executed}");
    assert_eq!(of_type(&messages, "execute_started")[0]["plan_id"], 4);
    assert_eq!(executed["plan_id"], 4);
    let concepts: Vec<&Value> = executed["terms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| &t["concept"])
        .collect();
    assert_eq!(concepts, [&json!("left")], "{executed}");
    assert_eq!(
        plan_end["plan"]["actions"][0]["pick"], "b",
        "plan B moves the blue cube: {plan_end}"
    );
    assert_eq!(
        executed["execution"]["actions"][0]["pick"], "b",
        "the run is B's: {executed}"
    );
}

#[tokio::test]
async fn the_page_names_no_pose_limit_or_address_and_bad_settings_are_refused_by_field() {
    let addr = start(config(temp_dir("execute-refuse"))).await;
    let (mut client, _) = Client::connect(addr).await;
    plan(&mut client).await;
    let cases = [
        (json!({ "speed": 100.0 }), "settings.speed"),
        (json!({ "speed": 0.0 }), "settings.speed"),
        (json!({ "done_iou": 2.0 }), "settings.done_iou"),
        (json!({ "max_retry_rounds": 9 }), "settings.max_retry_rounds"),
        (json!({ "loop": "sideways" }), "sideways"),
        (json!({ "joints": [0, 0, 0, 0, 0, 0] }), "joints"),
        (json!({ "target": [0.5, 0.0, 0.1] }), "target"),
        (json!({ "host": "10.0.0.2", "port": 30002 }), "host"),
        (json!({ "max_tool_speed_m_s": 5.0 }), "max_tool_speed_m_s"),
    ];
    for (k, (settings, named)) in cases.into_iter().enumerate() {
        let id = 10 + k as u64;
        client
            .send(json!({ "type": "execute", "id": id, "settings": settings }))
            .await;
        let reply = client.recv_for(id, &["error", "execute_started"]).await;
        assert_eq!(reply["type"], "error", "{settings} was accepted");
        let message = reply["error"]["message"].as_str().unwrap_or("");
        assert!(message.contains(named), "{settings}: {message}");
    }
    // Nor beside the settings.
    for (k, extra) in [
        json!({ "pose": [0.5, 0.0, 0.3] }),
        json!({ "url": "ws://10.0.0.2:9090" }),
    ]
    .into_iter()
    .enumerate()
    {
        let id = 30 + k as u64;
        let mut request = json!({ "type": "execute", "id": id });
        for (key, value) in extra.as_object().unwrap() {
            request[key] = value.clone();
        }
        client.send(request.clone()).await;
        let reply = client.recv_for(id, &["error", "execute_started"]).await;
        assert_eq!(reply["type"], "error", "{request} was accepted");
        assert_eq!(reply["error"]["kind"], "protocol", "{reply}");
    }
}
