//! Teaching from the page: training a concept from an example set in the background, and the
//! views that let a person check it (samples drawn from the concept alone, its landscape).
//!
//! A run trains in memory; only once it has finished are the weights, the card and the example set
//! written into the library folder and the shared library reloaded, under one lock, so a failed or
//! cancelled run leaves the library exactly as it was.

use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use rand::Rng as _;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng as _;
use serde::Serialize;
use serde_json::Value;
use srem_plan::{
    Concept, ConceptKind, EbmPlanner, ExampleSet, Goal, Library, Object, SamplerSettings, Scene, Term, Workspace,
};
use srem_train::{SampleBox, SampleRole, TrainProgress, TrainSettings, TrainedConcept};

use super::state::Shared;
use crate::library_files::{cards_for_change, check_addable, ensure_library_dir, is_shipped, write_concept};

/// Shortest time between two progress messages without samples.
const PROGRESS_INTERVAL: Duration = Duration::from_millis(100);
/// Most samples one `concept_samples` request may ask for.
pub const MAX_SAMPLES: usize = 24;
/// Most objects one role of a `concept_landscape` request may name.
pub const MAX_ROLE_OBJECTS: usize = 16;
pub use super::limits::EXAMPLES;

/// A concept as the page lists it.
pub fn concept_summary(concept: &Concept) -> Value {
    let card = &concept.card;
    serde_json::json!({ "name": card.name, "kind": card.kind, "words": card.words,
        "trained": concept.energy.is_some(), "threshold": card.threshold, "builtin": is_shipped(&card.name) })
}

/// Every concept of a library, as the page lists them.
pub fn concept_summaries(library: &Library) -> Vec<Value> {
    library.concepts().iter().map(concept_summary).collect()
}

/// Reads an example set the page sent, and refuses one that cannot join the library in `dir`.
pub fn checked_example_set(examples: &Value, dir: &Path) -> anyhow::Result<ExampleSet> {
    let text = serde_json::to_string(examples).context("examples: not JSON")?;
    let set = ExampleSet::from_json(&text).context("examples")?;
    super::limits::check_example_set(&set)?;
    let cards = cards_for_change(dir)?;
    check_addable(&cards, &set.concept, set.kind, &set.words)?;
    Ok(set)
}

/// Trains `set`, calling `on_progress` at most every 100 ms (and on every report with samples);
/// `should_stop` cancels. On success the
/// concept, its card and its example set are in the library folder and the shared library holds it.
pub fn train_into_library(
    shared: &Shared,
    dir: &Path,
    set: &ExampleSet,
    settings: &TrainSettings,
    on_progress: &mut dyn FnMut(&TrainProgress),
    should_stop: &(dyn Fn() -> bool + Sync),
) -> anyhow::Result<Option<(TrainedConcept, f64)>> {
    let start = Instant::now();
    let mut last_sent: Option<Instant> = None;
    let result = srem_train::train_concept_until(
        set,
        settings,
        &mut |p| {
            if should_stop() {
                return false;
            }
            let due = last_sent.is_none_or(|t| t.elapsed() >= PROGRESS_INTERVAL);
            if due || !p.samples.is_empty() || p.step == p.n_steps {
                last_sent = Some(Instant::now());
                on_progress(p);
            }
            true
        },
        should_stop,
    );
    if should_stop() {
        return Ok(None);
    }
    let mut trained = result.with_context(|| format!("training {:?} failed", set.concept))?;
    let wall_s = start.elapsed().as_secs_f64();
    crate::training::stamp_wall_time(&mut trained, wall_s);

    // One writer at a time; the clash check is repeated, as the library may have changed meanwhile.
    let _guard = shared
        .library_write
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if should_stop() {
        return Ok(None);
    }
    let cards = cards_for_change(dir)?;
    check_addable(&cards, &set.concept, set.kind, &set.words)?;
    // All or nothing: the example set first (the annotations, which stand on their own as an
    // untrained change, so a kill after it loses none of them), then the weights and the card (the
    // card commits the concept), then the reload; when a step fails, the files are put back as
    // they were and the loaded library stays the old one.
    let before = ConceptFiles::read(dir, &trained.card.name);
    let written = ensure_library_dir(dir)
        .and_then(|()| save_example_set(dir, set))
        .and_then(|()| write_concept(dir, &trained))
        .and_then(|()| shared.reload_library(dir));
    if let Err(err) = written {
        before.put_back();
        return Err(err.context(format!(
            "{:?} was not added to the library; its files are as they were",
            set.concept
        )));
    }
    Ok(Some((trained, wall_s)))
}

