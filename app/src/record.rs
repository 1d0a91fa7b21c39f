//! Rerun recordings (`.rrd`) of a plan: the table from above as 2D boxes on a `langevin_step`
//! timeline, each goal term's energy (and the priors' and the total) as scalars, and the energy
//! landscape of the first object that moves as an image under the boxes, every few steps; the
//! plan's verdicts and actions as text; and, when the plan was carried out, the execution in 3D on
//! a `sim_time` timeline (`record_execution`).
//!
//! The 2D space is the overhead view of docs/formats.md: Rerun's x is world y (screen right) and Rerun's
//! y is world x (screen down), so the recording looks like the workbench's table.

use anyhow::Context as _;

use crate::record_stream::Recording;
use re_sdk_types::archetypes::{Boxes2D, Image, Scalars, TextDocument, Transform3D};
use re_sdk_types::components::Color;
use srem_plan::{Landscape, LandscapeQuery, Library, Plan, Planned, Scene, Term};

/// Steps between two landscape images (the last step always has one).
const LANDSCAPE_EVERY_STEPS: usize = 10;
/// Landscape cells per axis.
const LANDSCAPE_CELLS: usize = 48;
/// The timeline the frames are on.
pub const TIMELINE: &str = "langevin_step";

/// What a recording is written from, borrowed from its caller (the command line, a tab's plan or
/// its execution): the scene the plan started from, the planned instruction (its text, grounded
/// goal and plan with every frame of the winning chain), the library, and the execution if any.
pub struct PlanRecord<'a> {
    /// The start scene.
    pub scene: &'a Scene,
    /// The instruction, its grounded goal and its plan.
    pub planned: &'a Planned,
    /// The library the goal's concepts come from (for the landscapes).
    pub library: &'a Library,
    /// The plan carried out in the simulator, when it was.
    pub execution: Option<crate::record_execution::ExecutionRecord<'a>>,
}

/// The plan as the bytes of an `.rrd` file; `Ok(None)` when `should_stop` answered true (it is
/// asked by every step's landscape).
pub fn recording_bytes(plan: &PlanRecord<'_>, should_stop: &dyn Fn() -> bool) -> anyhow::Result<Option<Vec<u8>>> {
    let mut rec = Recording::new("srem_workbench").context("cannot start a Rerun recording")?;
    if !log_plan(&mut rec, plan, should_stop).context("cannot record the plan")? {
        return Ok(None);
    }
    if let Some(execution) = &plan.execution {
        crate::record_execution::log_execution(&mut rec, plan.scene, &plan.planned.plan, execution)
            .context("cannot record the execution")?;
    }
    rec.into_rrd_bytes()
        .map(Some)
        .context("cannot encode the Rerun recording")
}

/// `[world y, world x]`: a table-plane point in the recording's 2D space.
fn view(p: [f64; 2]) -> [f32; 2] {
    [p[1] as f32, p[0] as f32]
}

fn term_label(k: usize, term: &Term) -> String {
    format!("energy/{k}_{}", term.concept())
}

