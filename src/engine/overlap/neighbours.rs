//! The Verlet list of the overlap method: every pair within `1 + skin`, kept while no pair can
//! have come into contact from outside it, and the per-step contact detection over it.
//!
//! Between rebuilds the disks are not wrapped and the offset is not wrapped either, so each
//! pair's image stays fixed. Rebuilding wraps both, sorts the disks into cell order (so that a
//! cell's disks are neighbours in memory) and finds the pairs again on a cell grid.

use crate::engine::overlap::resolve::{approaches, collided_in_step};
use crate::error::{Error, Result};
use crate::geometry::boundary::LeesEdwards;
use crate::geometry::cells::{pairs_within_brute_force, CellGrid, RowPairs};
pub use crate::geometry::contact::Contact;
use crate::state::DiskState;
use crate::{parallel_min_disks, team};

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct NeighbourList {
    skin: f64,
    contact: f64,
    /// The pairs found from each row of cells (one row, without a grid).
    rows: Vec<RowPairs>,
    /// The first disk slot of each row of cells, and the number of disks (disks are in cell
    /// order from the rebuild on).
    row_starts: Vec<u32>,
    /// The offset D without wrapping since the last rebuild.
    offset: f64,
    n_disks: usize,
    /// Time since the last rebuild, and a bound on how far any disk has moved against the
    /// imposed profile since then: the time integral of the fastest peculiar speed.
    age: f64,
    reach: f64,
    /// True when the list must be rebuilt before the next detection.
    stale: bool,
    rebuilds: u64,
    #[serde(skip)]
    grid: Option<CellGrid>,
    #[serde(skip)]
    chunks: Vec<Vec<Contact>>,
    #[serde(skip)]
    scratch: Scratch,
    /// Each disk's listed pairs (slot order; empty until asked for after a rebuild): the
    /// contact-time correction finds contacts again around the disks that collided.
    #[serde(skip)]
    partners: Vec<Partner>,
    #[serde(skip)]
    partner_starts: Vec<u32>,
    /// Per disk: the last search around it that took it in.
    #[serde(skip)]
    marks: Vec<u32>,
    #[serde(skip)]
    generation: u32,
}

/// A listed pair seen from one of its disks.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Partner {
    other: u32,
    /// The row of cells whose contacts the pair is listed with.
    row: u32,
    /// The pair's image of j, as listed.
    image: [i8; 2],
    /// This disk is the pair's i.
    is_i: bool,
}

impl NeighbourList {
    /// An empty (stale) list for `n_disks` disks in a cell whose offset is now `offset`.
    /// `contact` is the largest contact distance (the largest diameter).
    pub fn new(n_disks: usize, contact: f64, skin: f64, offset: f64) -> Self {
        Self {
            skin,
            contact,
            rows: Vec::new(),
            row_starts: Vec::new(),
            offset,
            n_disks,
            age: 0.0,
            reach: 0.0,
            stale: true,
            rebuilds: 0,
            grid: None,
            chunks: Vec::new(),
            scratch: Scratch::default(),
            partners: Vec::new(),
            partner_starts: Vec::new(),
            marks: Vec::new(),
            generation: 0,
        }
    }

    /// Scratch is not saved in checkpoints: make it again (the list itself is restored, and
    /// checked: the contact check reads the disks of a listed pair without bounds checks).
    pub fn restore_scratch(&mut self) -> Result<()> {
        let n = self.n_disks;
        let fits = |k: u32| (k as usize) < n;
        let listed = self.rows.iter().all(|r| {
            r.direct.iter().all(|&[i, j]| fits(i) && fits(j))
                && r.imaged.iter().all(|p| fits(p.i) && fits(p.j))
        });
        if !listed {
            return Err(Error::Checkpoint(
                "the neighbour list names disks the state does not have".into(),
            ));
        }
        if !self.rows.is_empty() && !rows_cover_disks(&self.row_starts, self.rows.len(), n) {
            return Err(Error::Checkpoint(
                "the neighbour list's rows do not cover the disks in order".into(),
            ));
        }
        self.grid = None;
        self.chunks = Vec::new();
        self.partners = Vec::new();
        self.partner_starts = Vec::new();
        Ok(())
    }

    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    /// The unwrapped offset; `advance` keeps it in step with the cell's.
    pub fn offset(&self) -> f64 {
        self.offset
    }

    /// Advance the unwrapped offset; `land` makes it an exact multiple of L (D = 0).
    pub fn advance(&mut self, le: &LeesEdwards, dt: f64, land: bool) {
        self.offset += le.image_velocity() * dt;
        if land {
            self.offset = (self.offset / le.box_length).round() * le.box_length;
        }
        self.age += dt;
    }

    /// Take in a flight of `dt` whose fastest peculiar speed was `max_speed`. The list goes
    /// stale when some pair could have closed the skin: every disk has moved at most `reach`
    /// against the imposed profile, so for pairs i, j |r_ij(t) - r_ij(0)| <= 2 reach + gamma t
    /// |dy|, with |dy| <= 1 + 4 reach for a pair that touches at some time since the rebuild.
    pub fn note_flight(&mut self, max_speed: f64, dt: f64, shear_rate: f64) {
        self.note_shift(max_speed * dt, shear_rate);
    }

    /// Take in a move of every disk by at most `distance` (a flight, or the contact-time
    /// correction's remaining flights with new velocities).
    pub fn note_shift(&mut self, distance: f64, shear_rate: f64) {
        self.reach += distance;
        let drift = shear_rate * self.age * (self.contact + 4.0 * self.reach);
        if 2.0 * self.reach + drift >= self.skin * (1.0 - 1e-9) {
            self.stale = true;
        }
    }

