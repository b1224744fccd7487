//! The power spectrum of the filtered concentration field (SPEC.md section 6).
//!
//! Each snapshot is deposited on an N x N grid of cells of width a = L/N (in disk diameters):
//! a weight c0 = pi d_k^2/(4 a^2) in the cell of each disk's centre (the fast form), or the
//! disk's true overlap area with each cell it touches over a^2 (the exact form); d_k = 1 for
//! equal disks. The filter g, a normalised product of sincs over -M..M, is then applied as a
//! multiplication in Fourier space, which is
//! the same circular convolution (exact to rounding) at a cost of N^2 multiplications instead of
//! (2M+1)^2 additions per disk:
//!
//! ```text
//! F_N(k, l) = (1/N^2) H(k) H(l) W(k, l),   H(k) = sum_{m=-M..M} h(m) exp(-2 pi i k m/N),
//! ```
//!
//! where W is the 2-D DFT of the weights and h(m) = sinc(m/(2 ic)) / sum_m sinc(m/(2 ic)), so
//! that g(k, l) = h(k) h(l). F_N(0, 0) = 0 (the mean nu0 is removed), and the accumulated power is
//! F^2 = (N a)^2 |F_N|^2, with sigma^2 = sum |F_N|^2 (Parseval).
//!
//! The real 2-D DFT costs about half a complex one: pairs of grid columns are packed as the real
//! and imaginary parts of one complex row and transformed along y, the two are separated, and
//! only the rows l = 0..N/2 are transformed along x; F(-k, -l) = conj F(k, l) gives the rest.

use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt;
use std::sync::Arc;

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

use crate::error::{Error, Result};

/// Default half-width M of the filter stencil, in cells.
pub const DEFAULT_FILTER_HALF_WIDTH: usize = 5;
/// Default filter parameter ic (cutoff 1/(4 ic a) in 1/d).
pub const DEFAULT_IC: f64 = 1.0;
/// Radius of an equal disk, in diameters.
const RADIUS: f64 = 0.5;
/// Rows or columns handled together in the transposed passes (keeps writes cache-friendly).
const TILE: usize = 16;

/// The smallest grid.
pub const MIN_GRID: usize = 8;
/// The largest grid: its arrays stay below about a gigabyte in all.
pub const MAX_GRID: usize = 4096;

/// Grid and filter of a concentration spectrum.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpectrumConfig {
    /// Number of cells N along each side of the periodic cell (N >= 8).
    pub grid: usize,
    /// Half-width M of the filter stencil, in cells (M < N/2).
    pub filter_half_width: usize,
    /// Filter parameter ic > 0: g is built from sinc(k/(2 ic)).
    pub ic: f64,
    /// Deposit each disk's true overlap area with the cells instead of its whole area in the
    /// cell of its centre.
    pub exact: bool,
}

impl SpectrumConfig {
    /// The fast form on an N x N grid with the default filter (M = 5, ic = 1).
    pub fn new(grid: usize) -> Self {
        Self {
            grid,
            filter_half_width: DEFAULT_FILTER_HALF_WIDTH,
            ic: DEFAULT_IC,
            exact: false,
        }
    }

    fn validate(&self) -> Result<()> {
        let n = self.grid;
        if !(MIN_GRID..=MAX_GRID).contains(&n) {
            return Err(Error::InvalidParameter {
                name: "spectrum_grid",
                value: n as f64,
                expected: format!("{MIN_GRID} <= spectrum_grid <= {MAX_GRID} cells per side"),
            });
        }
        if 2 * self.filter_half_width >= n {
            return Err(Error::InvalidParameter {
                name: "filter_half_width",
                value: self.filter_half_width as f64,
                expected: format!("less than half the grid (M < N/2 = {})", n as f64 / 2.0),
            });
        }
        if !(self.ic.is_finite() && self.ic > 0.0) {
            return Err(Error::InvalidParameter {
                name: "ic",
                value: self.ic,
                expected: "a finite number > 0".to_string(),
            });
        }
        Ok(())
    }
}

/// One-dimensional filter taps h(m), m = -M..M (index m + M), summing to 1.
fn filter_taps(half_width: usize, ic: f64) -> Vec<f64> {
    let m = half_width as f64;
    let raw: Vec<f64> = (0..=2 * half_width)
        .map(|i| sinc((i as f64 - m) / (2.0 * ic)))
        .collect();
    let total: f64 = raw.iter().sum();
    raw.iter().map(|s| s / total).collect()
}

fn sinc(x: f64) -> f64 {
    if x == 0.0 {
        1.0
    } else {
        (PI * x).sin() / (PI * x)
    }
}

/// What a spectrum has accumulated: sum of F^2 (FFT order), sum of sigma^2, snapshot count.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpectrumSums {
    pub power_sum: Vec<f64>,
    pub sigma2_sum: f64,
    pub n_snapshots: u64,
}

