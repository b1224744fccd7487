//! A grid of square cells over the sliding cell, built by counting sort, and the search for every
//! pair of disks closer than a cut-off across the sliding boundary. Knows nothing of time.

use crate::geometry::boundary::LeesEdwards;
use crate::{parallel_min_disks, team};

/// A pair of disks within the cut-off, with the image of j it was found through:
/// r_ij = r_i - r_j - sy (D, L) - sx (L, 0), where D is the (unwrapped) offset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Pair {
    pub i: u32,
    pub j: u32,
    pub sx: i8,
    pub sy: i8,
}

/// The pairs found from one row of cells: most need no image (`direct`, r_ij = r_i - r_j),
/// the rest, at the cell's edges, carry theirs.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RowPairs {
    pub direct: Vec<[u32; 2]>,
    pub imaged: Vec<Pair>,
}

impl RowPairs {
    pub fn heap_bytes(&self) -> usize {
        std::mem::size_of::<[u32; 2]>() * self.direct.capacity()
            + std::mem::size_of::<Pair>() * self.imaged.capacity()
    }

    pub fn clear(&mut self) {
        self.direct.clear();
        self.imaged.clear();
    }

    /// Give back what a row holds beyond its pairs and about twice the slack it grows by
    /// (`near_in_run`: an eighth and 16): the capacities would otherwise follow the largest
    /// count a row ever had, which in a long run creeps up with the flow's fluctuations (at
    /// nu = 0.1, 10^4 disks, from 39 to 57 bytes a disk over 20,000 steps).
    pub fn trim(&mut self) {
        trim(&mut self.direct);
        trim(&mut self.imaged);
    }
}

#[derive(Debug, Clone, Default)]
pub struct CellGrid {
    nx: usize,
    width: f64,
    /// Disks of cell c are order[start[c]..start[c + 1]].
    start: Vec<u32>,
    order: Vec<u32>,
    cell_of: Vec<u32>,
    /// Per piece of the sort, per cell: a count, then where its next disk goes (empty on the
    /// serial paths; at most two counts a disk).
    cursors: Vec<u32>,
}

/// Disks per piece of the sort, at least, and pieces at most (each counts into all cells).
const SORT_PIECE_MIN: usize = 4096;
const SORT_PIECES_MAX: usize = 4;

/// The slots of `CellGrid::order`, written from several pieces of the sort at once.
#[derive(Clone, Copy)]
struct Slots(*mut u32);
// SAFETY: the pieces write disjoint slots (`CellGrid::sort_in_pieces`).
unsafe impl Send for Slots {}
unsafe impl Sync for Slots {}

impl Slots {
    /// # Safety
    /// `slot` is within the slice and no other thread writes or reads it meanwhile.
    unsafe fn write(self, slot: usize, value: u32) {
        unsafe { *self.0.add(slot) = value };
    }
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

    /// Counting sort of disks with positions in [0, L) by cell: a cell's disks in ascending
    /// index, whatever the thread count (from `parallel_min_disks` on, in pieces side by side).
    pub fn sort(&mut self, x: &[f64], y: &[f64]) {
        let n = x.len();
        self.order.resize(n, 0);
        self.cell_of.resize(n, 0);
        let (nx, w) = (self.nx, self.width);
        let cell = |((c, x), y): ((&mut u32, &f64), &f64)| {
            let cx = ((x / w) as usize).min(nx - 1);
            let cy = ((y / w) as usize).min(nx - 1);
            *c = (cy * nx + cx) as u32;
        };
        let parallel = n >= parallel_min_disks();
        team::for_chunks(parallel, &mut self.cell_of, |first, of| {
            of.iter_mut()
                .zip(&x[first..])
                .zip(&y[first..])
                .for_each(cell);
        });
        if !parallel {
            self.sort_in_one_piece();
            return;
        }
        // At most two counts a disk in all (sparse scenes have more cells than disks).
        let most = (n / SORT_PIECE_MIN).min(2 * n / (nx * nx));
        self.sort_in_pieces(rayon::current_num_threads().min(SORT_PIECES_MAX).min(most));
    }

