//! Teaching concepts the shipped library lacks: `near` (a relation) and `triangle` (a shape), each
//! from ten examples a generator draws, composed with built-in relations in generated episodes and
//! scored by rules written for that check only (`srem_eval::novel_episode_holds`). The full figure
//! over 50 episodes a split is `srem bench teach`; here a few episodes a concept.
//!
//! Also the library commands (`srem concepts`, `srem train`) and that bad input leaves a library
//! exactly as it was.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use srem::teach_bench::{library_with_taught, novel_examples, score_novel};
use srem_eval::{NovelConcept, Split};
use srem_plan::{ConceptCard, SamplerSettings};

/// Episodes per concept here; `srem bench teach` runs 50 per split.
const N_EPISODES: usize = 10;

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("srem-it-teach-{tag}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn srem(args: &[&str]) -> ExitCode {
    srem::cli::main_from(std::iter::once("srem").chain(args.iter().copied()))
}

/// Every file of a folder and its bytes.
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .expect("read dir")
        .map(|e| {
            let path = e.expect("entry").path();
            let name = path.file_name().expect("name").to_string_lossy().into_owned();
            (name, std::fs::read(&path).expect("read"))
        })
        .collect()
}

fn card(dir: &Path, name: &str) -> ConceptCard {
    let text = std::fs::read_to_string(dir.join(format!("{name}.card.json"))).expect("card");
    ConceptCard::from_json(&text).expect("card parses")
}

/// Plans `N_EPISODES` seen-colour episodes of `concept` composed with a built-in relation; at least
/// nine in ten must hold.
fn assert_composes(library: &srem_plan::Library, concept: NovelConcept) {
    let score = score_novel(
        library,
        concept,
        Split::SeenColors,
        N_EPISODES,
        0,
        SamplerSettings::default(),
    )
    .expect("episodes run");
    assert!(
        score.held * 10 >= score.episodes * 9,
        "{} + a built-in relation held in {} of {} episodes",
        concept.name(),
        score.held,
        score.episodes
    );
}

#[test]
fn the_taught_fixtures_are_the_generators_examples() {
    let taught = repo_root().join("scenes/taught");
    for concept in NovelConcept::ALL {
        let set = novel_examples(concept, 0).expect("examples");
        assert_eq!(set.examples.len(), 10);
        let card = card(&taught, concept.name());
        assert_eq!(
            card.examples_digest.as_deref(),
            Some(set.digest().as_str()),
            "scenes/taught/{}.card.json was trained from `srem bench teach --taught scenes/taught` examples",
            concept.name()
        );
    }
}

