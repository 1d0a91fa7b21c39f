//! Concept example sets: the version-1 format, and clear errors for corrupt files and missing roles.

use srem_plan::{ConceptKind, Error, ExampleSet};

use crate::scene_files::field_of;

fn set(kind: &str, roles: &str) -> String {
    format!(
        r#"{{ "version": 1, "concept": "near", "kind": "{kind}", "words": ["near", "Close  to"],
  "examples": [ {{ "scene": {{ "version": 1, "workspace": {{ "x": [0.25, 0.75], "y": [-0.5, 0.5] }},
    "objects": [
      {{ "id": "o1", "category": "cube", "color": "red", "size": [0.04, 0.04, 0.02], "position": [0.4, 0.0, 0.01] }},
      {{ "id": "o2", "category": "cube", "color": "blue", "size": [0.04, 0.04, 0.02], "position": [0.5, 0.0, 0.01] }} ] }},
    {roles} }} ] }}"#
    )
}

#[test]
fn reads_a_relation_set_and_normalises_words() {
    let set = ExampleSet::from_json(&set("relation", r#""subjects": ["o1"], "references": ["o2"]"#)).unwrap();
    assert_eq!(set.kind, ConceptKind::Relation);
    assert_eq!(set.words, ["near", "close to"]);
    assert_eq!(set.digest(), ExampleSet::from_json(&set.to_json()).unwrap().digest());
}

#[test]
fn missing_roles_are_named() {
    let err = ExampleSet::from_json(&set("relation", r#""subjects": ["o1"]"#)).unwrap_err();
    assert_eq!(field_of(&err), "examples[0].references");
    let err = ExampleSet::from_json(&set("shape", r#""members": ["o1"]"#)).unwrap_err();
    assert_eq!(field_of(&err), "examples[0].members");
    let err = ExampleSet::from_json(&set("relation", r#""subjects": ["o1"], "references": ["o9"]"#)).unwrap_err();
    assert_eq!(field_of(&err), "examples[0].references[0]");
}

#[test]
fn corrupt_files_are_refused() {
    let good = set("relation", r#""subjects": ["o1"], "references": ["o2"]"#);
    assert!(matches!(
        ExampleSet::from_json(&good[..good.len() / 2]),
        Err(Error::Json { .. })
    ));
    let err = ExampleSet::from_json(&good.replace("\"relation\"", "\"blob\"")).unwrap_err();
    assert_eq!(field_of(&err), "kind");
    let err = ExampleSet::from_json(&good.replace("\"near\", \"Close  to\"", "")).unwrap_err();
    assert_eq!(field_of(&err), "words");
    let err = ExampleSet::from_json(&good.replace("[0.4, 0.0, 0.01]", "[0.4, 0.0]")).unwrap_err();
    assert_eq!(field_of(&err), "examples[0].scene.objects[0] (id \"o1\").position");
}
