//! The Langevin sampler: goal layouts by minimising the sum of a goal's energies and the physical priors.
//!
//! The variables are the table-plane centres of the goal's movable objects; sizes and yaws stay fixed,
//! and every other object stays where it is. The energy of a layout is the sum over the goal's terms
//! (a relation averaged over its subject × reference pairs, a shape over its member set) plus two
//! physical priors: footprints inside the workspace, and footprints apart (except for the pairs of a
//! relation whose concept allows overlap). Several chains run in one batch, one from the current layout
//! and the rest from random restarts; each step is an RMSprop-preconditioned gradient step in metres
//! plus Gaussian noise annealed to zero. The chain with the fewest unsatisfied terms (then the lowest
//! energy) wins, and moved objects that need not move are put back. While no chain of a batch ends
//! with every term holding, another batch runs from new random starts, up to `max_rounds`; the best
//! batch wins.
//!
//! # Invariant
//! The result depends only on the inputs and the RNG passed in: the same scene, goal, models, settings
//! and seed give the same layout, bit for bit.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::energy::{BoxPair, ConceptEnergy, RelationEnergy, ShapeEnergy};
use crate::error::{Error, Result};
use crate::goal::{Goal, Layout, Term};
use crate::scene::Scene;

/// Most members of one shape term: a shape's attention is quadratic in its members, so this bounds
/// the time and memory of one evaluation.
pub const MAX_SHAPE_MEMBERS: usize = 32;
/// Most subject × reference pairs of one relation term.
pub const MAX_RELATION_PAIRS: usize = 1024;
/// Most terms of one goal.
pub const MAX_TERMS: usize = 64;
/// Most values the trajectory of one batch holds while it runs: steps × chains × (movable objects
/// + terms), each a centre or an energy of 8 to 16 bytes, so at most 32 MiB.
pub const MAX_TRAJECTORY_VALUES: usize = 1 << 21;
/// Relation pairs evaluated between two looks at `should_stop` (a multiple of the networks' chunk).
const ROWS_PER_CHECK: usize = 4096;
/// Members² of the shape sets evaluated between two looks at `should_stop`.
const SHAPE_WORK_PER_CHECK: usize = 16_384;

/// The sampler's knobs, with the planner's defaults. The UI exposes them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SamplerSettings {
    /// Energy evaluations per chain; the last one has no update after it.
    pub n_steps: usize,
    /// Chains in the batch: the first starts from the current layout, the others from random layouts.
    pub n_chains: usize,
    /// Batches of chains at most. When no chain of a batch ends with every term holding and the
    /// layout physical, another batch is run from new random layouts; the best batch's best chain
    /// wins. A chain that starts on a flat stretch of energy, far from where a term holds, can end
    /// where it started; more starts find the way.
    pub max_rounds: usize,
    /// Largest move of one coordinate in one step at the start, metres (the preconditioned step size).
    pub step_m: f64,
    /// Step size at the last step, metres; the step shrinks geometrically from `step_m` to this.
    pub final_step_m: f64,
    /// Standard deviation of the noise added to each coordinate at the first step, metres.
    pub noise_m: f64,
    /// Share of the steps after which the noise has been annealed to zero (0 to 1).
    pub noise_until: f64,
    /// Seed of the RNG, for callers that build it from the settings (`SamplerSettings::rng`).
    pub seed: u64,
    /// Weight of the physical priors, per square metre of violation.
    pub prior_weight: f64,
    /// Gap kept between footprints by the no-overlap prior, metres.
    pub clearance_m: f64,
    /// Whether to record every step of the winning chain (for replay); off saves time in benchmarks.
    pub record_frames: bool,
}

impl Default for SamplerSettings {
    fn default() -> Self {
        SamplerSettings {
            n_steps: 100,
            n_chains: 8,
            max_rounds: 5,
            step_m: 0.03,
            final_step_m: 0.001,
            noise_m: 0.01,
            noise_until: 0.6,
            seed: 0,
            prior_weight: 1.0e4,
            clearance_m: 0.005,
            record_frames: true,
        }
    }
}

impl SamplerSettings {
    /// The RNG these settings name.
    pub fn rng(&self) -> ChaCha8Rng {
        ChaCha8Rng::seed_from_u64(self.seed)
    }

    fn check(&self) -> Result<()> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if self.n_steps == 0 || self.n_chains == 0 || self.max_rounds == 0 {
            return Err(Error::invalid(
                "sampler settings: n_steps, n_chains and max_rounds must be at least 1",
            ));
        }
        if !positive(self.step_m) || !positive(self.final_step_m) {
            return Err(Error::invalid(
                "sampler settings: step_m and final_step_m must be positive metres",
            ));
        }
        if !(self.noise_m.is_finite() && self.noise_m >= 0.0 && (0.0..=1.0).contains(&self.noise_until)) {
            return Err(Error::invalid(
                "sampler settings: noise_m must be ≥ 0 and noise_until within [0, 1]",
            ));
        }
        if !(self.prior_weight.is_finite()
            && self.prior_weight >= 0.0
            && self.clearance_m.is_finite()
            && self.clearance_m >= 0.0)
        {
            return Err(Error::invalid(
                "sampler settings: prior_weight and clearance_m must be ≥ 0",
            ));
        }
        Ok(())
    }

    /// Refuses a problem whose one batch would hold more than the limits allow: shapes of more
    /// than `MAX_SHAPE_MEMBERS` members, relations of more than `MAX_RELATION_PAIRS` pairs, goals
    /// of more than `MAX_TERMS` terms, and a recorded trajectory of more than
    /// `MAX_TRAJECTORY_VALUES` values. Each refusal is an `Error::Limit` naming its limit.
    pub fn check_limits(&self, goal: &Goal) -> Result<()> {
        Error::check_limit("terms of the goal", goal.terms.len(), MAX_TERMS, "MAX_TERMS")?;
        for term in &goal.terms {
            match term {
                Term::Relation {
                    concept,
                    subjects,
                    references,
                } => Error::check_limit(
                    format!("subject × reference pairs of {concept:?}"),
                    subjects.len().saturating_mul(references.len()),
                    MAX_RELATION_PAIRS,
                    "MAX_RELATION_PAIRS",
                )?,
                Term::Shape { concept, members } => Error::check_limit(
                    format!("members of the shape {concept:?}"),
                    members.len(),
                    MAX_SHAPE_MEMBERS,
                    "MAX_SHAPE_MEMBERS",
                )?,
            }
        }
        if self.record_frames {
            let values = self
                .n_steps
                .saturating_mul(self.n_chains)
                .saturating_mul(goal.movable.len() + goal.terms.len());
            Error::check_limit(
                "steps × chains × (movable objects + terms) of the trajectory",
                values,
                MAX_TRAJECTORY_VALUES,
                "MAX_TRAJECTORY_VALUES",
            )?;
        }
        Ok(())
    }
}

