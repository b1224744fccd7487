//! The impulse rule (SPEC section 3). A contact law is a type; the stepper is generic over it,
//! so each law gets its own inner loop.

use crate::geometry::contact::Contact;
use crate::physics::sums::CollisionSums;
use crate::state::DiskState;

/// What a contact law reads and changes: the velocities (and spins, for rough disks) of the run
/// of disk slots that starts at `base`, and every disk's diameter. The impulse pass gives each
/// block of cell rows the run of its own disks, so blocks that share no disk work side by side;
/// the run's positions come with it (the laws do not touch them; the contact-time correction
/// moves them, and x is empty without it).
#[derive(Debug)]
pub struct Velocities<'a> {
    pub base: usize,
    pub u: &'a mut [f64],
    pub v: &'a mut [f64],
    /// Empty unless the disks spin.
    pub w: &'a mut [f64],
    /// Diameters of all disks (empty: all 1).
    pub d: &'a [f64],
    /// Empty unless the step is corrected to the contact instants.
    pub x: &'a mut [f64],
    pub y: &'a mut [f64],
    /// Corrected steps: the time of each disk's last collision (else empty).
    pub last: &'a mut [f64],
}

/// `s` split at `at`, or two empty slices if `s` is empty.
fn split_or_empty(s: &mut [f64], at: usize) -> (&mut [f64], &mut [f64]) {
    if s.is_empty() {
        (Default::default(), Default::default())
    } else {
        s.split_at_mut(at)
    }
}

impl<'a> Velocities<'a> {
    /// All disks of a state (without the positions).
    pub fn of(s: &'a mut DiskState) -> Self {
        Self {
            base: 0,
            u: &mut s.u,
            v: &mut s.v,
            w: &mut s.w,
            d: &s.d,
            x: Default::default(),
            y: &mut s.y,
            last: Default::default(),
        }
    }

