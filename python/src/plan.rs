//! `srem.plan` and `srem.Plan`: an instruction planned in a scene through the core's one door
//! (`Instruction::read(..).grounded(..).plan(..)`), the GIL released while the sampler runs, Ctrl-C
//! honoured through the planner's `should_stop`; with frames, the winning chain's trajectory and
//! energies as numpy arrays.

use std::sync::Arc;

use numpy::PyArrayDyn;
use pyo3::prelude::*;
use srem_plan::{Library, NoFrames, Planned, SamplerSettings, Scene};

use crate::convert::{array, to_py};
use crate::errors::{Failure, input};
use crate::library::PyLibrary;
use crate::scene::PyScene;
use crate::stop::StopCheck;

/// An instruction planned in a scene: the goal layout, the objects it moves, the pick-and-places
/// that get there and each term's verdict; with `frames=True` the sampler's trajectory.
#[pyclass(module = "srem", name = "Plan", frozen)]
pub(crate) struct PyPlan {
    pub(crate) planned: Planned,
    pub(crate) scene: Arc<Scene>,
    pub(crate) library: Arc<Library>,
    trajectory: Option<Py<PyArrayDyn<f64>>>,
    energies: Option<Py<PyArrayDyn<f64>>>,
    totals: Option<Py<PyArrayDyn<f64>>>,
}

/// Reads, grounds and plans `text` in `scene` with `library` (the default library when `None`).
/// `steps` and `chains` override the sampler's defaults; `frames=True` keeps every step of the
/// winning chain. The GIL is released while it samples; Ctrl-C raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (scene, text, library=None, seed=0, steps=None, chains=None, frames=false))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn plan(
    py: Python<'_>,
    scene: &PyScene,
    text: &str,
    library: Option<&PyLibrary>,
    seed: u64,
    steps: Option<usize>,
    chains: Option<usize>,
    frames: bool,
) -> PyResult<PyPlan> {
    let library = PyLibrary::or_default(library)?;
    let defaults = SamplerSettings::default();
    let settings = SamplerSettings {
        seed,
        n_steps: steps.unwrap_or(defaults.n_steps),
        n_chains: chains.unwrap_or(defaults.n_chains),
        record_frames: frames,
        ..defaults
    };
    let stop = StopCheck::new(py)?;
    let scene_ref: &Scene = &scene.scene;
    let result = py.detach(|| -> Result<Option<Planned>, srem_plan::Error> {
        srem_plan::Instruction::read(text, &library)?.grounded(scene_ref)?.plan(
            scene_ref,
            &library,
            &settings,
            &|| stop.should_stop(),
            &mut NoFrames,
        )
    });
    if let Some(err) = stop.take() {
        return Err(err);
    }
    let planned = result
        .map_err(Failure::from)?
        .ok_or_else(|| input("the planner was stopped"))?;
    PyPlan::new(py, planned, scene.scene.clone(), library)
}

impl PyPlan {
    fn new(py: Python<'_>, planned: Planned, scene: Arc<Scene>, library: Arc<Library>) -> PyResult<PyPlan> {
        let frames = &planned.plan.frames;
        let (n_frames, n_objects, n_terms) = (frames.len(), scene.objects.len(), planned.goal.terms.len());
        let (trajectory, energies, totals) = if n_frames == 0 {
            (None, None, None)
        } else {
            let mut xy = Vec::with_capacity(n_frames * n_objects * 2);
            let mut energy = Vec::with_capacity(n_frames * n_terms);
            for f in frames {
                xy.extend(f.centers.iter().flatten());
                energy.extend(&f.term_energies);
            }
            let total = frames.iter().map(|f| f.total).collect();
            (
                Some(array(py, &[n_frames, n_objects, 2], xy)?),
                Some(array(py, &[n_frames, n_terms], energy)?),
                Some(array(py, &[n_frames], total)?),
            )
        };
        Ok(PyPlan {
            planned,
            scene,
            library,
            trajectory,
            energies,
            totals,
        })
    }

    /// The index of object `id` in the plan's scene.
    pub(crate) fn object_index(&self, id: &str) -> Result<usize, Failure> {
        self.scene
            .index_of(id)
            .ok_or_else(|| input(format!("the plan's scene has no object {id:?}")))
    }
}

#[pymethods]
impl PyPlan {
    /// The instruction's text.
    #[getter]
    fn instruction(&self) -> &str {
        &self.planned.instruction
    }

    /// The scene the plan was made in.
    #[getter]
    fn scene(&self) -> PyScene {
        PyScene {
            scene: self.scene.clone(),
        }
    }

    /// Where every object goes: `{id: (x, y, z)}`, world metres, in scene order.
    #[getter]
    fn goal(&self) -> Vec<(String, (f64, f64, f64))> {
        self.planned
            .plan
            .goal
            .objects
            .iter()
            .map(|o| (o.id.clone(), o.position.into()))
            .collect()
    }