/// What the sampler needs to know of a term's concept: its energy, its verdict and its overlap rule.
#[derive(Debug, Clone)]
pub struct TermModel {
    /// The learned energy, of the term's kind.
    pub energy: ConceptEnergy,
    /// Energy below which the concept holds (its card's calibrated threshold).
    pub threshold: f32,
    /// Whether a relation's subjects may overlap its references (no-overlap prior off for those pairs).
    pub allows_overlap: bool,
    /// Energy below which the term stops pulling: a pair (or set) this well satisfied adds this
    /// energy and no gradient, so a term that holds does not push its objects ever deeper into its
    /// region at the expense of the terms that do not yet hold. `None`: no floor. The planner uses
    /// the median energy of the concept's augmented examples; it must lie below `threshold`.
    pub floor: Option<f32>,
}

/// One step of a chain, for replay and for watching a run live.
///
/// Energies are named as everywhere in the planner: a term's `energy` is the concept's (a
/// relation's mean over its pairs), its floored energy is that with each pair's (or the set's)
/// energy raised to the term's floor, and `total` is the sum of the floored terms and the priors:
/// what the sampler minimises and ranks chains by.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Index of the step; frame 0 is the chain's start, the last frame its end.
    pub step: usize,
    /// Centre of every object of the scene, in object order.
    pub centers: Vec<[f64; 2]>,
    /// Each term's energy, in goal order.
    pub term_energies: Vec<f64>,
    /// Each term's floored energy, in goal order.
    #[serde(default)]
    pub floored_energies: Vec<f64>,
    /// Each term's verdict at this step, by the concept's rule: its worst pair (or the set) below
    /// the threshold.
    #[serde(default)]
    pub satisfied: Vec<bool>,
    /// Energy of the physical priors.
    pub prior_energy: f64,
    /// Sum of the floored terms and the priors.
    pub total: f64,
}

/// A step of a running sampler as a [`FrameSink`] gets it: the chain that leads its batch at
/// that step (fewest terms failing, then the lowest total).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LiveFrame {
    /// The batch of chains, from 0 (a batch runs again while no chain ends with every term holding).
    pub round: usize,
    /// The leading chain of the batch at this step.
    pub chain: usize,
    /// Steps per chain.
    pub n_steps: usize,
    /// The leading chain's state.
    pub frame: Frame,
}

/// Where a running sampler reports its steps, for watching it live. The sampler asks
/// `wants_frame` after every step's evaluation and builds a frame only when it answers true, so a
/// sink that throttles costs nothing on the steps it skips.
pub trait FrameSink {
    /// Whether to build and hand over a frame of this step.
    fn wants_frame(&mut self) -> bool;
    /// One step's frame.
    fn frame(&mut self, frame: LiveFrame);
}

/// A sink that wants no frames.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoFrames;

impl FrameSink for NoFrames {
    fn wants_frame(&mut self) -> bool {
        false
    }
    fn frame(&mut self, _: LiveFrame) {}
}

/// Where a chain started.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChainStart {
    /// The scene as it is.
    Current,
    /// A random layout of the movable objects.
    Random,
}

/// How one chain ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChainEnd {
    /// Where it started.
    pub start: ChainStart,
    /// Its last layout (every object).
    pub layout: Layout,
    /// Sum of the floored terms and the priors at the end (as `Frame::total`).
    pub total: f64,
    /// Terms the concepts do not call satisfied at the end.
    pub n_unsatisfied: usize,
}

/// A term of the goal, judged on the chosen layout.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TermReport {
    /// Index into `Goal::terms`.
    pub term: usize,
    /// The concept's name.
    pub concept: String,
    /// The term's energy: a relation's mean over its pairs, a shape's set energy.
    pub energy: f64,
    /// The term's floored energy (as `Frame::floored_energies`).
    pub floored_energy: f64,
    /// The largest energy of one pair (equal to `energy` for a shape); compared with the threshold.
    pub worst_energy: f64,
    /// The concept's calibrated threshold.
    pub threshold: f64,
    /// The concept's own verdict: every pair (or the set) below the threshold.
    pub satisfied: bool,
}

/// What the sampler found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleResult {
    /// The goal layout of every object.
    pub layout: Layout,
    /// Index into `chains` of the winning chain.
    pub best_chain: usize,
    /// Every step of the winning chain (empty when frames were not recorded).
    pub frames: Vec<Frame>,
    /// Every chain's end, of the winning batch.
    pub chains: Vec<ChainEnd>,
    /// Each term's energy and verdict on `layout`.
    pub terms: Vec<TermReport>,
    /// Energy of the physical priors on `layout`.
    pub prior_energy: f64,
    /// Sum of the floored terms and the priors on `layout` (as `Frame::total`).
    pub total: f64,
    /// Footprints of `layout` that overlap (where not allowed) or leave the workspace.
    pub n_physical_violations: usize,
}

