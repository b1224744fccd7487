//! The determinism contract: the same scene and seed give bitwise-identical states for any
//! rayon pool size (24,000 disks: large enough to take the parallel paths).

use granshear::physics::laws::ContactLaw;
use granshear::{Params, Simulation};

type Outcome = (
    Vec<f64>,
    Vec<f64>,
    Vec<f64>,
    Vec<f64>,
    Vec<f64>,
    u64,
    Option<Vec<u64>>,
);

fn run<L: ContactLaw>(threads: usize, mut sim: Simulation<L>, steps: u64) -> Outcome {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    sim.observe(&granshear::observe::ObserveSpec {
        impacts: true,
        ..Default::default()
    })
    .unwrap();
    pool.install(|| sim.run_steps(steps)).unwrap();
    let impacts = sim.observers().take_impacts().map(|h| h.counts);
    let s = sim.state.clone();
    (s.x, s.y, s.u, s.v, s.w, sim.total_collisions(), impacts)
}

fn scene(seed: u64) -> Params {
    let mut p = Params::new(0.3, 0.5, 250.0);
    p.seed = seed;
    p
}

#[test]
fn one_two_and_three_threads_give_the_same_bits() {
    let a = run(1, Simulation::new(scene(9)).unwrap(), 150);
    assert!(a.5 > 0);
    for threads in [2, 3] {
        assert!(a == run(threads, Simulation::new(scene(9)).unwrap(), 150));
    }
}

#[test]
fn the_contact_time_correction_gives_the_same_bits_on_two_threads() {
    let mut p = scene(6);
    p.correction = granshear::Correction::ContactTime;
    let a = run(1, Simulation::new(p.clone()).unwrap(), 100);
    assert!(a.5 > 0);
    assert!(a == run(2, Simulation::new(p).unwrap(), 100));
}

#[test]
fn rough_and_soft_disks_give_the_same_bits_on_two_threads() {
    let rough = |t| run(t, Simulation::new_rough(scene(4), 0.5, 0.3).unwrap(), 100);
    let a = rough(1);
    assert!(a.5 > 0 && a.4.iter().any(|&w| w != 0.0));
    assert!(a == rough(2));
    let soft = |t| run(t, Simulation::new_soft(scene(5), 0.05, 50.0).unwrap(), 100);
    let b = soft(1);
    assert!(b.5 > 0);
    assert!(b == soft(2));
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
