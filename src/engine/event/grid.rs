//! The cell grid of the event-driven method: square cells of width w >= the largest diameter
//! (so touching disks are in neighbouring cells) in rows that move with the mean flow, and the stencil of cells
//! that can hold a disk's collision partners.
//!
//! Why moving rows: in a fixed grid a disk crosses about gamma L / (4 w) cells per unit time
//! just by being carried along (13 at L = 51, where it has about 2 collisions), so crossings
//! would be most of the events. Row r moves at the stream velocity U_r of its middle; its cell c
//! starts at x = U_r t + c w (mod L), and only peculiar motion carries a disk across.
//!
//! The clock t is the time since the offset D was last zero, when every row starts lined up
//! with the one below (the simulation re-predicts everything at that instant). Each row slides
//! past the one below at gamma w, and so does the upper image of row 0 past the top row (that
//! image moves at gamma L more than row 0). So until D is zero again, 1/gamma later, every row
//! has slid less than one cell past its lower neighbour, and a fixed stencil holds every cell
//! that can come within reach: the own cell and its two neighbours in the row, four cells in
//! the row above and four in the row below. This replaces a neighbour event every w/(gamma L)
//! at the sliding boundary by one re-prediction per 1/gamma. Without shear nothing slides, and
//! a fixed offset of the boundary (given by the user) shifts the stencil of the top row.

use super::flight::{leave_time, pick};

/// End of a cell's list of disks.
pub(super) const NO_DISK: u32 = u32::MAX;

/// Smallest cell width over the largest diameter: 1 plus a margin far above rounding, so that
/// a disk counted in a cell a rounding error away from its centre still finds every disk it
/// can touch.
const MIN_WIDTH: f64 = 1.0 + 1e-9;

/// Whether a cell of side `box_length` holds at least 3 x 3 cells for disks of diameter up to
/// `d_max` (the stencil needs 3 distinct columns and rows).
pub(super) fn fits(box_length: f64, d_max: f64) -> bool {
    (box_length / (d_max * MIN_WIDTH)).floor() >= 3.0
}

/// The integer nearest to q, for |q| < 2^51, in two additions (`f64::round` is a library call
/// on baseline x86-64, and this is in the innermost loop).
#[inline]
pub(super) fn nearest_integer(q: f64) -> f64 {
    const SHIFTER: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52: q + SHIFTER has no fraction bits
    (q + SHIFTER) - SHIFTER
}

/// At most this many cells per disk (wider cells in dilute scenes): memory stays O(J), and
/// the speed is the same as with the narrowest cells down to nu = 0.05.
const CELLS_PER_DISK: f64 = 8.0;

/// The side of its cell through which a disk leaves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub(super) enum Face {
    East = 0,
    West = 1,
    North = 2,
    South = 3,
}

impl Face {
    pub fn from_index(f: u32) -> Self {
        match f {
            0 => Face::East,
            1 => Face::West,
            2 => Face::North,
            _ => Face::South,
        }
    }
}

/// How a disk j of a neighbour cell is seen from a disk i: its image is at
/// (x_j + shift_x + n L, y_j + shift_y) with x velocity u_j + shift_u, where the integer n makes
/// x_i - x_image closest to `expect_dx` (the distance of the cells, good to within w).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Image {
    pub shift_x: f64,
    pub shift_y: f64,
    pub shift_u: f64,
    pub expect_dx: f64,
}

/// A cell of the grid: row (from the bottom) and column (in the row's moving frame).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub(super) struct Cell {
    pub row: u32,
    pub col: u32,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub(super) struct SlidingGrid {
    nx: usize,
    width: f64,
    box_length: f64,
    shear_rate: f64,
    /// Offset of the upper image row not due to shear (only without shear), and the whole
    /// cells it shifts the top row's stencil by.
    static_offset: f64,
    top_cells: i64,
    /// First disk of each cell (at `row * nx + col`), and the next disk of each disk's cell.
    head: Vec<u32>,
    next: Vec<u32>,
}

