//! Rough disks: conservation in a collision, the closed-form energy loss, and the smooth limit.

use granshear::engine::overlap::neighbours::Contact;
use granshear::physics::laws::{ContactLaw, Rough, Smooth, Velocities, DISK_INERTIA};
use granshear::physics::sums::CollisionSums;
use granshear::state::DiskState;
use granshear::{Params, Simulation};
use proptest::prelude::*;

fn pair(angle: f64, gap: f64, c: [f64; 6]) -> (DiskState, Contact) {
    let r = 1.0 - gap;
    let (kx, ky) = (angle.cos(), angle.sin());
    let mut s = DiskState::new(
        vec![5.0, 5.0 + r * kx],
        vec![5.0, 5.0 + r * ky],
        vec![c[0], c[2]],
        vec![c[1], c[3]],
    );
    s.w = vec![c[4], c[5]];
    let contact = Contact {
        i: 0,
        j: 1,
        dx: -r * kx,
        dy: -r * ky,
        du: 0.0,
        sigma: 1.0,
        overlap: gap,
        first: true,
        image: [0, 0],
    };
    (s, contact)
}

fn angular_momentum(s: &DiskState) -> f64 {
    (0..2)
        .map(|k| s.x[k] * s.v[k] - s.y[k] * s.u[k] + DISK_INERTIA * s.w[k])
        .sum()
}

fn energy(s: &DiskState) -> f64 {
    (0..2)
        .map(|k| 0.5 * (s.u[k].powi(2) + s.v[k].powi(2)) + 0.5 * DISK_INERTIA * s.w[k].powi(2))
        .sum()
}

proptest! {
    #[test]
    fn prop_rough_collision_conserves_momenta_and_loses_the_closed_form_energy(
        angle in 0.0f64..std::f64::consts::TAU, gap in 0.0f64..0.05,
        e in 0.0f64..=1.0, mu in 0.0f64..2.0, beta0 in -1.0f64..=1.0,
        c in proptest::array::uniform6(-2.0f64..2.0),
    ) {
        let (mut s, con) = pair(angle, gap, c);
        let law = Rough::new(e, mu, beta0).unwrap();
        let (p0, l0, e0) = ((s.u[0] + s.u[1], s.v[0] + s.v[1]), angular_momentum(&s), energy(&s));
        let (kx, ky) = (angle.cos(), angle.sin());
        let gk = (s.u[0] - s.u[1]) * kx + (s.v[0] - s.v[1]) * ky;
        let a = 0.5 * (1.0 - gap);
        let gt = -(s.u[0] - s.u[1]) * ky + (s.v[0] - s.v[1]) * kx + a * (s.w[0] + s.w[1]);
        let mut sums = CollisionSums::default();
        law.collide(&con, 0.0, &mut Velocities::of(&mut s), &mut sums);
        prop_assert!((s.u[0] + s.u[1] - p0.0).abs() < 1e-12 && (s.v[0] + s.v[1] - p0.1).abs() < 1e-12);
        prop_assert!((angular_momentum(&s) - l0).abs() < 1e-11);
        if gk > 0.0 {
            let k = DISK_INERTIA / (a * a);
            let beta = law.beta(gk, gt, k);
            let loss = 0.25 * (1.0 - e * e) * gk * gk + 0.25 * k / (1.0 + k) * (1.0 - beta * beta) * gt * gt;
            prop_assert!((e0 - energy(&s) - loss).abs() < 1e-11, "loss {} vs {}", e0 - energy(&s), loss);
            prop_assert!(loss >= -1e-12);
        } else {
            prop_assert_eq!(sums.count, 0);
        }
    }
}

#[test]
fn frictionless_rough_disks_follow_the_smooth_trajectory() {
    for (mu, beta0) in [(0.0, 0.4), (0.5, -1.0)] {
        let mut p = Params::new(0.3, 0.7, 20.0);
        p.seed = 4;
        let mut smooth = Simulation::new(p.clone()).unwrap();
        let mut rough = Simulation::new_rough(p, mu, beta0).unwrap();
        smooth.run_steps(3000).unwrap();
        rough.run_steps(3000).unwrap();
        let (a, b) = (smooth.wrapped_state(), rough.wrapped_state());
        assert_eq!(
            (a.x, a.y, a.u, a.v),
            (b.x, b.y, b.u, b.v),
            "mu {mu}, beta0 {beta0}"
        );
        assert!(smooth.total_collisions() > 1000);
    }
}

#[test]
fn bad_rough_parameters_are_named() {
    let p = Params::new(0.3, 0.7, 20.0);
    for (mu, beta0, name) in [
        (-0.1, 0.4, "mu"),
        (0.5, 1.5, "beta0"),
        (f64::NAN, 0.0, "mu"),
    ] {
        match Simulation::new_rough(p.clone(), mu, beta0) {
            Err(granshear::Error::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {:?}", other.map(|_| ())),
        }
    }
    let _ = Smooth::new(0.5);
}
