//! The WebSocket JSON protocol between the page and the server: one JSON object per text
//! message, tagged by `"type"`. Requests that get a reply carry an `id` the reply repeats.
//!
//! Nothing in a message is used as a file path; a scene `name` is checked by `scenes::path_of`, a
//! concept name by `srem_plan::is_concept_name` before it names files in the library folder.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use srem_plan::{Frame, LiveFrame, Plan, TermConflict};

use super::planning::Settings;
use super::teaching::ConceptSample;

pub use super::limits::MAX_MESSAGE_BYTES;

/// A `concept_landscape` request's fields but its id.
#[derive(Debug, Clone, Deserialize)]
pub struct ConceptLandscapeRequest {
    /// The concept.
    pub name: String,
    /// A version-1 scene.
    pub scene: Value,
    /// Subject ids (relations).
    #[serde(default)]
    pub subjects: Vec<String>,
    /// Reference ids (relations).
    #[serde(default)]
    pub references: Vec<String>,
    /// Member ids (shapes).
    #[serde(default)]
    pub members: Vec<String>,
    /// The object moved over the grid.
    pub object: String,
    /// Cells per axis (default 64).
    #[serde(default)]
    pub cells: Option<usize>,
}

/// An `execute` request's fields.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExecuteMsg {
    /// Request id.
    pub id: u64,
    /// Loop, its settings and the replay speed.
    #[serde(default)]
    pub settings: super::execution_types::ExecuteSettings,
    /// The `plan` request whose plan the page means to execute; refused unless it is the plan
    /// the server holds for the tab's scene (absent: whichever that is).
    #[serde(default)]
    pub plan_id: Option<u64>,
}

/// A request with nothing but its id (any other field is refused).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdOnly {
    /// Request id.
    pub id: u64,
}

/// `arm_status`: the arm's status and every arming check, for the preview the page shows.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmStatusMsg {
    /// Request id.
    pub id: u64,
    /// The digest of the preview the page shows, so "preview digest matches" judges it; absent:
    /// none is shown.
    #[serde(default)]
    pub digest: Option<String>,
}

/// `arm_enable`: arm for the preview the person saw.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmEnableMsg {
    /// Request id.
    pub id: u64,
    /// The digest of the preview shown.
    pub digest: String,
    /// The person confirmed that the cell is clear.
    pub cell_clear: bool,
    /// The person confirmed "run all".
    #[serde(default)]
    pub run_all: bool,
}

/// `arm_run`: the next program, or all.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmRunMsg {
    /// Request id.
    pub id: u64,
    /// The token from arming.
    pub token: String,
    /// Every remaining program (needs a run-all token).
    #[serde(default)]
    pub all: bool,
}

/// `arm_touch`: the tool touches the config's marked table point `index` now.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmTouchMsg {
    /// Request id.
    pub id: u64,
    /// Which marked point (0-based, in the config's order).
    pub index: usize,
}

/// `arm_fake_jog`: a fake arm's tool moves onto marked point `index`, or back to where it started
/// when there is none (only with `--arm fake` or `fake-ros`: a stand-in for the hand on a real arm).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmFakeJogMsg {
    /// Request id.
    pub id: u64,
    /// Which marked point; absent: the start.
    #[serde(default)]
    pub index: Option<usize>,
}

