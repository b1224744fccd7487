//! Event sequences against hand-computed times, conservation laws, no overlaps, the TC rule,
//! and reproducibility.

use super::*;
use crate::observe::spectrum::SpectrumConfig;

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
    let s = sim.wrapped_state();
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
    let s = sim.wrapped_state();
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
    assert_eq!(sim.take_batch().collisions.count, 2);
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
        assert_eq!(sim.take_batch().zero_offset_instants, (d0 > 9.0) as u64);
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
    let s = sim.wrapped_state();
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
    assert_eq!(sim.tc_fired(), 0);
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
            let s = sim.wrapped_state();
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

/// A ring of touching disks round the periodic cell passes an elastic impulse round for ever
/// at one instant: the run stops with `Stalled`, naming the way out, instead of spinning.
#[test]
fn a_ring_of_touching_disks_is_a_stall_not_an_endless_instant() {
    let ring: Vec<_> = (0..4)
        .map(|k| ([0.5 + k as f64, 2.0], [if k == 0 { 1.0 } else { 0.0 }, 0.0]))
        .collect();
    let mut sim = scene(4.0, 0.0, 1.0, 0.0, &ring);
    let err = sim.run_steps(1_000_000).unwrap_err();
    assert!(matches!(err, Error::Stalled(_)), "{err}");
    assert!(err.to_string().contains("overlap"), "{err}");
    assert_eq!(sim.time(), 0.0);
    assert!(sim.total_collisions() <= STALL_EVENTS + 100 * 4 + 1);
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
            sim.take_batch();
            fired = sim.tc_fired();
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
        let (s, t) = (sim.wrapped_state(), sim.time());
        sim.step().unwrap();
        let h = sim.time() - t;
        for (part, w) in [(0.0, 1.0), (0.5, 4.0), (1.0, 1.0)] {
            cc(&s, part * h, &mut integral, w * h / 6.0);
        }
    }
    let b = sim.take_batch();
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
    let b = sim.take_batch();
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
                sim.wrapped_state();
                sim.peculiar_energy();
            }
            // Uneven chunks, as the Python binding may use.
            sim.run_collisions(u64::MAX, 3001 + 17 * k).unwrap();
        }
        let s = sim.wrapped_state();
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
    let split: f64 = c.4.iter().map(|b| b.kinetic[0]).sum::<f64>() + c.3.kinetic[0];
    assert!((split / a.3.kinetic[0] - 1.0).abs() < 1e-12);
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
    sim.observe(&ObserveSpec {
        spectrum: Some(config),
        ..Default::default()
    })
    .unwrap();
    let mut overlap = crate::engine::overlap::Simulation::with_state(
        sim.params().clone(),
        crate::physics::laws::Smooth::new(0.5),
        sim.wrapped_state(),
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

/// A fingerprint of a run: the bits of its batch sums and of its final state.
fn fingerprint(sim: &mut EventSimulation) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    let b = sim.take_batch();
    let s = &b;
    let mut bits = vec![s.duration, s.dt_min, s.dt_max, sim.time()];
    bits.extend(s.kinetic);
    bits.extend(s.collisions.impulse_moment);
    bits.push(s.collisions.impact_speed);
    let st = sim.wrapped_state();
    for v in [&st.x, &st.y, &st.u, &st.v] {
        bits.extend(v.iter());
    }
    bits.iter().for_each(|b| b.to_bits().hash(&mut h));
    (
        s.steps,
        s.collisions.count,
        s.zero_offset_instants,
        sim.tc_fired(),
    )
        .hash(&mut h);
    h.finish()
}

/// Equal disks give bit for bit the results they gave before sizes, spins, observers and
/// checkpoints came in (fingerprints recorded then, with the standard library's SipHash).
#[test]
fn equal_disks_give_the_results_they_gave_before_the_effects() {
    let mut a = sheared(0.45, 0.7, 12.0, 9);
    a.run_steps(30_000).unwrap();
    let mut b = sheared(0.6, 0.1, 12.0, 2);
    b.run_steps(30_000).unwrap();
    assert_eq!(
        (fingerprint(&mut a), fingerprint(&mut b)),
        (0x63b84871b4dafbed, 0xdfee088d4cf50e2d)
    );
}

