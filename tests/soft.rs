//! Soft disks: a two-disk contact, of equal or unequal disks, gives the restitution and
//! duration the spring-dashpot was built for.

use granshear::engine::overlap::controller::DtController;
use granshear::params::Sizes;
use granshear::physics::laws::SpringDashpot;
use granshear::state::DiskState;
use granshear::{Params, Simulation};

/// A head-on contact of disks of diameters `d` (empty: both 1) approaching at unit speed:
/// (restitution, contact duration, momentum after minus before).
fn head_on(e: f64, contact_time: f64, steps: f64, d: &[f64]) -> (f64, f64, f64) {
    let mut p = Params::new(0.02, e, 10.0);
    p.shear_rate = 0.0;
    let law = SpringDashpot::new(e, contact_time, steps);
    let sigma = if d.is_empty() {
        1.0
    } else {
        0.5 * (d[0] + d[1])
    };
    let mut state = DiskState::new(
        vec![4.0, 4.02 + sigma],
        vec![5.0, 5.0],
        vec![0.5, -0.5],
        vec![0.0, 0.0],
    );
    state.d = d.to_vec();
    let momentum = |s: &DiskState| s.mass(0) * s.u[0] + s.mass(1) * s.u[1];
    let before = momentum(&state);
    let mut sim = Simulation::with_state(p, law, state, 0.0).unwrap();
    sim.set_controller(DtController::fixed(law.dt));
    let (mut t_in, mut t_out) = (None, None);
    for _ in 0..100_000 {
        sim.step().unwrap();
        let s = sim.wrapped_state();
        let gap = (s.x[1] - s.x[0]).abs() - sigma;
        if gap < 0.0 && t_in.is_none() {
            t_in = Some(sim.time());
        }
        if gap >= 0.0 && t_in.is_some() {
            t_out = Some(sim.time());
            break;
        }
    }
    let s = sim.wrapped_state();
    (
        (s.u[0] - s.u[1]) / -1.0,
        t_out.unwrap() - t_in.unwrap(),
        momentum(&s) - before,
    )
}

#[test]
fn spring_dashpot_contact_has_its_restitution_and_duration() {
    for &e in &[0.2, 0.5, 0.9, 1.0] {
        let (e_out, duration, _) = head_on(e, 0.05, 200.0, &[]);
        assert!((e_out - e).abs() < 0.01 * e.max(0.2), "e {e}: got {e_out}");
        assert!(
            (duration / 0.05 - 1.0).abs() < 0.02,
            "e {e}: contact lasted {duration}"
        );
    }
}

#[test]
fn unequal_soft_disks_keep_restitution_duration_and_momentum() {
    for d in [[1.0, 1.6], [2.0, 1.0], [1.0, 3.0]] {
        for &e in &[0.2, 0.5, 0.9, 1.0] {
            let (e_out, duration, dp) = head_on(e, 0.05, 200.0, &d);
            assert!(
                (e_out - e).abs() < 0.01 * e.max(0.2),
                "{d:?}, e {e}: {e_out}"
            );
            assert!(
                (duration / 0.05 - 1.0).abs() < 0.02,
                "{d:?}, e {e}: contact lasted {duration}"
            );
            assert!(dp.abs() < 1e-12, "{d:?}, e {e}: momentum changed by {dp}");
        }
    }
    // Diameters (1, 1) take the mass-scaled path and give the equal-disk result to rounding.
    let (a, b) = (
        head_on(0.5, 0.05, 200.0, &[]),
        head_on(0.5, 0.05, 200.0, &[1.0, 1.0]),
    );
    assert!((a.0 - b.0).abs() < 1e-12 && a.1 == b.1, "{a:?} vs {b:?}");
}

#[test]
fn sized_soft_scene_runs_finite() {
    let mut p = Params::new(0.4, 0.7, 15.0);
    p.sizes = Sizes::Bidisperse {
        ratio: 1.4,
        fraction: 0.5,
    };
    let mut sim = Simulation::new_soft(p, 0.05, 50.0).unwrap();
    sim.run_steps(20_000).unwrap();
    let s = sim.wrapped_state();
    assert!(s.d.contains(&1.4));
    assert!([&s.x, &s.y, &s.u, &s.v]
        .iter()
        .all(|v| v.iter().all(|c| c.is_finite())));
    let p = sim.peculiar_momentum();
    assert!(p[0].abs() < 1e-10 && p[1].abs() < 1e-10, "{p:?}");
    assert!(sim.total_collisions() > 100);
    let b = sim.batch();
    assert!(b.collisions.overlap_max < 0.1 && b.kinetic.iter().all(|k| k.is_finite()));
}

#[test]
fn soft_run_conserves_peculiar_momentum() {
    let mut sim = Simulation::new_soft(Params::new(0.4, 0.7, 15.0), 0.05, 50.0).unwrap();
    sim.run_steps(20_000).unwrap();
    let p = sim.peculiar_momentum();
    assert!(p[0].abs() < 1e-10 && p[1].abs() < 1e-10, "{p:?}");
    assert!(sim.total_collisions() > 100);
}