impl SampleResult {
    /// Whether every term holds by its concept's verdict.
    pub fn all_satisfied(&self) -> bool {
        self.terms.iter().all(|t| t.satisfied)
    }
}

/// Each term of `goal` judged where the objects stand in `scene` (a plan's verdicts, on a scene the
/// physics left, say): the same energies, floors and thresholds the sampler's final verdict uses.
///
/// `models` holds one model per term of `goal`, in the same order, of the term's kind.
pub fn judge_terms(scene: &Scene, goal: &Goal, models: &[TermModel]) -> Result<Vec<TermReport>> {
    let settings = SamplerSettings::default();
    let problem = Problem::new(scene, goal, models, &settings)?;
    let mut buf = problem.buffers(1);
    Ok(problem.term_reports(&scene.centers(), &mut buf).0)
}

/// Samples a goal layout: Langevin dynamics over the centres of `goal.movable`.
///
/// `models` holds one model per term of `goal`, in the same order, of the term's kind.
pub fn sample(
    scene: &Scene,
    goal: &Goal,
    models: &[TermModel],
    settings: &SamplerSettings,
    rng: &mut ChaCha8Rng,
) -> Result<SampleResult> {
    sample_until(scene, goal, models, settings, rng, &|| false)?
        .ok_or_else(|| crate::error::Error::invalid("the sampler was stopped"))
}

/// As [`sample`], but `should_stop` is asked before every Langevin step and between chunks of
/// chains within one (so a step of a large goal stops promptly too); when it answers true the run
/// ends at once with `Ok(None)` (a newer request has made it moot).
pub fn sample_until(
    scene: &Scene,
    goal: &Goal,
    models: &[TermModel],
    settings: &SamplerSettings,
    rng: &mut ChaCha8Rng,
    should_stop: &dyn Fn() -> bool,
) -> Result<Option<SampleResult>> {
    sample_watched(scene, goal, models, settings, rng, should_stop, &mut NoFrames)
}

/// As [`sample_until`], handing `sink` the leading chain's frame of every step it wants, while
/// the run goes on. What the sink takes does not change the result.
pub fn sample_watched(
    scene: &Scene,
    goal: &Goal,
    models: &[TermModel],
    settings: &SamplerSettings,
    rng: &mut ChaCha8Rng,
    should_stop: &dyn Fn() -> bool,
    sink: &mut dyn FrameSink,
) -> Result<Option<SampleResult>> {
    settings.check()?;
    settings.check_limits(goal)?;
    let problem = Problem::new(scene, goal, models, settings)?;
    // A batch is judged as its chains are: by what fails (terms that do not hold, physical
    // violations), then by the energy of its best chain.
    let key = |r: &SampleResult| {
        (
            r.terms.iter().filter(|t| !t.satisfied).count() + r.n_physical_violations,
            r.chains[r.best_chain].total,
        )
    };
    let mut best: Option<(SampleResult, (usize, f64))> = None;
    for round in 0..settings.max_rounds {
        let Some(result) = problem.run(
            rng,
            should_stop,
            &mut Watch {
                round,
                sink: &mut *sink,
            },
        ) else {
            return Ok(None);
        };
        let k = key(&result);
        let better = best
            .as_ref()
            .is_none_or(|(_, kb)| k.0.cmp(&kb.0).then(k.1.total_cmp(&kb.1)).is_lt());
        if better {
            best = Some((result, k));
        }
        if k.0 == 0 {
            break;
        }
    }
    Ok(best.map(|(result, _)| result))
}

/// One term, resolved to its energy and its index lists.
enum ResolvedTerm<'a> {
    Relation {
        energy: &'a dyn RelationEnergy,
        /// (subject, reference) object indices.
        pairs: Vec<(usize, usize)>,
        threshold: f32,
        floor: f64,
    },
    Shape {
        energy: &'a dyn ShapeEnergy,
        members: Vec<usize>,
        threshold: f32,
        floor: f64,
    },
}

impl ResolvedTerm<'_> {
    fn threshold(&self) -> f32 {
        match self {
            ResolvedTerm::Relation { threshold, .. } | ResolvedTerm::Shape { threshold, .. } => *threshold,
        }
    }

    /// The term's energy as the sampler minimises it, and whether its gradient counts.
    fn floored(&self, e: f64) -> (f64, bool) {
        let floor = match self {
            ResolvedTerm::Relation { floor, .. } | ResolvedTerm::Shape { floor, .. } => *floor,
        };
        if e < floor { (floor, false) } else { (e, true) }
    }

    /// Rows this term needs in the batch buffers per layout.
    fn rows(&self) -> usize {
        match self {
            ResolvedTerm::Relation { pairs, .. } => pairs.len(),
            ResolvedTerm::Shape { members, .. } => members.len(),
        }
    }
}

/// A model's floor, kept below its threshold so the floor never changes a verdict.
fn floor_of(model: &TermModel) -> f64 {
    match model.floor {
        Some(f) if f.is_finite() && f < model.threshold => f64::from(f),
        _ => f64::NEG_INFINITY,
    }
}

