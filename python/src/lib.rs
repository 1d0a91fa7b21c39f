//! `srem._srem`: the native module of the `srem` Python package (python/srem/ re-exports it).
//!
//! Every number comes from the workspace's packages: scenes and libraries as the CLI loads them,
//! plans through `srem_plan::Instruction`, executions through `srem_execute`, perception through
//! `srem_perceive`, training through `srem_train`. Long runs release the GIL; numbers that come in
//! bulk (trajectories, landscapes, images, simulator frames) are numpy arrays built in one buffer.

mod convert;
mod errors;
mod execute;
mod landscape;
mod library;
#[cfg(feature = "overhead")]
mod overhead;
mod perceive;
mod plan;
mod program;
mod scene;
mod stop;
mod train;

use pyo3::prelude::*;

#[pymodule]
fn _srem(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SremError", py.get_type::<errors::SremError>())?;
    m.add("ParseError", py.get_type::<errors::ParseError>())?;
    m.add("GroundingError", py.get_type::<errors::GroundingError>())?;
    m.add("LimitError", py.get_type::<errors::LimitError>())?;
    m.add_class::<scene::PyScene>()?;
    m.add_class::<scene::PySceneObject>()?;
    m.add_class::<library::PyLibrary>()?;
    m.add_class::<library::PyConcept>()?;
    m.add_class::<program::PyProgram>()?;
    m.add_class::<plan::PyPlan>()?;
    m.add_class::<plan::PyAction>()?;
    m.add_class::<plan::PyVerdict>()?;
    m.add_class::<landscape::PyLandscape>()?;
    m.add_class::<execute::PyExecution>()?;
    m.add_class::<execute::PyActionReport>()?;
    m.add_class::<execute::PySimFrames>()?;
    m.add_class::<perceive::PyCamera>()?;
    m.add_class::<train::PyTrainedConcept>()?;
    m.add_function(wrap_pyfunction!(program::parse, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(landscape::landscape, m)?)?;
    m.add_function(wrap_pyfunction!(execute::execute_sim, m)?)?;
    m.add_function(wrap_pyfunction!(perceive::perceive, m)?)?;
    m.add_function(wrap_pyfunction!(perceive::render, m)?)?;
    m.add_function(wrap_pyfunction!(train::train, m)?)?;
    #[cfg(feature = "overhead")]
    m.add_function(wrap_pyfunction!(overhead::_rust_plan_seconds, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
