//! The tool's moves of a validated plan in the table frame, grouped by action, shared by every
//! backend: the end of every step as a tip pose, a joint move as one straight segment between its
//! two validated ends (the safety box is convex, so the segment stays inside), a guarded descent
//! ending at the expected contact minus the press (a point of the validated segment: a real arm
//! has no contact stop), the way home as one move, and the suction switches between.

use nalgebra::Isometry3;
use srem_robot::{Phase, StepKind, ValidatedPlan, forward_kinematics};

/// How fast a move may go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pace {
    /// Between above-pick and above-place, and home.
    Travel,
    /// Vertical approaches, descents, lifts and retreats.
    Approach,
}

/// One move of the tool, or a switch of the gripper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ToolMove {
    /// A straight move of the tip to a pose in the table frame.
    To {
        /// The tip's target, table frame.
        tip_in_table: Isometry3<f64>,
        /// Its speed class.
        pace: Pace,
        /// What it is for.
        phase: Phase,
    },
    /// The gripper (suction) on or off.
    Grip {
        /// On or off.
        on: bool,
    },
}

/// The moves of one pick-and-place (`action_idx`), or of the way home (`None`).
#[derive(Debug, Clone, PartialEq)]
pub struct ToolGroup {
    /// The action carried out, if any.
    pub action_idx: Option<usize>,
    /// The moves, in order.
    pub moves: Vec<ToolMove>,
}

/// The tool's moves of `plan`; `approach_gap_m` is the planner's gap between the end of a straight
/// approach and the expected contact, `press_m` how far below the contact a descent ends.
pub fn tool_groups(plan: &ValidatedPlan, approach_gap_m: f64, press_m: f64) -> Vec<ToolGroup> {
    let mut groups: Vec<ToolGroup> = Vec::new();
    let mut previous_end_z = f64::NAN;
    for step in plan.steps() {
        if groups.last().is_none_or(|g| g.action_idx != step.action_idx()) {
            groups.push(ToolGroup {
                action_idx: step.action_idx(),
                moves: Vec::new(),
            });
        }
        let Some(group) = groups.last_mut() else {
            continue;
        };
        let end = forward_kinematics(&step.end_joints()).tip_in_world;
        let mut target = end;
        let pace = match step.kind() {
            StepKind::Suction { on } => {
                group.moves.push(ToolMove::Grip { on: *on });
                continue;
            }
            StepKind::Joint { .. } => Pace::Travel,
            StepKind::Straight { stops_on_contact, .. } => {
                if *stops_on_contact {
                    let contact_z = previous_end_z - approach_gap_m;
                    target.translation.z = end.translation.z.max(contact_z - press_m);
                }
                Pace::Approach
            }
        };
        previous_end_z = end.translation.z;
        let phase = step.phase();
        // The way home is one move (the vias of its joint moves are dropped).
        if phase == Phase::Home
            && let Some(ToolMove::To { phase: Phase::Home, .. }) = group.moves.last()
        {
            group.moves.pop();
        }
        group.moves.push(ToolMove::To {
            tip_in_table: target,
            pace,
            phase,
        });
    }
    groups
}
