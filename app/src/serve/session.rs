//! One browser tab's session: its scene, and its plan, landscape, sampling and training jobs.
//!
//! Requests are read in order. Jobs run on blocking threads (off the async runtime); each kind has
//! a generation counter, and a newer request of the kind (or `cancel` / `cancel_training`, or the
//! tab closing) bumps it, which the running job sees between steps and stops.
//! A message that is malformed, unknown or too long gets an `error` reply; the connection stays up.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use axum::extract::ws::{Message, WebSocket};
use futures_util::{SinkExt as _, StreamExt as _};
use serde_json::Value;
use srem_core::{Goal, Grounded, Scene, Term};
use tokio::sync::mpsc;

use super::execution::{self, ExecuteSettings, ExecutionDone, PlanToExecute};
use super::jobs::{Slots, off_runtime};
use super::planning::{self, Settings};
use super::protocol::{
    ClientMsg, ConceptLandscapeRequest, ErrorBody, MAX_MESSAGE_BYTES, PhraseGrounding, ServerMsg, TeachInfo, TermInfo,
};
use super::state::AppState;
use super::{limits, scenes, teaching};

/// Frames per `frames` message (the winning chain's trajectory, sent once the sampler is done).
const FRAMES_PER_MESSAGE: usize = 50;
/// Default landscape resolution.
const DEFAULT_CELLS: usize = 64;

