//! Rerun recordings: `srem plan --record` writes an `.rrd` that decodes back, with the table's
//! boxes on the `langevin_step` timeline, each term's energy and the landscape image.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::ExitCode;

#[test]
fn a_plan_recording_decodes_with_boxes_on_the_langevin_timeline_energies_and_a_landscape() {
    let dir = std::env::temp_dir().join(format!("srem-it-record-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/default.scene.json");
    let text = std::fs::read_to_string(&scene).expect("default scene");
    let scene_value: serde_json::Value = serde_json::from_str(&text).expect("json");
    let first = &scene_value["objects"][0];
    let second = &scene_value["objects"][1];
    let instruction = format!(
        "put the {} {} left of the {} {}",
        first["color"].as_str().expect("colour"),
        first["category"].as_str().expect("category"),
        second["color"].as_str().expect("colour"),
        second["category"].as_str().expect("category")
    );
    let out = dir.join("plan.rrd");
    let status = srem::cli::main_from([
        "srem",
        "plan",
        "--scene",
        scene.to_str().expect("utf-8"),
        "--instruction",
        &instruction,
        "--steps",
        "30",
        "--record",
        out.to_str().expect("utf-8"),
    ]);
    assert_eq!(status, ExitCode::SUCCESS, "{instruction}");
    let bytes = std::fs::read(&out).expect("the recording was written");
    assert_eq!(&bytes[..4], b"RRF2", "an .rrd file");

    let (mut entities, mut timelines, mut steps) = (BTreeSet::new(), BTreeSet::new(), BTreeSet::new());
    for msg in re_log_encoding::DecoderApp::decode_lazy(bytes.as_slice()) {
        if let rerun::log::LogMsg::ArrowMsg(_, arrow) = msg.expect("every message decodes") {
            let chunk = rerun::log::Chunk::from_arrow_msg(&arrow).expect("a chunk");
            entities.insert(chunk.entity_path().to_string());
            for (name, column) in chunk.timelines() {
                timelines.insert(name.to_string());
                if name.as_str() == "langevin_step" && chunk.entity_path().to_string() == "/table/objects" {
                    steps.extend(column.times_raw().iter().copied());
                }
            }
        }
    }
    for entity in [
        "/table/objects",
        "/table/workspace",
        "/table/landscape",
        "/energy/total",
        "/energy/0_left",
    ] {
        assert!(entities.contains(entity), "{entity} in {entities:?}");
    }
    assert!(timelines.contains("langevin_step"), "{timelines:?}");
    assert_eq!(steps.len(), 30, "one table per step: {steps:?}");
    std::fs::remove_dir_all(&dir).ok();
}
