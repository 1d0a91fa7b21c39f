//! The way back home from wherever the tool is (after a Stop or an unfinished run): a straight
//! lift of the tool, turned as it is, up to the home tip's height (none when it is already as
//! high), then the joint move home; one [`ValidatedPlan`] through the same validator as every plan.
//! It picks and places nothing, so its plan has no actions; its steps all belong to no action.

use nalgebra::Isometry3;

use crate::error::ValidationError;
use crate::ik::inverse_kinematics;
use crate::kinematics::{HOME_JOINTS, tip_matrix};
use crate::limits::SAFETY_BOX;
use crate::motion::{MotionPlan, Phase, Step, StepKind};
use crate::planner::{BOX_MARGIN_M, MotionSettings, joint_move};
use crate::validate::{ValidatedPlan, check_steps, validate};

/// Why [`move_home_motion`] gave no motion.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HomeError {
    /// The tool pose has no inverse kinematics solution inside the joint limits.
    #[error("the tool at ({x_m:.3}, {y_m:.3}, {z_m:.3}) m has no joint solution within the limits: {why}")]
    NoJoints {
        /// Where the tool is, world metres.
        x_m: f64,
        /// Where the tool is, world metres.
        y_m: f64,
        /// Where the tool is, world metres.
        z_m: f64,
        /// The solver's reason.
        why: String,
    },
    /// No joint move from the lifted tool reaches home inside the safety box.
    #[error("no joint move from the lifted tool to home stays inside the safety box")]
    NoJointMove,
    /// The validator refused the motion (the tool outside the safety box, a joint too fast, …).
    #[error(transparent)]
    Invalid(#[from] ValidationError),
}

/// The validated way home for a tool whose tip is at `tip_in_world` (world = table frame): the
/// arm's joints are the inverse kinematics solution nearest [`HOME_JOINTS`]; the tip is lifted
/// straight up to the home tip's height when it is lower, then a joint move takes the arm home.
/// The default [`MotionSettings`] give the speeds.
pub fn move_home_motion(tip_in_world: &Isometry3<f64>) -> Result<ValidatedPlan, HomeError> {
    let s = MotionSettings::default();
    let p = tip_in_world.translation.vector;
    let start = inverse_kinematics(tip_in_world, &HOME_JOINTS).map_err(|e| HomeError::NoJoints {
        x_m: p.x,
        y_m: p.y,
        z_m: p.z,
        why: e.to_string(),
    })?;
    let home_z_m = tip_matrix(&HOME_JOINTS)
        .translation
        .z
        .min(SAFETY_BOX.max_m[2] - BOX_MARGIN_M);
    let mut steps = Vec::new();
    let mut lifted = start;
    if p.z < home_z_m {
        let lift = Step {
            action_idx: None,
            phase: Phase::Retreat,
            kind: StepKind::Straight {
                to_tip_m: [p.x, p.y, home_z_m],
                speed_m_s: s.straight_speed_m_s,
                accel_m_s2: s.straight_accel_m_s2,
                stops_on_contact: false,
            },
        };
        let checked = check_steps(&start, &[lift], 0)?;
        lifted = checked.last().map_or(start, |c| c.end_joints());
        steps.push(lift);
    }
    let lower_z_m = tip_matrix(&lifted).translation.z.min(home_z_m);
    steps.extend(joint_move(None, Phase::Home, &lifted, &HOME_JOINTS, &s, lower_z_m).ok_or(HomeError::NoJointMove)?);
    Ok(validate(&MotionPlan {
        start_joints: start,
        steps,
        actions: Vec::new(),
    })?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{ToolPose, forward_kinematics};
    use crate::validate::ValidatedStep;
    use nalgebra::Point3;

    fn tip(x: f64, y: f64, z: f64, yaw: f64) -> Isometry3<f64> {
        ToolPose {
            tip_m: Point3::new(x, y, z),
            yaw_rad: yaw,
        }
        .to_isometry()
    }

    fn end_tip(step: &ValidatedStep) -> [f64; 3] {
        forward_kinematics(&step.end_joints())
            .tip_in_world
            .translation
            .vector
            .into()
    }

    #[test]
    fn a_low_tool_is_lifted_straight_then_taken_home_by_a_joint_move() {
        let home_z = tip_matrix(&HOME_JOINTS).translation.z;
        let plan = move_home_motion(&tip(0.55, 0.2, 0.08, 0.4)).expect("a way home");
        assert!(plan.actions().is_empty(), "it moves no object");
        let steps = plan.steps();
        assert!(steps.len() >= 2);
        assert_eq!(steps[0].phase(), Phase::Retreat);
        let lifted = end_tip(&steps[0]);
        assert!(
            (lifted[0] - 0.55).abs() < 1e-6 && (lifted[1] - 0.2).abs() < 1e-6,
            "straight up: {lifted:?}"
        );
        assert!(
            (lifted[2] - home_z).abs() < 1e-6,
            "to the home height {home_z}: {lifted:?}"
        );
        let last = steps.last().expect("steps");
        assert_eq!(last.phase(), Phase::Home);
        assert!(
            last.end_joints()
                .iter()
                .zip(&HOME_JOINTS)
                .all(|(a, b)| (a - b).abs() < 1e-9)
        );
        assert!(steps.iter().all(|s| s.action_idx().is_none() && s.suction().is_none()));
    }

    #[test]
    fn a_tool_above_the_home_height_goes_home_without_a_lift() {
        let home_z = tip_matrix(&HOME_JOINTS).translation.z;
        let plan = move_home_motion(&tip(0.45, -0.1, home_z + 0.02, -1.2)).expect("a way home");
        assert!(plan.steps().iter().all(|s| s.phase() == Phase::Home));
    }

    #[test]
    fn a_tool_out_of_reach_or_outside_the_box_is_refused() {
        assert!(matches!(
            move_home_motion(&tip(3.0, 0.0, 0.1, 0.0)),
            Err(HomeError::NoJoints { .. })
        ));
        // Below the table: inside reach, outside the safety box.
        assert!(move_home_motion(&tip(0.5, 0.0, -0.2, 0.0)).is_err());
    }
}
