//! The priority queue of predicted events: a calendar of buckets of time before a binary heap.
//! An event carries the event counters ("stamps") its disks had when it was predicted; it is
//! stale if either disk has had an event since, and is dropped when its bucket comes in or
//! when it comes up.

use super::grid::Face;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// `other` values from here up name the face of a cell crossing instead of a partner disk.
const CROSSING: u32 = u32::MAX - 3;

/// A predicted event: disk `disk` collides with disk `other`, or leaves its cell.
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
pub(super) struct Event {
    /// When it happens, >= 0 (the clock of `EventSimulation::now`).
    pub time: f64,
    pub disk: u32,
    other: u32,
    pub stamp: u32,
    pub other_stamp: u32,
}

/// What a popped event is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Kind {
    Collision(u32),
    Crossing(Face),
}

impl Event {
    pub fn collision(time: f64, disk: u32, partner: u32, stamp: u32, partner_stamp: u32) -> Self {
        Self {
            time,
            disk,
            other: partner,
            stamp,
            other_stamp: partner_stamp,
        }
    }

    pub fn crossing(time: f64, disk: u32, face: Face, stamp: u32) -> Self {
        Self {
            time,
            disk,
            other: CROSSING + face as u32,
            stamp,
            other_stamp: 0,
        }
    }

    /// Whether the disks it names are below `n_disks` (for a restored checkpoint).
    pub fn names_disks_below(&self, n_disks: usize) -> bool {
        (self.disk as usize) < n_disks
            && match self.kind() {
                Kind::Collision(j) => (j as usize) < n_disks,
                Kind::Crossing(_) => true,
            }
    }

    /// The event's place in the queue's order. Times are >= 0 and finite, so their bit
    /// patterns order like the numbers.
    #[inline(always)]
    fn key(&self) -> (u64, u32, u32, u32, u32) {
        let t = self.time.to_bits();
        (t, self.disk, self.other, self.stamp, self.other_stamp)
    }

    pub fn kind(&self) -> Kind {
        match self.other.checked_sub(CROSSING) {
            None => Kind::Collision(self.other),
            Some(f) => Kind::Crossing(Face::from_index(f)),
        }
    }
}

// Earliest first (the heap is a max-heap), ties by disk, then partner or face, then stamps
// (`Event::key`): a total order, so the queue pops the same sequence whatever its layout.
impl Ord for Event {
    #[inline(always)]
    fn cmp(&self, other: &Self) -> Ordering {
        other.key().cmp(&self.key())
    }
}
impl PartialOrd for Event {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl PartialEq for Event {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Event {}

/// Buckets of the calendar per disk.
const BUCKETS_PER_DISK: f64 = 0.5;

/// No node: the end of a bucket's list or of the free list.
const NONE: u32 = u32::MAX;

/// An event of a later bucket, and the next of its bucket (or of the free list).
#[derive(Debug, Clone, Copy)]
struct Node {
    ev: Event,
    next: u32,
}

/// The pending events: a calendar of buckets of equal spans of time over [0, horizon). The
/// buckets up to the current one are a binary heap; a later event is a node of a linked list
/// per bucket, unsorted until its bucket's turn (a push touches one bucket's head and one node;
/// a pop works on a heap of a few buckets' events, which stays in cache).
#[derive(Debug, Clone, Default)]
pub(super) struct EventQueue {
    /// The events of buckets 0 to `current`.
    near: BinaryHeap<Event>,
    /// The first node of each later bucket: bucket k holds the times t with t / width in
    /// [k, k + 1) (the last also any later time). None for an infinite horizon: all is near.
    heads: Vec<u32>,
    nodes: Vec<Node>,
    /// The first unused node.
    free: u32,
    current: usize,
    inv_width: f64,
    /// Events in the later buckets.
    later: usize,
}

impl EventQueue {
    /// An empty queue for times in [0, `horizon`), for `n_disks` disks.
    pub fn new(horizon: f64, n_disks: usize) -> Self {
        let buckets = if horizon.is_finite() && horizon > 0.0 {
            ((BUCKETS_PER_DISK * n_disks as f64) as usize).max(1)
        } else {
            0
        };
        Self {
            heads: vec![NONE; buckets],
            free: NONE,
            inv_width: if buckets > 0 {
                buckets as f64 / horizon
            } else {
                0.0
            },
            ..Self::default()
        }
    }

