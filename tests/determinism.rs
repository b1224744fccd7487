//! The determinism contract: the same scene and seed give bitwise-identical states for any
//! rayon pool size (large enough to take the parallel paths).

use granshear::{Params, Simulation};

fn run(threads: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, u64) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let mut p = Params::new(0.3, 0.5, 180.0);
    p.seed = seed;
    let mut sim = Simulation::new(p).unwrap();
    pool.install(|| sim.run_steps(100)).unwrap();
    let s = sim.state.clone();
    (s.x, s.y, s.u, s.v, sim.total_collisions())
}

#[test]
fn one_and_two_threads_give_the_same_bits() {
    let a = run(1, 9);
    let b = run(2, 9);
    assert!(a.4 > 0);
    assert_eq!(a, b);
}

#[test]
fn peculiar_momentum_is_conserved_over_a_long_run() {
    let mut sim = Simulation::new(Params::new(0.5, 0.3, 12.0)).unwrap();
    let scale: f64 = sim.state.v.iter().map(|v| v.abs()).sum();
    sim.run_steps(20_000).unwrap();
    let p = sim.peculiar_momentum();
    assert!(
        p[0].abs() < 1e-12 * scale * 100.0 && p[1].abs() < 1e-12 * scale * 100.0,
        "{p:?}"
    );
    assert!(sim.total_collisions() > 10_000);
}