    /// Heap bytes: (those that grow with the disks, those of the cell grid's cells).
    pub fn heap_bytes(&self) -> (usize, usize) {
        let (disks, cells) = self.grid.as_ref().map_or((0, 0), CellGrid::heap_bytes);
        let lists = self.rows.iter().map(RowPairs::heap_bytes).sum::<usize>()
            + std::mem::size_of::<RowPairs>() * self.rows.capacity()
            + 4 * self.row_starts.capacity();
        let contacts =
            self.chunks.iter().map(Vec::capacity).sum::<usize>() * std::mem::size_of::<Contact>();
        let scratch = 8 * self.scratch.f.capacity() + 4 * self.scratch.u.capacity();
        let partners = std::mem::size_of::<Partner>() * self.partners.capacity()
            + 4 * self.partner_starts.capacity();
        (disks + lists + contacts + scratch + partners, cells)
    }

    /// Number of disks the list is for.
    pub fn n_disks(&self) -> usize {
        self.n_disks
    }

    pub fn skin(&self) -> f64 {
        self.skin
    }

    pub fn is_stale(&self) -> bool {
        self.stale
    }

    /// Wrap disks and offset into the cell, sort the disks into cell order (permuting `ids`
    /// along), and find every pair within contact + skin.
    pub fn rebuild(&mut self, state: &mut DiskState, ids: &mut Vec<u32>, le: &mut LeesEdwards) {
        // The pairs are found among these disks: every listed index is below n_disks.
        assert_eq!(
            state.len(),
            self.n_disks,
            "a neighbour list serves one set of disks"
        );
        le.offset = crate::geometry::boundary::wrap_coordinate(self.offset, le.box_length);
        self.offset = le.offset;
        wrap_all(state, le);
        let cutoff = self.contact + self.skin;
        let grid = self
            .grid
            .get_or_insert_with(|| CellGrid::new(le.box_length, cutoff, state.len()));
        if grid.usable() {
            grid.sort(&state.x, &state.y);
            permute(state, ids, grid.order(), &mut self.scratch);
            grid.relabel_in_order();
            grid.pairs_within(&state.x, &state.y, le, cutoff, &mut self.rows);
            self.row_starts.clear();
            self.row_starts
                .extend((0..=grid.rows()).map(|r| grid.row_start(r) as u32));
        } else {
            self.row_starts.clear();
            self.row_starts.extend([0, state.len() as u32]);
            self.rows.resize_with(1, RowPairs::default);
            self.rows[0].direct.clear();
            pairs_within_brute_force(&state.x, &state.y, le, cutoff, &mut self.rows[0].imaged);
            self.rows[0].trim();
        }
        self.partner_starts.clear();
        self.age = 0.0;
        self.reach = 0.0;
        self.stale = false;
        self.rebuilds += 1;
    }

    /// Find the listed pairs that overlap (and, when `APPROACHING`, approach). `dt` is the step
    /// just flown, used to tell first contacts from repeats.
    pub fn find_contacts<const APPROACHING: bool>(
        &mut self,
        state: &DiskState,
        le: &LeesEdwards,
        dt: f64,
    ) {
        let geo = self.geometry(le, dt);
        let chunks = &mut self.chunks;
        chunks.resize_with(self.rows.len(), Vec::new);
        // Equal disks and disks of several sizes each get their own loop.
        let cols = Columns::listed(state, self.n_disks);
        let check = |pairs: &RowPairs, out: &mut Vec<Contact>| {
            out.clear();
            if cols.sized() {
                geo.check_row::<APPROACHING, true>(pairs, cols, out);
            } else {
                geo.check_row::<APPROACHING, false>(pairs, cols, out);
            }
        };
        let rows = &self.rows;
        team::for_each(state.len() >= parallel_min_disks(), chunks, |r, out| {
            check(&rows[r], out)
        });
    }

    fn geometry(&self, le: &LeesEdwards, dt: f64) -> Geometry {
        Geometry {
            l: le.box_length,
            offset: self.offset,
            image_velocity: le.image_velocity(),
            contact: self.contact,
            dt,
        }
    }

    /// After a pass of the contact-time correction: the overlapping listed pairs of the disks
    /// of the last detection's contacts that collided in the step (`last`: when each disk last
    /// collided; from `start` on, the step's start included), in place of that detection's
    /// contacts; the other pairs are as they were. Disks in the order of the contacts, each
    /// pair once: the list does not depend on the thread count. True if one of them
    /// approaches faster than `rest` (`resolve::approaches`, the pass's own test), else a
    /// pass would execute none of them.
    #[allow(clippy::too_many_arguments)]
    pub fn find_contacts_around(
        &mut self,
        state: &DiskState,
        le: &LeesEdwards,
        dt: f64,
        last: &[f64],
        start: f64,
        rest: f64,
    ) -> bool {
        if self.partner_starts.is_empty() {
            self.list_partners();
        }
        // The disks to look around, each once (marked with this search's generation).
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 || self.marks.len() != self.n_disks {
            self.marks.clear();
            self.marks.resize(self.n_disks, 0);
            self.generation = 1;
        }
        let geo = self.geometry(le, dt);
        let (marks, generation) = (&mut self.marks, self.generation);
        let mut moved = std::mem::take(&mut self.scratch.u);
        moved.clear();
        for k in self.chunks.iter().flatten().flat_map(|c| [c.i, c.j]) {
            if collided_in_step(last[k as usize], start) && marks[k as usize] != generation {
                marks[k as usize] = generation;
                moved.push(k);
            }
        }
        self.chunks.iter_mut().for_each(Vec::clear);
        let cols = Columns::listed(state, self.n_disks);
        let around = Around {
            geo,
            cols,
            marks,
            generation,
            partners: &self.partners,
            starts: &self.partner_starts,
        };
        let parallel = state.len() >= parallel_min_disks();
        if cols.sized() {
            around.search::<true>(&moved, &mut self.chunks, parallel);
        } else {
            around.search::<false>(&moved, &mut self.chunks, parallel);
        }
        self.scratch.u = moved;
        self.contacts().any(|c| {
            let (i, j) = (c.i as usize, c.j as usize);
            let gx = cols.u[i] - cols.u[j] + c.du;
            let gy = cols.v[i] - cols.v[j];
            approaches(c.dx, c.dy, gx, gy, c.sigma, rest)
        })
    }