fn bidisperse(nu: f64, e: f64, l: f64, seed: u64) -> Params {
    let mut p = Params::new(nu, e, l);
    p.seed = seed;
    p.sizes = crate::params::Sizes::Bidisperse {
        ratio: 1.4,
        fraction: 0.5,
    };
    p
}

/// Smallest gap |r| - (d_i + d_j) / 2 over all pairs of the present state.
fn min_gap(sim: &EventSimulation) -> f64 {
    let s = sim.wrapped_state();
    let mut le = LeesEdwards::new(sim.params().box_length, sim.params().shear_rate);
    le.offset = sim.offset();
    let d = |k: usize| if s.d.is_empty() { 1.0 } else { s.d[k] };
    let mut m = f64::INFINITY;
    for i in 0..s.len() {
        for j in 0..i {
            let r = le.separation(s.x[i], s.y[i], s.x[j], s.y[j]);
            m = m.min((r.dx * r.dx + r.dy * r.dy).sqrt() - 0.5 * (d(i) + d(j)));
        }
    }
    m
}

/// sum_i m_i |C_i|^2 / 2 + I_i w_i^2 / 2 with I = m d^2 / 8.
fn total_energy(sim: &EventSimulation) -> f64 {
    let s = sim.wrapped_state();
    let rot: f64 = (0..s.w.len())
        .map(|k| {
            let d2 = if s.d.is_empty() { 1.0 } else { s.d[k] * s.d[k] };
            0.5 * s.mass(k) * d2 / 8.0 * s.w[k] * s.w[k]
        })
        .sum();
    sim.peculiar_energy() + rot
}

#[test]
fn unequal_disks_meet_at_the_sum_of_their_radii_with_the_reduced_mass() {
    // d = 1 and 2 (masses 1 and 4): they touch 1.5 apart, so the gap 2.5 closes at 2.5 at
    // t = 1. e = 0.5: p = (4/5) 1.5 2.5 = 3; A: 1 - 3 = -2, B: -1.5 + 3/4 = -0.75.
    let mut p = Params::new(0.05, 0.5, 10.0);
    p.shear_rate = 0.0;
    let mut state = DiskState::new(
        vec![3.0, 7.0],
        vec![5.0, 5.0],
        vec![1.0, -1.5],
        vec![0.0; 2],
    );
    state.d = vec![1.0, 2.0];
    let mut sim = EventSimulation::with_state(p, None, state, 0.0).unwrap();
    let m0 = sim.peculiar_momentum();
    assert!(close(next_collision(&mut sim), 1.0));
    let c = velocities(&sim);
    assert!(close(c[0][0], -2.0) && close(c[1][0], -0.75), "{c:?}");
    assert!(close(sim.peculiar_momentum()[0], m0[0]));
    let b = sim.take_batch().collisions;
    // r_ij (x) P_i = sigma p k k: 1.5 * 3 along xx.
    assert!(close(b.impulse_moment[0], 4.5) && b.impulse_moment[3] == 0.0);
    assert!(close(b.impact_speed, 2.5));
    assert_eq!(sim.wrapped_state().d, vec![1.0, 2.0]);
}

#[test]
fn disks_of_several_sizes_conserve_momentum_and_never_overlap() {
    for &(nu, e, l) in &[(0.3, 0.5, 20.0), (0.6, 0.7, 16.0)] {
        let mut sim = EventSimulation::new(bidisperse(nu, e, l, 5), None).unwrap();
        assert_eq!(sim.wrapped_state().d.len(), sim.n_disks());
        for _ in 0..5 {
            sim.run_steps(20_000).unwrap();
            let s = sim.wrapped_state();
            let scale: f64 = (0..s.len())
                .map(|k| {
                    s.mass(k) * ((s.u[k] - sim.cell.stream_velocity(s.y[k])).abs() + s.v[k].abs())
                })
                .sum();
            let pm = sim.peculiar_momentum();
            assert!(
                pm[0].abs() < 1e-12 * scale && pm[1].abs() < 1e-12 * scale,
                "{pm:?}"
            );
            assert!(min_gap(&sim) > -1e-9, "nu {nu}: gap {}", min_gap(&sim));
        }
        assert!(sim.total_collisions() > 1000);
    }
    // Elastic and unsheared: energy (with the masses) is conserved.
    let mut p = bidisperse(0.4, 1.0, 20.0, 3);
    p.shear_rate = 0.0;
    p.initial_fluctuation = 1.0;
    let mut sim = EventSimulation::new(p, None).unwrap();
    let e0 = sim.peculiar_energy();
    sim.run_collisions(100_000, u64::MAX).unwrap();
    assert!((sim.peculiar_energy() / e0 - 1.0).abs() < 1e-12);
}

