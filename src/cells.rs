//! A grid of square cells over the sliding cell, built by counting sort, and the search for every
//! pair of disks closer than a cut-off across the sliding boundary. Knows nothing of time.

use crate::boundary::LeesEdwards;
use rayon::prelude::*;

/// A pair of disks within the cut-off, with the image of j it was found through:
/// r_ij = r_i - r_j - sy (D, L) - sx (L, 0), where D is the (unwrapped) offset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Pair {
    pub i: u32,
    pub j: u32,
    pub sx: i8,
    pub sy: i8,
}

/// Fewer disks than this are searched on the calling thread only.
const PARALLEL_MIN_DISKS: usize = 4096;

#[derive(Debug, Clone, Default)]
pub struct CellGrid {
    nx: usize,
    width: f64,
    /// Disks of cell c are order[start[c]..start[c + 1]].
    start: Vec<u32>,
    order: Vec<u32>,
    cell_of: Vec<u32>,
    rows: Vec<Vec<Pair>>,
}

impl CellGrid {
    /// A grid over a cell of side `box_length` whose cells are at least `min_width` wide, and
    /// no more than about 8 cells per disk (sparse scenes get wider cells, not more memory).
    pub fn new(box_length: f64, min_width: f64, n_disks: usize) -> Self {
        let most = ((8.0 * n_disks as f64).sqrt() as usize).max(4);
        let nx = ((box_length / min_width).floor() as usize).clamp(1, most);
        Self {
            nx,
            width: box_length / nx as f64,
            start: vec![0; nx * nx + 1],
            rows: vec![Vec::new(); nx],
            ..Self::default()
        }
    }

    /// The half stencil needs 3 distinct rows and 4 distinct columns across the boundary.
    pub fn usable(&self) -> bool {
        self.nx >= 4
    }

    /// Disks in cell order: a permutation of 0..n (valid after `sort`).
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Counting sort of disks with positions in [0, L) by cell.
    pub fn sort(&mut self, x: &[f64], y: &[f64]) {
        let n = x.len();
        self.order.resize(n, 0);
        self.cell_of.resize(n, 0);
        self.start.iter_mut().for_each(|s| *s = 0);
        let (nx, w) = (self.nx, self.width);
        for k in 0..n {
            let cx = ((x[k] / w) as usize).min(nx - 1);
            let cy = ((y[k] / w) as usize).min(nx - 1);
            let c = cy * nx + cx;
            self.cell_of[k] = c as u32;
            self.start[c + 1] += 1;
        }
        for c in 0..nx * nx {
            self.start[c + 1] += self.start[c];
        }
        // `start[c]` serves as the insertion cursor and is shifted back afterwards.
        for k in 0..n {
            let c = self.cell_of[k] as usize;
            self.order[self.start[c] as usize] = k as u32;
            self.start[c] += 1;
        }
        for c in (1..=nx * nx).rev() {
            self.start[c] = self.start[c - 1];
        }
        self.start[0] = 0;
    }

    /// After the disks were permuted into cell order, cell c holds slots start[c]..start[c+1].
    pub fn relabel_in_order(&mut self) {
        for (k, o) in self.order.iter_mut().enumerate() {
            *o = k as u32;
        }
    }

    #[inline]
    fn disks_in(&self, cx: usize, cy: usize) -> &[u32] {
        let c = cy * self.nx + cx;
        &self.order[self.start[c] as usize..self.start[c + 1] as usize]
    }

    /// Every pair closer than `cutoff` (positions in [0, L), offset in [0, L)), appended to
    /// `out` in a fixed order (by cell) whatever the thread count.
    pub fn pairs_within(
        &mut self,
        x: &[f64],
        y: &[f64],
        le: &LeesEdwards,
        cutoff: f64,
        out: &mut Vec<Pair>,
    ) {
        debug_assert!(self.usable());
        let mut rows = std::mem::take(&mut self.rows);
        let search = |(row, buf): (usize, &mut Vec<Pair>)| {
            buf.clear();
            self.search_row(row, x, y, le, cutoff, buf);
        };
        if x.len() >= PARALLEL_MIN_DISKS {
            rows.par_iter_mut().enumerate().for_each(search);
        } else {
            rows.iter_mut().enumerate().for_each(search);
        }
        out.clear();
        for r in &rows {
            out.extend_from_slice(r);
        }
        self.rows = rows;
    }

