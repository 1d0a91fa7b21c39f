//! Between serde data and Python: records as dicts through JSON (the workspace's own serde
//! contracts, docs/formats.md), and flat numeric buffers as numpy arrays of a given shape, built
//! from one contiguous `Vec` (no Python object per element).

use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{IntoPyArray as _, PyArrayDyn};
use pyo3::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::errors::Failure;

/// `value` as Python data (dicts, lists, numbers, strings), by its serde JSON.
pub(crate) fn to_py<T: Serialize + ?Sized>(py: Python<'_>, value: &T) -> PyResult<Py<PyAny>> {
    let text = serde_json::to_string(value).map_err(Failure::from)?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// Python data (a dict) read as `T` through its serde JSON.
pub(crate) fn json_of(value: &Bound<'_, PyAny>) -> PyResult<String> {
    value.py().import("json")?.call_method1("dumps", (value,))?.extract()
}

/// Python data read as `T` by serde.
pub(crate) fn from_py<T: DeserializeOwned>(value: &Bound<'_, PyAny>, what: &str) -> PyResult<T> {
    let text = json_of(value)?;
    serde_json::from_str(&text)
        .map_err(|e| Failure::from(anyhow::anyhow!("{what}: {e}")))
        .map_err(PyErr::from)
}

/// A numpy array of `shape` over `values` (row-major), moved, not copied element by element.
pub(crate) fn array<T: numpy::Element>(py: Python<'_>, shape: &[usize], values: Vec<T>) -> PyResult<Py<PyArrayDyn<T>>> {
    let array = ArrayD::from_shape_vec(IxDyn(shape), values).map_err(Failure::from)?;
    Ok(array.into_pyarray(py).unbind())
}