    /// Each disk's listed pairs, from the rows (in blocks of rows side by side from
    /// `parallel_min_disks` on: the same lists).
    fn list_partners(&mut self) {
        let n = self.n_disks;
        let rows = self.rows.len();
        let blocks = if n >= parallel_min_disks() {
            (rows / PARTNER_BLOCK_ROWS).clamp(1, 64)
        } else {
            1
        };
        build_partners(
            &self.rows,
            &self.row_starts,
            n,
            blocks,
            &mut self.partner_starts,
            &mut self.partners,
        );
    }

    /// The contacts of the last detection, in their fixed order.
    pub fn contacts(&self) -> impl Iterator<Item = &Contact> {
        self.chunks.iter().flatten()
    }

    /// The contacts of the last detection by the row of cells of their first disk (one row
    /// without a grid). A contact of row r has both disks in rows r and r + 1 (the top row's
    /// reach row 0), as the disks stood at the last rebuild.
    pub fn contact_rows(&self) -> &[Vec<Contact>] {
        &self.chunks
    }

    /// r_i - r_j of a contact of the last detection with i at `ri` and j at `rj` (positions as
    /// stored), through the image of j it was found through: as `find_contacts` has it.
    #[inline]
    pub fn separation(
        &self,
        c: &Contact,
        ri: [f64; 2],
        rj: [f64; 2],
        box_length: f64,
    ) -> (f64, f64) {
        let (dx, dy) = (ri[0] - rj[0], ri[1] - rj[1]);
        if c.image == [0, 0] {
            return (dx, dy);
        }
        let (sx, sy) = (c.image[0] as f64, c.image[1] as f64);
        through_image(dx, dy, sx, sy, self.offset, box_length)
    }

    /// The first slot of row `row` of cells (0..=rows); the disks are in cell order.
    pub fn row_start(&self, row: usize) -> usize {
        self.row_starts[row] as usize
    }
}

/// The first slots of `n_rows` rows (and the end) run from 0 up to `n` disks: every disk in one
/// row, in cell order. Checked for a list read from a checkpoint; the per-disk lists rely on it.
fn rows_cover_disks(row_starts: &[u32], n_rows: usize, n: usize) -> bool {
    row_starts.len() == n_rows + 1
        && row_starts[0] == 0
        && row_starts[n_rows] as usize == n
        && row_starts.windows(2).all(|w| w[0] <= w[1])
}

/// Rows of cells per block of `list_partners`, at least.
const PARTNER_BLOCK_ROWS: usize = 8;

/// Each disk's listed pairs (`NeighbourList::partners`, by disk in slot order, each disk's in the
/// reverse of the order the rows list them), built in `blocks` blocks of rows side by side: a
/// block takes the disks of its rows, which only its rows, the row below and (for row 0) the
/// top row list, and those rows are scanned in ascending order, as one block would: the lists
/// are the same for any number of blocks.
/// `n` is the number of disks, above every listed one (`Columns`).
fn build_partners(
    rows: &[RowPairs],
    row_starts: &[u32],
    n: usize,
    blocks: usize,
    starts: &mut Vec<u32>,
    partners: &mut Vec<Partner>,
) {
    let n_rows = rows.len();
    // The blocks' slots, read unchecked below.
    assert!(rows_cover_disks(row_starts, n_rows, n));
    let block_rows = |k: usize| k * n_rows / blocks..(k + 1) * n_rows / blocks;
    let slots = |k: usize| {
        let r = block_rows(k);
        row_starts[r.start] as usize..row_starts[r.end] as usize
    };
    // The rows whose pairs can name a disk of block k, ascending.
    let scanned = |k: usize| {
        let r = block_rows(k);
        let top = (r.start == 0 && r.end < n_rows).then_some(n_rows - 1);
        (r.start.saturating_sub(1)..r.end).chain(top)
    };
    starts.clear();
    starts.resize(n + 1, 0);
    let lengths = || (0..blocks).map(|k| slots(k).len());
    // Counts: each block of disks its own.
    let mut counts = split_by(&mut starts[..n], lengths());
    if blocks > 1 {
        team::for_each(true, &mut counts, |k, c| {
            count_ends::<false>(rows, scanned(k), slots(k).start, c)
        });
    } else {
        count_ends::<true>(rows, scanned(0), 0, counts[0]);
    }
    for k in 1..=n {
        starts[k] += starts[k - 1];
    }
    let total = starts[n] as usize;
    // Every pair has two ends, each named once by the block of its disk.
    let listed: usize = rows.iter().map(|r| r.direct.len() + r.imaged.len()).sum();
    assert_eq!(
        total,
        2 * listed,
        "a row's pairs name disks of that row and the next only"
    );
    // Filled from the back: each disk's count comes down to its first entry. Block k's
    // entries run from its first disk's first to its last disk's last.
    partners.clear();
    partners.reserve(total);
    let first = |k: usize| match slots(k).start {
        0 => 0,
        s => starts[s - 1] as usize,
    };
    let bounds: Vec<usize> = (0..blocks).map(first).chain([total]).collect();
    let mut ends = split_by(&mut starts[..n], lengths());
    let spare = &mut partners.spare_capacity_mut()[..total];
    let mut lists = split_by(spare, bounds.windows(2).map(|w| w[1] - w[0]));
    if blocks > 1 {
        let mut pieces: Vec<_> = ends.iter_mut().zip(lists.iter_mut()).collect();
        team::for_each(true, &mut pieces, |k, (e, l)| {
            fill_ends::<false>(rows, scanned(k), slots(k).start, bounds[k], e, l)
        });
    } else {
        fill_ends::<true>(rows, scanned(0), 0, 0, ends[0], lists[0]);
    }
    // SAFETY: each disk's entries were counted and then written, one by one, from the end of
    // its range down to its start: all `total` of them.
    unsafe { partners.set_len(total) };
}

