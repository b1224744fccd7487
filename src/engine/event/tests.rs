//! Event sequences against hand-computed times, conservation laws, no overlaps, the TC rule,
//! and reproducibility.

use super::*;

/// A scene of the given disks (lab-frame velocities) in a cell of side l.
fn scene(
    l: f64,
    gamma: f64,
    e: f64,
    offset: f64,
    disks: &[([f64; 2], [f64; 2])],
) -> EventSimulation {
    let nu = disks.len() as f64 * std::f64::consts::PI / 4.0 / (l * l);
    let mut p = Params::new(nu, e, l);
    p.shear_rate = gamma;
    let state = DiskState::new(
        disks.iter().map(|d| d.0[0]).collect(),
        disks.iter().map(|d| d.0[1]).collect(),
        disks.iter().map(|d| d.1[0]).collect(),
        disks.iter().map(|d| d.1[1]).collect(),
    );
    EventSimulation::with_state(p, None, state, offset).unwrap()
}

/// Run to the next collision; its time.
fn next_collision(sim: &mut EventSimulation) -> f64 {
    let before = sim.total_collisions();
    while sim.total_collisions() == before {
        assert!(sim.step().unwrap(), "no more events");
    }
    sim.time()
}

fn velocities(sim: &EventSimulation) -> Vec<[f64; 2]> {
    let s = sim.synchronised();
    (0..s.len()).map(|k| [s.u[k], s.v[k]]).collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12 * (1.0 + b.abs())
}

fn sheared(nu: f64, e: f64, l: f64, seed: u64) -> EventSimulation {
    let mut p = Params::new(nu, e, l);
    p.seed = seed;
    EventSimulation::new(p, None).unwrap()
}

/// Smallest centre distance over all pairs (nearest images) of the present state.
fn min_distance(sim: &EventSimulation) -> f64 {
    let s = sim.synchronised();
    let mut le = LeesEdwards::new(sim.params().box_length, sim.params().shear_rate);
    le.offset = sim.offset();
    let mut m = f64::INFINITY;
    for i in 0..s.len() {
        for j in 0..i {
            let d = le.separation(s.x[i], s.y[i], s.x[j], s.y[j]);
            m = m.min((d.dx * d.dx + d.dy * d.dy).sqrt());
        }
    }
    m
}

#[test]
fn two_disks_meet_head_on_then_again_through_the_periodic_side() {
    // Gap 2 closing at 2: contact at t = 1 at x = 4 and 5. e = 0.5: g.k = 2, p = 1.5.
    let mut sim = scene(
        10.0,
        0.0,
        0.5,
        0.0,
        &[([3.0, 5.0], [1.0, 0.0]), ([6.0, 5.0], [-1.0, 0.0])],
    );
    assert!(close(next_collision(&mut sim), 1.0));
    let c = velocities(&sim);
    assert!(close(c[0][0], -0.5) && close(c[1][0], 0.5) && c[0][1] == 0.0);
    // They part at 1 and meet through x = 0 = 10 when the other gap, 10 - 1 - 1 = 8, closes.
    assert!(close(next_collision(&mut sim), 9.0));
    let c = velocities(&sim);
    assert!(close(c[0][0], 0.25) && close(c[1][0], -0.25));
    assert_eq!(sim.take_batch().stats.collisions.count, 2);
}

#[test]
fn three_disks_in_a_row_collide_in_the_computed_order() {
    // A hits B at t = 2 (gap 2, speed 1; e = 0.5: A 0.25, B 0.75); B hits C at t = 2 + 0.5/0.75
    // (B 0.1875, C 0.5625); A, faster than B now, closes the gap 1/3 at 0.0625: t = 8.
    let mut sim = scene(
        20.0,
        0.0,
        0.5,
        0.0,
        &[
            ([2.0, 5.0], [1.0, 0.0]),
            ([5.0, 5.0], [0.0, 0.0]),
            ([6.5, 5.0], [0.0, 0.0]),
        ],
    );
    assert!(close(next_collision(&mut sim), 2.0));
    assert!(close(next_collision(&mut sim), 8.0 / 3.0));
    let c = velocities(&sim);
    assert!(close(c[0][0], 0.25) && close(c[1][0], 0.1875) && close(c[2][0], 0.5625));
    assert!(close(next_collision(&mut sim), 8.0));
    let c = velocities(&sim);
    // A 0.25, B 0.1875, g.k = 0.0625: p = 0.046875.
    assert!(close(c[0][0], 0.25 - 0.046875) && close(c[1][0], 0.1875 + 0.046875));
}