/// What the page sends.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ClientMsg {
    /// Replace this tab's scene (after an edit, an open, an upload, an accepted plan).
    SetScene {
        /// Request id.
        #[serde(default)]
        id: u64,
        /// A version-1 scene.
        scene: Value,
    },
    /// Parse and ground an instruction in this tab's scene.
    Parse {
        /// Request id.
        id: u64,
        /// The instruction.
        text: String,
    },
    /// Carry this tab's last plan out in the simulator (the plan must be of the tab's current
    /// scene); cancels any execution still running for this tab. `cancel` stops it.
    /// Only `id` and `settings`: any other field is refused, so no request names a pose, a
    /// joint, a limit or an address.
    Execute(ExecuteMsg),
    /// The arm's status and every arming check (with `--arm`).
    ArmStatus(ArmStatusMsg),
    /// Preview this tab's last plan on the arm: the exact programs, the tool path, the durations.
    ArmPreview(IdOnly),
    /// Preview the way home from where the arm is (after a Stop or an unfinished run): a
    /// validated plan, armed and run like any preview; the page names no pose.
    ArmHome(IdOnly),
    /// Arm for the preview with a digest, the cell confirmed clear.
    ArmEnable(ArmEnableMsg),
    /// Run the next program (or all) with the token.
    ArmRun(ArmRunMsg),
    /// Stop the arm's program (not an emergency stop; needs no token).
    ArmStop(IdOnly),
    /// Drop this tab's token.
    ArmDisarm(IdOnly),
    /// The calibration being touched: the marked points, what was read, the fit.
    ArmCalibration(IdOnly),
    /// Record where the tool is as touching a marked point (any token is dropped first).
    ArmTouch(ArmTouchMsg),
    /// Put the touched calibration in force and write it to the config file.
    ArmCalibrationSave(IdOnly),
    /// Move a fake arm's tool onto a marked point, or home (fakes only).
    ArmFakeJog(ArmFakeJogMsg),
    /// A Rerun recording of this tab's last execution.
    RecordExecution {
        /// Request id.
        id: u64,
    },
    /// Render this tab's scene through one of the simulator's cameras and perceive it.
    Look {
        /// Request id.
        id: u64,
        /// `top`, `front`, `left`, `right` (the D415 views) or `heightmap` (the fused top-down
        /// view the planner's perception uses).
        camera: String,
    },
    /// Plan the instruction; cancels any plan still running for this tab.
    Plan {
        /// Request id.
        id: u64,
        /// The instruction.
        text: String,
        /// Sampler settings; the defaults when absent.
        #[serde(default)]
        settings: Option<Settings>,
    },
    /// Stop this tab's running plan and landscape.
    Cancel,
    /// The energy landscape of one object; cancels an older landscape still running.
    Landscape {
        /// Request id.
        id: u64,
        /// The instruction whose goal is evaluated.
        text: String,
        /// Id of the object moved over the grid.
        object: String,
        /// Index of the goal term, or absent / null for the total.
        #[serde(default)]
        term: Option<usize>,
        /// Centres of every object (a replay frame); this tab's scene when absent.
        #[serde(default)]
        centers: Option<Vec<[f64; 2]>>,
        /// Cells per axis (default 64).
        #[serde(default)]
        cells: Option<usize>,
        /// The replay iteration these centres are from, echoed back.
        #[serde(default)]
        step: Option<usize>,
    },
    /// The names of the scenes in the scenes folder.
    ListScenes {
        /// Request id.
        #[serde(default)]
        id: u64,
    },
    /// Open a scene of the scenes folder; it becomes this tab's scene.
    OpenScene {
        /// Request id.
        #[serde(default)]
        id: u64,
        /// Its name (the file is `NAME.scene.json`).
        name: String,
    },
    /// Save a scene into the scenes folder.
    SaveScene {
        /// Request id.
        #[serde(default)]
        id: u64,
        /// The name to save under.
        name: String,
        /// A version-1 scene.
        scene: Value,
        /// Replace a scene of that name already in the folder (else the save is refused, `exists`).
        #[serde(default)]
        overwrite: bool,
    },
    /// A random scene with its instruction from a benchmark generator.
    RandomScene {
        /// Request id.
        #[serde(default)]
        id: u64,
        /// The benchmark suite.
        suite: String,
        /// The generator's seed.
        #[serde(default)]
        seed: u64,
    },
    /// Train a concept from an example set into the library; cancels this tab's older training.
    Train {
        /// Request id.
        id: u64,
        /// A version-1 example set.
        examples: Value,
        /// Seed of the run.
        #[serde(default)]
        seed: u64,
        /// Optimiser steps (default: the kind's own).
        #[serde(default)]
        steps: Option<usize>,
    },
    /// Stop this tab's training; the library stays as it was.
    CancelTraining,
    /// The library's concepts.
    ListConcepts {
        /// Request id.
        #[serde(default)]
        id: u64,
    },
    /// Remove a concept from the library.
    RemoveConcept {
        /// Request id.
        #[serde(default)]
        id: u64,
        /// The concept.
        name: String,
    },
    /// Rename a concept, and replace its words when given.
    RenameConcept {
        /// Request id.
        #[serde(default)]
        id: u64,
        /// The concept.
        name: String,
        /// Its new name.
        new_name: String,
        /// Its new words; absent keeps them.
        #[serde(default)]
        words: Option<Vec<String>>,
    },
    /// Layouts drawn from one concept alone, for a gallery.
    ConceptSamples {
        /// Request id.
        id: u64,
        /// The concept.
        name: String,
        /// How many (default 8).
        #[serde(default)]
        count: Option<usize>,
        /// Members per layout, for a shape (default 4).
        #[serde(default)]
        n_members: Option<usize>,
        /// Seed of the draws.
        #[serde(default)]
        seed: u64,
    },
    /// The energy landscape of one concept over marked objects of a scene (an example).
    ConceptLandscape {
        /// Request id.
        id: u64,
        /// What it asks for.
        #[serde(flatten)]
        request: ConceptLandscapeRequest,
    },
    /// The plan of an instruction as a Rerun recording (planned again with the same settings).
    RecordPlan {
        /// Request id.
        id: u64,
        /// The instruction.
        text: String,
        /// Sampler settings; the defaults when absent.
        #[serde(default)]
        settings: Option<Settings>,
    },
    /// Save an example set into the library folder as `NAME.examples.json`.
    SaveExamples {
        /// Request id.
        #[serde(default)]
        id: u64,
        /// A version-1 example set.
        examples: Value,
    },
}

