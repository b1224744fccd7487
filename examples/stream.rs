//! The memory bandwidth this machine sustains, for the roofline of docs/performance.md:
//! `cargo run --release --example stream -- [MEGA_ELEMENTS=32]`. The STREAM triad
//! a = b + s c over three arrays of f64 far larger than the caches, best of 10, on one thread
//! and on every thread of rayon's pool; bytes counted as STREAM does (24 a element: two reads,
//! one write; the write-allocate read of a is not counted).
use rayon::prelude::*;
use std::time::Instant;

fn best_of(runs: usize, mut f: impl FnMut()) -> f64 {
    (0..runs)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let mega: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(32);
    let n = mega << 20;
    let (mut a, b, c) = (vec![0.0f64; n], vec![1.0f64; n], vec![2.0f64; n]);
    let s = 3.0;
    let bytes = 24.0 * n as f64;
    let one = best_of(10, || {
        for ((x, y), z) in a.iter_mut().zip(&b).zip(&c) {
            *x = y + s * z;
        }
        std::hint::black_box(&a);
    });
    let threads = rayon::current_num_threads();
    let chunk = n.div_ceil(threads * 8).max(1 << 16);
    let all = best_of(10, || {
        a.par_chunks_mut(chunk)
            .zip(b.par_chunks(chunk))
            .zip(c.par_chunks(chunk))
            .for_each(|((x, y), z)| {
                for ((x, y), z) in x.iter_mut().zip(y).zip(z) {
                    *x = y + s * z;
                }
            });
        std::hint::black_box(&a);
    });
    assert!(a.iter().all(|&x| x == 7.0));
    println!(
        "triad over 3 x {} MB: {:.1} GB/s on 1 thread, {:.1} GB/s on {threads} threads",
        (n * 8) >> 20,
        bytes / one / 1e9,
        bytes / all / 1e9
    );
}
