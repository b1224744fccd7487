//! Free flight between events, as pure functions of the numbers: when two disks touch, when a
//! disk leaves its cell, and what its peculiar velocity and spin add to the time integrals on
//! the way (the kinetic stress, the spin sums, the strips of the profile).

/// Time s >= 0 after which two disks at relative position r = r_i - r_j, with relative velocity
/// g = c_i - c_j, touch (|r + g s|^2 = `sigma2`, the contact distance squared) while
/// approaching; infinite if they never do.
/// `slow` is the rounding level of r . g: a pair that approaches no faster is taken as not
/// approaching, since an impulse that small would not change its velocities at all.
///
/// Stable in finite precision (Bannerman, Strobl, Formella & Poeschel 2014): a pair that
/// rounding left overlapping collides now if it approaches, and never if it recedes (it is
/// separating already). Non-finite input gives NaN or infinity, never a finite time.
#[inline]
pub(super) fn contact_time(rx: f64, ry: f64, gx: f64, gy: f64, slow: f64, sigma2: f64) -> f64 {
    // Every case computed and one taken by bit masks, without a branch: a candidate approaches
    // or not at random, and a mispredicted branch costs more than the root (a plain `if`
    // becomes a branch that skips the root).
    let b = rx * gx + ry * gy;
    let c = rx * rx + ry * ry - sigma2;
    let disc = b * b - (gx * gx + gy * gy) * c;
    // The smaller root of |r + g s|^2 = sigma2, in the form that does not cancel (NaN when
    // disc < 0, not taken then; kept NaN when disc is, as from an overflow).
    let root = c / (disc.sqrt() - b);
    // Passes by, or only grazes:
    let t = pick(disc <= 0.0, f64::INFINITY, root);
    // Overlapping (by rounding) and approaching: now.
    let t = pick(c <= 0.0, 0.0, t);
    // Receding (or moving sideways): free flight never closes.
    pick(b >= -slow, f64::INFINITY, t)
}

/// `if cond { a } else { b }` by bit masks.
#[inline(always)]
pub(super) fn pick(cond: bool, a: f64, b: f64) -> f64 {
    let m = (cond as u64).wrapping_neg();
    f64::from_bits((a.to_bits() & m) | (b.to_bits() & !m))
}

