//! Free flight between events, as pure functions of the numbers: when two disks touch, when a
//! disk leaves its cell, and what its peculiar velocity adds to the kinetic stress on the way.

/// Time s >= 0 after which two disks at relative position r = r_i - r_j, with relative velocity
/// g = c_i - c_j, touch (|r + g s| = d = 1) while approaching; infinite if they never do.
/// `slow` is the rounding level of r . g: a pair that approaches no faster is taken as not
/// approaching, since an impulse that small would not change its velocities at all.
///
/// Stable in finite precision (Bannerman, Strobl, Formella & Poeschel 2014): a pair that
/// rounding left overlapping collides now if it approaches, and never if it recedes (it is
/// separating already). Non-finite input gives NaN or infinity, never a finite time.
#[inline]
pub(super) fn contact_time(rx: f64, ry: f64, gx: f64, gy: f64, slow: f64) -> f64 {
    let b = rx * gx + ry * gy;
    if b >= -slow {
        return f64::INFINITY; // receding (or moving sideways): free flight never closes
    }
    let c = rx * rx + ry * ry - 1.0;
    if c <= 0.0 {
        return 0.0; // overlapping (by rounding) and approaching: now
    }
    let disc = b * b - (gx * gx + gy * gy) * c;
    if disc <= 0.0 {
        return f64::INFINITY; // passes by, or only grazes
    }
    // The smaller root of |r + g s|^2 = 1, in the form that does not cancel.
    c / (disc.sqrt() - b)
}

/// Time for a coordinate p in a cell [0, w) moving at speed s to leave it: 0 if rounding left
/// it outside already on the side it moves to, infinite if it does not move.
#[inline]
pub(super) fn leave_time(p: f64, s: f64, w: f64) -> f64 {
    if s > 0.0 {
        ((w - p) / s).max(0.0)
    } else if s < 0.0 {
        (p / -s).max(0.0)
    } else {
        f64::INFINITY
    }
}

/// Time integral of C C over a free flight of length h that starts with peculiar velocity
/// (cx, cy): [xx, xy, yy], exact. C_y is constant; C_x = cx - gamma cy t falls linearly, since
/// the disk keeps its lab velocity while the stream velocity at its height changes, so the
/// integral of C_x^2 is h (C_x(h/2)^2 + (gamma cy h)^2 / 12).
#[inline]
pub(super) fn kinetic_integral(cx: f64, cy: f64, gamma: f64, h: f64) -> [f64; 3] {
    let slope = gamma * cy * h;
    let mid = cx - 0.5 * slope;
    [
        h * (mid * mid + slope * slope / 12.0),
        h * mid * cy,
        h * cy * cy,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn head_on_pair_touches_when_the_gap_closes() {
        // Centres 3 apart closing at 2: the gap of 2 closes at s = 1.
        assert_eq!(contact_time(-3.0, 0.0, 2.0, 0.0, 0.0), 1.0);
        assert_eq!(contact_time(-3.0, 0.0, -2.0, 0.0, 0.0), f64::INFINITY);
        // Passing 1.5 apart sideways never touches.
        assert_eq!(contact_time(-3.0, 1.5, 2.0, 0.0, 0.0), f64::INFINITY);
    }

    #[test]
    fn overlap_from_rounding_collides_now_only_when_approaching() {
        assert_eq!(contact_time(-(1.0 - 1e-12), 0.0, 1.0, 0.0, 0.0), 0.0);
        assert_eq!(
            contact_time(-(1.0 - 1e-12), 0.0, -1.0, 0.0, 0.0),
            f64::INFINITY
        );
        // Approaching at the rounding level of the velocities: as good as not approaching.
        assert_eq!(contact_time(-1.0, 0.0, 1e-17, 0.0, 1e-15), f64::INFINITY);
        assert!(contact_time(f64::NAN, 0.0, 1.0, 0.0, 0.0).is_nan());
    }

    #[test]
    fn leave_time_clamps_to_now() {
        assert_eq!(leave_time(0.25, 0.5, 1.0), 1.5);
        assert_eq!(leave_time(0.25, -0.5, 1.0), 0.5);
        assert_eq!(leave_time(-1e-16, -0.5, 1.0), 0.0);
        assert_eq!(leave_time(1.0 + 1e-16, 0.5, 1.0), 0.0);
        assert_eq!(leave_time(0.5, 0.0, 1.0), f64::INFINITY);
    }

    proptest! {
        #[test]
        fn prop_contact_time_solves_the_quadratic(
            rx in -3.0f64..3.0, ry in -3.0f64..3.0, gx in -2.0f64..2.0, gy in -2.0f64..2.0,
        ) {
            prop_assume!(rx * rx + ry * ry > 1.0 + 1e-6);
            let s = contact_time(rx, ry, gx, gy, 0.0);
            if s.is_finite() {
                let (x, y) = (rx + gx * s, ry + gy * s);
                prop_assert!((x * x + y * y - 1.0).abs() < 1e-9);
                prop_assert!(x * gx + y * gy < 0.0, "approaching at contact");
            } else {
                // Never closer than 1: sample the path.
                for k in 0..200 {
                    let t = k as f64 * 0.05;
                    let (x, y) = (rx + gx * t, ry + gy * t);
                    prop_assert!(x * x + y * y > 1.0 - 1e-9);
                }
            }
        }

        #[test]
        fn prop_kinetic_integral_matches_quadrature(
            cx in -2.0f64..2.0, cy in -2.0f64..2.0, gamma in 0.0f64..3.0, h in 0.0f64..2.0,
        ) {
            let k = kinetic_integral(cx, cy, gamma, h);
            // Simpson's rule is exact for the quadratic C_x^2.
            let c = |t: f64| cx - gamma * cy * t;
            let xx = h / 6.0 * (c(0.0).powi(2) + 4.0 * c(h / 2.0).powi(2) + c(h).powi(2));
            let xy = h / 2.0 * (c(0.0) + c(h)) * cy;
            prop_assert!((k[0] - xx).abs() < 1e-12 * (1.0 + xx.abs()));
            prop_assert!((k[1] - xy).abs() < 1e-12 * (1.0 + xy.abs()));
            prop_assert!((k[2] - h * cy * cy).abs() < 1e-12);
        }
    }
}