/// One goal term, described for the page.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TermInfo {
    /// The concept.
    pub concept: String,
    /// `"relation"` or `"shape"`.
    pub kind: &'static str,
    /// Subject ids (relations).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub subjects: Vec<String>,
    /// Reference ids (relations).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub references: Vec<String>,
    /// Member ids (shapes).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub members: Vec<String>,
    /// The concept's calibrated threshold, when it has one.
    pub threshold: Option<f32>,
}

/// A noun phrase of the program and what it grounds to.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PhraseGrounding {
    /// Byte span in the instruction.
    pub span: [usize; 2],
    /// The phrase.
    pub text: String,
    /// Ids of the objects it picks out (empty on an error).
    pub ids: Vec<String>,
    /// Why it grounds to nothing usable.
    pub error: Option<ErrorBody>,
}

/// An error as docs/formats.md gives it, plus where relevant the span in the instruction.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ErrorBody {
    /// Machine-readable kind (`parse`, `grounding`, `protocol`, ...).
    pub kind: String,
    /// What went wrong.
    pub message: String,
    /// Byte span in the instruction, for text errors.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub span: Option<[usize; 2]>,
    /// "Did you mean" replacements for the text at `span`, nearest first.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub suggestions: Vec<String>,
    /// The same said as a person would, where the server words it differently from `message`
    /// (`serve/words.rs`): what the page shows.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub human: Option<String>,
}

/// Where the Teach mode trains into.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TeachInfo {
    /// The library folder, as text; `None` when teaching is off.
    pub library: Option<String>,
    /// Whether concepts can be trained, renamed and removed.
    pub writable: bool,
    /// Fewest and most examples an example set may have to be trained or saved.
    pub examples: [usize; 2],
}

