//! Property tests of the fuzz targets' invariants on stable: instructions made of the language's
//! own words in random order, with typos and stray characters, on random scenes; client messages
//! of every type with random fields; RTDE streams of real packages with random damage; rosbridge
//! frames with random values. The same checks as the fuzzers', on inputs shaped like real ones.

use proptest::prelude::*;
use serde_json::{Value, json};

/// Words of instructions, relations, shapes, framings, quantities and noise.
const WORDS: &[&str] = &[
    "put", "the", "red", "blue", "green", "yellow", "cube", "cubes", "bowl", "ring", "cylinder", "left", "right", "of",
    "behind", "in", "front", "inside", "a", "circle", "line", "and", "then", "all", "every", "two", "both", "that",
    "is", "not", "me", "please", "could", "you", "move", "arrange", "place", ",", ".", "?", "big", "small", "leftmost",
    "it", "between", "on", "top", "near", "o1", "o3", "objects", "é", "ß", "  ", "\u{301}",
];

fn instruction_text() -> impl Strategy<Value = String> {
    prop::collection::vec(
        prop_oneof![
            8 => prop::sample::select(WORDS).prop_map(str::to_string),
            1 => "\\PC{1,3}",
            1 => prop::sample::select(WORDS).prop_flat_map(|w| (Just(w), 0..=w.len())).prop_map(|(w, cut)| {
                let cut = (0..=cut).rev().find(|&i| w.is_char_boundary(i)).unwrap_or(0);
                format!("{}x{}", &w[..cut], &w[cut..])
            }),
        ],
        0..14,
    )
    .prop_map(|words| words.join(" "))
}

/// A JSON value of any shape, shallow.
fn any_value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::from),
        any::<i64>().prop_map(Value::from),
        any::<f64>().prop_map(|x| json!(x)),
        "\\PC{0,12}".prop_map(Value::from),
        prop::sample::select(WORDS).prop_map(Value::from),
    ];
    leaf.prop_recursive(2, 8, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::from),
            prop::collection::btree_map("[a-z_]{1,8}", inner, 0..4)
                .prop_map(|m| Value::Object(m.into_iter().collect())),
        ]
    })
}

/// Every message type the page sends.
const TYPES: &[&str] = &[
    "set_scene",
    "parse",
    "plan",
    "cancel",
    "execute",
    "record_execution",
    "arm_status",
    "arm_preview",
    "arm_home",
    "arm_enable",
    "arm_run",
    "arm_stop",
    "arm_disarm",
    "arm_calibration",
    "arm_touch",
    "arm_calibration_save",
    "arm_fake_jog",
    "look",
    "landscape",
    "list_scenes",
    "open_scene",
    "save_scene",
    "random_scene",
    "train",
    "cancel_training",
    "list_concepts",
    "remove_concept",
    "rename_concept",
    "concept_samples",
    "concept_landscape",
    "record_plan",
    "save_examples",
];

/// Field names the messages use.
const FIELDS: &[&str] = &[
    "id",
    "text",
    "settings",
    "scene",
    "name",
    "object",
    "term",
    "cells",
    "step",
    "suite",
    "seed",
    "examples",
    "steps",
    "count",
    "n_members",
    "camera",
    "plan_id",
    "digest",
    "token",
    "all",
    "index",
    "new_name",
    "words",
    "overwrite",
    "cell_clear",
    "run_all",
    "centers",
    "request",
];

fn client_message() -> impl Strategy<Value = String> {
    (
        prop::sample::select(TYPES),
        1..50u64,
        prop::collection::vec((prop::sample::select(FIELDS), any_value()), 0..4),
    )
        .prop_map(|(kind, id, fields)| {
            let mut m = serde_json::Map::new();
            m.insert("type".into(), kind.into());
            m.insert("id".into(), id.into());
            for (name, value) in fields {
                m.insert(name.into(), value);
            }
            Value::Object(m).to_string()
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn an_instruction_of_known_words_reads_with_its_spans_inside_on_any_scene(
        text in instruction_text(),
        scene in prop::collection::vec(any::<u8>(), 0..72),
    ) {
        let scene = srem_fuzz::instruction::scene_of(&scene);
        srem_fuzz::instruction::check_instruction(&text, &scene, srem_fuzz::instruction::library());
    }

    #[test]
    fn an_rtde_stream_of_real_packages_with_damage_is_read_or_faulted(
        cut in 0usize..400,
        flips in prop::collection::vec((0usize..400, any::<u8>()), 0..4),
        chunk in 1usize..64,
    ) {
        let seed = &srem_fuzz::seeds::seeds("ur_replies", std::path::Path::new("."))[0];
        let mut stream = srem_fuzz::pieces::split(&seed[1..], 2)[0].to_vec();
        for (at, b) in flips {
            if !stream.is_empty() {
                let i = at % stream.len();
                stream[i] = b;
            }
        }
        stream.truncate(cut.min(stream.len()));
        srem_fuzz::ur::rtde_stream(&stream, chunk);
    }

    #[test]
    fn a_rosbridge_frame_with_any_values_is_read_or_refused(
        op in prop::sample::select(&["service_response", "publish", "action_result", "action_feedback", "status", "x"][..]),
        values in any_value(),
        result in any::<bool>(),
    ) {
        let frame = json!({ "op": op, "id": "call_service:/compute_ik:1", "topic": "/joint_states",
            "values": values, "msg": values, "result": result, "status": 4 });
        srem_fuzz::ros::check(frame.to_string().as_bytes());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn a_tab_answers_every_message_of_any_fields_and_keeps_serving(
        messages in prop::collection::vec(client_message(), 1..4),
    ) {
        let lines: Vec<&str> = messages.iter().map(String::as_str).collect();
        srem_fuzz::client::check_messages(&lines);
    }
}