    /// The counting sort of `cell_of` into `order` and `start`, the disks cut into `pieces`
    /// runs: each run counts its disks per cell, then places them (a run's disks of a cell come
    /// after those of the runs before it). The result is that of one piece.
    fn sort_in_pieces(&mut self, pieces: usize) {
        let (n, cells) = (self.cell_of.len(), self.nx * self.nx);
        let run = n.div_ceil(pieces.max(1)).max(1);
        let pieces = n.div_ceil(run);
        if pieces <= 1 {
            self.sort_in_one_piece();
            return;
        }
        self.cursors.resize(pieces * cells, 0);
        let mut runs: Vec<_> = (self.cursors.chunks_mut(cells))
            .zip(self.cell_of.chunks(run))
            .collect();
        team::for_each(true, &mut runs, |_, (counts, of)| {
            counts.fill(0);
            for &c in of.iter() {
                counts[c as usize] += 1;
            }
        });
        // Each count becomes the first slot of its run's disks in its cell.
        let mut next = 0u32;
        for c in 0..cells {
            self.start[c] = next;
            for p in 0..pieces {
                let k = p * cells + c;
                let m = self.cursors[k];
                self.cursors[k] = next;
                next += m;
            }
        }
        self.start[cells] = next;
        let order = Slots(self.order.as_mut_ptr());
        let mut runs: Vec<_> = (self.cursors.chunks_mut(cells))
            .zip(self.cell_of.chunks(run))
            .collect();
        team::for_each(true, &mut runs, |p, (cursor, of)| {
            for (k, &c) in (p * run..).zip(of.iter()) {
                let slot = &mut cursor[c as usize];
                // SAFETY: the runs' cursors of a cell start at disjoint slots, each advanced
                // once per disk of its run and cell: every slot below n is written once.
                unsafe { order.write(*slot as usize, k as u32) };
                *slot += 1;
            }
        });
    }

    /// The counting sort in one piece.
    fn sort_in_one_piece(&mut self) {
        counting_sort(
            &self.cell_of,
            self.nx * self.nx,
            &mut self.start,
            &mut self.order,
        );
    }

    /// Heap bytes: (those per disk, those of the grid's cells).
    pub fn heap_bytes(&self) -> (usize, usize) {
        (
            4 * (self.order.capacity() + self.cell_of.capacity()),
            4 * (self.start.capacity() + self.cursors.capacity()),
        )
    }

    /// Rows (and columns) of cells.
    pub fn rows(&self) -> usize {
        self.nx
    }

    /// The first slot of row `row` (0..=nx) once the disks are in cell order.
    pub fn row_start(&self, row: usize) -> usize {
        self.start[row * self.nx] as usize
    }

    /// After the disks were permuted into cell order, cell c holds slots start[c]..start[c+1].
    pub fn relabel_in_order(&mut self) {
        let parallel = self.order.len() >= parallel_min_disks();
        team::for_chunks(parallel, &mut self.order, |first, order| {
            for (slot, o) in (first..).zip(order.iter_mut()) {
                *o = slot as u32;
            }
        });
    }

    /// Every pair closer than `cutoff` (positions in [0, L), offset in [0, L)), one list per
    /// row of cells, in a fixed order whatever the thread count. The disks must be in cell
    /// order (`sort`, then permuted by `order`): each cell is then a run of slots, and so are
    /// a cell with its east neighbour and three neighbouring cells of a row.
    pub fn pairs_within(
        &self,
        x: &[f64],
        y: &[f64],
        le: &LeesEdwards,
        cutoff: f64,
        rows: &mut Vec<RowPairs>,
    ) {
        debug_assert!(self.usable());
        debug_assert!(self.order.iter().enumerate().all(|(k, &o)| o as usize == k));
        rows.resize_with(self.nx, RowPairs::default);
        team::for_each(x.len() >= parallel_min_disks(), rows, |row, out| {
            out.clear();
            self.search_row(row, x, y, le, cutoff, out);
            out.trim();
        });
    }