    /// The slots before `at` (relative to `base`) and those from `at` on.
    pub fn split_at(self, at: usize) -> (Velocities<'a>, Velocities<'a>) {
        let (u0, u1) = self.u.split_at_mut(at);
        let (v0, v1) = self.v.split_at_mut(at);
        let (w0, w1) = split_or_empty(self.w, at);
        let (x0, x1) = split_or_empty(self.x, at);
        let (y0, y1) = split_or_empty(self.y, at);
        let (t0, t1) = split_or_empty(self.last, at);
        let (base, d) = (self.base, self.d);
        (
            Velocities {
                base,
                u: u0,
                v: v0,
                w: w0,
                d,
                x: x0,
                y: y0,
                last: t0,
            },
            Velocities {
                base: base + at,
                u: u1,
                v: v1,
                w: w1,
                d,
                x: x1,
                y: y1,
                last: t1,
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

/// |r| and the unit vector k = -r / |r| from i to j, for r = r_i - r_j ((1, 0) if r = 0).
#[inline]
fn unit_normal(dx: f64, dy: f64) -> (f64, f64, f64) {
    let r = (dx * dx + dy * dy).sqrt();
    if r > 0.0 {
        (r, -dx / r, -dy / r)
    } else {
        (0.0, 1.0, 0.0)
    }
}

/// Smooth disks: a normal impulse with restitution e; tangential velocities are unchanged.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Smooth {
    /// Normal coefficient of restitution e.
    pub restitution: f64,
    /// Impact speed v0 below which a collision is elastic (0: none is).
    pub elastic_below: f64,
}

impl Smooth {
    /// Restitution e at every impact speed.
    pub fn new(restitution: f64) -> Self {
        Self {
            restitution,
            elastic_below: 0.0,
        }
    }
}

impl ContactLaw for Smooth {
    #[inline(always)]
    fn collide(&self, c: &Contact, _dt: f64, s: &mut Velocities, sums: &mut CollisionSums) {
        let (i, j) = s.slots(c);
        let (mi, mj) = (s.mass(c.i as usize), s.mass(c.j as usize));
        let g = [s.u[i] - s.u[j] + c.du, s.v[i] - s.v[j]];
        // None: an earlier impulse of this step already turned the pair apart.
        let Some(hit) = smooth_impulse(
            [c.dx, c.dy],
            g,
            self.restitution,
            self.elastic_below,
            mi,
            mj,
        ) else {
            return;
        };
        let (kx, ky, p) = (hit.kx, hit.ky, hit.p);
        s.u[i] -= p / mi * kx;
        s.v[i] -= p / mi * ky;
        s.u[j] += p / mj * kx;
        s.v[j] += p / mj * ky;
        sums.record(c, hit.moment(c.sigma), hit.gk);
    }
}

/// The impulse of a smooth collision (SPEC section 3): along k, the unit vector from i to j.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Impulse {
    pub kx: f64,
    pub ky: f64,
    /// Normal approach speed g . k > 0.
    pub gk: f64,
    /// The impulse on i is -p k, on j +p k.
    pub p: f64,
}

impl Impulse {
    /// r_ij (x) P_i ([11, 12, 21, 22]) for contact distance `sigma` (r_ij = -sigma k).
    #[inline]
    pub fn moment(&self, sigma: f64) -> [f64; 4] {
        let w = sigma * self.p;
        let (kx, ky) = (self.kx, self.ky);
        [w * kx * kx, w * kx * ky, w * ky * kx, w * ky * ky]
    }
}

/// The one smooth-impulse kernel of both hard-disk strategies. For r = r_i - r_j and the
/// relative velocity g = c_i - c_j of a pair in contact, masses m_i and m_j:
/// k = -r / |r|, p = mu_ij (1 + e) g . k with the reduced mass mu_ij = m_i m_j / (m_i + m_j)
/// (1/2 for equal disks of mass 1); e is 1 for impact speeds g . k below `v0` (the
/// regularisation of DEM and experiments against inelastic collapse; 0: never). None if the
/// pair does not approach.
#[inline]
pub fn smooth_impulse(
    r: [f64; 2],
    g: [f64; 2],
    e: f64,
    v0: f64,
    mi: f64,
    mj: f64,
) -> Option<Impulse> {
    let (_, kx, ky) = unit_normal(r[0], r[1]);
    let gk = g[0] * kx + g[1] * ky;
    let e = if gk < v0 { 1.0 } else { e };
    (gk > 0.0).then(|| Impulse {
        kx,
        ky,
        gk,
        p: mi * mj / (mi + mj) * (1.0 + e) * gk,
    })
}

/// Soft disks (SPEC section 7): a linear spring-dashpot normal force k_n delta + gamma_n v_n
/// while the disks overlap by delta = (d_i + d_j)/2 - |r_ij|, applied as the impulse F dt of one
/// fixed step.
///
/// Every pair has the same restitution e and contact time t_c whatever its masses: with
/// m_eff = m_i m_j / (m_i + m_j) (masses d^2), SPEC 7's e = exp(-pi eta / sqrt(w0^2 - eta^2))
/// and t_c = pi / sqrt(w0^2 - eta^2) depend on eta = gamma_n / (2 m_eff) and
/// w0^2 = k_n / m_eff alone, so the pair's k_n and gamma_n are `stiffness` and `damping` (those
/// of equal disks, m_eff = 1/2) times 2 m_eff, and its velocities change by p/m_i and p/m_j.
/// Equal disks (no diameters) take the m_eff = 1/2 path unscaled.
///
/// Rough soft disks need a tangential spring-slider with its own stiffness and its own
/// contact-time scale; the impulsive Walton rule has no such parameters, so the combination is
/// refused (there is no soft rough law).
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
    /// Steps of the soft integration a contact lasts, unless given.
    pub const DEFAULT_STEPS_PER_CONTACT: f64 = 50.0;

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
        // The dashpot damps the relative velocity by eta dt = -ln(e) / steps_per_contact in one
        // step; the explicit step is stable (and the contact resolved) only while that is small.
        let e_min = (-0.5 * steps_per_contact).exp();
        if e < e_min {
            return Err(crate::Error::InvalidParameter {
                name: "e",
                value: e,
                expected: format!(
                    "e >= exp(-steps_per_contact / 2) = {e_min:.3e} for soft disks at \
                     steps_per_contact = {steps_per_contact} (the dashpot would damp more \
                     than half the relative velocity in one step)"
                ),
            });
        }
        Ok(())
    }