#[test]
fn disks_too_large_for_three_cells_or_of_no_size_are_errors() {
    let p = Params::new(0.05, 0.5, 10.0);
    let st = |d: Vec<f64>| {
        let mut s = DiskState::new(vec![1.0, 5.0], vec![1.0, 5.0], vec![0.0; 2], vec![0.0; 2]);
        s.d = d;
        s
    };
    for d in [
        vec![1.0, 3.5],
        vec![1.0, 0.0],
        vec![1.0, f64::NAN],
        vec![1.0],
    ] {
        assert!(EventSimulation::with_state(p.clone(), None, st(d), 0.0).is_err());
    }
    // Spins for smooth disks, or none for rough ones.
    let mut w = st(Vec::new());
    w.w = vec![0.0; 2];
    assert!(EventSimulation::with_state(p.clone(), None, w, 0.0).is_err());
    let law = Rough::new(0.5, 0.5, 0.3).unwrap();
    assert!(EventSimulation::with_law(p.clone(), None, Some(law), st(Vec::new()), 0.0).is_err());
    assert!(EventSimulation::new_rough(p, None, -1.0, 0.3).is_err());
}

#[test]
fn rough_disks_meet_head_on_with_the_slip_reversed() {
    // A (spin 1) and B (spin 0) head on, gap 1 closing at 2: contact at t = 0.5. e = 1,
    // beta0 = 1, sticking (mu large): g_t = a (w_A + w_B) = 0.5, K = 1/2, p_t = -1/6,
    // p_n = -2; A: (-1, -1/6), B: (1, 1/6); both spins change by a p_t / I = -2/3.
    let mut p = Params::new(0.05, 1.0, 10.0);
    p.shear_rate = 0.0;
    let mut state = DiskState::new(
        vec![3.0, 5.0],
        vec![5.0, 5.0],
        vec![1.0, -1.0],
        vec![0.0; 2],
    );
    state.w = vec![1.0, 0.0];
    let law = Rough::new(1.0, 1e6, 1.0).unwrap();
    let mut sim = EventSimulation::with_law(p, None, Some(law), state, 0.0).unwrap();
    let e0 = total_energy(&sim);
    assert!(close(next_collision(&mut sim), 0.5));
    let s = sim.wrapped_state();
    assert!(close(s.u[0], -1.0) && close(s.v[0], -1.0 / 6.0), "{s:?}");
    assert!(close(s.u[1], 1.0) && close(s.v[1], 1.0 / 6.0), "{s:?}");
    assert!(
        close(s.w[0], 1.0 / 3.0) && close(s.w[1], -2.0 / 3.0),
        "{s:?}"
    );
    assert!(close(total_energy(&sim), e0));
    // r_ij (x) P_i with r_ij = -k = (-1, 0), P_i = (-2, -1/6): [2, 1/6, 0, 0].
    let m = sim.take_batch().collisions.impulse_moment;
    assert!(
        close(m[0], 2.0) && close(m[1], 1.0 / 6.0) && m[2] == 0.0 && m[3] == 0.0,
        "{m:?}"
    );
}

