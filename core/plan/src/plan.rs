//! The plan: what the planner returns for an instruction in a scene, by object id, and what the
//! command line prints, the server sends, the recorder writes and the page shows.
//!
//! Its JSON is docs/formats.md's `srem plan --json` contract (`program`, `goal.objects`, `moved`,
//! `actions`, `terms`), with additions: each term's floored energy, worst pair and threshold, the
//! goal's total, every chain's end and the winning chain's frames.

use serde::{Deserialize, Serialize};

use crate::actions::{PickPlace, moved_objects, plan_actions};
use crate::error::{Error, Result};
use crate::goal::{Goal, Layout, TermConflict};
use crate::program::Program;
use crate::sample::{ChainEnd, Frame, SampleResult, TermVerdict};
use crate::scene::Scene;

/// An instruction planned in a scene.
///
/// # Invariant
/// `goal.objects` lists every object of the scene in scene order; the centres of `chains` and
/// `frames` are in that order too. `moved` and `actions` follow from `goal` and the scene alone.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The parsed instruction.
    pub program: Program,
    /// The goal layout after settling: the winning chain's end with every object that need not
    /// move put back where it stood.
    pub goal: GoalLayout,
    /// Ids of the objects whose goal centre is more than `MOVED_TOLERANCE_M` from their start.
    pub moved: Vec<String>,
    /// The pick-and-places that take the scene to `goal`, in order; a `temporary` one sets an
    /// object aside to break a cycle, and that object moves again later.
    pub actions: Vec<PickPlace>,
    /// Each term's verdict on `goal`, in goal order (as the sampler reports it).
    pub terms: Vec<TermVerdict>,
    /// Pairs of terms that cannot hold together, found before sampling (`find_conflicts`).
    #[serde(default)]
    pub conflicts: Vec<TermConflict>,
    /// Sum of the floored terms and the priors on `goal` (as `Frame::total`).
    pub total: f64,
    /// Energy of the physical priors on `goal`.
    pub prior_energy: f64,
    /// Footprints of `goal` that overlap (where not allowed) or leave the workspace.
    pub n_physical_violations: usize,
    /// Every chain's end, of the winning batch (as the sampler reports it).
    pub chains: Vec<ChainEnd>,
    /// Index into `chains` of the winning chain (the one `goal` settled from).
    pub best_chain: usize,
    /// Every step of the winning chain (empty when frames were not recorded).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub frames: Vec<Frame>,
}

/// Where every object goes, by id, as it will stand (height and yaw kept): the contract's
/// `goal.objects`. The sampler's [`Layout`] is the same goal as it moves it, table-plane centres by
/// object index; [`Plan::layout`] gives that back.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GoalLayout {
    /// Every object of the scene, in scene order, moved or not.
    pub objects: Vec<ObjectPose>,
}

/// An object's goal pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectPose {
    /// The object's id.
    pub id: String,
    /// Centre in world metres (z as the object stands).
    pub position: [f64; 3],
    /// Turn about z, radians.
    pub yaw: f64,
}

impl GoalLayout {
    /// `scene` with each object it names at its goal pose (the others where they are).
    pub fn applied_to(&self, scene: &Scene) -> Scene {
        let mut out = scene.clone();
        for o in &mut out.objects {
            if let Some(pose) = self.objects.iter().find(|p| p.id == o.id) {
                o.position = pose.position;
                o.yaw = pose.yaw;
            }
        }
        out
    }
}

impl Plan {
    /// The plan of `goal` (grounded from `program` in `scene`) from the sampler's result, with
    /// the conflicts found before sampling.
    pub fn new(
        scene: &Scene,
        program: &Program,
        goal: &Goal,
        conflicts: Vec<TermConflict>,
        result: SampleResult,
    ) -> Result<Plan> {
        let n = scene.objects.len();
        if result.layout.centers.len() != n || result.terms.len() != goal.terms.len() {
            return Err(Error::invalid(format!(
                "the sampler's result has {} centres and {} terms for {n} objects and {} terms",
                result.layout.centers.len(),
                result.terms.len(),
                goal.terms.len()
            )));
        }
        let ids = |indices: &[usize]| -> Vec<String> { indices.iter().map(|&i| scene.objects[i].id.clone()).collect() };
        let actions = plan_actions(scene, &result.layout)?;
        let moved = ids(&moved_objects(scene, &result.layout));
        let objects = scene
            .objects
            .iter()
            .zip(&result.layout.centers)
            .map(|(o, c)| ObjectPose {
                id: o.id.clone(),
                position: [c[0], c[1], o.position[2]],
                yaw: o.yaw,
            })
            .collect();
        Ok(Plan {
            program: program.clone(),
            goal: GoalLayout { objects },
            moved,
            actions,
            terms: result.terms,
            conflicts,
            total: result.total,
            prior_energy: result.prior_energy,
            n_physical_violations: result.n_physical_violations,
            chains: result.chains,
            best_chain: result.best_chain,
            frames: result.frames,
        })
    }

    /// Whether every term holds by its concept's verdict.
    pub fn all_satisfied(&self) -> bool {
        self.terms.iter().all(|t| t.satisfied)
    }

    /// The goal's table-plane centres, in scene order.
    pub fn layout(&self) -> Layout {
        Layout {
            centers: self
                .goal
                .objects
                .iter()
                .map(|o| [o.position[0], o.position[1]])
                .collect(),
        }
    }
}
