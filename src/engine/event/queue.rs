//! The priority queue of predicted events: a binary min-heap on time. An event carries the
//! event counters ("stamps") its disks had when it was predicted; it is stale, and dropped when
//! it comes up, if either disk has had an event since.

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

    pub fn kind(&self) -> Kind {
        match self.other.checked_sub(CROSSING) {
            None => Kind::Collision(self.other),
            Some(f) => Kind::Crossing(Face::from_index(f)),
        }
    }
}

// Ordered by time only, earliest first (the heap is a max-heap). Times are >= 0 and finite, so
// their bit patterns order like the numbers.
impl Ord for Event {
    fn cmp(&self, other: &Self) -> Ordering {
        other.time.to_bits().cmp(&self.time.to_bits())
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

/// The pending events. Pushes and pops in a fixed order give a fixed order of equal times, so
/// runs are reproducible bit for bit.
#[derive(Debug, Clone, Default)]
pub(super) struct EventQueue {
    heap: BinaryHeap<Event>,
}

impl EventQueue {
    /// Add an event; `time` must be finite and >= 0.
    #[inline]
    pub fn push(&mut self, ev: Event) {
        debug_assert!(ev.time >= 0.0 && ev.time.is_finite());
        self.heap.push(ev);
    }

    /// The earliest event, if it comes before `end`.
    #[inline]
    pub fn pop_before(&mut self, end: f64) -> Option<Event> {
        if self.heap.peek()?.time < end {
            self.heap.pop()
        } else {
            None
        }
    }

    pub fn clear(&mut self) {
        self.heap.clear();
    }

    /// Pending events, stale ones included.
    pub fn len(&self) -> usize {
        self.heap.len()
    }

    /// Heap bytes (the capacity of the array).
    pub fn heap_bytes(&self) -> usize {
        std::mem::size_of::<Event>() * self.heap.capacity()
    }

    /// The heap's array, in heap order (for a checkpoint).
    pub fn to_vec(&self) -> Vec<Event> {
        self.heap.as_slice().to_vec()
    }

    /// The queue of a heap's array from `to_vec`. None unless it is a valid heap of finite
    /// times >= 0: rebuilding a valid heap moves nothing, so the restored queue pops the same
    /// events in the same order (ties included) as the saved one.
    pub fn from_vec(events: Vec<Event>) -> Option<Self> {
        let times_ok = events.iter().all(|e| e.time >= 0.0 && e.time.is_finite());
        let heap_ok = (1..events.len()).all(|k| events[(k - 1) / 2] >= events[k]);
        if !(times_ok && heap_ok) {
            return None;
        }
        let heap = BinaryHeap::from(events);
        Some(Self { heap })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pops_earliest_first_before_the_end_and_keeps_the_kind() {
        let mut q = EventQueue::default();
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

    #[test]
    fn a_heap_rebuilt_from_its_array_pops_the_same_events_ties_included() {
        let mut q = EventQueue::default();
        for k in 0..200u32 {
            // Many equal times: their order is the heap's, which must survive.
            let t = ((k * 37) % 11) as f64 * 0.25;
            q.push(Event::collision(t, k, k + 1, k, 0));
        }
        for _ in 0..50 {
            q.pop_before(f64::INFINITY);
        }
        let v = q.to_vec();
        let mut r = EventQueue::from_vec(v.clone()).unwrap();
        assert!(r.to_vec().iter().zip(&v).all(|(a, b)| a.disk == b.disk));
        while let Some(a) = q.pop_before(f64::INFINITY) {
            let b = r.pop_before(f64::INFINITY).unwrap();
            assert_eq!((a.time, a.disk, a.stamp), (b.time, b.disk, b.stamp));
        }
        assert!(r.pop_before(f64::INFINITY).is_none());
        // Not a heap: refused.
        let mut bad = v;
        bad[0].time = 1e9;
        assert!(EventQueue::from_vec(bad).is_none());
    }
}
