//! The impulse rule (SPEC section 3). A contact law is a type; the stepper is generic over it,
//! so each law gets its own inner loop.

use crate::neighbours::Contact;
use crate::state::DiskState;

/// What the collisions of one step (or of a batch of steps) add up to.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct CollisionSums {
    /// Collisions executed.
    pub count: u64,
    /// Of which first contacts.
    pub first: u64,
    /// Sum of r_ij (x) P_i over collisions: [11, 12, 21, 22], pressure-like sign.
    pub impulse_moment: [f64; 4],
    /// Sum of the overlaps d - |r_ij| at detection, over all and over first contacts.
    pub overlap_all: f64,
    pub overlap_first: f64,
    pub overlap_max: f64,
    /// Sum of the normal approach speeds g . k (impact velocities).
    pub impact_speed: f64,
}

impl CollisionSums {
    pub fn add(&mut self, o: &CollisionSums) {
        self.count += o.count;
        self.first += o.first;
        for k in 0..4 {
            self.impulse_moment[k] += o.impulse_moment[k];
        }
        self.overlap_all += o.overlap_all;
        self.overlap_first += o.overlap_first;
        self.overlap_max = self.overlap_max.max(o.overlap_max);
        self.impact_speed += o.impact_speed;
    }
}

/// A collision rule for a pair found in contact.
pub trait ContactLaw: Send + Sync {
    /// Apply the impulse to the pair if it still approaches with the present velocities, and
    /// add its contribution to `sums`. `contact` is the contact distance (d_i + d_j) / 2.
    fn collide(&self, c: &Contact, contact: f64, state: &mut DiskState, sums: &mut CollisionSums);
}

/// Smooth disks: a normal impulse with restitution e; tangential velocities are unchanged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Smooth {
    /// Normal coefficient of restitution e.
    pub restitution: f64,
}

impl ContactLaw for Smooth {
    #[inline]
    fn collide(&self, c: &Contact, contact: f64, s: &mut DiskState, sums: &mut CollisionSums) {
        let (i, j) = (c.i as usize, c.j as usize);
        let r = (c.dx * c.dx + c.dy * c.dy).sqrt();
        // k points from i to j; r_ij = r_i - r_j = -|r| k.
        let (kx, ky) = if r > 0.0 {
            (-c.dx / r, -c.dy / r)
        } else {
            (1.0, 0.0)
        };
        let gx = s.u[i] - s.u[j] + c.du;
        let gy = s.v[i] - s.v[j];
        let gk = gx * kx + gy * ky;
        if gk <= 0.0 {
            return; // an earlier impulse of this step already turned the pair apart
        }
        // Equal masses m = 1: reduced mass 1/2. P on i = -(1/2)(1 + e)(g . k) k.
        let p = 0.5 * (1.0 + self.restitution) * gk;
        s.u[i] -= p * kx;
        s.v[i] -= p * ky;
        s.u[j] += p * kx;
        s.v[j] += p * ky;
        // r_ij (x) P_i with r_ij = -contact k: contact p k k.
        let w = contact * p;
        sums.impulse_moment[0] += w * kx * kx;
        sums.impulse_moment[1] += w * kx * ky;
        sums.impulse_moment[2] += w * ky * kx;
        sums.impulse_moment[3] += w * ky * ky;
        sums.count += 1;
        sums.first += c.first as u64;
        sums.overlap_all += c.overlap;
        if c.first {
            sums.overlap_first += c.overlap;
        }
        sums.overlap_max = sums.overlap_max.max(c.overlap);
        sums.impact_speed += gk;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::LeesEdwards;
    use crate::neighbours::Contact;
    use proptest::prelude::*;

    fn pair(angle: f64, gap: f64, ui: [f64; 2], uj: [f64; 2]) -> (DiskState, Contact) {
        let r = 1.0 - gap;
        let (kx, ky) = (angle.cos(), angle.sin());
        let s = DiskState {
            x: vec![5.0, 5.0 + r * kx],
            y: vec![5.0, 5.0 + r * ky],
            u: vec![ui[0], uj[0]],
            v: vec![ui[1], uj[1]],
        };
        let le = LeesEdwards::new(10.0, 0.0);
        let sep = le.separation(s.x[0], s.y[0], s.x[1], s.y[1]);
        let c = Contact {
            i: 0,
            j: 1,
            dx: sep.dx,
            dy: sep.dy,
            du: 0.0,
            overlap: gap,
            first: true,
        };
        (s, c)
    }

    proptest! {
        #[test]
        fn prop_two_disk_collision_is_exact(
            angle in 0.0f64..std::f64::consts::TAU, e in 0.0f64..=1.0,
            a in -2.0f64..2.0, b in -2.0f64..2.0, c in -2.0f64..2.0, d in -2.0f64..2.0,
        ) {
            let (mut s, con) = pair(angle, 0.01, [a, b], [c, d]);
            let (kx, ky) = (angle.cos(), angle.sin());
            let (gx, gy) = (a - c, b - d);
            let gk = gx * kx + gy * ky;
            let mut sums = CollisionSums::default();
            Smooth { restitution: e }.collide(&con, 1.0, &mut s, &mut sums);
            if gk > 0.0 {
                // Exact outcome: c_i' = c_i - (1+e)/2 (g.k) k, c_j' = c_j + (1+e)/2 (g.k) k.
                let p = 0.5 * (1.0 + e) * gk;
                prop_assert!((s.u[0] - (a - p * kx)).abs() < 1e-12);
                prop_assert!((s.v[0] - (b - p * ky)).abs() < 1e-12);
                prop_assert!((s.u[1] - (c + p * kx)).abs() < 1e-12);
                prop_assert!((s.v[1] - (d + p * ky)).abs() < 1e-12);
                let gk_after = (s.u[0] - s.u[1]) * kx + (s.v[0] - s.v[1]) * ky;
                prop_assert!((gk_after + e * gk).abs() < 1e-12);
                // Tangential relative velocity unchanged.
                let gt = |s: &DiskState| (s.u[0] - s.u[1]) * -ky + (s.v[0] - s.v[1]) * kx;
                prop_assert!((gt(&s) - (gx * -ky + gy * kx)).abs() < 1e-12);
                let e_before = 0.5 * (a * a + b * b + c * c + d * d);
                let e_after = 0.5 * (s.u[0].powi(2) + s.v[0].powi(2) + s.u[1].powi(2) + s.v[1].powi(2));
                // Energy loss (m/4)(1 - e^2)(g.k)^2.
                prop_assert!((e_before - e_after - 0.25 * (1.0 - e * e) * gk * gk).abs() < 1e-12);
                prop_assert_eq!(sums.count, 1);
            } else {
                prop_assert_eq!(sums.count, 0);
                prop_assert_eq!((s.u[0], s.v[0], s.u[1], s.v[1]), (a, b, c, d));
            }
            prop_assert!((s.u[0] + s.u[1] - a - c).abs() < 1e-12);
            prop_assert!((s.v[0] + s.v[1] - b - d).abs() < 1e-12);
        }
    }
}
