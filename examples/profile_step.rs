//! Step a scene for profiling: `cargo run --release --example profile_step -- NU L STEPS`.
use granshear::{Params, Simulation};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let nu = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(0.3);
    let l = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(166.53);
    let steps = a.get(3).and_then(|s| s.parse().ok()).unwrap_or(2000);
    let mut sim = Simulation::new(Params::new(nu, 0.5, l)).expect("valid scene");
    sim.run_steps(steps).expect("finite state");
    let t = std::time::Instant::now();
    sim.run_steps(steps).expect("finite state");
    let w = t.elapsed().as_secs_f64();
    println!(
        "J = {}, {:.1} M disk-steps/s, {} rebuilds in {} steps",
        sim.state.len(),
        (steps * sim.state.len() as u64) as f64 / w / 1e6,
        sim.rebuilds(),
        sim.steps()
    );
}