#[test]
fn a_relation_taught_from_ten_generated_examples_composes_with_built_in_relations() {
    let dir = temp_dir("near");
    let library = dir.join("library");
    let examples = dir.join("near.examples.json");
    let set = novel_examples(NovelConcept::Near, 0).expect("examples");
    std::fs::write(&examples, set.to_json()).expect("write examples");
    let status = srem(&[
        "train",
        "--examples",
        examples.to_str().expect("utf-8"),
        "--library",
        library.to_str().expect("utf-8"),
    ]);
    assert_eq!(status, ExitCode::SUCCESS);
    // The new folder holds the shipped library and the new concept.
    for name in ["left", "right", "behind", "front", "inside", "circle", "line", "near"] {
        assert!(library.join(format!("{name}.card.json")).is_file(), "{name}");
    }
    let loaded = srem::library_files::load_library(Some(&library)).expect("library loads");
    assert_composes(&loaded, NovelConcept::Near);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_shape_taught_from_ten_generated_examples_composes_with_built_in_relations() {
    let library = library_with_taught(None, &repo_root().join("scenes/taught")).expect("library");
    assert_composes(&library, NovelConcept::Triangle);
}

/// A temporary folder named after `tag` and the library folder in it: the shipped library
/// without its "line" (a change to a missing folder first writes the shipped library into it).
fn library_without_line(tag: &str) -> (PathBuf, PathBuf) {
    let dir = temp_dir(tag);
    let library = dir.join("library");
    let lib = library.to_str().expect("utf-8");
    assert_eq!(
        srem(&["concepts", "remove", "line", "--library", lib]),
        ExitCode::SUCCESS
    );
    (dir, library)
}

#[test]
fn concepts_are_listed_shown_renamed_and_removed() {
    let (dir, library) = library_without_line("concepts");
    let lib = library.to_str().expect("utf-8");
    assert!(!library.join("line.card.json").exists());
    assert!(!library.join("line.net").exists());
    assert!(library.join("circle.card.json").is_file());
    assert_eq!(srem(&["concepts", "list", "--library", lib]), ExitCode::SUCCESS);
    assert_eq!(
        srem(&["concepts", "show", "circle", "--library", lib]),
        ExitCode::SUCCESS
    );
    assert_eq!(srem(&["concepts", "show", "line", "--library", lib]), ExitCode::from(2));
    assert_eq!(
        srem(&["concepts", "remove", "line", "--library", lib]),
        ExitCode::from(2)
    );

    let before = std::fs::read(library.join("right.net")).expect("weights");
    let status = srem(&[
        "concepts",
        "rename",
        "right",
        "rightward",
        "--words",
        "rightward of,to the rightward of",
        "--library",
        lib,
    ]);
    assert_eq!(status, ExitCode::SUCCESS);
    assert!(!library.join("right.card.json").exists());
    let renamed = card(&library, "rightward");
    assert_eq!(renamed.words, ["rightward of", "to the rightward of"]);
    assert_eq!(std::fs::read(library.join("rightward.net")).expect("weights"), before);
    let loaded = srem::library_files::load_library(Some(&library)).expect("loads");
    let program = srem_plan::parse("put the red cube rightward of the blue cube", loaded.lexicon()).expect("parses");
    assert!(format!("{program:?}").contains("rightward"));
    // A word another concept has is refused, and nothing changes.
    let snap = snapshot(&library);
    let status = srem(&[
        "concepts",
        "rename",
        "rightward",
        "east",
        "--words",
        "left of",
        "--library",
        lib,
    ]);
    assert_eq!(status, ExitCode::from(2));
    assert_eq!(snapshot(&library), snap);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_teaching_input_leaves_the_library_exactly_as_it_was() {
    let (dir, library) = library_without_line("bad");
    let lib = library.to_str().expect("utf-8");
    let snap = snapshot(&library);
    let set = novel_examples(NovelConcept::Near, 0).expect("examples");
    let write = |name: &str, text: String| {
        let path = dir.join(name);
        std::fs::write(&path, text).expect("write");
        path
    };
    let good = set.to_json();
    let changed = |change: &dyn Fn(&mut serde_json::Value)| {
        let mut value: serde_json::Value = serde_json::from_str(&good).expect("json");
        change(&mut value);
        value.to_string()
    };
    let cases = [
        // A corrupt file.
        write("corrupt.examples.json", good[..good.len() / 2].to_string()),
        // An example with no references.
        write(
            "roles.examples.json",
            changed(&|v| v["examples"][3]["references"] = serde_json::json!([])),
        ),
        // A word the built-in `left` has.
        write(
            "word.examples.json",
            changed(&|v| v["words"][1] = serde_json::json!("to the left of")),
        ),
        // A name the library has for the other kind.
        write(
            "kind.examples.json",
            changed(&|v| v["concept"] = serde_json::json!("circle")),
        ),
    ];
    for path in &cases {
        let status = srem(&["train", "--examples", path.to_str().expect("utf-8"), "--library", lib]);
        assert_eq!(status, ExitCode::from(2), "{}", path.display());
        assert_eq!(snapshot(&library), snap, "{} changed the library", path.display());
    }
    std::fs::remove_dir_all(&dir).ok();
}