/// Time for a coordinate p in a cell [0, w) moving at speed s to leave it: 0 if rounding left
/// it outside already on the side it moves to, infinite if it does not move. Without a
/// branch (the sign of s is a coin toss).
#[inline]
pub(super) fn leave_time(p: f64, s: f64, w: f64) -> f64 {
    let ahead = pick(s > 0.0, w - p, p);
    let t = (ahead / s.abs()).max(0.0);
    pick(s.abs() > 0.0, t, f64::INFINITY) // not for 0 nor NaN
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

/// Time integral of w, w^2, C_x w, C_y w over a free flight of length h that starts with
/// peculiar velocity (cx, cy) and spin w (constant in flight), exact: C_x falls linearly as in
/// `kinetic_integral`, so its mean is its value at h/2.
#[inline]
pub(super) fn spin_integral(cx: f64, cy: f64, w: f64, gamma: f64, h: f64) -> [f64; 4] {
    let mid = cx - 0.5 * gamma * cy * h;
    let hw = h * w;
    [hw, hw * w, hw * mid, hw * cy]
}

/// Time integral of [1, C_x, C_y, C_x C_x, C_x C_y, C_y C_y] over a free flight of length h
/// that starts with peculiar velocity (cx, cy), exact (see `kinetic_integral`).
#[inline]
pub(super) fn moment_integral(cx: f64, cy: f64, gamma: f64, h: f64) -> [f64; 6] {
    let mid = cx - 0.5 * gamma * cy * h;
    let [xx, xy, yy] = kinetic_integral(cx, cy, gamma, h);
    [h, h * mid, h * cy, xx, xy, yy]
}

/// Add m times `moment_integral` of a flight of length h from height y (velocity v, peculiar
/// velocity (cx, v) at the start) to the strips of `sums` (strip k holds y in
/// [k L/n, (k+1) L/n), taken modulo L), split exactly where the flight crosses a strip boundary.
#[allow(clippy::too_many_arguments)]
pub(super) fn add_to_strips(
    sums: &mut [[f64; 6]],
    l: f64,
    y: f64,
    v: f64,
    cx: f64,
    gamma: f64,
    h: f64,
    m: f64,
) {
    let n = sums.len();
    let width = l / n as f64;
    let mut add = |k: i64, c: f64, dt: f64| {
        let strip = &mut sums[k.rem_euclid(n as i64) as usize];
        for (s, f) in strip.iter_mut().zip(moment_integral(c, v, gamma, dt)) {
            *s += m * f;
        }
    };
    let mut k = (y / width).floor() as i64;
    if v == 0.0 || n == 1 || !(h * v).is_finite() {
        return add(k, cx, h);
    }
    // From boundary to boundary: each segment starts at time s with C_x = cx - gamma v s.
    let (mut s, mut yk, step) = (0.0, y, if v > 0.0 { 1 } else { -1 });
    loop {
        let edge = (k + (v > 0.0) as i64) as f64 * width;
        let ds = ((edge - yk) / v).max(0.0);
        let c = cx - gamma * v * s;
        if s + ds >= h {
            return add(k, c, h - s);
        }
        add(k, c, ds);
        (s, yk, k) = (s + ds, edge, k + step);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn head_on_pair_touches_when_the_gap_closes() {
        // Centres 3 apart closing at 2: the gap of 2 closes at s = 1.
        assert_eq!(contact_time(-3.0, 0.0, 2.0, 0.0, 0.0, 1.0), 1.0);
        assert_eq!(contact_time(-3.0, 0.0, -2.0, 0.0, 0.0, 1.0), f64::INFINITY);
        // Passing 1.5 apart sideways never touches.
        assert_eq!(contact_time(-3.0, 1.5, 2.0, 0.0, 0.0, 1.0), f64::INFINITY);
    }

    #[test]
    fn overlap_from_rounding_collides_now_only_when_approaching() {
        assert_eq!(contact_time(-(1.0 - 1e-12), 0.0, 1.0, 0.0, 0.0, 1.0), 0.0);
        assert_eq!(
            contact_time(-(1.0 - 1e-12), 0.0, -1.0, 0.0, 0.0, 1.0),
            f64::INFINITY
        );
        // Approaching at the rounding level of the velocities: as good as not approaching.
        assert_eq!(
            contact_time(-1.0, 0.0, 1e-17, 0.0, 1e-15, 1.0),
            f64::INFINITY
        );
        assert!(contact_time(f64::NAN, 0.0, 1.0, 0.0, 0.0, 1.0).is_nan());
    }

    #[test]
    fn leave_time_clamps_to_now() {
        assert_eq!(leave_time(0.25, 0.5, 1.0), 1.5);
        assert_eq!(leave_time(0.25, -0.5, 1.0), 0.5);
        assert_eq!(leave_time(-1e-16, -0.5, 1.0), 0.0);
        assert_eq!(leave_time(1.0 + 1e-16, 0.5, 1.0), 0.0);
        assert_eq!(leave_time(0.5, 0.0, 1.0), f64::INFINITY);
    }

    /// `contact_time` and `leave_time` as plain branches: the cases one after the other.
    fn contact_time_by_cases(rx: f64, ry: f64, gx: f64, gy: f64, slow: f64, s2: f64) -> f64 {
        let b = rx * gx + ry * gy;
        if b >= -slow {
            return f64::INFINITY;
        }
        let c = rx * rx + ry * ry - s2;
        if c <= 0.0 {
            return 0.0;
        }
        let disc = b * b - (gx * gx + gy * gy) * c;
        if disc <= 0.0 {
            return f64::INFINITY;
        }
        c / (disc.sqrt() - b)
    }

    fn leave_time_by_cases(p: f64, s: f64, w: f64) -> f64 {
        if s > 0.0 {
            ((w - p) / s).max(0.0)
        } else if s < 0.0 {
            (p / -s).max(0.0)
        } else {
            f64::INFINITY
        }
    }

    /// Numbers of every kind: ordinary, tiny, huge, zero, non-finite.
    fn any_number() -> impl Strategy<Value = f64> {
        prop_oneof![
            4 => -3.0f64..3.0,
            1 => -1e-300f64..1e-300,
            1 => prop_oneof![Just(1e300), Just(-1e300), Just(1e155), Just(-1e155)],
            1 => prop_oneof![Just(0.0), Just(-0.0), Just(1.0), Just(-1.0)],
            1 => prop_oneof![Just(f64::INFINITY), Just(f64::NEG_INFINITY), Just(f64::NAN)],
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(5000))]
        /// The branch-free forms give the bits of the plain ones, non-finite input included.
        #[test]
        fn prop_branch_free_forms_are_the_cases_bit_for_bit(
            rx in any_number(), ry in any_number(), gx in any_number(), gy in any_number(),
            slow in prop_oneof![Just(0.0), 0.0f64..1e-12], s2 in prop_oneof![Just(1.0), 0.25f64..4.0],
        ) {
            let (a, b) = (contact_time(rx, ry, gx, gy, slow, s2), contact_time_by_cases(rx, ry, gx, gy, slow, s2));
            prop_assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()), "{a} {b}");
            let w = s2;
            let (a, b) = (leave_time(rx, gx, w), leave_time_by_cases(rx, gx, w));
            prop_assert_eq!(a.to_bits(), b.to_bits());
        }
    }

    proptest! {
        #[test]
        fn prop_contact_time_solves_the_quadratic(
            rx in -3.0f64..3.0, ry in -3.0f64..3.0, gx in -2.0f64..2.0, gy in -2.0f64..2.0,
            sigma in prop_oneof![Just(1.0), 0.5f64..2.0],
        ) {
            let s2 = sigma * sigma;
            prop_assume!(rx * rx + ry * ry > s2 + 1e-6);
            let s = contact_time(rx, ry, gx, gy, 0.0, s2);
            if s.is_finite() {
                let (x, y) = (rx + gx * s, ry + gy * s);
                prop_assert!((x * x + y * y - s2).abs() < 1e-9);
                prop_assert!(x * gx + y * gy < 0.0, "approaching at contact");
            } else {
                // Never closer than 1: sample the path.
                for k in 0..200 {
                    let t = k as f64 * 0.05;
                    let (x, y) = (rx + gx * t, ry + gy * t);
                    prop_assert!(x * x + y * y > s2 - 1e-9);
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

    proptest! {
        #[test]
        fn prop_spin_and_strip_integrals_match_quadrature(
            cx in -2.0f64..2.0, cy in -2.0f64..2.0, w in -2.0f64..2.0, gamma in 0.0f64..3.0,
            h in 0.0f64..2.0, y in 0.0f64..10.0, strips in 1usize..40, m in 0.5f64..4.0,
        ) {
            let c = |t: f64| cx - gamma * cy * t;
            let sp = spin_integral(cx, cy, w, gamma, h);
            let cxw = h / 2.0 * (c(0.0) + c(h)) * w;
            prop_assert!((sp[0] - h * w).abs() < 1e-12 && (sp[1] - h * w * w).abs() < 1e-12);
            prop_assert!((sp[2] - cxw).abs() < 1e-12 * (1.0 + cxw.abs()));
            prop_assert!((sp[3] - h * cy * w).abs() < 1e-12);
            // Strips: fine midpoint quadrature of the flight against the exact split.
            let l = 10.0;
            let mut sums = vec![[0.0; 6]; strips];
            add_to_strips(&mut sums, l, y, cy, cx, gamma, h, m);
            let mut quad = vec![[0.0; 6]; strips];
            let k = 20_000;
            for q in 0..k {
                let t = (q as f64 + 0.5) * h / k as f64;
                let yy = (y + cy * t).rem_euclid(l);
                let s = ((yy / l * strips as f64) as usize).min(strips - 1);
                let (a, b) = (c(t), cy);
                for (o, f) in quad[s].iter_mut().zip([1.0, a, b, a * a, a * b, b * b]) {
                    *o += m * f * h / k as f64;
                }
            }
            let total: f64 = sums.iter().map(|s| s[0]).sum();
            prop_assert!((total - m * h).abs() < 1e-9 * (1.0 + m * h));
            for (a, b) in sums.iter().zip(&quad) {
                for f in 0..6 {
                    prop_assert!((a[f] - b[f]).abs() < 2e-3 * (1.0 + m * h * 25.0), "{:?} {:?}", a, b);
                }
            }
        }
    }
}
