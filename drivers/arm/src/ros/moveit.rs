//! MoveIt 2's services through rosbridge: `/compute_ik`, `/compute_cartesian_path` and
//! `/compute_fk`, as [`msgs`](super::msgs)' requests (only the fields Humble and Jazzy share:
//! rosbridge refuses fields a distro lacks), each answer's error code read and named.

use std::time::Duration;

use nalgebra::Isometry3;
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::Value;

use super::adapter::Adapter;
use super::bridge::Bridge;
use super::msgs::{
    self, GetCartesianPathRequest, GetCartesianPathResponse, GetPositionFKRequest, GetPositionFKResponse,
    GetPositionIKRequest, GetPositionIKResponse, Header, JointState, MoveItErrorCodes, Pose, PoseStamped,
    PositionIKRequest, RobotState, names,
};
use super::steps::{CARTESIAN_MAX_STEP_M, JUMP_THRESHOLD, MoveIt};
use crate::error::{ArmError, Context as _, Result};

/// How long MoveIt's IK solver may try per waypoint.
const IK_TIMEOUT_S: f64 = 0.2;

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

    async fn call<Req: Serialize, Resp: DeserializeOwned>(&self, service: &str, request: &Req) -> Result<Resp> {
        let values = self
            .bridge
            .call_service(service, msgs_value(request)?, self.timeout)
            .await?;
        serde_json::from_value(values).map_err(|error| ArmError::Json {
            context: format!("{service}'s answer"),
            error,
        })
    }
}

fn msgs_value(request: &impl Serialize) -> Result<Value> {
    serde_json::to_value(request).map_err(|error| ArmError::Json {
        context: "encoding a request".into(),
        error,
    })
}

fn robot_state(adapter: &Adapter, joints: &[f64]) -> RobotState {
    RobotState {
        joint_state: JointState::positions(&adapter.joint_names, joints),
        is_diff: false,
    }
}

/// `/compute_ik`'s request: the tip link at `pose`, seeded with `seed`, collisions avoided.
pub fn ik_request(adapter: &Adapter, pose: &Isometry3<f64>, seed: &[f64]) -> Result<GetPositionIKRequest> {
    Ok(GetPositionIKRequest {
        ik_request: PositionIKRequest {
            group_name: adapter.group.clone(),
            robot_state: robot_state(adapter, seed),
            avoid_collisions: true,
            ik_link_name: adapter.tip_link.clone(),
            pose_stamped: PoseStamped {
                header: Header::frame(&adapter.planning_frame),
                pose: Pose::from_isometry(pose),
            },
            timeout: msgs::Duration::from_secs_f64(IK_TIMEOUT_S)?,
        },
    })
}

/// `/compute_cartesian_path`'s request: one straight segment from `start` to `pose`.
pub fn cartesian_request(adapter: &Adapter, start: &[f64], pose: &Isometry3<f64>) -> GetCartesianPathRequest {
    GetCartesianPathRequest {
        header: Header::frame(&adapter.planning_frame),
        start_state: robot_state(adapter, start),
        group_name: adapter.group.clone(),
        link_name: adapter.tip_link.clone(),
        waypoints: vec![Pose::from_isometry(pose)],
        max_step: CARTESIAN_MAX_STEP_M,
        jump_threshold: JUMP_THRESHOLD,
        avoid_collisions: true,
    }
}

/// `/compute_fk`'s request for the tip link.
pub fn fk_request(adapter: &Adapter, joints: &[f64]) -> GetPositionFKRequest {
    GetPositionFKRequest {
        header: Header::frame(&adapter.planning_frame),
        fk_link_names: vec![adapter.tip_link.clone()],
        robot_state: robot_state(adapter, joints),
    }
}

fn succeeded(code: &MoveItErrorCodes, service: &str) -> Result<()> {
    if !code.is_success() {
        return Err(ArmError::MoveIt {
            service: service.to_string(),
            problem: code.describe(),
        });
    }
    Ok(())
}

impl MoveIt for BridgeMoveIt {
    async fn ik(&mut self, pose: &Isometry3<f64>, seed: &[f64]) -> Result<Vec<f64>> {
        let request = ik_request(&self.adapter, pose, seed)?;
        let answer: GetPositionIKResponse = self.call(names::COMPUTE_IK, &request).await?;
        succeeded(&answer.error_code, names::COMPUTE_IK)?;
        answer
            .solution
            .joint_state
            .positions_for(&self.adapter.joint_names)
            .context("/compute_ik's solution")
    }

    async fn cartesian(&mut self, start: &[f64], pose: &Isometry3<f64>) -> Result<(Vec<Vec<f64>>, f64)> {
        let request = cartesian_request(&self.adapter, start, pose);
        let answer: GetCartesianPathResponse = self.call(names::COMPUTE_CARTESIAN_PATH, &request).await?;
        succeeded(&answer.error_code, names::COMPUTE_CARTESIAN_PATH)?;
        let traj = &answer.solution.joint_trajectory;
        let points = traj
            .points
            .iter()
            .map(|p| {
                JointState {
                    name: traj.joint_names.clone(),
                    position: p.positions.clone(),
                    ..JointState::default()
                }
                .positions_for(&self.adapter.joint_names)
            })
            .collect::<Result<Vec<_>>>()
            .context("the Cartesian path's points")?;
        if !points.iter().flatten().all(|v| v.is_finite()) {
            return Err(ArmError::message(
                "the Cartesian path has a position that is not a finite number",
            ));
        }
        Ok((points, answer.fraction))
    }

    async fn fk(&mut self, joints: &[f64]) -> Result<Isometry3<f64>> {
        let request = fk_request(&self.adapter, joints);
        let answer: GetPositionFKResponse = self.call(names::COMPUTE_FK, &request).await?;
        succeeded(&answer.error_code, names::COMPUTE_FK)?;
        let pose = answer
            .pose_stamped
            .first()
            .ok_or_else(|| ArmError::message("/compute_fk answered no pose"))?;
        pose.pose.to_isometry().context("/compute_fk's pose")
    }
}
