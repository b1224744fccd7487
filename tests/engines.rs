//! Every strategy behind the one engine interface: each combination of strategy, contact law,
//! sizes and observers either runs (finite sums, every observer fed) or is refused by
//! `Scene::validate` with a reason; a checkpoint continues bit for bit; and small scenes with
//! the parallel paths forced on give the same bits on 1, 2 and 3 threads.

use granshear::engine::{build, restore, Engine, Start, Stop, Stopped};
use granshear::observe::spectrum::SpectrumConfig;
use granshear::observe::ObserveSpec;
use granshear::params::Sizes;
use granshear::physics::sums::BatchStats;
use granshear::scene::{Law, Scene, Strategy};
use granshear::{Correction, Error, Params};

const STRATEGIES: [Strategy; 3] = [
    Strategy::Overlap,
    Strategy::Soft {
        contact_time: 0.01,
        steps_per_contact: 20.0,
    },
    Strategy::Event { tc: None },
];
const LAWS: [Law; 2] = [
    Law::Smooth,
    Law::Rough {
        friction: 0.5,
        tangential_restitution: 0.4,
    },
];
const SIZES: [Sizes; 2] = [
    Sizes::Mono,
    Sizes::Bidisperse {
        ratio: 1.4,
        fraction: 0.5,
    },
];

fn every_observer() -> ObserveSpec {
    ObserveSpec {
        spectrum: Some(SpectrumConfig {
            grid: 16,
            filter_half_width: 3,
            ic: 1.0,
            exact: false,
        }),
        impacts: true,
        profile_strips: Some(8),
    }
}

fn scene(strategy: Strategy, law: Law, sizes: Sizes) -> Scene {
    let mut p = Params::new(0.3, 0.7, 12.0);
    p.seed = 3;
    p.sizes = sizes;
    Scene {
        params: p,
        law,
        strategy,
    }
}

/// Run to the zero-offset instants `strain_units` times, taking a batch at each.
fn run(engine: &mut dyn Engine, strain_units: usize) -> Vec<BatchStats> {
    let stop = Stop {
        collisions: u64::MAX,
        max_steps: 10_000_000,
        at_zero_offset: true,
    };
    (0..strain_units)
        .map(|_| {
            assert_eq!(engine.advance(stop).unwrap(), Stopped::ZeroOffset);
            engine.take_batch()
        })
        .collect()
}

fn finite(b: &BatchStats) -> bool {
    let c = &b.collisions;
    b.duration > 0.0
        && b.kinetic
            .iter()
            .chain(&c.impulse_moment)
            .chain(&b.spin)
            .all(|x| x.is_finite())
}

#[test]
fn every_combination_runs_or_is_refused_with_a_reason() {
    for strategy in STRATEGIES {
        for law in LAWS {
            for sizes in SIZES {
                let s = scene(strategy, law, sizes);
                let what = format!("{} {law:?} {sizes:?}", strategy.name());
                let s = match s.validate() {
                    Ok(s) => s,
                    Err(Error::Unsupported { name, reason }) => {
                        // The one refusal: soft disks have no tangential spring.
                        assert!(matches!(strategy, Strategy::Soft { .. }), "{what}");
                        assert!(matches!(law, Law::Rough { .. }), "{what}");
                        assert_eq!(name, "contact");
                        assert!(reason.contains("tangential spring"), "{reason}");
                        continue;
                    }
                    Err(e) => panic!("{what}: {e}"),
                };
                let mut engine = build(&s, Start::default(), &every_observer()).unwrap();
                assert_eq!(engine.strategy(), strategy.name());
                let batches = run(engine.as_mut(), 5);
                let total = batches.iter().fold(BatchStats::default(), |a, b| a + *b);
                assert!(batches.iter().all(finite), "{what}");
                assert!(
                    total.collisions.count > 50,
                    "{what}: {}",
                    total.collisions.count
                );
                assert_eq!(total.zero_offset_instants, 5, "{what}");
                let state = engine.state();
                assert_eq!(state.w.is_empty(), law == Law::Smooth, "{what}");
                assert_eq!(state.d.is_empty(), sizes == Sizes::Mono, "{what}");
                if law != Law::Smooth {
                    assert!(total.spin[1] > 0.0, "{what}: spins integrated");
                }
                assert_eq!(engine.take_spectrum().unwrap().n_snapshots, 5, "{what}");
                let impacts = engine.take_impacts().unwrap();
                let seen: u64 = impacts.counts.iter().sum::<u64>() + impacts.under + impacts.over;
                assert!(seen > 0, "{what}: impacts recorded");
                let profile = engine.take_profile().unwrap();
                let held: f64 = profile.sums.iter().map(|s| s[0]).sum();
                // The strips hold every disk's mass for the whole time.
                let mass: f64 = (0..state.len()).map(|k| state.mass(k)).sum();
                let time: f64 = batches.iter().map(|b| b.duration).sum();
                assert!((held - mass * time).abs() < 1e-9 * mass * time, "{what}");
            }
        }
    }
}

