//! The impulse pass of a step: the contacts applied one after another in a fixed order, with
//! blocks of cell rows that share no disk resolved side by side.
//!
//! Contacts are listed by the row of cells of their first disk, and a contact of row r has its
//! disks in rows r and r + 1 (as they stood at the last rebuild, when the disks were put in cell
//! order, so a run of rows is a run of disk slots). The rows below the top one are cut into an
//! even number of blocks: no two even blocks share a disk, nor two odd ones. The even blocks go
//! first, then the odd ones, then the top row, whose pairs reach row 0 through the sliding
//! boundary. The order depends on the grid alone, so any number of threads gives the same bits.
//!
//! With the contact-time correction a block's contacts are applied in the order of their
//! contact instants instead: a small event queue per block (a contact that shares no disk with
//! another executes at once), whose work space is one per thread and starts empty for every
//! block, so the order still depends on the contacts alone.

use crate::engine::overlap::neighbours::{Contact, NeighbourList};
use crate::geometry::boundary::LeesEdwards;
use crate::geometry::contact::{time_since_contact, ROUNDING};
use crate::observe::histogram::LogHistogram;
use crate::observe::profile::strip_of;
use crate::physics::laws::{ContactLaw, Velocities};
use crate::physics::sums::CollisionSums;
use crate::state::DiskState;
use crate::{parallel_min_disks, team};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Rows of cells per block, at least (fewer rows: one block of each parity).
const ROWS_PER_BLOCK: usize = 8;
/// Blocks of each parity, at most.
const MAX_BLOCKS: usize = 32;
/// Executions of one contact in one corrected pass, at most.
const MAX_REPEATS: u32 = 4;

/// What the impulse pass of a step adds up to.
#[derive(Debug, Clone, Default)]
pub struct Outcome {
    pub sums: CollisionSums,
    /// The collisions the step controller counts: each contact's first execution.
    pub detected: CollisionSums,
    /// The largest |C|^2 of a disk that took part in a contact, after the pass.
    pub speed2: f64,
    /// Normal approach speeds of the executed contacts, if asked for.
    pub impacts: Option<LogHistogram>,
    /// Contact-time correction: what the new velocities over the rest of the step add to the
    /// kinetic time integral ([xx, xy, yy], weighted by mass).
    pub kinetic: [f64; 3],
    /// The same for the profile's strips, if measured, collision by collision: (strip, what
    /// the rest of the step adds to its [m C_x, m C_y, m C_x C_x, m C_x C_y, m C_y C_y]).
    pub strips: Vec<(u32, [f64; 5])>,
}

impl Outcome {
    /// The outcomes of two passes (or blocks) one after the other.
    pub fn merge(mut self, o: Outcome) -> Outcome {
        self.sums.add(&o.sums);
        self.detected.add(&o.detected);
        self.speed2 = self.speed2.max(o.speed2);
        for (a, b) in self.kinetic.iter_mut().zip(o.kinetic) {
            *a += b;
        }
        if !o.strips.is_empty() {
            self.strips.extend(o.strips);
        }
        match (&mut self.impacts, &o.impacts) {
            (Some(a), Some(b)) => a.merge(b),
            (None, Some(_)) => self.impacts = o.impacts,
            _ => {}
        }
        self
    }
}

/// What every block reads.
struct Pass<'a, L> {
    law: &'a L,
    rows: &'a [Vec<Contact>],
    list: &'a NeighbourList,
    le: &'a LeesEdwards,
    dt: f64,
    impacts: bool,
    /// Collisions at their contact instants (`Correction::ContactTime`), of pairs that
    /// approach faster than `slow` (rounding, see `resolve`).
    corrected: bool,
    slow: f64,
    /// The step runs from `start` to `end` (corrected steps: the clock of `Velocities::last`).
    start: f64,
    end: f64,
    strips: Option<usize>,
    parallel: bool,
    /// Rows below the top one, and blocks (of both parities) they are cut into.
    lower: usize,
    blocks: usize,
}

/// The contact-time correction's record of the step: when each disk last collided (storage
/// order; times before `start` are earlier steps'), the step's start, and the number of the
/// profile's strips if it is measured.
pub struct Instants<'a> {
    pub last: &'a mut [f64],
    pub start: f64,
    pub strips: Option<usize>,
}