/// `counts[d] += 1` for each end of a pair of the rows `scanned` whose disk is `base + d` (`ALL`:
/// every listed disk is one of them, unchecked).
fn count_ends<const ALL: bool>(
    rows: &[RowPairs],
    scanned: impl Iterator<Item = usize>,
    base: usize,
    counts: &mut [u32],
) {
    for r in scanned {
        // SAFETY: each_end passes d < counts.len().
        each_end::<ALL>(&rows[r], base, counts.len(), |d, _, _, _| unsafe {
            *counts.get_unchecked_mut(d) += 1
        });
    }
}

/// The entries of the disks `base + d` (`ALL` as for `count_ends`), `ends[d]` the end of each
/// one's range of entries (`list` holds those from entry `at` on), from the back.
fn fill_ends<const ALL: bool>(
    rows: &[RowPairs],
    scanned: impl Iterator<Item = usize>,
    base: usize,
    at: usize,
    ends: &mut [u32],
    list: &mut [std::mem::MaybeUninit<Partner>],
) {
    for r in scanned {
        let row = r as u32;
        each_end::<ALL>(&rows[r], base, ends.len(), |d, other, is_i, image| {
            // SAFETY: each_end passes d < ends.len(); a disk's entries, counted in the same
            // scan, lie within its range, which `list` holds.
            unsafe {
                let end = ends.get_unchecked_mut(d);
                *end -= 1;
                list.get_unchecked_mut(*end as usize - at).write(Partner {
                    other,
                    row,
                    image,
                    is_i,
                });
            }
        });
    }
}

/// Each end of each pair of `pairs` whose disk is one of `len` from slot `base` on (all of them
/// when `ALL`), in the row's order (direct pairs, then those through an image; disk i before
/// disk j): `f(disk - base, other disk, disk is i, image)`.
#[inline(always)]
fn each_end<const ALL: bool>(
    pairs: &RowPairs,
    base: usize,
    len: usize,
    mut f: impl FnMut(usize, u32, bool, [i8; 2]),
) {
    let mut end = |a: u32, other: u32, is_i: bool, image: [i8; 2]| {
        let d = (a as usize).wrapping_sub(base);
        if ALL || d < len {
            f(d, other, is_i, image);
        }
    };
    for &[i, j] in &pairs.direct {
        end(i, j, true, [0, 0]);
        end(j, i, false, [0, 0]);
    }
    for p in &pairs.imaged {
        end(p.i, p.j, true, [p.sx, p.sy]);
        end(p.j, p.i, false, [p.sx, p.sy]);
    }
}

/// `s` cut into consecutive pieces of the given lengths (which add up to at most its length).
fn split_by<T>(s: &mut [T], lengths: impl Iterator<Item = usize>) -> Vec<&mut [T]> {
    let mut rest = s;
    let mut out = Vec::new();
    for len in lengths {
        let (piece, tail) = std::mem::take(&mut rest).split_at_mut(len);
        out.push(piece);
        rest = tail;
    }
    out
}

/// The search of `find_contacts_around`: each marked disk's listed pairs, each pair once.
struct Around<'a> {
    geo: Geometry,
    cols: Columns<'a>,
    marks: &'a [u32],
    generation: u32,
    partners: &'a [Partner],
    starts: &'a [u32],
}

