//! The sliding periodic cell (Lees-Edwards), SPEC section 2.

/// A square periodic cell of side `box_length` whose image rows above and below slide at
/// `+/- shear_rate * box_length` in x. The offset D is kept wrapped in [0, L).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LeesEdwards {
    /// Side L of the square cell, in d.
    pub box_length: f64,
    /// Shear rate gamma (the mean velocity is gamma (y - L/2) along x).
    pub shear_rate: f64,
    /// Offset D of the upper image row, in [0, L).
    pub offset: f64,
}

/// Separation r_i - r_j through the nearest image, and the velocity shift of that image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Separation {
    pub dx: f64,
    pub dy: f64,
    /// Add to u_i - u_j to get the x relative velocity with j's image (0 or -/+ gamma L).
    pub du: f64,
}

impl LeesEdwards {
    pub fn new(box_length: f64, shear_rate: f64) -> Self {
        Self {
            box_length,
            shear_rate,
            offset: 0.0,
        }
    }

    /// Velocity jump between neighbouring image rows, gamma L.
    #[inline]
    pub fn image_velocity(&self) -> f64 {
        self.shear_rate * self.box_length
    }

    /// Mean (streaming) velocity at height y: gamma (y - L/2).
    #[inline]
    pub fn stream_velocity(&self, y: f64) -> f64 {
        self.shear_rate * (y - 0.5 * self.box_length)
    }

    /// Time until the offset next returns to zero (infinite without shear).
    pub fn time_to_zero_offset(&self) -> f64 {
        let speed = self.image_velocity();
        if speed > 0.0 {
            (self.box_length - self.offset) / speed
        } else {
            f64::INFINITY
        }
    }

    /// Advance the offset by `dt`, wrapped into [0, L).
    pub fn advance(&mut self, dt: f64) {
        let l = self.box_length;
        let mut d = self.offset + self.image_velocity() * dt;
        d -= l * (d / l).floor();
        self.offset = if d >= l { 0.0 } else { d };
    }

    /// Minimum-image separation r_i - r_j: correct for the sliding rows first, then wrap x.
    #[inline]
    pub fn separation(&self, xi: f64, yi: f64, xj: f64, yj: f64) -> Separation {
        let l = self.box_length;
        let mut dx = xi - xj;
        let mut dy = yi - yj;
        let mut du = 0.0;
        if dy > 0.5 * l {
            dy -= l;
            dx -= self.offset;
            du = -self.image_velocity();
        } else if dy < -0.5 * l {
            dy += l;
            dx += self.offset;
            du = self.image_velocity();
        }
        dx -= l * (dx / l).round();
        Separation { dx, dy, du }
    }

    /// Bring a disk that left the cell back in: through the top or bottom it is shifted by the
    /// offset and its x velocity jumps by -/+ gamma L, so its peculiar velocity is unchanged.
    #[inline]
    pub fn wrap(&self, x: &mut f64, y: &mut f64, u: &mut f64) {
        let l = self.box_length;
        if *y >= l {
            *y -= l;
            *x -= self.offset;
            *u -= self.image_velocity();
        } else if *y < 0.0 {
            let up = *y + l;
            if up < l {
                *y = up;
                *x += self.offset;
                *u += self.image_velocity();
            } else {
                // Below the bottom by less than half an ulp of L: the disk is at y = 0.
                *y = 0.0;
            }
        }
        // A disk moves far less than L in one step, so one correction in y is enough; x may
        // be off by up to 2L after the shift.
        *x = wrap_coordinate(*x, l);
        *y = wrap_coordinate(*y, l);
    }
}

/// Check a given state (every coordinate finite) and wrap every disk into the cell.
pub fn wrap_state(le: &LeesEdwards, s: &mut crate::state::DiskState) -> crate::Result<()> {
    for k in 0..s.len() {
        if ![s.x[k], s.y[k], s.u[k], s.v[k]]
            .iter()
            .all(|c| c.is_finite())
        {
            return Err(crate::Error::NonFinite { step: 0, disk: k });
        }
        le.wrap(&mut s.x[k], &mut s.y[k], &mut s.u[k]);
    }
    Ok(())
}