/// Whether a disk whose last collision was at `last` collided in the step that began at
/// `start`. The step's start counts: `Pass::collide_at` stamps a collision taken back to it
/// (tau = dt) with `start` itself. The one place this convention is written.
#[inline(always)]
pub fn collided_in_step(last: f64, start: f64) -> bool {
    last >= start
}

/// The approach speed below which a pair counts as at rest: [`ROUNDING`] of the largest
/// relative speed, from `fastest`, the fastest peculiar speed, and the image velocity.
#[inline]
pub fn rest_speed(fastest: f64, le: &LeesEdwards) -> f64 {
    ROUNDING * (2.0 * fastest + le.image_velocity().abs())
}

/// Whether a pair at r_ij = (dx, dy) with relative velocity g = (gx, gy) and contact distance
/// `sigma` approaches faster than `rest` (`rest_speed`): g . r_ij < -rest sigma. A pass
/// executes only such pairs, and the search after a pass asks for one.
#[inline(always)]
pub fn approaches(dx: f64, dy: f64, gx: f64, gy: f64, sigma: f64, rest: f64) -> bool {
    gx * dx + gy * dy < -rest * sigma
}

/// Apply the contacts of the last detection to `state` (`corrected`: each at its contact
/// instant, see `Pass::in_contact_order`; `fastest` is the fastest peculiar speed, whose
/// [`ROUNDING`] is the approach speed below which a pair counts as at rest).
#[allow(clippy::too_many_arguments)]
pub fn resolve<L: ContactLaw>(
    law: &L,
    list: &NeighbourList,
    state: &mut DiskState,
    le: &LeesEdwards,
    dt: f64,
    impacts: bool,
    corrected: Option<Instants>,
    fastest: f64,
) -> Outcome {
    let rows = list.contact_rows();
    let n = state.len();
    let DiskState { x, y, u, v, w, d } = state;
    let (x, last, start, strips, corrected) = match corrected {
        Some(c) => (x.as_mut_slice(), c.last, c.start, c.strips, true),
        None => (Default::default(), Default::default(), 0.0, None, false),
    };
    let all = Velocities {
        base: 0,
        u,
        v,
        w,
        d,
        x,
        y,
        last,
    };
    let lower = rows.len().saturating_sub(1);
    let pass = Pass {
        law,
        rows,
        list,
        le,
        dt,
        impacts,
        corrected,
        slow: rest_speed(fastest, le),
        start,
        end: start + dt,
        strips,
        parallel: n >= parallel_min_disks(),
        lower,
        blocks: 2 * (lower / ROWS_PER_BLOCK).clamp(1, MAX_BLOCKS),
    };
    if rows.len() < 4 {
        let mut all = all;
        return pass.rows_in_order(0..rows.len(), &mut all);
    }
    let mut all = all;
    let mut out = Outcome::default();
    for parity in 0..2 {
        let view = Velocities {
            base: 0,
            u: &mut *all.u,
            v: &mut *all.v,
            w: &mut *all.w,
            d: all.d,
            x: &mut *all.x,
            y: &mut *all.y,
            last: &mut *all.last,
        };
        out = out.merge(pass.phase(parity, 0..pass.blocks / 2, view));
    }
    out.merge(pass.rows_in_order(lower..rows.len(), &mut all))
}

/// The outcomes of consecutive blocks merged as (first half).merge(second half), the halves
/// merged so in turn (the first half the shorter by one when their number is odd).
fn merge_halves(outcomes: &mut [Outcome]) -> Outcome {
    if let [one] = outcomes {
        return std::mem::take(one);
    }
    let (a, b) = outcomes.split_at_mut(outcomes.len() / 2);
    merge_halves(a).merge(merge_halves(b))
}

