//! `srem.train` and `srem.TrainedConcept`: a concept trained from its example set by
//! `srem_train::train_concept_until`, the GIL released, a Python callback told of every step's
//! progress (and able to cancel it by returning False), Ctrl-C honoured.

use std::path::PathBuf;

use pyo3::prelude::*;
use srem_plan::{Concept, ConceptEnergy, ExampleSet, Library};
use srem_train::{TrainSettings, TrainedConcept, train_concept_until};

use crate::convert::{json_of, to_py};
use crate::errors::Failure;
use crate::library::PyLibrary;
use crate::stop::StopCheck;

/// A trained concept: its card and weights, and the library it joined.
#[pyclass(module = "srem", name = "TrainedConcept", frozen)]
pub(crate) struct PyTrainedConcept {
    trained: TrainedConcept,
    library: PyLibrary,
}

#[pymethods]
impl PyTrainedConcept {
    /// The concept's name.
    #[getter]
    fn name(&self) -> &str {
        &self.trained.card.name
    }

    /// Its card (name, kind, words, threshold, training figures) as its JSON file has it.
    #[getter]
    fn card(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.trained.card)
    }

    /// The library given to `train` with this concept added (or replacing one of its name).
    #[getter]
    fn library(&self) -> PyLibrary {
        self.library.clone()
    }

    /// Writes the concept into the library folder `folder` as `srem train` does (the folder is
    /// created holding the shipped library when missing; a kill leaves it old or new, never half).
    fn save(&self, folder: PathBuf) -> Result<(), Failure> {
        srem::library_files::write_concept(&folder, &self.trained)?;
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!("TrainedConcept({:?})", self.trained.card.name)
    }
}

/// The example set `value` names: a path to `NAME.examples.json`, or a dict of that layout.
fn example_set(value: &Bound<'_, PyAny>) -> PyResult<ExampleSet> {
    let text = match value.extract::<PathBuf>() {
        Ok(path) => srem::files::read_text(&path).map_err(Failure::from)?,
        Err(_) => json_of(value)?,
    };
    Ok(ExampleSet::from_json(&text).map_err(Failure::from)?)
}

/// `library` with `trained` added, or in place of the concept of its name.
fn joined(library: &Library, trained: &TrainedConcept) -> Result<Library, Failure> {
    let energy = ConceptEnergy::from_bytes(trained.card.kind, &trained.weights)?;
    let mut concepts: Vec<Concept> = library
        .concepts()
        .iter()
        .filter(|c| c.card.name != trained.card.name)
        .cloned()
        .collect();
    concepts.push(Concept {
        card: trained.card.clone(),
        energy: Some(energy),
    });
    Ok(Library::new(concepts)?)
}

/// Trains the concept of `example_set` (a path or a dict) and adds it to `library` (the default
/// library when None). `progress(report)` is called after every optimiser step with a dict (step,
/// n_steps, loss, energy_positive, energy_negative, sample_quality); returning False cancels.
#[pyfunction]
#[pyo3(signature = (example_set, library=None, *, steps=None, seed=0, progress=None))]
pub(crate) fn train(
    py: Python<'_>,
    example_set: &Bound<'_, PyAny>,
    library: Option<&PyLibrary>,
    steps: Option<usize>,
    seed: u64,
    progress: Option<Py<PyAny>>,
) -> PyResult<PyTrainedConcept> {
    let set = self::example_set(example_set)?;
    let library = PyLibrary::or_default(library)?;
    let settings = TrainSettings {
        seed,
        n_steps: steps,
        threads: std::thread::available_parallelism().ok().map(|n| n.get()),
        ..TrainSettings::default()
    };
    let stop = StopCheck::new(py)?;
    let result = py.detach(|| {
        let mut report = |p: &srem_train::TrainProgress| -> bool {
            if stop.should_stop() {
                return false;
            }
            let Some(callback) = &progress else {
                return true;
            };
            Python::attach(|py| {
                let told = serde_json::json!({
                    "step": p.step, "n_steps": p.n_steps, "loss": p.loss,
                    "energy_positive": p.energy_positive, "energy_negative": p.energy_negative,
                    "sample_quality": p.sample_quality,
                });
                let answer = to_py(py, &told).and_then(|d| callback.call1(py, (d,)));
                match answer {
                    Ok(a) => !a.bind(py).is(&*pyo3::types::PyBool::new(py, false)),
                    Err(err) => {
                        stop.keep(err);
                        false
                    }
                }
            })
        };
        train_concept_until(&set, &settings, &mut report, &|| stop.should_stop())
    });
    if let Some(err) = stop.take() {
        return Err(err);
    }
    let trained = result.map_err(Failure::from)?;
    let library = PyLibrary::new(joined(&library, &trained)?);
    Ok(PyTrainedConcept { trained, library })
}
