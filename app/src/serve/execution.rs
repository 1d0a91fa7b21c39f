//! A tab's executions: its last plan carried out in the simulator, streamed to the page as frames
//! paced to the requested speed, a report per action, the closed loop's rounds, and the executed
//! scene judged term by term; and what the simulator's cameras see of the tab's scene.
//!
//! The page names none of what the arm does: it asks to execute the plan the server made (and
//! holds), with a loop kind and a speed. Every motion comes from the robot model's validated plan.

use std::sync::Arc;
use std::time::{Duration, Instant};

use srem_execute::{ExecuteRequest, ExecutionOutput, GoalTerms, Perception, Watch};
use srem_plan::{Library, Planned, Scene};
use srem_sim::{ActionReport, DT_S, Frame, SimConfig, Simulator};
use tokio::sync::mpsc;

pub use super::execution_types::{ExecuteSettings, ExecutedTerm, LinkCapsule, RobotInfo, links_at};
use super::protocol::ServerMsg;

/// A plan the tab may execute: the core's [`Planned`] (instruction, grounded goal, plan with its
/// frames), and the scene it was made in, which the tab's scene must still be (the same `Arc`).
pub struct PlanToExecute {
    /// The `plan` request that made it: the plan's identity on the page and in every message of
    /// an execution of it (`plan_id`).
    pub plan_id: u64,
    /// The scene planned in (the tab's scene when the plan finished).
    pub scene: Arc<Scene>,
    /// The instruction planned in `scene` (goal indices into `scene`).
    pub planned: Planned,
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
    let goal_scene = planned.planned.plan.goal.applied_to(scene);
    let every_n = settings.frame_every_n_steps();
    tx.blocking_send(ServerMsg::ExecuteStarted {
        id,
        plan_id: planned.plan_id,
        settings,
        actions: planned.planned.plan.actions.clone(),
        goal: serde_json::to_value(&goal_scene)?,
        frame_interval_sim_s: every_n as f64 * DT_S,
    })
    .ok();
    let models = srem_plan::term_models(library, scene, &planned.planned.goal)?;
    let request = ExecuteRequest {
        truth: scene,
        seen: scene,
        perception: Perception::State,
        actions: &planned.planned.plan.actions,
        loop_kind: settings.loop_kind,
        closed_loop: settings.closed_loop,
        goal: &goal_scene,
        terms: Some(GoalTerms {
            goal: &planned.planned.goal,
            models: &models,
        }),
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
    let mut on_round = |round: u32, retries: &[srem_plan::PickPlace]| {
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
    let output = match srem_execute::execute_sim_watched(&request, &mut watch) {
        Ok(output) => output,
        Err(err) if err.is_cancelled() => return Ok(None),
        Err(err) => return Err(err.into()),
    };
    let terms = executed_terms(planned, library, &output)?;
    let message = ServerMsg::Executed {
        id,
        plan_id: planned.plan_id,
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
    let models = srem_plan::term_models(library, &executed, &planned.planned.goal)?;
    let reports = srem_plan::judge_terms(&executed, &planned.planned.goal, &models)?;
    Ok(planned
        .planned
        .goal
        .terms
        .iter()
        .zip(reports)
        .zip(&planned.planned.plan.terms)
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
        planned: &planned.planned,
        library,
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
            matching: serde_json::to_value(srem_perceive::match_known(scene, &perceived))?,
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
        .map(|o| corners(o).map(|c| camera.pixel_from_world(c).map_or([f64::NAN; 2], |[u, v, _]| [u, v])))
        .collect();
    Ok(ServerMsg::Seen {
        id,
        camera: camera_name.to_string(),
        rgb_png_base64: b64(crate::images::rgb_png(image)?),
        depth_png_base64: b64(crate::images::depth_png(image)?),
        depth_preview_png_base64: b64(crate::images::depth_preview_png(w, h, image.depth(), false)?),
        width: w,
        height: h,
        matching: serde_json::to_value(srem_perceive::match_known(scene, &perceived))?,
        perceived: serde_json::to_value(&perceived)?,
        boxes_px,
    })
}

/// The four corners of an object's footprint on its top face, world metres.
fn corners(o: &srem_plan::Object) -> [[f64; 3]; 4] {
    let (s, c) = o.yaw.sin_cos();
    let [hx, hy] = [o.size[0] / 2.0, o.size[1] / 2.0];
    let top = o.position[2] + o.size[2] / 2.0;
    [[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]]
        .map(|[dx, dy]| [o.position[0] + c * dx - s * dy, o.position[1] + s * dx + c * dy, top])
}
