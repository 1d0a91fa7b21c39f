//! The tab's Teach mode: training a concept into the library, the library's concepts, and a
//! concept's samples and landscape.

use std::sync::Arc;

use serde_json::Value;
use srem_plan::Scene;

use super::{DEFAULT_CELLS, Generation, Session, TellPlace, job_reply};
use crate::serve::jobs::{JobKind, off_runtime};
use crate::serve::protocol::{ConceptLandscapeRequest, ServerMsg};
use crate::serve::{limits, teaching};

impl Session {
    /// The folder teaching writes into, or why there is none.
    pub(super) fn library_dir(&self) -> anyhow::Result<std::path::PathBuf> {
        self.state
            .config
            .library_dir
            .clone()
            .ok_or_else(|| anyhow::anyhow!("this server has no library folder to change; start it with --library DIR"))
    }

    pub(super) async fn send_concepts(&self, id: u64) {
        let concepts = teaching::concept_summaries(&self.state.library());
        self.send(ServerMsg::Concepts { id, concepts }).await
    }

    pub(super) async fn after_library_change(&self, id: u64, result: anyhow::Result<()>) {
        match result {
            Ok(()) => self.send_concepts(id).await,
            Err(err) => self.send_error(id, &err).await,
        }
    }

    pub(super) async fn train(&self, id: u64, examples: Value, seed: u64, steps: Option<usize>) {
        let checked = match self.library_dir() {
            Ok(dir) => off_runtime(move || Ok((teaching::checked_example_set(&examples, &dir)?, dir))).await,
            Err(err) => Err(err),
        };
        let (set, dir) = match checked {
            Ok(found) => found,
            Err(err) => return self.send_error(id, &err).await,
        };
        if let Some(Err(err)) = steps.map(limits::check_train_steps) {
            return self.send_error(id, &err).await;
        }
        let settings = srem_train::TrainSettings {
            seed,
            n_steps: steps,
            threads: crate::training::train_threads(),
            ..srem_train::TrainSettings::default()
        };
        // Only a request that will run replaces (cancels) this tab's older training.
        let generation = Generation::next(&self.train_generation);
        let (state, tx) = (self.state.clone(), self.tx.clone());
        // One training at a time across every tab; the others wait, told their place.
        self.spawn_job(id, generation, JobKind::Training, TellPlace::Yes, move |stale| {
            let mut started = false;
            let mut on_progress = |p: &srem_train::TrainProgress| {
                if !started {
                    started = true;
                    tx.blocking_send(ServerMsg::TrainStarted {
                        id,
                        concept: set.concept.clone(),
                        n_steps: p.n_steps,
                    })
                    .ok();
                }
                tx.blocking_send(ServerMsg::TrainProgress {
                    id,
                    progress: p.clone(),
                })
                .ok();
            };
            let result = teaching::train_into_library(&state, &dir, &set, &settings, &mut on_progress, stale);
            job_reply(id, result, |(trained, wall_time_s)| {
                let library = state.library();
                let concept = library
                    .get(&trained.card.name)
                    .map_or(Value::Null, teaching::concept_summary);
                ServerMsg::Trained {
                    id,
                    concept,
                    concepts: teaching::concept_summaries(&library),
                    wall_time_s,
                }
            })
        });
    }

    pub(super) async fn concept_samples(&self, id: u64, name: String, count: usize, n_members: usize, seed: u64) {
        let generation = Generation::next(&self.samples_generation);
        let library = self.state.library();
        self.spawn_job(id, generation, JobKind::Interactive, TellPlace::No, move |stale| {
            let result = teaching::concept_samples(&library, &name, count, n_members, seed, stale);
            job_reply(id, result, |samples| ServerMsg::ConceptSamples { id, name, samples })
        });
    }

    pub(super) async fn concept_landscape(&self, id: u64, request: ConceptLandscapeRequest) {
        let library = self.state.library();
        let prepared = Scene::from_value(&request.scene, "scene.")
            .map_err(anyhow::Error::from)
            .and_then(|scene| limits::check_scene(&scene).map(|()| scene))
            .and_then(|scene| {
                let goal = teaching::concept_goal(
                    &library,
                    &scene,
                    &request.name,
                    &request.subjects,
                    &request.references,
                    &request.members,
                )?;
                let object_idx = scene
                    .index_of(&request.object)
                    .ok_or_else(|| anyhow::anyhow!("object: no object {:?} in the scene", request.object))?;
                Ok((scene, goal, object_idx))
            });
        let (scene, goal, object_idx) = match prepared {
            Ok(p) => p,
            Err(err) => return self.send_error(id, &err).await,
        };
        let query = srem_plan::LandscapeQuery {
            object_idx,
            term_idx: Some(0),
            n_cells: request.cells.unwrap_or(DEFAULT_CELLS),
        };
        let centers = scene.centers();
        self.spawn_landscape(id, Arc::new(scene), centers, goal, library, query, request.object, None);
    }
}
