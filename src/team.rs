//! A team of the pool's threads for the short parallel passes of an overlap run (issue 15).
//!
//! A pass of a step over 1e4 disks lasts 10-30 microseconds, and a fork-join of rayon's costs
//! several of them on our 2-core machines (its splits, steals and yields). So for the length
//! of a run (`with_team`) the pool's other threads stay in a loop that spins on a job slot,
//! and `for_each` inside it hands a pass's items out without a fork-join: member m takes
//! items from the front of the m-th of equal segments, and a member done with its own takes
//! from the back of another's. The segments keep each member on the same disks from pass to
//! pass (they stay in its cache); taking from the back evens out members that run slower.
//!
//! Which member runs an item never changes what it computes: callers keep one result per item
//! and merge them in a fixed order, so the bits do not depend on the thread count.

use std::cell::{Cell, UnsafeCell};
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

/// Disks per item of a pass over every disk whose result does not depend on the cut.
pub const DISKS_PER_ITEM: usize = 4096;

/// A pass of more items than this runs without the team (a segment's bounds take 16 bits).
const MAX_ITEMS: usize = u16::MAX as usize;
/// Spins without a job before a helper also yields its CPU at each spin.
const SPINS_BEFORE_YIELD: u32 = 1 << 14;

/// What this thread is to a team.
#[derive(Clone, Copy)]
enum Role {
    None,
    /// `with_team` runs on it: its passes go to this team.
    Calls(*const Team),
    /// It helps a team: a pass within an item runs in order.
    Helps,
}

thread_local! {
    static ROLE: Cell<Role> = const { Cell::new(Role::None) };
}

/// Whether this thread calls or helps a team.
fn active() -> bool {
    !matches!(ROLE.with(Cell::get), Role::None)
}

/// Run `f` on this thread with the pool's other threads as its team, when the pool has more
/// than one thread and `parallel` (else `f` alone). A team has at most one member a core: a
/// member that waits for its core would hold up every pass that gave it an item.
pub fn with_team<R>(parallel: bool, f: impl FnOnce() -> R) -> R {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let members = rayon::current_num_threads().min(cores);
    let Some(main) = rayon::current_thread_index() else {
        return f();
    };
    if !parallel || members < 2 || active() {
        return f();
    }
    let team = Team::new(members);
    rayon::in_place_scope(|s| {
        for m in 1..members {
            let team = &team;
            // On this thread (rayon may run a job of the scope here while it waits) a helper
            // would never return: its segments are taken by the others instead.
            s.spawn(move |_| {
                if rayon::current_thread_index() != Some(main) {
                    ROLE.with(|r| r.set(Role::Helps));
                    team.help(m);
                    ROLE.with(|r| r.set(Role::None));
                }
            });
        }
        ROLE.with(|r| r.set(Role::Calls(&team)));
        let out = catch_unwind(AssertUnwindSafe(f));
        ROLE.with(|r| r.set(Role::None));
        team.stop.store(true, Ordering::Release);
        out.unwrap_or_else(|p| resume_unwind(p))
    })
}

/// `f(k, &mut items[k])` for every k: if `parallel`, on the team this thread calls (in order
/// within an item of its, or on a helper), else on rayon's pool of more than one thread;
/// else in order.
pub fn for_each<T: Send, F: Fn(usize, &mut T) + Sync>(parallel: bool, items: &mut [T], f: F) {
    let role = ROLE.with(Cell::get);
    if let (true, Role::Calls(team)) = (parallel, role) {
        // SAFETY: the team lives until `with_team` returns, which resets the role first.
        let team = unsafe { &*team };
        if items.len() > 1 && items.len() <= MAX_ITEMS && !team.busy.get() {
            return team.run(items, &f);
        }
    }
    if parallel && matches!(role, Role::None) && rayon::current_num_threads() > 1 {
        use rayon::prelude::*;
        items.par_iter_mut().enumerate().for_each(|(k, t)| f(k, t));
    } else {
        items.iter_mut().enumerate().for_each(|(k, t)| f(k, t));
    }
}

