//! `srem.execute_sim` and `srem.Execution`: a plan carried out on the simulated UR5e, open or closed
//! loop, through `srem_execute::execute_sim` (the plan's actions → one validated motion plan →
//! the simulator); the simulator's frames, on request, as numpy arrays with the arm's link capsules.

use numpy::PyArrayDyn;
use pyo3::prelude::*;
use srem_execute::{ClosedLoop, ExecuteRequest, ExecutionOutput, GoalTerms, Loop, Perception, Watch};

use crate::convert::{array, to_py};
use crate::errors::{Failure, input};
use crate::plan::PyPlan;
use crate::scene::PyScene;
use crate::stop::StopCheck;

/// Simulator frames as arrays: one row per frame, every `frame_every` physics steps of 1/240 s.
#[pyclass(module = "srem", name = "SimFrames", frozen, get_all)]
pub(crate) struct PySimFrames {
    /// Simulated seconds since the start, float64 `[frame]`.
    time_s: Py<PyArrayDyn<f64>>,
    /// The arm's joints, radians, float64 `[frame, 6]`.
    joints: Py<PyArrayDyn<f64>>,
    /// The arm's link capsules (base … tool), world metres, float64 `[frame, link, end, xyz]`.
    links: Py<PyArrayDyn<f64>>,
    /// Each capsule's radius, metres, float64 `[link]`.
    link_radii_m: Py<PyArrayDyn<f64>>,
    /// The capsules' names, in `links` order.
    link_names: Vec<String>,
    /// Object centres, world metres, float64 `[frame, object, xyz]` (scene order).
    positions: Py<PyArrayDyn<f64>>,
    /// Object orientations as unit quaternions, float64 `[frame, object, (x, y, z, w)]`.
    rotations_xyzw: Py<PyArrayDyn<f64>>,
    /// The object held by suction at each frame, or None.
    held: Vec<Option<String>>,
}

/// A plan carried out in the simulator.
#[pyclass(module = "srem", name = "Execution", frozen, get_all)]
pub(crate) struct PyExecution {
    /// "open" or "closed".
    #[pyo3(name = "loop")]
    loop_kind: String,
    /// Rounds of plan-and-execute (1 for an open loop).
    rounds: u32,
    /// One report per action run, retries included.
    actions: Vec<PyActionReport>,
    /// Each action's outcome ("placed", "pick_failed", "dropped", "unreachable", "timeout").
    outcomes: Vec<String>,
    /// What is still on the table at the end.
    final_scene: PyScene,
    /// Every object as the physics left it (dicts: id, position, yaw, tilt_deg, on_table).
    final_objects: Py<PyAny>,
    /// The closed loop's looks (dicts; empty for an open loop).
    checks: Py<PyAny>,
    /// Hash of the final body states.
    state_hash: String,
    /// Simulated time of the whole run, seconds.
    sim_s: f64,
    /// With `frames=True`, the simulator's frames; else None.
    frames: Option<Py<PySimFrames>>,
    /// The whole `execution` object as `srem plan --execute sim --json` prints it (a dict).
    report: Py<PyAny>,
}

#[pymethods]
impl PyExecution {
    fn __repr__(&self) -> String {
        format!("Execution(loop={}, outcomes={:?})", self.loop_kind, self.outcomes)
    }
}

/// How one pick-and-place ended.
#[pyclass(module = "srem", name = "ActionReport", frozen, get_all)]
#[derive(Clone)]
pub(crate) struct PyActionReport {
    /// Position in the run's action list.
    index: usize,
    /// Closed-loop round (1 for an open loop).
    round: u32,
    /// The object picked.
    pick: String,
    /// "placed", "pick_failed", "dropped", "unreachable" or "timeout".
    outcome: String,
    /// Why, when it was not placed.
    reason: Option<String>,
    /// Distance in the table plane from the target to where the object came to rest, metres.
    error_xy_m: f64,
    /// Simulated time of the action, seconds.
    sim_s: f64,
}

