//! granshear: rapid granular shear flows of inelastic disks in a sliding periodic cell.
//!
//! Layers, one way: the foundation (`params`, `state`, `init`, `error`) -> `geometry` (the
//! sliding cell and the pair search, no time) -> `physics` (contact laws, batch sums) and
//! `observe` (measurements) -> `engine` (one folder per strategy: the order of the stages).
//! `python` is the binding: conversions only. `team` (beside the foundation) runs the parallel
//! passes of a run on the pool's threads.

use std::sync::atomic::{AtomicUsize, Ordering};

/// Fewer disks than this are stepped on the calling thread only, by default: below it a second
/// thread gains nothing (the passes of a step are too short). Measured with
/// `examples/profile_step.rs` on 2 cores (docs/performance.md), the passes on the run's team
/// (`team`): two threads over one 0.7-1.25 at J = 2,000 (noisy), 1.1-1.4 at 3,000, 1.3-1.4
/// at 4,000, 1.6 at 6,000. Results do not depend on it: every pass gives the same bits
/// serially or in parallel.
pub const PARALLEL_MIN_DISKS: usize = 4096;

static PARALLEL_FROM: AtomicUsize = AtomicUsize::new(PARALLEL_MIN_DISKS);

/// The number of disks from which on the passes of a step run in parallel (never on a pool of
/// one thread, where the parallel paths would only add their overhead): on the run's team of
/// threads (`team`), which every parallel pass goes through.
#[inline]
pub fn parallel_min_disks() -> usize {
    if rayon::current_num_threads() > 1 {
        parallel_threshold()
    } else {
        usize::MAX
    }
}

/// The number of disks from which on the passes run in parallel on a pool of several threads.
#[inline]
pub fn parallel_threshold() -> usize {
    PARALLEL_FROM.load(Ordering::Relaxed)
}

/// Set the number of disks from which on the passes run in parallel, for every simulation of
/// the process (tests use 0 to force the parallel paths on small scenes); returns the old one.
pub fn set_parallel_min_disks(n: usize) -> usize {
    PARALLEL_FROM.swap(n, Ordering::Relaxed)
}

pub mod engine;
pub mod error;
pub mod geometry;
pub mod init;
pub mod observe;
pub mod params;
pub mod physics;
pub mod scene;
pub mod state;
mod team;

#[cfg(feature = "python")]
mod python;

pub use engine::overlap::Simulation;
pub use error::{Error, Result};
pub use params::{Correction, OverlapRule, Params};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_one_thread_pool_takes_the_serial_paths() {
        let pool = |n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
        };
        assert_eq!(pool(1).install(parallel_min_disks), usize::MAX);
        let from = PARALLEL_FROM.load(Ordering::Relaxed);
        assert_eq!(pool(2).install(parallel_min_disks), from);
    }
}
