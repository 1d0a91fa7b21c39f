//! `srem.Library` and `srem.Concept`: the concept library as the CLI loads it
//! (`srem::library_files`: a folder of cards and weights, or the shipped library).

use std::path::PathBuf;
use std::sync::Arc;

use pyo3::prelude::*;
use srem_plan::Library;

use crate::convert::to_py;
use crate::errors::Failure;

/// The concepts the planner knows: each a card (name, kind, words, threshold) and its network.
#[pyclass(module = "srem", name = "Library", frozen)]
#[derive(Clone)]
pub(crate) struct PyLibrary {
    pub(crate) library: Arc<Library>,
}

impl PyLibrary {
    pub(crate) fn new(library: Library) -> PyLibrary {
        PyLibrary {
            library: Arc::new(library),
        }
    }

    /// `library`, or the CLI's default library when `None`.
    pub(crate) fn or_default(library: Option<&PyLibrary>) -> Result<Arc<Library>, Failure> {
        match library {
            Some(l) => Ok(l.library.clone()),
            None => Ok(Arc::new(srem::library_files::load_library(None)?)),
        }
    }
}

#[pymethods]
impl PyLibrary {
    /// The shipped library (left, right, behind, front, inside, circle, line), embedded.
    #[staticmethod]
    fn shipped() -> Result<PyLibrary, Failure> {
        Ok(PyLibrary::new(srem::library_files::shipped_library()?))
    }

    /// The library in `folder` (`NAME.card.json` + `NAME.net` files).
    #[staticmethod]
    fn load(folder: PathBuf) -> Result<PyLibrary, Failure> {
        Ok(PyLibrary::new(srem::library_files::load_library(Some(&folder))?))
    }

    /// What every command uses: `scenes/concepts` of the working directory if it exists, else the
    /// shipped library.
    #[staticmethod]
    fn default() -> Result<PyLibrary, Failure> {
        Ok(PyLibrary::new(srem::library_files::load_library(None)?))
    }

    /// Every concept, in the library's order.
    #[getter]
    fn concepts(&self) -> Vec<PyConcept> {
        self.library.concepts().iter().map(PyConcept::of).collect()
    }

    fn __contains__(&self, name: &str) -> bool {
        self.library.get(name).is_some()
    }

    fn __len__(&self) -> usize {
        self.library.concepts().len()
    }

    fn __repr__(&self) -> String {
        let names: Vec<&str> = self.library.concepts().iter().map(|c| c.card.name.as_str()).collect();
        format!("Library([{}])", names.join(", "))
    }
}

/// One concept of a library: its card.
#[pyclass(module = "srem", name = "Concept", frozen, get_all)]
pub(crate) struct PyConcept {
    /// The concept's name.
    name: String,
    /// "relation" or "shape".
    kind: String,
    /// The words that name it in an instruction.
    words: Vec<String>,
    /// Energy below which it holds (calibrated on its examples), if trained.
    threshold: Option<f32>,
    /// Whether it has a trained network.
    trained: bool,
    /// The whole card, as its JSON file has it.
    card: Py<PyAny>,
}

impl PyConcept {
    fn of(c: &srem_plan::Concept) -> PyConcept {
        PyConcept {
            name: c.card.name.clone(),
            kind: c.card.kind.as_str().to_string(),
            words: c.card.words.clone(),
            threshold: c.card.threshold,
            trained: c.energy.is_some(),
            card: Python::attach(|py| to_py(py, &c.card)).unwrap_or_else(|_| Python::attach(|py| py.None())),
        }
    }
}

#[pymethods]
impl PyConcept {
    fn __repr__(&self) -> String {
        format!("Concept({:?}, {}, words={:?})", self.name, self.kind, self.words)
    }
}