/// Accumulates the power spectrum <F^2> of the filtered concentration field over snapshots.
#[derive(Clone)]
pub struct ConcentrationSpectrum {
    config: SpectrumConfig,
    /// Cell width a = L/N, in d.
    cell_width: f64,
    /// Filter taps h(m), m = -M..M.
    taps: Vec<f64>,
    /// (a/N) H(k)^2 for k = 0..N, so that F^2 = q(k) q(l) |W(k, l)|^2.
    power_weights: Vec<f64>,
    fft: Arc<dyn Fft<f64>>,
    scratch: Vec<Complex<f64>>,
    /// Deposited weights w(i, j), row-major [j N + i].
    weights: Vec<f64>,
    /// Pairs of weight columns, packed as complex rows ((N + 1)/2 rows of N).
    packed: Vec<Complex<f64>>,
    /// Half spectrum: W(k, l) at [l N + k] for l = 0..=N/2.
    half: Vec<Complex<f64>>,
    /// Filtered field and its half-filtered intermediate, allocated on the first `field` call.
    field: Vec<f64>,
    field_tmp: Vec<f64>,
    /// Exact form, one disk: column edges (u, E(u)) and row edges [t, s, E(s)] (see
    /// `deposit_area`).
    x_edges: Vec<(f64, f64)>,
    y_edges: Vec<[f64; 3]>,
    /// F^2 along one row l of the half spectrum.
    row_power: Vec<f64>,
    power_sum: Vec<f64>,
    sigma2_sum: f64,
    n_snapshots: u64,
}

impl fmt::Debug for ConcentrationSpectrum {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ConcentrationSpectrum")
            .field("config", &self.config)
            .field("cell_width", &self.cell_width)
            .field("n_snapshots", &self.n_snapshots)
            .finish_non_exhaustive()
    }
}

impl ConcentrationSpectrum {
    /// Plan the transforms and allocate every buffer for an L x L cell (L in d, L > 1).
    pub fn new(config: SpectrumConfig, box_length: f64) -> Result<Self> {
        config.validate()?;
        if !(box_length.is_finite() && box_length > 1.0) {
            return Err(Error::InvalidParameter {
                name: "box_length",
                value: box_length,
                expected: "a finite length > 1 (larger than a disk)".to_string(),
            });
        }
        let n = config.grid;
        let cell_width = box_length / n as f64;
        let taps = filter_taps(config.filter_half_width, config.ic);
        let m = config.filter_half_width as isize;
        let power_weights = (0..n)
            .map(|k| {
                let h: f64 = taps
                    .iter()
                    .zip(-m..=m)
                    .map(|(t, j)| t * (2.0 * PI * (k as isize * j) as f64 / n as f64).cos())
                    .sum();
                cell_width / n as f64 * h * h
            })
            .collect();
        let fft = FftPlanner::new().plan_fft_forward(n);
        let scratch = vec![Complex::default(); fft.get_inplace_scratch_len()];
        // A disk spans at most ceil(1/a) + 1 cells along an axis: one edge more, one spare.
        let span = (2.0 * RADIUS / cell_width).ceil() as usize + 3;
        Ok(Self {
            config,
            cell_width,
            taps,
            power_weights,
            fft,
            scratch,
            weights: vec![0.0; n * n],
            packed: vec![Complex::default(); n.div_ceil(2) * n],
            half: vec![Complex::default(); (n / 2 + 1) * n],
            field: Vec::new(),
            field_tmp: Vec::new(),
            x_edges: Vec::with_capacity(span),
            y_edges: Vec::with_capacity(span),
            row_power: vec![0.0; n],
            power_sum: vec![0.0; n * n],
            sigma2_sum: 0.0,
            n_snapshots: 0,
        })
    }

    /// The grid and filter.
    pub fn config(&self) -> &SpectrumConfig {
        &self.config
    }

    /// Cell width a = L/N, in d.
    pub fn cell_width(&self) -> f64 {
        self.cell_width
    }

    /// The filtered concentration field nu(i, j) of one snapshot, row-major [iy N + ix], by
    /// direct convolution with g (independent of the Fourier path of `add_snapshot`).
    ///
    /// Disk k has diameter d[k] (`d` empty: all 1); positions are taken modulo L (the disk at
    /// (x, y) lies in cell ix = floor(x/a), iy = floor(y/a)). The mean of the field is
    /// sum_k pi d_k^2 / (4 L^2).
    pub fn field(&mut self, x: &[f64], y: &[f64], d: &[f64]) -> &[f64] {
        let n = self.config.grid;
        if self.field.is_empty() {
            self.field = vec![0.0; n * n];
            self.field_tmp = vec![0.0; n * n];
        }
        self.deposit(x, y, d);
        let m = self.config.filter_half_width;
        // Along x: tmp(i, j) = sum_k h(k) w(i - k, j).
        self.field_tmp.fill(0.0);
        for (w_row, t_row) in self
            .weights
            .chunks_exact(n)
            .zip(self.field_tmp.chunks_exact_mut(n))
        {
            for (tap_index, &h) in self.taps.iter().enumerate() {
                // Shift s = (tap_index - M) mod N: t_row[i] += h w_row[i - s].
                let s = (tap_index + n - m) % n;
                let (head, tail) = w_row.split_at(n - s);
                for (t, w) in t_row[s..].iter_mut().zip(head) {
                    *t += h * w;
                }
                for (t, w) in t_row[..s].iter_mut().zip(tail) {
                    *t += h * w;
                }
            }
        }
        // Along y: nu(i, j) = sum_l h(l) tmp(i, j - l).
        self.field.fill(0.0);
        for (j, f_row) in self.field.chunks_exact_mut(n).enumerate() {
            for (tap_index, &h) in self.taps.iter().enumerate() {
                let src = (j + n + m - tap_index) % n;
                let t_row = &self.field_tmp[src * n..(src + 1) * n];
                for (f, t) in f_row.iter_mut().zip(t_row) {
                    *f += h * t;
                }
            }
        }
        &self.field
    }

