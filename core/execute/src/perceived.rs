//! What the simulator's top-down heightmap shows of a scene, perceived, and each perceived object
//! matched to the true object under it by footprint IoU (`--perception render`).

use srem_plan::{PickPlace, Scene};
use srem_sim::{SimConfig, Simulator};

use crate::error::Error;

/// What the simulator's top-down heightmap shows of a scene, perceived.
pub struct Perceived {
    /// The perceived scene (ids `p1`, `p2`, …).
    pub scene: Scene,
    /// Per perceived object, the id of the true object its footprint overlaps most (IoU ≥ 0.5).
    pub true_ids: Vec<Option<String>>,
}

/// Footprint IoU below which a perceived object stands for no true one.
const MATCH_IOU: f64 = 0.5;

/// What the simulator's top-down view shows now, perceived: SREM's 640 × 320 heightmap (what its
/// cameras are fused into), which sees every object from straight above.
pub(crate) fn perceive_top(sim: &Simulator, workspace: &srem_plan::Workspace) -> Result<Scene, Error> {
    let map = sim.render_heightmap(&srem_perceive::HeightmapGrid::srem(), None)?;
    let view = srem_perceive::View::Heightmap(&map);
    Ok(srem_perceive::perceive(
        &srem_perceive::GeometricDetector::default(),
        &view,
        workspace,
    )?)
}

/// Settles `truth` in the simulator, renders the top-down heightmap, perceives it, and matches
/// each perceived object to the true object under it.
pub fn perceive_rendered(truth: &Scene) -> Result<Perceived, Error> {
    let mut sim = Simulator::new(truth, &SimConfig::default(), &srem_robot::HOME_JOINTS)?;
    sim.settle();
    let scene = perceive_top(&sim, &truth.workspace)?;
    let true_ids = scene
        .objects
        .iter()
        .map(|p| {
            truth
                .objects
                .iter()
                .map(|t| (t, p.footprint().iou(&t.footprint())))
                .filter(|(_, overlap)| *overlap >= MATCH_IOU)
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(t, _)| t.id.clone())
        })
        .collect();
    Ok(Perceived { scene, true_ids })
}

impl Perceived {
    /// The perceived scene with each matched object renamed to its true id.
    pub fn with_true_ids(&self) -> Scene {
        self.to_true_ids(&self.scene)
    }

    /// A scene of the perceived objects (in the perceived scene's order, such as the plan's goal
    /// layout) with each matched object renamed to its true id.
    pub fn to_true_ids(&self, perceived: &Scene) -> Scene {
        let mut scene = perceived.clone();
        for (o, id) in scene.objects.iter_mut().zip(&self.true_ids) {
            if let Some(id) = id {
                o.id.clone_from(id);
            }
        }
        scene
    }

    /// `actions` planned on the perceived scene, with true ids; an action on an object that
    /// matches none is an error naming it.
    pub fn true_actions(&self, actions: &[PickPlace]) -> Result<Vec<PickPlace>, Error> {
        actions
            .iter()
            .map(|a| {
                let k = self
                    .scene
                    .index_of(&a.pick)
                    .ok_or_else(|| Error::NotPerceived { id: a.pick.clone() })?;
                let id = self.true_ids[k]
                    .clone()
                    .ok_or_else(|| Error::Unmatched { id: a.pick.clone() })?;
                Ok(PickPlace { pick: id, ..a.clone() })
            })
            .collect()
    }
}
