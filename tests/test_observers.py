"""Measurements switched on by name: what they measure, that they change nothing else, and
that they survive checkpoints."""

import math

import numpy as np
import pytest

import granshear as gs
from granshear.observers import PairCorrelationMeasure, VelocityDistributionMeasure

ALL = ("stress", "pair_correlation", "velocity_distribution", "snapshots", "collisions")


@pytest.fixture(scope="module")
def measured():
    return gs.simulate(nu=0.3, e=0.5, L=20.82, seed=1, collisions_per_disk=150, measure=ALL)


def test_nothing_is_measured_unless_asked():
    r = gs.simulate(nu=0.3, e=0.5, L=20.82, seed=1, collisions_per_disk=30)
    assert r.measurements == {} and r.pair_correlation is None and r.snapshots is None


def test_observers_do_not_change_the_flow(measured):
    plain = gs.simulate(nu=0.3, e=0.5, L=20.82, seed=1, collisions_per_disk=150)
    assert np.array_equal(plain.positions, measured.positions)
    assert np.array_equal(plain.stress.total, measured.stress.total)


def test_pair_correlation_of_uncorrelated_points_is_one():
    rng = np.random.default_rng(3)
    m = PairCorrelationMeasure(r_max=4.0, dr=0.5, n_angles=6)
    st = m.new_accumulator()
    L = 40.0
    for _ in range(20):
        m.sample(st, rng.uniform(0, L, (800, 2)), np.zeros((800, 2)), 0.0, L, 1.0)
    g = m.summarize(st, L=L).g
    assert np.all(np.abs(g - 1.0) < 0.1), g


def test_pair_correlation_of_the_flow(measured):
    pc = measured.pair_correlation
    assert pc.g.shape == (len(pc.r), len(pc.theta_deg)) and pc.n_samples >= 10
    assert np.all(pc.g_r[pc.r < 0.9] == 0.0)  # no pair much closer than a diameter
    assert pc.g_r[np.argmin(np.abs(pc.r - 1.025))] > 1.5  # the contact peak
    assert abs(pc.g_r[-10:].mean() - 1.0) < 0.1  # uncorrelated far away
    # Shear makes it anisotropic: more contacts along the compressive axis (135 deg) than
    # along the extensional one (45 deg).
    ring = (pc.r > 0.95) & (pc.r < 1.1)
    g_ring = pc.g[ring].mean(axis=0)
    assert g_ring[np.argmin(np.abs(pc.theta_deg - 135))] > g_ring[
        np.argmin(np.abs(pc.theta_deg - 45))]


def test_velocity_distribution_of_gaussian_velocities():
    rng = np.random.default_rng(4)
    m = VelocityDistributionMeasure()
    st = m.new_accumulator()
    for _ in range(10):
        vel = rng.normal(0, 0.3, (5000, 2))
        pos = np.column_stack([rng.uniform(0, 10, 5000), np.full(5000, 5.0)])  # y = L/2
        m.sample(st, pos, vel, 0.0, 10.0, 1.0)
    vd = m.summarize(st, L=10.0)
    width = vd.x[1] - vd.x[0]
    assert vd.p_x.sum() * width == pytest.approx(1.0)
    assert vd.flatness_x == pytest.approx(3.0, abs=0.1)
    assert vd.flatness_y == pytest.approx(3.0, abs=0.1)
    peak = 1 / math.sqrt(2 * math.pi)
    assert vd.p_x[len(vd.x) // 2] == pytest.approx(peak, rel=0.05)


def test_velocity_distribution_and_collisions_of_the_flow(measured):
    vd = measured.velocity_distribution
    assert 2.5 < vd.flatness_x < 5 and 2.5 < vd.flatness_y < 5
    cs = measured.collision_statistics
    assert cs.rate_per_disk == pytest.approx(measured.collisions_per_disk
                                             / measured.periods[-1].duration, rel=1e-9)
    assert cs.repeat_fraction == pytest.approx(measured.repeat_fraction)
    width = np.diff(np.log(cs.impact_speed)).mean()
    assert (cs.impact_density * cs.impact_speed * width).sum() == pytest.approx(1.0, rel=0.05)


def test_snapshots_are_at_zero_offset(measured):
    snap = measured.snapshots
    t = snap.times
    assert snap.positions.shape == (len(t), measured.n_disks, 2)
    np.testing.assert_allclose(t - np.round(t), 0.0, atol=1e-9)  # gamma t integer: D = 0
    assert np.all((snap.positions >= 0) & (snap.positions < measured.L))


def test_observers_survive_checkpoint_and_resume(tmp_path):
    kw = dict(nu=0.3, e=0.5, L=20.82, seed=2, collisions_per_disk=40, measure=ALL)
    a = gs.simulate(**kw)
    gs.simulate(**kw, checkpoint=tmp_path / "o.gsc")
    b = gs.resume(tmp_path / "o.gsc")
    assert np.array_equal(a.pair_correlation.g, b.pair_correlation.g)
    assert np.array_equal(a.snapshots.positions, b.snapshots.positions)
    assert np.array_equal(a.collision_statistics.impact_density,
                          b.collision_statistics.impact_density)


def test_profile_and_the_kinetic_stress_against_it():
    r = gs.simulate(nu=0.3, e=0.2, L=41.63, seed=1, collisions_per_disk=150,
                    measure=("stress", gs.ProfileMeasure(strips=16)))
    p = r.profile
    assert p.y.shape == p.u.shape == p.nu.shape == (16,)
    # Against the imposed profile the strip sums give back the run's kinetic stress exactly.
    np.testing.assert_allclose(p.kinetic_stress_imposed, r.stress.kinetic, rtol=1e-9)
    assert p.nu.mean() == pytest.approx(r.nu, rel=1e-9)
    # Removing each strip's own mean can only lower the normal stresses.
    assert p.kinetic_stress[0, 0] <= p.kinetic_stress_imposed[0, 0]
    assert p.kinetic_stress[1, 1] <= p.kinetic_stress_imposed[1, 1]
    # The measured profile follows the imposed one (to a fraction of gamma L here).
    assert np.abs(p.u - p.u_imposed).max() < 0.1 * r.L


def test_a_pair_correlation_wider_than_half_the_cell_is_refused_before_the_run():
    with pytest.raises(gs.ParameterError, match="r_max = 5.0 is out of range"):
        gs.simulate(nu=0.3, e=0.5, L=8.0, measure=("pair_correlation",), progress=False)
