//! Initial states (SPEC section 4, "Start"): random insertion up to nu = 0.45, a perturbed
//! triangular lattice above, and velocities of the imposed shear plus a small fluctuation.

use crate::error::{Error, Result};
use crate::geometry::boundary::LeesEdwards;
use crate::params::Params;
use crate::state::DiskState;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_pcg::Pcg64Mcg;

/// Above this concentration the disks start from a perturbed lattice.
pub const RANDOM_INSERTION_LIMIT: f64 = 0.45;

/// Place `params.n_disks()` non-overlapping disks of diameter 1 and give them velocities.
pub fn initial_state(params: &Params) -> Result<DiskState> {
    let mut rng = Pcg64Mcg::seed_from_u64(params.seed);
    let n = params.n_disks();
    let l = params.box_length;
    let d = params.sizes.diameters(n);
    let (x, y) = if params.area_fraction <= RANDOM_INSERTION_LIMIT {
        random_insertion(&d, n, l, &mut rng).map_or_else(|| lattice(n, l, params, &mut rng), Ok)?
    } else {
        lattice(n, l, params, &mut rng)?
    };
    let le = LeesEdwards::new(l, params.shear_rate);
    let mut state = DiskState::new(x, y, Vec::new(), Vec::new());
    state.d = d;
    let (u, v) = velocities(&state, &le, params.initial_fluctuation, &mut rng);
    (state.u, state.v) = (u, v);
    Ok(state)
}

/// Velocities u = gamma (y - L/2) + C_x, v = C_y with Gaussian C of the given rms per
/// component and zero total peculiar momentum sum_i m_i C_i.
fn velocities(
    s: &DiskState,
    le: &LeesEdwards,
    rms: f64,
    rng: &mut Pcg64Mcg,
) -> (Vec<f64>, Vec<f64>) {
    let (n, y) = (s.len(), &s.y);
    let mass: Vec<f64> = (0..n).map(|k| s.mass(k)).collect();
    let total: f64 = mass.iter().sum();
    let mut cx: Vec<f64> = (0..n)
        .map(|_| rms * rng.sample::<f64, _>(StandardNormal))
        .collect();
    let mut cy: Vec<f64> = (0..n)
        .map(|_| rms * rng.sample::<f64, _>(StandardNormal))
        .collect();
    for c in [&mut cx, &mut cy] {
        let mean = c.iter().zip(&mass).map(|(v, m)| m * v).sum::<f64>() / total;
        c.iter_mut().for_each(|v| *v -= mean);
    }
    let u = cx
        .iter()
        .zip(y)
        .map(|(c, &yy)| c + le.stream_velocity(yy))
        .collect();
    (u, cy)
}

/// Random sequential insertion (largest disks first, as `diameters` lists them; empty: all of
/// diameter 1) on a grid of cells at least as wide as the largest disk; `None` if it stalls.
fn random_insertion(
    diameters: &[f64],
    n: usize,
    l: f64,
    rng: &mut Pcg64Mcg,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let diameter = |k: usize| {
        if diameters.is_empty() {
            1.0
        } else {
            diameters[k]
        }
    };
    let d_max = diameters.iter().copied().fold(1.0, f64::max);
    // At most about 8 cells per disk: sparse scenes get wider cells, not more memory.
    let nc = ((l / d_max).floor() as usize).clamp(1, ((8.0 * n as f64).sqrt() as usize).max(1));
    let w = l / nc as f64;
    let mut cells = Occupants::new(nc * nc);
    let (mut x, mut y): (Vec<f64>, Vec<f64>) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let max_attempts = 2000 * n as u64 + 100_000;
    let mut attempts = 0u64;
    while x.len() < n {
        attempts += 1;
        if attempts > max_attempts {
            return None;
        }
        let (px, py) = (rng.random::<f64>() * l, rng.random::<f64>() * l);
        let di = diameter(x.len());
        let (cx, cy) = (
            ((px / w) as usize).min(nc - 1),
            ((py / w) as usize).min(nc - 1),
        );
        let free = (0..9).all(|k| {
            let ox = (cx + nc + k % 3 - 1) % nc;
            let oy = (cy + nc + k / 3 - 1) % nc;
            cells.all(oy * nc + ox, |o| {
                let mut dx = px - o.x;
                let mut dy = py - o.y;
                dx -= l * (dx / l).round();
                dy -= l * (dy / l).round();
                let sigma = 0.5 * (di + o.d);
                dx * dx + dy * dy >= sigma * sigma
            })
        });
        if free {
            cells.add(cy * nc + cx, Occupant::new(px, py, di));
            x.push(px);
            y.push(py);
        }
    }
    Some((x, y))
}