impl<L: ContactLaw> Pass<'_, L> {
    /// Rows of block `k`: [k lower / blocks, (k + 1) lower / blocks).
    fn block_rows(&self, k: usize) -> std::ops::Range<usize> {
        k * self.lower / self.blocks..(k + 1) * self.lower / self.blocks
    }

    /// Blocks parity + 2 m for m in `m`, within `view`, side by side: each block on the
    /// slots from its first one to the next block of its parity's first (the first block from
    /// the view's start, the last to its end), which hold its rows and the row after them.
    /// Their outcomes are merged as halves of halves, in a fixed order.
    fn phase(&self, parity: usize, m: std::ops::Range<usize>, view: Velocities) -> Outcome {
        let mut blocks = Vec::with_capacity(m.len());
        let mut rest = view;
        for k in m.start + 1..m.end {
            let at = self.list.row_start(self.block_rows(parity + 2 * k).start) - rest.base;
            let (block, after) = rest.split_at(at);
            blocks.push((block, Outcome::default()));
            rest = after;
        }
        blocks.push((rest, Outcome::default()));
        team::for_each(self.parallel, &mut blocks, |k, (view, out)| {
            *out = self.rows_in_order(self.block_rows(parity + 2 * (m.start + k)), view);
        });
        let mut outcomes: Vec<Outcome> = blocks.into_iter().map(|b| b.1).collect();
        merge_halves(&mut outcomes)
    }

    /// The contacts of `rows`, in order, on the disks of `view`.
    fn rows_in_order(&self, rows: std::ops::Range<usize>, view: &mut Velocities) -> Outcome {
        let mut out = Outcome {
            impacts: self.impacts.then(LogHistogram::impact_speeds),
            ..Outcome::default()
        };
        if self.corrected {
            self.in_contact_order(rows, view, &mut out);
            return out;
        }
        for c in self.rows[rows.clone()].iter().flatten() {
            if let Some(h) = out.impacts.as_mut() {
                h.add(approach_speed(c, view));
            }
            self.law.collide(c, self.dt, view, &mut out.sums);
        }
        out.detected = out.sums;
        // The fastest disk that took part (the controller's speed cap; the corrected rule
        // keeps it as it goes: its list also holds pairs whose velocities it left alone).
        for c in self.rows[rows].iter().flatten() {
            let (i, j) = view.slots(c);
            for slot in [i, j] {
                let cx = view.u[slot] - self.le.stream_velocity(view.y[slot]);
                out.speed2 = out.speed2.max(cx * cx + view.v[slot] * view.v[slot]);
            }
        }
        out
    }

    /// The contact-time correction (SPEC section 4) of the contacts of `rows`, in the order of
    /// their contact instants: each pair that overlaps and approaches at the end of the step
    /// is taken back along its relative velocity g to the instant tau before the end of the
    /// step at which it touched, the earliest first; it collides there along the normal at
    /// contact (the law records its stress with that normal), and both disks fly the remaining
    /// tau with their new velocities, in their positions, the kinetic time integral and the
    /// profile's strips (if measured).
    /// Then the block's other contacts of these two disks are taken back again along their new
    /// lines, no earlier than the disks' last collisions. A contact executes at most
    /// [`MAX_REPEATS`] times a pass (dense inelastic clusters could collide without end).
    fn in_contact_order(
        &self,
        rows: std::ops::Range<usize>,
        s: &mut Velocities,
        out: &mut Outcome,
    ) {
        let block = &self.rows[rows];
        if block.iter().all(Vec::is_empty) {
            return;
        }
        SCRATCH.with_borrow_mut(|w| {
            // A contact that shares no disk with another is on its own: it executes at once
            // (in the contacts' order, as every other contact's instant is unaffected), the
            // others go through the queue.
            w.count_disks(block.iter().flatten(), s.base, s.u.len());
            w.shared.clear();
            for c in block.iter().flatten() {
                if w.on_its_own(c, s.base) {
                    if let Some(p) = self.contact_instant(c, s) {
                        self.collide_at(c, &p, s, out, true);
                    }
                } else {
                    w.shared.push(*c);
                }
            }
            w.release(block.iter().flatten(), s.base);
            if !w.shared.is_empty() {
                w.link(s.base);
                self.run_queue(w, s, out);
            }
        });
    }

    /// The contacts that share a disk, in the order of their contact instants.
    fn run_queue(&self, w: &mut Scratch, s: &mut Velocities, out: &mut Outcome) {
        for k in 0..w.shared.len() {
            if let Some(p) = self.contact_instant(&w.shared[k], s) {
                w.queue.push((p.tau.to_bits(), Reverse(k as u32), 0));
                w.pending[k] = p;
            }
        }
        while let Some((_, Reverse(k), ver)) = w.queue.pop() {
            let k = k as usize;
            if ver != w.version[k] || w.runs[k] >= MAX_REPEATS {
                continue;
            }
            self.collide_at(&w.shared[k], &w.pending[k], s, out, w.runs[k] == 0);
            w.runs[k] += 1;
            // The other contacts of both disks start from their new lines.
            let c = w.shared[k];
            for disk in [c.i, c.j] {
                let mut end = w.head[disk as usize - s.base];
                while end != NONE {
                    let k2 = end as usize / 2;
                    w.version[k2] += 1;
                    if let Some(p2) = self.contact_instant(&w.shared[k2], s) {
                        w.queue
                            .push((p2.tau.to_bits(), Reverse(k2 as u32), w.version[k2]));
                        w.pending[k2] = p2;
                    }
                    end = w.next[end as usize];
                }
            }
        }
        // Leave `head` all NONE again.
        for c in &w.shared {
            w.head[c.i as usize - s.base] = NONE;
            w.head[c.j as usize - s.base] = NONE;
        }
    }

    /// Where and when a contact of the block touched, with the present positions and
    /// velocities: `None` unless the pair overlaps and approaches (faster than rounding: a
    /// pair that a fully inelastic impulse has just stopped is at rest); tau no earlier than
    /// either disk's last collision of the step, nor than its start.
    #[inline(always)]
    fn contact_instant(&self, c: &Contact, s: &Velocities) -> Option<Touch> {
        let (i, j) = s.slots(c);
        let (dx, dy) =
            self.list
                .separation(c, [s.x[i], s.y[i]], [s.x[j], s.y[j]], self.le.box_length);
        if dx * dx + dy * dy >= c.sigma * c.sigma {
            return None;
        }
        let (gx, gy) = (s.u[i] - s.u[j] + c.du, s.v[i] - s.v[j]);
        if !approaches(dx, dy, gx, gy, c.sigma, self.slow) {
            return None;
        }
        let since = |t: f64| {
            if collided_in_step(t, self.start) {
                self.end - t
            } else {
                self.dt
            }
        };
        let bound = since(s.last[i]).min(since(s.last[j]));
        let tau = time_since_contact(dx, dy, gx, gy, c.sigma).min(bound);
        Some(Touch {
            tau,
            dx: dx - tau * gx,
            dy: dy - tau * gy,
        })
    }

    /// The collision of contact `c` at `p`, and both disks' remaining flight with their new
    /// velocities. `first`: the contact's first execution in the pass (what the step
    /// controller counts).
    #[inline(always)]
    fn collide_at(
        &self,
        c: &Contact,
        p: &Touch,
        s: &mut Velocities,
        out: &mut Outcome,
        first: bool,
    ) {
        let (i, j) = s.slots(c);
        let old = [s.u[i], s.v[i], s.u[j], s.v[j]];
        let at = Contact {
            dx: p.dx,
            dy: p.dy,
            ..*c
        };
        if let Some(h) = out.impacts.as_mut() {
            h.add(approach_speed(&at, s));
        }
        let mut sums = CollisionSums::default();
        self.law.collide(&at, self.dt, s, &mut sums);
        out.sums.add(&sums);
        if first {
            out.detected.add(&sums);
        }
        let tau = p.tau;
        // No earlier than the step's start, which counts as within the step
        // (`collided_in_step`; tau = dt, a pair that overlapped from the start, would
        // otherwise round either way).
        let when = (self.end - tau).max(self.start);
        s.last[i] = when;
        s.last[j] = when;

        for (slot, k, u0, v0) in [(i, c.i, old[0], old[1]), (j, c.j, old[2], old[3])] {
            let (du, dv) = (s.u[slot] - u0, s.v[slot] - v0);
            let m = s.mass(k as usize);
            let cx = u0 - self.le.stream_velocity(s.y[slot]);
            let (nx, ny) = (cx + du, v0 + dv);
            let kin = [
                m * tau * (nx * nx - cx * cx),
                m * tau * (nx * ny - cx * v0),
                m * tau * (ny * ny - v0 * v0),
            ];
            for (k, add) in out.kinetic.iter_mut().zip(kin) {
                *k += add;
            }
            if let Some(n) = self.strips {
                // Into the profile's strip of the contact point.
                let y = s.y[slot] - tau * v0;
                let strip = strip_of(y, self.le.box_length, n) as u32;
                let add = [
                    m * tau * (nx - cx),
                    m * tau * (ny - v0),
                    kin[0],
                    kin[1],
                    kin[2],
                ];
                out.strips.push((strip, add));
            }
            s.x[slot] += tau * du;
            s.y[slot] += tau * dv;
            out.speed2 = out.speed2.max(nx * nx + ny * ny);
        }
    }
}

