//! The workbench's Arm panel over its WebSocket, against the loopback fake UR controller
//! (`srem serve --arm fake`): preview (nothing moves), arm with the cell confirmed clear, one step,
//! Stop; a second tab cannot arm; a scene change voids the preview; nothing the page sends may
//! name a host, a port, a limit or a pose.

use serde_json::{Value, json};
use srem::serve::arm::ArmHub;

use crate::server::{Client, config, start, temp_dir, three_cubes};

async fn start_with_fake_arm(tag: &str) -> std::net::SocketAddr {
    let mut cfg = config(temp_dir(tag));
    let scene = srem_core::Scene::from_value(&three_cubes(), "").unwrap();
    cfg.arm = Some(ArmHub::start("fake", &scene).await.unwrap());
    start(cfg).await
}

async fn plan(client: &mut Client) {
    client.set_three_cubes().await;
    let settings = json!({ "steps": 60, "chains": 3, "noise": 0.005, "step_size": 0.03, "seed": 3 });
    client
        .send(
            json!({ "type": "plan", "id": 2, "text": "put the red cube left of the blue cube", "settings": settings }),
        )
        .await;
    let done = client.recv_for(2, &["plan_done", "error"]).await;
    assert_eq!(done["type"], "plan_done", "{done}");
}

async fn reply(client: &mut Client, request: Value, kinds: &[&str]) -> Value {
    let id = request["id"].as_u64().unwrap();
    client.send(request).await;
    let mut kinds = kinds.to_vec();
    kinds.push("error");
    client.recv_for(id, &kinds).await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn preview_arm_one_step_and_stop_against_the_fake_and_a_second_tab_cannot_arm() {
    let addr = start_with_fake_arm("arm").await;
    let (mut a, welcome) = Client::connect(addr).await;
    assert_eq!(welcome["arm"]["kind"], "fake");
    let (mut b, _) = Client::connect(addr).await;

    let early = reply(&mut a, json!({ "type": "arm_preview", "id": 3 }), &["arm_preview"]).await;
    assert_eq!(early["type"], "error", "a preview needs a plan: {early}");
    plan(&mut a).await;
    let preview = reply(&mut a, json!({ "type": "arm_preview", "id": 4 }), &["arm_preview"]).await;
    assert_eq!(preview["type"], "arm_preview", "{preview}");
    let programs = preview["preview"]["programs"].as_array().unwrap();
    assert_eq!(programs.len(), 2, "one program for the pick-and-place, one home");
    assert!(
        programs[0]["script"].as_str().unwrap().contains("movel("),
        "{}",
        programs[0]["script"]
    );
    assert!(programs[0]["path_table_m"].as_array().unwrap().len() > 2);
    let digest = preview["preview"]["digest"].as_str().unwrap().to_string();

    let unconfirmed = json!({ "type": "arm_enable", "id": 5, "digest": digest, "cell_clear": false });
    let refused = reply(&mut a, unconfirmed, &["arm_armed"]).await;
    assert_eq!(
        refused["type"], "error",
        "armed without the cell confirmed clear: {refused}"
    );
    let armed = reply(
        &mut a,
        json!({ "type": "arm_enable", "id": 6, "digest": digest, "cell_clear": true }),
        &["arm_armed"],
    )
    .await;
    assert_eq!(armed["type"], "arm_armed", "{armed}");
    let token = armed["token"]["token"].as_str().unwrap().to_string();

    // Another tab's token request while A is armed: refused, and both are disarmed.
    let intruder = reply(
        &mut b,
        json!({ "type": "arm_enable", "id": 7, "digest": digest, "cell_clear": true }),
        &["arm_armed"],
    )
    .await;
    assert_eq!(intruder["type"], "error", "{intruder}");
    let stale = reply(
        &mut a,
        json!({ "type": "arm_run", "id": 8, "token": token }),
        &["arm_ran"],
    )
    .await;
    assert_eq!(stale["type"], "error", "A's token outlived the intrusion: {stale}");

    // Arm again and run one step: the cube is on the fake's table where the plan wanted it.
    let armed = reply(
        &mut a,
        json!({ "type": "arm_enable", "id": 9, "digest": digest, "cell_clear": true }),
        &["arm_armed"],
    )
    .await;
    assert_eq!(armed["type"], "arm_armed", "{armed}");
    let token = armed["token"]["token"].as_str().unwrap().to_string();
    let ran = reply(
        &mut a,
        json!({ "type": "arm_run", "id": 10, "token": token }),
        &["arm_ran"],
    )
    .await;
    assert_eq!(ran["type"], "arm_ran", "{ran}");
    assert_eq!(ran["report"]["completed"], json!([0]));
    assert_eq!(ran["report"]["remaining"], 1);
    let r = ran["scene"]["objects"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["id"] == "r")
        .unwrap()
        .clone();
    assert!(
        r["position"][1].as_f64().unwrap() < -0.04,
        "the red cube ended left of the blue one: {r}"
    );

    let stopped = reply(&mut a, json!({ "type": "arm_stop", "id": 11 }), &["arm_stopped"]).await;
    assert_eq!(stopped["type"], "arm_stopped", "{stopped}");

    // A new scene voids the preview: arming it again is refused.
    a.set_three_cubes().await;
    let void = reply(
        &mut a,
        json!({ "type": "arm_enable", "id": 12, "digest": digest, "cell_clear": true }),
        &["arm_armed"],
    )
    .await;
    assert_eq!(void["type"], "error", "armed a preview of the old scene: {void}");
}

#[tokio::test]
async fn arm_messages_naming_a_host_port_limit_or_pose_are_refused_and_no_arm_means_an_error() {
    let addr = start_with_fake_arm("arm-refuse").await;
    let (mut client, _) = Client::connect(addr).await;
    let bad = [
        json!({ "type": "arm_enable", "id": 20, "digest": "ab", "cell_clear": true, "host": "10.0.0.2" }),
        json!({ "type": "arm_run", "id": 21, "token": "t", "port": 30002 }),
        json!({ "type": "arm_run", "id": 22, "token": "t", "speed_m_s": 1.0 }),
        json!({ "type": "arm_preview", "id": 23, "pose": [0.5, 0, 0.2, 3.1, 0, 0] }),
        json!({ "type": "arm_movel", "id": 24, "pose": [0.5, 0, 0.2, 3.1, 0, 0] }),
        json!({ "type": "arm_stop", "id": 25, "script": "movel(p[0.5,0,0.2,3.1,0,0])" }),
    ];
    for request in bad {
        let answer = reply(
            &mut client,
            request.clone(),
            &["arm_armed", "arm_ran", "arm_preview", "arm_stopped"],
        )
        .await;
        assert_eq!(answer["type"], "error", "{request} was accepted");
        assert_eq!(answer["error"]["kind"], "protocol", "{answer}");
    }

    let plain = start(config(temp_dir("arm-none"))).await;
    let (mut client, welcome) = Client::connect(plain).await;
    assert!(welcome["arm"].is_null());
    let none = reply(&mut client, json!({ "type": "arm_status", "id": 26 }), &["arm_state"]).await;
    assert_eq!(none["type"], "error");
    assert!(none["error"]["message"].as_str().unwrap().contains("--arm"), "{none}");
}
