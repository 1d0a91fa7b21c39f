//! MoveIt 2's services through rosbridge: `/compute_ik`, `/compute_cartesian_path` and
//! `/compute_fk`, with only the request fields Humble and Jazzy share (rosbridge refuses fields a
//! distro lacks), each answer's error code read and named.

use std::time::Duration;

use anyhow::{Context as _, bail};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use serde_json::{Value, json};

use super::adapter::Adapter;
use super::backend::ordered_positions;
use super::bridge::Bridge;
use super::steps::{CARTESIAN_MAX_STEP_M, JUMP_THRESHOLD, MoveIt, pose_json};

/// MoveIt behind a bridge, for one adapter's group and tip link.
pub struct BridgeMoveIt {
    bridge: Bridge,
    adapter: Adapter,
    timeout: Duration,
}

impl BridgeMoveIt {
    /// MoveIt through `bridge`; each call waits at most `timeout`.
    pub fn new(bridge: Bridge, adapter: Adapter, timeout: Duration) -> BridgeMoveIt {
        BridgeMoveIt {
            bridge,
            adapter,
            timeout,
        }
    }
}

/// A `moveit_msgs/RobotState` of joints.
pub fn robot_state_json(adapter: &Adapter, joints: &[f64]) -> Value {
    json!({"joint_state": {"name": adapter.joint_names, "position": joints}})
}

/// `/compute_ik`'s request.
pub fn ik_request(adapter: &Adapter, pose: &Isometry3<f64>, seed: &[f64]) -> Value {
    json!({"ik_request": {
        "group_name": adapter.group,
        "robot_state": robot_state_json(adapter, seed),
        "avoid_collisions": true,
        "ik_link_name": adapter.tip_link,
        "pose_stamped": {"header": {"frame_id": adapter.planning_frame}, "pose": pose_json(pose)},
        "timeout": {"sec": 0, "nanosec": 200_000_000},
    }})
}

/// `/compute_cartesian_path`'s request: one straight segment from `start` to `pose`.
pub fn cartesian_request(adapter: &Adapter, start: &[f64], pose: &Isometry3<f64>) -> Value {
    json!({
        "header": {"frame_id": adapter.planning_frame},
        "start_state": robot_state_json(adapter, start),
        "group_name": adapter.group,
        "link_name": adapter.tip_link,
        "waypoints": [pose_json(pose)],
        "max_step": CARTESIAN_MAX_STEP_M,
        "jump_threshold": JUMP_THRESHOLD,
        "avoid_collisions": true,
    })
}

/// `/compute_fk`'s request for the tip link.
pub fn fk_request(adapter: &Adapter, joints: &[f64]) -> Value {
    json!({
        "header": {"frame_id": adapter.planning_frame},
        "fk_link_names": [adapter.tip_link],
        "robot_state": robot_state_json(adapter, joints),
    })
}

fn error_code(values: &Value, service: &str) -> anyhow::Result<()> {
    let code = values["error_code"]["val"]
        .as_i64()
        .with_context(|| format!("{service} answered without an error code: {values}"))?;
    if code != 1 {
        bail!(
            "{service}: {}",
            super::msgs::MoveItErrorCodes { val: code as i32 }.describe()
        );
    }
    Ok(())
}

/// A pose from ROS JSON.
pub fn pose_from_json(p: &Value) -> anyhow::Result<Isometry3<f64>> {
    let f = |v: &Value, k: &str| -> anyhow::Result<f64> {
        v[k].as_f64()
            .filter(|x| x.is_finite())
            .with_context(|| format!("a pose without a finite {k}: {v}"))
    };
    let (t, q) = (&p["position"], &p["orientation"]);
    let rotation = UnitQuaternion::from_quaternion(Quaternion::new(f(q, "w")?, f(q, "x")?, f(q, "y")?, f(q, "z")?));
    Ok(Isometry3::from_parts(
        Translation3::new(f(t, "x")?, f(t, "y")?, f(t, "z")?),
        rotation,
    ))
}

impl MoveIt for BridgeMoveIt {
    async fn ik(&mut self, pose: &Isometry3<f64>, seed: &[f64]) -> anyhow::Result<Vec<f64>> {
        let values = self
            .bridge
            .call_service("/compute_ik", ik_request(&self.adapter, pose, seed), self.timeout)
            .await?;
        error_code(&values, "/compute_ik")?;
        ordered_positions(&values["solution"]["joint_state"], &self.adapter.joint_names)
            .with_context(|| "/compute_ik's solution does not name every joint of the group")
    }

    async fn cartesian(&mut self, start: &[f64], pose: &Isometry3<f64>) -> anyhow::Result<(Vec<Vec<f64>>, f64)> {
        let values = self
            .bridge
            .call_service(
                "/compute_cartesian_path",
                cartesian_request(&self.adapter, start, pose),
                self.timeout,
            )
            .await?;
        error_code(&values, "/compute_cartesian_path")?;
        let fraction = values["fraction"]
            .as_f64()
            .context("/compute_cartesian_path answered without a fraction")?;
        let traj = &values["solution"]["joint_trajectory"];
        let names: Vec<&str> = traj["joint_names"]
            .as_array()
            .context("a trajectory without joint names")?
            .iter()
            .filter_map(Value::as_str)
            .collect();
        let order: Vec<usize> = self
            .adapter
            .joint_names
            .iter()
            .map(|n| names.iter().position(|m| m == n))
            .collect::<Option<_>>()
            .context("the Cartesian path does not name every joint of the group")?;
        let points = traj["points"]
            .as_array()
            .context("a trajectory without points")?
            .iter()
            .map(|p| {
                let pos = p["positions"].as_array()?;
                order
                    .iter()
                    .map(|i| pos.get(*i)?.as_f64().filter(|v| v.is_finite()))
                    .collect::<Option<Vec<f64>>>()
            })
            .collect::<Option<Vec<_>>>()
            .context("a trajectory point without a finite position for every joint")?;
        Ok((points, fraction))
    }

    async fn fk(&mut self, joints: &[f64]) -> anyhow::Result<Isometry3<f64>> {
        let values = self
            .bridge
            .call_service("/compute_fk", fk_request(&self.adapter, joints), self.timeout)
            .await?;
        error_code(&values, "/compute_fk")?;
        pose_from_json(&values["pose_stamped"][0]["pose"]).context("/compute_fk's pose")
    }
}