#[test]
fn perfectly_rough_elastic_disks_conserve_energy_and_rough_flows_conserve_momentum() {
    let mut p = Params::new(0.4, 1.0, 20.0);
    p.shear_rate = 0.0;
    p.initial_fluctuation = 1.0;
    p.seed = 2;
    let mut state = initial_state(&p.clone().validate().unwrap()).unwrap();
    state.w = (0..state.len()).map(|k| (k as f64 * 0.7).sin()).collect();
    let law = Rough::new(1.0, 1e6, 1.0).unwrap();
    let mut sim = EventSimulation::with_law(p, None, Some(law), state, 0.0).unwrap();
    let e0 = total_energy(&sim);
    sim.run_collisions(100_000, u64::MAX).unwrap();
    assert!((total_energy(&sim) / e0 - 1.0).abs() < 1e-11);
    assert_eq!(sim.tc_fired(), 0);

    for sizes in [false, true] {
        let mut p = if sizes {
            bidisperse(0.5, 0.6, 16.0, 4)
        } else {
            Params::new(0.5, 0.6, 16.0)
        };
        p.seed = 4;
        let mut sim = EventSimulation::new_rough(p, None, 0.5, 0.3).unwrap();
        assert!(sim.wrapped_state().w.iter().all(|&w| w == -0.5));
        sim.run_steps(100_000).unwrap();
        let s = sim.wrapped_state();
        let scale: f64 = (0..s.len()).map(|k| s.mass(k) * s.v[k].abs()).sum();
        let pm = sim.peculiar_momentum();
        assert!(
            pm[0].abs() < 1e-12 * scale && pm[1].abs() < 1e-12 * scale,
            "{pm:?}"
        );
        assert!(min_gap(&sim) > -1e-9);
        assert!(sim.total_collisions() > 10_000);
    }
}

#[test]
fn kinetic_and_spin_sums_are_the_time_integrals_of_the_present_state() {
    // As for equal smooth disks, on a rough scene of two sizes: the kinetic sums weigh by the
    // mass, the spin sums by the relative inertia d^4. Simpson's rule is exact per interval
    // between events.
    let mut p = bidisperse(0.35, 0.5, 12.0, 6);
    p.seed = 6;
    let mut sim = EventSimulation::new_rough(p, None, 0.4, 0.2).unwrap();
    sim.run_steps(2000).unwrap();
    sim.take_batch();
    let (gamma, l) = (sim.params().shear_rate, sim.params().box_length);
    let sample = |s: &DiskState, h: f64, kin: &mut [f64; 3], spin: &mut [f64; 4], w: f64| {
        for k in 0..s.len() {
            let cx = s.u[k] - gamma * (s.y[k] + s.v[k] * h - 0.5 * l);
            let (m, cy, om) = (s.mass(k), s.v[k], s.w[k]);
            let r = s.d[k].powi(4);
            kin[0] += w * m * cx * cx;
            kin[1] += w * m * cx * cy;
            kin[2] += w * m * cy * cy;
            spin[0] += w * r * om;
            spin[1] += w * r * om * om;
            spin[2] += w * r * cx * om;
            spin[3] += w * r * cy * om;
        }
    };
    let (mut kin, mut spin) = ([0.0; 3], [0.0; 4]);
    let mut halfway = None;
    for step in 0..20_000 {
        let (s, t) = (sim.wrapped_state(), sim.time());
        sim.step().unwrap();
        let h = sim.time() - t;
        for (part, w) in [(0.0, 1.0), (0.5, 4.0), (1.0, 1.0)] {
            sample(&s, part * h, &mut kin, &mut spin, w * h / 6.0);
        }
        if step == 9_999 {
            // A take in the middle only splits the sums.
            halfway = Some(sim.take_batch());
        }
    }
    let (a, b) = (halfway.unwrap(), sim.take_batch());
    let scale = kin[0] + kin[2];
    for k in 0..3 {
        let got = a.kinetic[k] + b.kinetic[k];
        assert!((got - kin[k]).abs() < 1e-10 * scale, "{k}: {got} {kin:?}");
    }
    let scale = spin[1] + scale;
    for k in 0..4 {
        let got = a.spin[k] + b.spin[k];
        assert!((got - spin[k]).abs() < 1e-10 * scale, "{k}: {got} {spin:?}");
    }
    assert!(b.spin[1] > 0.0);
    // Smooth scenes store and integrate no spins.
    let mut sim = sheared(0.3, 0.5, 12.0, 1);
    sim.run_steps(5000).unwrap();
    assert!(sim.wrapped_state().w.is_empty());
    assert_eq!(sim.take_batch().spin, [0.0; 4]);
}

