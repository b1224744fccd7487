//! Scene parameters, validated once: `Params::validate` is the single source of truth for ranges.

use crate::error::{check_range, Error, Result};
use std::f64::consts::PI;

/// Densest packing of equal disks, pi / (2 sqrt 3).
pub const CLOSE_PACKING: f64 = 0.906_899_682_117_108_9;
/// Largest number of disks a scene may hold.
pub const MAX_DISKS: usize = 50_000_000;

/// Which detected collisions the step controller averages the overlap over (SPEC section 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum OverlapRule {
    /// Every detected collision, repeat contacts included (the paper's literal rule).
    All,
    /// Only first contacts: pairs that did not overlap one step before.
    First,
}

/// When in its step the overlap method applies a collision's impulse (SPEC section 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Correction {
    /// The paper's rule: at the end of the step, along the normal found there.
    #[default]
    Classic,
    /// At the instant of contact within the step (the root of |r_ij - tau g_ij| = d_ij):
    /// along the normal at contact, and both disks fly the remaining tau with their new
    /// velocities, in their positions and in the kinetic stress.
    ContactTime,
}

/// The disks' diameters, in units of the small (or only) diameter d.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub enum Sizes {
    /// Every disk of diameter d (the default; pays nothing for sizes).
    #[default]
    Mono,
    /// Two sizes: a number fraction `fraction` of large disks of diameter `ratio` d.
    Bidisperse { ratio: f64, fraction: f64 },
    /// Diameters spread evenly over [d, max d] (the quantiles of a uniform distribution).
    Uniform { max: f64 },
}

impl Sizes {
    /// Mean disk area over pi d^2 / 4.
    fn mean_area(&self) -> f64 {
        match *self {
            Sizes::Mono => 1.0,
            Sizes::Bidisperse { ratio, fraction } => 1.0 - fraction + fraction * ratio * ratio,
            // <d^2> for d uniform on [1, max].
            Sizes::Uniform { max } => 1.0 + (max - 1.0) + (max - 1.0).powi(2) / 3.0,
        }
    }

    /// The largest diameter.
    pub fn max_diameter(&self) -> f64 {
        match *self {
            Sizes::Mono => 1.0,
            Sizes::Bidisperse { ratio, .. } => ratio.max(1.0),
            Sizes::Uniform { max } => max,
        }
    }

    /// The diameters of `n` disks, largest first (empty for monodisperse).
    pub fn diameters(&self, n: usize) -> Vec<f64> {
        match *self {
            Sizes::Mono => Vec::new(),
            Sizes::Bidisperse { ratio, fraction } => {
                let large = (fraction * n as f64).round() as usize;
                (0..n)
                    .map(|k| if k < large { ratio } else { 1.0 })
                    .collect()
            }
            // Largest first, at the midpoints of n equal slices of [1, max].
            Sizes::Uniform { max } => (0..n)
                .map(|k| max - (max - 1.0) * (k as f64 + 0.5) / n as f64)
                .collect(),
        }
    }
}

/// Everything that defines a run of the overlap method. Lengths in d, masses in m.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Params {
    /// Area fraction nu of the disks (the requested one; the real one follows from `n_disks`).
    pub area_fraction: f64,
    /// Normal coefficient of restitution e.
    pub restitution: f64,
    /// Side L of the square periodic cell.
    pub box_length: f64,
    /// Shear rate gamma; 0 gives a plain periodic box.
    pub shear_rate: f64,
    /// Seed of the initial state.
    pub seed: u64,
    /// Target mean overlap of detected collisions, as a fraction of d.
    pub tolerance: f64,
    /// Which collisions the controller averages over.
    pub overlap_rule: OverlapRule,
    /// The step never drops below this fraction of the step that the first-contact rule asks
    /// for, so repeat contacts cannot collapse it (1 makes the two rules equal).
    pub dt_floor: f64,
    /// When in its step a collision acts (the overlap method only).
    pub correction: Correction,
    /// Smooth hard disks: impact speed v0 (in gamma d) below which a collision is elastic;
    /// 0 for none.
    pub elastic_below: f64,
    /// Rms of each initial fluctuation velocity component, in d per unit time
    /// (`DEFAULT_FLUCTUATION` gamma d unless given).
    pub initial_fluctuation: f64,
    /// The disks' diameters.
    #[serde(default)]
    pub sizes: Sizes,
}

/// The overlap controller's floor on dt, as a fraction of the step at the collision rate
/// (`Params::dt_floor`), unless given.
pub const DEFAULT_DT_FLOOR: f64 = 0.1;

/// The initial fluctuation's rms per component in gamma d (`Params::initial_fluctuation`),
/// unless given.
pub const DEFAULT_FLUCTUATION: f64 = 0.1;

impl Params {
    /// The classic tolerance for a concentration (SPEC section 4): 2% of d at nu = 0.1, 1% at
    /// 0.3, 0.5% at 0.6, interpolated linearly in log(tolerance) and held beyond the ends
    /// (geometrically, so that the paper's values come out exactly).
    pub fn classic_tolerance(nu: f64) -> f64 {
        let pts = [(0.1, 0.02f64), (0.3, 0.01), (0.6, 0.005)];
        if nu <= pts[0].0 {
            return pts[0].1;
        }
        for w in pts.windows(2) {
            let ((a, ta), (b, tb)) = (w[0], w[1]);
            if nu <= b {
                let s = (nu - a) / (b - a);
                return ta * (tb / ta).powf(s);
            }
        }
        pts[2].1
    }