/// `f(first, chunk)` for the consecutive chunks of `DISKS_PER_ITEM` elements of `v`, `first`
/// the index of a chunk's first element: `for_each` over the chunks.
pub fn for_chunks<T: Send, F: Fn(usize, &mut [T]) + Sync>(parallel: bool, v: &mut [T], f: F) {
    let mut chunks: Vec<&mut [T]> = v.chunks_mut(DISKS_PER_ITEM).collect();
    for_each(parallel, &mut chunks, |k, chunk| {
        f(k * DISKS_PER_ITEM, chunk)
    });
}

/// On its own cache line: the members write their segments and the count all the time.
#[repr(align(128))]
struct Padded<T>(T);

/// The pass being handed out: its items and what to do with one.
struct Job {
    data: *const (),
    run: unsafe fn(*const (), usize),
}

struct Team {
    /// Per member, its segment of the present job: (job number: 32 bits, next: 16, end: 16).
    segments: Vec<Padded<AtomicU64>>,
    /// Items of the present job done.
    done: Padded<AtomicUsize>,
    /// Written by the calling thread only, while no member can take an item (see `run`).
    job: UnsafeCell<Job>,
    /// The calling thread's alone: the present job's number, and whether it is being handed
    /// out.
    number: Cell<u32>,
    busy: Cell<bool>,
    stop: AtomicBool,
    panicked: AtomicBool,
}

// SAFETY: `job` is written only between jobs (`run`), read only by a member holding an item;
// `number` and `busy` are the calling thread's alone.
unsafe impl Sync for Team {}

fn pack(number: u32, next: usize, end: usize) -> u64 {
    ((number as u64) << 32) | ((next as u64) << 16) | end as u64
}

fn unpack(s: u64) -> (u32, usize, usize) {
    (
        (s >> 32) as u32,
        ((s >> 16) & 0xFFFF) as usize,
        (s & 0xFFFF) as usize,
    )
}

impl Team {
    fn new(members: usize) -> Self {
        Self {
            segments: (0..members).map(|_| Padded(AtomicU64::new(0))).collect(),
            done: Padded(AtomicUsize::new(0)),
            job: UnsafeCell::new(Job {
                data: std::ptr::null(),
                run: |_, _| {},
            }),
            number: Cell::new(0),
            busy: Cell::new(false),
            stop: AtomicBool::new(false),
            panicked: AtomicBool::new(false),
        }
    }

    /// Hand out `items` and take part; return when every item is done.
    fn run<T, F: Fn(usize, &mut T) + Sync>(&self, items: &mut [T], f: &F) {
        /// # Safety
        /// `data` points to the (items, f) of a `run` that has not returned, and item `k`
        /// is below its length and held by this caller alone.
        unsafe fn one<T, F: Fn(usize, &mut T)>(data: *const (), k: usize) {
            let (items, f) = unsafe { &*(data as *const (*mut T, &F)) };
            f(k, unsafe { &mut *items.add(k) });
        }
        let n = items.len();
        let ctx = (items.as_mut_ptr(), f);
        // Job numbers start at 1: a helper that has seen none waits for number != 0.
        let number = match self.number.get().wrapping_add(1) {
            0 => 1,
            k => k,
        };
        self.number.set(number);
        // SAFETY: every item of the last job is done (below), so no member reads the slot.
        unsafe {
            *self.job.get() = Job {
                data: &ctx as *const _ as *const (),
                run: one::<T, F>,
            };
        }
        self.done.0.store(0, Ordering::Relaxed);
        let k = self.segments.len();
        for (m, seg) in self.segments.iter().enumerate() {
            seg.0
                .store(pack(number, m * n / k, (m + 1) * n / k), Ordering::Release);
        }
        self.busy.set(true);
        self.work(0, number);
        while self.done.0.load(Ordering::Acquire) < n {
            std::hint::spin_loop();
        }
        self.busy.set(false);
        if self.panicked.swap(false, Ordering::Relaxed) {
            panic!("an item of a parallel pass panicked on another thread");
        }
    }

