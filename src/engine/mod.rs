//! The strategies that advance a scene in time: the overlap method (with its soft-disk variant)
//! and the event-driven method.

pub mod event;
pub mod overlap;