/// The goal made concrete: what moves, the terms, the priors' geometry.
struct Problem<'a> {
    scene: &'a Scene,
    settings: &'a SamplerSettings,
    terms: Vec<ResolvedTerm<'a>>,
    concepts: Vec<String>,
    movable: Vec<usize>,
    /// Half extents of each object's footprint (yaw fixed).
    half_m: Vec<[f64; 2]>,
    /// Footprint sizes as the energies take them.
    size_f32: Vec<[f32; 2]>,
    /// Range of centres that keeps each object's footprint inside the workspace.
    center_lo: Vec<[f64; 2]>,
    center_hi: Vec<[f64; 2]>,
    /// Object pairs the no-overlap prior keeps apart (at least one movable).
    apart_pairs: Vec<(usize, usize)>,
}

/// Energies and gradients of a batch of layouts.
struct Evaluation {
    /// n_batch × n_terms.
    term_energy: Vec<f64>,
    /// n_batch × n_terms: as minimised (each pair's or set's energy raised to the term's floor).
    term_effective: Vec<f64>,
    /// n_batch × n_terms: largest pair energy.
    term_worst: Vec<f64>,
    /// n_batch.
    prior: Vec<f64>,
    /// n_batch: overlaps and workspace exits.
    n_physical: Vec<usize>,
    /// n_batch × n_objects: gradient of the terms' sum with respect to each centre.
    grad: Vec<[f64; 2]>,
    /// n_batch × n_objects: gradient of the priors with respect to each centre.
    prior_grad: Vec<[f64; 2]>,
}

/// A goal's terms resolved as the sampler resolves them (the same models, pairs and floors), for
/// evaluating many layouts that differ in one object: the energy landscape.
pub(crate) struct TermField<'a> {
    problem: Problem<'a>,
}

impl<'a> TermField<'a> {
    /// The terms of `goal` with their `models`; `settings` only fixes the priors' geometry, which
    /// the field leaves out.
    pub(crate) fn new(
        scene: &'a Scene,
        goal: &Goal,
        models: &'a [TermModel],
        settings: &'a SamplerSettings,
    ) -> Result<Self> {
        Ok(TermField {
            problem: Problem::new(scene, goal, models, settings)?,
        })
    }

    /// Adds, for each of `cells`, the sum of the floored terms with object `object_idx` centred
    /// on the cell and every other object at `centers`, into `energy`, and its gradient with
    /// respect to that object's centre into `grad`.
    pub(crate) fn add_at_cells(
        &self,
        centers: &[[f64; 2]],
        object_idx: usize,
        cells: &[[f64; 2]],
        energy: &mut [f32],
        grad: &mut [[f32; 2]],
    ) {
        let problem = &self.problem;
        let (n_obj, n_terms, n_batch) = (problem.n_objects(), problem.terms.len(), cells.len());
        let mut layouts = Vec::with_capacity(n_batch * n_obj);
        for cell in cells {
            let at = layouts.len() + object_idx;
            layouts.extend_from_slice(centers);
            layouts[at] = *cell;
        }
        let mut buf = problem.buffers(n_batch);
        let mut eval = problem.evaluation(n_batch);
        problem.evaluate(&layouts, n_batch, &mut buf, &mut eval);
        for b in 0..n_batch {
            let e: f64 = eval.term_effective[b * n_terms..(b + 1) * n_terms].iter().sum();
            energy[b] += e as f32;
            let g = eval.grad[b * n_obj + object_idx];
            grad[b][0] += g[0] as f32;
            grad[b][1] += g[1] as f32;
        }
    }
}

/// A run's sink, with the batch it is in.
struct Watch<'a> {
    round: usize,
    sink: &'a mut dyn FrameSink,
}

impl Evaluation {
    /// Room for `n_rows` more layouts' scores.
    fn reserve(&mut self, n_rows: usize, n_terms: usize) {
        self.term_energy.reserve(n_rows * n_terms);
        self.term_effective.reserve(n_rows * n_terms);
        self.term_worst.reserve(n_rows * n_terms);
        self.prior.reserve(n_rows);
        self.n_physical.reserve(n_rows);
    }

    /// Appends the scores (not the gradients) of the first `n_batch` layouts of `other`.
    fn extend_scores(&mut self, other: &Evaluation, n_batch: usize, n_terms: usize) {
        self.term_energy
            .extend_from_slice(&other.term_energy[..n_batch * n_terms]);
        self.term_effective
            .extend_from_slice(&other.term_effective[..n_batch * n_terms]);
        self.term_worst
            .extend_from_slice(&other.term_worst[..n_batch * n_terms]);
        self.prior.extend_from_slice(&other.prior[..n_batch]);
        self.n_physical.extend_from_slice(&other.n_physical[..n_batch]);
    }
}

/// Reused buffers for the energies' batched calls.
struct Buffers {
    pairs: Vec<BoxPair>,
    energy: Vec<f32>,
    grad_a: Vec<[f32; 2]>,
    grad_b: Vec<[f32; 2]>,
    set_centers: Vec<[f32; 2]>,
}

