//! `srem parse`: an instruction's program and, given a scene, its grounding.

use std::path::PathBuf;

/// Arguments of `srem parse`.
#[derive(Debug, clap::Args)]
pub(crate) struct ParseArgs {
    /// The instruction.
    text: String,
    /// A scene to ground the program in.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// The concept library folder (default: the shipped library).
    #[arg(long)]
    library: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub(crate) json: bool,
}

pub(crate) fn run(args: ParseArgs) -> anyhow::Result<()> {
    let library = crate::library_files::load_library(args.library.as_deref())?;
    let instruction = srem_plan::Instruction::read(&args.text, &library)?;
    let scene = args.scene.as_deref().map(crate::files::read_scene).transpose()?;
    // With a scene, the reading that grounds in it (an instruction can have two).
    let (program, grounding) = match &scene {
        Some(scene) => {
            let (program, goal) = instruction.reading(scene)?;
            (program, Some(grounding_json(&goal, scene)))
        }
        None => (instruction.program(), None),
    };
    if args.json {
        let mut out = serde_json::json!({ "program": program });
        if let Some(g) = grounding {
            out["grounding"] = g;
        }
        crate::outln!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        for predicate in &program.predicates {
            crate::outln!("{}", describe(predicate));
        }
        if let Some(ignored) = program.ignored_summary() {
            crate::outln!("{ignored}");
        }
        if let Some(g) = grounding {
            crate::outln!("grounding: {g}");
        }
    }
    Ok(())
}

/// The goal's terms with object ids instead of indices.
pub(crate) fn grounding_json(goal: &srem_plan::Goal, scene: &srem_plan::Scene) -> serde_json::Value {
    let ids = |idx: &[usize]| idx.iter().map(|&i| scene.objects[i].id.clone()).collect::<Vec<_>>();
    let terms: Vec<_> = goal
        .terms
        .iter()
        .map(|t| match t {
            srem_plan::Term::Relation {
                concept,
                subjects,
                references,
            } => serde_json::json!({
                "concept": concept, "subjects": ids(subjects), "references": ids(references) }),
            srem_plan::Term::Shape { concept, members } => {
                serde_json::json!({ "concept": concept, "members": ids(members) })
            }
        })
        .collect();
    serde_json::json!({ "terms": terms, "movable": ids(&goal.movable) })
}

fn describe(predicate: &srem_plan::Predicate) -> String {
    match predicate {
        srem_plan::Predicate::Relation {
            concept,
            subject,
            reference,
            ..
        } => {
            format!("{concept}({:?}, {:?})", subject.text, reference.text)
        }
        srem_plan::Predicate::Shape { concept, members, .. } => format!("{concept}({:?})", members.text),
    }
}
