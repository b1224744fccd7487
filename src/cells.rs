//! Contact search on a grid of square cells of width >= d (a linked-cell list built by counting
//! sort), across the sliding boundary. Knows nothing of time or collision rules.

use crate::boundary::LeesEdwards;
use crate::state::DiskState;
use rayon::prelude::*;

/// A pair that overlaps and approaches, with the geometry found at detection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    pub i: u32,
    pub j: u32,
    /// r_i - r_j through the nearest image.
    pub dx: f64,
    pub dy: f64,
    /// Velocity shift of j's image (0 or -/+ gamma L), added to u_i - u_j.
    pub du: f64,
    /// d - |r_ij| at detection.
    pub overlap: f64,
    /// The pair did not overlap one step earlier (a first contact, not a repeat).
    pub first: bool,
}

/// Fewer disks than this are searched on the calling thread only.
const PARALLEL_MIN_DISKS: usize = 4096;

/// The cell grid with its per-row contact buffers (scratch reused every step).
#[derive(Debug, Clone)]
pub struct CellGrid {
    nx: usize,
    width: f64,
    /// Disks of cell c are order[start[c]..start[c + 1]].
    start: Vec<u32>,
    order: Vec<u32>,
    cell_of: Vec<u32>,
    rows: Vec<Vec<Contact>>,
}

impl CellGrid {
    /// A grid over a cell of side `box_length` whose cells are at least `min_width` wide.
    pub fn new(box_length: f64, min_width: f64, n_disks: usize) -> Self {
        let nx = ((box_length / min_width).floor() as usize).max(1);
        Self {
            nx,
            width: box_length / nx as f64,
            start: vec![0; nx * nx + 1],
            order: vec![0; n_disks],
            cell_of: vec![0; n_disks],
            rows: vec![Vec::new(); nx],
        }
    }

    pub fn cells_per_side(&self) -> usize {
        self.nx
    }

    #[inline]
    fn cell_index(&self, x: f64, y: f64) -> usize {
        let cx = ((x / self.width) as usize).min(self.nx - 1);
        let cy = ((y / self.width) as usize).min(self.nx - 1);
        cy * self.nx + cx
    }

    /// Counting sort of the disks by cell.
    pub fn rebuild(&mut self, state: &DiskState) {
        self.start.iter_mut().for_each(|s| *s = 0);
        for k in 0..state.len() {
            let c = self.cell_index(state.x[k], state.y[k]);
            self.cell_of[k] = c as u32;
            self.start[c + 1] += 1;
        }
        for c in 0..self.nx * self.nx {
            self.start[c + 1] += self.start[c];
        }
        // `start[c]` is used as the insertion cursor and restored afterwards.
        for k in 0..state.len() {
            let c = self.cell_of[k] as usize;
            self.order[self.start[c] as usize] = k as u32;
            self.start[c] += 1;
        }
        for c in (1..=self.nx * self.nx).rev() {
            self.start[c] = self.start[c - 1];
        }
        self.start[0] = 0;
    }

    #[inline]
    fn disks_in(&self, cx: usize, cy: usize) -> &[u32] {
        let c = cy * self.nx + cx;
        &self.order[self.start[c] as usize..self.start[c + 1] as usize]
    }

    /// Find every pair closer than `contact` that approaches, row by row (in parallel for large
    /// systems). `dt` is the step just flown, used to tell first contacts from repeats. The
    /// contacts come out in a fixed order (by cell), whatever the thread count.
    pub fn find_contacts(&mut self, state: &DiskState, le: &LeesEdwards, contact: f64, dt: f64) {
        let mut rows = std::mem::take(&mut self.rows);
        let search = |(row, out): (usize, &mut Vec<Contact>)| {
            out.clear();
            self.search_row(row, state, le, contact, dt, out);
        };
        if state.len() >= PARALLEL_MIN_DISKS {
            rows.par_iter_mut().enumerate().for_each(search);
        } else {
            rows.iter_mut().enumerate().for_each(search);
        }
        self.rows = rows;
    }

    /// The contacts of the last search, in their fixed order.
    pub fn contacts(&self) -> impl Iterator<Item = &Contact> {
        self.rows.iter().flatten()
    }