impl<'a> Problem<'a> {
    fn new(scene: &'a Scene, goal: &Goal, models: &'a [TermModel], settings: &'a SamplerSettings) -> Result<Self> {
        if models.len() != goal.terms.len() {
            return Err(Error::invalid(format!(
                "the sampler got {} concept models for {} terms",
                models.len(),
                goal.terms.len()
            )));
        }
        let n_objects = scene.objects.len();
        let in_scene = |i: &usize| *i < n_objects;
        if !goal.movable.iter().all(in_scene) {
            return Err(Error::invalid("the goal names an object the scene does not have"));
        }
        let mut terms = Vec::with_capacity(goal.terms.len());
        let mut overlap_ok: Vec<(usize, usize)> = Vec::new();
        for (term, model) in goal.terms.iter().zip(models) {
            if !model.threshold.is_finite() {
                return Err(Error::invalid(format!(
                    "concept {:?} has no finite threshold",
                    term.concept()
                )));
            }
            let resolved = match (term, &model.energy) {
                (
                    Term::Relation {
                        subjects, references, ..
                    },
                    ConceptEnergy::Relation(energy),
                ) => {
                    if subjects.is_empty() || references.is_empty() {
                        return Err(Error::invalid(format!(
                            "term {:?} has no subjects or no references",
                            term.concept()
                        )));
                    }
                    let mut pairs = Vec::with_capacity(subjects.len() * references.len());
                    for &s in subjects {
                        for &r in references {
                            if !in_scene(&s) || !in_scene(&r) {
                                return Err(Error::invalid("the goal names an object the scene does not have"));
                            }
                            pairs.push((s, r));
                            if model.allows_overlap {
                                overlap_ok.push((s.min(r), s.max(r)));
                            }
                        }
                    }
                    ResolvedTerm::Relation {
                        energy: energy.as_ref(),
                        pairs,
                        threshold: model.threshold,
                        floor: floor_of(model),
                    }
                }
                (Term::Shape { members, .. }, ConceptEnergy::Shape(energy)) => {
                    if members.is_empty() || !members.iter().all(in_scene) {
                        return Err(Error::invalid(format!(
                            "term {:?} has no members in the scene",
                            term.concept()
                        )));
                    }
                    ResolvedTerm::Shape {
                        energy: energy.as_ref(),
                        members: members.clone(),
                        threshold: model.threshold,
                        floor: floor_of(model),
                    }
                }
                (term, _) => {
                    return Err(Error::invalid(format!(
                        "concept {:?} is used as a {} but its energy is of the other kind",
                        term.concept(),
                        match term {
                            Term::Relation { .. } => "relation",
                            Term::Shape { .. } => "shape",
                        }
                    )));
                }
            };
            terms.push(resolved);
        }
        let footprints: Vec<_> = scene.objects.iter().map(|o| o.footprint()).collect();
        let half_m: Vec<[f64; 2]> = footprints
            .iter()
            .map(|f| [0.5 * f.size()[0], 0.5 * f.size()[1]])
            .collect();
        let size_f32 = footprints
            .iter()
            .map(|f| [f.size()[0] as f32, f.size()[1] as f32])
            .collect();
        let ws = scene.workspace;
        // A micrometre inside the edges: a centre clamped to `lo + half` can put its footprint's
        // edge a rounding error outside the workspace, and the plan would not be physical.
        const EDGE_MARGIN_M: f64 = 1e-6;
        let range = |lo: f64, hi: f64, half: f64| {
            if lo + half + EDGE_MARGIN_M <= hi - half - EDGE_MARGIN_M {
                (lo + half + EDGE_MARGIN_M, hi - half - EDGE_MARGIN_M)
            } else {
                let mid = 0.5 * (lo + hi);
                (mid, mid)
            }
        };
        let mut center_lo = Vec::with_capacity(n_objects);
        let mut center_hi = Vec::with_capacity(n_objects);
        for h in &half_m {
            let (x0, x1) = range(ws.x[0], ws.x[1], h[0]);
            let (y0, y1) = range(ws.y[0], ws.y[1], h[1]);
            center_lo.push([x0, y0]);
            center_hi.push([x1, y1]);
        }
        let mut is_movable = vec![false; n_objects];
        for &i in &goal.movable {
            is_movable[i] = true;
        }
        let mut apart_pairs = Vec::new();
        for i in 0..n_objects {
            for j in (i + 1)..n_objects {
                if (is_movable[i] || is_movable[j]) && !overlap_ok.contains(&(i, j)) {
                    apart_pairs.push((i, j));
                }
            }
        }
        Ok(Problem {
            scene,
            settings,
            terms,
            concepts: goal.terms.iter().map(|t| t.concept().to_string()).collect(),
            movable: goal.movable.clone(),
            half_m,
            size_f32,
            center_lo,
            center_hi,
            apart_pairs,
        })
    }

    fn n_objects(&self) -> usize {
        self.scene.objects.len()
    }

    /// Every term judged on one layout, and the layout's evaluation.
    fn term_reports(&self, centers: &[[f64; 2]], buf: &mut Buffers) -> (Vec<TermReport>, Evaluation) {
        let mut eval = self.evaluation(1);
        self.evaluate(centers, 1, buf, &mut eval);
        let terms = self
            .terms
            .iter()
            .enumerate()
            .map(|(k, t)| {
                let worst = eval.term_worst[k];
                TermReport {
                    term: k,
                    concept: self.concepts[k].clone(),
                    energy: eval.term_energy[k],
                    floored_energy: eval.term_effective[k],
                    worst_energy: worst,
                    threshold: f64::from(t.threshold()),
                    satisfied: worst < f64::from(t.threshold()),
                }
            })
            .collect();
        (terms, eval)
    }

    fn buffers(&self, n_batch: usize) -> Buffers {
        let rows = self.terms.iter().map(ResolvedTerm::rows).max().unwrap_or(0) * n_batch;
        Buffers {
            pairs: Vec::with_capacity(rows),
            energy: vec![0.0; rows],
            grad_a: vec![[0.0; 2]; rows],
            grad_b: vec![[0.0; 2]; rows],
            set_centers: Vec::with_capacity(rows),
        }
    }

    fn evaluation(&self, n_batch: usize) -> Evaluation {
        let n_terms = self.terms.len();
        Evaluation {
            term_energy: vec![0.0; n_batch * n_terms],
            term_effective: vec![0.0; n_batch * n_terms],
            term_worst: vec![0.0; n_batch * n_terms],
            prior: vec![0.0; n_batch],
            n_physical: vec![0; n_batch],
            grad: vec![[0.0; 2]; n_batch * self.n_objects()],
            prior_grad: vec![[0.0; 2]; n_batch * self.n_objects()],
        }
    }

