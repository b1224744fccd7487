//! granshear: rapid granular shear flows of inelastic disks in a sliding periodic cell.
//!
//! Layers, one way: `boundary` and `cells` (geometry, no time) -> `collision`, `controller` and
//! `measure` (dynamics and sums) -> `sim` (the order of the stages). `python` is the binding.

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
