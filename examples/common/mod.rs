//! What the digest examples share: a hash of a run's final state and of what it measured.
use granshear::state::DiskState;
use std::hash::{Hash, Hasher};

/// The digest of the state `s` (positions, velocities, spins), the `Debug` forms of the sums
/// in `sums` and the counters.
pub fn digest(s: &DiskState, sums: &[String], counters: (u64, u64, u64)) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for v in [&s.x, &s.y, &s.u, &s.v, &s.w] {
        for x in v.iter() {
            x.to_bits().hash(&mut h);
        }
    }
    for sum in sums {
        sum.hash(&mut h);
    }
    counters.hash(&mut h);
    h.finish()
}