    /// Half stencil from the cells of one row: the cell itself, east, and the three cells above;
    /// the top row looks into row 0 through the sliding image, four columns shifted by D.
    fn search_row(
        &self,
        row: usize,
        x: &[f64],
        y: &[f64],
        le: &LeesEdwards,
        cutoff: f64,
        out: &mut Vec<Pair>,
    ) {
        let nx = self.nx;
        let top = row + 1 == nx;
        let up = if top { 0 } else { row + 1 };
        let shift = le.offset / self.width;
        for cx in 0..nx {
            let here = self.disks_in(cx, row);
            if here.is_empty() {
                continue;
            }
            for (a, &i) in here.iter().enumerate() {
                for &j in &here[a + 1..] {
                    push_if_near(i, j, x, y, le, cutoff, out);
                }
            }
            let east = self.disks_in((cx + 1) % nx, row);
            let first_col = if top {
                (cx as f64 - 1.0 - shift).floor().rem_euclid(nx as f64) as usize
            } else {
                (cx + nx - 1) % nx
            };
            let n_up = if top { 4 } else { 3 };
            for &i in here {
                for &j in east {
                    push_if_near(i, j, x, y, le, cutoff, out);
                }
                for k in 0..n_up {
                    for &j in self.disks_in((first_col + k) % nx, up) {
                        push_if_near(i, j, x, y, le, cutoff, out);
                    }
                }
            }
        }
    }
}

/// Every pair closer than `cutoff` by brute force, for cells too small for the grid.
pub fn pairs_within_brute_force(
    x: &[f64],
    y: &[f64],
    le: &LeesEdwards,
    cutoff: f64,
    out: &mut Vec<Pair>,
) {
    out.clear();
    for i in 0..x.len() as u32 {
        for j in i + 1..x.len() as u32 {
            push_if_near(i, j, x, y, le, cutoff, out);
        }
    }
}

#[inline(always)]
fn push_if_near(
    i: u32,
    j: u32,
    x: &[f64],
    y: &[f64],
    le: &LeesEdwards,
    cutoff: f64,
    out: &mut Vec<Pair>,
) {
    let (iu, ju) = (i as usize, j as usize);
    let l = le.box_length;
    let mut dy = y[iu] - y[ju];
    let sy = if dy > 0.5 * l {
        1.0
    } else if dy < -0.5 * l {
        -1.0
    } else {
        0.0
    };
    dy -= sy * l;
    // dx lies in (-2L, 2L): at most two whole-L corrections to the nearest image.
    let mut dx = x[iu] - x[ju] - sy * le.offset;
    let mut sx = 0.0;
    while dx > 0.5 * l {
        dx -= l;
        sx += 1.0;
    }
    while dx < -0.5 * l {
        dx += l;
        sx -= 1.0;
    }
    if dx * dx + dy * dy < cutoff * cutoff {
        out.push(Pair {
            i,
            j,
            sx: sx as i8,
            sy: sy as i8,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn grid_pairs_equal_brute_force_pairs() {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
        for &(l, n, cutoff) in &[
            (7.0, 30usize, 1.6),
            (10.3, 150, 1.0),
            (17.0, 400, 1.6),
            (30.0, 700, 2.5),
        ] {
            for trial in 0..20 {
                let mut le = LeesEdwards::new(l, 1.0);
                le.offset = if trial == 0 {
                    0.0
                } else {
                    rng.random::<f64>() * l
                };
                let x: Vec<f64> = (0..n).map(|_| rng.random::<f64>() * l).collect();
                let y: Vec<f64> = (0..n)
                    .map(|k| match k {
                        0 => 0.0,
                        1 => l * (1.0 - 1e-16),
                        _ => rng.random::<f64>() * l,
                    })
                    .collect();
                let mut grid = CellGrid::new(l, cutoff, n);
                assert!(grid.usable());
                grid.sort(&x, &y);
                let (mut a, mut b) = (Vec::new(), Vec::new());
                grid.pairs_within(&x, &y, &le, cutoff, &mut a);
                pairs_within_brute_force(&x, &y, &le, cutoff, &mut b);
                let key = |p: &Pair| (p.i.min(p.j), p.i.max(p.j));
                let mut ka: Vec<_> = a.iter().map(key).collect();
                let mut kb: Vec<_> = b.iter().map(key).collect();
                ka.sort_unstable();
                kb.sort_unstable();
                let n_found = ka.len();
                ka.dedup();
                assert_eq!(n_found, ka.len(), "a pair was found twice (L = {l})");
                assert_eq!(ka, kb, "L = {l}, offset = {}", le.offset);
            }
        }
    }
}
