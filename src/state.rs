//! Disk state as a structure of arrays (f64). Velocities are lab-frame.

use crate::error::{Error, Result};
use crate::geometry::boundary::LeesEdwards;
use crate::params::MAX_DISKS;

#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct DiskState {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    /// Angular velocities: only rough disks have them (empty otherwise).
    #[serde(default)]
    pub w: Vec<f64>,
    /// Diameters, for disks of unequal sizes (empty: all of diameter 1); masses are d^2.
    #[serde(default)]
    pub d: Vec<f64>,
}

impl DiskState {
    /// Positions and velocities of equal disks; no spins.
    pub fn new(x: Vec<f64>, y: Vec<f64>, u: Vec<f64>, v: Vec<f64>) -> Self {
        Self {
            x,
            y,
            u,
            v,
            w: Vec::new(),
            d: Vec::new(),
        }
    }

    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Check a given start (any strategy): 2 to `MAX_DISKS` disks with as many velocities,
    /// spins exactly for rough disks (`spins`), diameters (if any) positive and finite, and
    /// the offset in [0, L). Returns the largest diameter (1 for equal disks).
    pub fn check_start(&self, spins: bool, box_length: f64, offset: f64) -> Result<f64> {
        let n = self.len();
        let lens = [self.y.len(), self.u.len(), self.v.len()];
        let spins_fit = self.w.len() == if spins { n } else { 0 };
        let sizes_fit = self.d.is_empty() || self.d.len() == n;
        if !(2..=MAX_DISKS).contains(&n) || lens.iter().any(|&m| m != n) || !spins_fit || !sizes_fit
        {
            return Err(Error::InvalidParameter {
                name: "positions",
                value: n as f64,
                expected: format!(
                    "2 to {MAX_DISKS} disks, with as many velocities (and diameters if any; \
                     spins for rough disks, none for smooth ones) as positions"
                ),
            });
        }
        if let Some(&w) = self.w.iter().find(|w| !w.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "w",
                value: w,
                expected: "finite spins".into(),
            });
        }
        if let Some(&d) = self.d.iter().find(|&&d| !(d > 0.0 && d.is_finite())) {
            return Err(Error::InvalidParameter {
                name: "diameters",
                value: d,
                expected: "0 < d, finite".into(),
            });
        }
        if !(0.0..box_length).contains(&offset) {
            return Err(Error::InvalidParameter {
                name: "offset",
                value: offset,
                expected: format!("0 <= offset < L = {box_length}"),
            });
        }
        Ok(self.d.iter().fold(1.0f64, |m, &d| m.max(d)))
    }

    /// Mass of disk k (d_k^2; 1 for equal disks).
    #[inline]
    pub fn mass(&self, k: usize) -> f64 {
        mass(&self.d, k)
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Total peculiar momentum sum_i m_i C_i against the stream velocity of `cell`.
    pub fn peculiar_momentum(&self, cell: &LeesEdwards) -> [f64; 2] {
        let px = (0..self.len())
            .map(|k| self.mass(k) * (self.u[k] - cell.stream_velocity(self.y[k])))
            .sum();
        [px, (0..self.len()).map(|k| self.mass(k) * self.v[k]).sum()]
    }

    /// Kinetic energy of the peculiar motion, sum_i m_i |C_i|^2 / 2, against `cell`.
    pub fn peculiar_energy(&self, cell: &LeesEdwards) -> f64 {
        (0..self.len())
            .map(|k| {
                let cx = self.u[k] - cell.stream_velocity(self.y[k]);
                self.mass(k) * (cx * cx + self.v[k] * self.v[k])
            })
            .sum::<f64>()
            * 0.5
    }
}

/// Whether `ids` holds each of 0..ids.len() once (a stored order of the disks).
pub fn is_permutation(ids: &[u32]) -> bool {
    let mut seen = vec![false; ids.len()];
    ids.iter().all(|&k| match seen.get_mut(k as usize) {
        Some(s) if !*s => {
            *s = true;
            true
        }
        _ => false,
    })
}

/// Mass of disk k given the diameters `d` (d_k^2; 1 for all when `d` is empty: equal disks).
#[inline]
pub fn mass(d: &[f64], k: usize) -> f64 {
    if d.is_empty() {
        1.0
    } else {
        d[k] * d[k]
    }
}

/// Moment of inertia of disk k relative to a disk of diameter 1 (I = m d^2 / 8 with m = d^2:
/// d_k^4; 1 for all when `d` is empty: equal disks).
#[inline]
pub fn relative_inertia(d: &[f64], k: usize) -> f64 {
    if d.is_empty() {
        1.0
    } else {
        d[k].powi(4)
    }
}