/// Serves one WebSocket connection until it closes.
pub(super) async fn run(socket: WebSocket, state: AppState) {
    let (mut sink, mut stream) = socket.split();
    let (tx, mut rx) = mpsc::channel::<ServerMsg>(64);
    let writer = tokio::spawn(async move {
        while let Some(msg) = rx.recv().await {
            let text = match serde_json::to_string(&msg) {
                Ok(text) => text,
                Err(err) => format!(r#"{{"type":"error","id":null,"error":{{"kind":"internal","message":"{err}"}}}}"#),
            };
            if sink.send(Message::Text(text.into())).await.is_err() {
                break;
            }
        }
    });
    let mut library_changed = state.library_changed.subscribe();
    let mut arm_status = state.config.arm.as_ref().map(|hub| hub.status());
    let mut session = Session::new(state, tx);
    session.welcome().await;
    let mut listening = true;
    loop {
        let message = tokio::select! {
            message = stream.next() => message,
            // The arm's status changed (a poll, a run, another tab): the Arm panel follows (`id` 0).
            changed = async { arm_status.as_mut()?.changed().await.ok() }, if arm_status.is_some() => {
                match (changed, &arm_status) {
                    (Some(()), Some(rx)) => {
                        let status = rx.borrow().clone();
                        session.send(ServerMsg::ArmState { id: 0, status, checks: Vec::new() }).await;
                    }
                    _ => arm_status = None,
                }
                continue;
            }
            // The library changed (this tab or another): the concept list follows (`id` 0: unasked).
            changed = library_changed.recv(), if listening => {
                match changed {
                    Err(tokio::sync::broadcast::error::RecvError::Closed) => listening = false,
                    _ => session.send_concepts(0).await,
                }
                continue;
            }
        };
        let Some(Ok(message)) = message else { break };
        match message {
            Message::Text(text) => session.handle(text.as_str()).await,
            Message::Binary(_) => {
                session
                    .reply_error(None, "protocol", "binary messages are not understood; send JSON text")
                    .await
            }
            Message::Close(_) => break,
            Message::Ping(_) | Message::Pong(_) => {}
        }
    }
    session.cancel_all();
    session.arm_job(|hub, client| async move {
        hub.disarm_for(&client, "the tab closed").await;
        None
    });
    drop(session);
    writer.await.ok();
}

struct Session {
    state: AppState,
    /// This tab, as the arm's driver knows it (`tab-N`).
    client: String,
    scene: Arc<Scene>,
    tx: mpsc::Sender<ServerMsg>,
    plan_generation: Arc<AtomicU64>,
    landscape_generation: Arc<AtomicU64>,
    samples_generation: Arc<AtomicU64>,
    record_generation: Arc<AtomicU64>,
    train_generation: Arc<AtomicU64>,
    execute_generation: Arc<AtomicU64>,
    /// The last plan finished on the current scene: what `execute` carries out.
    last_plan: Arc<Mutex<Option<Arc<PlanToExecute>>>>,
    /// The last execution finished on the current scene: what `record_execution` records.
    last_execution: Arc<Mutex<Option<Arc<ExecutionDone>>>>,
}

fn error_body(err: &anyhow::Error) -> ErrorBody {
    let json = crate::errors::error_json(err);
    let body = &json["error"];
    ErrorBody {
        kind: body["kind"].as_str().unwrap_or("input").to_string(),
        message: body["message"].as_str().unwrap_or_default().to_string(),
        span: body["span"]
            .as_array()
            .and_then(|a| Some([a.first()?.as_u64()? as usize, a.get(1)?.as_u64()? as usize])),
        suggestions: serde_json::from_value(body["suggestions"].clone()).unwrap_or_default(),
    }
}

fn core_error_body(err: &srem_core::Error) -> ErrorBody {
    ErrorBody {
        kind: err.kind().to_string(),
        message: err.to_string(),
        span: err.span().map(|s| [s.start, s.end]),
        suggestions: err.suggestions().to_vec(),
    }
}

fn ids(scene: &Scene, indices: &[usize]) -> Vec<String> {
    indices.iter().map(|&i| scene.objects[i].id.clone()).collect()
}

impl Session {
    fn new(state: AppState, tx: mpsc::Sender<ServerMsg>) -> Self {
        let scene = Arc::new(state.config.default_scene.clone());
        static TABS: AtomicU64 = AtomicU64::new(0);
        Session {
            client: format!("tab-{}", TABS.fetch_add(1, Ordering::SeqCst) + 1),
            state,
            scene,
            tx,
            plan_generation: Arc::new(AtomicU64::new(0)),
            landscape_generation: Arc::new(AtomicU64::new(0)),
            samples_generation: Arc::new(AtomicU64::new(0)),
            record_generation: Arc::new(AtomicU64::new(0)),
            train_generation: Arc::new(AtomicU64::new(0)),
            execute_generation: Arc::new(AtomicU64::new(0)),
            last_plan: Arc::new(Mutex::new(None)),
            last_execution: Arc::new(Mutex::new(None)),
        }
    }

    async fn send(&self, msg: ServerMsg) {
        // The writer only stops when the socket is gone; then there is no one to tell.
        self.tx.send(msg).await.ok();
    }

    async fn reply_error(&self, id: Option<u64>, kind: &str, message: impl Into<String>) {
        let error = ErrorBody {
            kind: kind.to_string(),
            message: message.into(),
            span: None,
            suggestions: Vec::new(),
        };
        self.send(ServerMsg::Error { id, error }).await;
    }

    /// Stops the plan, the landscape, the samples, the recording and the execution (a newer scene
    /// or `cancel` makes them moot); an execution's arm stops where it is.
    fn cancel_jobs(&self) {
        self.execute_generation.fetch_add(1, Ordering::SeqCst);
        self.plan_generation.fetch_add(1, Ordering::SeqCst);
        self.landscape_generation.fetch_add(1, Ordering::SeqCst);
        self.samples_generation.fetch_add(1, Ordering::SeqCst);
        self.record_generation.fetch_add(1, Ordering::SeqCst);
    }

    /// Stops every job, training too (the tab is closing).
    fn cancel_all(&self) {
        self.cancel_jobs();
        self.train_generation.fetch_add(1, Ordering::SeqCst);
    }

    async fn welcome(&self) {
        let dir = self.state.config.scenes_dir.clone();
        let scenes_folder = std::path::absolute(&dir)
            .unwrap_or_else(|_| dir.clone())
            .display()
            .to_string();
        let scenes = off_runtime(move || scenes::list(&dir)).await.unwrap_or_default();
        let concepts = teaching::concept_summaries(&self.state.library());
        let dir = self.state.config.library_dir.as_ref();
        let teach = TeachInfo {
            library: dir.map(|d| d.display().to_string()),
            writable: dir.is_some(),
            examples: [*teaching::EXAMPLES.start(), *teaching::EXAMPLES.end()],
        };
        let scene = serde_json::to_value(&*self.scene).unwrap_or(Value::Null);
        let suites = super::random_scene::random_scene_suites();
        self.send(ServerMsg::Welcome {
            scene,
            scenes,
            scenes_folder,
            concepts,
            settings: Settings::default(),
            suites,
            teach,
            robot: Box::new(execution::RobotInfo::simulated()),
            arm: self.state.config.arm.as_ref().map(|hub| hub.info()),
        })
        .await;
    }

    async fn handle(&mut self, text: &str) {
        let msg = match read_message(text) {
            Ok(msg) => msg,
            Err((id, message)) => return self.reply_error(id, "protocol", message).await,
        };
        match msg {
            ClientMsg::SetScene { id, scene } => self.set_scene(id, &scene, None, None).await,
            ClientMsg::Parse { id, text } => self.parse(id, text).await,
            ClientMsg::Plan { id, text, settings } => self.plan(id, &text, settings.unwrap_or_default()).await,
            ClientMsg::Cancel => self.cancel_jobs(),
            ClientMsg::Execute(request) => self.execute(request.id, request.settings).await,
            ClientMsg::RecordExecution { id } => self.record_execution(id).await,
            ClientMsg::ArmStatus(m) => self.arm_request(m.id, ArmAsk::Status),
            ClientMsg::ArmPreview(m) => self.arm_preview(m.id).await,
            ClientMsg::ArmEnable(m) => self.arm_request(
                m.id,
                ArmAsk::Enable {
                    digest: m.digest,
                    cell_clear: m.cell_clear,
                    run_all: m.run_all,
                },
            ),
            ClientMsg::ArmRun(m) => self.arm_request(
                m.id,
                ArmAsk::Run {
                    token: m.token,
                    all: m.all,
                },
            ),
            ClientMsg::ArmStop(m) => self.arm_request(m.id, ArmAsk::Stop),
            ClientMsg::ArmDisarm(m) => self.arm_request(m.id, ArmAsk::Disarm),
            ClientMsg::ArmCalibration(m) => self.arm_request(m.id, ArmAsk::Calibration),
            ClientMsg::ArmTouch(m) => self.arm_request(m.id, ArmAsk::Touch(m.index)),
            ClientMsg::ArmCalibrationSave(m) => self.arm_request(m.id, ArmAsk::SaveCalibration),
            ClientMsg::ArmFakeJog(m) => self.arm_request(m.id, ArmAsk::FakeJog(m.index)),
            ClientMsg::Look { id, camera } => {
                let scene = self.scene.clone();
                let result = off_runtime(move || execution::look(id, &scene, &camera)).await;
                match result {
                    Ok(message) => self.send(message).await,
                    Err(err) => self.send_error(id, &err).await,
                }
            }
            ClientMsg::Landscape {
                id,
                text,
                object,
                term,
                centers,
                cells,
                step,
            } => {
                self.landscape(id, &text, &object, term, centers, cells.unwrap_or(DEFAULT_CELLS), step)
                    .await
            }
            ClientMsg::ListScenes { id } => match off_runtime(self.scenes_job(scenes::list)).await {
                Ok(names) => self.send(ServerMsg::Scenes { id, names }).await,
                Err(err) => {
                    self.send(ServerMsg::Error {
                        id: Some(id),
                        error: error_body(&err),
                    })
                    .await
                }
            },
            ClientMsg::OpenScene { id, name } => match off_runtime(self.scenes_job({
                let name = name.clone();
                move |dir| scenes::open(dir, &name).and_then(|scene| limits::check_scene(&scene).map(|()| scene))
            }))
            .await
            {
                Ok(scene) => self.replace_scene(id, scene, Some(name), None).await,
                Err(err) => {
                    self.send(ServerMsg::Error {
                        id: Some(id),
                        error: error_body(&err),
                    })
                    .await
                }
            },
            ClientMsg::SaveScene { id, name, scene } => {
                let to_save = name.clone();
                let result = off_runtime(self.scenes_job(move |dir| {
                    let scene = Scene::from_value(&scene, "")?;
                    limits::check_scene(&scene)?;
                    scenes::save(dir, &to_save, &scene)
                }))
                .await;
                match result {
                    Ok(()) => self.send(ServerMsg::Saved { id, name }).await,
                    Err(err) => {
                        self.send(ServerMsg::Error {
                            id: Some(id),
                            error: error_body(&err),
                        })
                        .await
                    }
                }
            }
            ClientMsg::RandomScene { id, suite, seed } => match super::random_scene::random_scene(&suite, seed) {
                Ok((scene, instruction)) => self.replace_scene(id, scene, None, Some(instruction)).await,
                Err(err) => {
                    self.send(ServerMsg::Error {
                        id: Some(id),
                        error: error_body(&err),
                    })
                    .await
                }
            },
            ClientMsg::Train {
                id,
                examples,
                seed,
                steps,
            } => self.train(id, examples, seed, steps).await,
            ClientMsg::CancelTraining => {
                self.train_generation.fetch_add(1, Ordering::SeqCst);
            }
            ClientMsg::ListConcepts { id } => self.send_concepts(id).await,
            ClientMsg::RemoveConcept { id, name } => {
                let result = match self.library_dir() {
                    Ok(dir) => {
                        let state = self.state.clone();
                        off_runtime(move || teaching::remove(&state, &dir, &name)).await
                    }
                    Err(err) => Err(err),
                };
                self.after_library_change(id, result).await
            }
            ClientMsg::RenameConcept {
                id,
                name,
                new_name,
                words,
            } => {
                let result = match self.library_dir() {
                    Ok(dir) => {
                        let state = self.state.clone();
                        off_runtime(move || teaching::rename(&state, &dir, &name, &new_name, words)).await
                    }
                    Err(err) => Err(err),
                };
                self.after_library_change(id, result).await
            }
            ClientMsg::ConceptSamples {
                id,
                name,
                count,
                n_members,
                seed,
            } => {
                self.concept_samples(id, name, count.unwrap_or(8), n_members.unwrap_or(4), seed)
                    .await
            }
            ClientMsg::ConceptLandscape { id, request } => self.concept_landscape(id, request).await,
            ClientMsg::RecordPlan { id, text, settings } => {
                self.record_plan(id, text, settings.unwrap_or_default()).await
            }
            ClientMsg::SaveExamples { id, examples } => {
                let result = match self.library_dir() {
                    Ok(dir) => {
                        let state = self.state.clone();
                        off_runtime(move || {
                            let set = teaching::checked_example_set(&examples, &dir)?;
                            teaching::save_examples(&state, &dir, &set)?;
                            Ok(set.concept)
                        })
                        .await
                    }
                    Err(err) => Err(err),
                };
                match result {
                    Ok(name) => self.send(ServerMsg::ExamplesSaved { id, name }).await,
                    Err(err) => self.send_error(id, &err).await,
                }
            }
        }
    }

    /// Runs `work` on a blocking thread once the job holds one of `slots`, and sends the message
    /// it returns. `work` is given the job's staleness (see `Generation`) to stop on; a job that
    /// goes stale while it waits for a slot is told `cancelled`.
    fn spawn_job(
        &self,
        id: u64,
        generation: Generation,
        slots: Arc<Slots>,
        tell_place: TellPlace,
        work: impl FnOnce(&(dyn Fn() -> bool + Sync)) -> ServerMsg + Send + 'static,
    ) {
        let tx = self.tx.clone();
        tokio::task::spawn_blocking(move || {
            let stale = || generation.is_stale();
            let mut queued = |position| {
                if tell_place == TellPlace::Yes {
                    tx.blocking_send(ServerMsg::Queued { id, position }).ok();
                }
            };
            let Some(_slot) = slots.acquire(&stale, &mut queued) else {
                tx.blocking_send(ServerMsg::Cancelled { id }).ok();
                return;
            };
            tx.blocking_send(work(&stale)).ok();
        });
    }

    async fn send_error(&self, id: u64, err: &anyhow::Error) {
        self.send(ServerMsg::Error {
            id: Some(id),
            error: error_body(err),
        })
        .await
    }

    /// `work` on the scenes folder, ready for `off_runtime`.
    fn scenes_job<T>(
        &self,
        work: impl FnOnce(&std::path::Path) -> anyhow::Result<T> + Send + 'static,
    ) -> impl FnOnce() -> anyhow::Result<T> + Send + 'static {
        let dir = self.state.config.scenes_dir.clone();
        move || work(&dir)
    }

    /// The folder teaching writes into, or why there is none.
    fn library_dir(&self) -> anyhow::Result<std::path::PathBuf> {
        self.state
            .config
            .library_dir
            .clone()
            .ok_or_else(|| anyhow::anyhow!("this server has no library folder to change; start it with --library DIR"))
    }

    async fn send_concepts(&self, id: u64) {
        let concepts = teaching::concept_summaries(&self.state.library());
        self.send(ServerMsg::Concepts { id, concepts }).await
    }

    async fn after_library_change(&self, id: u64, result: anyhow::Result<()>) {
        match result {
            Ok(()) => self.send_concepts(id).await,
            Err(err) => self.send_error(id, &err).await,
        }
    }

    async fn train(&self, id: u64, examples: Value, seed: u64, steps: Option<usize>) {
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
        let slots = self.state.train_slots.clone();
        self.spawn_job(id, generation, slots, TellPlace::Yes, move |stale| {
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

    async fn execute(&self, id: u64, settings: ExecuteSettings) {
        let generation = Generation::next(&self.execute_generation);
        if let Err(err) = settings.validate() {
            return self.send_error(id, &err).await;
        }
        // Only a plan of the scene the tab holds now (a plan that ended as the scene changed is not).
        let Some(planned) = get(&self.last_plan).filter(|p| Arc::ptr_eq(&p.scene, &self.scene)) else {
            return self
                .reply_error(
                    Some(id),
                    "input",
                    "there is no plan of this scene to execute: plan an instruction first",
                )
                .await;
        };
        let (library, tx, last_execution) = (self.state.library(), self.tx.clone(), self.last_execution.clone());
        let slots = self.state.plan_slots.clone();
        self.spawn_job(id, generation, slots, TellPlace::No, move |stale| {
            let result = execution::run(id, &planned, &library, settings, &tx, stale);
            job_reply(id, result, |(message, done)| {
                if !stale() {
                    set(&last_execution, Some(Arc::new(done)));
                }
                message
            })
        });
    }

    /// Runs `work` on the arm (when the server has one) as a task of its own, so that a run in
    /// progress never holds up this tab's other requests (Stop above all); sends what it returns.
    fn arm_job<F>(&self, work: impl FnOnce(Arc<super::arm::ArmHub>, String) -> F)
    where
        F: std::future::Future<Output = Option<ServerMsg>> + Send + 'static,
    {
        let Some(hub) = self.state.config.arm.clone() else {
            return;
        };
        let tx = self.tx.clone();
        let job = work(hub, self.client.clone());
        tokio::spawn(async move {
            if let Some(message) = job.await {
                tx.send(message).await.ok();
            }
        });
    }

    /// A request to the arm; `error` when the server has none.
    fn arm_request(&self, id: u64, ask: ArmAsk) {
        if self.state.config.arm.is_none() {
            let tx = self.tx.clone();
            tokio::spawn(async move {
                let error = ErrorBody {
                    kind: "input".into(),
                    message: "this server drives no arm; start it with --arm arm.toml (or --arm fake)".into(),
                    span: None,
                    suggestions: Vec::new(),
                };
                tx.send(ServerMsg::Error { id: Some(id), error }).await.ok();
            });
            return;
        }
        self.arm_job(move |hub, client| async move {
            let result = match ask {
                ArmAsk::Status => Ok(ServerMsg::ArmState {
                    id,
                    checks: hub.checks(None).await,
                    status: hub.status().borrow().clone(),
                }),
                ArmAsk::Enable {
                    digest,
                    cell_clear,
                    run_all,
                } => hub
                    .enable(&client, &digest, cell_clear, run_all)
                    .await
                    .map(|token| ServerMsg::ArmArmed { id, token }),
                ArmAsk::Run { token, all } => hub.run(&client, &token, all).await.and_then(|(report, scene)| {
                    let scene = scene.map(|s| serde_json::to_value(&s)).transpose()?;
                    Ok(ServerMsg::ArmRan { id, report, scene })
                }),
                ArmAsk::Stop => hub.stop().await.map(|()| ServerMsg::ArmStopped { id }),
                ArmAsk::Calibration => Ok(ServerMsg::ArmCalibration {
                    id,
                    session: hub.calibration().await,
                    saved: None,
                }),
                ArmAsk::Touch(index) => hub.touch(index).await.map(|session| ServerMsg::ArmCalibration {
                    id,
                    session,
                    saved: None,
                }),
                ArmAsk::SaveCalibration => {
                    hub.save_calibration()
                        .await
                        .map(|(session, saved)| ServerMsg::ArmCalibration {
                            id,
                            session,
                            saved: Some(saved),
                        })
                }
                ArmAsk::FakeJog(index) => hub.fake_jog(index).await.map(|session| ServerMsg::ArmCalibration {
                    id,
                    session,
                    saved: None,
                }),
                ArmAsk::Disarm => {
                    hub.disarm_for(&client, "the page disarmed").await;
                    Ok(ServerMsg::ArmState {
                        id,
                        checks: Vec::new(),
                        status: hub.status().borrow().clone(),
                    })
                }
            };
            Some(result.unwrap_or_else(|err| ServerMsg::Error {
                id: Some(id),
                error: error_body(&err),
            }))
        });
    }

    /// Previews this tab's last plan of its current scene on the arm.
    async fn arm_preview(&self, id: u64) {
        if self.state.config.arm.is_none() {
            return self.arm_request(id, ArmAsk::Status);
        }
        let Some(planned) = get(&self.last_plan).filter(|p| Arc::ptr_eq(&p.scene, &self.scene)) else {
            return self
                .reply_error(
                    Some(id),
                    "input",
                    "there is no plan of this scene to preview: plan an instruction first",
                )
                .await;
        };
        self.arm_job(move |hub, client| async move {
            Some(
                match hub.preview(&client, &planned.scene, &planned.plan.actions).await {
                    Ok(preview) => ServerMsg::ArmPreview {
                        id,
                        preview: Box::new(preview),
                    },
                    Err(err) => ServerMsg::Error {
                        id: Some(id),
                        error: error_body(&err),
                    },
                },
            )
        });
    }

    /// This tab's arm preview and token are void (its scene or plan changed).
    fn arm_invalidate(&self, why: &'static str) {
        self.arm_job(move |hub, client| async move {
            hub.invalidate_for(&client, why).await;
            None
        });
    }

    async fn record_execution(&self, id: u64) {
        let Some(done) = get(&self.last_execution) else {
            return self
                .reply_error(
                    Some(id),
                    "input",
                    "there is no execution of this scene to record: execute a plan first",
                )
                .await;
        };
        let library = self.state.library();
        let generation = Generation::next(&self.record_generation);
        let slots = self.state.plan_slots.clone();
        self.spawn_job(id, generation, slots, TellPlace::No, move |_| {
            let result = execution::recording(&done, &library).map(Some);
            job_reply(id, result, |bytes| ServerMsg::Recording {
                id,
                file_name: "execution.rrd".to_string(),
                rrd_base64: crate::files::base64(&bytes),
            })
        });
    }

    async fn record_plan(&self, id: u64, text: String, settings: Settings) {
        let grounded = match self.grounded(&text) {
            Ok(found) => found,
            Err(error) => return self.send(ServerMsg::Error { id: Some(id), error }).await,
        };
        let (scene, library) = (self.scene.clone(), self.state.library());
        let generation = Generation::next(&self.record_generation);
        let slots = self.state.plan_slots.clone();
        self.spawn_job(id, generation, slots, TellPlace::No, move |stale| {
            let result = planning::recording(&scene, grounded, &library, &settings, stale);
            job_reply(id, result, |bytes| ServerMsg::Recording {
                id,
                file_name: format!("plan-seed{}.rrd", settings.seed),
                rrd_base64: crate::files::base64(&bytes),
            })
        });
    }

    async fn concept_samples(&self, id: u64, name: String, count: usize, n_members: usize, seed: u64) {
        let generation = Generation::next(&self.samples_generation);
        let library = self.state.library();
        let slots = self.state.plan_slots.clone();
        self.spawn_job(id, generation, slots, TellPlace::No, move |stale| {
            let result = teaching::concept_samples(&library, &name, count, n_members, seed, stale);
            job_reply(id, result, |samples| ServerMsg::ConceptSamples { id, name, samples })
        });
    }

    async fn concept_landscape(&self, id: u64, request: ConceptLandscapeRequest) {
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
        let query = srem_core::LandscapeQuery {
            object_idx,
            term_idx: Some(0),
            n_cells: request.cells.unwrap_or(DEFAULT_CELLS),
        };
        let centers = scene.centers();
        self.spawn_landscape(id, Arc::new(scene), centers, goal, library, query, request.object, None);
    }

    async fn set_scene(&mut self, id: u64, scene: &Value, name: Option<String>, instruction: Option<String>) {
        match Scene::from_value(scene, "") {
            Ok(scene) => match limits::check_scene(&scene) {
                Ok(()) => self.replace_scene(id, scene, name, instruction).await,
                Err(err) => self.send_error(id, &err).await,
            },
            Err(err) => {
                self.send(ServerMsg::Error {
                    id: Some(id),
                    error: core_error_body(&err),
                })
                .await
            }
        }
    }

    async fn replace_scene(&mut self, id: u64, scene: Scene, name: Option<String>, instruction: Option<String>) {
        self.cancel_jobs();
        // A plan or an execution of the old scene is not one of the new scene; nor is the arm's
        // preview of it, nor a token armed for it.
        set(&self.last_plan, None);
        set(&self.last_execution, None);
        self.arm_invalidate("the scene changed");
        let value = serde_json::to_value(&scene).unwrap_or(Value::Null);
        self.scene = Arc::new(scene);
        self.send(ServerMsg::Scene {
            id,
            scene: value,
            name,
            instruction,
        })
        .await;
    }

    fn term_infos(&self, goal: &Goal) -> Vec<TermInfo> {
        term_infos(&self.scene, goal, &self.state.library())
    }

    fn grounded(&self, text: &str) -> Result<Grounded, ErrorBody> {
        let library = self.state.library();
        let grounded = srem_core::Instruction::read(text, &library)
            .and_then(|instruction| instruction.grounded(&self.scene))
            .map_err(|e| core_error_body(&e))?;
        if grounded.goal.terms.is_empty() {
            return Err(ErrorBody {
                kind: "parse".into(),
                message: "the instruction asks for nothing".into(),
                span: None,
                suggestions: Vec::new(),
            });
        }
        Ok(grounded)
    }

    async fn parse(&self, id: u64, text: String) {
        let scene = &self.scene;
        let library = self.state.library();
        let (instruction, mut error) = match srem_core::Instruction::read(&text, &library) {
            Ok(instruction) => (Some(instruction), None),
            Err(err) => (None, Some(core_error_body(&err))),
        };
        let mut phrases = Vec::new();
        let mut terms = Vec::new();
        if let Some(instruction) = &instruction {
            for predicate in &instruction.program().predicates {
                let nouns = match predicate {
                    srem_core::Predicate::Relation { subject, reference, .. } => vec![subject, reference],
                    srem_core::Predicate::Shape { members, .. } => vec![members],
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
        let program = instruction.and_then(|i| serde_json::to_value(i.program()).ok());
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

    async fn plan(&self, id: u64, text: &str, settings: Settings) {
        let generation = Generation::next(&self.plan_generation);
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
        // At most as many plans as the server has cores; a plan waits for one.
        let slots = self.state.plan_slots.clone();
        self.spawn_job(id, generation, slots, TellPlace::No, move |stale| {
            let mut live = super::live::LiveSink::new(id, tx.clone());
            let result = planning::plan(&scene, grounded, &library, &settings, stale, &mut live);
            job_reply(id, result, |planned| {
                let srem_core::Planned {
                    instruction,
                    goal,
                    mut plan,
                } = planned;
                // A newer scene makes this plan stale before it can be kept as the scene's.
                if !stale() {
                    let planned = PlanToExecute {
                        scene: scene.clone(),
                        program: plan.program.clone(),
                        goal,
                        instruction,
                        plan: plan.clone(),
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

    #[allow(clippy::too_many_arguments)] // One per field of the request.
    async fn landscape(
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
        let no_trajectory = srem_core::SamplerSettings {
            record_frames: false,
            ..srem_core::SamplerSettings::default()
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
        let query = srem_core::LandscapeQuery {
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
    fn spawn_landscape(
        &self,
        id: u64,
        scene: Arc<Scene>,
        centers: Vec<[f64; 2]>,
        goal: Goal,
        library: Arc<srem_core::Library>,
        query: srem_core::LandscapeQuery,
        object: String,
        step: Option<usize>,
    ) {
        let generation = Generation::next(&self.landscape_generation);
        let (term, cells) = (query.term_idx, query.n_cells);
        let slots = self.state.plan_slots.clone();
        self.spawn_job(
            id,
            generation,
            slots,
            TellPlace::No,
            move |stale| match srem_core::landscape(&scene, &centers, &goal, &library, query, stale) {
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

/// A client's message, or why it is none: the id to answer (when the message had one) and the
/// reason.
fn read_message(text: &str) -> Result<ClientMsg, (Option<u64>, String)> {
    if text.len() > MAX_MESSAGE_BYTES {
        let message = format!(
            "message of {} bytes is over the limit of {MAX_MESSAGE_BYTES} bytes",
            text.len()
        );
        return Err((None, message));
    }
    let value: Value = serde_json::from_str(text).map_err(|err| (None, format!("not a JSON message: {err}")))?;
    let id = value.get("id").and_then(Value::as_u64);
    serde_json::from_value(value).map_err(|err| (id, format!("not a message this server knows: {err}")))
}

/// One job among those of its kind (this tab's plans, say): it is stale once a newer one has
/// started, or the kind was cancelled.
struct Generation {
    counter: Arc<AtomicU64>,
    generation: u64,
}

impl Generation {
    /// Starts the next job of `counter`'s kind, which makes the ones before it stale.
    fn next(counter: &Arc<AtomicU64>) -> Generation {
        Generation {
            counter: counter.clone(),
            generation: counter.fetch_add(1, Ordering::SeqCst) + 1,
        }
    }

    fn is_stale(&self) -> bool {
        self.counter.load(Ordering::SeqCst) != self.generation
    }
}

/// What a tab asks of the arm.
enum ArmAsk {
    Status,
    Enable {
        digest: String,
        cell_clear: bool,
        run_all: bool,
    },
    Run {
        token: String,
        all: bool,
    },
    Stop,
    Disarm,
    Calibration,
    Touch(usize),
    SaveCalibration,
    FakeJog(Option<usize>),
}

/// Whether a job waiting for a slot is told its place in the queue.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum TellPlace {
    Yes,
    No,
}

/// A background job's reply: its message when it finished, `cancelled` when a newer request
/// stopped it, its error otherwise.
fn job_reply<T>(id: u64, result: anyhow::Result<Option<T>>, done: impl FnOnce(T) -> ServerMsg) -> ServerMsg {
    match result {
        Ok(Some(value)) => done(value),
        Ok(None) => ServerMsg::Cancelled { id },
        Err(err) => ServerMsg::Error {
            id: Some(id),
            error: error_body(&err),
        },
    }
}

fn term_infos(scene: &Scene, goal: &Goal, library: &srem_core::Library) -> Vec<TermInfo> {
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

/// The value in `slot` (a poisoned lock still holds a whole value: it is only ever replaced).
fn get<T>(slot: &Mutex<Option<Arc<T>>>) -> Option<Arc<T>> {
    slot.lock().unwrap_or_else(std::sync::PoisonError::into_inner).clone()
}

/// Replaces the value in `slot`.
fn set<T>(slot: &Mutex<Option<Arc<T>>>, value: Option<Arc<T>>) {
    *slot.lock().unwrap_or_else(std::sync::PoisonError::into_inner) = value;
}
