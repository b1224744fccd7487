//! granshear: rapid granular shear flows of inelastic disks in a sliding periodic cell.
//!
//! Layers, one way: `boundary` and `cells` (geometry, no time) -> `collision`, `controller` and
//! `measure` (dynamics and sums) -> `sim` (the order of the stages). `python` is the binding.

/// Fewer disks than this are stepped on the calling thread only: below it a second thread
/// gains nothing (the passes of a step are too short), measured with `examples/profile_step.rs`.
/// Results do not depend on it: every pass gives the same bits serially or in parallel.
pub(crate) const PARALLEL_MIN_DISKS: usize = 16384;

pub mod boundary;
pub mod cells;
pub mod collision;
pub mod controller;
pub mod error;
pub mod event;
pub mod init;
pub mod measure;
pub mod neighbours;
pub mod params;
pub mod resolve;
pub mod sim;
pub mod spectrum;
pub mod state;

#[cfg(feature = "python")]
mod python;

pub use error::{Error, Result};
pub use params::{OverlapRule, Params};
pub use sim::Simulation;