/// The profile's strips hold the whole kinetic stress: summed over the strips, their time
/// integrals of m C C are the batch's kinetic sums, for every strategy and for the overlap
/// strategy's contact-time correction too (whose disks fly the rest of a step with their new
/// velocities).
#[test]
fn the_profile_strips_add_up_to_the_kinetic_stress() {
    let corrected = |law, sizes| {
        let mut s = scene(Strategy::Overlap, law, sizes);
        s.params.correction = Correction::ContactTime;
        ("overlap, contact_time", s)
    };
    let mut scenes = vec![
        corrected(Law::Smooth, Sizes::Mono),
        corrected(LAWS[1], SIZES[1]),
    ];
    for strategy in STRATEGIES {
        scenes.push((strategy.name(), scene(strategy, Law::Smooth, SIZES[1])));
    }
    for (what, s) in scenes {
        let s = s.validate().unwrap();
        let spec = ObserveSpec {
            profile_strips: Some(8),
            ..ObserveSpec::default()
        };
        let mut engine = build(&s, Start::default(), &spec).unwrap();
        let batches = run(engine.as_mut(), 3);
        let kinetic = batches.iter().fold([0.0; 3], |mut k, b| {
            (0..3).for_each(|f| k[f] += b.kinetic[f]);
            k
        });
        let profile = engine.take_profile().unwrap();
        let scale = kinetic[0] + kinetic[2];
        for f in 0..3 {
            let strips: f64 = profile.sums.iter().map(|s| s[3 + f]).sum();
            assert!(
                (strips - kinetic[f]).abs() < 1e-9 * scale,
                "{what}: component {f}: strips {strips}, batches {}",
                kinetic[f]
            );
        }
    }
}

#[test]
fn every_engine_resumes_bit_for_bit() {
    for strategy in STRATEGIES {
        for (law, sizes) in [(Law::Smooth, Sizes::Mono), (LAWS[1], SIZES[1])] {
            let Ok(s) = scene(strategy, law, sizes).validate() else {
                continue;
            };
            let mut a = build(&s, Start::default(), &every_observer()).unwrap();
            run(a.as_mut(), 1);
            let stop = Stop {
                collisions: 300,
                max_steps: u64::MAX,
                at_zero_offset: false,
            };
            a.advance(stop).unwrap();
            let mut b = restore(&a.checkpoint()).unwrap();
            for e in [&mut a, &mut b] {
                e.advance(stop).unwrap();
                run(e.as_mut(), 1);
            }
            let what = format!("{} {law:?}", strategy.name());
            assert_eq!(a.take_batch(), b.take_batch(), "{what}");
            assert_eq!(a.state(), b.state(), "{what}");
            assert_eq!(a.take_spectrum(), b.take_spectrum(), "{what}");
            assert_eq!(a.take_impacts(), b.take_impacts(), "{what}");
            assert_eq!(a.take_profile(), b.take_profile(), "{what}");
            assert_eq!(a.diagnostics(), b.diagnostics(), "{what}");
        }
    }
}

#[test]
fn small_scenes_on_the_parallel_paths_give_the_same_bits_on_one_to_three_threads() {
    let old = granshear::set_parallel_min_disks(0);
    for strategy in [STRATEGIES[0], STRATEGIES[1]] {
        for law in LAWS {
            let Ok(s) = scene(strategy, law, SIZES[1]).validate() else {
                continue;
            };
            let outcome = |threads: usize| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let mut e = build(&s, Start::default(), &every_observer()).unwrap();
                let batches = pool.install(|| run(e.as_mut(), 2));
                (batches, e.state(), e.take_impacts(), e.take_profile())
            };
            let one = outcome(1);
            assert!(
                one == outcome(2) && one == outcome(3),
                "{}",
                strategy.name()
            );
        }
    }
    granshear::set_parallel_min_disks(old);
}
