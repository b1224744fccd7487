//! Digests of event-driven runs, to check that a change to the strategy keeps its results
//! bit for bit: `cargo run --release --example event_digest` before and after, and compare.
//! Eight scenes (smooth, dense with the TC rule firing, dilute, without shear, rough, with the
//! profile and impacts measured, a larger cell, two sizes), 200 collisions per disk each; a
//! digest covers the final state, the batch sums, the profile and the counters.
mod common;

use granshear::engine::event::EventSimulation;
use granshear::observe::ObserveSpec;
use granshear::Params;

fn digest(sim: &mut EventSimulation) -> u64 {
    let sums = [
        format!("{:?}", sim.take_batch()),
        format!("{:?}", sim.take_profile()),
    ];
    let counters = (sim.steps(), sim.total_collisions(), sim.tc_fired());
    common::digest(&sim.wrapped_state(), &sums, counters)
}

fn main() {
    let scenes: Vec<(&str, f64, f64, f64, f64)> = vec![
        ("plain", 0.3, 0.5, 20.82, 1.0),
        ("dense", 0.6, 0.2, 20.82, 1.0),
        ("dilute", 0.1, 0.9, 41.63, 1.0),
        ("noshear", 0.4, 1.0, 15.0, 0.0),
        ("rough", 0.3, 0.7, 20.82, 1.0),
        ("profile", 0.5, 0.7, 20.82, 1.0),
        ("big", 0.3, 0.5, 100.0, 1.0),
        ("sizes", 0.5, 0.6, 20.82, 1.0),
    ];
    for (name, nu, e, l, g) in scenes {
        let mut p = Params::new(nu, e, l);
        p.shear_rate = g;
        if name == "sizes" {
            p.sizes = granshear::params::Sizes::Bidisperse {
                ratio: 1.4,
                fraction: 0.5,
            };
        }
        let mut sim = if name == "rough" {
            EventSimulation::new_rough(p, None, 0.3, 0.2).unwrap()
        } else {
            EventSimulation::new(p, None).unwrap()
        };
        if name == "profile" {
            sim.observe(&ObserveSpec {
                spectrum: None,
                impacts: true,
                profile_strips: Some(7),
            })
            .unwrap();
        }
        let n = sim.n_disks() as u64;
        sim.run_collisions(200 * n, u64::MAX).unwrap();
        println!("{name}: {:016x}", digest(&mut sim));
    }
}
