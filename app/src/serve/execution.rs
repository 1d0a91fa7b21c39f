//! A tab's executions: its last plan carried out in the simulator, streamed to the page as frames
//! paced to the requested speed, a report per action, the closed loop's rounds, and the executed
//! scene judged term by term; and what the simulator's cameras see of the tab's scene.
//!
//! The page names none of what the arm does: it asks to execute the plan the server made (and
//! holds), with a loop kind and a speed. Every motion comes from the robot model's validated plan.

use std::sync::Arc;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};
use srem_core::{Goal, Library, Plan, Program, Scene};
use srem_sim::{ActionReport, DT_S, Frame, SimConfig, Simulator};
use tokio::sync::mpsc;

use super::protocol::ServerMsg;
use crate::execute::{ExecuteRequest, ExecutionOutput, Loop, Perception, Watch};

/// Frames a wall second, at most, whatever the speed.
pub const FRAMES_PER_WALL_S: f64 = 30.0;
/// Slowest and fastest replay speed (simulated seconds per wall second).
pub const SPEED_RANGE: [f64; 2] = [0.25, 8.0];
/// Done-IoU the closed loop may be given.
pub const DONE_IOU_RANGE: [f64; 2] = [0.1, 0.95];
/// Most retry rounds after the first (the paper's loop).
pub const MAX_RETRY_ROUNDS: u32 = 2;

/// Open or closed loop, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoopName {
    /// The planned actions run once.
    #[default]
    Open,
    /// Then look, and retry the objects off their goal.
    Closed,
}

/// How to execute: the loop, its settings, and the speed frames are paced to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExecuteSettings {
    /// `open` or `closed`.
    #[serde(rename = "loop")]
    pub loop_kind: LoopName,
    /// Simulated seconds per wall second, 0.25 to 8.
    pub speed: f64,
    /// Closed loop: IoU of an object's seen footprint with its goal footprint at which it is done.
    pub done_iou: f64,
    /// Closed loop: rounds of retries after the first, 0 to 2.
    pub max_retry_rounds: u32,
}

impl Default for ExecuteSettings {
    fn default() -> Self {
        ExecuteSettings {
            loop_kind: LoopName::Open,
            speed: 1.0,
            done_iou: 0.5,
            max_retry_rounds: MAX_RETRY_ROUNDS,
        }
    }
}

impl ExecuteSettings {
    /// Why the settings cannot run, naming the field.
    pub fn validate(&self) -> anyhow::Result<()> {
        let within = |v: f64, [lo, hi]: [f64; 2]| v.is_finite() && (lo..=hi).contains(&v);
        anyhow::ensure!(
            within(self.speed, SPEED_RANGE),
            "settings.speed: {} is not a speed from {} to {}",
            self.speed,
            SPEED_RANGE[0],
            SPEED_RANGE[1]
        );
        anyhow::ensure!(
            within(self.done_iou, DONE_IOU_RANGE),
            "settings.done_iou: {} is not an IoU from {} to {}",
            self.done_iou,
            DONE_IOU_RANGE[0],
            DONE_IOU_RANGE[1]
        );
        anyhow::ensure!(
            self.max_retry_rounds <= MAX_RETRY_ROUNDS,
            "settings.max_retry_rounds: {} is more than {MAX_RETRY_ROUNDS}",
            self.max_retry_rounds
        );
        Ok(())
    }

    fn to_loop(self) -> Loop {
        match self.loop_kind {
            LoopName::Open => Loop::Open,
            LoopName::Closed => Loop::Closed {
                done_iou: self.done_iou,
                max_retry_rounds: self.max_retry_rounds,
            },
        }
    }

    /// Physics steps between two frames: `speed / 30` simulated seconds.
    pub fn frame_every_n_steps(&self) -> u64 {
        ((self.speed / FRAMES_PER_WALL_S / DT_S).round() as u64).max(1)
    }
}

/// One of the arm's link volumes: a capsule, world metres.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinkCapsule {
    /// `base`, `shoulder`, `upper_arm`, `elbow`, `forearm`, `wrist_1`, `wrist_2`, `wrist_3`, `tool`.
    pub name: &'static str,
    /// One end of the axis.
    pub a_m: [f64; 3],
    /// The other end.
    pub b_m: [f64; 3],
    /// Radius.
    pub radius_m: f64,
}