    /// Energies and gradients of `n_batch` layouts (`centers` holds n_batch × n_objects centres).
    fn evaluate(&self, centers: &[[f64; 2]], n_batch: usize, buf: &mut Buffers, out: &mut Evaluation) {
        self.evaluate_until(centers, n_batch, buf, out, &|| false);
    }

    /// As `evaluate`, asking `should_stop` between chunks of the energies' batched calls; false
    /// (and `out` partly written) when it answered true.
    fn evaluate_until(
        &self,
        centers: &[[f64; 2]],
        n_batch: usize,
        buf: &mut Buffers,
        out: &mut Evaluation,
        should_stop: &dyn Fn() -> bool,
    ) -> bool {
        let n_obj = self.n_objects();
        let n_terms = self.terms.len();
        out.grad[..n_batch * n_obj].iter_mut().for_each(|g| *g = [0.0; 2]);
        out.prior_grad[..n_batch * n_obj].iter_mut().for_each(|g| *g = [0.0; 2]);
        let f32c = |c: [f64; 2]| [c[0] as f32, c[1] as f32];
        for (k, term) in self.terms.iter().enumerate() {
            match term {
                ResolvedTerm::Relation { energy, pairs, .. } => {
                    let rows = pairs.len() * n_batch;
                    buf.pairs.clear();
                    for b in 0..n_batch {
                        let layout = &centers[b * n_obj..(b + 1) * n_obj];
                        buf.pairs.extend(pairs.iter().map(|&(s, r)| BoxPair {
                            subject_center: f32c(layout[s]),
                            subject_size: self.size_f32[s],
                            reference_center: f32c(layout[r]),
                            reference_size: self.size_f32[r],
                        }));
                    }
                    for lo in (0..rows).step_by(ROWS_PER_CHECK) {
                        if should_stop() {
                            return false;
                        }
                        let hi = (lo + ROWS_PER_CHECK).min(rows);
                        energy.energy_and_grad(
                            &buf.pairs[lo..hi],
                            &mut buf.energy[lo..hi],
                            &mut buf.grad_a[lo..hi],
                            &mut buf.grad_b[lo..hi],
                        );
                    }
                    let inv = 1.0 / pairs.len() as f64;
                    for b in 0..n_batch {
                        let (mut sum, mut effective, mut worst) = (0.0, 0.0, f64::NEG_INFINITY);
                        let grad = &mut out.grad[b * n_obj..(b + 1) * n_obj];
                        for (p, &(s, r)) in pairs.iter().enumerate() {
                            let row = b * pairs.len() + p;
                            let e = f64::from(buf.energy[row]);
                            let (e_min, pulls) = term.floored(e);
                            sum += e;
                            effective += e_min;
                            worst = worst.max(e);
                            if pulls {
                                for a in 0..2 {
                                    grad[s][a] += inv * f64::from(buf.grad_a[row][a]);
                                    grad[r][a] += inv * f64::from(buf.grad_b[row][a]);
                                }
                            }
                        }
                        out.term_energy[b * n_terms + k] = sum * inv;
                        out.term_effective[b * n_terms + k] = effective * inv;
                        out.term_worst[b * n_terms + k] = worst;
                    }
                }
                ResolvedTerm::Shape { energy, members, .. } => {
                    buf.set_centers.clear();
                    for b in 0..n_batch {
                        let layout = &centers[b * n_obj..(b + 1) * n_obj];
                        buf.set_centers.extend(members.iter().map(|&m| f32c(layout[m])));
                    }
                    let n = members.len();
                    let sets_per_check = (SHAPE_WORK_PER_CHECK / (n * n)).max(1);
                    for lo in (0..n_batch).step_by(sets_per_check) {
                        if should_stop() {
                            return false;
                        }
                        let hi = (lo + sets_per_check).min(n_batch);
                        energy.energy_and_grad(
                            &buf.set_centers[lo * n..hi * n],
                            n,
                            &mut buf.energy[lo..hi],
                            &mut buf.grad_a[lo * n..hi * n],
                        );
                    }
                    for b in 0..n_batch {
                        let e = f64::from(buf.energy[b]);
                        let (e_min, pulls) = term.floored(e);
                        let grad = &mut out.grad[b * n_obj..(b + 1) * n_obj];
                        if pulls {
                            for (p, &m) in members.iter().enumerate() {
                                let row = b * members.len() + p;
                                for a in 0..2 {
                                    grad[m][a] += f64::from(buf.grad_a[row][a]);
                                }
                            }
                        }
                        out.term_energy[b * n_terms + k] = e;
                        out.term_effective[b * n_terms + k] = e_min;
                        out.term_worst[b * n_terms + k] = e;
                    }
                }
            }
        }
        for b in 0..n_batch {
            let layout = &centers[b * n_obj..(b + 1) * n_obj];
            let grad = &mut out.prior_grad[b * n_obj..(b + 1) * n_obj];
            let (prior, n_physical) = self.priors(layout, grad);
            out.prior[b] = prior;
            out.n_physical[b] = n_physical;
        }
        true
    }