impl Around<'_> {
    /// The overlapping pairs of the disks `moved` (all marked), into the chunk of their row, in
    /// the order of `moved` (`parallel`: pieces of it side by side, their finds appended in
    /// its order).
    fn search<const SIZED: bool>(
        &self,
        moved: &[u32],
        chunks: &mut [Vec<Contact>],
        parallel: bool,
    ) {
        if !parallel {
            return self.each_pair::<SIZED, _>(moved, chunks);
        }
        let mut pieces: Vec<Piece> = (0..moved.len().div_ceil(SEARCH_PIECE))
            .map(|_| Piece::default())
            .collect();
        team::for_each(true, &mut pieces, |k, piece| {
            let moved = &moved[k * SEARCH_PIECE..moved.len().min((k + 1) * SEARCH_PIECE)];
            self.each_pair::<SIZED, _>(moved, piece);
        });
        for piece in pieces {
            for (row, c) in piece.rows.into_iter().zip(piece.found) {
                chunks[row as usize].push(c);
            }
        }
    }

    /// The overlapping pairs of the disks `moved`, each pair once, into `finds`. Most partners
    /// are apart: a direct pair's distance is tested first, from either side (|r_ab| is
    /// |r_ba| to the bit), and only a pair that overlaps is oriented, skipped if found from
    /// its other disk, and checked in full (the same contacts, in the same order, as checking
    /// every pair in full).
    #[inline(always)]
    fn each_pair<const SIZED: bool, F: Finds + ?Sized>(&self, moved: &[u32], finds: &mut F) {
        let (geo, cols) = (self.geo, self.cols);
        assert!(self.marks.len() == cols.x.len() && self.starts.len() == cols.x.len() + 1);
        assert!(!SIZED || cols.d.len() == cols.x.len());
        let contact2 = geo.contact * geo.contact;
        for &a in moved {
            let (lo, hi) = (self.starts[a as usize], self.starts[a as usize + 1]);
            let au = a as usize;
            let (xa, ya) = (cols.x[au], cols.y[au]);
            for p in &self.partners[lo as usize..hi as usize] {
                let b = p.other;
                let bu = b as usize;
                if p.image == [0, 0] {
                    // SAFETY: a listed disk is below n_disks, the length of the columns.
                    let (dx, dy) =
                        unsafe { (xa - cols.x.get_unchecked(bu), ya - cols.y.get_unchecked(bu)) };
                    let sigma2 = if SIZED {
                        // SAFETY: as above; d has the columns' length (asserted).
                        let s =
                            0.5 * unsafe { cols.d.get_unchecked(au) + cols.d.get_unchecked(bu) };
                        s * s
                    } else {
                        contact2
                    };
                    if dx * dx + dy * dy >= sigma2 {
                        continue;
                    }
                }
                // SAFETY: a listed disk is below n_disks, the length of marks.
                if b < a && unsafe { *self.marks.get_unchecked(bu) } == self.generation {
                    continue; // found from b
                }
                let (i, j) = if p.is_i { (a, b) } else { (b, a) };
                let out = finds.list(p.row);
                // SAFETY: a listed pair (its disks are below n_disks: see `Columns`).
                let found = unsafe {
                    if p.image == [0, 0] {
                        geo.check::<false, SIZED, false>(i, j, 0.0, 0.0, cols, out)
                    } else {
                        let (sx, sy) = (p.image[0] as f64, p.image[1] as f64);
                        geo.check::<false, SIZED, true>(i, j, sx, sy, cols, out)
                    }
                };
                if found {
                    finds.kept(p.row);
                }
            }
        }
    }
}

/// Where the search after a pass puts the contacts it finds.
trait Finds {
    /// The list a contact of row `row` goes onto.
    fn list(&mut self, row: u32) -> &mut Vec<Contact>;
    /// A contact of row `row` went onto its list.
    fn kept(&mut self, row: u32);
}

/// Straight into the contacts of each row.
impl Finds for [Vec<Contact>] {
    #[inline(always)]
    fn list(&mut self, row: u32) -> &mut Vec<Contact> {
        &mut self[row as usize]
    }
    #[inline(always)]
    fn kept(&mut self, _row: u32) {}
}

/// One piece of the parallel search: its finds in order, and the row of each.
#[derive(Default)]
struct Piece {
    found: Vec<Contact>,
    rows: Vec<u32>,
}

impl Finds for Piece {
    #[inline(always)]
    fn list(&mut self, _row: u32) -> &mut Vec<Contact> {
        &mut self.found
    }
    #[inline(always)]
    fn kept(&mut self, row: u32) {
        self.rows.push(row);
    }
}

/// Disks of the search after a pass per task, on the parallel paths.
const SEARCH_PIECE: usize = 128;

/// What the contact check of one step needs to know.
#[derive(Clone, Copy)]
struct Geometry {
    l: f64,
    offset: f64,
    image_velocity: f64,
    contact: f64,
    dt: f64,
}

impl Geometry {
    /// The contacts among one row's pairs: the direct ones, then those through an image.
    #[inline(always)]
    fn check_row<const APPROACHING: bool, const SIZED: bool>(
        &self,
        pairs: &RowPairs,
        s: Columns<'_>,
        out: &mut Vec<Contact>,
    ) {
        // A local copy: the loop keeps it in registers (through `self` it is reloaded after
        // every push, which might have written it).
        let geo = *self;
        // SAFETY: the pairs are listed ones (their disks are below n_disks: see `Columns`).
        for &[i, j] in &pairs.direct {
            unsafe { geo.check::<APPROACHING, SIZED, false>(i, j, 0.0, 0.0, s, out) };
        }
        for p in &pairs.imaged {
            let (sx, sy) = (p.sx as f64, p.sy as f64);
            unsafe { geo.check::<APPROACHING, SIZED, true>(p.i, p.j, sx, sy, s, out) };
        }
    }

    /// One pair, through the image (sx, sy) of j when `IMAGED` (else r_ij = r_i - r_j); true if
    /// it went onto `out`.
    ///
    /// # Safety
    ///
    /// `i` and `j` are below the length of the columns (a listed pair's are).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    unsafe fn check<const APPROACHING: bool, const SIZED: bool, const IMAGED: bool>(
        &self,
        i: u32,
        j: u32,
        sx: f64,
        sy: f64,
        s: Columns<'_>,
        out: &mut Vec<Contact>,
    ) -> bool {
        let (iu, ju) = (i as usize, j as usize);
        // SAFETY: iu, ju are below the length (the caller's promise).
        let (mut dx, mut dy) = unsafe { s.separation(iu, ju) };
        if IMAGED {
            (dx, dy) = through_image(dx, dy, sx, sy, self.offset, self.l);
        }
        let r2 = dx * dx + dy * dy;
        let sigma = if SIZED {
            0.5 * (s.d[iu] + s.d[ju])
        } else {
            self.contact
        };
        if r2 >= sigma * sigma {
            return false;
        }
        let du = if IMAGED {
            -sy * self.image_velocity
        } else {
            0.0
        };
        let gx = s.u[iu] - s.u[ju] + du;
        let gy = s.v[iu] - s.v[ju];
        // Approaching: g . k > 0 with k = -r_ij / |r_ij|.
        if APPROACHING && gx * dx + gy * dy >= 0.0 {
            return false;
        }
        let (px, py) = (dx - self.dt * gx, dy - self.dt * gy);
        out.push(Contact {
            i,
            j,
            dx,
            dy,
            du,
            sigma,
            overlap: sigma - r2.sqrt(),
            first: px * px + py * py >= sigma * sigma,
            image: [sx as i8, sy as i8],
        });
        true
    }
}