/// The arm's link volumes at `joints` (the robot model's forward kinematics).
pub fn links_at(joints: &srem_robot::Joints) -> Vec<LinkCapsule> {
    srem_robot::link_capsules(joints)
        .into_iter()
        .map(|c| LinkCapsule {
            name: c.name,
            a_m: [c.a_m.x, c.a_m.y, c.a_m.z],
            b_m: [c.b_m.x, c.b_m.y, c.b_m.z],
            radius_m: c.radius_m,
        })
        .collect()
}

/// What the 3D view draws of the robot before any execution.
#[derive(Debug, Clone, Serialize)]
pub struct RobotInfo {
    /// The UR5e's link volumes at Ravens' home pose.
    pub home_links: Vec<LinkCapsule>,
    /// The joints of the home pose, radians.
    pub home_joints: [f64; 6],
    /// The box every commanded tool point lies in.
    pub safety_box: srem_robot::SafetyBox,
    /// The overhead D415 camera (DESIGN.md's camera file).
    pub camera: srem_perceive::Camera,
}

impl RobotInfo {
    /// The simulated arm of every execution.
    pub fn simulated() -> RobotInfo {
        RobotInfo {
            home_links: links_at(&srem_robot::HOME_JOINTS),
            home_joints: srem_robot::HOME_JOINTS,
            safety_box: srem_robot::SAFETY_BOX,
            camera: srem_sim::CameraView::Top.camera(),
        }
    }
}

/// A term of the plan's goal, judged where the execution left the objects.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExecutedTerm {
    /// The concept.
    pub concept: String,
    /// Whether the concept holds on the executed scene (false when one of its objects left the
    /// table).
    pub holds: bool,
    /// Whether it held on the plan.
    pub held_on_plan: bool,
    /// The term's energy on the executed scene.
    pub energy: f64,
    /// The concept's threshold.
    pub threshold: f64,
    /// The term's objects that are no longer on the table.
    pub off_table: Vec<String>,
}

/// A plan the tab may execute: the scene it was made in, and everything it came from.
pub struct PlanToExecute {
    /// The scene planned in (the tab's scene when the plan finished).
    pub scene: Arc<Scene>,
    /// The parsed instruction.
    pub program: Program,
    /// The grounded goal (object indices into `scene`).
    pub goal: Goal,
    /// The instruction's text.
    pub instruction: String,
    /// The plan, frames included.
    pub plan: Plan,
}

/// The tab's last execution, for its recording.
pub struct ExecutionDone {
    /// The plan it carried out.
    pub planned: Arc<PlanToExecute>,
    /// The frames sent, in order.
    pub frames: Vec<Frame>,
    /// Its report.
    pub output: ExecutionOutput,
}