    /// Add one snapshot (disks of diameters `d`, empty: all 1, at positions taken modulo L) to
    /// the accumulated power and variance. Allocates nothing once the exact form's edge buffers
    /// have grown to the largest disk.
    pub fn add_snapshot(&mut self, x: &[f64], y: &[f64], d: &[f64]) {
        self.deposit(x, y, d);
        self.accumulate();
    }

    /// Sum over snapshots of F^2 = (N a)^2 |F_N|^2 (in d^2), FFT order, row-major [l N + k]
    /// (l: the y-frequency index, k: the x-frequency index; f = (k, l)/(N a)).
    pub fn power_sum(&self) -> &[f64] {
        &self.power_sum
    }

    /// Sum over snapshots of sigma^2 = (1/N^2) sum (nu - nu0)^2.
    pub fn sigma2_sum(&self) -> f64 {
        self.sigma2_sum
    }

    /// Number of snapshots added since `new` or `reset`.
    pub fn n_snapshots(&self) -> u64 {
        self.n_snapshots
    }

    /// The accumulated sums, to be saved and given back to `restore`.
    pub fn sums(&self) -> SpectrumSums {
        SpectrumSums {
            power_sum: self.power_sum.clone(),
            sigma2_sum: self.sigma2_sum,
            n_snapshots: self.n_snapshots,
        }
    }

    /// The accumulated sums, and a fresh start.
    pub fn take_sums(&mut self) -> SpectrumSums {
        let sums = self.sums();
        self.reset();
        sums
    }

    /// Continue from saved sums (of the same grid).
    pub fn restore(&mut self, sums: SpectrumSums) -> Result<()> {
        if sums.power_sum.len() != self.power_sum.len() {
            return Err(crate::error::Error::Checkpoint(format!(
                "spectrum sums of {} cells for a grid of {}",
                sums.power_sum.len(),
                self.power_sum.len()
            )));
        }
        self.power_sum = sums.power_sum;
        self.sigma2_sum = sums.sigma2_sum;
        self.n_snapshots = sums.n_snapshots;
        Ok(())
    }

    /// Forget every snapshot added.
    pub fn reset(&mut self) {
        self.power_sum.fill(0.0);
        self.sigma2_sum = 0.0;
        self.n_snapshots = 0;
    }

    /// Fill `weights` with the unfiltered deposit of one snapshot (sum: sum_k pi d_k^2/(4 a^2)).
    /// Diameters must be finite and > 0.
    fn deposit(&mut self, x: &[f64], y: &[f64], d: &[f64]) {
        assert_eq!(x.len(), y.len(), "x and y must hold one entry per disk");
        assert!(
            d.is_empty() || d.len() == x.len(),
            "d must be empty or hold one diameter per disk"
        );
        debug_assert!(d.iter().all(|&dk| dk.is_finite() && dk > 0.0));
        self.weights.fill(0.0);
        let radius = |k: usize| if d.is_empty() { RADIUS } else { 0.5 * d[k] };
        if self.config.exact {
            if !d.is_empty() {
                // Room for the edges of the largest disk (see `new`).
                let largest = d.iter().fold(0.0, |m: f64, &dk| m.max(dk));
                let span = (largest / self.cell_width).ceil() as usize + 3;
                self.x_edges.clear();
                self.y_edges.clear();
                self.x_edges.reserve(span);
                self.y_edges.reserve(span);
            }
            for (k, (&xj, &yj)) in x.iter().zip(y).enumerate() {
                self.deposit_area(xj, yj, radius(k));
            }
        } else {
            let n = self.config.grid;
            let a = self.cell_width;
            for (k, (&xj, &yj)) in x.iter().zip(y).enumerate() {
                let r = radius(k);
                let ix = self.cell_index(xj);
                let iy = self.cell_index(yj);
                self.weights[iy * n + ix] += PI * r * r / (a * a);
            }
        }
    }