impl SlidingGrid {
    /// The grid of a cell of side `box_length` for `n_disks` of diameter up to `d_max`, with
    /// at least 3 x 3 cells (`fits` must hold).
    pub fn new(
        box_length: f64,
        shear_rate: f64,
        static_offset: f64,
        n_disks: usize,
        d_max: f64,
    ) -> Self {
        let most = ((CELLS_PER_DISK * n_disks as f64).sqrt() as usize).max(3);
        let nx = ((box_length / (d_max * MIN_WIDTH)).floor() as usize).min(most);
        debug_assert!(nx >= 3, "`fits` is checked");
        let width = box_length / nx as f64;
        Self {
            nx,
            width,
            box_length,
            shear_rate,
            static_offset,
            top_cells: (static_offset / width).floor() as i64,
            head: vec![NO_DISK; nx * nx],
            next: vec![NO_DISK; n_disks],
        }
    }

    /// Heap bytes: (the per-disk links, the per-cell heads).
    pub fn heap_bytes(&self) -> (usize, usize) {
        (4 * self.next.capacity(), 4 * self.head.capacity())
    }

    pub fn rows(&self) -> usize {
        self.nx
    }

    /// Whether the grid is one for these parameters and `n_disks` with well-formed lists (for a
    /// restored checkpoint: every link names a disk or the end).
    pub fn is_consistent(&self, like: &SlidingGrid, n_disks: usize) -> bool {
        let links = |v: &[u32]| v.iter().all(|&k| k == NO_DISK || (k as usize) < n_disks);
        self.nx == like.nx
            && self.width.to_bits() == like.width.to_bits()
            && self.box_length.to_bits() == like.box_length.to_bits()
            && self.shear_rate.to_bits() == like.shear_rate.to_bits()
            && self.static_offset.to_bits() == like.static_offset.to_bits()
            && self.top_cells == like.top_cells
            && self.head.len() == self.nx * self.nx
            && self.next.len() == n_disks
            && links(&self.head)
            && links(&self.next)
    }

    /// Whether every disk is in exactly one list, that of its cell `cell_of(disk)` (whose rows
    /// and columns must be in the grid).
    pub fn lists_hold(&self, cell_of: impl Fn(usize) -> Cell) -> bool {
        let n = self.next.len();
        let mut seen = vec![false; n];
        for (c, &first) in self.head.iter().enumerate() {
            let mut k = first;
            while k != NO_DISK {
                let disk = k as usize;
                if disk >= n || seen[disk] || self.index(cell_of(disk)) != c {
                    return false;
                }
                seen[disk] = true;
                k = self.next[disk];
            }
        }
        seen.iter().all(|&s| s)
    }

    /// The number of cells; `index` runs over 0..cells(), row by row.
    pub fn cells(&self) -> usize {
        self.head.len()
    }

    #[inline]
    pub fn index(&self, cell: Cell) -> usize {
        cell.row as usize * self.nx + cell.col as usize
    }

    /// The velocity U_r of row r: the stream velocity at its middle.
    #[inline]
    fn row_speed(&self, row: usize) -> f64 {
        self.shear_rate * ((row as f64 + 0.5) * self.width - 0.5 * self.box_length)
    }

    /// How far the row above `row` (for the top row: the upper image of row 0) has slid past it
    /// since they lined up.
    #[inline]
    fn slide(&self, row: usize, now: f64) -> f64 {
        let s = self.shear_rate * self.width * now;
        if row + 1 == self.nx {
            s + self.static_offset
        } else {
            s
        }
    }

    /// Whole cells that the stencil above `row` is shifted by.
    #[inline]
    fn stencil_shift(&self, row: usize) -> i64 {
        if row + 1 == self.nx {
            self.top_cells
        } else {
            0
        }
    }

    /// The cell of row `row` that holds x at time `now`.
    pub fn in_row(&self, x: f64, row: usize, now: f64) -> Cell {
        let q = ((x - self.row_speed(row) * now) / self.width).floor();
        Cell {
            row: row as u32,
            col: (q as i64).rem_euclid(self.nx as i64) as u32,
        }
    }

    /// The cell that holds (x, y) at time `now`.
    pub fn locate(&self, x: f64, y: f64, now: f64) -> Cell {
        let row = ((y / self.width).floor().max(0.0) as usize).min(self.nx - 1);
        self.in_row(x, row, now)
    }

