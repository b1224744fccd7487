//! The Python extension `granshear._core`: conversions only; the physics lives in the core.

mod convert;
pub(crate) mod errors;
mod scene;
mod simulation;
mod spectrum;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add(
        "BUILD_PROFILE",
        if cfg!(debug_assertions) {
            "debug"
        } else {
            "release"
        },
    )?;
    simulation::register(m)?;
    spectrum::register(m)?;
    Ok(())
}
