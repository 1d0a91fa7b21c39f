//! The tab's executions: its last plan carried out in the simulator, and the recording of one.

use std::sync::Arc;

use super::{Generation, Session, TellPlace, get, job_reply, set};
use crate::serve::execution;
use crate::serve::execution::ExecuteSettings;
use crate::serve::jobs::JobKind;
use crate::serve::protocol::ServerMsg;

impl Session {
    /// Executes the tab's last plan of its scene; `plan_id`, when given, must name it.
    pub(super) async fn execute(&self, id: u64, settings: ExecuteSettings, plan_id: Option<u64>) {
        let generation = Generation::next(&self.execute_generation);
        if let Err(err) = settings.validate() {
            return self.send_error(id, &err).await;
        }
        // Only a plan of the scene the tab holds now (a plan that ended as the scene changed is not).
        let Some(planned) = get(&self.last_plan).filter(|p| Arc::ptr_eq(&p.scene, &self.scene)) else {
            return self
                .reply_error(
                    Some(id),
                    "input",
                    "there is no plan of this scene to execute: plan an instruction first",
                )
                .await;
        };
        if let Some(asked) = plan_id.filter(|&asked| asked != planned.plan_id) {
            let message = format!(
                "plan_id: {asked} is not the plan this tab holds for its scene (that is plan {}): plan again, then execute",
                planned.plan_id
            );
            return self.reply_error(Some(id), "input", message).await;
        }
        let (library, tx, last_execution) = (self.state.library(), self.tx.clone(), self.last_execution.clone());
        self.spawn_job(id, generation, JobKind::Execution, TellPlace::No, move |stale| {
            let result = execution::run(id, &planned, &library, settings, &tx, stale);
            job_reply(id, result, |(message, done)| {
                if !stale() {
                    set(&last_execution, Some(Arc::new(done)));
                }
                message
            })
        });
    }

    pub(super) async fn record_execution(&self, id: u64) {
        let Some(done) = get(&self.last_execution) else {
            return self
                .reply_error(
                    Some(id),
                    "input",
                    "there is no execution of this scene to record: execute a plan first",
                )
                .await;
        };
        let library = self.state.library();
        let generation = Generation::next(&self.record_generation);
        self.spawn_job(id, generation, JobKind::Recording, TellPlace::No, move |_| {
            let result = execution::recording(&done, &library).map(Some);
            job_reply(id, result, |bytes| ServerMsg::Recording {
                id,
                file_name: "execution.rrd".to_string(),
                rrd_base64: crate::files::base64(&bytes),
            })
        });
    }
}
