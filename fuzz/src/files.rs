//! The file loaders on any bytes: a scene, an example set, a concept card and its weights file
//! either load to something that writes back to itself (and loads to the same again) or are
//! refused with an error that says what was wrong.

use srem_plan::energy::weights::NetFile;
use srem_plan::{ConceptCard, ConceptEnergy, ExampleSet, Scene};

use crate::pieces::split;

/// Input: a scene file.
pub fn scene_file(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match Scene::from_json(text) {
        Ok(scene) => {
            scene.validate().expect("a loaded scene is valid");
            let again = Scene::from_json(&scene.to_json()).expect("a written scene loads");
            assert_eq!(again, scene, "a scene written and read back differs");
        }
        Err(err) => says_what(&err),
    }
}

/// Input: an example-set file.
pub fn example_file(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match ExampleSet::from_json(text) {
        Ok(set) => {
            let again = ExampleSet::from_json(&set.to_json()).expect("a written example set loads");
            assert_eq!(again, set, "an example set written and read back differs");
        }
        Err(err) => says_what(&err),
    }
}

/// Input: a concept card and a weights file. The card and the weights each load and write back
/// to themselves, and the weights build the card's network or are refused.
pub fn concept_files(data: &[u8]) {
    let pieces = split(data, 2);
    let card = std::str::from_utf8(pieces[0])
        .ok()
        .and_then(|text| match ConceptCard::from_json(text) {
            Ok(card) => {
                let again = ConceptCard::from_json(&card.to_json()).expect("a written card loads");
                assert_eq!(again, card, "a card written and read back differs");
                Some(card)
            }
            Err(err) => {
                says_what(&err);
                None
            }
        });
    let bytes = pieces[1];
    match NetFile::from_bytes(bytes) {
        Ok(file) => {
            let again = NetFile::from_bytes(&file.to_bytes()).expect("a written weights file loads");
            assert_eq!(again, file, "a weights file written and read back differs");
        }
        Err(err) => says_what(&err),
    }
    if let Some(card) = card
        && let Err(err) = ConceptEnergy::from_bytes(card.kind, bytes)
    {
        says_what(&err);
    }
}

/// An error a person can act on: it says what is wrong, in more than a word.
fn says_what(err: &srem_plan::Error) {
    let text = err.to_string();
    assert!(text.trim().len() > 10, "the error says what was wrong: {text:?}");
}
