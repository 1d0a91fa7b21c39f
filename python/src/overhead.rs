//! `_srem._rust_plan_seconds` (feature `overhead`, off in every shipped build): the wall time of
//! the plan `srem.plan` makes, through the Rust API alone, for scripts/python-overhead to set
//! beside `srem.plan`'s own time on the same episodes in the same process.

use std::time::Instant;

use pyo3::prelude::*;
use srem_plan::{NoFrames, SamplerSettings};

use crate::errors::{Failure, input};
use crate::library::PyLibrary;
use crate::scene::PyScene;

/// Seconds that `Instruction::read(..).grounded(..).plan(..)` takes for `text` in `scene` with
/// the default sampler settings and `seed`, no frames kept: `srem.plan`'s work without Python.
#[pyfunction]
pub(crate) fn _rust_plan_seconds(
    py: Python<'_>,
    scene: &PyScene,
    text: &str,
    library: &PyLibrary,
    seed: u64,
) -> PyResult<f64> {
    let settings = SamplerSettings {
        seed,
        record_frames: false,
        ..SamplerSettings::default()
    };
    let (scene, library) = (&*scene.scene, &*library.library);
    let seconds = py.detach(|| -> Result<f64, Failure> {
        let start = Instant::now();
        let planned = srem_plan::Instruction::read(text, library)?.grounded(scene)?.plan(
            scene,
            library,
            &settings,
            &|| false,
            &mut NoFrames,
        )?;
        let elapsed = start.elapsed().as_secs_f64();
        planned.ok_or_else(|| input("the planner was stopped"))?;
        Ok(elapsed)
    })?;
    Ok(seconds)
}