/// The disks placed in each cell of the insertion's grid, read for every trial: a cell's first
/// disk is held in the cell itself (most cells hold at most one), the others in a list linked
/// from it, so that a trial reads the first disks of its 9 cells from 3 runs of memory.
struct Occupants {
    cells: Vec<Occupant>,
    more: Vec<Occupant>,
}

#[derive(Clone, Copy)]
struct Occupant {
    x: f64,
    y: f64,
    /// The diameter; 0 for an empty cell.
    d: f64,
    /// 1 + the index in `more` of the cell's next disk; 0 if none.
    next: u32,
}

impl Occupant {
    const EMPTY: Self = Self::new(0.0, 0.0, 0.0);

    const fn new(x: f64, y: f64, d: f64) -> Self {
        Self { x, y, d, next: 0 }
    }
}

impl Occupants {
    fn new(n_cells: usize) -> Self {
        Self {
            cells: vec![Occupant::EMPTY; n_cells],
            more: Vec::new(),
        }
    }

    /// Whether `f` holds for every disk of cell `c`.
    #[inline]
    fn all(&self, c: usize, mut f: impl FnMut(&Occupant) -> bool) -> bool {
        let mut o = &self.cells[c];
        if o.d == 0.0 {
            return true;
        }
        loop {
            if !f(o) {
                return false;
            }
            match o.next {
                0 => return true,
                k => o = &self.more[k as usize - 1],
            }
        }
    }

    fn add(&mut self, c: usize, mut o: Occupant) {
        let head = &mut self.cells[c];
        if head.d == 0.0 {
            *head = o;
            return;
        }
        o.next = head.next;
        self.more.push(o);
        head.next = self.more.len() as u32;
    }
}

/// The triangular-like lattice of `rows` x `cols` sites that fits the periodic cell, with its
/// nearest-neighbour distance. `rows` is even so alternate rows close up across the boundary.
fn best_lattice(n: usize, l: f64) -> (usize, usize, f64) {
    let mut best = (2, n.div_ceil(2), 0.0);
    let mut rows = 2;
    while rows <= 2 * n {
        let cols = n.div_ceil(rows);
        let (ax, ay) = (l / cols as f64, l / rows as f64);
        let dmin = ax.min((0.25 * ax * ax + ay * ay).sqrt()).min(2.0 * ay);
        if dmin > best.2 {
            best = (rows, cols, dmin);
        }
        rows += 2;
    }
    best
}

/// A start from the lattice; where its sites leave less than [`MIN_GAP`] between disks (small
/// cells, where no lattice of the cell has room between its sites), the disks are spread
/// apart by [`spread_apart`] so that no two touch: touching disks would make the event-driven
/// strategy execute collisions at one instant for ever.
fn lattice(n: usize, l: f64, params: &Params, rng: &mut Pcg64Mcg) -> Result<(Vec<f64>, Vec<f64>)> {
    let (rows, cols, dmin) = best_lattice(n, l);
    let d_max = params.sizes.max_diameter();
    let (x, y) = sites(n, l, rows, cols, (dmin - d_max).max(0.0), rng);
    if dmin - d_max >= MIN_GAP * d_max {
        return Ok((x, y));
    }
    let d = params.sizes.diameters(n);
    if let Some(spread) = spread_apart(&x, &y, &d, l, params.real_area_fraction(), rng) {
        return Ok(spread);
    }
    if dmin < d_max {
        return Err(Error::Overpacked {
            nu: params.area_fraction,
            n_disks: n,
            box_length: l,
            max: params.real_area_fraction() * (dmin / d_max).powi(2),
            largest: d_max,
        });
    }
    Ok((x, y))
}