    /// Periodic index of the cell holding coordinate `u`.
    fn cell_index(&self, u: f64) -> usize {
        debug_assert!(u.is_finite());
        wrap((u / self.cell_width).floor() as i64, self.config.grid)
    }

    /// Add the overlap area of the disk of radius R centred at (x, y) with each cell, over a^2.
    ///
    /// In a column strip xa <= X <= xb (coordinates relative to the centre), the disk's area
    /// below Y = t is B(t) = E(xb) - E(xa) - C(t) for t >= 0 and C(-t) for t < 0, with the cap
    /// C(t) = (1/2)(E(u1) - E(u0)) - |t| (u1 - u0), u clipped to |u| <= s = sqrt(R^2 - t^2), and
    /// E(u) = u sqrt(R^2 - u^2) + R^2 asin(u/R). A cell's area is the difference of B at its
    /// top and bottom edges, so the areas of a disk add up to pi R^2 to rounding.
    fn deposit_area(&mut self, x: f64, y: f64, radius: f64) {
        let a = self.cell_width;
        let n = self.config.grid;
        let inv_area = 1.0 / (a * a);
        let col0 = ((x - radius) / a).floor() as i64;
        let row0 = ((y - radius) / a).floor() as i64;
        // Column edges relative to x, clipped to the disk, with E at each.
        self.x_edges.clear();
        for col in col0.. {
            let u = (col as f64 * a - x).clamp(-radius, radius);
            self.x_edges.push((u, antiderivative(u, radius)));
            if u >= radius {
                break;
            }
        }
        // Top edges t of the rows relative to y (the last one clipped to R), with s and
        // E(s) = s |t| + R^2 acos(|t|/R) (acos of the exact |t|/R, not asin of a rounded s/R).
        self.y_edges.clear();
        for row in row0.. {
            let t = ((row + 1) as f64 * a - y).min(radius);
            if t >= radius {
                self.y_edges.push([t, 0.0, 0.0]);
                break;
            }
            let tau = t.abs();
            let s = half_chord(tau, radius);
            self.y_edges
                .push([t, s, s * tau + radius * radius * (tau / radius).acos()]);
        }
        for (c, edges) in self.x_edges.windows(2).enumerate() {
            let ((xa, ea), (xb, eb)) = (edges[0], edges[1]);
            let ix = wrap(col0 + c as i64, n);
            let mut below_previous = 0.0;
            for (r, &[t, s, e_s]) in self.y_edges.iter().enumerate() {
                let clip = |u: f64, e: f64| {
                    if u <= -s {
                        (-s, -e_s)
                    } else if u >= s {
                        (s, e_s)
                    } else {
                        (u, e)
                    }
                };
                let (u0, e0) = clip(xa, ea);
                let (u1, e1) = clip(xb, eb);
                let cap = 0.5 * (e1 - e0) - t.abs() * (u1 - u0);
                let below = if t >= 0.0 { eb - ea - cap } else { cap };
                let iy = wrap(row0 + r as i64, n);
                self.weights[iy * n + ix] += (below - below_previous) * inv_area;
                below_previous = below;
            }
        }
    }

    /// Transform `weights` and add its F^2 and sigma^2 to the sums.
    fn accumulate(&mut self) {
        let n = self.config.grid;
        let n_half = n / 2 + 1;
        let n_packed = n.div_ceil(2);
        // Columns 2p and 2p + 1 of the weights as the real and imaginary parts of packed row p
        // (a transpose; TILE grid rows at a time keep the writes contiguous).
        for j_start in (0..n).step_by(TILE) {
            let j_end = (j_start + TILE).min(n);
            for (p, z_row) in self.packed.chunks_exact_mut(n).enumerate() {
                for (j, z) in (j_start..j_end).zip(&mut z_row[j_start..j_end]) {
                    let w_row = &self.weights[j * n..(j + 1) * n];
                    *z = Complex::new(w_row[2 * p], w_row.get(2 * p + 1).copied().unwrap_or(0.0));
                }
            }
        }
        // Transform along y: packed row p holds Z(l) = A_2p(l) + i A_2p+1(l).
        self.fft
            .process_with_scratch(&mut self.packed, &mut self.scratch);
        // Separate A = (Z(l) + conj Z(N-l))/2 and B = (Z(l) - conj Z(N-l))/(2i) for l <= N/2,
        // transposed back to rows of constant l.
        for p_start in (0..n_packed).step_by(TILE) {
            let p_end = (p_start + TILE).min(n_packed);
            for (l, row) in self.half.chunks_exact_mut(n).enumerate() {
                for p in p_start..p_end {
                    let z_row = &self.packed[p * n..(p + 1) * n];
                    let zl = z_row[l];
                    let zc = z_row[(n - l) % n].conj();
                    row[2 * p] = (zl + zc) * 0.5;
                    if 2 * p + 1 < n {
                        let d = zl - zc;
                        row[2 * p + 1] = Complex::new(0.5 * d.im, -0.5 * d.re);
                    }
                }
            }
        }
        // Transform along x: half[l N + k] = W(k, l) for l = 0..=N/2.
        self.fft
            .process_with_scratch(&mut self.half, &mut self.scratch);
        // F^2(k, l) = q(k) q(l) |W|^2; rows l > N/2 come from F^2(k, l) = F^2(N-k, N-l).
        let q = &self.power_weights;
        let mut total = 0.0;
        for (l, row) in self.half.chunks_exact(n).enumerate() {
            for ((p, w), qk) in self.row_power.iter_mut().zip(row).zip(q) {
                *p = qk * q[l] * w.norm_sqr();
            }
            if l == 0 {
                // F_N(0, 0) is the mean nu0, not a fluctuation.
                self.row_power[0] = 0.0;
            }
            let row_sum: f64 = self.row_power.iter().sum();
            for (s, p) in self.power_sum[l * n..(l + 1) * n]
                .iter_mut()
                .zip(&self.row_power)
            {
                *s += p;
            }
            if l != 0 && n - l >= n_half {
                let mirror = &mut self.power_sum[(n - l) * n..(n - l + 1) * n];
                mirror[0] += self.row_power[0];
                for (s, p) in mirror[1..].iter_mut().rev().zip(&self.row_power[1..]) {
                    *s += p;
                }
                total += 2.0 * row_sum;
            } else {
                total += row_sum;
            }
        }
        let side = n as f64 * self.cell_width;
        self.sigma2_sum += total / (side * side);
        self.n_snapshots += 1;
    }
}