#[test]
fn profile_strips_add_up_to_the_kinetic_sums_and_impacts_to_the_collisions() {
    let mut p = bidisperse(0.4, 0.6, 14.0, 8);
    p.seed = 8;
    let mut sim = EventSimulation::new(p, None).unwrap();
    sim.run_steps(3000).unwrap();
    sim.take_batch();
    sim.observe(&ObserveSpec {
        impacts: true,
        profile_strips: Some(7),
        ..Default::default()
    })
    .unwrap();
    let mass: f64 = {
        let s = sim.wrapped_state();
        (0..s.len()).map(|k| s.mass(k)).sum()
    };
    let mut strips = vec![[0.0; 6]; 7];
    for _ in 0..6 {
        sim.run_steps(7_777).unwrap();
        for (a, b) in strips.iter_mut().zip(sim.take_profile().unwrap().sums) {
            for f in 0..6 {
                a[f] += b[f];
            }
        }
    }
    let b = sim.take_batch();
    let total = |f: usize| strips.iter().map(|s| s[f]).sum::<f64>();
    assert!((total(0) - mass * b.duration).abs() < 1e-10 * mass * b.duration);
    let scale = b.kinetic[0] + b.kinetic[2];
    for (f, k) in [(3, 0), (4, 1), (5, 2)] {
        assert!((total(f) - b.kinetic[k]).abs() < 1e-10 * scale, "{f}");
    }
    // The total peculiar momentum is zero at all times.
    assert!(total(1).abs() < 1e-9 * scale && total(2).abs() < 1e-9 * scale);
    // Every strip is visited, the middle ones about as much as the others.
    assert!(strips.iter().all(|s| s[0] > 0.05 * total(0)));
    let h = sim.take_impacts().unwrap();
    let counted = h.under + h.over + h.counts.iter().sum::<u64>();
    assert_eq!(counted, b.collisions.count);
    assert!(b.collisions.count > 1000);
    assert_eq!(sim.take_impacts().unwrap().counts.iter().sum::<u64>(), 0);
}

#[test]
fn a_run_can_stop_at_every_zero_of_the_offset_without_changing_it() {
    let mut a = sheared(0.4, 0.7, 12.0, 3);
    let mut b = sheared(0.4, 0.7, 12.0, 3);
    let mut stops = 0;
    while a.steps() < 60_000 {
        let left = 60_000 - a.steps();
        assert!(!a.run_collisions_until(u64::MAX, left, true).unwrap());
        if a.steps() < 60_000 {
            stops += 1;
            assert_eq!(a.offset(), 0.0);
            let t = a.time() * a.params().shear_rate;
            assert!(
                (t - t.round()).abs() < 1e-9 && t.round() as u64 == stops,
                "{t}"
            );
        }
    }
    b.run_collisions(u64::MAX, 60_000).unwrap();
    assert!(stops >= 2);
    let batch = a.take_batch();
    assert_eq!(batch.zero_offset_instants, stops);
    assert_eq!(batch, b.take_batch());
    assert_eq!(a.wrapped_state(), b.wrapped_state());
    // Without shear D never returns to zero: the run goes on to its step limit.
    let mut p = Params::new(0.3, 0.9, 12.0);
    p.shear_rate = 0.0;
    p.initial_fluctuation = 1.0;
    let mut sim = EventSimulation::new(p, None).unwrap();
    sim.run_collisions_until(u64::MAX, 5000, true).unwrap();
    assert_eq!(sim.steps(), 5000);
}

