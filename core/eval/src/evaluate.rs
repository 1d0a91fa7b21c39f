//! Scoring a planner on a benchmark suite: every episode parsed, grounded, planned and scored by
//! the oracle, as `srem bench run` reports it; with an [`Executor`], also carried out and scored
//! on what the execution left on the table. Wall clock is read only to report how long it took.

use std::time::Instant;

use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use srem_plan::{Goal, Instruction, Library, Planner, Result, Scene, TermModel, term_models};

use crate::episode::{Episode, Split, Suite};
use crate::generate::generate;
use crate::metrics::{FailureDetection, Score, is_physical, relation_fraction, reward, reward_on_table};
use crate::phrasing::{Phrasing, natural_instruction};

/// How a planner scored on one suite and split.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// The suite's name.
    pub suite: String,
    /// The split's name.
    pub split: String,
    /// Episodes run.
    pub episodes: usize,
    /// Instructions the parser refused (scored 0).
    pub parse_failures: usize,
    /// Programs that did not ground (scored 0).
    pub ground_failures: usize,
    /// Planner errors (scored 0).
    pub plan_failures: usize,
    /// Task Progress, mean reward × 100.
    pub tp: f64,
    /// Task Completion, share of full rewards × 100.
    pub tc: f64,
    /// For relation suites: share of single relations that hold (the reference's partial credit) × 100.
    pub relations_held: Option<f64>,
    /// Share of layouts that are physically possible (in bounds, no overlaps but inside) × 100.
    pub physical: f64,
}

/// What carrying out a planned layout left on the table, as an [`Executor`] reports it.
#[derive(Debug, Clone)]
pub struct Executed {
    /// Every object of the scene where it came to rest (an object that fell keeps its last pose).
    pub scene: Scene,
    /// Ids of the objects that left the table: every relation or shape naming one fails.
    pub off_table: Vec<String>,
    /// Whether every object the plan moved came to rest within tolerance of its planned place.
    pub goal_reached: bool,
    /// Pick-and-place actions carried out (temporary put-downs included).
    pub n_actions: usize,
    /// Of those, the retries: actions of a closed loop's rounds after the first.
    pub n_retry_actions: usize,
    /// Rounds of actions run (1 for an open loop).
    pub n_rounds: u32,
    /// A closed loop's first look, after the planned actions ran (none for an open loop).
    pub first_check: Option<LoopCheck>,
    /// Simulated time of the run, seconds.
    pub sim_s: f64,
    /// Physics steps of the run.
    pub n_steps: u64,
}

/// A closed loop's look at the table: what the oracle scores of that moment, and what the loop's
/// own failure detector judged.
#[derive(Debug, Clone)]
pub struct LoopCheck {
    /// Every object of the scene where it stood when the loop looked.
    pub scene: Scene,
    /// Ids of the objects off the table then.
    pub off_table: Vec<String>,
    /// Whether the loop judged the rearrangement failed (an object off its goal box, or not found).
    pub failure_detected: bool,
}

/// Carries a plan out: from the scene before to the planned layout after (same objects, same
/// order), and reports what it left on the table. The benchmark knows nothing of how.
pub trait Executor {
    /// A short name, as `--execute` takes it.
    fn name(&self) -> &str;

    /// Moves the objects of `before` towards `after`; `terms` is the instruction as the planner
    /// grounded it, for an executor that checks its own work (never the oracle).
    fn execute(
        &self,
        before: &Scene,
        after: &Scene,
        terms: Option<&GoalTerms>,
    ) -> std::result::Result<Executed, String>;
}

/// The instruction as grounded and planned, carried over to the true objects: its terms over
/// indices of the scene before (the executor's), each with the library's model of its concept
/// (energy and threshold), as the planner had them.
#[derive(Debug, Clone)]
pub struct GoalTerms {
    /// The terms, on the true objects.
    pub goal: Goal,
    /// One model per term, in order.
    pub models: Vec<TermModel>,
}

/// What a camera made of a scene: the objects it found, and for each the true object it shows.
#[derive(Debug, Clone)]
pub struct Seen {
    /// The perceived scene.
    pub scene: Scene,
    /// Per perceived object, the id of the true object it is, if any.
    pub true_ids: Vec<Option<String>>,
}

/// Looks at an episode's scene: instructions are then grounded and planned on what it sees, and
/// the goal is carried back to the true objects. The benchmark knows nothing of how.
pub trait Perceiver {
    /// What it sees of `scene`.
    fn perceive(&self, scene: &Scene) -> std::result::Result<Seen, String>;
}

