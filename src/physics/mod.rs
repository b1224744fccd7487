//! Dynamics without a stepper: the contact laws (pure impulse kernels) and the sums a batch of
//! collisions and flights adds up to.

pub mod laws;
pub mod sums;