    /// The physical priors of one layout: adds their gradient into `grad`, returns their energy and the
    /// number of footprints that overlap (where not allowed) or leave the workspace.
    fn priors(&self, layout: &[[f64; 2]], grad: &mut [[f64; 2]]) -> (f64, usize) {
        let w = self.settings.prior_weight;
        let gap = self.settings.clearance_m;
        let mut energy = 0.0;
        let mut n_physical = 0;
        for &i in &self.movable {
            for a in 0..2 {
                let below = self.center_lo[i][a] - layout[i][a];
                let above = layout[i][a] - self.center_hi[i][a];
                if below > 0.0 {
                    energy += w * below * below;
                    grad[i][a] -= 2.0 * w * below;
                }
                if above > 0.0 {
                    energy += w * above * above;
                    grad[i][a] += 2.0 * w * above;
                }
                if below > 1e-9 || above > 1e-9 {
                    n_physical += 1;
                }
            }
        }
        for &(i, j) in &self.apart_pairs {
            let d = [layout[i][0] - layout[j][0], layout[i][1] - layout[j][1]];
            let touch = [
                self.half_m[i][0] + self.half_m[j][0],
                self.half_m[i][1] + self.half_m[j][1],
            ];
            let pen = [touch[0] + gap - d[0].abs(), touch[1] + gap - d[1].abs()];
            if pen[0] <= 0.0 || pen[1] <= 0.0 {
                continue;
            }
            if touch[0] - d[0].abs() > 1e-9 && touch[1] - d[1].abs() > 1e-9 {
                n_physical += 1;
            }
            // Push apart along the axis of least penetration; a tie in position pushes i towards +.
            let a = if pen[0] <= pen[1] { 0 } else { 1 };
            let p = pen[a];
            let dir = if d[a] >= 0.0 { 1.0 } else { -1.0 };
            energy += w * p * p;
            grad[i][a] -= 2.0 * w * p * dir;
            grad[j][a] += 2.0 * w * p * dir;
        }
        (energy, n_physical)
    }

    fn clamp(&self, i: usize, c: [f64; 2]) -> [f64; 2] {
        [
            c[0].clamp(self.center_lo[i][0], self.center_hi[i][0]),
            c[1].clamp(self.center_lo[i][1], self.center_hi[i][1]),
        ]
    }

    fn n_unsatisfied(&self, eval: &Evaluation, b: usize) -> usize {
        let n_terms = self.terms.len();
        self.terms
            .iter()
            .enumerate()
            .filter(|(k, t)| eval.term_worst[b * n_terms + k] >= f64::from(t.threshold()))
            .count()
    }

    fn total(&self, eval: &Evaluation, b: usize) -> f64 {
        let n_terms = self.terms.len();
        eval.term_effective[b * n_terms..(b + 1) * n_terms].iter().sum::<f64>() + eval.prior[b]
    }

    /// Chain `b`'s frame at `step` from a batch evaluation (`centers`: that chain's layout).
    fn frame(&self, step: usize, centers: Vec<[f64; 2]>, eval: &Evaluation, b: usize) -> Frame {
        let n_terms = self.terms.len();
        let row = b * n_terms..(b + 1) * n_terms;
        Frame {
            step,
            centers,
            term_energies: eval.term_energy[row.clone()].to_vec(),
            floored_energies: eval.term_effective[row.clone()].to_vec(),
            satisfied: self
                .terms
                .iter()
                .zip(&eval.term_worst[row])
                .map(|(t, &worst)| worst < f64::from(t.threshold()))
                .collect(),
            prior_energy: eval.prior[b],
            total: self.total(eval, b),
        }
    }