/// The columns the contact check reads, all of one length, the number of disks of the list.
/// Every listed pair's disks are below it: `rebuild` finds them among these disks and
/// `restore_scratch` checks a list read from a checkpoint, so the check reads the positions
/// of a listed pair without bounds checks (they were a quarter of its instructions).
#[derive(Clone, Copy)]
struct Columns<'a> {
    x: &'a [f64],
    y: &'a [f64],
    u: &'a [f64],
    v: &'a [f64],
    /// Empty for equal disks.
    d: &'a [f64],
}

impl<'a> Columns<'a> {
    /// Panics unless the state holds the list's `n_disks` disks.
    #[inline]
    fn listed(s: &'a DiskState, n_disks: usize) -> Self {
        let n = n_disks;
        assert!(s.x.len() == n && s.y.len() == n && s.u.len() == n && s.v.len() == n);
        assert!(s.d.is_empty() || s.d.len() == n);
        Self {
            x: &s.x,
            y: &s.y,
            u: &s.u,
            v: &s.v,
            d: &s.d,
        }
    }

    fn sized(&self) -> bool {
        !self.d.is_empty()
    }

    /// r_i - r_j as stored.
    ///
    /// # Safety
    ///
    /// `i` and `j` are below the length.
    #[inline(always)]
    unsafe fn separation(&self, i: usize, j: usize) -> (f64, f64) {
        debug_assert!(i < self.x.len() && j < self.x.len());
        // SAFETY: the caller's promise; x and y have one length (`listed`).
        unsafe {
            let (xi, xj) = (self.x.get_unchecked(i), self.x.get_unchecked(j));
            let (yi, yj) = (self.y.get_unchecked(i), self.y.get_unchecked(j));
            (xi - xj, yi - yj)
        }
    }
}

/// r_i - r_j through the image (sx, sy) of j, from the stored difference (dx, dy): the one
/// place this arithmetic is written, so that detection and the correction's re-checks agree
/// to the bit.
#[inline(always)]
fn through_image(dx: f64, dy: f64, sx: f64, sy: f64, offset: f64, l: f64) -> (f64, f64) {
    (dx - sy * offset - sx * l, dy - sy * l)
}

/// Wrap every disk into the cell (positions in [0, L), velocities shifted through the boundary).
fn wrap_all(state: &mut DiskState, le: &LeesEdwards) {
    let s = state;
    let parallel = s.len() >= parallel_min_disks();
    let mut chunks: Vec<_> = (s.x.chunks_mut(team::DISKS_PER_ITEM))
        .zip(s.y.chunks_mut(team::DISKS_PER_ITEM))
        .zip(s.u.chunks_mut(team::DISKS_PER_ITEM))
        .collect();
    team::for_each(parallel, &mut chunks, |_, ((x, y), u)| {
        for ((x, y), u) in x.iter_mut().zip(y.iter_mut()).zip(u.iter_mut()) {
            le.wrap(x, y, u);
        }
    });
}

/// Reorder the disks as `order` lists them, through scratch arrays that are swapped in (so
/// nothing is allocated once the scratch has grown to the number of disks).
fn permute(state: &mut DiskState, ids: &mut Vec<u32>, order: &[u32], scratch: &mut Scratch) {
    let parallel = order.len() >= parallel_min_disks();
    for v in [
        &mut state.x,
        &mut state.y,
        &mut state.u,
        &mut state.v,
        &mut state.w,
        &mut state.d,
    ] {
        if !v.is_empty() {
            gather(parallel, v, order, &mut scratch.f);
        }
    }
    gather(parallel, ids, order, &mut scratch.u);
}

/// `v` taken at `order`, through `scratch` (swapped in).
fn gather<T: Copy + Default + Send + Sync>(
    parallel: bool,
    v: &mut Vec<T>,
    order: &[u32],
    scratch: &mut Vec<T>,
) {
    scratch.resize(order.len(), T::default());
    let from: &[T] = v;
    team::for_chunks(parallel, scratch, |first, out| {
        for (o, &at) in out.iter_mut().zip(&order[first..]) {
            *o = from[at as usize];
        }
    });
    std::mem::swap(v, scratch);
}

