//! The scenes folder as the page sees it: list, open and save by name, never by path.
//!
//! A name is 1–64 ASCII letters, digits, `-` or `_`; it becomes `NAME.scene.json` directly inside
//! the folder, so no name can reach outside it.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use srem_plan::Scene;

const SUFFIX: &str = ".scene.json";

/// Whether `name` can name a scene file of the folder.
pub fn is_scene_name(name: &str) -> bool {
    (1..=64).contains(&name.len())
        && name
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
}

/// The file of scene `name` inside `dir`, or an error saying what a name may hold.
pub fn path_of(dir: &Path, name: &str) -> anyhow::Result<PathBuf> {
    anyhow::ensure!(
        is_scene_name(name),
        "scene name {name:?} is not allowed: use 1 to 64 letters, digits, '-' or '_'"
    );
    Ok(dir.join(format!("{name}{SUFFIX}")))
}

/// Names of the scene files directly inside `dir`, sorted; none when the folder does not exist.
pub fn list(dir: &Path) -> anyhow::Result<Vec<String>> {
    if !dir.exists() {
        return Ok(Vec::new());
    }
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read the scenes folder {}", dir.display()))?
        .filter_map(|entry| entry.ok())
        .filter(|entry| entry.file_type().is_ok_and(|t| t.is_file()))
        .filter_map(|entry| {
            entry
                .file_name()
                .to_str()
                .and_then(|n| n.strip_suffix(SUFFIX))
                .map(str::to_string)
        })
        .filter(|name| is_scene_name(name))
        .collect();
    names.sort();
    Ok(names)
}

/// Reads and validates scene `name`.
pub fn open(dir: &Path, name: &str) -> anyhow::Result<Scene> {
    crate::files::read_scene(&path_of(dir, name)?)
}

/// A scene of that name is in the folder already and the request did not say to replace it.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneExists {
    /// The scene's name.
    pub name: String,
}

impl std::fmt::Display for SceneExists {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "a scene named {:?} is in the folder already; save with overwrite to replace it",
            self.name
        )
    }
}

impl std::error::Error for SceneExists {}

/// Validates `scene` and writes it atomically as scene `name`; a scene of that name already
/// there is replaced only when `overwrite` says so (else `SceneExists`).
pub fn save(dir: &Path, name: &str, scene: &Scene, overwrite: bool) -> anyhow::Result<()> {
    let path = path_of(dir, name)?;
    scene.validate().context("the scene is not valid")?;
    if !overwrite && path.exists() {
        return Err(SceneExists { name: name.to_string() }.into());
    }
    crate::files::write_atomic(&path, scene.to_json().as_bytes())
}