/// How the executed plans of one suite and split scored.
#[derive(Debug, Clone, Serialize)]
pub struct ExecutedRow {
    /// The executor's name.
    pub backend: String,
    /// Task Progress of the layouts the executor left, mean reward × 100.
    pub tp: f64,
    /// Task Completion of those layouts × 100.
    pub tc: f64,
    /// Share of planned episodes whose moved objects all reached their places × 100.
    pub goal_reached: f64,
    /// Share of planned episodes whose executed reward is below the planned one × 100.
    pub robot_failures: f64,
    /// Episodes the executor refused or failed on (scored 0).
    pub execute_failures: usize,
    /// Mean actions per executed episode.
    pub actions_per_episode: f64,
    /// Mean retry actions (a closed loop's rounds after the first) per executed episode.
    pub retry_actions_per_episode: f64,
    /// Mean rounds of actions per executed episode (1 for an open loop).
    pub rounds_per_episode: f64,
    /// With a closed loop: its failure detector at the first look (after the planned actions)
    /// against the oracle at that moment, per episode, a failure being the positive class.
    pub failure_detection: Option<FailureDetection>,
    /// Mean simulated seconds per executed episode.
    pub sim_s_per_episode: f64,
    /// Mean wall seconds the executor took per episode (planning not included).
    pub wall_s_per_episode: f64,
    /// Physics steps per wall second over all executed episodes.
    pub steps_per_s: f64,
    /// With a perceiver: share of grounded terms that name exactly the true objects the scene
    /// file's grounding names × 100.
    pub grounding_accuracy: Option<f64>,
    /// With a perceiver: episodes it failed on (scored 0).
    pub perceive_failures: usize,
}

/// Parses, grounds, plans and scores every episode of a suite and split, worded as `phrasing` says.
pub fn evaluate(
    suite: Suite,
    split: Split,
    n_episodes: usize,
    seed: u64,
    planner: &dyn Planner,
    library: &Library,
    phrasing: Phrasing,
) -> Result<Row> {
    let episodes = Episodes {
        suite,
        split,
        n_episodes,
        seed,
        phrasing,
    };
    evaluate_with(&episodes, planner, library, None, None).map(|(row, _)| row)
}

/// As [`evaluate`], and each planned layout is also carried out by `executor` and scored on what it
/// left on the table.
pub fn evaluate_executed(
    episodes: &Episodes,
    planner: &dyn Planner,
    library: &Library,
    executor: &dyn Executor,
) -> Result<(Row, ExecutedRow)> {
    evaluate_seen(episodes, planner, library, executor, None)
}

/// As [`evaluate_executed`], and with a `perceiver` each instruction is grounded and planned on
/// what it sees; the planned centres are carried back to the true objects it matched.
pub fn evaluate_seen(
    episodes: &Episodes,
    planner: &dyn Planner,
    library: &Library,
    executor: &dyn Executor,
    perceiver: Option<&dyn Perceiver>,
) -> Result<(Row, ExecutedRow)> {
    let (row, executed) = evaluate_with(episodes, planner, library, Some(executor), perceiver)?;
    let executed = executed.ok_or_else(|| srem_plan::Error::invalid("the executor ran on no episode"))?;
    Ok((row, executed))
}

/// The benchmark's reading of an episode's instruction, worded as `phrasing` says: read with the
/// library's words, it grounds with the library as the judge of referring expressions, through
/// the core's one door (`srem_plan::Instruction`), as the page and `srem plan` do.
pub fn read_episode<'l>(episode: &Episode, phrasing: Phrasing, library: &'l Library) -> Result<Instruction<'l>> {
    let text = match phrasing {
        Phrasing::Canonical => episode.instruction.clone(),
        Phrasing::Natural => natural_instruction(&episode.instruction, episode.seed),
    };
    Instruction::read(&text, library)
}

/// The true ids a term names, in a fixed order: (role, ids) per role.
fn term_ids(term: &srem_plan::Term, ids: &dyn Fn(usize) -> Option<String>) -> Vec<Vec<Option<String>>> {
    let sorted = |v: &[usize]| {
        let mut out: Vec<Option<String>> = v.iter().map(|&i| ids(i)).collect();
        out.sort();
        out
    };
    match term {
        srem_plan::Term::Relation {
            subjects, references, ..
        } => vec![sorted(subjects), sorted(references)],
        srem_plan::Term::Shape { members, .. } => vec![sorted(members)],
    }
}