/// `v` modulo `l`, in [0, l) even when rounding would give exactly `l`.
#[inline]
pub fn wrap_coordinate(v: f64, l: f64) -> f64 {
    if (0.0..l).contains(&v) {
        return v;
    }
    let w = v - l * (v / l).floor();
    if w >= l || w < 0.0 {
        0.0
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Brute force over the 9 images of j: the nearest one.
    fn brute(le: &LeesEdwards, xi: f64, yi: f64, xj: f64, yj: f64) -> (f64, f64, f64) {
        let l = le.box_length;
        let mut best = (f64::INFINITY, 0.0, 0.0, 0.0);
        for row in -1i32..=1 {
            for col in -1i32..=1 {
                let xj_img = xj + row as f64 * le.offset + col as f64 * l;
                let yj_img = yj + row as f64 * l;
                // x wrap of the shifted row may need one more column
                for extra in -1i32..=1 {
                    let xx = xj_img + extra as f64 * l;
                    let (dx, dy) = (xi - xx, yi - yj_img);
                    let r2 = dx * dx + dy * dy;
                    if r2 < best.0 {
                        best = (r2, dx, dy, -(row as f64) * le.image_velocity());
                    }
                }
            }
        }
        (best.1, best.2, best.3)
    }

    proptest! {
        #[test]
        fn prop_separation_is_nearest_image(
            l in 4.0f64..200.0, frac in 0.0f64..1.0,
            a in 0.0f64..1.0, b in 0.0f64..1.0, c in 0.0f64..1.0, d in 0.0f64..1.0,
        ) {
            let mut le = LeesEdwards::new(l, 1.0);
            le.offset = frac * l;
            let (xi, yi, xj, yj) = (a * l, b * l, c * l, d * l);
            let s = le.separation(xi, yi, xj, yj);
            let (bx, by, bu) = brute(&le, xi, yi, xj, yj);
            let r2 = s.dx * s.dx + s.dy * s.dy;
            // Close pairs (the only ones that collide) must get exactly the nearest image.
            if bx * bx + by * by < (0.25 * l).powi(2) {
                prop_assert!((s.dx - bx).abs() < 1e-9 && (s.dy - by).abs() < 1e-9);
                prop_assert_eq!(s.du, bu);
            }
            prop_assert!(s.dx.abs() <= 0.5 * l + 1e-9 && s.dy.abs() <= 0.5 * l + 1e-9);
            prop_assert!(r2.is_finite());
        }

        #[test]
        fn prop_separation_is_antisymmetric(
            l in 4.0f64..200.0, frac in 0.0f64..1.0,
            a in 0.0f64..1.0, b in 0.0f64..1.0, c in 0.0f64..1.0, d in 0.0f64..1.0,
        ) {
            let mut le = LeesEdwards::new(l, 0.7);
            le.offset = frac * l;
            let s = le.separation(a * l, b * l, c * l, d * l);
            let t = le.separation(c * l, d * l, a * l, b * l);
            if (b - d).abs() != 0.5 && (s.dx.abs() - 0.5 * l).abs() > 1e-9 {
                prop_assert!((s.dx + t.dx).abs() < 1e-9);
                prop_assert!((s.dy + t.dy).abs() < 1e-9);
                prop_assert_eq!(s.du, -t.du);
            }
        }

        #[test]
        fn prop_wrap_keeps_peculiar_velocity(
            l in 4.0f64..200.0, frac in 0.0f64..1.0, x in 0.0f64..1.0, dy in -0.5f64..0.5, c in -3.0f64..3.0,
        ) {
            let mut le = LeesEdwards::new(l, 1.3);
            le.offset = frac * l;
            let (mut xw, mut yw) = (x * l, if dy >= 0.0 { l + dy } else { dy });
            let mut u = le.stream_velocity(yw) + c;
            let y_before = yw;
            le.wrap(&mut xw, &mut yw, &mut u);
            prop_assert!((0.0..l).contains(&xw) && (0.0..l).contains(&yw));
            prop_assert!((u - le.stream_velocity(yw) - c).abs() < 1e-9 * (1.0 + le.image_velocity()));
            prop_assert!((yw - y_before).abs() > 0.4 * l || dy == 0.0);
        }
    }

    #[test]
    fn offset_stays_wrapped() {
        let mut le = LeesEdwards::new(10.0, 1.0);
        for _ in 0..100_000 {
            le.advance(0.0137);
            assert!((0.0..10.0).contains(&le.offset));
        }
        // 1370 strain units: the offset is (1370 mod 1) * L = 0 up to rounding.
        let expect = 0.0;
        let d = le.offset.min(10.0 - le.offset);
        assert!((d - expect).abs() < 1e-6, "offset {}", le.offset);
    }

    #[test]
    fn wrap_coordinate_never_returns_l() {
        assert_eq!(wrap_coordinate(-1e-18, 5.0), 0.0);
        assert_eq!(wrap_coordinate(5.0, 5.0), 0.0);
        assert!((wrap_coordinate(12.5, 5.0) - 2.5).abs() < 1e-12);
    }
}