    /// The spring and dashpot that give restitution `e` (0 < e <= 1) and contact time `t_c` for
    /// equal masses (m_eff = 1/2): e = exp(-pi eta / sqrt(w0^2 - eta^2)),
    /// t_c = pi / sqrt(w0^2 - eta^2), eta = gamma_n / (2 m_eff), w0^2 = k_n / m_eff; other
    /// pairs scale both by 2 m_eff in `collide`.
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
        let p = if s.d.is_empty() {
            let p = force * dt;
            s.u[i] += p * nx;
            s.v[i] += p * ny;
            s.u[j] -= p * nx;
            s.v[j] -= p * ny;
            p
        } else {
            // k_n and gamma_n scale with m_eff (2 m_eff = 1 for equal disks): e and t_c stay.
            let (mi, mj) = (s.mass(c.i as usize), s.mass(c.j as usize));
            let p = 2.0 * mi * mj / (mi + mj) * force * dt;
            s.u[i] += p / mi * nx;
            s.v[i] += p / mi * ny;
            s.u[j] -= p / mj * nx;
            s.v[j] -= p / mj * ny;
            p
        };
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
        check_range("mu", friction, 0.0, 1e6, "0 <= mu <= 1e6")?;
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
    /// equal disks with K = I / (m a^2) and lever arm a: beta0 when sticking, the Coulomb value
    /// when sliding (SPEC section 3).
    #[inline]
    pub fn beta(&self, gk: f64, gt: f64, k: f64) -> f64 {
        self.beta_for(gk, gt, 1.0 + 1.0 / k)
    }

    /// As `beta`, for the ratio m_n / m_t of the normal and tangential effective masses
    /// (1 + 1/K for equal disks): a sliding contact has |P_t| = mu |P_n|.
    #[inline]
    fn beta_for(&self, gk: f64, gt: f64, mass_ratio: f64) -> f64 {
        if gt == 0.0 {
            return self.tangential_restitution;
        }
        let coulomb = -1.0 + self.friction * (1.0 + self.restitution) * mass_ratio * gk / gt.abs();
        self.tangential_restitution.min(coulomb)
    }

    /// The one rough-impulse kernel of both hard-disk strategies (Walton's rule). For
    /// r = r_i - r_j, the relative velocity g = c_i - c_j of the centres and the spins w_i, w_j
    /// of a pair in contact, with diameters `sizes` (None: equal disks of diameter 1, mass 1):
    /// the impulse acts at the contact point, which divides |r| in the ratio of the radii
    /// (lever arms a_i = |r| d_i / (d_i + d_j), a_j likewise), so angular momentum is conserved
    /// exactly even for the overlapping pairs of the overlap method. With masses m = d^2 and
    /// inertias I = m d^2 / 8, 1/m_n = 1/m_i + 1/m_j and 1/m_t = 1/m_n + a_i^2/I_i + a_j^2/I_j,
    /// the impulse on i is -m_n (1 + e) (g . k) k - m_t (1 + beta) g_t t, with the slip
    /// g_t = g . t + a_i w_i + a_j w_j, t = (-k_y, k_x). None if the pair does not approach.
    #[inline]
    pub fn impulse(
        &self,
        r: [f64; 2],
        g: [f64; 2],
        w: [f64; 2],
        sizes: Option<[f64; 2]>,
    ) -> Option<RoughImpulse> {
        let (r, kx, ky) = unit_normal(r[0], r[1]);
        let (tx, ty) = (-ky, kx);
        let gk = g[0] * kx + g[1] * ky;
        if gk <= 0.0 {
            return None;
        }
        let e = self.restitution;
        let Some([di, dj]) = sizes else {
            // Equal disks: a = |r| / 2 (d/2 at touching), K = I / (m a^2) (1/2 at touching).
            let a = 0.5 * r;
            let k = DISK_INERTIA / (a * a);
            let gt = g[0] * tx + g[1] * ty + a * (w[0] + w[1]);
            let beta = self.beta(gk, gt, k);
            let pn = -0.5 * (1.0 + e) * gk;
            let pt = -0.5 * (1.0 + beta) * k / (1.0 + k) * gt;
            // Both spins turn the same way: the angular impulse (a k) x P_i = a pt on each.
            let dw = a * pt / DISK_INERTIA;
            return Some(RoughImpulse {
                px: pn * kx + pt * tx,
                py: pn * ky + pt * ty,
                dw: [dw, dw],
                kx,
                ky,
                gk,
            });
        };
        let (mi, mj) = (di * di, dj * dj);
        let (ii, ij) = (mi * di * di / 8.0, mj * dj * dj / 8.0);
        let (ai, aj) = (r * di / (di + dj), r * dj / (di + dj));
        let mn = mi * mj / (mi + mj);
        let mt = 1.0 / (1.0 / mn + ai * ai / ii + aj * aj / ij);
        let gt = g[0] * tx + g[1] * ty + ai * w[0] + aj * w[1];
        let beta = self.beta_for(gk, gt, mn / mt);
        let pn = -mn * (1.0 + e) * gk;
        let pt = -mt * (1.0 + beta) * gt;
        Some(RoughImpulse {
            px: pn * kx + pt * tx,
            py: pn * ky + pt * ty,
            dw: [ai * pt / ii, aj * pt / ij],
            kx,
            ky,
            gk,
        })
    }
}