    /// The bucket of time t (monotone in t).
    #[inline(always)]
    fn bucket(&self, t: f64) -> usize {
        ((t * self.inv_width) as usize).min(self.heads.len().saturating_sub(1))
    }

    /// Add an event; `time` must be finite and >= 0.
    #[inline]
    pub fn push(&mut self, ev: Event) {
        debug_assert!(ev.time >= 0.0 && ev.time.is_finite());
        let k = self.bucket(ev.time);
        if k <= self.current {
            self.near.push(ev);
            return;
        }
        let next = self.heads[k];
        let node = Node { ev, next };
        let slot = if self.free == NONE {
            if self.nodes.len() == self.nodes.capacity() {
                // Grow by an eighth, not twice over: the nodes are most of the queue's memory.
                self.nodes.reserve_exact(self.nodes.len() / 8 + 64);
            }
            self.nodes.push(node);
            self.nodes.len() - 1
        } else {
            let slot = self.free as usize;
            self.free = self.nodes[slot].next;
            self.nodes[slot] = node;
            slot
        };
        self.heads[k] = slot as u32;
        self.later += 1;
    }

    /// The earliest event, if it comes before `end`.
    #[cfg(test)]
    pub fn pop_before(&mut self, end: f64) -> Option<Event> {
        self.pop_kept_before(end, |_| true)
    }

    /// The earliest event, if it comes before `end`; a later bucket's events that `keep`
    /// rejects as the bucket comes in are dropped (`keep` must reject an event for good).
    #[inline]
    pub fn pop_kept_before(&mut self, end: f64, keep: impl Fn(&Event) -> bool) -> Option<Event> {
        loop {
            if let Some(e) = self.near.peek() {
                return if e.time < end { self.near.pop() } else { None };
            }
            // Every later event is later than every near one: take the next bucket in.
            if self.current + 1 >= self.heads.len() {
                return None;
            }
            self.current += 1;
            let mut slot = std::mem::replace(&mut self.heads[self.current], NONE);
            while slot != NONE {
                let node = &mut self.nodes[slot as usize];
                if keep(&node.ev) {
                    self.near.push(node.ev);
                }
                let next = std::mem::replace(&mut node.next, self.free);
                self.free = slot;
                self.later -= 1;
                slot = next;
            }
        }
    }

    pub fn clear(&mut self) {
        self.near.clear();
        self.heads.fill(NONE);
        self.nodes.clear();
        self.free = NONE;
        self.current = 0;
        self.later = 0;
    }

    /// Pending events, stale ones included.
    pub fn len(&self) -> usize {
        self.near.len() + self.later
    }

    /// Heap bytes (the heap, the nodes and the buckets' heads).
    pub fn heap_bytes(&self) -> usize {
        std::mem::size_of::<Event>() * self.near.capacity()
            + std::mem::size_of::<Node>() * self.nodes.capacity()
            + 4 * self.heads.capacity()
    }

    /// The pending events, earliest first (for a checkpoint: the same bytes whatever the
    /// layout).
    pub fn to_vec(&self) -> Vec<Event> {
        let mut all = self.near.as_slice().to_vec();
        for &head in &self.heads {
            let mut slot = head;
            while slot != NONE {
                let node = &self.nodes[slot as usize];
                all.push(node.ev);
                slot = node.next;
            }
        }
        all.sort_unstable_by(|a, b| b.cmp(a));
        all
    }

