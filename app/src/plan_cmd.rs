//! `srem plan`: the core's `Plan` of an instruction, printed as docs/formats.md's contract gives it.

use std::path::PathBuf;

use anyhow::Context as _;
use srem_core::{ConceptKind, EbmPlanner, Library, NoFrames, Plan, SamplerSettings, Scene};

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
    /// The concept library folder (default: the shipped library).
    #[arg(long)]
    library: Option<PathBuf>,
    #[command(flatten)]
    sampler: crate::sampler_args::SamplerArgs,
    /// Also write the plan as a Rerun recording (`.rrd`): boxes on a `langevin_step` timeline,
    /// term energies as scalars, the landscape as an image.
    #[arg(long, value_name = "FILE.rrd")]
    record: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub(crate) json: bool,
}

pub(crate) fn run(args: PlanArgs) -> anyhow::Result<()> {
    let library = crate::library_files::load_library(args.library.as_deref())?;
    let scene = crate::files::read_scene(&args.scene)?;
    let settings = SamplerSettings {
        seed: args.seed,
        record_frames: args.record.is_some(),
        ..args.sampler.settings()
    };
    let plan = plan(&scene, &args.instruction, library.clone(), settings)?;
    if let Some(path) = &args.record {
        record(path, &scene, &plan, &library, &args.instruction)?;
    }
    if args.json {
        crate::outln!("{}", serde_json::to_string_pretty(&plan.plan)?);
    } else {
        print!("{}", summary(&plan.plan));
    }
    Ok(())
}

#[cfg(feature = "rerun")]
fn record(
    path: &std::path::Path,
    scene: &Scene,
    plan: &PlanOutput,
    library: &Library,
    instruction: &str,
) -> anyhow::Result<()> {
    let record = crate::record::PlanRecord {
        scene,
        goal: &plan.goal,
        library,
        plan: &plan.plan,
        instruction,
    };
    let bytes = crate::record::recording_bytes(&record, &|| false)?.context("the recording was stopped")?;
    crate::files::write_atomic(path, &bytes)?;
    eprintln!("recorded {} steps to {}", plan.plan.frames.len(), path.display());
    Ok(())
}

#[cfg(not(feature = "rerun"))]
fn record(path: &std::path::Path, _: &Scene, _: &PlanOutput, _: &Library, _: &str) -> anyhow::Result<()> {
    anyhow::bail!(
        "--record {}: this srem was built without the `rerun` feature (rebuild with default features)",
        path.display()
    )
}

/// A planned instruction: the plan, and the grounded goal it came from.
pub struct PlanOutput {
    /// The plan; its JSON is docs/formats.md's `srem plan --json` contract.
    pub plan: Plan,
    /// The grounded goal (object indices), for the recording's landscapes.
    pub goal: srem_core::Goal,
}

/// Parses, grounds and plans `instruction` in `scene`: docs/formats.md's `plan` contract.
pub fn plan(
    scene: &Scene,
    instruction: &str,
    library: Library,
    settings: SamplerSettings,
) -> anyhow::Result<PlanOutput> {
    let program = srem_core::parse(instruction, library.lexicon())?;
    let goal = srem_core::ground_with(&program, scene, &library)?;
    let planner = EbmPlanner::new(library, settings);
    let plan = planner
        .plan_goal(scene, &program, &goal, &mut settings.rng(), &|| false, &mut NoFrames)
        .context("while planning the goal layout")?
        .context("the planner was stopped")?;
    Ok(PlanOutput { plan, goal })
}

fn summary(plan: &Plan) -> String {
    let mut out = String::new();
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
