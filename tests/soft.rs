//! Soft disks: a two-disk contact gives the restitution and duration the spring-dashpot was
//! built for.

use granshear::engine::overlap::controller::DtController;
use granshear::physics::laws::SpringDashpot;
use granshear::state::DiskState;
use granshear::{Params, Simulation};

fn head_on(e: f64, contact_time: f64, steps: f64) -> (f64, f64) {
    let mut p = Params::new(0.02, e, 10.0);
    p.shear_rate = 0.0;
    let law = SpringDashpot::new(e, contact_time, steps);
    let state = DiskState::new(
        vec![4.0, 5.02],
        vec![5.0, 5.0],
        vec![0.5, -0.5],
        vec![0.0, 0.0],
    );
    let mut sim = Simulation::with_state(p, law, state, 0.0).unwrap();
    sim.set_controller(DtController::fixed(law.dt));
    let (mut t_in, mut t_out) = (None, None);
    for _ in 0..100_000 {
        sim.step().unwrap();
        let s = sim.wrapped_state();
        let gap = (s.x[1] - s.x[0]).abs() - 1.0;
        if gap < 0.0 && t_in.is_none() {
            t_in = Some(sim.time());
        }
        if gap >= 0.0 && t_in.is_some() {
            t_out = Some(sim.time());
            break;
        }
    }
    let s = sim.wrapped_state();
    ((s.u[0] - s.u[1]) / -1.0, t_out.unwrap() - t_in.unwrap())
}

#[test]
fn spring_dashpot_contact_has_its_restitution_and_duration() {
    for &e in &[0.2, 0.5, 0.9, 1.0] {
        let (e_out, duration) = head_on(e, 0.05, 200.0);
        assert!((e_out - e).abs() < 0.01 * e.max(0.2), "e {e}: got {e_out}");
        assert!(
            (duration / 0.05 - 1.0).abs() < 0.02,
            "e {e}: contact lasted {duration}"
        );
    }
}

#[test]
fn soft_run_conserves_peculiar_momentum() {
    let mut sim = Simulation::new_soft(Params::new(0.4, 0.7, 15.0), 0.05, 50.0).unwrap();
    sim.run_steps(20_000).unwrap();
    let p = sim.peculiar_momentum();
    assert!(p[0].abs() < 1e-10 && p[1].abs() < 1e-10, "{p:?}");
    assert!(sim.total_collisions() > 100);
}