/// Runs `planned` in the simulator, sending `execute_started`, the frames, each action's report
/// and each round to `tx` as they happen; the final `executed` message is returned (with what to
/// record), or `None` once `stale` stops it (the arm stops where it is).
pub fn run(
    id: u64,
    planned: &Arc<PlanToExecute>,
    library: &Library,
    settings: ExecuteSettings,
    tx: &mpsc::Sender<ServerMsg>,
    stale: &(dyn Fn() -> bool + Sync),
) -> anyhow::Result<Option<(ServerMsg, ExecutionDone)>> {
    let scene = &*planned.scene;
    let goal_scene = planned.plan.goal.applied_to(scene);
    let every_n = settings.frame_every_n_steps();
    tx.blocking_send(ServerMsg::ExecuteStarted {
        id,
        settings,
        actions: planned.plan.actions.clone(),
        goal: serde_json::to_value(&goal_scene)?,
        frame_interval_sim_s: every_n as f64 * DT_S,
    })
    .ok();
    let request = ExecuteRequest {
        truth: scene,
        seen: scene,
        perception: Perception::State,
        actions: &planned.plan.actions,
        loop_kind: settings.to_loop(),
        goal: &goal_scene,
    };
    let mut frames = Vec::new();
    let mut clock: Option<(Instant, f64)> = None;
    let mut on_frame = |frame: &Frame| {
        // Paced: simulated time runs `speed` times as fast as the wall clock, never faster.
        let (wall_start, sim_start) = *clock.get_or_insert((Instant::now(), frame.sim_s));
        let due = Duration::from_secs_f64(((frame.sim_s - sim_start) / settings.speed).max(0.0));
        if let Some(wait) = due.checked_sub(wall_start.elapsed()) {
            std::thread::sleep(wait);
        }
        frames.push(frame.clone());
        tx.blocking_send(ServerMsg::SimFrame {
            id,
            frame: frame.clone(),
            links: links_at(&frame.joints),
        })
        .ok();
    };
    let mut on_action = |report: &ActionReport| {
        tx.blocking_send(ServerMsg::ActionDone {
            id,
            report: report.clone(),
        })
        .ok();
    };
    let mut on_round = |round: u32, retries: &[srem_core::PickPlace]| {
        tx.blocking_send(ServerMsg::ExecutionRound {
            id,
            round,
            retries: retries.iter().map(|r| r.pick.clone()).collect(),
        })
        .ok();
    };
    let cancel = || stale();
    let mut watch = Watch {
        on_frame: Some(&mut on_frame),
        frame_every_n_steps: every_n,
        on_action: Some(&mut on_action),
        on_round: Some(&mut on_round),
        cancel: Some(&cancel),
    };
    let output = match crate::execute::execute_sim_watched(&request, &mut watch) {
        Ok(output) => output,
        Err(err) if matches!(err.downcast_ref(), Some(srem_sim::SimError::Cancelled { .. })) => return Ok(None),
        Err(err) => return Err(err),
    };
    let terms = executed_terms(planned, library, &output)?;
    let message = ServerMsg::Executed {
        id,
        execution: Box::new(output.clone()),
        terms,
        n_frames: frames.len(),
    };
    let done = ExecutionDone {
        planned: planned.clone(),
        frames,
        output,
    };
    Ok(Some((message, done)))
}

/// Each term of the plan's goal judged on where the physics left the objects: the concepts' own
/// energies and thresholds, as the plan's verdicts are.
fn executed_terms(
    planned: &PlanToExecute,
    library: &Library,
    output: &ExecutionOutput,
) -> anyhow::Result<Vec<ExecutedTerm>> {
    let mut executed = (*planned.scene).clone();
    let mut off_table = Vec::new();
    for object in &mut executed.objects {
        match output.execution.final_objects.iter().find(|s| s.id == object.id) {
            Some(state) if state.on_table => {
                object.position = state.position;
                object.yaw = state.yaw;
            }
            _ => off_table.push(object.id.clone()),
        }
    }
    let models = srem_core::term_models(library, &executed, &planned.goal)?;
    let reports = srem_core::judge_terms(&executed, &planned.goal, &models)?;
    Ok(planned
        .goal
        .terms
        .iter()
        .zip(reports)
        .zip(&planned.plan.terms)
        .map(|((term, report), verdict)| {
            let objects: Vec<&String> = verdict
                .subjects
                .iter()
                .chain(&verdict.references)
                .chain(&verdict.members)
                .collect();
            let gone: Vec<String> = off_table.iter().filter(|id| objects.contains(id)).cloned().collect();
            ExecutedTerm {
                concept: term.concept().to_string(),
                holds: report.satisfied && gone.is_empty(),
                held_on_plan: verdict.satisfied,
                energy: report.energy,
                threshold: report.threshold,
                off_table: gone,
            }
        })
        .collect())
}

/// The `.rrd` bytes of an execution: its plan and what the arm did.
#[cfg(feature = "rerun")]
pub fn recording(done: &ExecutionDone, library: &Library) -> anyhow::Result<Vec<u8>> {
    let planned = &done.planned;
    let record = crate::record::PlanRecord {
        scene: &planned.scene,
        goal: &planned.goal,
        library,
        plan: &planned.plan,
        instruction: &planned.instruction,
        execution: Some(crate::record_execution::ExecutionRecord {
            frames: &done.frames,
            output: &done.output,
        }),
    };
    use anyhow::Context as _;
    crate::record::recording_bytes(&record, &|| false)?.context("the recording was stopped")
}

