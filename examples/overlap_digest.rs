//! Digests of overlap-method runs, to check that a change to the strategy keeps its results
//! bit for bit: `cargo run --release --example overlap_digest` before and after, and compare.
//! Nine scenes (classic and contact-time rules; dense, dilute, rough, two sizes, with the
//! profile and impacts measured, a large fixed step, a cell on the parallel paths), 100
//! collisions per disk each, on the pool's threads (`RAYON_NUM_THREADS`); a digest covers the
//! final state, the batch sums, the observers' sums and the counters.
mod common;

use granshear::engine::overlap::controller::DtController;
use granshear::observe::ObserveSpec;
use granshear::physics::laws::ContactLaw;
use granshear::{Correction, Params, Simulation};

fn digest<L: ContactLaw>(sim: &mut Simulation<L>) -> u64 {
    let sums = [
        format!("{:?}", sim.take_batch()),
        format!("{:?}", sim.observers().sums()),
    ];
    let counters = (sim.steps(), sim.total_collisions(), sim.rebuilds());
    common::digest(&sim.wrapped_state(), &sums, counters)
}

fn run<L: ContactLaw>(name: &str, mut sim: Simulation<L>) {
    if name == "profile" {
        let spec = ObserveSpec {
            spectrum: None,
            impacts: true,
            profile_strips: Some(7),
        };
        sim.observe(&spec).unwrap();
    }
    if name == "bigstep" {
        sim.set_controller(DtController::fixed(0.05));
    }
    let n = sim.state.len() as u64;
    sim.run_collisions(100 * n, u64::MAX).unwrap();
    println!("{name}: {:016x}", digest(&mut sim));
}

fn main() {
    let scenes: Vec<(&str, f64, f64, f64, Correction)> = vec![
        ("classic", 0.5, 0.7, 20.82, Correction::Classic),
        ("corrected", 0.5, 0.7, 20.82, Correction::ContactTime),
        ("dense", 0.6, 0.2, 20.82, Correction::ContactTime),
        ("dilute", 0.1, 0.9, 41.63, Correction::ContactTime),
        ("rough", 0.3, 0.7, 20.82, Correction::ContactTime),
        ("sizes", 0.5, 0.6, 20.82, Correction::ContactTime),
        ("profile", 0.5, 0.7, 20.82, Correction::ContactTime),
        ("bigstep", 0.5, 0.7, 20.82, Correction::ContactTime),
        ("parallel", 0.3, 0.5, 180.0, Correction::ContactTime),
    ];
    for (name, nu, e, l, correction) in scenes {
        let mut p = Params::new(nu, e, l);
        p.correction = correction;
        if name == "sizes" {
            p.sizes = granshear::params::Sizes::Bidisperse {
                ratio: 1.4,
                fraction: 0.5,
            };
        }
        if name == "rough" {
            run(name, Simulation::new_rough(p, 0.3, 0.2).unwrap());
        } else {
            run(name, Simulation::new(p).unwrap());
        }
    }
}
