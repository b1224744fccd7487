//! Criterion benches of the overlap step: `cargo bench --bench step -- --sample-size 10`.
//! Throughput is per disk, so "elements/s" reads as disk-steps per second.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use granshear::{Params, Simulation};

fn bench_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("overlap_step");
    for &(nu, l) in &[(0.3, 41.63), (0.3, 166.53), (0.1, 166.53), (0.6, 166.53)] {
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut sim = Simulation::new(Params::new(nu, 0.5, l)).unwrap();
            pool.install(|| sim.run_steps(2000)).unwrap(); // leave the initial transient
            group.throughput(Throughput::Elements(sim.state.len() as u64));
            let id = BenchmarkId::new(format!("nu{nu}_L{l}"), format!("{threads}t"));
            group.bench_function(id, |b| b.iter(|| pool.install(|| sim.step()).unwrap()));
        }
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench_step
}
criterion_main!(benches);