    /// Take an item of job `number` from segment `m`: its first left (`front`) or its last.
    fn take(&self, m: usize, number: u32, front: bool) -> Option<usize> {
        let seg = &self.segments[m].0;
        let mut s = seg.load(Ordering::Acquire);
        loop {
            let (k, next, end) = unpack(s);
            if k != number || next >= end {
                return None;
            }
            let (taken, item) = if front {
                (pack(k, next + 1, end), next)
            } else {
                (pack(k, next, end - 1), end - 1)
            };
            match seg.compare_exchange_weak(s, taken, Ordering::AcqRel, Ordering::Acquire) {
                Ok(_) => return Some(item),
                Err(now) => s = now,
            }
        }
    }

    /// As member `m`, do items of job `number` until none is left: its own segment from the
    /// front, then the others' from the back.
    fn work(&self, m: usize, number: u32) {
        let members = self.segments.len();
        for step in 0..members {
            let seg = (m + step) % members;
            while let Some(item) = self.take(seg, number, step == 0) {
                // SAFETY: an item of job `number` is held, so its `run` has not returned and
                // the slot is its job (written before the segments were published).
                let done = catch_unwind(AssertUnwindSafe(|| unsafe {
                    let job = &*self.job.get();
                    (job.run)(job.data, item)
                }));
                if done.is_err() {
                    self.panicked.store(true, Ordering::Relaxed);
                }
                self.done.0.fetch_add(1, Ordering::Release);
            }
        }
    }

    /// A helper's loop: each new job's items as member `m`, until the run ends.
    fn help(&self, m: usize) {
        let mut seen = 0;
        let mut idle = 0u32;
        loop {
            let (number, _, _) = unpack(self.segments[m].0.load(Ordering::Acquire));
            if number != seen {
                self.work(m, number);
                seen = number;
                idle = 0;
            } else if self.stop.load(Ordering::Acquire) {
                return;
            } else if idle < SPINS_BEFORE_YIELD {
                idle += 1;
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pool(n: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    }

    #[test]
    fn every_item_once_in_any_pass_on_any_team() {
        for threads in 1..=3 {
            pool(threads).install(|| {
                with_team(true, || {
                    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
                    assert_eq!(active(), threads.min(cores) > 1);
                    for n in [0, 1, 2, 3, 7, 64, 1000] {
                        for round in 0..20u64 {
                            let mut items: Vec<(usize, u64)> = vec![(usize::MAX, 0); n];
                            for_each(true, &mut items, |k, it| {
                                it.0 = k;
                                it.1 += round + 1;
                            });
                            let want: Vec<(usize, u64)> = (0..n).map(|k| (k, round + 1)).collect();
                            assert_eq!(items, want, "{threads} threads, {n} items");
                        }
                    }
                });
                assert!(!active());
            });
        }
    }

    #[test]
    fn a_pass_within_an_item_runs_in_order_on_its_thread() {
        pool(2).install(|| {
            with_team(true, || {
                let mut outer = vec![vec![0usize; 50]; 8];
                for_each(true, &mut outer, |k, inner| {
                    for_each(true, inner, |j, x| *x = 100 * k + j);
                });
                for (k, inner) in outer.iter().enumerate() {
                    assert!(inner.iter().enumerate().all(|(j, &x)| x == 100 * k + j));
                }
            })
        });
    }

    #[test]
    fn a_panic_in_an_item_reaches_the_caller_after_the_pass() {
        let caught = pool(2).install(|| {
            catch_unwind(AssertUnwindSafe(|| {
                with_team(true, || {
                    let mut items = vec![0u32; 100];
                    for_each(true, &mut items, |k, it| {
                        assert!(k != 77, "item 77");
                        *it = 1;
                    });
                })
            }))
        });
        assert!(caught.is_err());
        // The pool is still usable, and no team is left active.
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        pool(2).install(|| with_team(true, || assert_eq!(active(), cores > 1)));
        assert!(!active());
    }

    #[test]
    fn segments_pack_and_unpack() {
        for (k, next, end) in [(0, 0, 0), (1, 2, 3), (u32::MAX, MAX_ITEMS, MAX_ITEMS)] {
            assert_eq!(unpack(pack(k, next, end)), (k, next, end));
        }
    }
}