    /// The scene with every object at its goal pose.
    #[getter]
    fn goal_scene(&self) -> PyScene {
        PyScene::new(self.planned.plan.goal.applied_to(&self.scene))
    }

    /// Ids of the objects the plan moves.
    #[getter]
    fn moved(&self) -> Vec<String> {
        self.planned.plan.moved.clone()
    }

    /// The pick-and-places, in order.
    #[getter]
    fn actions(&self) -> Vec<PyAction> {
        self.planned.plan.actions.iter().map(PyAction::of).collect()
    }

    /// Each term's verdict on the goal, in goal order.
    #[getter]
    fn verdicts(&self) -> Vec<PyVerdict> {
        self.planned.plan.terms.iter().map(PyVerdict::of).collect()
    }

    /// Whether every term holds by its concept's verdict.
    #[getter]
    fn all_satisfied(&self) -> bool {
        self.planned.plan.all_satisfied()
    }

    /// Sum of the floored terms and the physical priors on the goal.
    #[getter]
    fn total(&self) -> f64 {
        self.planned.plan.total
    }

    /// Pairs of terms that cannot hold together, found before sampling (dicts).
    #[getter]
    fn conflicts(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.planned.plan.conflicts)
    }

    /// With `frames=True`: object centres at every step, float64 `[frame, object, xy]` (world metres).
    #[getter]
    fn trajectory(&self, py: Python<'_>) -> Option<Py<PyArrayDyn<f64>>> {
        self.trajectory.as_ref().map(|a| a.clone_ref(py))
    }

    /// With `frames=True`: each term's energy at every step, float64 `[frame, term]`.
    #[getter]
    fn energies(&self, py: Python<'_>) -> Option<Py<PyArrayDyn<f64>>> {
        self.energies.as_ref().map(|a| a.clone_ref(py))
    }

    /// With `frames=True`: the total the sampler minimises at every step, float64 `[frame]`.
    #[getter]
    fn totals(&self, py: Python<'_>) -> Option<Py<PyArrayDyn<f64>>> {
        self.totals.as_ref().map(|a| a.clone_ref(py))
    }

    /// The plan as `srem plan --json` prints it (docs/formats.md's contract).
    fn to_json(&self) -> Result<String, Failure> {
        Ok(serde_json::to_string(&self.planned.plan)?)
    }

    fn __repr__(&self) -> String {
        format!(
            "Plan({:?}, moved={:?}, all_satisfied={})",
            self.planned.instruction,
            self.planned.plan.moved,
            self.planned.plan.all_satisfied()
        )
    }
}

/// One pick-and-place: the object picked and where it goes.
#[pyclass(module = "srem", name = "Action", frozen, get_all)]
#[derive(Clone)]
pub(crate) struct PyAction {
    /// Id of the object picked.
    pick: String,
    /// Where it goes: centre, world metres (z as it stood).
    position: (f64, f64, f64),
    /// Its turn about z there, radians.
    yaw: f64,
    /// A put-down in free space that breaks a cycle; the object moves again later.
    temporary: bool,
}

impl PyAction {
    fn of(a: &srem_plan::PickPlace) -> PyAction {
        PyAction {
            pick: a.pick.clone(),
            position: a.place.position.into(),
            yaw: a.place.yaw,
            temporary: a.temporary,
        }
    }
}

#[pymethods]
impl PyAction {
    fn __repr__(&self) -> String {
        let (x, y, _) = self.position;
        format!("Action(pick={:?}, to=({x:.3}, {y:.3}))", self.pick)
    }
}

/// A term of the goal and its concept's verdict, objects by id.
#[pyclass(module = "srem", name = "Verdict", frozen, get_all)]
#[derive(Clone)]
pub(crate) struct PyVerdict {
    /// The concept's name.
    concept: String,
    /// "relation" or "shape".
    kind: String,
    /// A relation's objects placed.
    subjects: Vec<String>,
    /// A relation's objects placed with respect to.
    references: Vec<String>,
    /// A shape's members.
    members: Vec<String>,
    /// The concept's energy (a relation's mean over its pairs).
    energy: f64,
    /// The largest energy of one pair (a shape's set energy): what the verdict compares.
    worst_energy: f64,
    /// The concept's calibrated threshold.
    threshold: f64,
    /// `worst_energy < threshold`.
    satisfied: bool,
}

impl PyVerdict {
    fn of(t: &srem_plan::TermVerdict) -> PyVerdict {
        PyVerdict {
            concept: t.concept.clone(),
            kind: t.kind.as_str().to_string(),
            subjects: t.subjects.clone(),
            references: t.references.clone(),
            members: t.members.clone(),
            energy: t.energy,
            worst_energy: t.worst_energy,
            threshold: t.threshold,
            satisfied: t.satisfied,
        }
    }
}

#[pymethods]
impl PyVerdict {
    fn __repr__(&self) -> String {
        format!(
            "Verdict({}, satisfied={}, worst_energy={:.3}, threshold={:.3})",
            self.concept, self.satisfied, self.worst_energy, self.threshold
        )
    }
}
