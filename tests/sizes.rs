//! Disks of two sizes: the equal-size limit reproduces the default run, a real mixture starts
//! without overlaps and conserves the mass-weighted peculiar momentum, and its spectrum weighs
//! each disk by its own area.

use granshear::observe::spectrum::{ConcentrationSpectrum, SpectrumConfig};
use granshear::params::Sizes;
use granshear::{Params, Simulation};

fn scene(sizes: Sizes) -> Params {
    let mut p = Params::new(0.35, 0.7, 25.0);
    p.seed = 6;
    p.sizes = sizes;
    p
}

#[test]
fn bidisperse_with_ratio_one_is_the_default_run() {
    let mut a = Simulation::new(scene(Sizes::Mono)).unwrap();
    let mut b = Simulation::new(scene(Sizes::Bidisperse {
        ratio: 1.0,
        fraction: 0.5,
    }))
    .unwrap();
    assert_eq!(a.state.len(), b.state.len());
    a.run_steps(3000).unwrap();
    b.run_steps(3000).unwrap();
    let (sa, sb) = (a.wrapped_state(), b.wrapped_state());
    assert_eq!((sa.x, sa.y, sa.u, sa.v), (sb.x, sb.y, sb.u, sb.v));
    assert!(a.total_collisions() > 1000);
    let (ka, kb) = (a.batch().kinetic, b.batch().kinetic);
    for k in 0..3 {
        assert!((ka[k] - kb[k]).abs() <= 1e-12 * ka[k].abs().max(1.0));
    }
}

#[test]
fn a_mixture_starts_apart_and_conserves_momentum() {
    let p = scene(Sizes::Bidisperse {
        ratio: 1.4,
        fraction: 0.5,
    });
    let nu = p.real_area_fraction();
    assert!((nu - 0.35).abs() < 0.01, "real nu {nu}");
    let mut sim = Simulation::new(p).unwrap();
    let s = sim.wrapped_state();
    let large = s.d.iter().filter(|&&d| d == 1.4).count();
    assert_eq!(large, (0.5 * s.len() as f64).round() as usize);
    for i in 0..s.len() {
        for j in 0..i {
            let sep = sim.cell.separation(s.x[i], s.y[i], s.x[j], s.y[j]);
            let sigma = 0.5 * (s.d[i] + s.d[j]);
            assert!(sep.dx.hypot(sep.dy) >= sigma * (1.0 - 1e-12));
        }
    }
    sim.run_steps(5000).unwrap();
    let p = sim.peculiar_momentum();
    assert!(p[0].abs() < 1e-10 && p[1].abs() < 1e-10, "{p:?}");
    assert!(sim.total_collisions() > 1000);
    assert!(sim.batch().collisions.overlap_max < 0.1);
}

#[test]
fn rough_and_soft_disks_take_sizes() {
    let p = scene(Sizes::Bidisperse {
        ratio: 1.4,
        fraction: 0.5,
    });
    let mut rough = Simulation::new_rough(p.clone(), 0.5, 0.4).unwrap();
    rough.run_steps(3000).unwrap();
    let p_rough = rough.peculiar_momentum();
    assert!(
        p_rough[0].abs() < 1e-10 && p_rough[1].abs() < 1e-10,
        "{p_rough:?}"
    );
    assert!(rough.total_collisions() > 500);
    assert!(Simulation::new_soft(p, 0.01, 50.0).is_ok());
}

#[test]
fn a_mixture_spectrum_deposits_each_disk_where_it_is() {
    let p = scene(Sizes::Bidisperse {
        ratio: 1.4,
        fraction: 0.5,
    });
    let (l, nu) = (p.box_length, p.real_area_fraction());
    let mut sim = Simulation::new(p).unwrap();
    for exact in [false, true] {
        let config = SpectrumConfig {
            exact,
            ..SpectrumConfig::new(32)
        };
        sim.observe(&granshear::observe::ObserveSpec {
            spectrum: Some(config),
            ..Default::default()
        })
        .unwrap();
        // Past a rebuild of the neighbour list, so that storage order is not disk order.
        assert!(!sim.run_collisions_until(u64::MAX, 100_000, true).unwrap());
        let sums = sim.observers().take_spectrum().unwrap();
        assert_eq!(sums.n_snapshots, 1);
        assert!(sim.rebuilds() > 0);
        // The same snapshot in disk order, deposited from outside the stepper.
        let s = sim.wrapped_state();
        let mut reference = ConcentrationSpectrum::new(config, l).unwrap();
        reference.add_snapshot(&s.x, &s.y, &s.d);
        let sigma2 = reference.sigma2_sum();
        assert!(
            (sums.sigma2_sum - sigma2).abs() < 1e-10 * sigma2,
            "exact = {exact}"
        );
        let field = reference.field(&s.x, &s.y, &s.d);
        let mean = field.iter().sum::<f64>() / field.len() as f64;
        assert!((mean - nu).abs() < 1e-13, "exact = {exact}: {mean} vs {nu}");
    }
}
