//! `srem bench generate`, `srem bench examples`, `srem bench run` and `srem bench sim`.
//!
//! `generate` writes one pretty JSON file per episode, `DIR/SUITE-SPLIT-NNNN.episode.json`, each
//! written atomically. `examples` writes `DIR/NAME.examples.json` for every built-in concept.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use srem_eval::{Episodes, Phrasing};
use srem_execute::{ClosedLoop, Loop, Perception};
use srem_plan::{Library, Planner};

use crate::suite_args::EpisodeArgs;

/// Arguments of `srem bench run`.
#[derive(Debug, clap::Args)]
pub(crate) struct RunArgs {
    #[command(flatten)]
    episodes: EpisodeArgs,
    /// The planner: initial, sequential or ebm.
    #[arg(long)]
    planner: String,
    /// Also write the table as JSON to this file.
    #[arg(long)]
    json: Option<PathBuf>,
    #[command(flatten)]
    library: crate::library_files::LibraryArg,
    /// How instructions are worded: `canonical` (the generators' templates) or `natural` (the same
    /// requests reworded in the styles people type, seeded by the episode).
    #[arg(long, default_value = "canonical")]
    phrasing: String,
    #[command(flatten)]
    sampler: crate::sampler_args::SamplerArgs,
    /// Also carry every plan out (`sim`: the simulated UR5e) and score what it left on the table.
    #[arg(long, value_name = "BACKEND")]
    execute: Option<String>,
    /// With `--execute`: `open`, or `closed` (look again after the actions and retry the misses).
    #[arg(long = "loop", value_name = "open|closed", default_value_t = Loop::Open, requires = "execute")]
    loop_kind: Loop,
    /// With `--execute`: `state` (the scene file's poses), or `render` (ground, plan and move on
    /// what the simulator's top-down heightmap shows, perceived).
    #[arg(long, value_name = "state|render", default_value_t = Perception::State, requires = "execute")]
    perception: Perception,
    /// With `--loop closed`: the footprint IoU with its goal box at which the loop counts an
    /// object done (for the objects its terms do not judge, and for which to retry).
    #[arg(long, value_name = "IOU", default_value_t = ClosedLoop::PAPER.done_iou, requires = "execute")]
    done_iou: f64,
}

