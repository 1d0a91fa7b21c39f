//! Scene files: the version-1 format is read exactly, and every malformed file is refused with
//! an error that names the field and the object at fault.

use srem_plan::{Error, Scene};

const GOOD: &str = r#"{ "version": 1,
  "workspace": { "x": [0.25, 0.75], "y": [-0.5, 0.5] },
  "objects": [
    { "id": "o1", "category": "cube", "color": "red",
      "size": [0.04, 0.04, 0.02], "position": [0.40, -0.10, 0.01], "yaw": 0.0 },
    { "id": "o2", "category": "bowl", "color": "blue", "rgb": [78, 121, 167],
      "size": [0.12, 0.12, 0.04], "position": [0.55, 0.20, 0.02] } ] }"#;

/// The error for `text`, which must be refused.
fn refused(text: &str) -> Error {
    match Scene::from_json(text) {
        Ok(scene) => panic!("accepted a malformed scene: {scene:?}"),
        Err(err) => err,
    }
}

/// The error for `GOOD` with `from` replaced by `to`, which must be refused naming `field`.
fn refused_naming(from: &str, to: &str, field: &str) -> Error {
    let err = refused(&GOOD.replace(from, to));
    assert_eq!(field_of(&err), field, "{err}");
    err
}

/// The field a field error names.
pub(crate) fn field_of(err: &Error) -> String {
    match err {
        Error::Field { field, .. } => field.clone(),
        other => panic!("expected a field error, got {other:?}"),
    }
}

#[test]
fn reads_the_design_example() {
    let scene = Scene::from_json(GOOD).unwrap();
    assert_eq!(scene.objects.len(), 2);
    assert_eq!(scene.objects[0].id, "o1");
    assert_eq!(scene.objects[1].rgb, Some([78, 121, 167]));
    assert_eq!(scene.objects[1].yaw, 0.0);
    let footprint = scene.objects[0].footprint();
    assert!((footprint.mins[0] - 0.38).abs() < 1e-12 && (footprint.maxs[1] + 0.08).abs() < 1e-12);
}

#[test]
fn round_trips_through_json() {
    let scene = Scene::from_json(GOOD).unwrap();
    let again = Scene::from_json(&scene.to_json()).unwrap();
    assert_eq!(scene, again);
}

#[test]
fn positions_are_read_to_the_last_bit() {
    // A position a generator wrote with 17 significant digits, which a parser that is not
    // correctly rounded reads one bit off; an object that does not move must stay where it was.
    let text = GOOD.replace(
        "[0.40, -0.10, 0.01]",
        "[0.3339146980901114, -0.42762896459542643, 0.01]",
    );
    let scene = Scene::from_json(&text).unwrap();
    assert_eq!(
        scene.objects[0].position[1].to_bits(),
        (-0.42762896459542643f64).to_bits()
    );
    let again = Scene::from_json(&scene.to_json()).unwrap();
    assert_eq!(
        again.objects[0].position[1].to_bits(),
        scene.objects[0].position[1].to_bits()
    );
}

#[test]
fn unknown_version_is_refused() {
    let err = refused_naming("\"version\": 1", "\"version\": 2", "version");
    assert!(err.to_string().contains("unknown version 2"), "{err}");
}

#[test]
fn missing_id_names_the_object_index() {
    let err = refused_naming("\"id\": \"o2\", ", "", "objects[1].id");
    assert!(err.to_string().contains("missing"), "{err}");
}

#[test]
fn duplicate_id_names_both() {
    let err = refused(&GOOD.replace("\"id\": \"o2\"", "\"id\": \"o1\""));
    assert!(field_of(&err).starts_with("objects[1]"), "{err}");
    assert!(
        err.to_string().contains("duplicate id \"o1\" (also objects[0])"),
        "{err}"
    );
}

#[test]
fn non_positive_size_names_the_axis_and_object() {
    refused_naming(
        "[0.04, 0.04, 0.02]",
        "[0.04, -0.04, 0.02]",
        "objects[0] (id \"o1\").size[1]",
    );
    refused_naming(
        "[0.04, 0.04, 0.02]",
        "[0.0, 0.04, 0.02]",
        "objects[0] (id \"o1\").size[0]",
    );
}

#[test]
fn nan_and_non_numbers_are_refused() {
    // JSON has no NaN literal; a reader that let one through would see a string or null.
    refused_naming(
        "[0.04, 0.04, 0.02]",
        "[\"NaN\", 0.04, 0.02]",
        "objects[0] (id \"o1\").size[0]",
    );
    let err = refused(&GOOD.replace("[0.40, -0.10, 0.01]", "[NaN, -0.10, 0.01]"));
    assert!(matches!(err, Error::Json { .. }), "{err:?}");
}

#[test]
fn position_outside_the_workspace_is_refused() {
    let err = refused_naming(
        "[0.40, -0.10, 0.01]",
        "[0.90, -0.10, 0.01]",
        "objects[0] (id \"o1\").position",
    );
    assert!(err.to_string().contains("outside the workspace"), "{err}");
}

#[test]
fn trailing_garbage_is_refused() {
    let err = refused(&format!("{GOOD} x"));
    assert!(matches!(err, Error::Json { .. }), "{err:?}");
    assert!(err.to_string().contains("trailing"), "{err}");
}

#[test]
fn unknown_and_mistyped_fields_are_named() {
    refused_naming("\"yaw\": 0.0", "\"yaww\": 0.0", "objects[0] (id \"o1\").yaww");
    refused_naming("\"color\": \"red\"", "\"color\": 3", "objects[0] (id \"o1\").color");
    refused_naming("\"y\": [-0.5, 0.5]", "\"y\": [0.5, -0.5]", "workspace.y");
}

#[test]
fn every_shipped_scene_file_is_valid() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes");
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.to_string_lossy().ends_with(".scene.json") {
            let text = std::fs::read_to_string(&path).unwrap();
            Scene::from_json(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        }
    }
}
