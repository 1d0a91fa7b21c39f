//! What the sampler reports: the term models it is given, frames (kept and live), chains' ends,
//! term verdicts and the result. A chain's end and a term's verdict are the plan's own types: the
//! plan carries them as the sampler made them.

use serde::{Deserialize, Serialize};

use crate::energy::ConceptEnergy;
use crate::goal::{Layout, Term};
use crate::lexicon::ConceptKind;
use crate::scene::Scene;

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
    /// Before the first step: the pairs of the goal's terms that cannot hold together (the plan's
    /// `conflicts`), so a watcher can warn while the sampler runs. Nothing by default.
    fn conflicts(&mut self, _conflicts: &[crate::goal::TermConflict]) {}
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
    /// Its last layout (every object, in scene order; not settled); in JSON its `centers` stand
    /// beside `start`.
    #[serde(flatten)]
    pub layout: Layout,
    /// Sum of the floored terms and the priors at the end (as `Frame::total`).
    pub total: f64,
    /// Terms the concepts do not call satisfied at the end.
    pub n_unsatisfied: usize,
}

/// A term of the goal and the concept's verdict on it, its objects by id: what the sampler says
/// of its chosen layout, what [`judge_terms`](crate::sample::judge_terms) says of any scene, and
/// the plan's `terms`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TermVerdict {
    /// The concept's name.
    pub concept: String,
    /// Relation or shape.
    pub kind: ConceptKind,
    /// Ids of the objects placed (a relation's).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub subjects: Vec<String>,
    /// Ids of the objects placed with respect to (a relation's).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub references: Vec<String>,
    /// Ids of the members (a shape's).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub members: Vec<String>,
    /// The concept's energy: a relation's mean over its pairs, a shape's set energy.
    pub energy: f64,
    /// The energy with each pair's (or the set's) raised to the term's floor (as
    /// `Frame::floored_energies`).
    pub floored_energy: f64,
    /// The largest energy of one pair (a shape's set energy): what the verdict compares.
    pub worst_energy: f64,
    /// The concept's calibrated threshold.
    pub threshold: f64,
    /// The concept's verdict: `worst_energy` below `threshold`.
    pub satisfied: bool,
}

/// A term's energies on one layout, as the sampler's evaluation gives them.
pub(crate) struct TermEnergies {
    /// The concept's energy.
    pub(crate) energy: f64,
    /// The floored energy.
    pub(crate) floored_energy: f64,
    /// The worst pair's (or the set's) energy.
    pub(crate) worst_energy: f64,
    /// The concept's threshold.
    pub(crate) threshold: f64,
}

impl TermVerdict {
    /// The verdict on `term` (object indices into `scene`) of its energies on a layout.
    pub(crate) fn new(scene: &Scene, term: &Term, energies: TermEnergies) -> TermVerdict {
        let ids = |indices: &[usize]| -> Vec<String> { indices.iter().map(|&i| scene.objects[i].id.clone()).collect() };
        let (kind, subjects, references, members) = match term {
            Term::Relation {
                subjects, references, ..
            } => (ConceptKind::Relation, ids(subjects), ids(references), Vec::new()),
            Term::Shape { members, .. } => (ConceptKind::Shape, Vec::new(), Vec::new(), ids(members)),
        };
        let TermEnergies {
            energy,
            floored_energy,
            worst_energy,
            threshold,
        } = energies;
        TermVerdict {
            concept: term.concept().to_string(),
            kind,
            subjects,
            references,
            members,
            energy,
            floored_energy,
            worst_energy,
            threshold,
            satisfied: worst_energy < threshold,
        }
    }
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
    /// Each term's energy and verdict on `layout`, in goal order.
    pub terms: Vec<TermVerdict>,
    /// Energy of the physical priors on `layout`.
    pub prior_energy: f64,
    /// Sum of the floored terms and the priors on `layout` (as `Frame::total`).
    pub total: f64,
    /// Footprints of `layout` that overlap (where not allowed) or leave the workspace.
    pub n_physical_violations: usize,
    /// What the run did to get here, over every batch it ran.
    #[serde(default)]
    pub work: SampleWork,
}

/// What one sampler run did: the batches it ran and the chain steps it evaluated. A chain stops
/// early once nothing can move it again (the noise is over, every term sits at its floor and no
/// prior pushes), and its last layout stands for the steps it skips: the result is the same as
/// without the stop, bit for bit.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SampleWork {
    /// Batches of chains run (at most `SamplerSettings::max_rounds`).
    pub rounds: usize,
    /// Chain steps whose energies were evaluated, over every batch.
    pub chain_steps: usize,
    /// Chain steps the batches had: rounds × chains × steps.
    pub chain_steps_planned: usize,
    /// Chains that stopped before their last step.
    pub chains_stopped_early: usize,
}

impl std::ops::Add for SampleWork {
    type Output = SampleWork;

    /// The work of two runs together.
    fn add(self, other: SampleWork) -> SampleWork {
        SampleWork {
            rounds: self.rounds + other.rounds,
            chain_steps: self.chain_steps + other.chain_steps,
            chain_steps_planned: self.chain_steps_planned + other.chain_steps_planned,
            chains_stopped_early: self.chains_stopped_early + other.chains_stopped_early,
        }
    }
}

impl SampleResult {
    /// Whether every term holds by its concept's verdict.
    pub fn all_satisfied(&self) -> bool {
        self.terms.iter().all(|t| t.satisfied)
    }
}