    /// When (from now) and through which face a disk at (x, y) with velocity (u, v) leaves
    /// `cell`; infinite time if it moves with its row.
    pub fn exit(&self, cell: Cell, x: f64, y: f64, u: f64, v: f64, now: f64) -> (f64, Face) {
        let (row, col) = (cell.row as usize, cell.col as usize);
        let (w, l) = (self.width, self.box_length);
        let speed = self.row_speed(row);
        // Position in the cell; x may be a period away from the cell's copy.
        let mut xi = x - speed * now - col as f64 * w;
        xi -= l * nearest_integer((xi - 0.5 * w) / l);
        let ux = u - speed;
        let tx = leave_time(xi, ux, w);
        let ty = leave_time(y - row as f64 * w, v, w);
        // Without branches (which face is a coin toss): East, West, North, South are 0 to 3.
        let across = tx <= ty;
        let face = if across {
            1 - (ux > 0.0) as u32
        } else {
            3 - (v > 0.0) as u32
        };
        (pick(across, tx, ty), Face::from_index(face))
    }

    pub fn clear(&mut self) {
        self.head.fill(NO_DISK);
    }

    pub fn insert(&mut self, cell: Cell, disk: u32) {
        let c = self.index(cell);
        self.next[disk as usize] = self.head[c];
        self.head[c] = disk;
    }

    pub fn remove(&mut self, cell: Cell, disk: u32) {
        let after = self.next[disk as usize];
        let c = self.index(cell);
        let head = &mut self.head[c];
        if *head == disk {
            *head = after;
            return;
        }
        let mut k = *head;
        while k != NO_DISK {
            let n = self.next[k as usize];
            if n == disk {
                self.next[k as usize] = after;
                return;
            }
            k = n;
        }
    }

    /// The disk after `disk` in its cell's list.
    #[inline]
    pub fn next(&self, disk: u32) -> u32 {
        self.next[disk as usize]
    }

    /// The disks that may touch `disk` (in `cell`) before the rows line up again, as lists
    /// (walk them with `next`) with the image they are seen through; `disk` itself comes too
    /// when not `half`. With `half`, every pair of the grid comes once over all disks: the
    /// disks after `disk` in its cell, the cell to the east and the four above. Into `st`, a
    /// work space reused from call to call.
    #[inline(always)]
    pub fn stencil(
        &self,
        st: &mut Stencil,
        disk: u32,
        cell: Cell,
        now: f64,
        offset: f64,
        half: bool,
    ) {
        let (nx, w, l) = (self.nx, self.width, self.box_length);
        let (row, col) = (cell.row as usize, cell.col as i64);
        st.len = 0;
        let own = if half {
            self.next[disk as usize]
        } else {
            self.head[self.index(cell)]
        };
        let cells = &self.head[row * nx..][..nx];
        st.push(own, 0.0, Stencil::OWN_ROW);
        st.push(cells[self.wrap(col + 1)], -w, Stencil::OWN_ROW);
        if !half {
            st.push(cells[self.wrap(col - 1)], w, Stencil::OWN_ROW);
        }

        // Above: through the top, the upper image of row 0, shifted by D and moving gamma L
        // faster.
        let up = if row + 1 == nx {
            st.images[Stencil::ABOVE] = Image {
                shift_x: offset,
                shift_y: l,
                shift_u: self.shear_rate * l,
                expect_dx: 0.0,
            };
            0
        } else {
            st.images[Stencil::ABOVE] = Image::default();
            row + 1
        };
        let (slide, k) = (self.slide(row, now), self.stencil_shift(row));
        self.push_run(st, up, col, -2 - k, Stencil::ABOVE, |dc| -(slide + dc * w));
        if half {
            return;
        }

        // Below: through the bottom, the lower image of the top row.
        let down = if row == 0 {
            st.images[Stencil::BELOW] = Image {
                shift_x: -offset,
                shift_y: -l,
                shift_u: -self.shear_rate * l,
                expect_dx: 0.0,
            };
            nx - 1
        } else {
            st.images[Stencil::BELOW] = Image::default();
            row - 1
        };
        let (slide, k) = (self.slide(down, now), self.stencil_shift(down));
        self.push_run(st, down, col, k - 1, Stencil::BELOW, |dc| slide - dc * w);
    }

