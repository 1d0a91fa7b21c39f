//! `srem.parse` and `srem.Program`: an instruction read with a library's words (and grounded in a
//! scene when one is given) through the core's one door, `srem_plan::Instruction`.

use pyo3::prelude::*;
use srem_plan::{Goal, Scene, Term};

use crate::convert::to_py;
use crate::errors::Failure;
use crate::library::PyLibrary;
use crate::scene::PyScene;

/// What an instruction asks for: its predicates with the byte spans of their words, and, when it
/// was parsed with a scene, its grounded terms by object id.
#[pyclass(module = "srem", name = "Program", frozen, get_all)]
pub(crate) struct PyProgram {
    /// The instruction as read.
    text: String,
    /// The predicates, as `srem parse --json` prints them (spans are `[start, end)` byte ranges).
    predicates: Py<PyAny>,
    /// With a scene: each term as `{"concept", "subjects", "references"}` or `{"concept", "members"}`
    /// (object ids); `None` without one.
    terms: Option<Py<PyAny>>,
    /// With a scene: ids of the objects the goal may move.
    movable: Option<Vec<String>>,
}

#[pymethods]
impl PyProgram {
    fn __repr__(&self) -> String {
        format!("Program({:?})", self.text)
    }
}

/// A term of `goal` with object ids of `scene`.
fn term_json(term: &Term, scene: &Scene) -> serde_json::Value {
    let ids = |idx: &[usize]| idx.iter().map(|&i| scene.objects[i].id.clone()).collect::<Vec<_>>();
    match term {
        Term::Relation {
            concept,
            subjects,
            references,
        } => serde_json::json!({ "concept": concept, "subjects": ids(subjects), "references": ids(references) }),
        Term::Shape { concept, members } => serde_json::json!({ "concept": concept, "members": ids(members) }),
    }
}

fn ids_of(goal: &Goal, scene: &Scene) -> Vec<String> {
    goal.movable.iter().map(|&i| scene.objects[i].id.clone()).collect()
}

/// Reads `text` with `library`'s words (the default library when `None`) and, given `scene`,
/// grounds it there. Raises `ParseError` / `GroundingError` with `.span` and `.suggestions`.
#[pyfunction]
#[pyo3(signature = (text, scene=None, library=None))]
pub(crate) fn parse(
    py: Python<'_>,
    text: &str,
    scene: Option<&PyScene>,
    library: Option<&PyLibrary>,
) -> PyResult<PyProgram> {
    let library = PyLibrary::or_default(library)?;
    let instruction = srem_plan::Instruction::read(text, &library).map_err(Failure::from)?;
    let (terms, movable) = match scene {
        Some(s) => {
            let goal = instruction.ground(&s.scene).map_err(Failure::from)?;
            let terms: Vec<_> = goal.terms.iter().map(|t| term_json(t, &s.scene)).collect();
            (Some(to_py(py, &terms)?), Some(ids_of(&goal, &s.scene)))
        }
        None => (None, None),
    };
    Ok(PyProgram {
        text: text.to_string(),
        predicates: to_py(py, &instruction.program().predicates)?,
        terms,
        movable,
    })
}