/// Logs the plan; `false` when stopped.
fn log_plan(rec: &mut Recording, plan: &PlanRecord<'_>, should_stop: &dyn Fn() -> bool) -> anyhow::Result<bool> {
    let scene = plan.scene;
    let ws = scene.workspace;
    rec.log_static(
        "instruction",
        &TextDocument::new(format!(
            "{}\n\ngoal: {:?}",
            plan.planned.instruction, plan.planned.goal.terms
        )),
    )?;
    rec.log_static("plan", &TextDocument::new(plan_text(&plan.planned.plan)))?;
    rec.log_static(
        "table/workspace",
        &Boxes2D::from_mins_and_sizes(
            [view([ws.x[0], ws.y[0]])],
            [[(ws.y[1] - ws.y[0]) as f32, (ws.x[1] - ws.x[0]) as f32]],
        )
        .with_colors([Color::from_rgb(120, 120, 120)])
        .with_labels(["workspace"]),
    )?;
    let start: Vec<[f32; 2]> = scene.centers().into_iter().map(view).collect();
    let sizes: Vec<[f32; 2]> = scene
        .objects
        .iter()
        .map(|o| {
            let fp = o.footprint().size();
            [fp[1] as f32, fp[0] as f32]
        })
        .collect();
    let colors: Vec<Color> = scene.objects.iter().map(crate::colors::color_of).collect();
    let labels: Vec<String> = scene
        .objects
        .iter()
        .map(|o| format!("{} ({} {})", o.id, o.color, o.category))
        .collect();
    rec.log_static(
        "table/start",
        &Boxes2D::from_centers_and_sizes(start, sizes.clone()).with_colors(
            scene
                .objects
                .iter()
                .map(|_| Color::from_unmultiplied_rgba(200, 200, 200, 90)),
        ),
    )?;
    // The settled goal (what Accept applies), beside the winning chain's raw end.
    let goal: Vec<[f32; 2]> = plan.planned.plan.layout().centers.into_iter().map(view).collect();
    rec.log_static(
        "table/goal",
        &Boxes2D::from_centers_and_sizes(goal, sizes.clone())
            .with_colors(colors.clone())
            .with_labels(labels.clone()),
    )?;
    let landscape_object = plan.planned.goal.movable.first().copied();
    let frames = &plan.planned.plan.frames;
    for (i, frame) in frames.iter().enumerate() {
        rec.set_time_sequence(TIMELINE, frame.step as i64);
        let centers: Vec<[f32; 2]> = frame.centers.iter().copied().map(view).collect();
        rec.log(
            "table/objects",
            &Boxes2D::from_centers_and_sizes(centers, sizes.clone())
                .with_colors(colors.clone())
                .with_labels(labels.clone()),
        )?;
        for (k, (term, energy)) in plan.planned.goal.terms.iter().zip(&frame.term_energies).enumerate() {
            rec.log(term_label(k, term), &Scalars::single(*energy))?;
        }
        rec.log("energy/priors", &Scalars::single(frame.prior_energy))?;
        rec.log("energy/total", &Scalars::single(frame.total))?;
        let last = i + 1 == frames.len();
        if let Some(object_idx) = landscape_object
            && (frame.step % LANDSCAPE_EVERY_STEPS == 0 || last)
        {
            let query = LandscapeQuery {
                object_idx,
                term_idx: None,
                n_cells: LANDSCAPE_CELLS,
            };
            let Some(landscape) = srem_plan::landscape(
                scene,
                &frame.centers,
                &plan.planned.goal,
                plan.library,
                query,
                should_stop,
            )?
            else {
                return Ok(false);
            };
            log_landscape(rec, &landscape)?;
        }
    }
    Ok(true)
}

/// The plan's verdicts and actions, one per line.
fn plan_text(plan: &Plan) -> String {
    let mut text = String::new();
    for t in &plan.terms {
        let verdict = if t.satisfied { "satisfied" } else { "NOT satisfied" };
        text.push_str(&format!(
            "{}: energy {:.4} (worst pair {:.4}, threshold {:.4}), {verdict}\n",
            t.concept, t.energy, t.worst_energy, t.threshold
        ));
    }
    text.push_str(&format!(
        "moved: {}\n",
        if plan.moved.is_empty() {
            "nothing".to_string()
        } else {
            plan.moved.join(", ")
        }
    ));
    for (k, a) in plan.actions.iter().enumerate() {
        let note = if a.temporary { " (temporary put-down)" } else { "" };
        text.push_str(&format!(
            "{}. pick {} → place at ({:.3}, {:.3}){note}\n",
            k + 1,
            a.pick,
            a.place.position[0],
            a.place.position[1]
        ));
    }
    text
}

/// The landscape as an RGB image placed under the table: pixel (column, row) covers the cell at
/// world (x of the row, y of the column).
fn log_landscape(rec: &mut Recording, landscape: &Landscape) -> anyhow::Result<()> {
    let n = landscape.query.n_cells;
    let [lo, hi] = landscape.energy_range();
    let span = (hi - lo).max(1e-9);
    let mut rgb = Vec::with_capacity(n * n * 3);
    for &e in &landscape.energy {
        rgb.extend_from_slice(&heat((e - lo) / span));
    }
    let cell_x = (landscape.x_range[1] - landscape.x_range[0]) / n as f64;
    let cell_y = (landscape.y_range[1] - landscape.y_range[0]) / n as f64;
    rec.log(
        "table/landscape",
        &Transform3D::from_translation_scale(
            [landscape.y_range[0] as f32, landscape.x_range[0] as f32, 0.0],
            [cell_y as f32, cell_x as f32, 1.0],
        ),
    )?;
    rec.log(
        "table/landscape",
        &Image::from_rgb24(rgb, [n as u32, n as u32]).with_draw_order(-10.0),
    )?;
    Ok(())
}

/// A dark-blue → teal → yellow scale for a value in [0, 1] (low energy dark).
fn heat(t: f32) -> [u8; 3] {
    const STOPS: [[f32; 3]; 4] = [
        [20.0, 24.0, 82.0],
        [33.0, 120.0, 141.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let t = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f32;
    let i = (t as usize).min(STOPS.len() - 2);
    let f = t - i as f32;
    std::array::from_fn(|c| (STOPS[i][c] + f * (STOPS[i + 1][c] - STOPS[i][c])).round() as u8)
}