#[test]
fn pair_meets_through_the_sliding_boundary() {
    // L = 10, gamma = 1: A near the top and B near the bottom, both moving with the mean flow.
    // B's upper image, D further right and 0.6 above A, moves 0.6 faster than A (the image row
    // moves at gamma L = 10); it starts 1.0 to A's left: contact when dx = 0.8, at t = 1/3.
    // With D0 = 9.9 the contact comes after D passed zero.
    for &d0 in &[0.0, 2.5, 9.9] {
        let (l, e) = (10.0, 0.8);
        let xb = (4.0 - d0 + l) % l;
        let mut sim = scene(
            l,
            1.0,
            e,
            d0,
            &[([5.0, 9.7], [4.7, 0.0]), ([xb, 0.3], [-4.7, 0.0])],
        );
        assert!(
            close(next_collision(&mut sim), 1.0 / 3.0),
            "D0 = {d0}: t = {}",
            sim.time()
        );
        assert_eq!(
            sim.take_batch().stats.zero_offset_instants,
            (d0 > 9.0) as u64
        );
        // k = (-0.8, 0.6) from A to the image, g = (-0.6, 0): g.k = 0.48.
        let p = 0.5 * (1.0 + e) * 0.48;
        let c = velocities(&sim);
        assert!(
            close(c[0][0], 4.7 + 0.8 * p) && close(c[0][1], -0.6 * p),
            "{c:?}"
        );
        assert!(
            close(c[1][0], -4.7 - 0.8 * p) && close(c[1][1], 0.6 * p),
            "{c:?}"
        );
    }
}

#[test]
fn a_disk_through_the_top_comes_back_shifted_with_its_peculiar_velocity() {
    let (l, gamma) = (10.0, 1.0);
    let (cx, cy) = (0.3, 2.0);
    let y0 = 9.5;
    let mut sim = scene(
        l,
        gamma,
        0.5,
        3.7,
        &[
            ([3.0, y0], [cx + gamma * (y0 - 5.0), cy]),
            ([8.0, 3.0], [0.0, 0.0]),
        ],
    );
    while sim.time() < 0.5 {
        assert!(sim.step().unwrap());
    }
    let s = sim.synchronised();
    let t = sim.time();
    assert!(s.y[0] < 1.0 && close(s.y[0], y0 + cy * t - l));
    // C_x drifts by -gamma v t in flight (u is constant while y changes); the wrap adds nothing.
    let c = s.u[0] - gamma * (s.y[0] - 5.0);
    assert!((c - (cx - gamma * cy * t)).abs() < 1e-12, "{c}");
    assert_eq!(sim.total_collisions(), 0);
}

#[test]
fn overlap_from_rounding_collides_now_if_approaching_and_never_if_receding() {
    let gap = 1.0 - 1e-12;
    let mut sim = scene(
        10.0,
        0.0,
        1.0,
        0.0,
        &[([4.0, 5.0], [0.5, 0.0]), ([4.0 + gap, 5.0], [-0.5, 0.0])],
    );
    assert_eq!(next_collision(&mut sim), 0.0);
    let mut sim = scene(
        10.0,
        0.0,
        1.0,
        0.0,
        &[([4.0, 5.0], [-0.5, 0.0]), ([4.0 + gap, 5.0], [0.5, 0.0])],
    );
    // They part, and meet again only through the periodic side, when the gap 8 has closed.
    assert!(close(next_collision(&mut sim), 8.0));
}

#[test]
fn energy_is_conserved_exactly_for_e1_without_shear() {
    let mut p = Params::new(0.4, 1.0, 20.0);
    p.shear_rate = 0.0;
    p.initial_fluctuation = 1.0;
    p.seed = 3;
    let mut sim = EventSimulation::new(p, None).unwrap();
    let e0 = sim.peculiar_energy();
    sim.run_collisions(200_000, u64::MAX).unwrap();
    assert!(sim.total_collisions() >= 200_000);
    assert!((sim.peculiar_energy() / e0 - 1.0).abs() < 1e-12);
    assert_eq!(sim.take_batch().tc_fired, 0);
}

