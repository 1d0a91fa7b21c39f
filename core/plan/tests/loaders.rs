//! Property tests of the file loaders on damaged input: a scene, an example set, a concept card
//! and a weights file, each the shipped one with random damage, either load to something that
//! writes back to itself or fail with an error that says what was wrong; none panics.
//!
//! These are the stable-toolchain half of the loaders' fuzz targets: CI runs them on every change.

use proptest::prelude::*;
use srem_plan::energy::weights::NetFile;
use srem_plan::{ConceptCard, ConceptEnergy, ConceptKind, ExampleSet, Scene};

const SCENE: &str = include_str!("../../../scenes/default.scene.json");
const EXAMPLES: &str = include_str!("../../../scenes/examples/left.examples.json");
const CARD: &str = include_str!("../../../scenes/concepts/circle.card.json");
const RELATION_NET: &[u8] = include_bytes!("../../../scenes/concepts/left.net");
const SHAPE_NET: &[u8] = include_bytes!("../../../scenes/concepts/circle.net");

/// One change to a text or a file.
#[derive(Debug, Clone)]
enum Damage {
    /// The byte at this fraction of the length replaced.
    Replace(f64, u8),
    /// A byte inserted at this fraction of the length.
    Insert(f64, u8),
    /// This many bytes removed from this fraction of the length on.
    Remove(f64, usize),
    /// The number at this fraction of the numbers in the text replaced by this text.
    Number(f64, String),
    /// The text cut at this fraction of its length.
    Truncate(f64),
}

/// Numbers a loader must take or refuse without trouble: huge, tiny, negative, not numbers.
fn number_text() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|x| format!("{x:e}")),
        any::<i64>().prop_map(|n| n.to_string()),
        any::<u64>().prop_map(|n| n.to_string()),
        Just("1e999".to_string()),
        Just("-0".to_string()),
        Just("18446744073709551616".to_string()),
        Just("null".to_string()),
        Just("\"1\"".to_string()),
        Just("[]".to_string()),
    ]
}

fn damage() -> impl Strategy<Value = Damage> {
    let at = 0.0..1.0f64;
    prop_oneof![
        1 => (at.clone(), any::<u8>()).prop_map(|(at, b)| Damage::Replace(at, b)),
        1 => (at.clone(), any::<u8>()).prop_map(|(at, b)| Damage::Insert(at, b)),
        1 => (at.clone(), 1..64usize).prop_map(|(at, n)| Damage::Remove(at, n)),
        3 => (at.clone(), number_text()).prop_map(|(at, n)| Damage::Number(at, n)),
        1 => at.prop_map(Damage::Truncate),
    ]
}

fn index(at: f64, len: usize) -> usize {
    ((at * len as f64) as usize).min(len.saturating_sub(1))
}

/// `bytes` with `damage` done to them.
fn damaged(bytes: &[u8], damage: &[Damage]) -> Vec<u8> {
    let mut out = bytes.to_vec();
    for d in damage {
        match d {
            Damage::Replace(at, b) if !out.is_empty() => {
                let i = index(*at, out.len());
                out[i] = *b;
            }
            Damage::Insert(at, b) => {
                let i = index(*at, out.len() + 1);
                out.insert(i, *b);
            }
            Damage::Remove(at, n) if !out.is_empty() => {
                let i = index(*at, out.len());
                out.drain(i..(i + n).min(out.len()));
            }
            Damage::Number(at, text) => {
                let numbers = number_spans(&out);
                if !numbers.is_empty() {
                    let (start, end) = numbers[index(*at, numbers.len())];
                    out.splice(start..end, text.bytes());
                }
            }
            Damage::Truncate(at) => out.truncate(index(*at, out.len() + 1)),
            _ => {}
        }
    }
    out
}

/// Where the JSON numbers of `bytes` are (outside strings).
fn number_spans(bytes: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let (mut i, mut in_string) = (0, false);
    while i < bytes.len() {
        let b = bytes[i];
        if in_string {
            in_string = b != b'"' || bytes[i - 1] == b'\\';
            i += 1;
        } else if b == b'"' {
            in_string = true;
            i += 1;
        } else if b == b'-' || b.is_ascii_digit() {
            let start = i;
            while i < bytes.len() && matches!(bytes[i], b'0'..=b'9' | b'-' | b'+' | b'.' | b'e' | b'E') {
                i += 1;
            }
            spans.push((start, i));
        } else {
            i += 1;
        }
    }
    spans
}