/// Arguments of `srem bench generate`.
#[derive(Debug, clap::Args)]
pub(crate) struct GenerateArgs {
    #[command(flatten)]
    episodes: EpisodeArgs,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

/// Arguments of `srem bench examples`.
#[derive(Debug, clap::Args)]
pub(crate) struct ExamplesArgs {
    /// Output folder.
    #[arg(long, default_value = "scenes/examples")]
    out: PathBuf,
    /// Seed of the draws.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Concepts to write, comma-separated (default: every built-in concept).
    #[arg(long, default_value = "left,right,behind,front,inside,circle,line")]
    concepts: String,
}

pub(crate) fn generate(args: &GenerateArgs) -> anyhow::Result<()> {
    let (suites, splits) = args.episodes.suites_and_splits()?;
    let mut n_written = 0usize;
    for &suite in &suites {
        for &split in &splits {
            for index in 0..args.episodes.episodes {
                let episode = srem_eval::generate(suite, split, index, args.episodes.seed)
                    .with_context(|| format!("generating {} {} episode {index}", suite.name(), split.name()))?;
                let path = args
                    .out
                    .join(format!("{}-{}-{index:04}.episode.json", suite.name(), split.name()));
                crate::files::write_atomic(&path, episode.to_json().as_bytes())?;
                n_written += 1;
            }
        }
    }
    crate::outln!("wrote {n_written} episodes to {}", args.out.display());
    Ok(())
}

/// Examples per concept: ten, forty for inside (as the reference trains them).
fn n_examples(concept: &str) -> usize {
    if concept == "inside" { 40 } else { 10 }
}

pub(crate) fn examples(args: &ExamplesArgs) -> anyhow::Result<()> {
    let library = crate::library_files::shipped_library()?;
    for concept in args.concepts.split(',').map(str::trim).filter(|c| !c.is_empty()) {
        // One stream per concept name, so adding a concept never changes the others' files.
        let mut rng = ChaCha8Rng::seed_from_u64(args.seed ^ name_hash(concept));
        let mut set = srem_eval::example_set(concept, n_examples(concept), &mut rng)
            .with_context(|| format!("drawing the examples of {concept:?}"))?;
        if let Some(card) = library.get(concept) {
            set.words = card.card.words.clone();
        }
        let path: PathBuf = Path::new(&args.out).join(format!("{concept}.examples.json"));
        crate::files::write_atomic(&path, set.to_json().as_bytes())?;
        crate::outln!(
            "wrote {} examples of {concept} to {}",
            set.examples.len(),
            path.display()
        );
    }
    Ok(())
}

/// FNV-1a 64 of a name.
fn name_hash(name: &str) -> u64 {
    name.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The planner named `name`. The one place planners are looked up by name.
pub(crate) fn planner_by_name(
    name: &str,
    library: &Library,
    settings: srem_plan::SamplerSettings,
) -> anyhow::Result<Box<dyn Planner>> {
    match name {
        "initial" => Ok(Box::new(srem_eval::InitialPlanner)),
        "sequential" => Ok(Box::new(srem_eval::SequentialPlanner)),
        // The Langevin planner over the trained concepts of `library`; frames are not needed here.
        "ebm" => {
            let settings = srem_plan::SamplerSettings {
                record_frames: false,
                ..settings
            };
            Ok(Box::new(srem_plan::EbmPlanner::new(library.clone(), settings)))
        }
        other => anyhow::bail!("unknown planner {other:?}; expected initial, sequential or ebm"),
    }
}

pub(crate) fn run_bench(args: &RunArgs) -> anyhow::Result<()> {
    let (suites, splits) = args.episodes.suites_and_splits()?;
    let library = args.library.load()?;
    let planner = planner_by_name(&args.planner, &library, args.sampler.settings())?;
    let phrasing = Phrasing::from_name(&args.phrasing)
        .with_context(|| format!("--phrasing {:?}: expected canonical or natural", args.phrasing))?;
    anyhow::ensure!(
        args.done_iou > 0.0 && args.done_iou <= 1.0,
        "--done-iou {}: expected an IoU in (0, 1]",
        args.done_iou
    );
    let executor = match args.execute.as_deref() {
        None => None,
        Some("sim") => Some(srem_execute::SimExecutor {
            loop_kind: args.loop_kind,
            closed_loop: ClosedLoop {
                done_iou: args.done_iou,
                ..ClosedLoop::PAPER
            },
            perception: args.perception,
        }),
        Some(other) => anyhow::bail!("--execute {other:?}: the benchmark executes on `sim` only"),
    };
    let mut rows = Vec::new();
    let mut executed_rows = Vec::new();
    for &suite in &suites {
        for &split in &splits {
            let episodes = Episodes {
                suite,
                split,
                n_episodes: args.episodes.episodes,
                seed: args.episodes.seed,
                phrasing,
            };
            match &executor {
                None => rows.push(srem_eval::evaluate(
                    suite,
                    split,
                    episodes.n_episodes,
                    episodes.seed,
                    planner.as_ref(),
                    &library,
                    phrasing,
                )?),
                Some(executor) => {
                    let started = std::time::Instant::now();
                    let camera = srem_execute::RenderPerceiver;
                    let perceiver: Option<&dyn srem_eval::Perceiver> =
                        (args.perception == Perception::Render).then_some(&camera as &dyn srem_eval::Perceiver);
                    let (row, executed) =
                        srem_eval::evaluate_seen(&episodes, planner.as_ref(), &library, executor, perceiver)?;
                    executed_rows.push((row.clone(), executed, started.elapsed().as_secs_f64()));
                    rows.push(row);
                }
            }
        }
    }
    crate::outln!(
        "planner {}, seed {}, {} episodes per suite and split, {} phrasing",
        planner.name(),
        args.episodes.seed,
        args.episodes.episodes,
        args.phrasing.trim()
    );
    crate::outln!(
        "{:<18} {:<15} {:>5} {:>6} {:>6} {:>6} {:>7} {:>7} {:>9} {:>9}",
        "suite",
        "split",
        "n",
        "parse",
        "ground",
        "plan",
        "TP",
        "TC",
        "rel held",
        "physical"
    );
    for r in &rows {
        let held = r.relations_held.map_or_else(|| "-".to_string(), |h| format!("{h:.1}"));
        crate::outln!(
            "{:<18} {:<15} {:>5} {:>6} {:>6} {:>6} {:>7.1} {:>7.1} {:>9} {:>9.1}",
            r.suite,
            r.split,
            r.episodes,
            r.parse_failures,
            r.ground_failures,
            r.plan_failures,
            r.tp,
            r.tc,
            held,
            r.physical
        );
    }
    crate::outln!(
        "parse/ground/plan: episodes that failed there (scored 0); rel held: share of single relations that hold"
    );
    if !executed_rows.is_empty() {
        print_executed(&executed_rows)?;
        print_closed_loop(&executed_rows, args.done_iou)?;
    }
    if let Some(path) = &args.json {
        let executed: Vec<_> = executed_rows
            .iter()
            .map(|(row, executed, wall_s)| {
                serde_json::json!({ "suite": row.suite, "split": row.split, "executed": executed, "total_wall_s": wall_s })
            })
            .collect();
        let body = serde_json::json!({
            "planner": planner.name(),
            "seed": args.episodes.seed,
            "rows": rows,
            "executed": executed,
        });
        crate::files::write_atomic(path, serde_json::to_string_pretty(&body)?.as_bytes())?;
    }
    Ok(())
}

fn print_executed(rows: &[(srem_eval::Row, srem_eval::ExecutedRow, f64)]) -> anyhow::Result<()> {
    crate::outln!();
    crate::outln!(
        "{:<18} {:<15} {:>7} {:>7} {:>7} {:>7} {:>6} {:>7} {:>6} {:>7} {:>7} {:>8} {:>8}",
        format!(
            "executed ({})",
            rows.first().map_or("sim", |(_, e, _)| e.backend.as_str())
        ),
        "split",
        "TP",
        "TC",
        "plan TP",
        "reached",
        "robot",
        "refused",
        "acts",
        "sim s",
        "wall s",
        "steps/s",
        "total s"
    );
    for (row, e, total_wall_s) in rows {
        crate::outln!(
            "{:<18} {:<15} {:>7.1} {:>7.1} {:>7.1} {:>7.1} {:>6.1} {:>7} {:>6.2} {:>7.1} {:>7.3} {:>8.0} {:>8.1}",
            row.suite,
            row.split,
            e.tp,
            e.tc,
            row.tp,
            e.goal_reached,
            e.robot_failures,
            e.execute_failures,
            e.actions_per_episode,
            e.sim_s_per_episode,
            e.wall_s_per_episode,
            e.steps_per_s,
            total_wall_s
        );
    }
    for (row, e, _) in rows {
        if let Some(accuracy) = e.grounding_accuracy {
            crate::outln!(
                "{:<18} {:<15} grounded on the camera's view: {accuracy:.1} % of terms name the true objects; {} episodes \
                 the camera failed on",
                row.suite,
                row.split,
                e.perceive_failures
            );
        }
    }
    crate::outln!(
        "TP/TC scored by the oracle on what the arm left (an object off the table fails its relations); reached: % of \
         planned episodes whose moved objects all rest within 1 cm and 15° of their places; robot: % whose executed \
         reward is below the planned one (the paper: goal reached 93 comp-one-step, 70 comp-group; robot failures 6.0 \
         comp-group); refused: episodes the executor could not run; sim s, wall s: per episode, executing only; total \
         s: the suite and split, planning included"
    );
    Ok(())
}

/// The paper's failure detection (its appendix table): suite, precision, recall, accuracy.
const PAPER_FAILURE_DETECTION: [(&str, f64, f64, f64); 2] =
    [("comp-group", 80.5, 82.5, 85.0), ("comp-one-step", 71.4, 19.2, 77.0)];

/// The closed loop's retries and its failure detector against the oracle, beside the paper's.
fn print_closed_loop(rows: &[(srem_eval::Row, srem_eval::ExecutedRow, f64)], done_iou: f64) -> anyhow::Result<()> {
    if rows.iter().all(|(_, e, _)| e.failure_detection.is_none()) {
        return Ok(());
    }
    let figure = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| format!("{v:.1}"));
    crate::outln!();
    crate::outln!(
        "{:<18} {:<15} {:>7} {:>7} {:>5} {:>5} {:>5} {:>5} {:>6} {:>6} {:>6}   {:>17}",
        format!("closed loop ({done_iou})"),
        "split",
        "retries",
        "rounds",
        "TP",
        "FP",
        "FN",
        "TN",
        "prec",
        "recall",
        "acc",
        "paper prec/rec/acc"
    );
    // Per suite and split, then per suite over its splits (retries weighted by episodes run).
    let mut lines: Vec<(String, String, f64, f64, srem_eval::FailureDetection)> = Vec::new();
    let mut suites: Vec<&str> = Vec::new();
    for (row, e, _) in rows {
        let Some(d) = e.failure_detection else { continue };
        lines.push((
            row.suite.clone(),
            row.split.clone(),
            e.retry_actions_per_episode,
            e.rounds_per_episode,
            d,
        ));
        if !suites.contains(&row.suite.as_str()) {
            suites.push(&row.suite);
        }
    }
    let n_split_lines = lines.len();
    for suite in suites {
        let parts: Vec<_> = lines[..n_split_lines]
            .iter()
            .filter(|l| l.0 == suite)
            .cloned()
            .collect();
        if parts.len() < 2 {
            continue;
        }
        let mut d = srem_eval::FailureDetection::default();
        let (mut retries, mut rounds, mut n) = (0.0, 0.0, 0.0);
        for (.., r, k, part) in &parts {
            let w = part.n_episodes() as f64;
            retries += r * w;
            rounds += k * w;
            n += w;
            d.true_positives += part.true_positives;
            d.false_positives += part.false_positives;
            d.false_negatives += part.false_negatives;
            d.true_negatives += part.true_negatives;
        }
        let per = |x: f64| if n > 0.0 { x / n } else { 0.0 };
        lines.push((suite.to_string(), "all".to_string(), per(retries), per(rounds), d));
    }
    for (suite, split, retries, rounds, d) in &lines {
        let paper = PAPER_FAILURE_DETECTION
            .iter()
            .find(|(name, ..)| name == suite)
            .map_or_else(|| "-".to_string(), |(_, p, r, a)| format!("{p:.1}/{r:.1}/{a:.1}"));
        crate::outln!(
            "{:<18} {:<15} {:>7.2} {:>7.2} {:>5} {:>5} {:>5} {:>5} {:>6} {:>6} {:>6}   {:>17}",
            suite,
            split,
            retries,
            rounds,
            d.true_positives,
            d.false_positives,
            d.false_negatives,
            d.true_negatives,
            figure(d.precision()),
            figure(d.recall()),
            figure(d.accuracy()),
            paper
        );
    }
    crate::outln!(
        "retries: retry actions per episode; rounds: rounds of actions per episode; TP..TN: the loop's failure \
         detector at its first look (after the planned actions) against the oracle then, per episode, a failure \
         (the instruction not satisfied) being positive; prec, recall, acc in %"
    );
    Ok(())
}

/// Arguments of `srem bench sim`.
#[derive(Debug, clap::Args)]
pub(crate) struct SimBenchArgs {
    /// The scene (default: the embedded default scene).
    #[arg(long)]
    scene: Option<PathBuf>,
    /// The object to move (default: the scene's first object).
    #[arg(long)]
    pick: Option<String>,
    /// Where to put it, `X,Y` in world metres (default: 10 cm towards the robot's left, +y).
    #[arg(long, value_name = "X,Y")]
    to: Option<String>,
    /// Steps of the settled scene with the arm parked, for the idle figure.
    #[arg(long, default_value_t = 2400)]
    idle_steps: u64,
    /// Repeat the measurement this many times and report the median.
    #[arg(long, default_value_t = 5)]
    repeats: usize,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub(crate) fn sim_bench(args: &SimBenchArgs) -> anyhow::Result<()> {
    let scene = match &args.scene {
        Some(path) => crate::files::read_scene(path)?,
        None => crate::files::default_scene()?,
    };
    let object = match &args.pick {
        Some(id) => scene
            .objects
            .iter()
            .find(|o| &o.id == id)
            .with_context(|| format!("--pick {id:?}: the scene has no object with that id"))?,
        None => scene.objects.first().context("the scene has no objects")?,
    };
    let to_xy = match &args.to {
        Some(text) => parse_xy(text).with_context(|| format!("--to {text:?}: expected X,Y in metres, e.g. 0.5,0.1"))?,
        None => [object.position[0], object.position[1] + 0.1],
    };
    anyhow::ensure!(args.repeats >= 1, "--repeats must be at least 1");
    let mut runs = Vec::with_capacity(args.repeats);
    for _ in 0..args.repeats {
        runs.push(srem_sim::bench_sim(&scene, &object.id, to_xy, args.idle_steps)?);
    }
    let median = |f: fn(&srem_sim::SimBench) -> f64| {
        let mut v: Vec<f64> = runs.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let moving = median(|b| b.steps_per_s_arm_moving);
    let idle = median(|b| b.steps_per_s_idle);
    let wall = median(|b| b.pick_place_wall_s);
    let last = &runs[runs.len() - 1];
    if args.json {
        let body = serde_json::json!({
            "steps_per_s_arm_moving": moving,
            "steps_per_s_idle": idle,
            "pick_place_wall_s": wall,
            "pick_place_sim_s": last.pick_place_sim_s,
            "pick_place_steps": last.pick_place_steps,
            "outcome": last.outcome,
            "settle_drift_m": last.settle_drift_m,
            "repeats": args.repeats,
        });
        crate::outln!("{}", serde_json::to_string_pretty(&body)?);
    } else {
        crate::outln!(
            "{} objects; pick {} to ({:.3}, {:.3}); median of {} runs, one thread",
            scene.objects.len(),
            object.id,
            to_xy[0],
            to_xy[1],
            args.repeats
        );
        crate::outln!("physics steps per second, arm moving: {moving:.0}");
        crate::outln!("physics steps per second, arm parked: {idle:.0}");
        crate::outln!(
            "one pick-and-place: {wall:.3} s wall for {:.1} s simulated ({} steps), {:?}",
            last.pick_place_sim_s,
            last.pick_place_steps,
            last.outcome
        );
    }
    Ok(())
}

fn parse_xy(text: &str) -> Option<[f64; 2]> {
    let (x, y) = text.split_once(',')?;
    let xy = [x.trim().parse().ok()?, y.trim().parse().ok()?];
    xy.iter().all(|v: &f64| v.is_finite()).then_some(xy)
}
