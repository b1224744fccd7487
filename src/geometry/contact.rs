//! A pair of disks found in contact: the geometry that every contact law reads.

/// A pair that overlaps and approaches, with the geometry found at detection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    pub i: u32,
    pub j: u32,
    /// r_i - r_j through j's image.
    pub dx: f64,
    pub dy: f64,
    /// Velocity shift of j's image (0 or -/+ gamma L), added to u_i - u_j.
    pub du: f64,
    /// Contact distance (d_i + d_j) / 2.
    pub sigma: f64,
    /// Contact distance minus |r_ij| at detection.
    pub overlap: f64,
    /// The pair did not overlap one step earlier (a first contact, not a repeat).
    pub first: bool,
}