/// A checkpoint after `n` events, through bytes, continued for `m` events, against the run
/// that was never interrupted: the same batches, observers and state, bit for bit.
fn check_checkpoint(make: &dyn Fn() -> EventSimulation, n: u64, m: u64) {
    let observe = |sim: &mut EventSimulation| {
        sim.observe(&ObserveSpec {
            spectrum: Some(SpectrumConfig::new(16)),
            impacts: true,
            profile_strips: Some(5),
        })
        .unwrap();
    };
    let finish = |sim: &mut EventSimulation| {
        (
            sim.take_batch(),
            sim.take_profile(),
            sim.take_impacts(),
            sim.take_spectrum(),
            sim.wrapped_state(),
            sim.time(),
            (sim.steps(), sim.total_collisions(), sim.tc_fired()),
        )
    };
    let mut straight = make();
    observe(&mut straight);
    straight.run_steps(n / 2).unwrap();
    straight.take_batch();
    straight.take_profile();
    straight.run_steps(n - n / 2 + m).unwrap();

    let mut first = make();
    observe(&mut first);
    first.run_steps(n / 2).unwrap();
    first.take_batch();
    first.take_profile();
    first.run_steps(n - n / 2).unwrap();
    let bytes = first.checkpoint().to_bytes();
    let mut resumed =
        EventSimulation::from_checkpoint(EventCheckpoint::from_bytes(&bytes).unwrap()).unwrap();
    assert_eq!(resumed.checkpoint().to_bytes(), bytes, "restored as saved");
    resumed.run_steps(m).unwrap();
    let (a, b) = (finish(&mut straight), finish(&mut resumed));
    assert_eq!(a, b);
    assert!(a.0.collisions.count > 0);
    // The interrupted run itself goes on as if never read.
    first.run_steps(m).unwrap();
    assert_eq!(finish(&mut first), a);
}

#[test]
fn checkpoints_continue_bit_for_bit() {
    check_checkpoint(&|| sheared(0.45, 0.7, 12.0, 9), 20_000, 20_000);
    check_checkpoint(&|| sheared(0.6, 0.1, 12.0, 2), 30_000, 10_000);
    check_checkpoint(
        &|| EventSimulation::new_rough(Params::new(0.5, 0.6, 12.0), None, 0.5, 0.3).unwrap(),
        20_000,
        20_000,
    );
    check_checkpoint(
        &|| EventSimulation::new(bidisperse(0.4, 0.5, 14.0, 1), None).unwrap(),
        20_000,
        20_000,
    );
    check_checkpoint(
        &|| EventSimulation::new_rough(bidisperse(0.4, 0.5, 14.0, 1), None, 0.2, -0.5).unwrap(),
        10_000,
        20_000,
    );
    // Without shear, at a fixed offset.
    check_checkpoint(
        &|| {
            let mut p = Params::new(0.3, 0.8, 12.0);
            p.shear_rate = 0.0;
            p.initial_fluctuation = 1.0;
            let state = initial_state(&p).unwrap();
            EventSimulation::with_state(p, None, state, 3.3).unwrap()
        },
        10_000,
        10_000,
    );
}

#[test]
fn bad_checkpoints_are_errors_not_panics() {
    let mut sim = sheared(0.3, 0.5, 12.0, 1);
    sim.run_steps(1000).unwrap();
    let bytes = sim.checkpoint().to_bytes();
    assert!(EventCheckpoint::from_bytes(&bytes[1..]).is_err());
    assert!(EventCheckpoint::from_bytes(&bytes[..bytes.len() - 3]).is_err());
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(EventCheckpoint::from_bytes(&longer).is_err());
    // Flipped bytes: a read error, a restore error, or a scene that runs; never a panic.
    for k in (8..bytes.len()).step_by(bytes.len() / 300 + 1) {
        let mut b = bytes.clone();
        b[k] ^= 0x5a;
        if let Ok(cp) = EventCheckpoint::from_bytes(&b) {
            if let Ok(mut s) = EventSimulation::from_checkpoint(cp) {
                let _ = s.run_steps(100);
            }
        }
    }
    let mut cp = sim.checkpoint();
    cp.queue[0].time = 1e9;
    assert!(EventSimulation::from_checkpoint(cp).is_err());
    let mut cp = sim.checkpoint();
    cp.disks.pop();
    assert!(EventSimulation::from_checkpoint(cp).is_err());
    let mut cp = sim.checkpoint();
    cp.params.box_length = f64::NAN;
    assert!(EventSimulation::from_checkpoint(cp).is_err());
    let mut cp = sim.checkpoint();
    cp.ids[1] = cp.ids[0];
    assert!(EventSimulation::from_checkpoint(cp).is_err());
    let mut cp = sim.checkpoint();
    let last = cp.ids.len() as u32 - 1;
    cp.ids.retain(|&k| k != last);
    assert!(EventSimulation::from_checkpoint(cp).is_err());
}