/// Scratch arrays of `permute`.
#[derive(Debug, Clone, Default)]
struct Scratch {
    f: Vec<f64>,
    u: Vec<u32>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// Contacts by brute force over all pairs and their nearest images (overlapping and, if
    /// `approaching`, approaching).
    fn brute_contacts(s: &DiskState, le: &LeesEdwards, approaching: bool) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for i in 0..s.len() {
            for j in i + 1..s.len() {
                // Wrap copies of both disks into the cell (positions and velocities).
                let wrapped = |k: usize| {
                    let (mut x, mut y, mut u) = (s.x[k], s.y[k], s.u[k]);
                    le.wrap(&mut x, &mut y, &mut u);
                    (x, y, u)
                };
                let ((xi, yi, ui), (xj, yj, uj)) = (wrapped(i), wrapped(j));
                let sep = le.separation(xi, yi, xj, yj);
                let gx = ui - uj + sep.du;
                let gy = s.v[i] - s.v[j];
                let closing = gx * sep.dx + gy * sep.dy < 0.0;
                // Disks of several sizes touch at (d_i + d_j) / 2.
                let sigma = if s.d.is_empty() {
                    1.0
                } else {
                    0.5 * (s.d[i] + s.d[j])
                };
                if sep.dx * sep.dx + sep.dy * sep.dy < sigma * sigma && (closing || !approaching) {
                    out.push((i as u32, j as u32));
                }
            }
        }
        out
    }

    /// `n` disks at rest at random in a cell of side `l` whose offset is `offset`, and their
    /// neighbour list (skin 0.5), rebuilt.
    fn listed_at_random(seed: u64, l: f64, n: usize, offset: f64) -> NeighbourList {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
        let mut le = LeesEdwards::new(l, 1.0);
        le.offset = offset;
        let mut s = DiskState::new(
            (0..n).map(|_| rng.random::<f64>() * l).collect(),
            (0..n).map(|_| rng.random::<f64>() * l).collect(),
            vec![0.0; n],
            vec![0.0; n],
        );
        let mut ids: Vec<u32> = (0..n as u32).collect();
        let mut nl = NeighbourList::new(n, 1.0, 0.5, le.offset);
        nl.rebuild(&mut s, &mut ids, &mut le);
        nl
    }

    /// The check reads listed disks without bounds checks: a list restored with a disk the
    /// state does not have is refused (both kinds of pair, either disk).
    #[test]
    fn restored_list_naming_a_missing_disk_is_refused() {
        let n = 120;
        let nl = listed_at_random(3, 12.0, n, 3.0);
        assert!(nl.clone().restore_scratch().is_ok());
        let row = nl.rows.iter().position(|r| !r.imaged.is_empty()).unwrap();
        let direct = nl.rows.iter().position(|r| !r.direct.is_empty()).unwrap();
        for (k, which) in [(direct, 0), (direct, 1), (row, 2), (row, 3)] {
            let mut bad = nl.clone();
            let r = &mut bad.rows[k];
            match which {
                0 => r.direct[0][0] = n as u32,
                1 => r.direct[0][1] = u32::MAX,
                2 => r.imaged[0].i = n as u32,
                _ => r.imaged[0].j = n as u32 + 7,
            }
            assert!(matches!(bad.restore_scratch(), Err(Error::Checkpoint(_))));
        }
        // Rows whose first slots do not run from 0 up to the number of disks.
        for k in [0, 1, nl.row_starts.len() - 1] {
            let mut bad = nl.clone();
            bad.row_starts[k] = if k == 0 { 1 } else { n as u32 + 1 };
            assert!(
                matches!(bad.restore_scratch(), Err(Error::Checkpoint(_))),
                "start {k}"
            );
        }
        let mut bad = nl.clone();
        bad.row_starts.pop();
        assert!(matches!(bad.restore_scratch(), Err(Error::Checkpoint(_))));
    }

    #[test]
    fn verlet_contacts_equal_brute_force_while_disks_move() {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(11);
        for &(l, n, speed, skin) in &[
            (5.0, 14usize, 1.0, 0.5),
            (12.0, 120, 1.0, 0.5),
            (25.0, 500, 1.0, 0.5),
            (25.0, 200, 12.0, 0.5),
            (40.0, 200, 6.0, 2.9),
        ] {
            let mut le = LeesEdwards::new(l, 1.0);
            let mut s = DiskState::new(
                (0..n).map(|_| rng.random::<f64>() * l).collect(),
                (0..n).map(|_| rng.random::<f64>() * l).collect(),
                (0..n)
                    .map(|_| speed * (rng.random::<f64>() * 2.0 - 1.0))
                    .collect(),
                (0..n)
                    .map(|_| speed * (rng.random::<f64>() * 2.0 - 1.0))
                    .collect(),
            );
            for k in 0..n {
                s.u[k] += le.stream_velocity(s.y[k]);
            }
            let mut ids: Vec<u32> = (0..n as u32).collect();
            let mut nl = NeighbourList::new(n, 1.0, skin, 0.0);
            let dt = 0.01;
            for step in 0..400 {
                // Free flight without wrapping, as the stepper flies.
                let mut fastest = 0.0f64;
                for k in 0..n {
                    let c = s.u[k] - le.stream_velocity(s.y[k] + 0.5 * dt * s.v[k]);
                    fastest = fastest.max(c.hypot(s.v[k]));
                    s.x[k] += dt * s.u[k];
                    s.y[k] += dt * s.v[k];
                }
                le.advance(dt);
                nl.advance(&le, dt, false);
                nl.note_flight(fastest, dt, le.shear_rate);
                if nl.is_stale() {
                    nl.rebuild(&mut s, &mut ids, &mut le);
                }
                nl.find_contacts::<true>(&s, &le, dt);
                let mut found: Vec<(u32, u32)> = nl
                    .contacts()
                    .map(|c| (c.i.min(c.j), c.i.max(c.j)))
                    .collect();
                found.sort_unstable();
                assert_eq!(found, brute_contacts(&s, &le, true), "L = {l}, step {step}");
            }
            assert!(nl.rebuilds() > 2);
        }
    }

    /// The per-disk lists of the listed pairs: each disk's pairs in the reverse of the order
    /// the rows list them, the same built in one block or in several side by side.
    #[test]
    fn partner_lists_are_the_listed_pairs_in_any_number_of_blocks() {
        for &(l, n) in &[(5.0, 16usize), (12.0, 130), (30.0, 800), (60.0, 3000)] {
            let nl = listed_at_random(n as u64, l, n, 0.37 * l);
            let mut want = vec![Vec::new(); n];
            for (row, r) in nl.rows.iter().enumerate() {
                let row = row as u32;
                let pairs = r.direct.iter().map(|&[i, j]| (i, j, [0, 0]));
                for (i, j, image) in pairs.chain(r.imaged.iter().map(|p| (p.i, p.j, [p.sx, p.sy])))
                {
                    let side = |other, is_i| Partner {
                        other,
                        row,
                        image,
                        is_i,
                    };
                    want[i as usize].push(side(j, true));
                    want[j as usize].push(side(i, false));
                }
            }
            want.iter_mut().for_each(|w| w.reverse());
            let rows = nl.rows.len();
            for blocks in [1, 2, 3, 7, rows].into_iter().filter(|&b| b <= rows) {
                let (mut starts, mut partners) = (Vec::new(), Vec::new());
                let (rows, starts_of_rows) = (&nl.rows, &nl.row_starts);
                build_partners(rows, starts_of_rows, n, blocks, &mut starts, &mut partners);
                for (k, w) in want.iter().enumerate() {
                    let got = &partners[starts[k] as usize..starts[k + 1] as usize];
                    assert_eq!(got, w.as_slice(), "L = {l}, {blocks} blocks, disk {k}");
                }
                assert_eq!(starts[n] as usize, partners.len());
            }
        }
    }

    /// The search after a pass says whether a pass would execute anything: false for a pair
    /// that overlaps but recedes, or approaches slower than `rest`; true when it approaches.
    #[test]
    fn contacts_around_tell_whether_one_approaches() {
        let start = 1.0;
        for (speed, rest, want) in [(1.0, 0.0, false), (-1.0, 0.0, true), (-1e-3, 0.01, false)] {
            let mut le = LeesEdwards::new(10.0, 0.0);
            let mut s = DiskState::new(vec![5.0, 5.9], vec![5.0, 5.0], vec![0.0; 2], vec![0.0; 2]);
            // Disk 1 is to the right of disk 0: it recedes when it moves right.
            s.u[1] = speed;
            let mut ids = vec![0, 1];
            let mut nl = NeighbourList::new(2, 1.0, 0.5, 0.0);
            nl.rebuild(&mut s, &mut ids, &mut le);
            nl.find_contacts::<false>(&s, &le, 0.01);
            assert_eq!(nl.contacts().count(), 1);
            let last = [start, start - 1.0];
            let any = nl.find_contacts_around(&s, &le, 0.01, &last, start, rest);
            assert_eq!(any, want, "speed {speed}, rest {rest}");
            assert_eq!(nl.contacts().count(), 1);
        }
    }

    /// The correction's search around the disks that collided in the step (a collision at the
    /// step's very start included) finds every overlapping pair that has such a disk, as brute
    /// force does, each once, and says whether one of them approaches; equal disks and disks
    /// of two sizes (1 and 1.4).
    #[test]
    fn contacts_around_collided_disks_equal_brute_force() {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(5);
        let start = 2.5;
        let scenes = [(5.0, 16usize), (12.0, 130), (30.0, 800), (60.0, 3000)];
        for (&(l, n), sized) in scenes.iter().flat_map(|sc| [(sc, false), (sc, true)]) {
            let mut le = LeesEdwards::new(l, 1.0);
            le.advance(0.37 * l);
            let mut s = DiskState::new(
                (0..n).map(|_| rng.random::<f64>() * l).collect(),
                (0..n).map(|_| rng.random::<f64>() * l).collect(),
                (0..n).map(|_| rng.random::<f64>() * 2.0 - 1.0).collect(),
                (0..n).map(|_| rng.random::<f64>() * 2.0 - 1.0).collect(),
            );
            let contact = if sized {
                s.d = (0..n)
                    .map(|_| if rng.random::<f64>() < 0.5 { 1.0 } else { 1.4 })
                    .collect();
                1.4
            } else {
                1.0
            };
            let mut ids: Vec<u32> = (0..n as u32).collect();
            let mut nl = NeighbourList::new(n, contact, 0.5, le.offset);
            let mut checked = 0;
            for round in 0..20 {
                if nl.is_stale() {
                    nl.rebuild(&mut s, &mut ids, &mut le);
                }
                nl.find_contacts::<false>(&s, &le, 0.01);
                // Some disks of the contacts collided (at the step's start or later) and moved;
                // the others last collided in an earlier step.
                let mut last = vec![start - 0.01; n];
                let contacts: Vec<(u32, u32)> = nl.contacts().map(|c| (c.i, c.j)).collect();
                for k in contacts.iter().flat_map(|&(i, j)| [i as usize, j as usize]) {
                    if last[k] < start && rng.random::<f64>() < 0.5 {
                        last[k] = if rng.random::<f64>() < 0.5 {
                            start
                        } else {
                            start + 0.005
                        };
                        s.x[k] += 0.05 * (rng.random::<f64>() - 0.5);
                        s.y[k] += 0.05 * (rng.random::<f64>() - 0.5);
                    }
                }
                nl.note_shift(0.05, 0.0);
                if nl.is_stale() {
                    continue; // the list no longer holds every pair in reach
                }
                checked += 1;
                let collided = |k: u32| collided_in_step(last[k as usize], start);
                let any = nl.find_contacts_around(&s, &le, 0.01, &last, start, 0.0);
                // True exactly when one of them approaches (brute force's test).
                let approaching = brute_contacts(&s, &le, true);
                assert_eq!(
                    any,
                    approaching.iter().any(|&(i, j)| collided(i) || collided(j))
                );
                let mut found: Vec<(u32, u32)> = nl
                    .contacts()
                    .map(|c| (c.i.min(c.j), c.i.max(c.j)))
                    .collect();
                found.sort_unstable();
                let mut want: Vec<(u32, u32)> = brute_contacts(&s, &le, false)
                    .into_iter()
                    .filter(|&(i, j)| collided(i) || collided(j))
                    .collect();
                want.sort_unstable();
                assert_eq!(found, want, "L = {l}, sized {sized}, round {round}");
            }
            assert!(checked >= 10, "{checked} rounds checked");
        }
    }
}