/// The outcome of a rough collision: the impulse P_i on i (j takes -P_i), the spin changes of
/// both disks (the same sense: no spin passes from one to the other), the unit normal k from i
/// to j and the approach g . k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoughImpulse {
    pub px: f64,
    pub py: f64,
    pub dw: [f64; 2],
    pub kx: f64,
    pub ky: f64,
    pub gk: f64,
}

impl RoughImpulse {
    /// r_ij (x) P_i ([11, 12, 21, 22]) for contact distance `sigma` (r_ij = -sigma k): not
    /// symmetric once P has a tangential part.
    #[inline]
    pub fn moment(&self, sigma: f64) -> [f64; 4] {
        let (rx, ry) = (-sigma * self.kx, -sigma * self.ky);
        [rx * self.px, rx * self.py, ry * self.px, ry * self.py]
    }
}

impl ContactLaw for Rough {
    const SPINS: bool = true;

    #[inline]
    fn collide(&self, c: &Contact, _dt: f64, s: &mut Velocities, sums: &mut CollisionSums) {
        let (i, j) = s.slots(c);
        let (a, b) = (c.i as usize, c.j as usize);
        let g = [s.u[i] - s.u[j] + c.du, s.v[i] - s.v[j]];
        let sizes = (!s.d.is_empty()).then(|| [s.d[a], s.d[b]]);
        let Some(hit) = self.impulse([c.dx, c.dy], g, [s.w[i], s.w[j]], sizes) else {
            return;
        };
        let (mi, mj) = (s.mass(a), s.mass(b));
        s.u[i] += hit.px / mi;
        s.v[i] += hit.py / mi;
        s.u[j] -= hit.px / mj;
        s.v[j] -= hit.py / mj;
        s.w[i] += hit.dw[0];
        s.w[j] += hit.dw[1];
        sums.record(c, hit.moment(c.sigma), hit.gk);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::boundary::LeesEdwards;
    use crate::geometry::contact::Contact;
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
            image: [0, 0],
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
            Smooth::new(e).collide(&con, 0.0, &mut Velocities::of(&mut s), &mut sums);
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

    proptest! {
        /// The impulse of SPEC 3: momentum kept, normal relative velocity reversed and scaled by e,
        /// tangential relative velocity kept, energy loss (1 - e^2)(g.k)^2 / 4.
        #[test]
        fn prop_smooth_kernel_is_the_smooth_rule(
            angle in 0.0f64..std::f64::consts::TAU, r in 0.9f64..1.0, e in 0.0f64..=1.0,
            a in -2.0f64..2.0, b in -2.0f64..2.0, c in -2.0f64..2.0, d in -2.0f64..2.0,
        ) {
            let (kx, ky) = (angle.cos(), angle.sin());
            let (gx, gy) = (a - c, b - d);
            let gk = gx * kx + gy * ky;
            match smooth_impulse([-r * kx, -r * ky], [gx, gy], e, 0.0, 1.0, 1.0) {
                Some(h) => {
                    prop_assert!(gk > 0.0 && (h.gk - gk).abs() < 1e-12);
                    prop_assert!((h.kx - kx).abs() < 1e-12 && (h.ky - ky).abs() < 1e-12);
                    let (ui, vi, uj, vj) = (a - h.p * h.kx, b - h.p * h.ky, c + h.p * h.kx, d + h.p * h.ky);
                    let gk_after = (ui - uj) * kx + (vi - vj) * ky;
                    prop_assert!((gk_after + e * gk).abs() < 1e-12);
                    let gt = |gx: f64, gy: f64| -gx * ky + gy * kx;
                    prop_assert!((gt(ui - uj, vi - vj) - gt(gx, gy)).abs() < 1e-12);
                    let loss = 0.5 * (a * a + b * b + c * c + d * d)
                        - 0.5 * (ui * ui + vi * vi + uj * uj + vj * vj);
                    prop_assert!((loss - 0.25 * (1.0 - e * e) * gk * gk).abs() < 1e-12);
                }
                None => prop_assert!(gk <= 1e-12),
            }
        }
    }

    proptest! {
        /// The rough kernel for disks of two sizes: momentum and angular momentum (about the
        /// origin, with the contact point between the centres) kept, energy never gained, and the
        /// general path equal to the equal-disk one for diameters (1, 1) up to rounding.
        #[test]
        fn prop_rough_kernel_conserves(
            angle in 0.0f64..std::f64::consts::TAU, e in 0.0f64..=1.0, mu in 0.0f64..2.0,
            beta0 in -1.0f64..=1.0, di in 1.0f64..3.0, dj in 1.0f64..3.0, squeeze in 0.9f64..1.0,
            g in proptest::array::uniform4(-2.0f64..2.0), w in proptest::array::uniform2(-3.0f64..3.0),
        ) {
            let law = Rough::new(e, mu, beta0).unwrap();
            let (kx, ky) = (angle.cos(), angle.sin());
            let r = squeeze * 0.5 * (di + dj);
            let rij = [-r * kx, -r * ky];
            let (ui, vi, uj, vj) = (g[0], g[1], g[2], g[3]);
            let Some(h) = law.impulse(rij, [ui - uj, vi - vj], w, Some([di, dj])) else {
                prop_assert!((ui - uj) * kx + (vi - vj) * ky <= 0.0);
                return Ok(());
            };
            let (mi, mj) = (di * di, dj * dj);
            let (ii, ij) = (mi * di * di / 8.0, mj * dj * dj / 8.0);
            let (ui2, vi2, uj2, vj2) = (ui + h.px / mi, vi + h.py / mi, uj - h.px / mj, vj - h.py / mj);
            let (wi2, wj2) = (w[0] + h.dw[0], w[1] + h.dw[1]);
            // Centres at r_i = 0, r_j = -r_ij; angular momentum about the origin.
            let (xj, yj) = (-rij[0], -rij[1]);
            let l = |uj: f64, vj: f64, wi: f64, wj: f64| mj * (xj * vj - yj * uj) + ii * wi + ij * wj;
            prop_assert!((mi * ui2 + mj * uj2 - mi * ui - mj * uj).abs() < 1e-9);
            prop_assert!((mi * vi2 + mj * vj2 - mi * vi - mj * vj).abs() < 1e-9);
            prop_assert!((l(uj2, vj2, wi2, wj2) - l(uj, vj, w[0], w[1])).abs() < 1e-9);
            let energy = |ui: f64, vi: f64, uj: f64, vj: f64, wi: f64, wj: f64| {
                0.5 * (mi * (ui * ui + vi * vi) + mj * (uj * uj + vj * vj) + ii * wi * wi + ij * wj * wj)
            };
            let before = energy(ui, vi, uj, vj, w[0], w[1]);
            prop_assert!(energy(ui2, vi2, uj2, vj2, wi2, wj2) <= before * (1.0 + 1e-12) + 1e-12);
            let r1 = [-squeeze * kx, -squeeze * ky];
            let a = law.impulse(r1, [ui - uj, vi - vj], w, None);
            let b = law.impulse(r1, [ui - uj, vi - vj], w, Some([1.0, 1.0]));
            if let (Some(a), Some(b)) = (a, b) {
                prop_assert!((a.px - b.px).abs() < 1e-9 && (a.py - b.py).abs() < 1e-9);
                prop_assert!((a.dw[0] - b.dw[0]).abs() < 1e-9 && (a.dw[1] - b.dw[1]).abs() < 1e-9);
            }
        }
    }
}