    /// The queue of the events of `to_vec` (`horizon`, `n_disks`: as `new`). None unless
    /// every time is in [0, horizon) (finite without one). The order is total, so it pops
    /// what the saved queue would.
    pub fn from_vec(events: Vec<Event>, horizon: f64, n_disks: usize) -> Option<Self> {
        let fits = |t: f64| t >= 0.0 && t.is_finite() && (t < horizon || horizon.is_infinite());
        if !events.iter().all(|e| fits(e.time)) {
            return None;
        }
        let mut q = Self::new(horizon, n_disks);
        events.into_iter().for_each(|e| q.push(e));
        Some(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pops_earliest_first_before_the_end_and_keeps_the_kind() {
        let mut q = EventQueue::new(3.0, 8);
        q.push(Event::collision(2.0, 1, 5, 0, 0));
        q.push(Event::crossing(0.5, 3, Face::South, 7));
        q.push(Event::collision(1.0, 2, 0, 0, 0));
        let e = q.pop_before(f64::INFINITY).unwrap();
        assert_eq!(
            (e.disk, e.stamp, e.kind()),
            (3, 7, Kind::Crossing(Face::South))
        );
        assert_eq!(q.pop_before(1.5).unwrap().kind(), Kind::Collision(0));
        assert!(q.pop_before(1.5).is_none());
        assert_eq!(q.pop_before(2.5).unwrap().kind(), Kind::Collision(5));
        assert!(q.pop_before(f64::INFINITY).is_none());
        q.push(Event::collision(1.0, 2, 0, 0, 0));
        q.clear();
        assert!(q.pop_before(f64::INFINITY).is_none());
    }

    use proptest::prelude::*;

    /// What the queue must pop: the least pending event by the total order (a sorted list).
    fn least(reference: &mut Vec<Event>, end: f64) -> Option<Event> {
        let k = (0..reference.len()).max_by(|&a, &b| reference[a].cmp(&reference[b]))?;
        (reference[k].time < end).then(|| reference.swap_remove(k))
    }

    /// The first event `pop` gives that `keep` accepts (or none).
    fn next_kept(
        pop: impl FnMut() -> Option<Event>,
        keep: impl Fn(&Event) -> bool,
    ) -> Option<Event> {
        std::iter::from_fn(pop).find(|e| keep(e))
    }

    fn same(a: Option<Event>, b: Option<Event>) -> bool {
        match (a, b) {
            (Some(a), Some(b)) => a.key() == b.key(),
            (None, None) => true,
            _ => false,
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        /// Pushes and pops interleaved, across the buckets (times on a coarse grid, so that
        /// many tie), a clear, and a checkpoint's round trip halfway: the calendar pops what a
        /// sorted list of the same events would, in the same order, but for events that
        /// `keep` rejects (some stale ones), which it may drop.
        #[test]
        fn pops_the_least_event_as_a_sorted_list_would(
            ops in prop::collection::vec((0u32..40, 0u32..6, 0u32..4, 0u32..3), 1..400),
            n_disks in 1usize..40,
            infinite in any::<bool>(),
        ) {
            let horizon = if infinite { f64::INFINITY } else { 10.0 };
            let keep = |e: &Event| !(e.stamp == 1 && e.other % 2 == 1);
            let mut q = EventQueue::new(horizon, n_disks);
            let mut reference = Vec::new();
            let mut now = 0.0;
            for (k, &(t, disk, other, op)) in ops.iter().enumerate() {
                if k == ops.len() / 2 {
                    q = EventQueue::from_vec(q.to_vec(), horizon, n_disks).unwrap();
                }
                match op {
                    // Events are predicted from now on.
                    0 | 1 => {
                        let time = now + t as f64 * 0.25;
                        let e = Event::collision(time.min(9.75), disk, other, op, 0);
                        q.push(e);
                        reference.push(e);
                    }
                    _ if k % 97 == 96 => {
                        q.clear();
                        reference.clear();
                        now = 0.0;
                    }
                    _ => {
                        let end = if t % 5 == 0 { now + 1.0 } else { f64::INFINITY };
                        let a = next_kept(|| q.pop_kept_before(end, keep), keep);
                        let b = next_kept(|| least(&mut reference, end), keep);
                        prop_assert!(same(a, b), "{a:?} against {b:?}");
                        if let Some(e) = a {
                            now = e.time;
                        }
                    }
                }
                let kept = reference.iter().filter(|e| keep(e)).count();
                prop_assert!((kept..=reference.len()).contains(&q.len()));
            }
            loop {
                let a = next_kept(|| q.pop_kept_before(f64::INFINITY, keep), keep);
                let b = next_kept(|| least(&mut reference, f64::INFINITY), keep);
                prop_assert!(same(a, b));
                if a.is_none() {
                    break;
                }
            }
        }
    }

    #[test]
    fn a_restored_queue_refuses_times_outside_the_horizon() {
        let good = vec![Event::collision(1.0, 0, 1, 0, 0)];
        assert!(EventQueue::from_vec(good.clone(), 4.0, 10).is_some());
        for bad in [-1.0, f64::NAN, f64::INFINITY, 4.0, 1e9] {
            let mut v = good.clone();
            v[0].time = bad;
            assert!(EventQueue::from_vec(v, 4.0, 10).is_none());
        }
    }
}
