//! The tab's planning: reading and grounding an instruction (`parse`), plans with their live
//! frames, Rerun recordings of a plan, and energy landscapes.

use std::sync::Arc;

use srem_plan::{Goal, Grounded, Scene, Term};

use super::{FRAMES_PER_MESSAGE, Generation, Session, TellPlace, core_error_body, error_body, ids, job_reply, set};
use crate::serve::execution::PlanToExecute;
use crate::serve::jobs::JobKind;
use crate::serve::planning::Settings;
use crate::serve::protocol::{ErrorBody, PhraseGrounding, ServerMsg, TermInfo};
use crate::serve::{limits, planning};

impl Session {
    pub(super) fn term_infos(&self, goal: &Goal) -> Vec<TermInfo> {
        term_infos(&self.scene, goal, &self.state.library())
    }

    pub(super) fn grounded(&self, text: &str) -> Result<Grounded, ErrorBody> {
        let library = self.state.library();
        let grounded = srem_plan::Instruction::read(text, &library)
            .and_then(|instruction| instruction.grounded(&self.scene))
            .map_err(|e| core_error_body(&e))?;
        if grounded.goal.terms.is_empty() {
            return Err(ErrorBody {
                kind: "parse".into(),
                message: "the instruction asks for nothing".into(),
                span: None,
                suggestions: Vec::new(),
                human: None,
            });
        }
        Ok(grounded)
    }

    pub(super) async fn parse(&self, id: u64, text: String) {
        let scene = &self.scene;
        let library = self.state.library();
        let (instruction, mut error) = match srem_plan::Instruction::read(&text, &library) {
            Ok(instruction) => (Some(instruction), None),
            Err(err) => (None, Some(core_error_body(&err))),
        };
        let mut phrases = Vec::new();
        let mut terms = Vec::new();
        if let Some(instruction) = &instruction {
            // The reading that grounds in the scene, when the text has two.
            let program = instruction.reading(scene).map_or(instruction.program(), |(p, _)| p);
            for predicate in &program.predicates {
                let nouns = match predicate {
                    srem_plan::Predicate::Relation { subject, reference, .. } => vec![subject, reference],
                    srem_plan::Predicate::Shape { members, .. } => vec![members],
                };
                for phrase in nouns {
                    let (ids, phrase_error) = match instruction.ground_phrase(phrase, scene) {
                        Ok(found) => (ids(scene, &found), None),
                        Err(err) => (Vec::new(), Some(core_error_body(&err))),
                    };
                    if error.is_none() {
                        error = phrase_error.clone();
                    }
                    let span = [phrase.span.start, phrase.span.end];
                    phrases.push(PhraseGrounding {
                        span,
                        text: phrase.text.clone(),
                        ids,
                        error: phrase_error,
                    });
                }
            }
            match instruction.ground(scene) {
                Ok(goal) => terms = self.term_infos(&goal),
                Err(err) => {
                    if error.is_none() {
                        error = Some(core_error_body(&err));
                    }
                }
            }
        }
        let program = instruction.and_then(|i| {
            let program = i.reading(scene).map_or(i.program(), |(p, _)| p);
            serde_json::to_value(program).ok()
        });
        self.send(ServerMsg::Parsed {
            id,
            text,
            program,
            phrases,
            terms,
            error,
        })
        .await;
    }

    /// Plans `text` on the tab's scene. A plan request also ends the tab's running execution
    /// (it answers `cancelled`): an execution belongs to the plan it started from, and a new plan
    /// means the person has moved on from that one, as it disarms the arm.
    pub(super) async fn plan(&self, id: u64, text: &str, settings: Settings) {
        let generation = Generation::next(&self.plan_generation);
        self.execute_generation
            .fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        if let Err(err) = settings.validate() {
            return self
                .send(ServerMsg::Error {
                    id: Some(id),
                    error: error_body(&err),
                })
                .await;
        }
        let grounded = match self.grounded(text) {
            Ok(found) => found,
            Err(error) => return self.send(ServerMsg::Error { id: Some(id), error }).await,
        };
        if let Err(err) = limits::check_goal(&grounded.goal, &settings.to_sampler()) {
            return self.send_error(id, &err).await;
        }
        let terms = self.term_infos(&grounded.goal);
        let movable = ids(&self.scene, &grounded.goal.movable);
        self.arm_invalidate("a new plan");
        self.send(ServerMsg::PlanStarted {
            id,
            terms,
            movable,
            settings,
        })
        .await;
        let (scene, library, tx) = (self.scene.clone(), self.state.library(), self.tx.clone());
        let last_plan = self.last_plan.clone();
        // At most as many plans (and landscapes, samples) as the server has cores; a plan waits
        // for one, never for an execution, a recording or a training (`jobs::JobKind`).
        self.spawn_job(id, generation, JobKind::Interactive, TellPlace::No, move |stale| {
            let mut live = crate::serve::live::LiveSink::new(id, tx.clone());
            let result = planning::plan(&scene, grounded, &library, &settings, stale, &mut live);
            job_reply(id, result, |planned| {
                let mut plan = planned.plan.clone();
                // A newer scene makes this plan stale before it can be kept as the scene's.
                if !stale() {
                    let planned = PlanToExecute {
                        plan_id: id,
                        scene: scene.clone(),
                        planned,
                    };
                    set(&last_plan, Some(Arc::new(planned)));
                }
                let frames = std::mem::take(&mut plan.frames);
                for chunk in frames.chunks(FRAMES_PER_MESSAGE) {
                    let message = ServerMsg::Frames {
                        id,
                        frames: chunk.to_vec(),
                    };
                    // Once the tab is gone (the send fails), no message reaches it anyway.
                    if stale() || tx.blocking_send(message).is_err() {
                        return ServerMsg::Cancelled { id };
                    }
                }
                ServerMsg::PlanDone {
                    id,
                    plan,
                    n_frames: frames.len(),
                }
            })
        });
    }