    /// Add the four cells of `row` from column `col + from` on, the cell of column `col + dc`
    /// expected at x_i - x_j = `expect(dc)`.
    #[inline(always)]
    fn push_run(
        &self,
        st: &mut Stencil,
        row: usize,
        col: i64,
        from: i64,
        image: usize,
        expect: impl Fn(f64) -> f64,
    ) {
        let cells = &self.head[row * self.nx..][..self.nx];
        let c = self.wrap(col + from);
        if let Some(run) = cells.get(c..c + 4) {
            for (dc, &first) in (from..).zip(run) {
                st.push(first, expect(dc as f64), image);
            }
        } else {
            // Through the row's end.
            for (dc, k) in (from..from + 4).zip(c..) {
                st.push(cells[k % self.nx], expect(dc as f64), image);
            }
        }
    }

    /// A column index mod nx (a division only when it is far outside, as for a large offset
    /// without shear).
    #[inline(always)]
    fn wrap(&self, col: i64) -> usize {
        let nx = self.nx as i64;
        let c = if col < 0 {
            col + nx
        } else if col >= nx {
            col - nx
        } else {
            col
        };
        if (0..nx).contains(&c) {
            c as usize
        } else {
            col.rem_euclid(nx) as usize
        }
    }

    /// The next cell of the row, east or west.
    pub fn beside(&self, cell: Cell, east: bool) -> Cell {
        let nx = self.nx as u32;
        let col = if east {
            cell.col + 1
        } else {
            cell.col + nx - 1
        };
        Cell {
            row: cell.row,
            col: col % nx,
        }
    }
}

/// The non-empty lists of a disk's stencil: their first disks, where they are expected
/// (x_i - x_j, good to within w) and which of three images they are seen through (one for
/// each row of the stencil).
pub(super) struct Stencil {
    first: [u32; 11],
    expect_dx: [f64; 11],
    image: [u8; 11],
    images: [Image; 3],
    len: usize,
}

impl Default for Stencil {
    fn default() -> Self {
        Self {
            first: [NO_DISK; 11],
            expect_dx: [0.0; 11],
            image: [0; 11],
            images: [Image::default(); 3],
            len: 0,
        }
    }
}

impl Stencil {
    const OWN_ROW: usize = 0;
    const ABOVE: usize = 1;
    const BELOW: usize = 2;

    /// Add a list unless it is empty, without a branch (empty cells are common and come at
    /// random). At most 11 lists come, so the slot at `len` is always there.
    #[inline(always)]
    fn push(&mut self, first: u32, expect_dx: f64, image: usize) {
        let k = self.len.min(10);
        self.first[k] = first;
        self.expect_dx[k] = expect_dx;
        self.image[k] = image as u8;
        self.len += (first != NO_DISK) as usize;
    }

