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
use srem_plan::Scene;
use tokio::sync::mpsc;

use super::execution::{self, ExecutionDone, PlanToExecute};
use super::jobs::{JobKind, off_runtime};
use super::planning::Settings;
use super::protocol::{ClientMsg, ErrorBody, MAX_MESSAGE_BYTES, ServerMsg, TeachInfo};
use super::state::AppState;
use super::{limits, scenes, teaching};

mod arm_requests;
mod executions;
mod plans;
mod scene;
mod teach;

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
        hub.tab_closed(&client).await;
        None
    });
    drop(session);
    writer.await.ok();
}

pub(super) struct Session {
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
    /// Counts this tab's changes that void its arm preview (a new plan, a new scene), so a
    /// preview asked before one and made after it is voided too.
    arm_epoch: Arc<AtomicU64>,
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
        human: super::words::human(err),
    }
}

fn core_error_body(err: &srem_plan::Error) -> ErrorBody {
    ErrorBody {
        kind: err.kind().to_string(),
        message: err.to_string(),
        span: err.span().map(|s| [s.start, s.end]),
        suggestions: err.suggestions().to_vec(),
        human: super::words::core_human(err),
    }
}

fn ids(scene: &Scene, indices: &[usize]) -> Vec<String> {
    indices.iter().map(|&i| scene.objects[i].id.clone()).collect()
}

impl Session {
    pub(super) fn new(state: AppState, tx: mpsc::Sender<ServerMsg>) -> Self {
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
            arm_epoch: Arc::new(AtomicU64::new(0)),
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
            human: None,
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
    pub(super) fn cancel_all(&self) {
        self.cancel_jobs();
        self.train_generation.fetch_add(1, Ordering::SeqCst);
    }

    pub(super) async fn welcome(&self) {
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

    pub(super) async fn handle(&mut self, text: &str) {
        let msg = match read_message(text) {
            Ok(msg) => msg,
            Err((id, message)) => return self.reply_error(id, "protocol", message).await,
        };
        match msg {
            ClientMsg::SetScene { id, scene } => self.set_scene(id, &scene, None, None).await,
            ClientMsg::Parse { id, text } => self.parse(id, text).await,
            ClientMsg::Plan { id, text, settings } => self.plan(id, &text, settings.unwrap_or_default()).await,
            ClientMsg::Cancel => self.cancel_jobs(),
            ClientMsg::Execute(request) => self.execute(request.id, request.settings, request.plan_id).await,
            ClientMsg::RecordExecution { id } => self.record_execution(id).await,
            ClientMsg::ArmStatus(m) => self.arm_request(m.id, ArmAsk::Status(m.digest)),
            ClientMsg::ArmPreview(m) => self.arm_preview(m.id).await,
            ClientMsg::ArmHome(m) => self.arm_home(m.id),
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
            ClientMsg::SaveScene {
                id,
                name,
                scene,
                overwrite,
            } => {
                let to_save = name.clone();
                let result = off_runtime(self.scenes_job(move |dir| {
                    let scene = Scene::from_value(&scene, "")?;
                    limits::check_scene(&scene)?;
                    scenes::save(dir, &to_save, &scene, overwrite)
                }))
                .await;
                match result {
                    Ok(()) => self.send(ServerMsg::Saved { id, name }).await,
                    Err(err) => {
                        let mut error = error_body(&err);
                        if err.is::<scenes::SceneExists>() {
                            error.kind = "exists".into();
                        }
                        self.send(ServerMsg::Error { id: Some(id), error }).await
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

    /// Runs `work` once the job holds a slot of its `kind` (on a thread fit for the kind, see
    /// `jobs::spawn_for`), and sends the message it returns. `work` is given the job's staleness
    /// (see `Generation`) to stop on; a job that goes stale while it waits for a slot is told
    /// `cancelled`.
    fn spawn_job(
        &self,
        id: u64,
        generation: Generation,
        kind: JobKind,
        tell_place: TellPlace,
        work: impl FnOnce(&(dyn Fn() -> bool + Sync)) -> ServerMsg + Send + 'static,
    ) {
        let tx = self.tx.clone();
        let slots = self.state.jobs.of(kind).clone();
        let job = move || {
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
        };
        if let Err(err) = super::jobs::spawn_for(kind, job) {
            let err = anyhow::anyhow!("the server could not start a thread for this job: {err}");
            // The socket's queue is full only when the tab has stopped reading.
            self.tx
                .try_send(ServerMsg::Error {
                    id: Some(id),
                    error: error_body(&err),
                })
                .ok();
        }
    }

    async fn send_error(&self, id: u64, err: &anyhow::Error) {
        self.send(ServerMsg::Error {
            id: Some(id),
            error: error_body(err),
        })
        .await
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
    /// With the digest of the preview the page shows.
    Status(Option<String>),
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

/// The value in `slot` (a poisoned lock still holds a whole value: it is only ever replaced).
fn get<T>(slot: &Mutex<Option<Arc<T>>>) -> Option<Arc<T>> {
    slot.lock().unwrap_or_else(std::sync::PoisonError::into_inner).clone()
}

/// Replaces the value in `slot`.
fn set<T>(slot: &Mutex<Option<Arc<T>>>, value: Option<Arc<T>>) {
    *slot.lock().unwrap_or_else(std::sync::PoisonError::into_inner) = value;
}