/// The smallest gap between disks a lattice start leaves, relative to the largest diameter.
const MIN_GAP: f64 = 1e-3;

/// Above this many disks [`spread_apart`] (all pairs in every sweep) is not tried: cells that
/// large have lattices with room between their sites.
const MAX_SPREAD: usize = 2048;

/// Soft-disk relaxation: from `x, y` moved at random, overlaps of disks inflated by 1 + g are
/// pushed apart pair by pair (Gauss-Seidel sweeps over all pairs) until every pair is at
/// least 1 + g/4 times its contact distance apart. g is at most 5%, small enough that the
/// inflated disks stay below random close packing (0.82 at most), and is halved twice if the
/// sweeps do not get there. None if they never do.
fn spread_apart(
    x: &[f64],
    y: &[f64],
    d: &[f64],
    l: f64,
    nu: f64,
    rng: &mut Pcg64Mcg,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let n = x.len();
    let g_max = ((0.82 / nu).sqrt() - 1.0).min(0.05);
    if !(2..=MAX_SPREAD).contains(&n) || g_max < MIN_GAP {
        return None;
    }
    let sigma = |i: usize, j: usize| {
        if d.is_empty() {
            1.0
        } else {
            0.5 * (d[i] + d[j])
        }
    };
    let image = |mut dx: f64| {
        dx -= l * (dx / l).round();
        dx
    };
    for g in [g_max, 0.5 * g_max, 0.25 * g_max] {
        let (mut x, mut y) = (x.to_vec(), y.to_vec());
        for k in 0..n {
            x[k] += 0.3 * (rng.random::<f64>() - 0.5);
            y[k] += 0.3 * (rng.random::<f64>() - 0.5);
        }
        for _ in 0..5000 {
            let mut closest = f64::INFINITY;
            for i in 0..n {
                for j in 0..i {
                    let (dx, dy) = (image(x[i] - x[j]), image(y[i] - y[j]));
                    let (s, r) = (sigma(i, j), (dx * dx + dy * dy).sqrt());
                    closest = closest.min(r / s);
                    let want = s * (1.0 + g);
                    if r < want {
                        // Coincident centres part along a random direction.
                        let (kx, ky) = if r > 0.0 {
                            (dx / r, dy / r)
                        } else {
                            let a = std::f64::consts::TAU * rng.random::<f64>();
                            (a.cos(), a.sin())
                        };
                        let push = 0.5 * (want - r);
                        (x[i], y[i]) = (x[i] + push * kx, y[i] + push * ky);
                        (x[j], y[j]) = (x[j] - push * kx, y[j] - push * ky);
                    }
                }
            }
            // `closest` was read before each pair moved: one more sweep checks the result.
            if closest >= 1.0 + 0.25 * g {
                let wrap = |c: &mut Vec<f64>| {
                    c.iter_mut()
                        .for_each(|c| *c = crate::geometry::boundary::wrap_coordinate(*c, l))
                };
                wrap(&mut x);
                wrap(&mut y);
                return Some((x, y));
            }
        }
    }
    None
}

