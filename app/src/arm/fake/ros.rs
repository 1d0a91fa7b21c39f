//! TEMPORARY stub for type-checking; replaced by the helper's fake.
#![allow(missing_docs, unreachable_pub, clippy::unused_async)]
use crate::arm::ros::adapter::AdapterKind;
use std::net::IpAddr;
use std::time::Duration;
pub struct FakeRosConfig {
    pub host: IpAddr,
    pub port: u16,
    pub adapter: AdapterKind,
    pub scene: srem_core::Scene,
    pub base_from_table: nalgebra::Isometry3<f64>,
    pub reach_m: f64,
    pub start_joints: Vec<f64>,
    pub time_scale: f64,
    pub joint_state_period: Duration,
}
impl FakeRosConfig {
    pub fn loopback(_a: AdapterKind, _s: srem_core::Scene, _b: nalgebra::Isometry3<f64>) -> Self {
        todo!()
    }
}
#[derive(Default)]
pub struct RosFaults {
    pub execute_aborts: bool,
    pub execute_never_answers: bool,
    pub reject_goals: bool,
    pub stale_joint_states: bool,
    pub old_bridge: bool,
    pub cartesian_fraction: Option<f64>,
    pub status_fault: bool,
    pub abort_after_s: Option<f64>,
}
pub struct FakeRos {
    pub port: u16,
}
impl FakeRos {
    pub async fn start(_c: FakeRosConfig) -> anyhow::Result<FakeRos> {
        todo!()
    }
    pub fn set_faults(&self, _f: impl FnOnce(&mut RosFaults)) {}
    pub fn freedrive(&self, _p: Option<[f64; 3]>) {}
    pub fn scene(&self) -> srem_core::Scene {
        todo!()
    }
    pub fn received(&self) -> Vec<serde_json::Value> {
        todo!()
    }
    pub fn executed(&self) -> Vec<serde_json::Value> {
        todo!()
    }
}
