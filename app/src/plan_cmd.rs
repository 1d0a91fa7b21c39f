//! `srem plan`: the core's `Plan` of an instruction, printed as docs/formats.md's contract gives it.

use std::path::PathBuf;

use anyhow::Context as _;
use srem_execute::{ClosedLoop, ExecutionOutput, Loop, Perception};
use srem_plan::{ConceptKind, Library, Plan, Planned, SamplerSettings, Scene};

/// Arguments of `srem plan`.
#[derive(Debug, clap::Args)]
pub(crate) struct PlanArgs {
    /// The scene file (`*.scene.json`).
    #[arg(long)]
    scene: PathBuf,
    /// The instruction, e.g. "put the red cube left of the blue bowl".
    #[arg(long)]
    instruction: String,
    /// Seed of the sampler's RNG: the same seed gives the same layout.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    #[command(flatten)]
    library: crate::library_files::LibraryArg,
    #[command(flatten)]
    sampler: crate::sampler_args::SamplerArgs,
    /// Also write the plan as a Rerun recording (`.rrd`): boxes on a `langevin_step` timeline,
    /// term energies as scalars, the landscape as an image.
    #[arg(long, value_name = "FILE.rrd")]
    record: Option<PathBuf>,
    /// Carry the plan out: `sim` runs its actions on the simulated UR5e with suction and adds the
    /// `execution` object (docs/formats.md) to the output.
    #[arg(long, value_name = "BACKEND")]
    execute: Option<String>,
    /// With `--execute`: `open` runs the planned actions once; `closed` then looks again, judges the
    /// instruction's terms on what it sees, and when the round failed picks and places every object
    /// whose footprint misses its goal by IoU < 0.5, at most 2 more rounds (the paper's loop).
    #[arg(
        long = "loop",
        value_name = "open|closed",
        default_value_t = Loop::Open,
        requires = "execute"
    )]
    loop_kind: Loop,
    /// With `--execute`: `state` plans from the simulator's own object poses; `render` from what
    /// its top-down heightmap shows, perceived (the goal is mapped back to the true objects).
    #[arg(long, value_name = "state|render", default_value_t = Perception::State, requires = "execute")]
    perception: Perception,
    /// Print JSON.
    #[arg(long)]
    pub(crate) json: bool,
}

/// Checks `--execute` (and `--perception` with `--record`) before anything is planned; clap has
/// read `--loop` and `--perception` by name.
fn check_execute_args(args: &PlanArgs) -> anyhow::Result<()> {
    if let Some(backend) = &args.execute {
        anyhow::ensure!(
            backend == "sim",
            "--execute {backend:?}: the backend must be `sim` (real arms are driven by `srem arm`)"
        );
        anyhow::ensure!(
            !(args.perception == Perception::Render && args.record.is_some()),
            "--record with --perception render is not built yet: record with --perception state"
        );
    }
    Ok(())
}

pub(crate) fn run(args: PlanArgs) -> anyhow::Result<()> {
    check_execute_args(&args)?;
    let library = args.library.load()?;
    let scene = crate::files::read_scene(&args.scene)?;
    let settings = SamplerSettings {
        seed: args.seed,
        record_frames: args.record.is_some(),
        ..args.sampler.settings()
    };
    let perception = args.perception;
    // With a camera, the plan is made on what it sees.
    let perceived = match (&args.execute, perception) {
        (Some(_), Perception::Render) => Some(srem_execute::perceive_rendered(&scene)?),
        _ => None,
    };
    let planned_on = perceived.as_ref().map_or(&scene, |p| &p.scene);
    let plan = crate::plan(planned_on, &args.instruction, library.clone(), settings)?;
    let mut frames = Vec::new();
    let execution = match &args.execute {
        Some(_) => {
            let mut keep = |f: &srem_sim::Frame| frames.push(f.clone());
            let on_frame: Option<&mut dyn FnMut(&srem_sim::Frame)> =
                if args.record.is_some() { Some(&mut keep) } else { None };
            let (seen, actions) = match &perceived {
                Some(p) => (p.with_true_ids(), p.true_actions(&plan.plan.actions)?),
                None => (scene.clone(), plan.plan.actions.clone()),
            };
            let goal_on_plan = plan.plan.goal.applied_to(planned_on);
            let goal = perceived
                .as_ref()
                .map_or_else(|| goal_on_plan.clone(), |p| p.to_true_ids(&goal_on_plan));
            // The goal's terms are over the scene planned on, whose order `goal` keeps.
            let models = srem_plan::term_models(&library, planned_on, &plan.goal)?;
            let request = srem_execute::ExecuteRequest {
                truth: &scene,
                seen: &seen,
                perception,
                actions: &actions,
                loop_kind: args.loop_kind,
                closed_loop: ClosedLoop::PAPER,
                goal: &goal,
                terms: Some(srem_execute::GoalTerms {
                    goal: &plan.goal,
                    models: &models,
                }),
            };
            Some(
                srem_execute::execute_sim(&request, on_frame, RECORD_EVERY_N_STEPS)
                    .context("while executing the plan in the simulator")?,
            )
        }
        None => None,
    };
    if let Some(path) = &args.record {
        record(
            path,
            &scene,
            &plan,
            &library,
            execution.as_ref().map(|e| (frames.as_slice(), e)),
        )?;
    }
    if args.json {
        let mut value = serde_json::to_value(&plan.plan)?;
        if let Some(map) = value.as_object_mut() {
            if let Some(execution) = &execution {
                map.insert("execution".into(), serde_json::to_value(execution)?);
            }
            if let Some(p) = &perceived {
                // What the camera saw, and which true object each perceived one is.
                let matched: serde_json::Map<String, serde_json::Value> = p
                    .scene
                    .objects
                    .iter()
                    .zip(&p.true_ids)
                    .map(|(o, id)| (o.id.clone(), serde_json::to_value(id).unwrap_or_default()))
                    .collect();
                map.insert(
                    "perceived".into(),
                    serde_json::json!({ "scene": p.scene, "true_ids": matched }),
                );
            }
        }
        crate::outln!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        print!("{}", summary(&plan.plan));
        if let Some(execution) = &execution {
            print!("{}", execution_summary(execution));
        }
    }
    Ok(())
}