/// `goal` (grounded on `plan_scene`) on the objects of `truth`, with the library's models: through
/// the perceived objects' true ids when `seen`. `None` when a term names an object that stands for
/// no true one, or a concept has no model: the executor then has no terms to check.
fn goal_terms(
    library: &Library,
    plan_scene: &Scene,
    goal: &Goal,
    truth: &Scene,
    seen: Option<&Seen>,
) -> Option<GoalTerms> {
    let models = term_models(library, plan_scene, goal).ok()?;
    let to_truth = |i: usize| -> Option<usize> {
        match seen {
            None => Some(i),
            Some(seen) => seen.true_ids.get(i)?.as_ref().and_then(|id| truth.index_of(id)),
        }
    };
    let map = |v: &[usize]| v.iter().map(|&i| to_truth(i)).collect::<Option<Vec<usize>>>();
    let terms = goal
        .terms
        .iter()
        .map(|term| {
            Some(match term {
                srem_plan::Term::Relation {
                    concept,
                    subjects,
                    references,
                } => srem_plan::Term::Relation {
                    concept: concept.clone(),
                    subjects: map(subjects)?,
                    references: map(references)?,
                },
                srem_plan::Term::Shape { concept, members } => srem_plan::Term::Shape {
                    concept: concept.clone(),
                    members: map(members)?,
                },
            })
        })
        .collect::<Option<Vec<_>>>()?;
    Some(GoalTerms {
        goal: Goal::new(terms),
        models,
    })
}

/// Which episodes to run, and how to word them.
#[derive(Debug, Clone, Copy)]
pub struct Episodes {
    /// The suite.
    pub suite: Suite,
    /// The split.
    pub split: Split,
    /// How many, from index 0.
    pub n_episodes: usize,
    /// The generators' seed.
    pub seed: u64,
    /// How instructions are worded.
    pub phrasing: Phrasing,
}

/// Sums of the executed episodes.
#[derive(Default)]
struct ExecutedTally {
    rewards: Vec<f64>,
    n_reached: usize,
    n_robot_failures: usize,
    n_failures: usize,
    n_actions: usize,
    n_retry_actions: usize,
    n_rounds: u64,
    detection: Option<FailureDetection>,
    sim_s: f64,
    wall_s: f64,
    n_steps: u64,
    n_terms: usize,
    n_terms_right: usize,
    n_perceive_failures: usize,
}