#[test]
fn peculiar_momentum_is_conserved_and_disks_never_overlap() {
    for &(nu, e, l) in &[
        (0.3, 0.5, 20.82),
        (0.6, 0.5, 20.82),
        (0.8, 0.9, 12.0),
        (0.05, 0.2, 30.0),
    ] {
        let mut sim = sheared(nu, e, l, 7);
        for _ in 0..8 {
            sim.run_steps(20_000).unwrap();
            let s = sim.synchronised();
            let scale: f64 = (0..s.len())
                .map(|k| (s.u[k] - sim.cell.stream_velocity(s.y[k])).abs() + s.v[k].abs())
                .sum();
            let pm = sim.peculiar_momentum();
            assert!(
                pm[0].abs() < 1e-12 * scale && pm[1].abs() < 1e-12 * scale,
                "{pm:?}"
            );
            let m = min_distance(&sim);
            assert!(m > 1.0 - 1e-9, "nu {nu}: min distance {m}");
        }
        assert!(sim.total_collisions() > 1000, "nu {nu}");
    }
}

#[test]
fn tc_rule_lets_a_perfectly_inelastic_dense_flow_go_on() {
    // Without the rule (tc = 0) the flow collapses: each 100 collisions per disk take less
    // time than the last. With it, time goes on at a steady pace.
    let run = |tc: Option<f64>| {
        let mut p = Params::new(0.6, 0.0, 20.82);
        p.seed = 1;
        let mut sim =
            EventSimulation::with_state(p.clone(), tc, initial_state(&p).unwrap(), 0.0).unwrap();
        let n = sim.n_disks() as u64;
        let mut spans = Vec::new();
        let mut fired = 0;
        for _ in 0..6 {
            let t0 = sim.time();
            assert!(sim.run_collisions(50 * n, 1000 * n).unwrap());
            spans.push(sim.time() - t0);
            fired += sim.take_batch().tc_fired;
        }
        let m = min_distance(&sim);
        assert!(m > 1.0 - 1e-9, "min distance {m}");
        (spans, fired, sim.total_collisions())
    };
    let (with, fired, collisions) = run(None);
    assert!(with.iter().all(|&s| s > 1.0), "{with:?}");
    assert!(fired > 0 && fired < collisions);
    let (without, fired, _) = run(Some(0.0));
    assert_eq!(fired, 0);
    assert!(
        without[5] < 0.5 * without[0] && without[5] < 0.2 * with[5],
        "{without:?}"
    );
}

#[test]
fn kinetic_sums_are_the_time_integral_of_the_present_state() {
    // Simpson's rule over each interval between events, from the present state at its start
    // flown on in straight lines (sum C C is quadratic in time there), against the lazy sums.
    let mut sim = sheared(0.3, 0.5, 12.0, 4);
    sim.run_steps(2000).unwrap();
    sim.take_batch();
    let (gamma, l) = (sim.params().shear_rate, sim.params().box_length);
    let cc = |s: &DiskState, h: f64, out: &mut [f64; 3], w: f64| {
        for k in 0..s.len() {
            let cx = s.u[k] - gamma * (s.y[k] + s.v[k] * h - 0.5 * l);
            out[0] += w * cx * cx;
            out[1] += w * cx * s.v[k];
            out[2] += w * s.v[k] * s.v[k];
        }
    };
    let t_start = sim.time();
    let mut integral = [0.0; 3];
    for _ in 0..20_000 {
        let (s, t) = (sim.synchronised(), sim.time());
        sim.step().unwrap();
        let h = sim.time() - t;
        for (part, w) in [(0.0, 1.0), (0.5, 4.0), (1.0, 1.0)] {
            cc(&s, part * h, &mut integral, w * h / 6.0);
        }
    }
    let b = sim.take_batch().stats;
    assert!((b.duration - (sim.time() - t_start)).abs() < 1e-9 && b.duration > 1.0);
    let scale = integral[0] + integral[2];
    for k in 0..3 {
        assert!(
            (b.kinetic[k] - integral[k]).abs() < 1e-10 * scale,
            "{k}: {b:?} {integral:?}"
        );
    }
}

#[test]
fn lattice_moving_with_the_flow_has_no_kinetic_stress() {
    let l = 12.0;
    let mut disks = Vec::new();
    for i in 0..6 {
        for j in 0..6 {
            let (x, y) = (0.5 + 2.0 * i as f64, 0.5 + 2.0 * j as f64);
            disks.push(([x, y], [y - l / 2.0, 0.0]));
        }
    }
    let mut sim = scene(l, 1.0, 0.5, 0.0, &disks);
    sim.run_steps(1000).unwrap();
    let b = sim.take_batch().stats;
    assert!(b.collisions.count == 0 && b.duration > 0.5);
    assert!(b.kinetic.iter().all(|k| k.abs() < 1e-20));
}

