//! Measurements the core takes for Python: the concentration spectrum (at the zero-offset
//! instants), the impact-speed histogram and the strip sums of the velocity profile.

pub mod histogram;
pub mod profile;
pub mod spectrum;