    /// The lists: (first disk, image).
    #[inline(always)]
    pub fn lists(&self) -> impl Iterator<Item = (u32, Image)> + '_ {
        (0..self.len).map(|k| {
            let image = Image {
                expect_dx: self.expect_dx[k],
                ..self.images[self.image[k] as usize]
            };
            (self.first[k], image)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::boundary::{LeesEdwards, Separation};
    use proptest::prelude::*;

    /// Random disks (overlaps allowed) at a random moment of the period, with the offset the
    /// shear gives them, or a fixed offset without shear.
    fn scene(
        l: f64,
        gamma: f64,
        phase: f64,
        fixed: f64,
        pts: &[(f64, f64)],
        d_max: f64,
    ) -> (SlidingGrid, f64, f64) {
        let (now, offset, static_offset) = if gamma > 0.0 {
            (phase / gamma, phase * l, 0.0)
        } else {
            (phase, fixed, fixed)
        };
        let mut g = SlidingGrid::new(l, gamma, static_offset, pts.len(), d_max);
        for (k, &(x, y)) in pts.iter().enumerate() {
            g.insert(g.locate(x * l, y * l, now), k as u32);
        }
        (g, now, offset)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]
        /// Every pair closer than d_max (1 + 1e-6) (through the nearest image of `LeesEdwards`)
        /// is found by the full stencil of either disk exactly once with that image, and by the
        /// half stencils of the two exactly once, at any moment of the period.
        #[test]
        fn prop_stencil_finds_every_close_pair(
            l in 4.0f64..14.0, gamma in prop_oneof![Just(0.0), 0.1f64..3.0],
            phase in 0.0f64..0.999_999, fixed in 0.0f64..0.999_999,
            d_max in prop_oneof![Just(1.0), 1.0f64..3.0],
            pairs in proptest::collection::vec(
                (0.0f64..1.0, 0.0f64..1.0, 0.0f64..std::f64::consts::TAU, 0.2f64..1.0), 1..30),
        ) {
            prop_assume!(fits(l, d_max));
            // Pairs of points 0.2 to 1 d_max apart, anywhere (through the boundaries too).
            let mut pts = Vec::new();
            for &(x, y, a, r) in &pairs {
                let r = r * d_max;
                pts.push((x, y));
                pts.push(((x + r * a.cos() / l).rem_euclid(1.0), (y + r * a.sin() / l).rem_euclid(1.0)));
            }
            let (g, now, offset) = scene(l, gamma, phase, fixed * l, &pts, d_max);
            let mut le = LeesEdwards::new(l, gamma);
            le.offset = offset;
            let pos: Vec<(f64, f64)> = pts.iter().map(|&(x, y)| (x * l, y * l)).collect();
            // Visits of j from i (full or half stencil) through the image at separation s.
            let visits = |i: usize, j: usize, half: bool, s: &Separation| {
                let ((xi, yi), (xj, yj)) = (pos[i], pos[j]);
                let mut n = 0;
                let mut st = Stencil::default();
                g.stencil(&mut st, i as u32, g.locate(xi, yi, now), now, offset, half);
                for (first, img) in st.lists() {
                    let mut k = first;
                    while k != NO_DISK {
                        let mut rx = xi - (xj + img.shift_x);
                        rx -= l * ((rx - img.expect_dx) / l).round();
                        let ry = yi - (yj + img.shift_y);
                        let right = (rx - s.dx).abs() < 1e-9 && (ry - s.dy).abs() < 1e-9;
                        n += (k as usize == j && right && -img.shift_u == s.du) as u32;
                        k = g.next(k);
                    }
                }
                n
            };
            for i in 0..pos.len() {
                for j in 0..pos.len() {
                    let s = le.separation(pos[i].0, pos[i].1, pos[j].0, pos[j].1);
                    if i == j || s.dx * s.dx + s.dy * s.dy > (d_max * (1.0 + 1e-6)).powi(2) {
                        continue;
                    }
                    prop_assert_eq!(visits(i, j, false, &s), 1, "pair {} {} at {:?}", i, j, s);
                    let back = Separation { dx: -s.dx, dy: -s.dy, du: -s.du };
                    prop_assert_eq!(visits(i, j, true, &s) + visits(j, i, true, &back), 1);
                }
            }
        }
    }

    #[test]
    fn nearest_integer_rounds_half_to_even() {
        for (q, n) in [
            (0.4, 0.0),
            (0.6, 1.0),
            (-0.6, -1.0),
            (2.5, 2.0),
            (-3.5, -4.0),
            (1e9 + 0.7, 1e9 + 1.0),
        ] {
            assert_eq!(nearest_integer(q), n);
        }
        assert!(nearest_integer(f64::NAN).is_nan());
    }

    #[test]
    fn exit_through_the_nearest_face_in_the_moving_row() {
        let g = SlidingGrid::new(10.0, 1.0, 0.0, 100, 1.0);
        let w = 10.0 / 9.0;
        // Row 0 moves at U_0 = w/2 - 5; a disk moving with it only leaves through the top.
        let u0 = 0.5 * w - 5.0;
        let cell = g.locate(0.5, 0.5, 0.0);
        let (t, face) = g.exit(cell, 0.5, 0.5, u0, 0.25, 0.0);
        assert_eq!(face, Face::North);
        assert!((t - (w - 0.5) / 0.25).abs() < 1e-12);
        // Half a unit of time later the row has moved by U_0 / 2: the disk is still inside.
        let x = 0.5 + 0.5 * (u0 + 0.1);
        let cell = g.locate(x.rem_euclid(10.0), 0.5, 0.5);
        let (t, face) = g.exit(cell, x, 0.5, u0 + 0.1, 0.0, 0.5);
        assert_eq!(face, Face::East);
        assert!((t - (w - 0.5 - 0.05) / 0.1).abs() < 1e-9, "t = {t}");
    }
}
