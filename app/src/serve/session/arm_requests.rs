//! The tab's requests of the arm every tab shares: status, preview, arming, running, stopping,
//! calibration; any change of the plan or the scene disarms.

use std::sync::Arc;

use super::{ArmAsk, Session, error_body, get};
use crate::serve::protocol::{ErrorBody, ServerMsg};

impl Session {
    /// Runs `work` on the arm (when the server has one) as a task of its own, so that a run in
    /// progress never holds up this tab's other requests (Stop above all); sends what it returns.
    pub(super) fn arm_job<F>(&self, work: impl FnOnce(Arc<crate::serve::arm::ArmHub>, String) -> F)
    where
        F: std::future::Future<Output = Option<ServerMsg>> + Send + 'static,
    {
        let Some(hub) = self.state.config.arm.clone() else {
            return;
        };
        let tx = self.tx.clone();
        let job = work(hub, self.client.clone());
        tokio::spawn(async move {
            if let Some(message) = job.await {
                tx.send(message).await.ok();
            }
        });
    }

    /// A request to the arm; `error` when the server has none.
    pub(super) fn arm_request(&self, id: u64, ask: ArmAsk) {
        if self.state.config.arm.is_none() {
            let tx = self.tx.clone();
            tokio::spawn(async move {
                let error = ErrorBody {
                    kind: "input".into(),
                    message: "this server drives no arm; start it with --arm arm.toml (or --arm fake)".into(),
                    span: None,
                    suggestions: Vec::new(),
                    human: None,
                };
                tx.send(ServerMsg::Error { id: Some(id), error }).await.ok();
            });
            return;
        }
        self.arm_job(move |hub, client| async move {
            let result = match ask {
                ArmAsk::Status(digest) => Ok(ServerMsg::ArmState {
                    id,
                    checks: hub.checks(digest.as_deref()).await,
                    status: hub.status().borrow().clone(),
                }),
                ArmAsk::Enable {
                    digest,
                    cell_clear,
                    run_all,
                } => hub
                    .enable(&client, &digest, cell_clear, run_all)
                    .await
                    .map(|token| ServerMsg::ArmArmed { id, token }),
                ArmAsk::Run { token, all } => hub.run(&client, &token, all).await.and_then(|(report, scene)| {
                    let scene = scene.map(|s| serde_json::to_value(&s)).transpose()?;
                    Ok(ServerMsg::ArmRan { id, report, scene })
                }),
                ArmAsk::Stop => hub.stop().await.map(|()| ServerMsg::ArmStopped { id }),
                ArmAsk::Calibration => Ok(ServerMsg::ArmCalibration {
                    id,
                    session: hub.calibration().await,
                    saved: None,
                }),
                ArmAsk::Touch(index) => hub.touch(index).await.map(|session| ServerMsg::ArmCalibration {
                    id,
                    session,
                    saved: None,
                }),
                ArmAsk::SaveCalibration => {
                    hub.save_calibration()
                        .await
                        .map(|(session, saved)| ServerMsg::ArmCalibration {
                            id,
                            session,
                            saved: Some(saved),
                        })
                }
                ArmAsk::FakeJog(index) => hub.fake_jog(index).await.map(|session| ServerMsg::ArmCalibration {
                    id,
                    session,
                    saved: None,
                }),
                ArmAsk::Disarm => {
                    hub.disarm_for(&client, "the page disarmed").await;
                    Ok(ServerMsg::ArmState {
                        id,
                        checks: Vec::new(),
                        status: hub.status().borrow().clone(),
                    })
                }
            };
            Some(result.unwrap_or_else(|err| ServerMsg::Error {
                id: Some(id),
                error: error_body(&err),
            }))
        });
    }

    /// Previews this tab's last plan of its current scene on the arm.
    pub(super) async fn arm_preview(&self, id: u64) {
        if self.state.config.arm.is_none() {
            return self.arm_request(id, ArmAsk::Status(None));
        }
        let Some(planned) = get(&self.last_plan).filter(|p| Arc::ptr_eq(&p.scene, &self.scene)) else {
            return self
                .reply_error(
                    Some(id),
                    "input",
                    "there is no plan of this scene to preview: plan an instruction first",
                )
                .await;
        };
        let (epoch, asked_at) = (
            self.arm_epoch.clone(),
            self.arm_epoch.load(std::sync::atomic::Ordering::SeqCst),
        );
        self.arm_job(move |hub, client| async move {
            let preview = hub
                .preview(&client, &planned.scene, &planned.planned.plan.actions)
                .await;
            // The tab's plan or scene changed while this preview was made: it is of a plan the
            // page no longer shows, so it goes too.
            if epoch.load(std::sync::atomic::Ordering::SeqCst) != asked_at {
                hub.invalidate_for(&client, "the plan or scene changed while it was previewed")
                    .await;
                return Some(preview_reply(
                    id,
                    Err(anyhow::anyhow!(
                        "the plan or scene changed while it was previewed: preview again"
                    )),
                ));
            }
            Some(preview_reply(id, preview))
        });
    }

    /// Previews the way home from where the arm is, for this tab (its scene only tells a backend
    /// what is on the table; the way home moves no object).
    pub(super) fn arm_home(&self, id: u64) {
        if self.state.config.arm.is_none() {
            return self.arm_request(id, ArmAsk::Status(None));
        }
        let scene = self.scene.clone();
        self.arm_job(
            move |hub, client| async move { Some(preview_reply(id, hub.preview_home(&client, &scene).await)) },
        );
    }

    /// This tab's arm preview and token are void (its scene or plan changed).
    pub(super) fn arm_invalidate(&self, why: &'static str) {
        // Recorded now, so every later request of this tab finds it applied; applied soon.
        self.arm_epoch.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        if let Some(hub) = &self.state.config.arm {
            hub.invalidate_soon(&self.client, why);
        }
        self.arm_job(move |hub, _| async move {
            hub.apply_invalidations().await;
            None
        });
    }
}

/// The answer to a preview request (of a plan or of the way home): the preview, or the error.
fn preview_reply(id: u64, preview: anyhow::Result<srem_arm::driver::Preview<srem_arm::driver::StepView>>) -> ServerMsg {
    match preview {
        Ok(preview) => ServerMsg::ArmPreview {
            id,
            preview: Box::new(preview),
        },
        Err(err) => ServerMsg::Error {
            id: Some(id),
            error: error_body(&err),
        },
    }
}
