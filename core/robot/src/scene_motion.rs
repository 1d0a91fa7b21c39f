//! The one chain from a scene's ordered pick-and-places to the motion an executor may run:
//! actions → [`pick_place_requests`] → [`plan_pick_places`] → [`validate`]. The simulator, the
//! closed loop, the server and both real-arm backends all go through [`motion_for`].

use srem_plan::{PickPlace, Scene};
use thiserror::Error;

use crate::error::ValidationError;
use crate::grip::pick_place_requests;
use crate::kinematics::Joints;
use crate::planner::{MotionSettings, PlanError, plan_pick_places};
use crate::validate::{ValidatedPlan, validate};

/// Why [`motion_for`] gave no motion.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MotionError {
    /// An action picks an object the scene does not have.
    #[error("action picks {id:?}, which is not in the scene")]
    UnknownObject {
        /// The id the action names.
        id: String,
    },
    /// The robot model could not plan the requests.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The validator refused the planned motion.
    #[error(transparent)]
    Invalid(#[from] ValidationError),
}

/// The validated motion, from `start` joints with the default [`MotionSettings`] (UR's speeds),
/// for `actions` on `scene` in order: each object taken from where the earlier actions left it
/// and gripped at its [`crate::grip_point`]. An action that picks an object the scene does not
/// have is refused, not skipped.
pub fn motion_for(scene: &Scene, actions: &[PickPlace], start: &Joints) -> Result<ValidatedPlan, MotionError> {
    if let Some(a) = actions.iter().find(|a| scene.index_of(&a.pick).is_none()) {
        return Err(MotionError::UnknownObject { id: a.pick.clone() });
    }
    let requests = pick_place_requests(scene, actions);
    let motion = plan_pick_places(start, &requests, &MotionSettings::default())?;
    Ok(validate(&motion)?)
}