    /// The chain that leads the batch: fewest failures (terms, physical violations), then the
    /// lowest total, then the lowest index.
    fn leading_chain(&self, eval: &Evaluation, n_chains: usize) -> usize {
        let key = |chain: usize| {
            (
                self.n_unsatisfied(eval, chain) + eval.n_physical[chain],
                self.total(eval, chain),
            )
        };
        (0..n_chains)
            .min_by(|&a, &b| {
                let (ka, kb) = (key(a), key(b));
                ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1)).then(a.cmp(&b))
            })
            .unwrap_or(0)
    }

    fn run(&self, rng: &mut ChaCha8Rng, should_stop: &dyn Fn() -> bool, watch: &mut Watch<'_>) -> Option<SampleResult> {
        let s = self.settings;
        let n_obj = self.n_objects();
        let n_chains = s.n_chains;
        let n_terms = self.terms.len();
        let start = self.scene.centers();

        // Initial layouts: chain 0 as the scene is, the others with the movable objects anywhere.
        let mut centers: Vec<[f64; 2]> = Vec::with_capacity(n_chains * n_obj);
        for chain in 0..n_chains {
            centers.extend_from_slice(&start);
            if chain > 0 {
                for &i in &self.movable {
                    let lo = self.center_lo[i];
                    let hi = self.center_hi[i];
                    centers[chain * n_obj + i] = [
                        lo[0] + (hi[0] - lo[0]) * rng.random::<f64>(),
                        lo[1] + (hi[1] - lo[1]) * rng.random::<f64>(),
                    ];
                }
            }
        }

        let mut buf = self.buffers(n_chains);
        let mut eval = self.evaluation(n_chains);
        let mut mean_square = vec![[0.0f64; 2]; n_chains * n_obj];
        let n_slots = self.movable.len();
        // Per step and chain: the movable centres, then the term rows and the priors of the evaluation.
        let mut traj: Vec<[f64; 2]> = Vec::new();
        let mut traj_eval = self.evaluation(0);
        if s.record_frames {
            traj.reserve(s.n_steps * n_chains * n_slots);
            traj_eval.reserve(s.n_steps * n_chains, n_terms);
        }

        const BETA: f64 = 0.9;
        const MAX_NORMALISED: f64 = 3.0;
        // The priors are quadratic hinges w·p², so −g/(2w) is the move that undoes a violation p; half
        // of it per object, as both objects of a pair move. Kept out of the preconditioner, whose
        // memory a stiff prior spike would otherwise fill for many steps.
        const MAX_PRIOR_MOVE_M: f64 = 0.05;
        let prior_gain = if s.prior_weight > 0.0 {
            0.25 / s.prior_weight
        } else {
            0.0
        };
        let decay = (s.final_step_m / s.step_m).ln();
        for step in 0..s.n_steps {
            if should_stop() {
                return None;
            }
            if !self.evaluate_until(&centers, n_chains, &mut buf, &mut eval, should_stop) {
                return None;
            }
            if s.record_frames {
                for chain in 0..n_chains {
                    traj.extend(self.movable.iter().map(|&i| centers[chain * n_obj + i]));
                }
                traj_eval.extend_scores(&eval, n_chains, n_terms);
            }
            if watch.sink.wants_frame() {
                let chain = self.leading_chain(&eval, n_chains);
                let frame = self.frame(step, centers[chain * n_obj..(chain + 1) * n_obj].to_vec(), &eval, chain);
                watch.sink.frame(LiveFrame {
                    round: watch.round,
                    chain,
                    n_steps: s.n_steps,
                    frame,
                });
            }
            if step + 1 == s.n_steps {
                break;
            }
            let frac = if s.n_steps > 2 {
                step as f64 / (s.n_steps - 2) as f64
            } else {
                1.0
            };
            let step_m = s.step_m * (decay * frac).exp();
            let noise_m = if frac < s.noise_until {
                s.noise_m * (1.0 - frac / s.noise_until).powi(2)
            } else {
                0.0
            };
            for chain in 0..n_chains {
                for &i in &self.movable {
                    let idx = chain * n_obj + i;
                    let mut c = centers[idx];
                    for a in 0..2 {
                        let g = eval.grad[idx][a];
                        let ms = &mut mean_square[idx][a];
                        *ms = if step == 0 {
                            g * g
                        } else {
                            BETA * *ms + (1.0 - BETA) * g * g
                        };
                        let rms = ms.sqrt();
                        let normalised = if rms > 0.0 {
                            (g / rms).clamp(-MAX_NORMALISED, MAX_NORMALISED)
                        } else {
                            0.0
                        };
                        c[a] -= step_m * normalised;
                        let prior_move = prior_gain * eval.prior_grad[idx][a];
                        c[a] -= prior_move.clamp(-MAX_PRIOR_MOVE_M, MAX_PRIOR_MOVE_M);
                        if noise_m > 0.0 {
                            c[a] += noise_m * standard_normal(rng);
                        }
                    }
                    centers[idx] = self.clamp(i, c);
                }
            }
        }

        // Every chain's end, judged by the concepts' verdicts, then the energy.
        let chains: Vec<ChainEnd> = (0..n_chains)
            .map(|chain| ChainEnd {
                start: if chain == 0 {
                    ChainStart::Current
                } else {
                    ChainStart::Random
                },
                layout: Layout {
                    centers: centers[chain * n_obj..(chain + 1) * n_obj].to_vec(),
                },
                total: self.total(&eval, chain),
                n_unsatisfied: self.n_unsatisfied(&eval, chain),
            })
            .collect();
        let best_chain = self.leading_chain(&eval, n_chains);

        let frames = if s.record_frames {
            (0..s.n_steps)
                .map(|step| {
                    let mut frame_centers = start.clone();
                    let base = (step * n_chains + best_chain) * n_slots;
                    for (slot, &i) in self.movable.iter().enumerate() {
                        frame_centers[i] = traj[base + slot];
                    }
                    self.frame(step, frame_centers, &traj_eval, step * n_chains + best_chain)
                })
                .collect()
        } else {
            Vec::new()
        };

        let chosen = self.settle(chains[best_chain].layout.centers.clone(), &start, &mut buf);
        let (terms, final_eval) = self.term_reports(&chosen, &mut buf);
        Some(SampleResult {
            layout: Layout { centers: chosen },
            best_chain,
            frames,
            chains,
            terms,
            prior_energy: final_eval.prior[0],
            total: self.total(&final_eval, 0),
            n_physical_violations: final_eval.n_physical[0],
        })
    }

    /// Puts back every moved object whose return makes no verdict worse, adds no physical violation
    /// and raises no term's energy as minimised (each pair's or set's energy raised to its floor):
    /// move only what must move. A term that holds at least as well as its typical example sits at
    /// its floor, so a return that keeps it there is taken; one that loosens a term is not, however
    /// loose its threshold (a member put back where it was would bend the shape it was moved into).
    fn settle(&self, mut layout: Vec<[f64; 2]>, start: &[[f64; 2]], buf: &mut Buffers) -> Vec<[f64; 2]> {
        const TOLERANCE: f64 = 1e-9;
        let n_terms = self.terms.len();
        let mut eval = self.evaluation(1);
        self.evaluate(&layout, 1, buf, &mut eval);
        let mut key = (self.n_unsatisfied(&eval, 0), eval.n_physical[0]);
        let mut effective = eval.term_effective[..n_terms].to_vec();
        for &i in &self.movable {
            if layout[i] == start[i] {
                continue;
            }
            let moved_to = layout[i];
            layout[i] = start[i];
            self.evaluate(&layout, 1, buf, &mut eval);
            let candidate = (self.n_unsatisfied(&eval, 0), eval.n_physical[0]);
            let no_term_rises = eval.term_effective[..n_terms]
                .iter()
                .zip(&effective)
                .all(|(new, old)| *new <= old + TOLERANCE);
            if candidate.0 <= key.0 && candidate.1 <= key.1 && no_term_rises {
                key = candidate;
                effective.copy_from_slice(&eval.term_effective[..n_terms]);
            } else {
                layout[i] = moved_to;
            }
        }
        layout
    }
}

/// One draw of N(0, 1) by the Box–Muller transform (two uniforms from the RNG).
fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // in (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
