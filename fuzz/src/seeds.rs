//! Seed inputs for every target, made from the checkout's own files (the shipped scenes, example
//! sets and concepts, the instruction corpus) and from messages and replies as the real peers
//! write them. `cargo run -p srem-fuzz --bin fuzz-seeds` writes them into the fuzzers' corpus
//! folders; the replay test runs every check on them.

use std::path::Path;

use srem_arm::rtde::{DATA_PACKAGE, TEXT_MESSAGE, encode};
use srem_perceive::{Camera, RgbdImage};

use crate::pieces::join;

/// The seeds of target `name`, read from the checkout at `root`.
pub fn seeds(name: &str, root: &Path) -> Vec<Vec<u8>> {
    match name {
        "instruction" => instructions(root),
        "scene_file" => files_ending(&root.join("scenes"), ".scene.json"),
        "example_file" => files_ending(&root.join("scenes/examples"), ".examples.json"),
        "concept_files" => concept_files(&root.join("scenes/concepts")),
        "client_message" => client_messages(root),
        "ur_replies" => ur_replies(),
        "rosbridge" => rosbridge().into_iter().map(String::into_bytes).collect(),
        "camera_files" => camera_files(),
        other => panic!("no fuzz target {other}"),
    }
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

/// The files in `dir` whose names end with `suffix`, in name order.
fn files_ending(dir: &Path, suffix: &str) -> Vec<Vec<u8>> {
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.ends_with(suffix))
        })
        .collect();
    paths.sort();
    paths.iter().map(|p| read(p)).collect()
}

/// Every instruction of the corpus (`text => program` lines), on the default scene.
fn instructions(root: &Path) -> Vec<Vec<u8>> {
    let scene = read(&root.join("scenes/default.scene.json"));
    let corpus = root.join("tests/it/corpus");
    files_ending(&corpus, ".txt")
        .iter()
        .flat_map(|file| {
            String::from_utf8_lossy(file)
                .lines()
                .filter(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty())
                .map(|l| l.split(" => ").next().unwrap_or(l).to_string())
                .collect::<Vec<_>>()
        })
        .map(|text| join(&[&scene, text.as_bytes()]))
        .collect()
}

/// Each concept's card and weights file.
fn concept_files(dir: &Path) -> Vec<Vec<u8>> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter_map(|n| n.strip_suffix(".card.json").map(str::to_string))
        .collect();
    names.sort();
    names
        .iter()
        .map(|name| {
            let card = read(&dir.join(format!("{name}.card.json")));
            join(&[&card, &read(&dir.join(format!("{name}.net")))])
        })
        .collect()
}

