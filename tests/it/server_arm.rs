//! The workbench's Arm panel over its WebSocket, against the loopback fake UR controller
//! (`srem serve --arm fake`): preview (nothing moves), arm with the cell confirmed clear, one step,
//! Stop; a second tab cannot arm; a scene change voids the preview; nothing the page sends may
//! name a host, a port, a limit or a pose. The same against the fake rosbridge with scripted MoveIt
//! and the Franka adapter (`--arm fake-ros:fr3`).

use serde_json::{Value, json};
use srem::serve::arm::ArmHub;

use crate::server::{Client, config, start, temp_dir, three_cubes};

async fn start_with_fake_arm(tag: &str) -> std::net::SocketAddr {
    start_with(tag, "fake").await
}

async fn start_with(tag: &str, arm: &str) -> std::net::SocketAddr {
    start_with_hub(tag, arm).await.0
}

/// The server and its arm hub, the telemetry streaming.
async fn start_with_hub(tag: &str, arm: &str) -> (std::net::SocketAddr, std::sync::Arc<ArmHub>) {
    let mut cfg = config(temp_dir(tag));
    let scene = srem_plan::Scene::from_value(&three_cubes(), "").unwrap();
    // `--arm fake`'s own fake, its motion 4× real time: a step's wall time stays far inside the
    // driver's deadline on a machine busy with other tests (the deadline's own tests are the arm's).
    let hub = match arm {
        "fake" => ArmHub::start_fake(srem::serve::arm::FakeArm::Ur, &scene, 4.0).await,
        _ => ArmHub::start(arm, &scene).await,
    }
    .unwrap();
    // As a person opening the page would find it: the arm's telemetry streaming (a fake rosbridge
    // publishes its first joint state up to 100 ms after it starts).
    assert!(
        hub.wait_for_telemetry(std::time::Duration::from_secs(10)).await,
        "the fake's telemetry streams"
    );
    cfg.arm = Some(hub.clone());
    (start(cfg).await, hub)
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

/// Sends `request` and waits for its answer, which must be of type `kind`.
async fn expect_reply(client: &mut Client, request: Value, kind: &str) -> Value {
    let answer = reply(client, request, &[kind]).await;
    assert_eq!(answer["type"], kind, "{answer}");
    answer
}

/// Arms the preview `digest` on `client` (request `id`) and runs one step (request `id + 1`): the
/// first, which puts the red cube left of the blue one on the fake's table. Returns the `arm_ran`.
async fn arm_and_run_the_first_step(client: &mut Client, digest: &str, id: u64) -> Value {
    let armed = expect_reply(
        client,
        json!({ "type": "arm_enable", "id": id, "digest": digest, "cell_clear": true }),
        "arm_armed",
    )
    .await;
    let token = armed["token"]["token"].as_str().unwrap().to_string();
    let ran = expect_reply(
        client,
        json!({ "type": "arm_run", "id": id + 1, "token": token }),
        "arm_ran",
    )
    .await;
    assert_eq!(ran["report"]["completed"], json!([0]));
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
    ran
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
    let preview = expect_reply(&mut a, json!({ "type": "arm_preview", "id": 4 }), "arm_preview").await;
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
    let armed = expect_reply(
        &mut a,
        json!({ "type": "arm_enable", "id": 6, "digest": digest, "cell_clear": true }),
        "arm_armed",
    )
    .await;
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
    let ran = arm_and_run_the_first_step(&mut a, &digest, 9).await;
    assert_eq!(ran["report"]["remaining"], 1);

    expect_reply(&mut a, json!({ "type": "arm_stop", "id": 11 }), "arm_stopped").await;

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

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn preview_arm_one_step_and_stop_against_the_fake_rosbridge() {
    let addr = start_with("arm-ros", "fake-ros:fr3").await;
    let (mut a, welcome) = Client::connect(addr).await;
    assert_eq!(welcome["arm"]["kind"], "fake-ros", "{welcome}");
    plan(&mut a).await;
    let preview = expect_reply(&mut a, json!({ "type": "arm_preview", "id": 4 }), "arm_preview").await;
    let steps = preview["preview"]["programs"].as_array().unwrap();
    assert_eq!(steps.len(), 2, "one step for the pick-and-place, one home");
    let sent = steps[0]["script"].as_str().unwrap();
    assert!(
        sent.contains("/execute_trajectory") && sent.contains("/franka_gripper/grasp"),
        "{sent}"
    );
    let digest = preview["preview"]["digest"].as_str().unwrap().to_string();
    arm_and_run_the_first_step(&mut a, &digest, 5).await;
    expect_reply(&mut a, json!({ "type": "arm_stop", "id": 7 }), "arm_stopped").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn calibration_by_touching_the_marked_points_from_the_page() {
    let addr = start_with_fake_arm("arm-calib").await;
    let (mut a, _) = Client::connect(addr).await;
    let session = expect_reply(&mut a, json!({ "type": "arm_calibration", "id": 2 }), "arm_calibration").await;
    let points = session["session"]["points"].as_array().unwrap().clone();
    assert!(
        points.len() >= 3 && points.iter().all(|p| p["robot_m"].is_null()),
        "{session}"
    );
    let save_early = reply(
        &mut a,
        json!({ "type": "arm_calibration_save", "id": 3 }),
        &["arm_calibration"],
    )
    .await;
    assert_eq!(save_early["type"], "error", "saved with nothing touched: {save_early}");
    // Touching every point with the tool where it is gives no fit: all points read the same.
    let mut id = 10;
    for index in 0..points.len() {
        id += 1;
        expect_reply(
            &mut a,
            json!({ "type": "arm_touch", "id": id, "index": index }),
            "arm_calibration",
        )
        .await;
    }
    assert!(!touched_valid(&mut a).await, "points touched in one place fit");
    // Jog the fake's tool onto each marked point and touch it: the fit is exact.
    for index in 0..points.len() {
        id += 2;
        expect_reply(
            &mut a,
            json!({ "type": "arm_fake_jog", "id": id, "index": index }),
            "arm_calibration",
        )
        .await;
        let touched = reply(
            &mut a,
            json!({ "type": "arm_touch", "id": id + 1, "index": index }),
            &["arm_calibration"],
        )
        .await;
        let read = &touched["session"]["points"][index]["robot_m"];
        for k in 0..3 {
            let want = points[index]["table_m"][k].as_f64().unwrap();
            assert!(
                (read[k].as_f64().unwrap() - want).abs() < 1e-3,
                "point {index}: read {read}"
            );
        }
    }
    assert!(touched_valid(&mut a).await);
    let saved = expect_reply(
        &mut a,
        json!({ "type": "arm_calibration_save", "id": 90 }),
        "arm_calibration",
    )
    .await;
    assert!(saved["saved"].as_str().unwrap().contains("memory"), "{saved}");

    for bad in [
        json!({ "type": "arm_touch", "id": 91, "index": 0, "robot_m": [0.5, 0.0, 0.0] }),
        json!({ "type": "arm_fake_jog", "id": 92, "index": 0, "pose": [0.5, 0.0, 0.1] }),
        json!({ "type": "arm_calibration_save", "id": 93, "path": "/etc/arm.toml" }),
        // Move home names no pose: the home is the recorded one.
        json!({ "type": "arm_home", "id": 95, "pose": [0.5, 0.0, 0.3] }),
        json!({ "type": "arm_home", "id": 96, "joints": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0] }),
    ] {
        let answer = reply(&mut a, bad.clone(), &["arm_calibration", "arm_preview"]).await;
        assert_eq!(answer["error"]["kind"], "protocol", "{bad} was accepted: {answer}");
    }
    let missing = reply(
        &mut a,
        json!({ "type": "arm_touch", "id": 94, "index": 99 }),
        &["arm_calibration"],
    )
    .await;
    assert!(
        missing["error"]["message"]
            .as_str()
            .unwrap()
            .contains("no marked point 99"),
        "{missing}"
    );
}

async fn touched_valid(client: &mut Client) -> bool {
    let session = reply(
        client,
        json!({ "type": "arm_calibration", "id": 80 }),
        &["arm_calibration"],
    )
    .await;
    session["session"]["valid"].as_bool().unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_touched_calibration_is_written_whole_to_the_config_file() {
    use srem_arm::fake::{FakeUr, FakeUrConfig};
    let truth = nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::new(0.02, -0.01, 0.004),
        nalgebra::UnitQuaternion::from_euler_angles(0.0, 0.0, 0.02),
    );
    let scene = srem_plan::Scene::from_value(&three_cubes(), "").unwrap();
    let fake = FakeUr::start(FakeUrConfig::loopback(scene.clone(), truth))
        .await
        .unwrap();
    // A config whose calibration is a guess (table = base), 10–20 mm off the truth.
    let table = [[0.25, -0.5, 0.0], [0.75, -0.5, 0.0], [0.75, 0.5, 0.0], [0.25, 0.5, 0.0]];
    let guess: Vec<_> = table.iter().map(|p| (*p, *p)).collect();
    let dir = temp_dir("arm-calib-file");
    let path = dir.join("arm.toml");
    let text =
        srem_arm::config::loopback_config_text(fake.ports, &guess, srem_robot::HOME_JOINTS, &dir.join("audit.jsonl"));
    std::fs::write(&path, format!("# commissioned by hand\n{text}")).unwrap();
    let hub = ArmHub::start(path.to_str().unwrap(), &scene).await.unwrap();
    assert!(
        hub.fake_jog(Some(0)).await.is_err(),
        "a real arm was jogged from the page"
    );
    for (index, p) in table.iter().enumerate() {
        fake.freedrive(Some(*p));
        until_the_hub_reads_the_fakes_tool(&hub, &fake).await;
        hub.touch(index).await.unwrap();
    }
    let (session, saved) = hub.save_calibration().await.unwrap();
    assert!(saved.contains("arm.toml"), "{saved}");
    assert!(
        session.points.iter().all(|p| p.robot_m.is_none()),
        "the session starts over once saved"
    );
    let written = std::fs::read_to_string(&path).unwrap();
    assert!(
        written.starts_with("# commissioned by hand\n"),
        "the rest of the file was kept"
    );
    let config = srem_arm::config::ArmConfig::parse(&written).unwrap();
    for (p, t) in config.calibration.points.iter().zip(&table) {
        let want = truth * nalgebra::Point3::from(*t);
        let off = (nalgebra::Point3::from(p.base_m) - want).norm();
        assert!(off < 1e-3, "{p:?} is {off} m from the truth");
    }
    let mut left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(
        left,
        ["arm.toml", "audit.jsonl"],
        "nothing but the config and the audit log is left"
    );
    fake.freedrive(None);
}

/// Waits (bounded) until the hub's telemetry shows the fake's tool where the fake has it, so that
/// a touch reads where the tool went however loaded the machine is. The hub's calibration is the
/// identity guess here, so its tool "on the table" is the tool in the robot's frame.
async fn until_the_hub_reads_the_fakes_tool(hub: &ArmHub, fake: &srem_arm::fake::FakeUr) {
    let until = std::time::Instant::now() + std::time::Duration::from_secs(10);
    loop {
        // One poll of the driver, which publishes what it reads.
        assert!(hub.wait_for_telemetry(std::time::Duration::from_secs(10)).await);
        let want = fake.tcp_base().translation.vector;
        let read = hub.status().borrow().reading.tcp_table_m;
        if read.is_some_and(|r| (nalgebra::Vector3::from(r) - want).norm() < 1e-9) {
            return;
        }
        assert!(
            std::time::Instant::now() < until,
            "the hub reads the tool at {read:?}, the fake has it at {want:?}"
        );
        tokio::time::sleep(std::time::Duration::from_millis(5)).await;
    }
}

/// Previews and arms tab `client` for "run all" over the WebSocket; returns the token.
async fn preview_and_arm_all(client: &mut Client) -> String {
    plan(client).await;
    let preview = expect_reply(client, json!({ "type": "arm_preview", "id": 30 }), "arm_preview").await;
    let digest = preview["preview"]["digest"].as_str().unwrap().to_string();
    let armed = expect_reply(
        client,
        json!({ "type": "arm_enable", "id": 31, "digest": digest, "cell_clear": true, "run_all": true }),
        "arm_armed",
    )
    .await;
    armed["token"]["token"].as_str().unwrap().to_string()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_stop_voids_the_token_the_arming_gave_even_while_nothing_runs() {
    // The issue's reproduction: plan, preview, arm, Stop, then `arm_run` with the token. The
    // server's 5 Hz poll may or may not take the Stop up before the run arrives: the second pass
    // polls the driver in between (as `wait_for_telemetry` does, once, the telemetry streaming),
    // so both orders are tested whatever the machine's load.
    for poll_between in [false, true] {
        let (addr, hub) = start_with_hub(&format!("arm-stop-token-{poll_between}"), "fake").await;
        let (mut a, _) = Client::connect(addr).await;
        let token = preview_and_arm_all(&mut a).await;
        expect_reply(&mut a, json!({ "type": "arm_stop", "id": 32 }), "arm_stopped").await;
        if poll_between {
            assert!(hub.wait_for_telemetry(std::time::Duration::from_secs(10)).await);
        }
        let run = json!({ "type": "arm_run", "id": 33, "token": token });
        let ran = reply(&mut a, run, &["arm_ran"]).await;
        assert_eq!(ran["type"], "error", "the step ran after a Stop: {ran}");
        assert!(
            ran["error"]["message"].as_str().unwrap().contains("Stop was pressed"),
            "polled in between: {poll_between}: {ran}"
        );
        assert!(
            hub.fake_ur().is_some_and(|f| f.programs().is_empty()),
            "a program reached the arm after the Stop"
        );
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_tab_closing_during_run_all_stops_the_arm_and_nothing_more_is_sent() {
    let scene = srem_plan::Scene::from_value(&three_cubes(), "").unwrap();
    let hub = ArmHub::start_fake(srem::serve::arm::FakeArm::Ur, &scene, 1.0)
        .await
        .unwrap();
    let mut cfg = config(temp_dir("arm-close"));
    cfg.arm = Some(hub.clone());
    let addr = start(cfg).await;
    let (mut a, _) = Client::connect(addr).await;
    let token = preview_and_arm_all(&mut a).await;
    a.send(json!({ "type": "arm_run", "id": 34, "token": token, "all": true }))
        .await;
    let fake = hub.fake_ur().unwrap();
    let until = std::time::Instant::now() + std::time::Duration::from_secs(20);
    while fake.programs().is_empty() {
        assert!(std::time::Instant::now() < until, "the first program never arrived");
        tokio::time::sleep(std::time::Duration::from_millis(5)).await;
    }
    assert_eq!(
        hub.status()
            .borrow()
            .running_for
            .as_deref()
            .map(|c| c.starts_with("tab-")),
        Some(true)
    );
    // The first program (of two) runs in real time for seconds: the tab closes in it.
    drop(a);
    let until = std::time::Instant::now() + std::time::Duration::from_secs(10);
    loop {
        let s = hub.status().borrow().clone();
        if s.running_for.is_none() && s.fault.is_some() {
            assert!(!s.scene_known, "{s:?}");
            break;
        }
        assert!(
            std::time::Instant::now() < until,
            "the run went on after the tab closed: {s:?}"
        );
        tokio::time::sleep(std::time::Duration::from_millis(20)).await;
    }
    tokio::time::sleep(std::time::Duration::from_millis(300)).await;
    assert_eq!(fake.programs().len(), 1, "a program was sent after the tab closed");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn after_an_unfinished_run_move_home_is_previewed_armed_and_run_and_the_plan_arms_again() {
    let addr = start_with_fake_arm("arm-home").await;
    let (mut a, _) = Client::connect(addr).await;
    plan(&mut a).await;
    let preview = expect_reply(&mut a, json!({ "type": "arm_preview", "id": 3 }), "arm_preview").await;
    let digest = preview["preview"]["digest"].as_str().unwrap().to_string();
    arm_and_run_the_first_step(&mut a, &digest, 4).await;
    // The run stopped after its first step, away from home: a fresh preview does not arm.
    let again = expect_reply(&mut a, json!({ "type": "arm_preview", "id": 6 }), "arm_preview").await;
    let digest = again["preview"]["digest"].as_str().unwrap().to_string();
    let refused = reply(
        &mut a,
        json!({ "type": "arm_enable", "id": 7, "digest": digest, "cell_clear": true }),
        &["arm_armed"],
    )
    .await;
    let why = refused["error"]["message"].as_str().unwrap_or_default();
    assert!(
        why.contains("recorded home") && why.contains("press Move home"),
        "{refused}"
    );
    let checks = expect_reply(
        &mut a,
        json!({ "type": "arm_status", "id": 8, "digest": digest }),
        "arm_state",
    )
    .await;
    let digest_check = checks["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "preview digest matches")
        .cloned()
        .unwrap_or_default();
    assert_eq!(digest_check["ok"], true, "the page's digest is judged: {checks}");

    let home = expect_reply(&mut a, json!({ "type": "arm_home", "id": 9 }), "arm_preview").await;
    let programs = home["preview"]["programs"].as_array().unwrap();
    assert_eq!(programs.len(), 1, "one step home: {home}");
    assert_eq!(programs[0]["object_id"], Value::Null);
    let digest = home["preview"]["digest"].as_str().unwrap().to_string();
    let armed = expect_reply(
        &mut a,
        json!({ "type": "arm_enable", "id": 10, "digest": digest, "cell_clear": true }),
        "arm_armed",
    )
    .await;
    let token = armed["token"]["token"].as_str().unwrap().to_string();
    let ran = expect_reply(
        &mut a,
        json!({ "type": "arm_run", "id": 11, "token": token }),
        "arm_ran",
    )
    .await;
    assert_eq!(ran["report"]["remaining"], 0, "{ran}");
    let plan_again = expect_reply(&mut a, json!({ "type": "arm_preview", "id": 12 }), "arm_preview").await;
    let digest = plan_again["preview"]["digest"].as_str().unwrap().to_string();
    expect_reply(
        &mut a,
        json!({ "type": "arm_enable", "id": 13, "digest": digest, "cell_clear": true }),
        "arm_armed",
    )
    .await;
}