    pub fn new(area_fraction: f64, restitution: f64, box_length: f64) -> Self {
        Self {
            area_fraction,
            restitution,
            box_length,
            shear_rate: 1.0,
            seed: 0,
            tolerance: Self::classic_tolerance(area_fraction),
            overlap_rule: OverlapRule::All,
            dt_floor: DEFAULT_DT_FLOOR,
            correction: Correction::Classic,
            elastic_below: 0.0,
            initial_fluctuation: DEFAULT_FLUCTUATION, // gamma = 1
            sizes: Sizes::Mono,
        }
    }

    /// J = round(nu L^2 / (pi <d^2> / 4)).
    pub fn n_disks(&self) -> usize {
        let area = PI / 4.0 * self.sizes.mean_area();
        (self.area_fraction * self.box_length * self.box_length / area).round() as usize
    }

    /// The area fraction that the `n_disks` disks really fill.
    pub fn real_area_fraction(&self) -> f64 {
        let n = self.n_disks();
        let d = self.sizes.diameters(n);
        let area: f64 = if d.is_empty() {
            n as f64
        } else {
            d.iter().map(|d| d * d).sum()
        };
        area * PI / 4.0 / (self.box_length * self.box_length)
    }

    pub fn validate(self) -> Result<Self> {
        check_range(
            "L",
            self.box_length,
            4.0,
            1.0e5,
            "4 <= L <= 1e5 (in units of d)",
        )?;
        check_range(
            "nu",
            self.area_fraction,
            f64::MIN_POSITIVE,
            CLOSE_PACKING,
            "0 < nu < 0.9069 (hexagonal close packing)",
        )?;
        if self.area_fraction >= CLOSE_PACKING {
            return Err(Error::InvalidParameter {
                name: "nu",
                value: self.area_fraction,
                expected: "0 < nu < 0.9069 (hexagonal close packing)".into(),
            });
        }
        check_range("e", self.restitution, 0.0, 1.0, "0 <= e <= 1")?;
        // Stresses are scaled by gamma^2 and times run in 1/gamma: 1e-12 keeps both finite.
        let gamma_range = "gamma = 0 or 1e-12 <= gamma <= 1e12";
        check_range("gamma", self.shear_rate, 0.0, 1.0e12, gamma_range)?;
        if self.shear_rate > 0.0 && self.shear_rate < 1.0e-12 {
            return Err(Error::InvalidParameter {
                name: "gamma",
                value: self.shear_rate,
                expected: gamma_range.into(),
            });
        }
        if !(self.tolerance > 0.0 && self.tolerance <= 0.1) {
            return Err(Error::InvalidParameter {
                name: "tolerance",
                value: self.tolerance,
                expected: "0 < tolerance <= 0.1 (a fraction of d)".into(),
            });
        }
        check_range("dt_floor", self.dt_floor, 0.0, 1.0, "0 <= dt_floor <= 1")?;
        check_range(
            "initial_fluctuation",
            self.initial_fluctuation,
            0.0,
            1.0e12,
            "0 <= initial_fluctuation <= 1e12",
        )?;
        if let Sizes::Bidisperse { ratio, fraction } = self.sizes {
            check_range(
                "ratio",
                ratio,
                1.0,
                10.0,
                "1 <= ratio <= 10 (large over small diameter)",
            )?;
            check_range(
                "fraction",
                fraction,
                0.0,
                1.0,
                "0 <= fraction <= 1 (number fraction of large disks)",
            )?;
        }
        if let Sizes::Uniform { max } = self.sizes {
            check_range(
                "max",
                max,
                1.0,
                10.0,
                "1 <= max <= 10 (largest over smallest diameter)",
            )?;
        }
        let n = self.n_disks();
        if n < 2 {
            return Err(Error::InvalidParameter {
                name: "nu",
                value: self.area_fraction,
                expected: format!(
                    "nu * L^2 / (pi/4) >= 1.5, so that the cell holds at least 2 disks (L = {})",
                    self.box_length
                ),
            });
        }
        if n > MAX_DISKS {
            return Err(Error::InvalidParameter {
                name: "L",
                value: self.box_length,
                expected: format!("at most {MAX_DISKS} disks (this scene has {n})"),
            });
        }
        Ok(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classic_tolerance_hits_the_papers_values() {
        assert_eq!(Params::classic_tolerance(0.1), 0.02);
        assert_eq!(Params::classic_tolerance(0.3), 0.01);
        assert_eq!(Params::classic_tolerance(0.6), 0.005);
        assert!(Params::classic_tolerance(0.45) < 0.01 && Params::classic_tolerance(0.45) > 0.005);
    }

    #[test]
    fn validate_names_the_parameter() {
        let bad = [
            (Params::new(0.0, 0.5, 20.0), "nu"),
            (Params::new(0.95, 0.5, 20.0), "nu"),
            (Params::new(0.3, 1.5, 20.0), "e"),
            (Params::new(0.3, 0.5, 3.0), "L"),
            (Params::new(0.3, f64::NAN, 20.0), "e"),
        ];
        for (p, name) in bad {
            match p.validate() {
                Err(Error::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
                other => panic!("expected an error for {name}, got {other:?}"),
            }
        }
        let mut p = Params::new(0.3, 0.5, 20.0);
        p.tolerance = 0.2;
        assert!(p.validate().is_err());
    }
}