    pub(super) async fn record_plan(&self, id: u64, text: String, settings: Settings) {
        let grounded = match self.grounded(&text) {
            Ok(found) => found,
            Err(error) => return self.send(ServerMsg::Error { id: Some(id), error }).await,
        };
        let (scene, library) = (self.scene.clone(), self.state.library());
        let generation = Generation::next(&self.record_generation);
        self.spawn_job(id, generation, JobKind::Recording, TellPlace::No, move |stale| {
            let result = planning::recording(&scene, grounded, &library, &settings, stale);
            job_reply(id, result, |bytes| ServerMsg::Recording {
                id,
                file_name: format!("plan-seed{}.rrd", settings.seed),
                rrd_base64: crate::files::base64(&bytes),
            })
        });
    }

    #[allow(clippy::too_many_arguments)] // One per field of the request.
    pub(super) async fn landscape(
        &self,
        id: u64,
        text: &str,
        object: &str,
        term: Option<usize>,
        centers: Option<Vec<[f64; 2]>>,
        cells: usize,
        step: Option<usize>,
    ) {
        let goal = match self.grounded(text) {
            Ok(grounded) => grounded.goal,
            Err(error) => return self.send(ServerMsg::Error { id: Some(id), error }).await,
        };
        let no_trajectory = srem_plan::SamplerSettings {
            record_frames: false,
            ..srem_plan::SamplerSettings::default()
        };
        if let Err(err) = limits::check_goal(&goal, &no_trajectory) {
            return self.send_error(id, &err).await;
        }
        let Some(object_idx) = self.scene.index_of(object) else {
            return self
                .reply_error(Some(id), "input", format!("no object {object:?} in the scene"))
                .await;
        };
        let centers = centers.unwrap_or_else(|| self.scene.centers());
        if centers.len() != self.scene.objects.len() || centers.iter().flatten().any(|v| !v.is_finite()) {
            let message = format!("centers: expected {} finite [x, y] pairs", self.scene.objects.len());
            return self.reply_error(Some(id), "input", message).await;
        }
        let query = srem_plan::LandscapeQuery {
            object_idx,
            term_idx: term,
            n_cells: cells,
        };
        let library = self.state.library();
        self.spawn_landscape(
            id,
            self.scene.clone(),
            centers,
            goal,
            library,
            query,
            object.to_string(),
            step,
        );
    }

    /// Evaluates a landscape on a blocking thread and sends it; a newer landscape cancels it.
    #[allow(clippy::too_many_arguments)] // The landscape's inputs, and what the reply echoes.
    pub(super) fn spawn_landscape(
        &self,
        id: u64,
        scene: Arc<Scene>,
        centers: Vec<[f64; 2]>,
        goal: Goal,
        library: Arc<srem_plan::Library>,
        query: srem_plan::LandscapeQuery,
        object: String,
        step: Option<usize>,
    ) {
        let generation = Generation::next(&self.landscape_generation);
        let (term, cells) = (query.term_idx, query.n_cells);
        self.spawn_job(
            id,
            generation,
            JobKind::Interactive,
            TellPlace::No,
            move |stale| match srem_plan::landscape(&scene, &centers, &goal, &library, query, stale) {
                Ok(Some(l)) => {
                    let range = l.energy_range();
                    ServerMsg::Landscape {
                        id,
                        object,
                        term,
                        step,
                        cells,
                        x_range: l.x_range,
                        y_range: l.y_range,
                        energy: l.energy,
                        grad: l.grad,
                        range,
                    }
                }
                Ok(None) => ServerMsg::Cancelled { id },
                Err(err) => ServerMsg::Error {
                    id: Some(id),
                    error: core_error_body(&err),
                },
            },
        );
    }
}

fn term_infos(scene: &Scene, goal: &Goal, library: &srem_plan::Library) -> Vec<TermInfo> {
    goal.terms
        .iter()
        .map(|term| {
            let threshold = library.get(term.concept()).and_then(|c| c.card.threshold);
            match term {
                Term::Relation {
                    concept,
                    subjects,
                    references,
                } => TermInfo {
                    concept: concept.clone(),
                    kind: "relation",
                    subjects: ids(scene, subjects),
                    references: ids(scene, references),
                    members: Vec::new(),
                    threshold,
                },
                Term::Shape { concept, members } => TermInfo {
                    concept: concept.clone(),
                    kind: "shape",
                    subjects: Vec::new(),
                    references: Vec::new(),
                    members: ids(scene, members),
                    threshold,
                },
            }
        })
        .collect()
}