/// A tab's conversations: what the page sends, one message a line.
fn client_messages(root: &Path) -> Vec<Vec<u8>> {
    let scene: serde_json::Value =
        serde_json::from_slice(&read(&root.join("scenes/default.scene.json"))).expect("the default scene is JSON");
    let small = r#"{"steps":20,"chains":2,"seed":3}"#;
    let examples = String::from_utf8_lossy(&read(&root.join("scenes/examples/left.examples.json"))).replace('\n', " ");
    let conversations = [
        vec![
            format!(r#"{{"type":"set_scene","id":1,"scene":{scene}}}"#),
            r#"{"type":"parse","id":2,"text":"put the red cube left of the blue bowl"}"#.to_string(),
            format!(r#"{{"type":"plan","id":3,"text":"put the red cube left of the blue bowl","settings":{small}}}"#),
        ],
        vec![
            r#"{"type":"landscape","id":1,"text":"put the red cube left of the blue bowl","object":"o1","cells":8}"#
                .into(),
            r#"{"type":"cancel"}"#.into(),
            r#"{"type":"list_scenes","id":2}"#.into(),
        ],
        vec![
            r#"{"type":"random_scene","id":4,"suite":"circle","seed":7}"#.into(),
            format!(
                r#"{{"type":"plan","id":5,"text":"arrange all the green objects in a circle","settings":{small}}}"#
            ),
            r#"{"type":"execute","id":6}"#.into(),
        ],
        vec![
            format!(r#"{{"type":"save_scene","id":1,"name":"fuzzed","scene":{scene},"overwrite":true}}"#),
            r#"{"type":"open_scene","id":2,"name":"fuzzed"}"#.into(),
            r#"{"type":"list_concepts","id":3}"#.into(),
        ],
        vec![
            r#"{"type":"concept_samples","id":1,"name":"circle","count":2,"n_members":3,"seed":1}"#.into(),
            format!(r#"{{"type":"save_examples","id":2,"examples":{examples}}}"#),
            r#"{"type":"cancel_training"}"#.into(),
        ],
        vec![
            r#"{"type":"arm_status","id":1}"#.into(),
            r#"{"type":"look","id":2,"camera":"top"}"#.into(),
            r#"not json"#.into(),
            r#"{"type":"no_such_message","id":9}"#.into(),
        ],
    ];
    conversations
        .iter()
        .map(|lines| lines.join("\n").into_bytes())
        .collect()
}

/// A data package of our recipe with these joint angles.
fn telemetry_package(q_rad: [f64; 6], safety_mode: i32) -> Vec<u8> {
    let mut p = vec![1u8];
    p.extend_from_slice(&12.5f64.to_be_bytes());
    for v in [0.5, 0.1, 0.3, std::f64::consts::PI, 0.0, 0.0].into_iter().chain(q_rad) {
        p.extend_from_slice(&f64::to_be_bytes(v));
    }
    for v in [7i32, safety_mode] {
        p.extend_from_slice(&v.to_be_bytes());
    }
    for v in [2u32, 3] {
        p.extend_from_slice(&v.to_be_bytes());
    }
    for v in [1u64 << 16, 2] {
        p.extend_from_slice(&v.to_be_bytes());
    }
    for v in [4i32, 123_456] {
        p.extend_from_slice(&v.to_be_bytes());
    }
    p.extend_from_slice(&0.5f64.to_be_bytes());
    encode(DATA_PACKAGE, &p)
}

/// RTDE streams as a controller sends them, and Dashboard replies.
fn ur_replies() -> Vec<Vec<u8>> {
    let mut stream = encode(TEXT_MESSAGE, b"\x05hello\x03srem\x01");
    stream.extend(telemetry_package([-3.1, -1.5, 1.5, -1.5, -1.5, 0.0], 1));
    stream.extend(telemetry_package([0.0, -1.57, 0.0, -1.57, 0.0, 0.0], 3));
    let dashboard =
        "true\nRobotmode: RUNNING\nSafetystatus: NORMAL\nPLAYING srem.urp\nStopped\nfalse\nFailed to execute: stop";
    [1u8, 7, 63]
        .iter()
        .map(|&chunk| {
            let mut input = vec![chunk];
            input.extend(join(&[&stream, dashboard.as_bytes()]));
            input
        })
        .collect()
}

/// rosbridge frames as its server writes them.
fn rosbridge() -> Vec<String> {
    let joints: Vec<String> = (1..=7).map(|i| format!("\"fr3_joint{i}\"")).collect();
    let names = joints.join(",");
    let zeros = ["0.0"; 7].join(",");
    vec![
        format!(
            r#"{{"op":"service_response","id":"call_service:/compute_ik:1","service":"/compute_ik","result":true,"values":{{"solution":{{"joint_state":{{"name":[{names}],"position":[{zeros}]}}}},"error_code":{{"val":1}}}}}}"#
        ),
        r#"{"op":"service_response","id":"call_service:/compute_fk:2","result":true,"values":{"pose_stamped":[{"header":{"frame_id":"fr3_link0"},"pose":{"position":{"x":0.4,"y":0.0,"z":0.3},"orientation":{"x":1.0,"y":0.0,"z":0.0,"w":0.0}}}],"error_code":{"val":1}}}"#.into(),
        format!(
            r#"{{"op":"service_response","id":"call_service:/compute_cartesian_path:3","result":true,"values":{{"solution":{{"joint_trajectory":{{"joint_names":[{names}],"points":[{{"positions":[{zeros}],"time_from_start":{{"sec":1,"nanosec":0}}}}]}}}},"fraction":1.0,"error_code":{{"val":1}}}}}}"#
        ),
        format!(r#"{{"op":"publish","topic":"/joint_states","msg":{{"name":[{names}],"position":[{zeros}]}}}}"#),
        r#"{"op":"action_result","id":"send_action_goal:/execute_trajectory:4","status":4,"values":{"error_code":{"val":1}},"result":true}"#.into(),
        r#"{"op":"status","level":"error","msg":"Service /compute_ik does not exist","id":"call_service:/compute_ik:5"}"#.into(),
    ]
}

/// A small camera looking down, and its two images.
fn camera_files() -> Vec<Vec<u8>> {
    let (width, height) = (16u32, 12u32);
    let pose = [
        [1.0, 0.0, 0.0, 0.5],
        [0.0, -1.0, 0.0, 0.0],
        [0.0, 0.0, -1.0, 1.0],
        [0.0, 0.0, 0.0, 1.0],
    ];
    let camera = Camera::new([width, height], [20.0, 20.0], [8.0, 6.0], 0.001, pose).expect("a valid camera");
    let pixels = (width * height) as usize;
    let rgb: Vec<[u8; 3]> = (0..pixels)
        .map(|i| if i % 16 > 8 { [200, 30, 30] } else { [128, 128, 128] })
        .collect();
    let depth: Vec<u16> = (0..pixels).map(|i| if i % 16 > 8 { 950 } else { 1000 }).collect();
    let image = RgbdImage::new(width, height, rgb, depth).expect("a valid image");
    let rgb_png = srem::images::rgb_png(&image).expect("encodes");
    let depth_png = srem::images::depth_png(&image).expect("encodes");
    vec![join(&[camera.to_json().as_bytes(), &rgb_png, &depth_png])]
}