    /// Half-stencil search from the cells of one row: the cell itself, east, and the three cells
    /// above; the top row looks into row 0 through the sliding image, where the cells above a
    /// cell are four columns shifted by the offset.
    fn search_row(
        &self,
        row: usize,
        state: &DiskState,
        le: &LeesEdwards,
        contact: f64,
        dt: f64,
        out: &mut Vec<Contact>,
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
                    check_pair(i, j, state, le, contact, dt, out);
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
                    check_pair(i, j, state, le, contact, dt, out);
                }
                for k in 0..n_up {
                    for &j in self.disks_in((first_col + k) % nx, up) {
                        check_pair(i, j, state, le, contact, dt, out);
                    }
                }
            }
        }
    }
}

#[inline(always)]
fn check_pair(
    i: u32,
    j: u32,
    s: &DiskState,
    le: &LeesEdwards,
    contact: f64,
    dt: f64,
    out: &mut Vec<Contact>,
) {
    let (iu, ju) = (i as usize, j as usize);
    let sep = le.separation(s.x[iu], s.y[iu], s.x[ju], s.y[ju]);
    let r2 = sep.dx * sep.dx + sep.dy * sep.dy;
    if r2 >= contact * contact {
        return;
    }
    let gx = s.u[iu] - s.u[ju] + sep.du;
    let gy = s.v[iu] - s.v[ju];
    // Approaching: g . k > 0 with k = -r_ij / |r_ij|.
    if gx * sep.dx + gy * sep.dy >= 0.0 {
        return;
    }
    let (px, py) = (sep.dx - dt * gx, sep.dy - dt * gy);
    out.push(Contact {
        i,
        j,
        dx: sep.dx,
        dy: sep.dy,
        du: sep.du,
        overlap: contact - r2.sqrt(),
        first: px * px + py * py >= contact * contact,
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    fn brute_force(s: &DiskState, le: &LeesEdwards) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for i in 0..s.len() {
            for j in 0..s.len() {
                if i == j {
                    continue;
                }
                let sep = le.separation(s.x[i], s.y[i], s.x[j], s.y[j]);
                let gx = s.u[i] - s.u[j] + sep.du;
                let gy = s.v[i] - s.v[j];
                if sep.dx * sep.dx + sep.dy * sep.dy < 1.0
                    && gx * sep.dx + gy * sep.dy < 0.0
                    && i < j
                {
                    out.push((i as u32, j as u32));
                }
            }
        }
        out
    }

    #[test]
    fn grid_search_equals_brute_force() {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
        for &(l, n) in &[(4.0, 12usize), (5.5, 20), (10.3, 150), (17.0, 400)] {
            for trial in 0..20 {
                let mut le = LeesEdwards::new(l, 1.0);
                le.offset = if trial == 0 {
                    0.0
                } else {
                    rng.random::<f64>() * l
                };
                let s = DiskState {
                    x: (0..n).map(|_| rng.random::<f64>() * l).collect(),
                    y: (0..n)
                        .map(|k| {
                            if k < 4 {
                                [0.0, l * (1.0 - 1e-16), 0.2, l - 0.2][k]
                            } else {
                                rng.random::<f64>() * l
                            }
                        })
                        .collect(),
                    u: (0..n).map(|_| rng.random::<f64>() * 2.0 - 1.0).collect(),
                    v: (0..n).map(|_| rng.random::<f64>() * 2.0 - 1.0).collect(),
                };
                let mut s = s;
                for k in 0..n {
                    s.y[k] = crate::boundary::wrap_coordinate(s.y[k], l);
                }
                let mut grid = CellGrid::new(l, 1.0, n);
                grid.rebuild(&s);
                grid.find_contacts(&s, &le, 1.0, 0.01);
                let mut found: Vec<(u32, u32)> = grid
                    .contacts()
                    .map(|c| (c.i.min(c.j), c.i.max(c.j)))
                    .collect();
                found.sort_unstable();
                let n_found = found.len();
                found.dedup();
                assert_eq!(n_found, found.len(), "a pair was found twice (L = {l})");
                assert_eq!(
                    found,
                    brute_force(&s, &le),
                    "L = {l}, offset = {}",
                    le.offset
                );
            }
        }
    }
}
