//! The tab's scene: set from the page's JSON or a scene file, which makes the last plan stale.

use std::sync::Arc;

use serde_json::Value;
use srem_plan::Scene;

use super::{Session, core_error_body, set};
use crate::serve::limits;
use crate::serve::protocol::ServerMsg;

impl Session {
    pub(super) async fn set_scene(
        &mut self,
        id: u64,
        scene: &Value,
        name: Option<String>,
        instruction: Option<String>,
    ) {
        match Scene::from_value(scene, "") {
            Ok(scene) => match limits::check_scene(&scene) {
                Ok(()) => self.replace_scene(id, scene, name, instruction).await,
                Err(err) => self.send_error(id, &err).await,
            },
            Err(err) => {
                self.send(ServerMsg::Error {
                    id: Some(id),
                    error: core_error_body(&err),
                })
                .await
            }
        }
    }

    pub(super) async fn replace_scene(
        &mut self,
        id: u64,
        scene: Scene,
        name: Option<String>,
        instruction: Option<String>,
    ) {
        self.cancel_jobs();
        // A plan or an execution of the old scene is not one of the new scene; nor is the arm's
        // preview of it, nor a token armed for it.
        set(&self.last_plan, None);
        set(&self.last_execution, None);
        self.arm_invalidate("the scene changed");
        let value = serde_json::to_value(&scene).unwrap_or(Value::Null);
        self.scene = Arc::new(scene);
        self.send(ServerMsg::Scene {
            id,
            scene: value,
            name,
            instruction,
        })
        .await;
    }

    /// `work` on the scenes folder, ready for `off_runtime`.
    pub(super) fn scenes_job<T>(
        &self,
        work: impl FnOnce(&std::path::Path) -> anyhow::Result<T> + Send + 'static,
    ) -> impl FnOnce() -> anyhow::Result<T> + Send + 'static {
        let dir = self.state.config.scenes_dir.clone();
        move || work(&dir)
    }
}
