//! granshear: rapid granular shear flows of inelastic disks in a sliding periodic cell.
//!
//! Layers, one way: the foundation (`params`, `state`, `init`, `error`) -> `geometry` (the
//! sliding cell and the pair search, no time) -> `physics` (contact laws, batch sums) and
//! `observe` (measurements) -> `engine` (one folder per strategy: the order of the stages).
//! `python` is the binding: conversions only.

/// Fewer disks than this are stepped on the calling thread only: below it a second thread
/// gains nothing (the passes of a step are too short), measured with `examples/profile_step.rs`.
/// Results do not depend on it: every pass gives the same bits serially or in parallel.
pub(crate) const PARALLEL_MIN_DISKS: usize = 16384;

pub mod engine;
pub mod error;
pub mod geometry;
pub mod init;
pub mod observe;
pub mod params;
pub mod physics;
pub mod state;

#[cfg(feature = "python")]
mod python;

pub use engine::overlap::Simulation;
pub use error::{Error, Result};
pub use params::{OverlapRule, Params};