/// Physics steps between two recorded frames of an execution (30 per simulated second).
const RECORD_EVERY_N_STEPS: u64 = 8;

/// A plan's execution to record: its frames and its report.
type ExecutionToRecord<'a> = (&'a [srem_sim::Frame], &'a ExecutionOutput);

/// Writes the plan (and its execution) as a Rerun recording at `path`.
fn record(
    path: &std::path::Path,
    scene: &Scene,
    plan: &Planned,
    library: &Library,
    execution: Option<ExecutionToRecord<'_>>,
) -> anyhow::Result<()> {
    #[cfg(not(feature = "rerun"))]
    {
        let _ = (scene, plan, library, execution);
        anyhow::bail!(
            "--record {}: this srem was built without the `rerun` feature (rebuild with default features)",
            path.display()
        )
    }
    #[cfg(feature = "rerun")]
    {
        let record = crate::record::PlanRecord {
            scene,
            planned: plan,
            library,
            execution: execution.map(|(frames, output)| crate::record_execution::ExecutionRecord { frames, output }),
        };
        let bytes = crate::record::recording_bytes(&record, &|| false)?.context("the recording was stopped")?;
        crate::files::write_atomic(path, &bytes)?;
        eprintln!("recorded {} steps to {}", plan.plan.frames.len(), path.display());
        Ok(())
    }
}

fn execution_summary(output: &ExecutionOutput) -> String {
    let e = &output.execution;
    let mut out = format!(
        "executed in the simulator: settled in {} steps (drift {:.1} mm)\n",
        e.settle.n_steps,
        1000.0 * e.settle.drift_m
    );
    for a in &e.actions {
        let outcome = serde_json::to_value(a.outcome)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        let reason = a.reason.as_deref().map(|r| format!(" ({r})")).unwrap_or_default();
        out.push_str(&format!(
            "{}. {} {outcome}{reason}: {:.1} mm off, yaw {:.1}°, tilt {:.1}°, {:.1} s",
            a.index + 1,
            a.pick,
            1000.0 * a.error_xy_m,
            a.error_yaw_deg,
            a.tilt_deg,
            a.sim_s
        ));
        for d in &a.disturbed {
            out.push_str(&format!("; disturbed {} by {:.1} mm", d.id, 1000.0 * d.moved_m));
        }
        out.push('\n');
    }
    for o in e.final_objects.iter().filter(|o| !o.on_table) {
        out.push_str(&format!("{} fell off the table\n", o.id));
    }
    out.push_str(&format!(
        "{:.1} s simulated in {} steps, state hash {}\n",
        e.sim_s, e.n_steps, e.state_hash
    ));
    out
}

fn summary(plan: &Plan) -> String {
    let mut out = String::new();
    if let Some(ignored) = plan.program.ignored_summary() {
        out.push_str(&format!("{ignored}\n"));
    }
    for c in &plan.conflicts {
        out.push_str(&format!("warning: {}\n", c.message));
    }
    for t in &plan.terms {
        let roles = match t.kind {
            ConceptKind::Shape => format!("members {:?}", t.members),
            ConceptKind::Relation => format!("{:?} → {:?}", t.subjects, t.references),
        };
        let verdict = if t.satisfied { "satisfied" } else { "NOT satisfied" };
        out.push_str(&format!(
            "{:<8} {roles}: energy {:.4}, {verdict}\n",
            t.concept, t.energy
        ));
    }
    if plan.actions.is_empty() {
        out.push_str("nothing needs to move\n");
    }
    for (k, a) in plan.actions.iter().enumerate() {
        let p = a.place.position;
        let note = if a.temporary {
            " (temporary, to break a cycle)"
        } else {
            ""
        };
        out.push_str(&format!(
            "{}. pick {} → place at ({:.3}, {:.3}){note}\n",
            k + 1,
            a.pick,
            p[0],
            p[1]
        ));
    }
    if plan.n_physical_violations > 0 {
        out.push_str(&format!(
            "{} footprints overlap or leave the table\n",
            plan.n_physical_violations
        ));
    }
    out
}