/// Without the `rerun` feature there is nothing to record with.
#[cfg(not(feature = "rerun"))]
pub fn recording(_: &ExecutionDone, _: &Library) -> anyhow::Result<Vec<u8>> {
    anyhow::bail!("this server was built without the `rerun` feature, so it cannot write recordings")
}

/// Renders `scene` (settled) through camera `camera_name` and perceives it: the `seen` message.
pub fn look(id: u64, scene: &Scene, camera_name: &str) -> anyhow::Result<ServerMsg> {
    use srem_perceive::{GeometricDetector, HeightmapGrid, View, perceive};
    let mut sim = Simulator::new(scene, &SimConfig::default(), &srem_robot::HOME_JOINTS)?;
    sim.settle();
    let detector = GeometricDetector::default();
    let b64 = |bytes: Vec<u8>| crate::files::base64(&bytes);
    if camera_name == "heightmap" {
        let grid = HeightmapGrid::srem();
        let map = sim.render_heightmap(&grid, None)?;
        let perceived = perceive(&detector, &View::Heightmap(&map), &scene.workspace)?;
        // Shown as the 2D table is: world +y to the right (columns), +x down (rows).
        let (w, h) = (grid.n_rows as u32, grid.n_cols as u32);
        let to_px = |p: [f64; 2]| {
            [
                (p[1] - grid.min_corner_m[1]) / grid.pixel_m,
                (p[0] - grid.min_corner_m[0]) / grid.pixel_m,
            ]
        };
        let transposed = |k: usize| (k % grid.n_rows) * grid.n_cols + k / grid.n_rows;
        let n = grid.n_rows * grid.n_cols;
        let rgb: Vec<[u8; 3]> = (0..n).map(|k| map.rgb()[transposed(k)]).collect();
        // Heights above the table in millimetres.
        let z_mm: Vec<u16> = (0..n)
            .map(|k| (map.z_m()[transposed(k)].max(0.0) * 1000.0).round() as u16)
            .collect();
        let boxes_px = perceived
            .objects
            .iter()
            .map(|o| corners(o).map(|c| to_px([c[0], c[1]])))
            .collect();
        return Ok(ServerMsg::Seen {
            id,
            camera: camera_name.to_string(),
            rgb_png_base64: b64(crate::images::colors_png(w, h, &rgb)?),
            depth_png_base64: b64(crate::images::grey16_png(w, h, &z_mm)?),
            depth_preview_png_base64: b64(crate::images::depth_preview_png(w, h, &z_mm, true)?),
            width: w,
            height: h,
            perceived: serde_json::to_value(&perceived)?,
            boxes_px,
        });
    }
    let view = srem_sim::CameraView::from_name(camera_name).ok_or_else(|| {
        anyhow::anyhow!("camera: {camera_name:?} is not a camera; expected top, front, left, right or heightmap")
    })?;
    let camera = view.camera();
    let rendered = sim.render(&camera, None)?;
    let image = &rendered.image;
    let perceived = perceive(&detector, &View::Camera { image, camera: &camera }, &scene.workspace)?;
    let [w, h] = image.size_px();
    let boxes_px = perceived
        .objects
        .iter()
        .map(|o| corners(o).map(|c| camera.pixel_from_world(c).unwrap_or([f64::NAN; 2])))
        .collect();
    Ok(ServerMsg::Seen {
        id,
        camera: camera_name.to_string(),
        rgb_png_base64: b64(crate::images::rgb_png(image)?),
        depth_png_base64: b64(crate::images::depth_png(image)?),
        depth_preview_png_base64: b64(crate::images::depth_preview_png(w, h, image.depth(), false)?),
        width: w,
        height: h,
        perceived: serde_json::to_value(&perceived)?,
        boxes_px,
    })
}

/// The four corners of an object's footprint on its top face, world metres.
fn corners(o: &srem_core::Object) -> [[f64; 3]; 4] {
    let (s, c) = o.yaw.sin_cos();
    let [hx, hy] = [o.size[0] / 2.0, o.size[1] / 2.0];
    let top = o.position[2] + o.size[2] / 2.0;
    [[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]]
        .map(|[dx, dy]| [o.position[0] + c * dx - s * dy, o.position[1] + s * dx + c * dy, top])
}
