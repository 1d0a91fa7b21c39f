//! Baseline planners: `initial` (nothing moves) and `sequential` (oracle placement, one predicate at a time).
//!
//! `sequential` stands for the paper's LLM planner with an oracle controller: for each predicate in
//! instruction order it moves that predicate's movers to a random position where the predicate
//! alone holds by the truth test, in free space, with no regard for the other predicates. It is the
//! only planner that uses the oracles; predicates without an oracle are left alone.

use rand::Rng as _;
use rand_chacha::ChaCha8Rng;

use crate::truth::relation_holds;
use srem_plan::Aabb;
use srem_plan::Planner;
use srem_plan::Result;
use srem_plan::Scene;
use srem_plan::{Goal, Layout, Term};

/// Draws per placement before the baseline gives up and leaves the object where it is.
const N_DRAWS: usize = 4000;

/// Nothing moves: the "no movement" row of the paper.
#[derive(Debug, Clone, Copy, Default)]
pub struct InitialPlanner;

impl Planner for InitialPlanner {
    fn name(&self) -> &str {
        "initial"
    }

    fn plan(&self, scene: &Scene, _goal: &Goal, _rng: &mut ChaCha8Rng) -> Result<Layout> {
        Ok(Layout {
            centers: scene.centers(),
        })
    }
}

/// One predicate at a time, each placed by its oracle alone.
#[derive(Debug, Clone, Copy, Default)]
pub struct SequentialPlanner;

impl Planner for SequentialPlanner {
    fn name(&self) -> &str {
        "sequential"
    }

    fn plan(&self, scene: &Scene, goal: &Goal, rng: &mut ChaCha8Rng) -> Result<Layout> {
        let mut centers = scene.centers();
        for term in &goal.terms {
            match term {
                Term::Relation {
                    concept,
                    subjects,
                    references,
                } => {
                    for &subject in subjects {
                        if let Some(center) = place_subject(scene, &centers, concept, subject, references, rng) {
                            centers[subject] = center;
                        }
                    }
                }
                Term::Shape { concept, members } => {
                    if let Some(placed) = place_shape(scene, &centers, concept, members, rng) {
                        for (&member, center) in members.iter().zip(placed) {
                            centers[member] = center;
                        }
                    }
                }
            }
        }
        Ok(Layout { centers })
    }
}

fn footprints(scene: &Scene, centers: &[[f64; 2]]) -> Vec<Aabb> {
    scene
        .objects
        .iter()
        .zip(centers)
        .map(|(o, c)| o.footprint_at(*c))
        .collect()
}

fn overlap(a: &Aabb, b: &Aabb) -> bool {
    a.intersection_area(b) > 0.0
}

/// A uniformly drawn centre in the workspace for `subject` where the relation holds with every
/// reference and the footprint overlaps no other object (references excepted for "inside").
fn place_subject(
    scene: &Scene,
    centers: &[[f64; 2]],
    concept: &str,
    subject: usize,
    references: &[usize],
    rng: &mut ChaCha8Rng,
) -> Option<[f64; 2]> {
    crate::truth::has_oracle(concept).then_some(())?;
    let fps = footprints(scene, centers);
    let object = &scene.objects[subject];
    let half = object.footprint_at([0.0, 0.0]).maxs;
    let ws = scene.workspace;
    let (x0, x1, y0, y1) = (
        ws.x[0] + half[0],
        ws.x[1] - half[0],
        ws.y[0] + half[1],
        ws.y[1] - half[1],
    );
    if x0 >= x1 || y0 >= y1 {
        return None;
    }
    for _ in 0..N_DRAWS {
        let center = [rng.random_range(x0..x1), rng.random_range(y0..y1)];
        let fp = object.footprint_at(center);
        let holds = references
            .iter()
            .all(|&r| relation_holds(concept, &fp, &fps[r]) == Some(true));
        let clear = fps
            .iter()
            .enumerate()
            .all(|(j, other)| j == subject || (concept == "inside" && references.contains(&j)) || !overlap(&fp, other));
        if holds && clear {
            return Some(center);
        }
    }
    None
}

/// Centres for the members forming the shape at a random place, size and turn, clear of the
/// other objects and of each other, in the workspace.
fn place_shape(
    scene: &Scene,
    centers: &[[f64; 2]],
    concept: &str,
    members: &[usize],
    rng: &mut ChaCha8Rng,
) -> Option<Vec<[f64; 2]>> {
    if !matches!(concept, "circle" | "line") || members.len() < 2 {
        return None;
    }
    let fps = footprints(scene, centers);
    let widest = members
        .iter()
        .map(|&m| {
            let s = scene.objects[m].footprint_at([0.0, 0.0]).size();
            (s[0] * s[0] + s[1] * s[1]).sqrt()
        })
        .fold(0.0, f64::max);
    let n = members.len() as f64;
    let ws = scene.workspace;
    for _ in 0..N_DRAWS / 4 {
        let anchor = [rng.random_range(ws.x[0]..ws.x[1]), rng.random_range(ws.y[0]..ws.y[1])];
        let turn = rng.random_range(0.0..std::f64::consts::TAU);
        let placed: Vec<[f64; 2]> = if concept == "circle" {
            let r_min = widest / (2.0 * (std::f64::consts::PI / n).sin());
            let radius = r_min * rng.random_range(1.0..2.0);
            (0..members.len())
                .map(|i| {
                    let angle = turn + std::f64::consts::TAU * i as f64 / n;
                    [anchor[0] + radius * angle.cos(), anchor[1] + radius * angle.sin()]
                })
                .collect()
        } else {
            let spacing = widest * rng.random_range(1.0..2.0);
            (0..members.len())
                .map(|i| {
                    let t = spacing * (i as f64 - 0.5 * (n - 1.0));
                    [anchor[0] + t * turn.cos(), anchor[1] + t * turn.sin()]
                })
                .collect()
        };
        let member_fps: Vec<Aabb> = members
            .iter()
            .zip(&placed)
            .map(|(&m, c)| scene.objects[m].footprint_at(*c))
            .collect();
        let in_bounds = member_fps.iter().all(|f| ws.contains_aabb(f));
        let apart = member_fps
            .iter()
            .enumerate()
            .all(|(i, a)| member_fps[i + 1..].iter().all(|b| !overlap(a, b)));
        let clear = member_fps.iter().all(|f| {
            fps.iter()
                .enumerate()
                .all(|(j, other)| members.contains(&j) || !overlap(f, other))
        });
        if in_bounds && apart && clear {
            return Some(placed);
        }
    }
    None
}
