//! The package's exceptions: every failure of the workspace's packages as a typed Python exception
//! carrying what `srem plan --json`'s error carries (`srem::errors::error_json`: kind, message,
//! span, suggestions), and a grounding error's candidates.

use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

pyo3::create_exception!(
    srem,
    SremError,
    PyException,
    "Any failure of srem. `.kind` is the CLI's error kind (\"parse\", \"grounding\", \"limit\", \"field\", \"io\", …), `.message` its message, `.span` the (start, end) byte span in the instruction or None, `.suggestions` the \"did you mean\" replacements, `.candidates` a grounding error's object ids."
);
pyo3::create_exception!(
    srem,
    ParseError,
    SremError,
    "The instruction has text the parser cannot read; `.span` is where, `.suggestions` what it would read."
);
pyo3::create_exception!(
    srem,
    GroundingError,
    SremError,
    "A noun phrase grounds to no object of the scene, or a singular phrase to several; `.candidates` are the objects that could have been meant."
);
pyo3::create_exception!(
    srem,
    LimitError,
    SremError,
    "A request is larger than a limit that bounds the time or memory of one step (`.message` names the limit)."
);

/// A failure on its way to Python: any error of the workspace, converted once the GIL is held.
#[derive(Debug)]
pub(crate) struct Failure(pub(crate) anyhow::Error);

impl<E: Into<anyhow::Error>> From<E> for Failure {
    fn from(err: E) -> Self {
        Failure(err.into())
    }
}

impl From<Failure> for PyErr {
    fn from(Failure(err): Failure) -> PyErr {
        // A Python exception that travelled through Rust (a callback's, Ctrl-C) goes back as it was.
        let err = match err.downcast::<PyErr>() {
            Ok(py_err) => return py_err,
            Err(err) => err,
        };
        Python::attach(|py| exception(py, &err).unwrap_or_else(|e| e))
    }
}

/// The typed exception of `err`, with the CLI's JSON error's fields as attributes.
fn exception(py: Python<'_>, err: &anyhow::Error) -> PyResult<PyErr> {
    let json = srem::errors::error_json(err);
    let body = &json["error"];
    let kind = body["kind"].as_str().unwrap_or("input");
    let message = body["message"].as_str().unwrap_or_default().to_string();
    let py_err = match kind {
        "parse" => ParseError::new_err(message.clone()),
        "grounding" => GroundingError::new_err(message.clone()),
        "limit" => LimitError::new_err(message.clone()),
        _ => SremError::new_err(message.clone()),
    };
    let value = py_err.value(py);
    value.setattr("kind", kind)?;
    value.setattr("message", message)?;
    let span = match body["span"].as_array().map(|s| (s[0].as_u64(), s[1].as_u64())) {
        Some((Some(start), Some(end))) => PyTuple::new(py, [start, end])?.into_any(),
        _ => py.None().into_bound(py),
    };
    value.setattr("span", span)?;
    let strings = |v: &serde_json::Value| -> Vec<String> {
        v.as_array()
            .map(|a| a.iter().filter_map(|s| s.as_str().map(str::to_string)).collect())
            .unwrap_or_default()
    };
    value.setattr("suggestions", strings(&body["suggestions"]))?;
    let candidates = match err.chain().find_map(|e| e.downcast_ref::<srem_plan::Error>()) {
        Some(srem_plan::Error::Grounding { candidates, .. }) => candidates.clone(),
        _ => Vec::new(),
    };
    value.setattr("candidates", candidates)?;
    Ok(py_err)
}

/// A `SremError` of kind "input" saying `message`: a bad argument from Python.
pub(crate) fn input(message: impl std::fmt::Display) -> Failure {
    Failure(anyhow::anyhow!("{message}"))
}