/// A concept's files in the library folder (weights, card, example set) as they were before a
/// change, to put back when the change fails half-way.
struct ConceptFiles {
    files: Vec<(std::path::PathBuf, Option<Vec<u8>>)>,
}

impl ConceptFiles {
    fn read(dir: &Path, name: &str) -> Self {
        let names = [
            srem_plan::weights_file_name(name),
            format!("{name}.next.net"),
            format!("{name}.card.json"),
            format!("{name}.examples.json"),
        ];
        let files = names
            .into_iter()
            .map(|file| {
                let path = dir.join(file);
                let bytes = std::fs::read(&path).ok();
                (path, bytes)
            })
            .collect();
        ConceptFiles { files }
    }

    /// Writes back every file that was there and removes every file that was not.
    fn put_back(&self) {
        for (path, bytes) in &self.files {
            match bytes {
                Some(bytes) => crate::files::write_atomic(path, bytes).ok(),
                None if path.is_file() => std::fs::remove_file(path).ok(),
                None => None,
            };
        }
    }
}

/// Writes an example set as `NAME.examples.json` in the library folder, under the library lock.
pub fn save_examples(shared: &Shared, dir: &Path, set: &ExampleSet) -> anyhow::Result<()> {
    let _guard = shared
        .library_write
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    save_example_set(dir, set)
}

/// Writes an example set as `NAME.examples.json` in the library folder (the caller holds the lock).
fn save_example_set(dir: &Path, set: &ExampleSet) -> anyhow::Result<()> {
    crate::library_files::ensure_library_dir(dir)?;
    crate::library_files::write_example_set(dir, set)
}

/// Removes a concept from the library folder and reloads the shared library.
pub fn remove(shared: &Shared, dir: &Path, name: &str) -> anyhow::Result<()> {
    let _guard = shared
        .library_write
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    crate::library_files::ensure_library_dir(dir)?;
    crate::library_files::remove_concept(dir, name)?;
    shared.reload_library(dir)
}

/// Renames a concept (and replaces its words, when given) and reloads the shared library.
pub fn rename(
    shared: &Shared,
    dir: &Path,
    name: &str,
    new_name: &str,
    words: Option<Vec<String>>,
) -> anyhow::Result<()> {
    let _guard = shared
        .library_write
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    crate::library_files::ensure_library_dir(dir)?;
    crate::library_files::rename_concept(dir, name, new_name, words)?;
    shared.reload_library(dir)
}

/// One layout drawn from a concept alone.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConceptSample {
    /// The boxes, world frame.
    pub objects: Vec<SampleBox>,
    /// The concept's energy on the layout.
    pub energy: f32,
    /// The concept's own verdict.
    pub satisfied: bool,
}

/// `count` layouts drawn by the Langevin sampler from the concept `name` alone: for a relation a
/// random reference and a subject, for a shape `n_members` members, boxes of random sizes.
pub fn concept_samples(
    library: &Library,
    name: &str,
    count: usize,
    n_members: usize,
    seed: u64,
    should_stop: &dyn Fn() -> bool,
) -> anyhow::Result<Option<Vec<ConceptSample>>> {
    let concept = library
        .get(name)
        .with_context(|| format!("the library has no concept {name:?}"))?;
    anyhow::ensure!(
        concept.energy.is_some(),
        "the concept {name:?} has no trained network yet"
    );
    anyhow::ensure!(
        (1..=MAX_SAMPLES).contains(&count),
        "count: {count} is not in 1..={MAX_SAMPLES}"
    );
    anyhow::ensure!((2..=12).contains(&n_members), "n_members: {n_members} is not in 2..=12");
    let kind = concept.card.kind;
    let settings = SamplerSettings {
        n_chains: 4,
        record_frames: false,
        seed,
        ..SamplerSettings::default()
    };
    let planner = EbmPlanner::new(library.clone(), settings);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut samples = Vec::with_capacity(count);
    for _ in 0..count {
        let (scene, goal, roles) = sample_problem(kind, name, n_members, &mut rng);
        let Some(result) = planner.sample_until(&scene, &goal, &mut rng, should_stop)? else {
            return Ok(None);
        };
        let objects = scene
            .objects
            .iter()
            .zip(&result.layout.centers)
            .zip(roles)
            .map(|((o, c), role)| SampleBox {
                center: [c[0] as f32, c[1] as f32],
                size: [o.size[0] as f32, o.size[1] as f32],
                role,
            })
            .collect();
        let report = result.terms.first().context("the sampler reported no term")?;
        samples.push(ConceptSample {
            objects,
            energy: report.energy as f32,
            satisfied: report.satisfied,
        });
    }
    Ok(Some(samples))
}