/// Whether the records are in cell order, row by row.
fn in_cell_order(sim: &EventSimulation) -> bool {
    let cells: Vec<usize> = sim.disks.iter().map(|d| sim.grid.index(d.cell)).collect();
    cells.windows(2).all(|w| w[0] <= w[1])
}

#[test]
fn the_records_are_sorted_into_cells_at_each_zero_of_the_offset() {
    let mut sim = sheared(0.3, 0.5, 20.82, 3);
    assert!(in_cell_order(&sim));
    assert_ne!(sim.ids, (0..sim.n_disks() as u32).collect::<Vec<_>>());
    while sim.time() < 2.5 {
        sim.step().unwrap();
    }
    assert!(
        !in_cell_order(&sim),
        "disks changed cells within the period"
    );
    sim.run_collisions_until(u64::MAX, u64::MAX, true).unwrap();
    assert!(close(sim.time(), 3.0) && in_cell_order(&sim));
}

#[test]
fn numbering_the_disks_otherwise_numbers_the_results_otherwise() {
    // The same disks listed in reverse: the records are sorted into the same cells, and each
    // disk's result comes out under its own number, bit for bit. Sums over all disks go in the
    // disks' order, so the kinetic sums may differ by rounding; the collisions' go in event
    // order and agree to the bit.
    let sim = sheared(0.4, 0.7, 15.0, 2);
    let s = sim.wrapped_state();
    let n = s.len();
    let rev = |v: &[f64]| v.iter().rev().copied().collect::<Vec<f64>>();
    let flipped = DiskState::new(rev(&s.x), rev(&s.y), rev(&s.u), rev(&s.v));
    let p = sim.params().clone();
    let mut a = EventSimulation::with_state(p.clone(), None, s, 0.0).unwrap();
    let mut b = EventSimulation::with_state(p, None, flipped, 0.0).unwrap();
    for sim in [&mut a, &mut b] {
        sim.run_collisions(100 * n as u64, u64::MAX).unwrap();
    }
    let (sa, sb) = (a.wrapped_state(), b.wrapped_state());
    assert!(a.time() > 3.0, "several zeros of the offset");
    for k in 0..n {
        let (i, j) = (k, n - 1 - k);
        assert_eq!(
            [sa.x[i], sa.y[i], sa.u[i], sa.v[i]].map(f64::to_bits),
            [sb.x[j], sb.y[j], sb.u[j], sb.v[j]].map(f64::to_bits),
            "disk {k}"
        );
    }
    let (ba, bb) = (a.take_batch(), b.take_batch());
    assert_eq!(
        format!("{:?}", ba.collisions),
        format!("{:?}", bb.collisions)
    );
    assert_eq!(
        (ba.steps, ba.zero_offset_instants),
        (bb.steps, bb.zero_offset_instants)
    );
    for (ka, kb) in ba.kinetic.iter().zip(bb.kinetic) {
        assert!((ka - kb).abs() <= 1e-12 * ka.abs(), "{ka} against {kb}");
    }
}

