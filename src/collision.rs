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
    /// Take in one executed impulsive collision: its moment r_ij (x) P_i ([11, 12, 21, 22]) and
    /// its normal approach speed.
    #[inline]
    pub fn record(&mut self, c: &Contact, moment: [f64; 4], approach: f64) {
        for (m, add) in self.impulse_moment.iter_mut().zip(moment) {
            *m += add;
        }
        self.count += 1;
        self.first += c.first as u64;
        self.overlap_all += c.overlap;
        if c.first {
            self.overlap_first += c.overlap;
        }
        self.overlap_max = self.overlap_max.max(c.overlap);
        self.impact_speed += approach;
    }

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

/// What a contact law reads and changes: the velocities (and spins, for rough disks) of the run
/// of disk slots that starts at `base`, and every disk's diameter. The impulse pass gives each
/// block of cell rows the run of its own disks, so blocks that share no disk work side by side.
#[derive(Debug)]
pub struct Velocities<'a> {
    pub base: usize,
    pub u: &'a mut [f64],
    pub v: &'a mut [f64],
    /// Empty unless the disks spin.
    pub w: &'a mut [f64],
    /// Diameters of all disks (empty: all 1).
    pub d: &'a [f64],
}

impl<'a> Velocities<'a> {
    /// All disks of a state.
    pub fn of(s: &'a mut DiskState) -> Self {
        Self {
            base: 0,
            u: &mut s.u,
            v: &mut s.v,
            w: &mut s.w,
            d: &s.d,
        }
    }

    /// The slots before `at` (relative to `base`) and those from `at` on.
    pub fn split_at(self, at: usize) -> (Velocities<'a>, Velocities<'a>) {
        let (u0, u1) = self.u.split_at_mut(at);
        let (v0, v1) = self.v.split_at_mut(at);
        let (w0, w1) = if self.w.is_empty() {
            (Default::default(), Default::default())
        } else {
            self.w.split_at_mut(at)
        };
        let (base, d) = (self.base, self.d);
        (
            Velocities {
                base,
                u: u0,
                v: v0,
                w: w0,
                d,
            },
            Velocities {
                base: base + at,
                u: u1,
                v: v1,
                w: w1,
                d,
            },
        )
    }

    /// Mass of disk `k` (a disk number, not relative to `base`): d_k^2, 1 for equal disks.
    #[inline]
    pub fn mass(&self, k: usize) -> f64 {
        crate::state::mass(self.d, k)
    }

    /// The slots of a contact's disks in this run.
    #[inline]
    pub fn slots(&self, c: &Contact) -> (usize, usize) {
        (c.i as usize - self.base, c.j as usize - self.base)
    }
}

/// A collision rule for a pair found in contact.
pub trait ContactLaw: Send + Sync {
    /// Impulsive laws act on approaching pairs only; force laws on every overlapping pair.
    const IMPULSIVE: bool = true;
    /// The law needs angular velocities (`DiskState::w`).
    const SPINS: bool = false;

    /// Apply the impulse to the pair (impulsive laws: if it still approaches with the present
    /// velocities) and add its contribution to `sums`; `dt` is the step just taken.
    fn collide(&self, c: &Contact, dt: f64, s: &mut Velocities, sums: &mut CollisionSums);
}

/// |r_ij| and the unit vector k from i to j (r_ij = r_i - r_j = -|r_ij| k) of a contact.
#[inline]
fn normal(c: &Contact) -> (f64, f64, f64) {
    let r = (c.dx * c.dx + c.dy * c.dy).sqrt();
    if r > 0.0 {
        (r, -c.dx / r, -c.dy / r)
    } else {
        (0.0, 1.0, 0.0)
    }
}

/// Smooth disks: a normal impulse with restitution e; tangential velocities are unchanged.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Smooth {
    /// Normal coefficient of restitution e.
    pub restitution: f64,
}

