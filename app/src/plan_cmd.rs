//! `srem plan`: a goal layout and pick-and-place actions, as docs/formats.md's contract gives them.

use std::path::PathBuf;

use anyhow::Context as _;
use serde_json::{Value, json};
use srem_core::{EbmPlanner, Library, SampleResult, SamplerSettings, Scene, Term};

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
        crate::outln!("{}", serde_json::to_string_pretty(&plan.json)?);
    } else {
        print!("{}", summary(&plan));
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
        frames: &plan.sample.frames,
        instruction,
    };
    let bytes = crate::record::recording_bytes(&record, &|| false)?.context("the recording was stopped")?;
    crate::files::write_atomic(path, &bytes)?;
    eprintln!("recorded {} steps to {}", plan.sample.frames.len(), path.display());
    Ok(())
}

#[cfg(not(feature = "rerun"))]
fn record(path: &std::path::Path, _: &Scene, _: &PlanOutput, _: &Library, _: &str) -> anyhow::Result<()> {
    anyhow::bail!(
        "--record {}: this srem was built without the `rerun` feature (rebuild with default features)",
        path.display()
    )
}

/// A planned instruction: the contract's JSON and the sampler's full result.
pub struct PlanOutput {
    /// docs/formats.md's `srem plan --json` object.
    pub json: Value,
    /// The grounded goal.
    pub goal: srem_core::Goal,
    /// Frames, chains and term reports.
    pub sample: SampleResult,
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
    let sample = planner
        .sample(scene, &goal, &mut settings.rng())
        .context("while sampling the goal layout")?;
    let actions = srem_core::plan_actions(scene, &sample.layout).context("while ordering the actions")?;
    let ids = |idx: &[usize]| idx.iter().map(|&i| scene.objects[i].id.clone()).collect::<Vec<_>>();
    let objects: Vec<Value> = scene
        .objects
        .iter()
        .zip(&sample.layout.centers)
        .map(|(o, c)| json!({ "id": o.id, "position": [c[0], c[1], o.position[2]], "yaw": o.yaw }))
        .collect();
    let moved = ids(&srem_core::moved_objects(scene, &sample.layout));
    let terms: Vec<Value> = goal
        .terms
        .iter()
        .zip(&sample.terms)
        .map(|(term, report)| {
            let mut t = match term {
                Term::Relation {
                    concept,
                    subjects,
                    references,
                } => {
                    json!({ "concept": concept, "subjects": ids(subjects), "references": ids(references) })
                }
                Term::Shape { concept, members } => json!({ "concept": concept, "members": ids(members) }),
            };
            t["energy"] = json!(report.energy);
            t["satisfied"] = json!(report.satisfied);
            t
        })
        .collect();
    let json = json!({
        "program": program,
        "goal": { "objects": objects },
        "moved": moved,
        "actions": actions,
        "terms": terms,
    });
    Ok(PlanOutput { json, sample, goal })
}

fn summary(plan: &PlanOutput) -> String {
    let mut out = String::new();
    let empty = Vec::new();
    let terms = plan.json["terms"].as_array().unwrap_or(&empty);
    for t in terms {
        let roles = match t.get("members") {
            Some(m) => format!("members {m}"),
            None => format!("{} → {}", t["subjects"], t["references"]),
        };
        let verdict = if t["satisfied"].as_bool() == Some(true) {
            "satisfied"
        } else {
            "NOT satisfied"
        };
        let concept = t["concept"].as_str().unwrap_or("?");
        let energy = t["energy"].as_f64().unwrap_or(f64::NAN);
        out.push_str(&format!("{concept:<8} {roles}: energy {energy:.4}, {verdict}\n"));
    }
    let actions = plan.json["actions"].as_array().unwrap_or(&empty);
    if actions.is_empty() {
        out.push_str("nothing needs to move\n");
    }
    for (k, a) in actions.iter().enumerate() {
        let p = &a["place"]["position"];
        let note = if a.get("temporary").is_some() {
            " (temporary, to break a cycle)"
        } else {
            ""
        };
        out.push_str(&format!(
            "{}. pick {} → place at ({:.3}, {:.3}){note}\n",
            k + 1,
            a["pick"].as_str().unwrap_or("?"),
            p[0].as_f64().unwrap_or(f64::NAN),
            p[1].as_f64().unwrap_or(f64::NAN)
        ));
    }
    if plan.sample.n_physical_violations > 0 {
        out.push_str(&format!(
            "{} footprints overlap or leave the table\n",
            plan.sample.n_physical_violations
        ));
    }
    out
}