fn evaluate_with(
    episodes: &Episodes,
    planner: &dyn Planner,
    library: &Library,
    executor: Option<&dyn Executor>,
    perceiver: Option<&dyn Perceiver>,
) -> Result<(Row, Option<ExecutedRow>)> {
    let Episodes {
        suite,
        split,
        n_episodes,
        seed,
        phrasing,
    } = *episodes;
    let (mut parse_failures, mut ground_failures, mut plan_failures) = (0, 0, 0);
    let mut rewards = Vec::with_capacity(n_episodes);
    let mut held = Vec::new();
    let mut n_physical = 0usize;
    let mut tally = ExecutedTally::default();
    for index in 0..n_episodes {
        let episode = generate(suite, split, index, seed)?;
        let instruction = match read_episode(&episode, phrasing, library) {
            Ok(instruction) => instruction,
            Err(_) => {
                parse_failures += 1;
                rewards.push(0.0);
                held.push(0.0);
                tally.rewards.push(0.0);
                continue;
            }
        };
        let seen = match perceiver.map(|p| p.perceive(&episode.scene)) {
            None => None,
            Some(Ok(seen)) => Some(seen),
            Some(Err(_)) => {
                tally.n_perceive_failures += 1;
                rewards.push(0.0);
                held.push(0.0);
                tally.rewards.push(0.0);
                continue;
            }
        };
        let plan_scene = seen.as_ref().map_or(&episode.scene, |s| &s.scene);
        let goal = match instruction.ground(plan_scene) {
            Ok(g) => g,
            Err(_) => {
                ground_failures += 1;
                rewards.push(0.0);
                held.push(0.0);
                tally.rewards.push(0.0);
                if seen.is_some() {
                    tally.n_terms += 1;
                }
                continue;
            }
        };
        if let Some(seen) = &seen {
            // Grounded on what was seen, each term should name the objects the scene file names.
            let truth_goal = instruction.ground(&episode.scene).ok();
            let seen_id = |i: usize| seen.true_ids.get(i).cloned().flatten();
            let true_id = |i: usize| episode.scene.objects.get(i).map(|o| o.id.clone());
            for (k, term) in goal.terms.iter().enumerate() {
                tally.n_terms += 1;
                let right = truth_goal.as_ref().and_then(|g| g.terms.get(k)).is_some_and(|t| {
                    t.concept() == term.concept() && term_ids(t, &true_id) == term_ids(term, &seen_id)
                });
                tally.n_terms_right += usize::from(right);
            }
        }
        let mut rng = ChaCha8Rng::seed_from_u64(episode.seed ^ 0x005e_ed0f_91a2);
        let layout = match planner.plan(plan_scene, &goal, &mut rng) {
            Ok(l) if l.centers.len() == plan_scene.objects.len() => l,
            _ => {
                plan_failures += 1;
                rewards.push(0.0);
                held.push(0.0);
                tally.rewards.push(0.0);
                continue;
            }
        };
        // Only movable objects may move, whatever the planner returned; a plan made on what was
        // seen moves the true objects that were matched.
        let mut centers = episode.scene.centers();
        for &i in &goal.movable {
            let target = match &seen {
                None => Some(i),
                Some(seen) => seen.true_ids[i].as_ref().and_then(|id| episode.scene.index_of(id)),
            };
            if let Some(t) = target {
                centers[t] = layout.centers[i];
            }
        }
        let after = episode.scene.with_centers(&centers);
        let planned = reward(&episode.truth, &after)?;
        rewards.push(planned);
        if let Some(f) = relation_fraction(&episode.truth, &after)? {
            held.push(f);
        }
        n_physical += usize::from(is_physical(&after));
        if let Some(executor) = executor {
            let terms = goal_terms(library, plan_scene, &goal, &episode.scene, seen.as_ref());
            let started = Instant::now();
            let run = executor.execute(&episode.scene, &after, terms.as_ref());
            tally.wall_s += started.elapsed().as_secs_f64();
            let executed = match run {
                Ok(run) => {
                    tally.n_reached += usize::from(run.goal_reached);
                    tally.n_actions += run.n_actions;
                    tally.n_retry_actions += run.n_retry_actions;
                    tally.n_rounds += u64::from(run.n_rounds);
                    if let Some(check) = &run.first_check {
                        // A failure is a rearrangement that does not satisfy the instruction.
                        let then = reward_on_table(&episode.truth, &check.scene, &check.off_table)?;
                        tally
                            .detection
                            .get_or_insert_with(FailureDetection::default)
                            .add(check.failure_detected, then < 1.0 - 1e-9);
                    }
                    tally.sim_s += run.sim_s;
                    tally.n_steps += run.n_steps;
                    reward_on_table(&episode.truth, &run.scene, &run.off_table)?
                }
                Err(_) => {
                    tally.n_failures += 1;
                    0.0
                }
            };
            tally.n_robot_failures += usize::from(executed < planned - 1e-9);
            tally.rewards.push(executed);
        }
    }
    let score = Score::from_rewards(&rewards);
    let relations_held = (!held.is_empty()).then(|| 100.0 * held.iter().sum::<f64>() / held.len() as f64);
    let row = Row {
        suite: suite.name().to_string(),
        split: split.name().to_string(),
        episodes: n_episodes,
        parse_failures,
        ground_failures,
        plan_failures,
        tp: score.task_progress,
        tc: score.task_completion,
        relations_held,
        physical: percent(n_physical, n_episodes),
    };
    let n_planned = n_episodes - parse_failures - ground_failures - plan_failures - tally.n_perceive_failures;
    let executed = executor.map(|executor| {
        let mut row = executed_row(executor.name(), &tally, n_planned);
        if perceiver.is_some() {
            row.grounding_accuracy = Some(percent(tally.n_terms_right, tally.n_terms));
            row.perceive_failures = tally.n_perceive_failures;
        }
        row
    });
    Ok((row, executed))
}

fn executed_row(backend: &str, tally: &ExecutedTally, n_planned: usize) -> ExecutedRow {
    let score = Score::from_rewards(&tally.rewards);
    let n_run = n_planned - tally.n_failures;
    let per_run = |x: f64| if n_run == 0 { 0.0 } else { x / n_run as f64 };
    ExecutedRow {
        backend: backend.to_string(),
        tp: score.task_progress,
        tc: score.task_completion,
        goal_reached: percent(tally.n_reached, n_planned),
        robot_failures: percent(tally.n_robot_failures, n_planned),
        execute_failures: tally.n_failures,
        actions_per_episode: per_run(tally.n_actions as f64),
        retry_actions_per_episode: per_run(tally.n_retry_actions as f64),
        rounds_per_episode: per_run(tally.n_rounds as f64),
        failure_detection: tally.detection,
        sim_s_per_episode: per_run(tally.sim_s),
        wall_s_per_episode: per_run(tally.wall_s),
        steps_per_s: if tally.wall_s > 0.0 {
            tally.n_steps as f64 / tally.wall_s
        } else {
            0.0
        },
        grounding_accuracy: None,
        perceive_failures: 0,
    }
}

/// `part` of `whole` × 100 (0 of nothing).
fn percent(part: usize, whole: usize) -> f64 {
    if whole == 0 {
        0.0
    } else {
        100.0 * part as f64 / whole as f64
    }
}