impl ContactLaw for Smooth {
    #[inline]
    fn collide(&self, c: &Contact, _dt: f64, s: &mut Velocities, sums: &mut CollisionSums) {
        let (i, j) = s.slots(c);
        let (_, kx, ky) = normal(c);
        let gx = s.u[i] - s.u[j] + c.du;
        let gy = s.v[i] - s.v[j];
        let gk = gx * kx + gy * ky;
        if gk <= 0.0 {
            return; // an earlier impulse of this step already turned the pair apart
        }
        // P on i = -mu_ij (1 + e)(g . k) k with the reduced mass mu_ij = m_i m_j / (m_i + m_j)
        // (1/2 for equal disks of mass 1; masses d^2 otherwise).
        let (mi, mj) = (s.mass(c.i as usize), s.mass(c.j as usize));
        let p = mi * mj / (mi + mj) * (1.0 + self.restitution) * gk;
        s.u[i] -= p / mi * kx;
        s.v[i] -= p / mi * ky;
        s.u[j] += p / mj * kx;
        s.v[j] += p / mj * ky;
        // r_ij (x) P_i with r_ij = -sigma k: sigma p k k.
        let w = c.sigma * p;
        let moment = [w * kx * kx, w * kx * ky, w * ky * kx, w * ky * ky];
        sums.record(c, moment, gk);
    }
}

/// Soft disks (SPEC section 7): a linear spring-dashpot normal force k_n delta + gamma_n v_n
/// while the disks overlap by delta, applied as the impulse F dt of one fixed step.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpringDashpot {
    /// Spring constant k_n, in m gamma^2 (units of the scene).
    pub stiffness: f64,
    /// Dashpot coefficient gamma_n, in m gamma.
    pub damping: f64,
    /// The fixed step dt.
    pub dt: f64,
}

impl SpringDashpot {
    /// The ranges soft disks accept (`contact_time` None: chosen later by the caller).
    pub fn check(e: f64, contact_time: Option<f64>, steps_per_contact: f64) -> crate::Result<()> {
        use crate::error::check_range;
        if e.is_nan() || e <= 0.0 {
            return Err(crate::Error::InvalidParameter {
                name: "e",
                value: e,
                expected: "0 < e <= 1 for soft disks (e = 0 needs infinite damping)".into(),
            });
        }
        if let Some(tc) = contact_time {
            check_range(
                "contact_time",
                tc,
                1e-12,
                1e3,
                "1e-12 <= contact_time <= 1e3 (1/gamma)",
            )?;
        }
        check_range(
            "steps_per_contact",
            steps_per_contact,
            5.0,
            1e6,
            "5 <= steps_per_contact <= 1e6",
        )?;
        Ok(())
    }

    /// The spring and dashpot that give restitution `e` (0 < e <= 1) and contact time `t_c` for
    /// equal masses (m_eff = 1/2): e = exp(-pi eta / sqrt(w0^2 - eta^2)),
    /// t_c = pi / sqrt(w0^2 - eta^2), eta = gamma_n / (2 m_eff), w0^2 = k_n / m_eff.
    pub fn new(e: f64, contact_time: f64, steps_per_contact: f64) -> Self {
        let m_eff = 0.5;
        let eta = -e.ln() / contact_time;
        let wd = std::f64::consts::PI / contact_time;
        Self {
            stiffness: m_eff * (wd * wd + eta * eta),
            damping: 2.0 * m_eff * eta,
            dt: contact_time / steps_per_contact,
        }
    }
}

impl ContactLaw for SpringDashpot {
    const IMPULSIVE: bool = false;

    #[inline]
    fn collide(&self, c: &Contact, dt: f64, s: &mut Velocities, sums: &mut CollisionSums) {
        let (i, j) = s.slots(c);
        let r = (c.dx * c.dx + c.dy * c.dy).sqrt();
        if r == 0.0 {
            return;
        }
        let (nx, ny) = (c.dx / r, c.dy / r); // from j to i
        let gx = s.u[i] - s.u[j] + c.du;
        let gy = s.v[i] - s.v[j];
        let approach = -(gx * nx + gy * ny);
        let force = self.stiffness * c.overlap + self.damping * approach;
        let p = force * dt;
        s.u[i] += p * nx;
        s.v[i] += p * ny;
        s.u[j] -= p * nx;
        s.v[j] -= p * ny;
        // Virial r_ij (x) F_ij dt, pressure-like (positive for repulsion).
        let w = r * p;
        sums.impulse_moment[0] += w * nx * nx;
        sums.impulse_moment[1] += w * nx * ny;
        sums.impulse_moment[2] += w * ny * nx;
        sums.impulse_moment[3] += w * ny * ny;
        // A collision is counted when a contact begins.
        sums.count += c.first as u64;
        sums.first += c.first as u64;
        if c.first {
            sums.overlap_first += c.overlap;
            sums.impact_speed += approach;
        }
        sums.overlap_all += c.overlap;
        sums.overlap_max = sums.overlap_max.max(c.overlap);
    }
}

