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
    /// The image of j: r_ij = r_i - r_j - sy (D, L) - sx (L, 0) with [sx, sy] (D the offset).
    pub image: [i8; 2],
}

/// Rounding level of a relative velocity, relative to the speeds it is the difference of:
/// approaches slower than this count as rest (both hard-disk strategies).
pub const ROUNDING: f64 = 64.0 * f64::EPSILON;

/// How long before now a pair that overlaps (r = r_i - r_j, |r| < sigma) and moves with the
/// relative velocity g touched: the root tau >= 0 of |r - tau g| = sigma, in the form that does
/// not cancel (0 if the pair does not overlap, infinite if g = 0).
#[inline]
pub fn time_since_contact(rx: f64, ry: f64, gx: f64, gy: f64, sigma: f64) -> f64 {
    let c = rx * rx + ry * ry - sigma * sigma;
    if c >= 0.0 {
        return 0.0;
    }
    // a tau^2 - 2 b tau + c = 0 with c < 0: one positive root. b < 0 while approaching.
    let (a, b) = (gx * gx + gy * gy, rx * gx + ry * gy);
    let s = (b * b - a * c).sqrt();
    if b <= 0.0 {
        -c / (s - b)
    } else {
        (b + s) / a
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Flown back by tau, an overlapping pair is exactly in contact (to rounding).
        #[test]
        fn flown_back_by_tau_the_pair_touches(
            angle in 0.0..std::f64::consts::TAU,
            depth in 1e-6..0.5f64,
            gx in -10.0..10.0f64,
            gy in -10.0..10.0f64,
            sigma in 0.5..2.0f64,
        ) {
            let r = sigma * (1.0 - depth);
            let (rx, ry) = (r * angle.cos(), r * angle.sin());
            prop_assume!(gx * gx + gy * gy > 1e-6);
            let tau = time_since_contact(rx, ry, gx, gy, sigma);
            prop_assert!(tau >= 0.0 && tau.is_finite());
            let (cx, cy) = (rx - tau * gx, ry - tau * gy);
            let d = (cx * cx + cy * cy).sqrt();
            prop_assert!((d - sigma).abs() < 1e-9 * sigma * (1.0 + tau * (gx.abs() + gy.abs())));
        }
    }

    #[test]
    fn head_on_and_degenerate_cases() {
        // Centres 0.9 apart closing at 2: they touched 0.05 ago.
        assert!((time_since_contact(-0.9, 0.0, 2.0, 0.0, 1.0) - 0.05).abs() < 1e-15);
        assert_eq!(time_since_contact(-1.2, 0.0, 2.0, 0.0, 1.0), 0.0);
        assert_eq!(time_since_contact(-0.9, 0.0, 0.0, 0.0, 1.0), f64::INFINITY);
    }
}
