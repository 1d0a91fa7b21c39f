//! `srem.landscape` and `srem.Landscape`: one object's energy over a grid of the table, with its
//! gradient, from `srem_plan::landscape` (the sampler's own term evaluation, floors included).

use numpy::PyArrayDyn;
use pyo3::prelude::*;
use srem_plan::LandscapeQuery;

use crate::convert::array;
use crate::errors::{Failure, input};
use crate::plan::PyPlan;
use crate::stop::StopCheck;

/// A goal's energy as one object moves over a `grid × grid` grid of the workspace.
#[pyclass(module = "srem", name = "Landscape", frozen, get_all)]
pub(crate) struct PyLandscape {
    /// The object moved over the grid.
    object_id: String,
    /// Energy with the object's centre at each cell's centre: float32 `[row, col]`, rows along world x.
    energy: Py<PyArrayDyn<f32>>,
    /// The energy's gradient with respect to the object's centre: float32 `[row, col, (d/dx, d/dy)]`, per metre.
    grad: Py<PyArrayDyn<f32>>,
    /// The grid's extent along world x, metres.
    x_range: (f64, f64),
    /// The grid's extent along world y, metres.
    y_range: (f64, f64),
}

#[pymethods]
impl PyLandscape {
    fn __repr__(&self) -> String {
        format!("Landscape(object_id={:?})", self.object_id)
    }
}

/// The energy landscape of `object_id` under `plan`'s goal (every term, or term `term` alone),
/// the other objects where frame `frame` of the trajectory has them (the goal layout when `None`).
/// The GIL is released; Ctrl-C raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (plan, object_id, grid=64, term=None, frame=None))]
pub(crate) fn landscape(
    py: Python<'_>,
    plan: &PyPlan,
    object_id: &str,
    grid: usize,
    term: Option<usize>,
    frame: Option<usize>,
) -> PyResult<PyLandscape> {
    let object_idx = plan.object_index(object_id)?;
    let centers = match frame {
        None => plan.planned.plan.layout().centers,
        Some(k) => plan
            .planned
            .plan
            .frames
            .get(k)
            .map(|f| f.centers.clone())
            .ok_or_else(|| input(format!("the plan has no frame {k} (plan with frames=True)")))?,
    };
    let query = LandscapeQuery {
        object_idx,
        term_idx: term,
        n_cells: grid,
    };
    let stop = StopCheck::new(py)?;
    let result = py.detach(|| {
        srem_plan::landscape(&plan.scene, &centers, &plan.planned.goal, &plan.library, query, &|| {
            stop.should_stop()
        })
    });
    if let Some(err) = stop.take() {
        return Err(err);
    }
    let found = result
        .map_err(Failure::from)?
        .ok_or_else(|| input("the landscape was stopped"))?;
    let grad = found.grad.iter().flatten().copied().collect();
    Ok(PyLandscape {
        object_id: object_id.to_string(),
        energy: array(py, &[grid, grid], found.energy)?,
        grad: array(py, &[grid, grid, 2], grad)?,
        x_range: found.x_range.into(),
        y_range: found.y_range.into(),
    })
}