/// n of the lattice's sites at random, each disk moved from its site by less than `gap` / 2.
fn sites(
    n: usize,
    l: f64,
    rows: usize,
    cols: usize,
    gap: f64,
    rng: &mut Pcg64Mcg,
) -> (Vec<f64>, Vec<f64>) {
    let (ax, ay) = (l / cols as f64, l / rows as f64);
    // Choose n of the sites at random (a partial Fisher-Yates shuffle), then move each disk by
    // a random amount small enough that no two can overlap.
    let mut sites: Vec<usize> = (0..rows * cols).collect();
    for k in 0..n {
        let last = sites.len() - 1;
        let pick = k + (rng.random::<f64>() * (sites.len() - k) as f64) as usize;
        sites.swap(k, pick.min(last));
    }
    let slack = 0.5 * gap * (1.0 - 1e-9);
    let (mut x, mut y) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for &s in &sites[..n] {
        let (r, c) = (s / cols, s % cols);
        let shift = if r % 2 == 1 { 0.5 * ax } else { 0.0 };
        let radius = slack * rng.random::<f64>().sqrt();
        let angle = std::f64::consts::TAU * rng.random::<f64>();
        let px = (c as f64 + 0.25) * ax + shift + radius * angle.cos();
        let py = (r as f64 + 0.5) * ay + radius * angle.sin();
        x.push(crate::geometry::boundary::wrap_coordinate(px, l));
        y.push(crate::geometry::boundary::wrap_coordinate(py, l));
    }
    (x, y)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn min_distance(s: &DiskState, l: f64) -> f64 {
        let le = LeesEdwards::new(l, 0.0);
        let mut m = f64::INFINITY;
        for i in 0..s.len() {
            for j in 0..i {
                let d = le.separation(s.x[i], s.y[i], s.x[j], s.y[j]);
                m = m.min((d.dx * d.dx + d.dy * d.dy).sqrt());
            }
        }
        m
    }

    #[test]
    fn states_do_not_overlap_up_to_nu_085() {
        for &(nu, l) in &[
            (0.1, 20.82),
            (0.3, 20.82),
            (0.5, 20.82),
            (0.6, 20.82),
            (0.85, 20.82),
            (0.85, 41.63),
            (0.7, 4.0),
            (0.7, 6.0),
            (0.75, 4.0),
            (0.75, 6.0),
            (0.8, 4.0),
            (0.8, 6.0),
            (0.8, 8.0),
        ] {
            let p = Params::new(nu, 0.5, l).validate().unwrap();
            let s = initial_state(&p).unwrap();
            assert_eq!(s.len(), p.n_disks());
            // Every pair apart by a gap: touching disks would stall the event-driven strategy.
            assert!(min_distance(&s, l) >= 1.0 + 1e-4, "nu {nu} L {l}");
            assert!(s.x.iter().chain(&s.y).all(|&c| (0.0..l).contains(&c)));
            let px: f64 = (0..s.len()).map(|i| s.u[i] - (s.y[i] - l / 2.0)).sum();
            let py: f64 = s.v.iter().sum();
            assert!(px.abs() < 1e-12 * s.len() as f64 && py.abs() < 1e-12 * s.len() as f64);
        }
    }

    /// Random insertion against brute force: every pair at least its contact distance apart,
    /// with equal disks near the limit, small disks many to a cell, and a sparse cell of few
    /// wide cells.
    #[test]
    fn random_insertion_keeps_every_pair_apart() {
        let mixed: Vec<f64> = (0..900).map(|k| if k < 300 { 1.0 } else { 0.3 }).collect();
        for (n, l, d) in [
            (500, 30.0, Vec::new()),
            (900, 30.0, mixed),
            (40, 200.0, Vec::new()),
        ] {
            let mut rng = Pcg64Mcg::seed_from_u64(5);
            let (x, y) = random_insertion(&d, n, l, &mut rng).unwrap();
            assert_eq!(x.len(), n);
            let le = LeesEdwards::new(l, 0.0);
            let di = |k: usize| d.get(k).copied().unwrap_or(1.0);
            for i in 0..n {
                for j in 0..i {
                    let s = le.separation(x[i], y[i], x[j], y[j]);
                    let sigma = 0.5 * (di(i) + di(j));
                    assert!(s.dx * s.dx + s.dy * s.dy >= sigma * sigma, "{i} {j}, L {l}");
                }
            }
        }
    }

    #[test]
    fn overpacked_is_an_error() {
        let p = Params::new(0.85, 0.5, 4.0).validate().unwrap();
        assert!(matches!(initial_state(&p), Err(Error::Overpacked { .. })));
    }
}