    /// Half stencil from the cells of one row: the cell itself, east, and the three cells above;
    /// the top row looks into row 0 through the sliding image, four columns shifted by D.
    /// Away from the cell's edges no image is involved and the runs are scanned directly.
    fn search_row(
        &self,
        row: usize,
        x: &[f64],
        y: &[f64],
        le: &LeesEdwards,
        cutoff: f64,
        out: &mut RowPairs,
    ) {
        let (nx, st) = (self.nx, &self.start);
        let slots = |c: usize| st[c] as usize..st[c + 1] as usize;
        let top = row + 1 == nx;
        let base = row * nx;
        let up = if top { 0 } else { base + nx };
        let shift = le.offset / self.width;
        for cx in 0..nx {
            let here = slots(base + cx);
            if here.is_empty() {
                continue;
            }
            // The cell itself and its east neighbour (one run unless east wraps).
            let east_inside = cx + 1 < nx;
            let run_end = if east_inside {
                st[base + cx + 2] as usize
            } else {
                here.end
            };
            for a in here.clone() {
                near_in_run(a, a + 1..run_end, x, y, cutoff, &mut out.direct);
            }
            if !east_inside {
                for_pairs(here.clone(), slots(base), x, y, le, cutoff, &mut out.imaged);
            }
            // The row above.
            if !top && cx >= 1 && east_inside {
                let run = st[up + cx - 1] as usize..st[up + cx + 2] as usize;
                for a in here.clone() {
                    near_in_run(a, run.clone(), x, y, cutoff, &mut out.direct);
                }
            } else {
                let (first_col, n_up) = if top {
                    let c = (cx as f64 - 1.0 - shift).floor().rem_euclid(nx as f64) as usize;
                    (c, 4)
                } else {
                    ((cx + nx - 1) % nx, 3)
                };
                for k in 0..n_up {
                    let col = (first_col + k) % nx;
                    for_pairs(
                        here.clone(),
                        slots(up + col),
                        x,
                        y,
                        le,
                        cutoff,
                        &mut out.imaged,
                    );
                }
            }
        }
    }
}

/// `v`'s capacity brought down to its length and an eighth and 16 once it exceeds its length
/// and a quarter and 32 (rare: a row whose count fell well below its peak).
fn trim<T>(v: &mut Vec<T>) {
    let n = v.len();
    if v.capacity() > n + n / 4 + 32 {
        v.shrink_to(n + n / 8 + 16);
    }
}

/// Pairs (a, b) for b in `run` closer than `cutoff` directly (no image between them). Branch
/// free: each candidate is written past the end of `out`, and kept by advancing the count.
#[inline(always)]
fn near_in_run(
    a: usize,
    run: std::ops::Range<usize>,
    x: &[f64],
    y: &[f64],
    cutoff: f64,
    out: &mut Vec<[u32; 2]>,
) {
    let (xa, ya, c2) = (x[a], y[a], cutoff * cutoff);
    let start = run.start;
    if out.capacity() - out.len() < run.len() {
        // Grow by an eighth, not twice over: the lists are most of the memory per disk.
        out.reserve_exact(run.len() + out.len() / 8 + 16);
    }
    let (xs, ys) = (&x[run.clone()], &y[run]);
    let ys = &ys[..xs.len()];
    let spare = out.spare_capacity_mut().as_mut_ptr();
    let mut n = 0;
    for k in 0..xs.len() {
        let (dx, dy) = (xa - xs[k], ya - ys[k]);
        // SAFETY: n <= k < run.len() <= the spare capacity (reserved above).
        unsafe { (*spare.add(n)).write([a as u32, (start + k) as u32]) };
        n += (dx * dx + dy * dy < c2) as usize;
    }
    // SAFETY: n <= run.len() <= the spare capacity, and its first n slots were written above.
    unsafe { out.set_len(out.len() + n) };
}