fn outcome_name(outcome: srem_sim::Outcome) -> String {
    serde_json::to_value(outcome)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// Carries `plan` out on the simulated UR5e from Ravens' home pose: `loop="open"` runs its actions
/// once, `"closed"` then looks, judges the instruction's terms and re-places what missed (the
/// paper's loop). `frames=True` keeps a frame every `frame_every` physics steps. The GIL is
/// released; Ctrl-C stops the arm where it is and raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (plan, r#loop="open", frames=false, frame_every=8))]
pub(crate) fn execute_sim(
    py: Python<'_>,
    plan: &PyPlan,
    r#loop: &str,
    frames: bool,
    frame_every: u64,
) -> PyResult<PyExecution> {
    let loop_kind: Loop = r#loop.parse().map_err(Failure::from)?;
    if frame_every == 0 {
        return Err(input("frame_every must be at least 1 physics step").into());
    }
    let scene = &*plan.scene;
    let planned = &plan.planned;
    let mut kept: Vec<srem_sim::Frame> = Vec::new();
    let stop = StopCheck::new(py)?;
    let output = py.detach(|| -> Result<ExecutionOutput, Failure> {
        let goal = planned.plan.goal.applied_to(scene);
        let models = srem_plan::term_models(&plan.library, scene, &planned.goal)?;
        let request = ExecuteRequest {
            truth: scene,
            seen: scene,
            perception: Perception::State,
            actions: &planned.plan.actions,
            loop_kind,
            closed_loop: ClosedLoop::PAPER,
            goal: &goal,
            terms: Some(GoalTerms {
                goal: &planned.goal,
                models: &models,
            }),
        };
        let mut keep = |f: &srem_sim::Frame| kept.push(f.clone());
        let cancel = || stop.should_stop();
        let mut watch = Watch {
            on_frame: if frames { Some(&mut keep) } else { None },
            frame_every_n_steps: frame_every,
            cancel: Some(&cancel),
            ..Watch::default()
        };
        Ok(srem_execute::execute_sim_watched(&request, &mut watch)?)
    });
    if let Some(err) = stop.take() {
        return Err(err);
    }
    let output = output?;
    let frames = if frames {
        Some(Py::new(py, sim_frames(py, &kept, scene.objects.len())?)?)
    } else {
        None
    };
    let e = &output.execution;
    Ok(PyExecution {
        loop_kind: output.loop_kind.to_string(),
        rounds: output.rounds,
        actions: e
            .actions
            .iter()
            .map(|a| PyActionReport {
                index: a.index,
                round: a.round,
                pick: a.pick.clone(),
                outcome: outcome_name(a.outcome),
                reason: a.reason.clone(),
                error_xy_m: a.error_xy_m,
                sim_s: a.sim_s,
            })
            .collect(),
        outcomes: e.actions.iter().map(|a| outcome_name(a.outcome)).collect(),
        final_scene: PyScene::new(e.scene.clone()),
        final_objects: to_py(py, &e.final_objects)?,
        checks: to_py(py, &output.checks)?,
        state_hash: e.state_hash.clone(),
        sim_s: e.sim_s,
        frames,
        report: to_py(py, &output)?,
    })
}

/// The frames as arrays, each built in one buffer; the arm's capsules from `srem_robot::link_capsules`.
fn sim_frames(py: Python<'_>, frames: &[srem_sim::Frame], n_objects: usize) -> PyResult<PySimFrames> {
    let n = frames.len();
    let home = srem_robot::link_capsules(&srem_robot::HOME_JOINTS);
    let n_links = home.len();
    let mut joints = Vec::with_capacity(n * 6);
    let mut links = Vec::with_capacity(n * n_links * 6);
    let mut positions = Vec::with_capacity(n * n_objects * 3);
    let mut rotations = Vec::with_capacity(n * n_objects * 4);
    for f in frames {
        if f.objects.len() != n_objects {
            return Err(input(format!(
                "a frame has {} objects, the scene {n_objects}",
                f.objects.len()
            ))
            .into());
        }
        joints.extend(f.joints);
        for c in srem_robot::link_capsules(&f.joints) {
            links.extend(c.a_m.coords.iter().chain(c.b_m.coords.iter()));
        }
        for o in &f.objects {
            positions.extend(o.position);
            rotations.extend(o.rotation_xyzw);
        }
    }
    Ok(PySimFrames {
        time_s: array(py, &[n], frames.iter().map(|f| f.sim_s).collect())?,
        joints: array(py, &[n, 6], joints)?,
        links: array(py, &[n, n_links, 2, 3], links)?,
        link_radii_m: array(py, &[n_links], home.iter().map(|c| c.radius_m).collect())?,
        link_names: home.iter().map(|c| c.name.to_string()).collect(),
        positions: array(py, &[n, n_objects, 3], positions)?,
        rotations_xyzw: array(py, &[n, n_objects, 4], rotations)?,
        held: frames.iter().map(|f| f.held.clone()).collect(),
    })
}
