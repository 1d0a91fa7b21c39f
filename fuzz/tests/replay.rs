//! Every fuzz target's check on its seeds (the checkout's own files, and messages as the real
//! peers write them) and on every input a fuzzer found (`fuzz/regressions/<target>/`): the
//! ordinary, stable half of the fuzz targets, which CI runs on every change.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The inputs kept in `fuzz/regressions/<target>/`, by file name.
fn regressions(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = root().join("fuzz/regressions").join(target);
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return Vec::new();
    };
    let mut found: Vec<_> = entries
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_file())
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).expect("readable"),
            )
        })
        .collect();
    found.sort();
    found
}

#[test]
fn every_target_holds_on_its_seeds() {
    for target in srem_fuzz::TARGETS {
        let seeds = srem_fuzz::seeds::seeds(target.name, &root());
        assert!(!seeds.is_empty(), "{} has no seeds", target.name);
        for seed in &seeds {
            (target.check)(seed);
        }
    }
}

#[test]
fn every_target_holds_on_what_the_fuzzers_found() {
    for target in srem_fuzz::TARGETS {
        for (name, input) in regressions(target.name) {
            let outcome = std::panic::catch_unwind(|| (target.check)(&input));
            assert!(outcome.is_ok(), "fuzz/regressions/{}/{name} fails again", target.name);
        }
    }
}

#[test]
fn every_regression_folder_names_a_target() {
    let Ok(entries) = std::fs::read_dir(root().join("fuzz/regressions")) else {
        return;
    };
    for entry in entries.filter_map(|e| e.ok()) {
        let name = entry.file_name().to_string_lossy().into_owned();
        assert!(
            name == "README.md" || srem_fuzz::TARGETS.iter().any(|t| t.name == name),
            "fuzz/regressions/{name} is no target's"
        );
    }
}