/// Pairs between the slots `here` and `there` through the nearest image.
#[inline]
fn for_pairs(
    here: std::ops::Range<usize>,
    there: std::ops::Range<usize>,
    x: &[f64],
    y: &[f64],
    le: &LeesEdwards,
    cutoff: f64,
    out: &mut Vec<Pair>,
) {
    for a in here {
        for b in there.clone() {
            push_if_near(a as u32, b as u32, x, y, le, cutoff, out);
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

/// A stable counting sort of 0..keys.len() by key (keys below `buckets`): `order` lists them
/// by key, a key's in ascending index, and `start[b]` is the place of key b's first (`start`
/// has buckets + 1 entries, the last `keys.len()`); `start` serves as the insertion cursor.
pub fn counting_sort(keys: &[u32], buckets: usize, start: &mut Vec<u32>, order: &mut Vec<u32>) {
    start.clear();
    start.resize(buckets + 1, 0);
    order.resize(keys.len(), 0);
    for &k in keys {
        start[k as usize + 1] += 1;
    }
    for b in 0..buckets {
        start[b + 1] += start[b];
    }
    for (i, &k) in keys.iter().enumerate() {
        let k = k as usize;
        order[start[k] as usize] = i as u32;
        start[k] += 1;
    }
    for b in (1..=buckets).rev() {
        start[b] = start[b - 1];
    }
    start[0] = 0;
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// The sort in any number of pieces is the stable sort by cell: the disks of a cell in
    /// ascending index, the cells in order.
    #[test]
    fn sort_in_pieces_is_the_stable_sort_by_cell() {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
        for &(l, n) in &[
            (10.0, 0usize),
            (10.0, 1),
            (10.0, 7),
            (30.0, 500),
            (80.0, 5000),
        ] {
            let x: Vec<f64> = (0..n).map(|_| rng.random::<f64>() * l).collect();
            let y: Vec<f64> = (0..n).map(|_| rng.random::<f64>() * l).collect();
            let mut grid = CellGrid::new(l, 1.3, n);
            grid.sort(&x, &y);
            let of = grid.cell_of.clone();
            let mut want: Vec<u32> = (0..n as u32).collect();
            want.sort_by_key(|&k| of[k as usize]);
            let cells = grid.nx * grid.nx;
            let want_start: Vec<u32> = (0..=cells)
                .map(|c| of.iter().filter(|&&o| (o as usize) < c).count() as u32)
                .collect();
            for pieces in 1..=6 {
                grid.order.fill(u32::MAX);
                grid.start.fill(u32::MAX);
                grid.sort_in_pieces(pieces);
                assert_eq!(grid.order, want, "{pieces} pieces, {n} disks");
                assert_eq!(grid.start, want_start, "{pieces} pieces, {n} disks");
            }
        }
    }

    #[test]
    fn grid_pairs_equal_brute_force_pairs() {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
        for &(l, n, cutoff) in &[
            (7.0, 30usize, 1.6),
            (10.3, 150, 1.0),
            (17.0, 400, 1.6),
            (30.0, 700, 2.5),
            (80.0, 5000, 1.6),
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
                // The search wants the disks in cell order: permute copies, then map back.
                let order = grid.order().to_vec();
                let xs: Vec<f64> = order.iter().map(|&k| x[k as usize]).collect();
                let ys: Vec<f64> = order.iter().map(|&k| y[k as usize]).collect();
                grid.relabel_in_order();
                let (mut rows, mut b) = (Vec::new(), Vec::new());
                grid.pairs_within(&xs, &ys, &le, cutoff, &mut rows);
                pairs_within_brute_force(&x, &y, &le, cutoff, &mut b);
                // (i < j, image of j seen from i): the same pair found from j flips the image.
                let key = |i: u32, j: u32, sx: i8, sy: i8| {
                    if i < j {
                        (i, j, sx, sy)
                    } else {
                        (j, i, -sx, -sy)
                    }
                };
                let direct = rows.iter().flat_map(|r| &r.direct);
                let imaged = rows.iter().flat_map(|r| &r.imaged);
                let mut ka: Vec<_> = direct
                    .map(|&[i, j]| key(order[i as usize], order[j as usize], 0, 0))
                    .chain(
                        imaged.map(|p| key(order[p.i as usize], order[p.j as usize], p.sx, p.sy)),
                    )
                    .collect();
                let mut kb: Vec<_> = b.iter().map(|p| key(p.i, p.j, p.sx, p.sy)).collect();
                ka.sort_unstable();
                kb.sort_unstable();
                let n_found = ka.len();
                ka.dedup();
                assert_eq!(n_found, ka.len(), "a pair was found twice (L = {l})");
                assert_eq!(ka, kb, "L = {l}, offset = {}", le.offset);
            }
        }
    }

    /// A row keeps its pairs and gives back a peak's room once its count falls well below it;
    /// within the slack it grows by, its capacity stays (no reallocation back and forth).
    #[test]
    fn trimmed_rows_keep_their_pairs_and_bounded_room() {
        let mut row = RowPairs::default();
        row.direct.extend((0..10_000u32).map(|k| [k, k + 1]));
        row.direct.truncate(1_000);
        row.trim();
        assert_eq!(
            row.direct,
            (0..1_000u32).map(|k| [k, k + 1]).collect::<Vec<_>>()
        );
        assert!(row.direct.capacity() <= 1_000 + 1_000 / 4 + 32);
        let kept = row.direct.capacity();
        row.direct.truncate(950);
        row.trim();
        assert_eq!(row.direct.capacity(), kept);
        row.imaged.reserve_exact(100);
        row.trim();
        assert!(row.imaged.capacity() <= 32);
    }
}
