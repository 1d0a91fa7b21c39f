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

mod langevin;
mod problem;
mod report;
mod settings;
mod settle;

use rand_chacha::ChaCha8Rng;

use crate::error::Result;
use crate::goal::Goal;
use crate::scene::Scene;
pub(crate) use problem::TermField;
use problem::{Problem, Watch};
pub use report::{
    ChainEnd, ChainStart, Frame, FrameSink, LiveFrame, NoFrames, SampleResult, SampleWork, TermModel, TermVerdict,
};
pub use settings::{MAX_RELATION_PAIRS, MAX_SHAPE_MEMBERS, MAX_TERMS, MAX_TRAJECTORY_VALUES, SamplerSettings};

/// Each term of `goal` judged where the objects stand in `scene` (a plan's verdicts, on a scene the
/// physics left, say): the same energies, floors and thresholds the sampler's final verdict uses.
///
/// `models` holds one model per term of `goal`, in the same order, of the term's kind.
pub fn judge_terms(scene: &Scene, goal: &Goal, models: &[TermModel]) -> Result<Vec<TermVerdict>> {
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
    let mut work = SampleWork::default();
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
        work = work + result.work;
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
    Ok(best.map(|(result, _)| SampleResult { work, ..result }))
}
