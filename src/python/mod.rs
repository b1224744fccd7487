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
    // The knobs' defaults that do not depend on the scene (the Scene's fields read them).
    m.add("DEFAULT_OVERLAP_RULE", scene::DEFAULT_OVERLAP_RULE)?;
    m.add("DEFAULT_DT_FLOOR", crate::params::DEFAULT_DT_FLOOR)?;
    m.add(
        "DEFAULT_STEPS_PER_CONTACT",
        crate::physics::laws::SpringDashpot::DEFAULT_STEPS_PER_CONTACT,
    )?;
    // Ranges the measurements check with the user's names (the core checks them too).
    m.add("PROFILE_MAX_STRIPS", crate::observe::MAX_PROFILE_STRIPS)?;
    m.add(
        "SPECTRUM_GRID_RANGE",
        (
            crate::observe::spectrum::MIN_GRID,
            crate::observe::spectrum::MAX_GRID,
        ),
    )?;
    simulation::register(m)?;
    spectrum::register(m)?;
    Ok(())
}
