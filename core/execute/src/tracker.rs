//! What the closed loop knows of the objects it looks after, without the truth: each object by its
//! first-seen look and where the arm put it; each look matched to those objects and judged.

use srem_plan::{PickPlace, Scene};
use srem_sim::Simulator;

use crate::check::{Check, GoalTerms, judge_look, named_by, promised_terms};
use crate::error::Error;
use crate::perceived::perceive_top;
use crate::settings::Perception;

/// What the closed loop knows of the objects it looks after, without the truth: how each looked
/// at the first look (by true id), where its goal is, and where it should be now (where it was
/// last seen, or where the arm last put it).
pub(crate) struct Tracker<'a> {
    goal: &'a Scene,
    /// The instruction's terms, and per term whether the plan satisfies it.
    terms: Option<(GoalTerms<'a>, Vec<bool>)>,
    /// Per object of the first look that has a goal: its first-seen appearance and box.
    first: Vec<&'a srem_plan::Object>,
    /// Where each object of `first` should be now, world metres.
    expected_xy: Vec<[f64; 2]>,
}

impl<'a> Tracker<'a> {
    /// The tracker of the objects of the first look `seen` that have a goal in `goal`, with the
    /// instruction's terms (if given) judged on the plan once.
    pub(crate) fn new(seen: &'a Scene, goal: &'a Scene, terms: Option<GoalTerms<'a>>) -> Result<Tracker<'a>, Error> {
        let first: Vec<_> = seen.objects.iter().filter(|o| goal.index_of(&o.id).is_some()).collect();
        let expected_xy = first.iter().map(|o| o.center_xy()).collect();
        let terms = match terms {
            None => None,
            Some(terms) => {
                let first_of_goal: Vec<_> = goal
                    .objects
                    .iter()
                    .map(|g| first.iter().find(|o| o.id == g.id).copied())
                    .collect();
                Some((terms, promised_terms(terms, goal, &first_of_goal)?))
            }
        };
        Ok(Tracker {
            goal,
            terms,
            first,
            expected_xy,
        })
    }

    /// The arm put the objects of `actions` at their places.
    pub(crate) fn moved(&mut self, actions: &[PickPlace]) {
        for a in actions {
            if let Some(k) = self.first.iter().position(|o| o.id == a.pick) {
                self.expected_xy[k] = [a.place.position[0], a.place.position[1]];
            }
        }
    }

    /// The scene as the arm's perception has it now, by true id: the physics' poses, or the top
    /// camera's view with each perceived object named after the tracked object it shows: among
    /// the perceived objects of the colour and category that object was first seen with, pairs are
    /// matched nearest first to where each should be (so look-alikes keep their identities).
    pub(crate) fn look(&mut self, sim: &Simulator, perception: Perception) -> Result<Scene, Error> {
        let seen = match perception {
            Perception::State => sim.scene_now(),
            Perception::Render => {
                let view = perceive_top(sim, &self.goal.workspace)?;
                let tracked = srem_perceive::assign_cheapest_first(self.first.len(), view.objects.len(), |k, j| {
                    let (o, p) = (self.first[k], &view.objects[j]);
                    let [x, y] = self.expected_xy[k];
                    (p.color == o.color && p.category == o.category)
                        .then(|| (p.position[0] - x).hypot(p.position[1] - y))
                });
                let objects = self
                    .first
                    .iter()
                    .zip(&tracked)
                    .filter_map(|(o, j)| {
                        j.map(|j| srem_plan::Object {
                            id: o.id.clone(),
                            ..view.objects[j].clone()
                        })
                    })
                    .collect();
                Scene {
                    version: view.version,
                    workspace: view.workspace,
                    objects,
                }
            }
        };
        for (k, o) in self.first.iter().enumerate() {
            if let Some(now) = seen.objects.iter().find(|s| s.id == o.id) {
                self.expected_xy[k] = now.center_xy();
            }
        }
        Ok(seen)
    }

    /// The check of what `seen` shows after round `after_round`, and the pick-and-places that take
    /// the objects it picks and places again back to their goals. An object's goal box is the box
    /// it was first seen with, moved to its goal centre (the box the plan imagined there: plans
    /// move centres, never sizes or turns); it is off it below IoU `done_iou`.
    ///
    /// With the instruction's terms, the round failed when a term the plan satisfies is broken on
    /// the look, an object a term names was not seen, or an object a term names that the look
    /// could not judge by its terms (one the plan does not satisfy) is off its goal box; an object
    /// no term names may be anywhere. Without terms, it failed when an object is off its goal box
    /// or was not seen. A failed round's retries are the objects seen off their goal boxes.
    pub(crate) fn check(
        &self,
        seen: &Scene,
        done_iou: f64,
        after_round: u32,
    ) -> Result<(Check, Vec<PickPlace>), Error> {
        // Per object of the goal: what the look saw of it, when it is tracked.
        let now: Vec<Option<&srem_plan::Object>> = self
            .goal
            .objects
            .iter()
            .map(|g| {
                self.first
                    .iter()
                    .any(|o| o.id == g.id)
                    .then(|| seen.objects.iter().find(|o| o.id == g.id))
                    .flatten()
            })
            .collect();
        let mut not_seen = Vec::new();
        let mut off_box = vec![false; self.goal.objects.len()];
        for (i, g) in self.goal.objects.iter().enumerate() {
            let Some(first) = self.first.iter().find(|o| o.id == g.id) else {
                continue;
            };
            match now[i] {
                None => not_seen.push(i),
                Some(o) => off_box[i] = o.footprint().iou(&first.footprint_at(g.center_xy())) < done_iou,
            }
        }
        let (looked, failed, redo) = match &self.terms {
            Some((terms, promised)) => {
                let looked = judge_look(*terms, promised, self.goal, &now)?;
                let terms = &terms.goal.terms;
                let broken = looked.iter().any(|l| l.holds == Some(false));
                let named = |i: usize| terms.iter().any(|t| named_by(t).any(|j| j == i));
                // Objects a term names that the look did not judge by it: their goal boxes speak.
                let unjudged = |i: usize| {
                    terms
                        .iter()
                        .zip(&looked)
                        .any(|(t, l)| l.holds.is_none() && named_by(t).any(|j| j == i))
                };
                let failed = broken
                    || not_seen.iter().any(|&i| named(i))
                    || (0..self.goal.objects.len()).any(|i| off_box[i] && unjudged(i));
                let redo: Vec<bool> = off_box.iter().map(|&off| failed && off).collect();
                (looked, failed, redo)
            }
            None => (Vec::new(), off_box.iter().any(|&b| b) || !not_seen.is_empty(), off_box),
        };
        let mut check = Check {
            after_round,
            missed: Vec::new(),
            not_seen: not_seen.iter().map(|&i| self.goal.objects[i].id.clone()).collect(),
            terms: looked,
            failed,
            objects: Vec::new(),
        };
        let mut retries = Vec::new();
        for (g, _) in self.goal.objects.iter().zip(&redo).filter(|(_, r)| **r) {
            check.missed.push(g.id.clone());
            retries.push(PickPlace {
                pick: g.id.clone(),
                place: srem_plan::Place {
                    position: g.position,
                    yaw: g.yaw,
                },
                temporary: false,
            });
        }
        Ok((check, retries))
    }
}
