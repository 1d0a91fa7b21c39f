//! What the closed loop judges a look by, and what it reports of each look: the instruction's
//! terms with their concepts' models, each term judged on the plan and on what a look saw.

use serde::Serialize;
use srem_plan::{Goal, Object, Scene, Term, TermModel, TermVerdict};
use srem_sim::ObjectState;

use crate::error::Error;

/// The instruction's terms over the objects of
/// [`ExecuteRequest::goal`](crate::run::ExecuteRequest::goal) (term indices are that scene's), each
/// with its concept's model: what the closed loop judges each look by.
#[derive(Debug, Clone, Copy)]
pub struct GoalTerms<'a> {
    /// The grounded terms.
    pub goal: &'a Goal,
    /// One model per term, in order (`srem_plan::term_models`): the energy and its threshold.
    pub models: &'a [TermModel],
}

/// One look of the closed loop, after a round of actions: what it judged of each term, the objects
/// it picks and places again, the objects it did not find, whether it judged the round failed, and
/// the objects' true states then, which only the benchmark's oracle reads.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// The round whose actions had run.
    pub after_round: u32,
    /// True ids of the objects the next round picks and places, in the goal's order: with a
    /// failed round, those seen off their goal box (footprint IoU with it below the loop's
    /// threshold); none when the round did not fail.
    pub missed: Vec<String>,
    /// True ids of the objects the look did not find (fallen, hidden, or not recognised).
    pub not_seen: Vec<String>,
    /// Each term of the instruction judged on what the look saw, in goal order (empty when the
    /// loop was given no terms).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub terms: Vec<LookedTerm>,
    /// Whether the loop judged the round failed (its failure detector): a term the plan satisfies
    /// broken, an object a term names not found, or an object of a term not judged off its goal
    /// box (without terms: an object off its goal box or not found).
    pub failed: bool,
    /// Every object's true state when it looked (the physics'), for scoring the check.
    pub objects: Vec<ObjectState>,
}

impl Check {
    /// Whether the loop judged the round failed.
    pub fn failure_detected(&self) -> bool {
        self.failed
    }
}

/// A term of the instruction as one look judged it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LookedTerm {
    /// The concept's name.
    pub concept: String,
    /// Whether it holds on the plan's goal (each object's first-seen box at its goal centre):
    /// only then is it asked of a look.
    pub held_on_plan: bool,
    /// `true`: it holds where the look saw its objects, by the concept's energy and threshold;
    /// `false`: it is broken; `None` (`null`): not judged, because the plan does not satisfy it
    /// or an object it names was not found (its objects are then judged by their goal boxes).
    pub holds: Option<bool>,
    /// Its worst pair's energy (a shape's set energy) on the look, when judged.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub worst_energy: Option<f64>,
}

/// The objects `term` names (subjects and references, or members).
pub(crate) fn named_by(term: &Term) -> impl Iterator<Item = usize> + '_ {
    let (a, b): (&[usize], &[usize]) = match term {
        Term::Relation {
            subjects, references, ..
        } => (subjects, references),
        Term::Shape { members, .. } => (members, &[]),
    };
    a.iter().chain(b).copied()
}

/// The terms of `terms` at the indices `which`, judged on `scene` (`on` names that scene in an
/// error): one verdict each, in that order.
fn judge(terms: GoalTerms<'_>, scene: &Scene, which: &[usize], on: &'static str) -> Result<Vec<TermVerdict>, Error> {
    if which.is_empty() {
        return Ok(Vec::new());
    }
    let goal = Goal::new(which.iter().map(|&k| terms.goal.terms[k].clone()).collect());
    let models: Vec<TermModel> = which.iter().map(|&k| terms.models[k].clone()).collect();
    srem_plan::judge_terms(scene, &goal, &models).map_err(|source| Error::Judge { on, source })
}

/// Per term of `terms`, whether it holds on the goal as the loop knows it: each object's
/// first-seen box at its goal centre (`first`: per object of `goal`, its first look, if any). A
/// term the plan itself does not satisfy is not asked of a look.
pub(crate) fn promised_terms(
    terms: GoalTerms<'_>,
    goal: &Scene,
    first: &[Option<&Object>],
) -> Result<Vec<bool>, Error> {
    if terms.models.len() != terms.goal.terms.len() {
        return Err(Error::TermModels {
            n_models: terms.models.len(),
            n_terms: terms.goal.terms.len(),
        });
    }
    let mut planned = goal.clone();
    for (object, first) in planned.objects.iter_mut().zip(first) {
        if let Some(first) = first {
            *object = Object {
                position: [object.position[0], object.position[1], first.position[2]],
                ..(*first).clone()
            };
        }
    }
    let all: Vec<usize> = (0..terms.goal.terms.len()).collect();
    let reports = judge(terms, &planned, &all, "plan")?;
    Ok(reports.iter().map(|r| r.satisfied).collect())
}

/// Each term of `terms` judged where `now` saw the objects of `goal` (per object of `goal`, what
/// the look saw of it, if anything): a term is judged when the plan satisfies it (`promised`) and
/// the look saw every object it names.
pub(crate) fn judge_look(
    terms: GoalTerms<'_>,
    promised: &[bool],
    goal: &Scene,
    now: &[Option<&Object>],
) -> Result<Vec<LookedTerm>, Error> {
    let mut scene = goal.clone();
    for (object, seen) in scene.objects.iter_mut().zip(now) {
        if let Some(seen) = seen {
            object.clone_from(seen);
        }
    }
    let decided: Vec<usize> = (0..terms.goal.terms.len())
        .filter(|&k| promised[k] && named_by(&terms.goal.terms[k]).all(|i| now.get(i).is_some_and(Option::is_some)))
        .collect();
    let reports = judge(terms, &scene, &decided, "look")?;
    Ok(terms
        .goal
        .terms
        .iter()
        .enumerate()
        .map(|(k, term)| {
            let report = decided.iter().position(|&d| d == k).map(|j| &reports[j]);
            LookedTerm {
                concept: term.concept().to_string(),
                held_on_plan: promised[k],
                holds: report.map(|r| r.satisfied),
                worst_energy: report.map(|r| r.worst_energy),
            }
        })
        .collect())
}