/// The work space of one block's queue (one per thread, reused from step to step).
#[derive(Default)]
struct Scratch {
    /// Per disk of the view: how many of the block's contacts it is in (0 between blocks).
    count: Vec<u8>,
    /// The contacts that share a disk with another, in the block's order.
    shared: Vec<Contact>,
    /// Their disks' contacts, as linked lists of ends (end 2 k + side is disk i (side 0) or
    /// j (side 1) of shared contact k): the first end of each disk of the view (`NONE` when
    /// it has none), and the next end of the same disk.
    head: Vec<u32>,
    next: Vec<u32>,
    /// Per shared contact: its prediction's version, how often it executed, its latest
    /// prediction.
    version: Vec<u32>,
    runs: Vec<u32>,
    pending: Vec<Touch>,
    /// (tau, contact, version): the earliest contact instant (largest tau) first.
    queue: BinaryHeap<(u64, Reverse<u32>, u32)>,
}

const NONE: u32 = u32::MAX;

impl Scratch {
    /// Count the contacts of each disk of a view of `len` disks from slot `base` on.
    fn count_disks<'a>(
        &mut self,
        contacts: impl Iterator<Item = &'a Contact>,
        base: usize,
        len: usize,
    ) {
        if self.count.len() < len {
            self.count.resize(len, 0);
            self.head.resize(len, NONE);
        }
        for c in contacts {
            for disk in [c.i, c.j] {
                let n = &mut self.count[disk as usize - base];
                *n = n.saturating_add(1);
            }
        }
    }

    /// Contact `c` is the only one of both its disks.
    #[inline]
    fn on_its_own(&self, c: &Contact, base: usize) -> bool {
        self.count[c.i as usize - base] == 1 && self.count[c.j as usize - base] == 1
    }

    /// Leave `count` all 0 again.
    fn release<'a>(&mut self, contacts: impl Iterator<Item = &'a Contact>, base: usize) {
        for c in contacts {
            self.count[c.i as usize - base] = 0;
            self.count[c.j as usize - base] = 0;
        }
    }

    /// The linked lists and fresh per-contact records of the shared contacts.
    fn link(&mut self, base: usize) {
        let n = self.shared.len();
        self.next.clear();
        self.next.resize(2 * n, NONE);
        for (k, c) in self.shared.iter().enumerate() {
            for (side, disk) in [c.i, c.j].into_iter().enumerate() {
                let end = (2 * k + side) as u32;
                let head = &mut self.head[disk as usize - base];
                self.next[end as usize] = *head;
                *head = end;
            }
        }
        self.version.clear();
        self.version.resize(n, 0);
        self.runs.clear();
        self.runs.resize(n, 0);
        self.pending.clear();
        self.pending.resize(n, Touch::default());
        self.queue.clear();
    }
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::default();
}

/// A contact taken back to the instant it touched: tau before the end of the step, at the
/// separation (dx, dy).
#[derive(Debug, Clone, Copy, Default)]
struct Touch {
    tau: f64,
    dx: f64,
    dy: f64,
}

/// g . k of a detected contact with the present velocities (positive: approaching).
#[inline]
fn approach_speed(c: &Contact, s: &Velocities) -> f64 {
    let (i, j) = s.slots(c);
    let r = (c.dx * c.dx + c.dy * c.dy).sqrt();
    let gx = s.u[i] - s.u[j] + c.du;
    let gy = s.v[i] - s.v[j];
    -(gx * c.dx + gy * c.dy) / r
}
