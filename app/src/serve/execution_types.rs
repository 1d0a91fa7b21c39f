//! The plain data of executions that the WebSocket protocol carries: the settings a page may send,
//! the arm's link capsules, what the 3D view draws of the robot, and a term judged on the executed
//! scene.

use serde::{Deserialize, Serialize};
use srem_execute::{ClosedLoop, Loop};
use srem_sim::DT_S;

/// Frames a wall second, at most, whatever the speed.
pub const FRAMES_PER_WALL_S: f64 = 30.0;
/// Slowest and fastest replay speed (simulated seconds per wall second).
pub const SPEED_RANGE: [f64; 2] = [0.25, 8.0];
/// Done-IoU the closed loop may be given.
pub const DONE_IOU_RANGE: [f64; 2] = [0.1, 0.95];
/// Most retry rounds after the first: the paper's loop.
pub const MAX_RETRY_ROUNDS: u32 = ClosedLoop::PAPER.max_retry_rounds;

/// How to execute: the loop, the speed frames are paced to, and the closed loop's settings, all
/// at the top level of the message (`{loop, speed, done_iou, max_retry_rounds}`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExecuteSettings {
    /// `open` or `closed`.
    #[serde(rename = "loop")]
    pub loop_kind: Loop,
    /// Simulated seconds per wall second, 0.25 to 8.
    pub speed: f64,
    /// The closed loop's done IoU (0.1 to 0.95) and retry rounds (0 to 2); kept, sent back and
    /// checked with an open loop too.
    #[serde(flatten)]
    pub closed_loop: ClosedLoop,
}

impl Default for ExecuteSettings {
    fn default() -> Self {
        ExecuteSettings {
            loop_kind: Loop::Open,
            speed: 1.0,
            closed_loop: ClosedLoop::PAPER,
        }
    }
}

impl ExecuteSettings {
    /// Why the settings cannot run, naming the field.
    pub fn validate(&self) -> anyhow::Result<()> {
        let within = |v: f64, [lo, hi]: [f64; 2]| v.is_finite() && (lo..=hi).contains(&v);
        anyhow::ensure!(
            within(self.speed, SPEED_RANGE),
            "settings.speed: {} is not a speed from {} to {}",
            self.speed,
            SPEED_RANGE[0],
            SPEED_RANGE[1]
        );
        let ClosedLoop {
            done_iou,
            max_retry_rounds,
        } = self.closed_loop;
        anyhow::ensure!(
            within(done_iou, DONE_IOU_RANGE),
            "settings.done_iou: {done_iou} is not an IoU from {} to {}",
            DONE_IOU_RANGE[0],
            DONE_IOU_RANGE[1]
        );
        anyhow::ensure!(
            max_retry_rounds <= MAX_RETRY_ROUNDS,
            "settings.max_retry_rounds: {max_retry_rounds} is more than {MAX_RETRY_ROUNDS}"
        );
        Ok(())
    }

    /// Physics steps between two frames: `speed / 30` simulated seconds.
    pub fn frame_every_n_steps(&self) -> u64 {
        ((self.speed / FRAMES_PER_WALL_S / DT_S).round() as u64).max(1)
    }
}

/// One of the arm's link volumes: a capsule, world metres.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinkCapsule {
    /// `base`, `shoulder`, `upper_arm`, `elbow`, `forearm`, `wrist_1`, `wrist_2`, `wrist_3`, `tool`.
    pub name: &'static str,
    /// One end of the axis.
    pub a_m: [f64; 3],
    /// The other end.
    pub b_m: [f64; 3],
    /// Radius.
    pub radius_m: f64,
}

/// The arm's link volumes at `joints` (the robot model's forward kinematics).
pub fn links_at(joints: &srem_robot::Joints) -> Vec<LinkCapsule> {
    srem_robot::link_capsules(joints)
        .into_iter()
        .map(|c| LinkCapsule {
            name: c.name,
            a_m: [c.a_m.x, c.a_m.y, c.a_m.z],
            b_m: [c.b_m.x, c.b_m.y, c.b_m.z],
            radius_m: c.radius_m,
        })
        .collect()
}

/// What the 3D view draws of the robot before any execution.
#[derive(Debug, Clone, Serialize)]
pub struct RobotInfo {
    /// The UR5e's link volumes at Ravens' home pose.
    pub home_links: Vec<LinkCapsule>,
    /// The joints of the home pose, radians.
    pub home_joints: [f64; 6],
    /// The box every commanded tool point lies in.
    pub safety_box: srem_robot::SafetyBox,
    /// The overhead D415 camera (docs/formats.md's camera file).
    pub camera: srem_perceive::Camera,
}

impl RobotInfo {
    /// The simulated arm of every execution.
    pub fn simulated() -> RobotInfo {
        RobotInfo {
            home_links: links_at(&srem_robot::HOME_JOINTS),
            home_joints: srem_robot::HOME_JOINTS,
            safety_box: srem_robot::SAFETY_BOX,
            camera: srem_sim::CameraView::Top.camera(),
        }
    }
}

/// A term of the plan's goal, judged where the execution left the objects.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExecutedTerm {
    /// The concept.
    pub concept: String,
    /// Whether the concept holds on the executed scene (false when one of its objects left the
    /// table).
    pub holds: bool,
    /// Whether it held on the plan.
    pub held_on_plan: bool,
    /// The term's energy on the executed scene.
    pub energy: f64,
    /// The concept's threshold.
    pub threshold: f64,
    /// The term's objects that are no longer on the table.
    pub off_table: Vec<String>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_settings_keep_their_flat_json_and_refuse_unknown_fields() {
        assert_eq!(
            serde_json::to_string(&ExecuteSettings::default()).unwrap(),
            r#"{"loop":"open","speed":1.0,"done_iou":0.5,"max_retry_rounds":2}"#
        );
        let sent: ExecuteSettings = serde_json::from_str(r#"{"loop":"closed","done_iou":0.7}"#).unwrap();
        let want = ExecuteSettings {
            loop_kind: Loop::Closed,
            closed_loop: ClosedLoop {
                done_iou: 0.7,
                ..ClosedLoop::PAPER
            },
            ..ExecuteSettings::default()
        };
        assert_eq!(sent, want);
        let refused = serde_json::from_str::<ExecuteSettings>(r#"{"speed":2.0,"joints":[0]}"#).unwrap_err();
        assert!(refused.to_string().contains("joints"), "{refused}");
    }
}