fn sample_problem(
    kind: ConceptKind,
    name: &str,
    n_members: usize,
    rng: &mut ChaCha8Rng,
) -> (Scene, Goal, Vec<SampleRole>) {
    let ws = Workspace::default();
    let mut object = |id: String, color: &str, side_m: [f64; 2]| {
        let position = [
            rng.random_range(ws.x[0] + 0.1..ws.x[1] - 0.1),
            rng.random_range(ws.y[0] + 0.1..ws.y[1] - 0.1),
            0.02,
        ];
        Object {
            id,
            category: "box".into(),
            color: color.into(),
            rgb: None,
            size: [side_m[0], side_m[1], 0.04],
            position,
            yaw: 0.0,
        }
    };
    let concept = name.to_string();
    let (objects, term, roles) = match kind {
        ConceptKind::Relation => {
            let reference = object("r".into(), "teal", [0.08, 0.08]);
            let subject = object("s".into(), "orange", [0.05, 0.05]);
            let term = Term::Relation {
                concept,
                subjects: vec![0],
                references: vec![1],
            };
            (
                vec![subject, reference],
                term,
                vec![SampleRole::Subject, SampleRole::Reference],
            )
        }
        ConceptKind::Shape => {
            let members = (0..n_members)
                .map(|k| object(format!("m{}", k + 1), "purple", [0.045, 0.045]))
                .collect();
            let term = Term::Shape {
                concept,
                members: (0..n_members).collect(),
            };
            (members, term, vec![SampleRole::Member; n_members])
        }
    };
    let scene = Scene {
        version: 1,
        workspace: ws,
        objects,
    };
    (scene, Goal::new(vec![term]), roles)
}

/// The goal of one concept over marked objects of a scene, for its landscape.
pub fn concept_goal(
    library: &Library,
    scene: &Scene,
    name: &str,
    subjects: &[String],
    references: &[String],
    members: &[String],
) -> anyhow::Result<Goal> {
    let concept = library
        .get(name)
        .with_context(|| format!("the library has no concept {name:?}"))?;
    let indices = |field: &str, ids: &[String]| -> anyhow::Result<Vec<usize>> {
        anyhow::ensure!(
            ids.len() <= MAX_ROLE_OBJECTS,
            "{field}: {} objects, at most {MAX_ROLE_OBJECTS}",
            ids.len()
        );
        let mut found = Vec::with_capacity(ids.len());
        for id in ids {
            let i = scene
                .index_of(id)
                .with_context(|| format!("{field}: no object {id:?} in the scene"))?;
            anyhow::ensure!(!found.contains(&i), "{field}: {id:?} is named twice");
            found.push(i);
        }
        Ok(found)
    };
    let term = match concept.card.kind {
        ConceptKind::Relation => {
            let (s, r) = (indices("subjects", subjects)?, indices("references", references)?);
            anyhow::ensure!(
                !s.is_empty() && !r.is_empty(),
                "a relation needs subjects and references"
            );
            anyhow::ensure!(
                !s.iter().any(|i| r.contains(i)),
                "an object cannot be both a subject and a reference"
            );
            Term::Relation {
                concept: name.to_string(),
                subjects: s,
                references: r,
            }
        }
        ConceptKind::Shape => {
            let m = indices("members", members)?;
            anyhow::ensure!(m.len() >= 2, "a shape needs at least two members");
            Term::Shape {
                concept: name.to_string(),
                members: m,
            }
        }
    };
    Ok(Goal::new(vec![term]))
}