/// What the server sends.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ServerMsg {
    /// First message on a connection.
    Welcome {
        /// The tab's starting scene.
        scene: Value,
        /// Scenes in the scenes folder.
        scenes: Vec<String>,
        /// The scenes folder, as an absolute path (`--scenes`; default `scenes/` of the working
        /// directory the server was started in).
        scenes_folder: String,
        /// The library's concepts: name, kind, words, trained or not.
        concepts: Vec<Value>,
        /// The planner's default sampler settings.
        settings: Settings,
        /// Benchmark suites `random_scene` takes.
        suites: Vec<String>,
        /// Where teaching writes.
        teach: TeachInfo,
        /// The simulated arm, its safety box and its camera, for the 3D view.
        robot: Box<super::execution_types::RobotInfo>,
        /// The real arm (`--arm`), if the server drives one.
        arm: Option<super::arm::ArmInfo>,
    },
    /// A request failed; the connection stays up.
    Error {
        /// The request's id, when it had one.
        id: Option<u64>,
        /// What went wrong.
        error: ErrorBody,
    },
    /// The tab's scene was replaced.
    Scene {
        /// Request id.
        id: u64,
        /// The scene, as the server holds it.
        scene: Value,
        /// The scene's name, when opened from or saved to the folder.
        name: Option<String>,
        /// The instruction that came with a random scene.
        instruction: Option<String>,
    },
    /// The scene list.
    Scenes {
        /// Request id.
        id: u64,
        /// Names, sorted.
        names: Vec<String>,
    },
    /// A scene was saved.
    Saved {
        /// Request id.
        id: u64,
        /// The name it was saved under.
        name: String,
    },
    /// The parsed program and its grounding.
    Parsed {
        /// Request id.
        id: u64,
        /// The instruction parsed.
        text: String,
        /// The program, if the text parsed.
        program: Option<Value>,
        /// Every noun phrase, with what it grounds to.
        phrases: Vec<PhraseGrounding>,
        /// The goal's terms, if it grounded.
        terms: Vec<TermInfo>,
        /// The first parse or grounding error.
        error: Option<ErrorBody>,
    },
    /// A plan has started.
    PlanStarted {
        /// Request id.
        id: u64,
        /// The goal's terms.
        terms: Vec<TermInfo>,
        /// Ids of the objects that may move.
        movable: Vec<String>,
        /// The settings used.
        settings: Settings,
    },
    /// Before the sampler's first step, only when there are any: pairs of the goal's terms that
    /// cannot hold together (the plan's `conflicts`, sent early so the page can warn while it samples).
    PlanWarning {
        /// Request id.
        id: u64,
        /// The pairs, as the plan will list them.
        conflicts: Vec<TermConflict>,
    },
    /// While the sampler runs: the chain that leads its batch at one step, at most
    /// `LIVE_FRAMES_PER_SECOND` a second.
    LiveFrame {
        /// Request id.
        id: u64,
        /// The batch, the leading chain, the steps per chain and the frame.
        #[serde(flatten)]
        live: LiveFrame,
    },
    /// Once the sampler is done: some frames of the winning chain, in order (the full trajectory,
    /// for replay and scrubbing).
    Frames {
        /// Request id.
        id: u64,
        /// The frames.
        frames: Vec<Frame>,
    },
    /// The plan is done.
    PlanDone {
        /// Request id.
        id: u64,
        /// The core's plan (its frames came in the `frames` messages and are left out here).
        plan: Plan,
        /// Frames sent in all.
        n_frames: usize,
    },
    /// A plan or a landscape was cancelled by a newer request.
    Cancelled {
        /// Request id.
        id: u64,
    },
    /// An energy landscape.
    Landscape {
        /// Request id.
        id: u64,
        /// The object moved over the grid.
        object: String,
        /// The term, or null for the total.
        term: Option<usize>,
        /// The replay iteration, when the request named one.
        step: Option<usize>,
        /// Cells per axis.
        cells: usize,
        /// Extent along world x.
        x_range: [f64; 2],
        /// Extent along world y.
        y_range: [f64; 2],
        /// Row-major energies (row along x).
        energy: Vec<f32>,
        /// Gradient at each cell.
        grad: Vec<[f32; 2]>,
        /// Smallest and largest energy.
        range: [f32; 2],
    },
    /// A job waits for a slot (trainings: one at a time across every tab); sent again whenever
    /// its place changes.
    Queued {
        /// Request id.
        id: u64,
        /// Its place in the queue, 1 = next to run.
        position: usize,
    },
    /// A training run has started.
    TrainStarted {
        /// Request id.
        id: u64,
        /// The concept being trained.
        concept: String,
        /// Optimiser steps in the run.
        n_steps: usize,
    },
    /// Training progress (at most about ten a second).
    TrainProgress {
        /// Request id.
        id: u64,
        /// The report: step, n_steps, loss, energies, sample quality, and some samples.
        #[serde(flatten)]
        progress: srem_train::TrainProgress,
    },
    /// A training run has finished; the concept is in the library.
    Trained {
        /// Request id.
        id: u64,
        /// The new concept.
        concept: Value,
        /// Every concept of the library.
        concepts: Vec<Value>,
        /// Wall time of the run, seconds.
        wall_time_s: f64,
    },
    /// The library's concepts (after a list, a rename or a removal).
    Concepts {
        /// Request id.
        id: u64,
        /// Every concept.
        concepts: Vec<Value>,
    },
    /// Layouts drawn from one concept.
    ConceptSamples {
        /// Request id.
        id: u64,
        /// The concept.
        name: String,
        /// The layouts.
        samples: Vec<ConceptSample>,
    },
    /// A Rerun recording of a plan.
    Recording {
        /// Request id.
        id: u64,
        /// A file name to save it under.
        file_name: String,
        /// The `.rrd` bytes, base64.
        rrd_base64: String,
    },
    /// An example set was saved.
    ExamplesSaved {
        /// Request id.
        id: u64,
        /// The concept it teaches.
        name: String,
    },
    /// An execution has started: what it will do, and how often frames come.
    ExecuteStarted {
        /// Request id.
        id: u64,
        /// The `plan` request whose plan this carries out.
        plan_id: u64,
        /// The settings in force.
        settings: super::execution_types::ExecuteSettings,
        /// The planned pick-and-places, in order.
        actions: Vec<srem_plan::PickPlace>,
        /// The plan's goal as a version-1 scene (every object where the plan wants it).
        goal: Value,
        /// Simulated seconds between two `sim_frame`s.
        frame_interval_sim_s: f64,
    },
    /// One snapshot of the simulation (paced to the requested speed; at most 30 a wall second).
    SimFrame {
        /// Request id.
        id: u64,
        /// Simulated time, joints, suction and every object's pose.
        #[serde(flatten)]
        frame: srem_sim::Frame,
        /// The arm's link volumes at these joints, world metres: the robot model's own FK.
        links: Vec<super::execution_types::LinkCapsule>,
    },
    /// One action has ended (its badge).
    ActionDone {
        /// Request id.
        id: u64,
        /// The simulator's report of it.
        report: srem_sim::ActionReport,
    },
    /// A closed-loop round of retries starts.
    ExecutionRound {
        /// Request id.
        id: u64,
        /// The round, 2 onwards.
        round: u32,
        /// The objects it picks and places again.
        retries: Vec<String>,
    },
    /// The execution is over.
    Executed {
        /// Request id.
        id: u64,
        /// The `plan` request whose plan was carried out (its terms are the ones judged).
        plan_id: u64,
        /// docs/formats.md's `execution` object: settle, actions, final, scene, hash, time.
        execution: Box<srem_execute::ExecutionOutput>,
        /// Each term of the plan's goal judged on the executed scene.
        terms: Vec<super::execution_types::ExecutedTerm>,
        /// Frames sent.
        n_frames: usize,
    },
    /// The arm's status and its arming checks.
    ArmState {
        /// Request id (0: unasked, the status changed).
        id: u64,
        /// Connection, modes, who is armed, the last fault, progress.
        status: srem_arm::driver::ArmStatus,
        /// Every arming check, read now (empty in an unasked update).
        checks: Vec<srem_arm::driver::Check>,
    },
    /// The preview of this tab's last plan: nothing moved.
    ArmPreview {
        /// Request id.
        id: u64,
        /// The digest, the programs (exact script, tool path on the table, predicted duration).
        preview: Box<srem_arm::driver::Preview<srem_arm::driver::StepView>>,
    },
    /// Armed: the token, bound to the preview and this tab, and when it expires.
    ArmArmed {
        /// Request id.
        id: u64,
        /// The token.
        token: srem_arm::driver::ArmToken,
    },
    /// A run call ended.
    ArmRan {
        /// Request id.
        id: u64,
        /// The programs that ran to their end, and how many are left.
        report: srem_arm::driver::RunReport,
        /// The scene the fake controller's table holds now (a real arm's is unknown until seen).
        scene: Option<Value>,
    },
    /// The calibration being touched.
    ArmCalibration {
        /// Request id.
        id: u64,
        /// The marked points, what was read at each, the fit.
        session: srem_arm::driver::CalibrationSession,
        /// After a save: where it was written (or that it stays in memory, for a fake).
        saved: Option<String>,
    },
    /// The arm's program was told to stop.
    ArmStopped {
        /// Request id.
        id: u64,
    },
    /// What a camera sees of this tab's scene.
    Seen {
        /// Request id.
        id: u64,
        /// The camera named in the request.
        camera: String,
        /// The colour image, PNG, base64.
        rgb_png_base64: String,
        /// The depth image (16-bit PNG, the camera's depth scale), base64.
        depth_png_base64: String,
        /// A grey rendering of the depth for display, PNG, base64.
        depth_preview_png_base64: String,
        /// Image size, pixels.
        width: u32,
        /// Image size, pixels.
        height: u32,
        /// The perceived objects as a version-1 scene (ids `p1`, `p2`, …).
        perceived: Value,
        /// The perceived objects matched to the tab's scene (`srem_perceive::KnownMatch`): `scene`,
        /// what "Use perceived scene" applies (matched objects under their ids), `matched`,
        /// `not_seen` (known ids) and `added` (ids of new objects).
        matching: Value,
        /// Per perceived object its footprint's four corners in image pixels `[u, v]`.
        boxes_px: Vec<[[f64; 2]; 4]>,
    },
}
