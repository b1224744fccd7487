//! Criterion benches of the overlap method, sized for a 2-core machine:
//! `cargo bench --bench step` (all), or e.g. `cargo bench --bench step -- overlap_step/nu0.3`.
//! Throughput is per disk, so "elements/s" reads as disk-steps (or disks) per second.
//!
//! - `overlap_step`: one whole step at J = 1e3 .. 1e6 disks, nu = 0.1, 0.3, 0.6, 1 and 2 threads;
//! - `contact_search`: one rebuild of the neighbour list (wrap, sort into cells, pair search);
//! - `impulse_pass`: the contacts of one step applied (detection excluded);
//! - `spectrum`: one snapshot of the concentration field and its FFT at N = 128, 512, 2048.
//!
//! Each scene is first stepped 2e8 / J steps (at least 200) from its initial state.

use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion, Throughput};
use granshear::engine::overlap::neighbours::NeighbourList;
use granshear::engine::overlap::resolve::{resolve, Instants};
use granshear::engine::overlap::skin;
use granshear::geometry::boundary::LeesEdwards;
use granshear::observe::spectrum::{ConcentrationSpectrum, SpectrumConfig};
use granshear::physics::laws::Smooth;
use granshear::state::DiskState;
use granshear::{Params, Simulation};
use std::time::{Duration, Instant};

const DISKS: [u64; 4] = [1_000, 10_000, 100_000, 1_000_000];

/// The side of a cell holding about `j` disks at area fraction `nu`.
fn side(nu: f64, j: u64) -> f64 {
    (j as f64 * std::f64::consts::FRAC_PI_4 / nu).sqrt()
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
}

/// A scene past its first steps (on `pool`, as the Python binding runs it).
fn warmed(nu: f64, j: u64, pool: &rayon::ThreadPool) -> Simulation {
    let mut sim = Simulation::new(Params::new(nu, 0.5, side(nu, j))).expect("a valid scene");
    let steps = (200_000_000 / j).max(200);
    pool.install(|| sim.run_steps(steps))
        .expect("a finite state");
    sim
}

/// A copy of a scene's disks and cell with a new (stale) neighbour list for them.
fn fresh_list(sim: &Simulation) -> (DiskState, LeesEdwards, Vec<u32>, NeighbourList) {
    let (state, le) = (sim.state.clone(), sim.cell.clone());
    let n = state.len();
    let list = NeighbourList::new(n, 1.0, skin(0.3, le.box_length, 1.0), le.offset);
    (state, le, (0..n as u32).collect(), list)
}

fn bench_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("overlap_step");
    let pools = [pool(1), pool(2)];
    for nu in [0.1, 0.3, 0.6] {
        for j in DISKS {
            let mut sim = warmed(nu, j, &pools[1]);
            group.throughput(Throughput::Elements(sim.state.len() as u64));
            for (threads, pool) in [1, 2].into_iter().zip(&pools) {
                let id = BenchmarkId::new(format!("nu{nu}/{threads}t"), j);
                // The steps run inside the pool, as the binding runs them (entering the pool
                // costs microseconds, a whole step at J = 1e3).
                group.bench_function(id, |b| {
                    b.iter_custom(|iters| {
                        pool.install(|| {
                            let t = Instant::now();
                            sim.run_steps(iters).expect("a finite state");
                            t.elapsed()
                        })
                    })
                });
            }
        }
    }
    group.finish();
}

fn bench_search(c: &mut Criterion) {
    let mut group = c.benchmark_group("contact_search");
    let pool = pool(1);
    for j in DISKS {
        let (mut state, mut le, mut ids, mut list) = fresh_list(&warmed(0.3, j, &pool));
        group.throughput(Throughput::Elements(state.len() as u64));
        group.bench_function(BenchmarkId::new("nu0.3/1t", j), |b| {
            b.iter(|| list.rebuild(&mut state, &mut ids, &mut le))
        });
    }
    group.finish();
}

fn bench_impulses(c: &mut Criterion) {
    let mut group = c.benchmark_group("impulse_pass");
    let pool = pool(1);
    for j in DISKS {
        let sim = warmed(0.3, j, &pool);
        let (mut state, mut le, mut ids, mut list) = fresh_list(&sim);
        let n = state.len();
        list.rebuild(&mut state, &mut ids, &mut le);
        // One step's flight, then the contacts it makes.
        let dt = sim.dt();
        for k in 0..n {
            state.x[k] += dt * state.u[k];
            state.y[k] += dt * state.v[k];
        }
        le.advance(dt);
        list.advance(&le, dt, false);
        list.find_contacts::<true>(&state, &le, dt);
        let law = Smooth::new(0.5);
        group.throughput(Throughput::Elements(n as u64));
        // The classic rule, and the contact-time correction side by side.
        for (name, corrected) in [("nu0.3/1t", false), ("nu0.3/1t/contact_time", true)] {
            group.bench_function(BenchmarkId::new(name, j), |b| {
                b.iter_batched_ref(
                    || (state.clone(), vec![f64::NEG_INFINITY; n]),
                    |(s, last)| {
                        let instants = corrected.then_some(Instants {
                            last,
                            start: 0.0,
                            strips: None,
                        });
                        resolve(&law, &list, s, &le, dt, false, instants, 1.0)
                    },
                    BatchSize::LargeInput,
                )
            });
        }
    }
    group.finish();
}

fn bench_spectrum(c: &mut Criterion) {
    let mut group = c.benchmark_group("spectrum");
    let pool = pool(1);
    for grid in [128usize, 512, 2048] {
        // A cell with 1.5 grid cells per d, as the default grid is chosen.
        let j = ((grid as f64 / 1.5).powi(2) * 0.3 / std::f64::consts::FRAC_PI_4) as u64;
        let sim = warmed(0.3, j, &pool);
        let l = sim.cell.box_length;
        let (x, y): (Vec<f64>, Vec<f64>) = {
            let le = LeesEdwards::new(l, 1.0);
            let mut s = sim.state.clone();
            granshear::geometry::boundary::wrap_state(&le, &mut s).expect("a finite state");
            (s.x, s.y)
        };
        let mut spectrum =
            ConcentrationSpectrum::new(SpectrumConfig::new(grid), l).expect("a valid grid");
        group.throughput(Throughput::Elements(x.len() as u64));
        group.bench_function(BenchmarkId::new("snapshot", grid), |b| {
            b.iter(|| spectrum.add_snapshot(&x, &y, &[]))
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = bench_step, bench_search, bench_impulses, bench_spectrum
}
criterion_main!(benches);