/// Rough disks (SPEC section 3, Walton's model): normal restitution e, Coulomb friction mu and
/// tangential restitution beta0, for uniform disks of diameter 1 and mass 1
/// (I = m R^2 / 2, K = 4 I / (m d^2) = 1/2).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Rough {
    pub restitution: f64,
    pub friction: f64,
    pub tangential_restitution: f64,
}

/// Moment of inertia of a uniform disk of diameter 1 and mass 1 (I = m R^2 / 2).
pub const DISK_INERTIA: f64 = 0.125;

impl Rough {
    pub fn new(
        restitution: f64,
        friction: f64,
        tangential_restitution: f64,
    ) -> crate::Result<Self> {
        use crate::error::check_range;
        check_range("mu", friction, 0.0, 1e6, "0 <= mu")?;
        check_range(
            "beta0",
            tangential_restitution,
            -1.0,
            1.0,
            "-1 <= beta0 <= 1",
        )?;
        Ok(Self {
            restitution,
            friction,
            tangential_restitution,
        })
    }

    /// The tangential restitution of a contact with normal approach `gk` and slip `gt`, for
    /// K = I / (m a^2) with lever arm a: beta0 when sticking, the Coulomb value when sliding
    /// (SPEC section 3).
    #[inline]
    pub fn beta(&self, gk: f64, gt: f64, k: f64) -> f64 {
        if gt == 0.0 {
            return self.tangential_restitution;
        }
        let coulomb =
            -1.0 + self.friction * (1.0 + self.restitution) * (1.0 + 1.0 / k) * gk / gt.abs();
        self.tangential_restitution.min(coulomb)
    }
}

impl ContactLaw for Rough {
    const SPINS: bool = true;

    #[inline]
    fn collide(&self, c: &Contact, _dt: f64, s: &mut Velocities, sums: &mut CollisionSums) {
        let (i, j) = s.slots(c);
        let (r, kx, ky) = normal(c);
        let (tx, ty) = (-ky, kx);
        let gx = s.u[i] - s.u[j] + c.du;
        let gy = s.v[i] - s.v[j];
        let gk = gx * kx + gy * ky;
        if gk <= 0.0 {
            return;
        }
        // The impulse acts at the contact point, half-way between the centres: lever arm
        // a = |r_ij| / 2 (= d/2 at touching), so angular momentum is conserved exactly even
        // for the overlapping pairs of the overlap method. K = I / (m a^2) (1/2 at touching).
        let a = 0.5 * r;
        let k = DISK_INERTIA / (a * a);
        let gt = gx * tx + gy * ty + a * (s.w[i] + s.w[j]);
        let beta = self.beta(gk, gt, k);
        // Impulse on i: normal -(1/2)(1+e) g.k k, tangential -(1/2)(1+beta) K/(1+K) g_t t.
        let pn = -0.5 * (1.0 + self.restitution) * gk;
        let pt = -0.5 * (1.0 + beta) * k / (1.0 + k) * gt;
        let (px, py) = (pn * kx + pt * tx, pn * ky + pt * ty);
        s.u[i] += px;
        s.v[i] += py;
        s.u[j] -= px;
        s.v[j] -= py;
        // Both spins turn the same way: the angular impulse (a k) x P_i = a pt on each, so no
        // spin passes from one disk to the other (the collisional couple stress is zero).
        let dw = a * pt / DISK_INERTIA;
        s.w[i] += dw;
        s.w[j] += dw;
        // r_ij (x) P_i with r_ij = -contact k: not symmetric once P has a tangential part.
        let (rx, ry) = (-c.sigma * kx, -c.sigma * ky);
        sums.record(c, [rx * px, rx * py, ry * px, ry * py], gk);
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
        let s = DiskState::new(
            vec![5.0, 5.0 + r * kx],
            vec![5.0, 5.0 + r * ky],
            vec![ui[0], uj[0]],
            vec![ui[1], uj[1]],
        );
        let le = LeesEdwards::new(10.0, 0.0);
        let sep = le.separation(s.x[0], s.y[0], s.x[1], s.y[1]);
        let c = Contact {
            i: 0,
            j: 1,
            dx: sep.dx,
            dy: sep.dy,
            du: 0.0,
            sigma: 1.0,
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
            Smooth { restitution: e }.collide(&con, 0.0, &mut Velocities::of(&mut s), &mut sums);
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