#[test]
fn runs_are_reproducible_and_reading_changes_nothing() {
    let run = |read: bool| {
        let mut sim = sheared(0.45, 0.7, 20.82, 9);
        let mut batches = Vec::new();
        for k in 0..10 {
            if read && k % 3 == 0 {
                batches.push(sim.take_batch());
                sim.synchronised();
                sim.peculiar_energy();
            }
            // Uneven chunks, as the Python binding may use.
            sim.run_collisions(u64::MAX, 3001 + 17 * k).unwrap();
        }
        let s = sim.synchronised();
        (
            s,
            sim.time(),
            sim.total_collisions(),
            sim.take_batch(),
            batches,
        )
    };
    let (a, b, c) = (run(false), run(false), run(true));
    assert_eq!(a.0, b.0);
    assert_eq!((a.1, a.2, a.3), (b.1, b.2, b.3));
    assert_eq!(a.0, c.0);
    assert_eq!((a.1, a.2), (c.1, c.2));
    // The batches add up to the same sums (up to the rounding of the splits).
    let split: f64 = c.4.iter().map(|b| b.stats.kinetic[0]).sum::<f64>() + c.3.stats.kinetic[0];
    assert!((split / a.3.stats.kinetic[0] - 1.0).abs() < 1e-12);
}

#[test]
fn spectrum_snapshots_are_the_overlap_methods_at_the_zeros_of_the_offset() {
    // A lattice moving with the mean flow (no collisions): both methods see the same disks at
    // t = 1 and 2, where D = 0, so their spectra agree.
    let l = 12.0;
    let mut disks = Vec::new();
    for i in 0..6 {
        for j in 0..6 {
            let (x, y) = (0.5 + 2.0 * i as f64, 0.5 + 2.0 * j as f64);
            disks.push(([x, y], [0.1 + y - l / 2.0, 0.05]));
        }
    }
    let mut sim = scene(l, 1.0, 0.5, 0.0, &disks);
    let config = SpectrumConfig::new(16);
    sim.measure_spectrum(config).unwrap();
    let mut overlap = crate::engine::overlap::Simulation::with_state(
        sim.params().clone(),
        crate::physics::laws::Smooth { restitution: 0.5 },
        sim.synchronised(),
        0.0,
    )
    .unwrap();
    overlap
        .observe(&crate::observe::ObserveSpec {
            spectrum: Some(config),
            ..Default::default()
        })
        .unwrap();
    while sim.time() < 2.5 {
        sim.step().unwrap();
    }
    while overlap.time() < 2.5 {
        overlap.step().unwrap();
    }
    let (a, b) = (
        sim.take_spectrum().unwrap(),
        overlap.observers().take_spectrum().unwrap(),
    );
    assert_eq!((a.n_snapshots, b.n_snapshots), (2, 2));
    assert_eq!(sim.total_collisions() + overlap.total_collisions(), 0);
    assert!((a.sigma2_sum - b.sigma2_sum).abs() < 1e-12 * b.sigma2_sum);
    for (p, q) in a.power_sum.iter().zip(&b.power_sum) {
        assert!((p - q).abs() < 1e-9 * (1.0 + q.abs()));
    }
    assert_eq!(sim.take_spectrum().unwrap().n_snapshots, 0);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let p = Params::new(0.3, 0.5, 10.0);
    let s = |x: Vec<f64>| {
        let n = x.len();
        DiskState::new(x, vec![1.0; n], vec![0.0; n], vec![0.0; n])
    };
    let ok = s(vec![1.0, 3.0]);
    assert!(EventSimulation::with_state(p.clone(), None, s(vec![1.0]), 0.0).is_err());
    assert!(EventSimulation::with_state(p.clone(), None, ok.clone(), 10.0).is_err());
    assert!(EventSimulation::with_state(p.clone(), Some(-1.0), ok.clone(), 0.0).is_err());
    assert!(EventSimulation::with_state(p.clone(), Some(f64::NAN), ok.clone(), 0.0).is_err());
    assert!(matches!(
        EventSimulation::with_state(p.clone(), None, s(vec![1.0, f64::INFINITY]), 0.0),
        Err(Error::NonFinite { disk: 1, .. })
    ));
    // Finite, but their relative speed squared overflows.
    let mut huge = s(vec![1.0, 2.05]);
    huge.u = vec![1e300, -1e300];
    assert!(matches!(
        EventSimulation::with_state(p.clone(), None, huge, 0.0),
        Err(Error::NonFinite { .. })
    ));
    // Nothing moves and nothing slides: no event ever, and the run returns.
    let mut still = p;
    still.shear_rate = 0.0;
    let mut sim = EventSimulation::with_state(still, None, ok, 0.0).unwrap();
    assert!(!sim.run_collisions(1, u64::MAX).unwrap());
}
