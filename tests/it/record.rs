//! Rerun recordings: `srem plan --record` writes an `.rrd` that decodes back, with the table's
//! boxes on the `langevin_step` timeline, each term's energy and the landscape image.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::ExitCode;

/// What a recording holds: its entity paths, its timelines, and the times one entity was logged
/// at on one timeline.
struct Decoded {
    entities: BTreeSet<String>,
    timelines: BTreeSet<String>,
    times: BTreeSet<i64>,
}

fn decode(bytes: &[u8], timeline: &str, entity: &str) -> Decoded {
    let mut decoded = Decoded {
        entities: BTreeSet::new(),
        timelines: BTreeSet::new(),
        times: BTreeSet::new(),
    };
    for msg in re_log_encoding::DecoderApp::decode_lazy(bytes) {
        if let re_log_types::LogMsg::ArrowMsg(_, arrow) = msg.expect("every message decodes") {
            let chunk = re_chunk::Chunk::from_arrow_msg(&arrow).expect("a chunk");
            let path = chunk.entity_path().to_string();
            for (name, column) in chunk.timelines() {
                decoded.timelines.insert(name.to_string());
                if name.as_str() == timeline && path == entity {
                    decoded.times.extend(column.times_raw().iter().copied());
                }
            }
            decoded.entities.insert(path);
        }
    }
    decoded
}

/// Runs `srem plan --record` on the default scene with `instruction` (and `extra` arguments) and
/// returns the recording's bytes.
fn record_plan(file: &str, instruction: &str, extra: &[&str]) -> Vec<u8> {
    let dir = std::env::temp_dir().join(format!("srem-it-record-{}-{file}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/default.scene.json");
    let out = dir.join(file);
    let mut args = vec![
        "srem",
        "plan",
        "--scene",
        scene.to_str().expect("utf-8"),
        "--instruction",
        instruction,
        "--steps",
        "30",
        "--record",
        out.to_str().expect("utf-8"),
    ];
    args.extend_from_slice(extra);
    assert_eq!(srem::cli::main_from(args), ExitCode::SUCCESS, "{instruction}");
    let bytes = std::fs::read(&out).expect("the recording was written");
    std::fs::remove_dir_all(&dir).ok();
    bytes
}

impl Decoded {
    /// Fails naming the first of `entities` the recording lacks.
    fn assert_has(&self, entities: &[&str]) {
        for entity in entities {
            assert!(self.entities.contains(*entity), "{entity} in {:?}", self.entities);
        }
    }
}

/// "COLOUR CATEGORY" of the default scene's object `i`.
fn default_object(i: usize) -> String {
    let scene = srem::files::default_scene().expect("default scene");
    format!("{} {}", scene.objects[i].color, scene.objects[i].category)
}

#[test]
fn a_plan_recording_decodes_with_boxes_on_the_langevin_timeline_energies_and_a_landscape() {
    let instruction = format!("put the {} left of the {}", default_object(0), default_object(1));
    let bytes = record_plan("plan.rrd", &instruction, &[]);
    assert_eq!(&bytes[..4], b"RRF2", "an .rrd file");
    let decoded = decode(&bytes, "langevin_step", "/table/objects");
    decoded.assert_has(&[
        "/table/objects",
        "/table/workspace",
        "/table/landscape",
        "/energy/total",
        "/energy/0_left",
    ]);
    assert!(decoded.timelines.contains("langevin_step"), "{:?}", decoded.timelines);
    assert_eq!(decoded.times.len(), 30, "one table per step: {:?}", decoded.times);
}

#[test]
fn an_executed_plan_is_recorded_in_3d_on_the_sim_time_timeline() {
    let instruction = format!("put the {} right of the {}", default_object(0), default_object(1));
    let bytes = record_plan("executed.rrd", &instruction, &["--execute", "sim"]);
    let decoded = decode(&bytes, "sim_time", "/sim/arm");
    decoded.assert_has(&[
        "/sim/arm",
        "/sim/objects/boxes",
        "/sim/objects/cylinders",
        "/sim/goal/boxes",
        "/execution/suction",
        "/execution/error_xy_mm",
        "/table/objects",
    ]);
    assert!(
        decoded.timelines.contains("sim_time") && decoded.timelines.contains("langevin_step"),
        "{:?}",
        decoded.timelines
    );
    // A pick-and-place takes seconds of simulated time: the arm is drawn at many moments.
    assert!(decoded.times.len() > 100, "{} arm frames", decoded.times.len());
}