/// E(u) = u sqrt(R^2 - u^2) + R^2 asin(u/R), for |u| <= R (R = `radius`).
fn antiderivative(u: f64, radius: f64) -> f64 {
    if u.abs() >= radius {
        // The disk's own edges, where most strips end.
        return (radius * radius * FRAC_PI_2).copysign(u);
    }
    u * half_chord(u, radius) + radius * radius * (u / radius).asin()
}

/// sqrt(R^2 - u^2), from (R - u)(R + u) so that it stays accurate near |u| = R.
fn half_chord(u: f64, radius: f64) -> f64 {
    ((radius - u) * (radius + u)).max(0.0).sqrt()
}

fn wrap(index: i64, n: usize) -> usize {
    index.rem_euclid(n as i64) as usize
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    fn random_disks(count: usize, box_length: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
        (0..count)
            .map(|_| {
                (
                    rng.random::<f64>() * box_length,
                    rng.random::<f64>() * box_length,
                )
            })
            .unzip()
    }

    fn spectrum(grid: usize, box_length: f64, exact: bool) -> ConcentrationSpectrum {
        spectrum_with(grid, box_length, exact, DEFAULT_FILTER_HALF_WIDTH)
    }

    fn spectrum_with(grid: usize, box_length: f64, exact: bool, m: usize) -> ConcentrationSpectrum {
        let config = SpectrumConfig {
            exact,
            filter_half_width: m,
            ..SpectrumConfig::new(grid)
        };
        ConcentrationSpectrum::new(config, box_length).unwrap()
    }

    fn relative_error(value: f64, reference: f64) -> f64 {
        ((value - reference) / reference).abs()
    }

    /// Naive DFT of the weights, normalised as F^2 with H(k) H(l) applied, for reference.
    fn naive_power(spec: &ConcentrationSpectrum) -> Vec<f64> {
        let n = spec.config.grid;
        let mut power = vec![0.0; n * n];
        for l in 0..n {
            for k in 0..n {
                if k == 0 && l == 0 {
                    continue;
                }
                let mut sum = Complex::new(0.0, 0.0);
                for j in 0..n {
                    for i in 0..n {
                        let phase = -2.0 * PI * ((k * i + l * j) % n) as f64 / n as f64;
                        sum += Complex::from_polar(spec.weights[j * n + i], phase);
                    }
                }
                power[l * n + k] = spec.power_weights[k] * spec.power_weights[l] * sum.norm_sqr();
            }
        }
        power
    }

    #[test]
    fn spectrum_satisfies_parseval_per_snapshot() {
        for exact in [false, true] {
            let box_length = 41.6;
            let mut spec = spectrum(64, box_length, exact);
            let (x, y) = random_disks(700, box_length, 7);
            let field = spec.field(&x, &y, &[]).to_vec();
            let n2 = field.len() as f64;
            let mean = field.iter().sum::<f64>() / n2;
            let variance = field.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / n2;
            spec.add_snapshot(&x, &y, &[]);
            let side = 64.0 * spec.cell_width();
            let total: f64 = spec.power_sum().iter().sum();
            assert!(relative_error(spec.sigma2_sum(), variance) < 1e-12);
            assert!(relative_error(total / (side * side), spec.sigma2_sum()) < 1e-12);
        }
    }

    #[test]
    fn filter_sums_to_one() {
        for (m, ic) in [(5, 1.0), (0, 1.0), (3, 0.7), (10, 2.5)] {
            let taps = filter_taps(m, ic);
            let g: f64 = taps
                .iter()
                .flat_map(|a| taps.iter().map(move |b| a * b))
                .sum();
            assert!((g - 1.0).abs() < 1e-15, "M = {m}, ic = {ic}: sum g = {g}");
        }
        // One disk spreads c0 g(k, l) around its cell and nothing elsewhere.
        let mut spec = spectrum(32, 20.0, false);
        let a = spec.cell_width();
        let field = spec.field(&[0.5 * a], &[31.5 * a], &[]).to_vec();
        let c0 = PI / (4.0 * a * a);
        let taps = filter_taps(5, 1.0);
        for (index, value) in field.iter().enumerate() {
            let (k, l) = (index % 32, index / 32);
            let (dk, dl) = ((k + 5) % 32, (l + 32 + 5 - 31) % 32);
            let expected = if dk <= 10 && dl <= 10 {
                c0 * taps[dk] * taps[dl]
            } else {
                0.0
            };
            assert!((value - expected).abs() < 1e-14 * c0, "cell ({k}, {l})");
        }
    }

    #[test]
    fn mean_field_equals_area_fraction() {
        for exact in [false, true] {
            let box_length = 30.0;
            let mut spec = spectrum(48, box_length, exact);
            let (x, y) = random_disks(300, box_length, 3);
            let field = spec.field(&x, &y, &[]);
            let mean = field.iter().sum::<f64>() / field.len() as f64;
            let nu = 300.0 * PI / 4.0 / (box_length * box_length);
            assert!(relative_error(mean, nu) < 1e-14, "exact = {exact}");
        }
    }

    #[test]
    fn exact_areas_sum_to_quarter_pi() {
        let box_length = 20.0;
        let mut spec = spectrum(32, box_length, true);
        let a = spec.cell_width();
        let disks = [
            (3.0 * a, 5.0 * a),        // on a cell corner
            (0.0, 0.0),                // on the corner of the periodic cell
            (box_length - 1e-12, 0.2), // straddling the right and bottom edges
            (box_length - 0.3, box_length - 0.1),
            (7.5 * a, 2.0 * a + 1e-13), // just above a horizontal edge
            (11.3, 4.0 * a - 0.5),      // touching an edge from below
        ];
        for (x, y) in disks {
            spec.deposit(&[x], &[y], &[]);
            let area: f64 = spec.weights.iter().sum::<f64>() * a * a;
            assert!(relative_error(area, PI / 4.0) < 1e-14, "disk at ({x}, {y})");
            assert!(spec.weights.iter().all(|&w| w >= -1e-15));
        }
        // A disk on a cell corner puts a quarter of its area in each of the four cells.
        spec.deposit(&[3.0 * a], &[5.0 * a], &[]);
        for (i, j) in [(2, 4), (3, 4), (2, 5), (3, 5)] {
            let quarter = spec.weights[j * 32 + i] * a * a;
            assert!(
                relative_error(quarter, PI / 16.0) < 1e-13,
                "cell ({i}, {j})"
            );
        }
    }

    fn random_diameters(count: usize, seed: u64) -> Vec<f64> {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
        (0..count)
            .map(|_| 0.5 + 2.0 * rng.random::<f64>())
            .collect()
    }

    #[test]
    fn sized_field_mean_is_the_area_fraction() {
        for exact in [false, true] {
            let box_length = 30.0;
            let mut spec = spectrum(48, box_length, exact);
            let (x, y) = random_disks(300, box_length, 4);
            let d = random_diameters(300, 5);
            let field = spec.field(&x, &y, &d);
            let mean = field.iter().sum::<f64>() / field.len() as f64;
            let nu = d.iter().map(|d| PI / 4.0 * d * d).sum::<f64>() / (box_length * box_length);
            assert!(relative_error(mean, nu) < 1e-14, "exact = {exact}");
        }
    }

    #[test]
    fn unit_diameters_are_equal_disks_bitwise() {
        for exact in [false, true] {
            let box_length = 25.0;
            let (x, y) = random_disks(200, box_length, 8);
            let ones = vec![1.0; x.len()];
            let (mut a, mut b) = (
                spectrum(32, box_length, exact),
                spectrum(32, box_length, exact),
            );
            assert_eq!(a.field(&x, &y, &[]), b.field(&x, &y, &ones));
            a.add_snapshot(&x, &y, &[]);
            b.add_snapshot(&x, &y, &ones);
            assert_eq!(a.power_sum(), b.power_sum());
            assert_eq!(a.sigma2_sum().to_bits(), b.sigma2_sum().to_bits());
        }
    }

    #[test]
    fn exact_areas_of_sized_disks_are_their_areas() {
        let box_length = 20.0;
        let mut spec = spectrum(32, box_length, true);
        let a = spec.cell_width();
        let places = [
            (3.0 * a, 5.0 * a),
            (0.0, 0.0),
            (box_length - 1e-12, 0.2),
            (box_length - 0.3, box_length - 0.1),
            (7.5 * a, 2.0 * a + 1e-13),
            (11.3, 4.0 * a - 0.5),
        ];
        for d in [0.1, 0.37, 1.0, 1.7, 3.3, 6.0] {
            for (x, y) in places {
                spec.deposit(&[x], &[y], &[d]);
                let area: f64 = spec.weights.iter().sum::<f64>() * a * a;
                let expected = PI / 4.0 * d * d;
                assert!(
                    relative_error(area, expected) < 1e-13,
                    "d {d} at ({x}, {y})"
                );
                assert!(spec.weights.iter().all(|&w| w >= -1e-15 * d * d));
            }
            // On a cell corner: a quarter of the disk in each quadrant of cells around it.
            spec.deposit(&[8.0 * a], &[8.0 * a], &[d]);
            let quadrant: f64 = (0..8)
                .flat_map(|j| (0..8).map(move |i| j * 32 + i))
                .map(|index| spec.weights[index])
                .sum();
            assert!(
                relative_error(quadrant * a * a, PI / 16.0 * d * d) < 1e-13,
                "d {d}"
            );
        }
        // Several sizes at once: the areas add up.
        let d = [0.4, 2.5, 1.0];
        spec.deposit(&[1.0, 9.0, 19.9], &[2.0, 14.2, 0.05], &d);
        let area: f64 = spec.weights.iter().sum::<f64>() * a * a;
        let expected: f64 = d.iter().map(|d| PI / 4.0 * d * d).sum();
        assert!(relative_error(area, expected) < 1e-13);
    }

    #[test]
    fn exact_areas_of_a_large_disk_match_quadrature() {
        let mut spec = spectrum(64, 30.0, true);
        let a = spec.cell_width();
        let (x, y, d) = (10.13, 7.71, 2.3);
        let radius = 0.5 * d;
        spec.deposit(&[x], &[y], &[d]);
        let steps = 200_000;
        let (i0, j0) = (((x - radius) / a) as usize, ((y - radius) / a) as usize);
        let cells = || (j0..j0 + 7).flat_map(move |j| (i0..i0 + 7).map(move |i| j * 64 + i));
        for index in cells() {
            let w = spec.weights[index];
            let (i, j) = ((index % 64) as f64, (index / 64) as f64);
            let (x0, x1) = (i * a - x, (i + 1.0) * a - x);
            let (y0, y1) = (j * a - y, (j + 1.0) * a - y);
            let dx = (x1 - x0) / steps as f64;
            let area: f64 = (0..steps)
                .map(|s| {
                    let u = x0 + (s as f64 + 0.5) * dx;
                    let h = (radius * radius - u * u).max(0.0).sqrt();
                    (y1.min(h) - y0.max(-h)).max(0.0) * dx
                })
                .sum();
            assert!((w * a * a - area).abs() < 1e-8, "cell ({i}, {j})");
        }
        let reached: f64 = cells().map(|index| spec.weights[index]).sum();
        assert!(relative_error(reached * a * a, PI / 4.0 * d * d) < 1e-14);
    }

    #[test]
    fn exact_areas_near_the_centre_lines_are_accurate() {
        // A cell edge passing eps from the centre leaves R^2 acos(eps/R) - eps sqrt(R^2 - eps^2)
        // of the disk on its far side: in one row below a horizontal edge, or one column left
        // of a vertical edge.
        let mut spec = spectrum(32, 20.0, true);
        let a = spec.cell_width();
        let segment = |eps: f64| {
            RADIUS * RADIUS * (eps / RADIUS).acos() - eps * ((RADIUS - eps) * (RADIUS + eps)).sqrt()
        };
        for eps in [1e-13, 1e-9, 1e-5, 0.1] {
            let y = 10.0 * a + eps;
            spec.deposit(&[7.3], &[y], &[]);
            let row: f64 = spec.weights[9 * 32..10 * 32].iter().sum::<f64>() * a * a;
            let expected = segment(y - 10.0 * a);
            assert!(
                (row - expected).abs() < 1e-15,
                "eps = {eps}: {row} vs {expected}"
            );
            let x = 10.0 * a + eps;
            spec.deposit(&[x], &[7.3], &[]);
            let column: f64 = spec.weights.iter().skip(9).step_by(32).sum::<f64>() * a * a;
            let expected = segment(x - 10.0 * a);
            assert!(
                (column - expected).abs() < 1e-15,
                "eps = {eps}: {column} vs {expected}"
            );
        }
    }

    #[test]
    fn exact_areas_match_quadrature() {
        let mut spec = spectrum(64, 30.0, true);
        let a = spec.cell_width();
        let (x, y) = (10.13, 7.71);
        spec.deposit(&[x], &[y], &[]);
        // Midpoint rule over x of the chord inside each cell the disk can reach.
        let steps = 200_000;
        for index in (14..19).flat_map(|j| (19..24).map(move |i| j * 64 + i)) {
            let w = spec.weights[index];
            let (i, j) = ((index % 64) as f64, (index / 64) as f64);
            let (x0, x1) = (i * a - x, (i + 1.0) * a - x);
            let (y0, y1) = (j * a - y, (j + 1.0) * a - y);
            let dx = (x1 - x0) / steps as f64;
            let area: f64 = (0..steps)
                .map(|s| {
                    let u = x0 + (s as f64 + 0.5) * dx;
                    let h = (RADIUS * RADIUS - u * u).max(0.0).sqrt();
                    (y1.min(h) - y0.max(-h)).max(0.0) * dx
                })
                .sum();
            assert!((w * a * a - area).abs() < 1e-9, "cell ({i}, {j})");
        }
        let reached: f64 = (14..19)
            .flat_map(|j| (19..24).map(move |i| j * 64 + i))
            .map(|index| spec.weights[index])
            .sum();
        assert!(relative_error(reached * a * a, PI / 4.0) < 1e-14);
    }

    #[test]
    fn cosine_power_peaks_at_its_wavevector() {
        for n in [32, 15] {
            let mut spec = spectrum(n, n as f64 * 0.65, false);
            let (k0, l0) = (3, n - 2);
            for j in 0..n {
                for i in 0..n {
                    let phase = 2.0 * PI * ((k0 * i + l0 * j) % n) as f64 / n as f64;
                    spec.weights[j * n + i] = 1.5 + phase.cos();
                }
            }
            spec.accumulate();
            // F_N = H(k0) H(l0) / 2 at +/-(k0, l0).
            let side = n as f64 * spec.cell_width();
            let q = &spec.power_weights;
            let peak = q[k0] * q[l0] * (n * n) as f64 * (n * n) as f64 / 4.0;
            let taps = filter_taps(5, 1.0);
            let h = |k: usize| -> f64 {
                (-5..=5_isize)
                    .zip(&taps)
                    .map(|(m, t)| t * (2.0 * PI * (k as isize * m) as f64 / n as f64).cos())
                    .sum::<f64>()
            };
            let expected_peak = side * side * (h(k0) * h(l0) / 2.0).powi(2);
            assert!(relative_error(peak, expected_peak) < 1e-12);
            for (index, &p) in spec.power_sum().iter().enumerate() {
                let (k, l) = (index % n, index / n);
                if (k, l) == (k0, l0) || (k, l) == (n - k0, n - l0) {
                    assert!(relative_error(p, peak) < 1e-12, "N = {n}");
                } else {
                    assert!(p < 1e-24 * peak, "N = {n}: power {p} at ({k}, {l})");
                }
            }
        }
    }

    #[test]
    fn fast_transform_matches_naive_dft() {
        for (n, exact) in [(8, false), (9, true), (12, true), (17, false)] {
            let box_length = n as f64 * 0.9;
            let mut spec = spectrum_with(n, box_length, exact, 3);
            let (x, y) = random_disks(40, box_length, n as u64);
            spec.deposit(&x, &y, &[]);
            let reference = naive_power(&spec);
            spec.accumulate();
            let scale = reference.iter().cloned().fold(0.0, f64::max);
            for (p, r) in spec.power_sum().iter().zip(&reference) {
                assert!((p - r).abs() < 1e-12 * scale, "N = {n}: {p} vs {r}");
            }
        }
    }

    #[test]
    fn invalid_parameters_are_named() {
        let name = |config: SpectrumConfig, box_length: f64| match ConcentrationSpectrum::new(
            config, box_length,
        ) {
            Err(Error::InvalidParameter { name, .. }) => name,
            other => panic!("expected InvalidParameter, got {other:?}"),
        };
        let base = SpectrumConfig::new(64);
        assert_eq!(name(SpectrumConfig::new(4), 10.0), "spectrum_grid");
        let wide = SpectrumConfig {
            filter_half_width: 32,
            ..base
        };
        assert_eq!(name(wide, 10.0), "filter_half_width");
        for ic in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert_eq!(name(SpectrumConfig { ic, ..base }, 10.0), "ic");
        }
        assert_eq!(name(base, 0.5), "box_length");
        assert_eq!(name(base, f64::NAN), "box_length");
    }

    #[test]
    fn reset_forgets_snapshots() {
        let mut spec = spectrum(16, 12.0, false);
        let (x, y) = random_disks(50, 12.0, 1);
        spec.add_snapshot(&x, &y, &[]);
        let once = spec.power_sum().to_vec();
        spec.add_snapshot(&x, &y, &[]);
        assert_eq!(spec.n_snapshots(), 2);
        spec.reset();
        assert_eq!((spec.n_snapshots(), spec.sigma2_sum()), (0, 0.0));
        assert!(spec.power_sum().iter().all(|&p| p == 0.0));
        spec.add_snapshot(&x, &y, &[]);
        assert_eq!(spec.power_sum(), &once[..]);
    }
}