/// An error a person can act on: it names what is wrong.
fn says_what(err: &srem_plan::Error) {
    let text = err.to_string();
    assert!(text.len() > 10, "the error says what was wrong: {text:?}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn a_damaged_scene_loads_to_a_scene_that_writes_back_to_itself_or_says_why_not(
        damage in prop::collection::vec(damage(), 1..4),
    ) {
        let text = String::from_utf8_lossy(&damaged(SCENE.as_bytes(), &damage)).into_owned();
        match Scene::from_json(&text) {
            Ok(scene) => {
                scene.validate().expect("a loaded scene is valid");
                let again = Scene::from_json(&scene.to_json()).expect("a written scene loads");
                prop_assert_eq!(again, scene);
            }
            Err(err) => says_what(&err),
        }
    }

    #[test]
    fn a_damaged_example_set_loads_to_one_that_writes_back_to_itself_or_says_why_not(
        damage in prop::collection::vec(damage(), 1..4),
    ) {
        let text = String::from_utf8_lossy(&damaged(EXAMPLES.as_bytes(), &damage)).into_owned();
        match ExampleSet::from_json(&text) {
            Ok(set) => {
                let again = ExampleSet::from_json(&set.to_json()).expect("a written example set loads");
                prop_assert_eq!(again, set);
            }
            Err(err) => says_what(&err),
        }
    }

    #[test]
    fn a_damaged_concept_card_loads_to_one_that_writes_back_to_itself_or_says_why_not(
        damage in prop::collection::vec(damage(), 1..4),
    ) {
        let text = String::from_utf8_lossy(&damaged(CARD.as_bytes(), &damage)).into_owned();
        match ConceptCard::from_json(&text) {
            Ok(card) => {
                let again = ConceptCard::from_json(&card.to_json()).expect("a written card loads");
                prop_assert_eq!(again, card);
            }
            Err(err) => says_what(&err),
        }
    }

    #[test]
    fn a_damaged_weights_file_loads_to_one_that_writes_back_to_itself_or_says_why_not(
        shape in any::<bool>(),
        damage in prop::collection::vec(damage(), 1..4),
    ) {
        let (bytes, kind) = if shape { (SHAPE_NET, ConceptKind::Shape) } else { (RELATION_NET, ConceptKind::Relation) };
        let bytes = damaged(bytes, &damage);
        match NetFile::from_bytes(&bytes) {
            Ok(file) => {
                let again = NetFile::from_bytes(&file.to_bytes()).expect("a written weights file loads");
                prop_assert_eq!(again, file);
            }
            Err(err) => says_what(&err),
        }
        if let Err(err) = ConceptEnergy::from_bytes(kind, &bytes) {
            says_what(&err);
        }
    }

    #[test]
    fn a_weights_header_with_any_shapes_is_read_or_refused(
        shapes in prop::collection::vec(prop::collection::vec(any::<usize>(), 0..4), 0..4),
        body in prop::collection::vec(any::<u8>(), 0..64),
    ) {
        let tensors: Vec<_> = shapes
            .iter()
            .enumerate()
            .map(|(i, shape)| serde_json::json!({ "name": format!("t{i}"), "shape": shape }))
            .collect();
        let header = serde_json::json!({ "arch": "relation-mlp", "config": {}, "tensors": tensors }).to_string();
        let mut bytes = b"SREMNET1".to_vec();
        bytes.extend_from_slice(&(header.len() as u32).to_le_bytes());
        bytes.extend_from_slice(header.as_bytes());
        bytes.extend_from_slice(&body);
        if let Err(err) = NetFile::from_bytes(&bytes) {
            says_what(&err);
        }
    }
}

/// The case the header property found: shapes whose byte size overflows a `usize` (it panicked
/// with "attempt to multiply with overflow", and could slice backwards in a release build).
#[test]
fn a_weights_header_whose_tensor_size_overflows_is_refused() {
    for shape in [vec![usize::MAX / 2, 3], vec![1 << 62], vec![usize::MAX / 4 + 1]] {
        let header =
            serde_json::json!({ "arch": "relation-mlp", "config": {}, "tensors": [{ "name": "w", "shape": shape }] })
                .to_string();
        let mut bytes = b"SREMNET1".to_vec();
        bytes.extend_from_slice(&(header.len() as u32).to_le_bytes());
        bytes.extend_from_slice(header.as_bytes());
        bytes.extend_from_slice(&[0; 16]);
        let err = NetFile::from_bytes(&bytes).expect_err("a tensor larger than the file is refused");
        assert!(err.to_string().contains("runs past the end of the file"), "{err}");
    }
}
