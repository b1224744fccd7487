//! Geometry, without time: the sliding periodic cell, the cell grid and its pair search, and the
//! geometry of a pair in contact.

pub mod boundary;
pub mod cells;
pub mod contact;
