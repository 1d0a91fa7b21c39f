//! Task Progress and Task Completion, as the paper defines them.
//!
//! An episode's reward: for single relations, comp-one-step and put-block-in-bowl 1 when every
//! relation holds, else 0; for comp-group the fraction of relations that hold; for shapes the
//! spread reward. Task Progress (TP) is the mean reward × 100; Task Completion (TC) the share of
//! episodes with reward 1, × 100.

use serde::{Deserialize, Serialize};

use crate::episode::{Scoring, Truth};
use crate::truth::{relation_holds, shape_reward};
use srem_plan::Scene;
use srem_plan::{Error, Result};

/// The reward of a layout (the objects of `scene` where they stand) for an episode's truth, in [0, 1].
pub fn reward(truth: &Truth, scene: &Scene) -> Result<f64> {
    reward_on_table(truth, scene, &[])
}

/// The reward of what an execution left on the table: as [`reward`], except that a relation naming
/// an object of `off_table` fails, and so does a shape with a member there (its reward is 0).
pub fn reward_on_table(truth: &Truth, scene: &Scene, off_table: &[String]) -> Result<f64> {
    let fell = |id: &str| off_table.iter().any(|o| o == id);
    let object = |id: &str| {
        scene
            .objects
            .iter()
            .find(|o| o.id == id)
            .ok_or_else(|| Error::invalid(format!("the truth names {id:?}, which is not in the scene")))
    };
    match truth {
        Truth::Relations { relations, scoring } => {
            if relations.is_empty() {
                return Ok(0.0);
            }
            let mut n_held = 0usize;
            for relation in relations {
                let (subject, reference) = (object(&relation.subject)?, object(&relation.reference)?);
                if fell(&relation.subject) || fell(&relation.reference) {
                    continue;
                }
                let held = relation_holds(&relation.concept, &subject.footprint(), &reference.footprint())
                    .ok_or_else(|| Error::invalid(format!("no oracle for the concept {:?}", relation.concept)))?;
                n_held += usize::from(held);
            }
            Ok(match scoring {
                Scoring::All => f64::from(u8::from(n_held == relations.len())),
                Scoring::Fraction => n_held as f64 / relations.len() as f64,
            })
        }
        Truth::Shape { concept, members } => {
            if members.iter().any(|m| fell(m)) {
                return Ok(0.0);
            }
            let centers = members
                .iter()
                .map(|id| object(id).map(|o| o.center_xy()))
                .collect::<Result<Vec<_>>>()?;
            shape_reward(concept, &centers)
                .ok_or_else(|| Error::invalid(format!("no oracle for the shape {concept:?}")))
        }
    }
}

/// For a truth of relations, the fraction of them that hold (the reference's partial credit,
/// whatever the suite's scoring); `None` for a shape.
pub fn relation_fraction(truth: &Truth, scene: &Scene) -> Result<Option<f64>> {
    match truth {
        Truth::Relations { relations, .. } => {
            let partial = Truth::Relations {
                relations: relations.clone(),
                scoring: Scoring::Fraction,
            };
            reward(&partial, scene).map(Some)
        }
        Truth::Shape { .. } => Ok(None),
    }
}

/// Whether a layout is physically possible: every footprint in the workspace, and no two
/// footprints overlapping unless one is inside the other (the inside test).
pub fn is_physical(scene: &Scene) -> bool {
    let fps: Vec<_> = scene.objects.iter().map(|o| o.footprint()).collect();
    if !fps.iter().all(|f| scene.workspace.contains_aabb(f)) {
        return false;
    }
    for (i, a) in fps.iter().enumerate() {
        for b in &fps[i + 1..] {
            let inside = relation_holds("inside", a, b) == Some(true) || relation_holds("inside", b, a) == Some(true);
            if a.intersection_area(b) > 0.0 && !inside {
                return false;
            }
        }
    }
    true
}

/// Task Progress and Task Completion of a set of episode rewards.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Score {
    /// Number of episodes.
    pub n_episodes: usize,
    /// Mean reward × 100.
    pub task_progress: f64,
    /// Share of episodes with reward 1, × 100.
    pub task_completion: f64,
}

impl Score {
    /// The score of these rewards (0 and 0 for none).
    pub fn from_rewards(rewards: &[f64]) -> Score {
        let n = rewards.len();
        if n == 0 {
            return Score {
                n_episodes: 0,
                task_progress: 0.0,
                task_completion: 0.0,
            };
        }
        let total: f64 = rewards.iter().sum();
        let complete = rewards.iter().filter(|r| **r >= 1.0 - 1e-9).count();
        Score {
            n_episodes: n,
            task_progress: 100.0 * total / n as f64,
            task_completion: 100.0 * complete as f64 / n as f64,
        }
    }
}

/// A failure detector against the oracle, per episode: a failure (the rearrangement does not
/// satisfy the instruction) is the positive class, as in the paper's failure-detection table.
///
/// Serialized with its precision, recall and accuracy beside the counts.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(into = "FailureDetectionFigures")]
pub struct FailureDetection {
    /// Failures it detected.
    pub true_positives: usize,
    /// Successes it called failures.
    pub false_positives: usize,
    /// Failures it missed.
    pub false_negatives: usize,
    /// Successes it called successes.
    pub true_negatives: usize,
}

impl FailureDetection {
    /// Counts one episode: whether the detector called it failed, and whether it was.
    pub fn add(&mut self, detected: bool, failed: bool) {
        match (detected, failed) {
            (true, true) => self.true_positives += 1,
            (true, false) => self.false_positives += 1,
            (false, true) => self.false_negatives += 1,
            (false, false) => self.true_negatives += 1,
        }
    }

    /// Episodes counted.
    pub fn n_episodes(&self) -> usize {
        self.true_positives + self.false_positives + self.false_negatives + self.true_negatives
    }

    /// Share of detected failures that were failures × 100 (`None` when none was detected).
    pub fn precision(&self) -> Option<f64> {
        ratio(self.true_positives, self.true_positives + self.false_positives)
    }

    /// Share of failures detected × 100 (`None` when there was none).
    pub fn recall(&self) -> Option<f64> {
        ratio(self.true_positives, self.true_positives + self.false_negatives)
    }

    /// Share of episodes judged right × 100 (`None` for none).
    pub fn accuracy(&self) -> Option<f64> {
        ratio(self.true_positives + self.true_negatives, self.n_episodes())
    }
}

/// [`FailureDetection`] as it is written out.
#[derive(Serialize)]
struct FailureDetectionFigures {
    true_positives: usize,
    false_positives: usize,
    false_negatives: usize,
    true_negatives: usize,
    precision: Option<f64>,
    recall: Option<f64>,
    accuracy: Option<f64>,
}

impl From<FailureDetection> for FailureDetectionFigures {
    fn from(d: FailureDetection) -> Self {
        FailureDetectionFigures {
            true_positives: d.true_positives,
            false_positives: d.false_positives,
            false_negatives: d.false_negatives,
            true_negatives: d.true_negatives,
            precision: d.precision(),
            recall: d.recall(),
            accuracy: d.accuracy(),
        }
    }
}

fn ratio(part: usize, whole: usize) -> Option<f64> {
    (whole > 0).then(|| 100.0 * part as f64 / whole as f64)
}

#[cfg(test)]
mod tests;