#[test]
fn profile_strips_are_the_time_average_at_fixed_times() {
    // A lattice moving with the mean flow plus C = (0.1, 0.05): nothing collides, every disk
    // drifts up through the strips (and through the top, where it comes back shifted) with
    // C_x(t) = 0.1 - 0.05 t. Fixed-time sampling of that motion against the exact strip sums.
    let (l, strips) = (12.0, 5);
    let mut disks = Vec::new();
    for i in 0..6 {
        for j in 0..6 {
            let (x, y) = (0.5 + 2.0 * i as f64, 0.5 + 2.0 * j as f64);
            disks.push(([x, y], [0.1 + y - l / 2.0, 0.05]));
        }
    }
    let mut sim = scene(l, 1.0, 0.5, 0.0, &disks);
    sim.observe(&ObserveSpec {
        profile_strips: Some(strips),
        ..Default::default()
    })
    .unwrap();
    while sim.time() < 30.0 {
        sim.step().unwrap();
    }
    let t_end = sim.time();
    let got = sim.take_profile().unwrap().sums;
    assert_eq!(sim.total_collisions(), 0);
    let k = 200_000;
    let mut want = vec![[0.0; 6]; strips];
    for q in 0..k {
        let t = (q as f64 + 0.5) * t_end / k as f64;
        let (cx, cy) = (0.1 - 0.05 * t, 0.05);
        for d in &disks {
            let y = (d.0[1] + cy * t).rem_euclid(l);
            let s = &mut want[((y / l * strips as f64) as usize).min(strips - 1)];
            for (o, f) in s.iter_mut().zip([1.0, cx, cy, cx * cx, cx * cy, cy * cy]) {
                *o += f * t_end / k as f64;
            }
        }
    }
    for (a, b) in got.iter().zip(&want) {
        for f in 0..6 {
            assert!(
                (a[f] - b[f]).abs() < 1e-4 * (1.0 + b[f].abs()),
                "{a:?} {b:?}"
            );
        }
    }
}

/// Kinetic stress (xx, yy), collisional stress (xx, yy), mean spin and mean w^2 per disk over
/// a batch, in units of the cell: sum / (L^2 duration) and / (n duration).
fn stresses(b: &BatchStats, n: usize, l: f64) -> [f64; 6] {
    let (a, t) = (l * l * b.duration, b.duration * n as f64);
    let m = &b.collisions.impulse_moment;
    [
        b.kinetic[0] / a,
        b.kinetic[2] / a,
        m[0] / a,
        m[3] / a,
        b.spin[0] / t,
        b.spin[1] / t,
    ]
}

/// The batch of an overlap run over [20, 220] (after 20 units of warm-up).
fn overlap_batch<L: crate::physics::laws::ContactLaw>(
    mut ov: crate::engine::overlap::Simulation<L>,
) -> BatchStats {
    for t in [20.0, 220.0] {
        ov.take_batch();
        while ov.time() < t {
            ov.step().unwrap();
        }
    }
    ov.take_batch()
}

#[test]
fn rough_and_sized_flows_agree_with_the_overlap_method() {
    // Kinetic and collisional stresses and the spin moments of the two strategies on the same
    // scene and initial state, the overlap method with a fine tolerance (0.002 d), over 200 /
    // gamma: within 10% (they differed by 0.5 to 7%; both runs are deterministic).
    use crate::engine::overlap::Simulation;
    for rough in [false, true] {
        let mut p = if rough {
            Params::new(0.3, 0.7, 20.0)
        } else {
            bidisperse(0.3, 0.7, 20.0, 0)
        };
        p.seed = 11;
        p.tolerance = 0.002;
        let (n, l) = (p.n_disks(), p.box_length);
        let (mut ev, ov) = if rough {
            (
                EventSimulation::new_rough(p.clone(), None, 0.5, 0.3).unwrap(),
                overlap_batch(Simulation::new_rough(p.clone(), 0.5, 0.3).unwrap()),
            )
        } else {
            (
                EventSimulation::new(p.clone(), None).unwrap(),
                overlap_batch(Simulation::new(p.clone()).unwrap()),
            )
        };
        for t in [20.0, 220.0] {
            ev.take_batch();
            while ev.time() < t {
                ev.step().unwrap();
            }
        }
        let (a, b) = (stresses(&ev.take_batch(), n, l), stresses(&ov, n, l));
        for k in 0..6 {
            assert!(
                (a[k] - b[k]).abs() <= 0.1 * b[k].abs(),
                "rough {rough}, {k}: {a:?} {b:?}"
            );
        }
        assert_eq!(a[4] == 0.0, !rough);
    }
}
