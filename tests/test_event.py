"""The event-driven method (``_core.Simulation`` of a scene with strategy "event", SPEC section
7) through the Python API: conservation laws, exact two-body outcomes, stresses against the
overlap method, the TC rule, determinism, and the same face as the overlap method."""

import math

import numpy as np
import pytest
from helpers import core_sim, from_state, peculiar_velocities
from hypothesis import given, settings
from hypothesis import strategies as st

import granshear as gs
from granshear import _core


def make(positions, velocities, *, L=10.0, tc=None, **kw):
    return from_state(positions, velocities, L=L, tc=tc, strategy="event", **kw)


def peculiar(sim, L, gamma):
    return peculiar_velocities(sim.positions(), sim.velocities(), L, gamma)


def min_distance(sim, L):
    """Smallest centre distance over all pairs, through the sliding images (SPEC 2)."""
    p = sim.positions()
    d = p[:, None, :] - p[None, :, :]
    dx, dy = d[..., 0], d[..., 1]
    up, down = dy > L / 2, dy < -L / 2
    dx = dx - sim.offset * up + sim.offset * down
    dy = dy - L * up + L * down
    dx -= L * np.round(dx / L)
    r = np.hypot(dx, dy)
    np.fill_diagonal(r, np.inf)
    return r.min()


def event_stresses(nu, e, L, seed, warmup=300, collisions_per_disk=4000, batches=10):
    """Kinetic and collisional stress T* of the event-driven method, as `simulate` computes
    them (ratios of time integrals), with the batch means' standard error of the total."""
    sim = core_sim(strategy="event", nu=nu, e=e, L=L, seed=seed)
    n = sim.n_disks
    sim.run_collisions(warmup * n // 2)
    sim.take_batch()
    scale = math.pi / 4 / L**2
    kin, col = [], []
    for _ in range(batches):
        assert sim.run_collisions(collisions_per_disk * n // 2 // batches)
        b = sim.take_batch()
        kx, kxy, ky = b.kinetic
        kin.append(np.array([[kx, kxy], [kxy, ky]]) * scale / b.duration)
        col.append(np.array(b.impulse_moment).reshape(2, 2) * scale / b.duration)
    total = np.array(kin) + np.array(col)
    return np.mean(kin, 0), np.mean(col, 0), total.std(0, ddof=1) / math.sqrt(batches)


def test_energy_is_conserved_exactly_for_e1_without_shear():
    sim = core_sim(strategy="event", nu=0.4, e=1.0, L=20.0,
                                gamma=0.0, seed=3, initial_fluctuation=1.0)
    e0 = sim.peculiar_energy()
    assert sim.run_collisions(100_000)
    assert abs(sim.peculiar_energy() / e0 - 1.0) < 1e-12


@settings(max_examples=25, deadline=None)
@given(nu=st.floats(0.05, 0.7), e=st.floats(0.0, 1.0), L=st.floats(4.0, 30.0),
       seed=st.integers(0, 2**32))
def test_peculiar_momentum_is_conserved_and_disks_never_overlap(nu, e, L, seed):
    try:
        sim = core_sim(strategy="event", nu=nu, e=e, L=L, seed=seed)
    except gs.ParameterError:
        return  # too few disks, or not placeable in so small a cell
    # Over 20 strain units: sum C_x drifts at -gamma sum C_y, which is zero only to rounding.
    while sim.time < 20.0 and sim.steps < 40_000:
        sim.run_steps(4000)
        px, py = sim.peculiar_momentum()
        scale = np.abs(peculiar(sim, L, 1.0)).sum()
        assert abs(px) / scale < 1e-12 and abs(py) / scale < 1e-12
        assert min_distance(sim, L) > 1.0 - 1e-9
    assert sim.collisions > 0 or nu < 0.2


@settings(max_examples=60, deadline=None)
@given(angle=st.floats(0, 2 * math.pi), e=st.floats(0, 1), speed=st.floats(0.3, 2.0),
       tx=st.floats(-0.5, 0.5))
def test_two_disk_collision_is_exact(angle, e, speed, tx):
    """Two disks 1.2 apart, approaching (they cannot miss): they touch at the root of
    |r + g s| = 1 and leave with the exact outcome of the impulse rule along the line of
    centres at contact."""
    k = np.array([math.cos(angle), math.sin(angle)])
    t = np.array([-k[1], k[0]])
    ri = np.array([5.0, 5.0])
    rj = ri + 1.2 * k
    ci = speed * k + tx * t
    cj = -speed * k
    sim = make([ri, rj], [ci, cj], e=e, gamma=0.0)
    assert sim.run_collisions(1, 100)
    r, g = ri - rj, ci - cj
    b, c = r @ g, r @ r - 1.0
    s = (-b - math.sqrt(b * b - (g @ g) * c)) / (g @ g)
    assert sim.time == pytest.approx(s, rel=1e-12, abs=1e-12)
    kk = (rj + s * cj) - (ri + s * ci)
    kk /= np.linalg.norm(kk)
    p = 0.5 * (1 + e) * ((ci - cj) @ kk) * kk
    vel = sim.velocities()
    np.testing.assert_allclose(vel[0], ci - p, atol=1e-12)
    np.testing.assert_allclose(vel[1], cj + p, atol=1e-12)
    assert sim.collisions == 1


@settings(max_examples=30, deadline=None)
@given(offset=st.floats(0.0, 9.99), angle=st.floats(0.3, math.pi - 0.3), e=st.floats(0, 1))
def test_pair_across_sliding_boundary_collides_as_in_interior(offset, angle, e):
    """Disks 0, 1 straddle the top/bottom boundary (1 seen through its upper image), 1.1 apart
    and approaching fast enough that the shear cannot make them miss; disks 2, 3 are the same
    pair with the same peculiar velocities in the interior. The two pairs meet at the same
    instant with the same change of peculiar velocity."""
    L, gamma = 10.0, 1.0
    k = np.array([math.cos(angle), math.sin(angle)])  # from i up to j
    ci, cj = 1.5 * k + [0.2, 0.0], -1.5 * k - [0.1, 0.0]
    ri = np.array([2.0, L - 0.3])
    rj_image = ri + 1.1 * k  # above the top: y > L
    rj = np.array([(rj_image[0] - offset) % L, rj_image[1] - L])
    si, sj = np.array([6.5, 3.0]), np.array([6.5, 3.0]) + 1.1 * k
    pos = np.array([ri, rj, si, sj])
    c = np.array([ci, cj, ci, cj])
    vel = c.copy()
    vel[:, 0] += gamma * (pos[:, 1] - L / 2)
    sim = make(pos, vel, L=L, gamma=gamma, offset=offset, e=e)
    assert sim.run_collisions(1, 1000)
    t1 = sim.time
    assert sim.run_collisions(2, 1000)
    assert sim.time == pytest.approx(t1, abs=1e-12)
    # The peculiar velocity changes in flight by -gamma v t (as for any free disk); compare
    # the two pairs, which have the same vertical velocities.
    dc = peculiar(sim, L, gamma)
    np.testing.assert_allclose(dc[0], dc[2], atol=1e-12)
    np.testing.assert_allclose(dc[1], dc[3], atol=1e-12)
    assert not np.allclose(dc[0], c[0] - [gamma * c[0, 1] * sim.time, 0.0])


def test_stresses_agree_with_the_overlap_method_at_a_small_tolerance():
    """The overlap method's error shrinks with its tolerance: at 0.1% of d its stresses are
    those of exact hard disks to within the statistics (about 2% here)."""
    nu, e, L = 0.3, 0.5, 20.82
    kin, col, err = event_stresses(nu, e, L, seed=1)
    total = kin + col
    r = gs.simulate(nu=nu, e=e, L=L, tolerance=0.001, seed=1, collisions_per_disk=1000,
                    progress=False)
    for i, j in ((0, 0), (1, 1), (1, 0)):
        assert total[i, j] == pytest.approx(r.stress.total[i, j], rel=0.05)
        assert kin[i, j] == pytest.approx(r.stress.kinetic[i, j], rel=0.05)
        assert col[i, j] == pytest.approx(r.stress.collisional[i, j], rel=0.05)
    assert err[0, 0] < 0.02 * total[0, 0]
    assert total[1, 0] < 0 < total[0, 0]


def test_tc_rule_lets_a_perfectly_inelastic_dense_flow_finish():
    sim = core_sim(strategy="event", nu=0.6, e=0.0, L=20.82, seed=1)
    n = sim.n_disks
    for _ in range(4):
        t0 = sim.time
        fired = sim.diagnostics().tc_fired
        assert sim.run_collisions(50 * n, max_steps=1000 * n)
        b = sim.take_batch()
        assert sim.time - t0 > 1.0  # time goes on: no collapse
        assert 0 < sim.diagnostics().tc_fired - fired < b.collisions
    assert min_distance(sim, 20.82) > 1.0 - 1e-9
    assert sim.diagnostics().tc == pytest.approx(1e-6)


def test_runs_are_deterministic_whatever_the_chunks_and_reads():
    def run(chunk, read):
        sim = core_sim(strategy="event", nu=0.45, e=0.7, L=20.82,
                                    seed=9)
        batches = []
        for _ in range(60_000 // chunk):
            sim.run_collisions(10**9, max_steps=chunk)
            if read:
                batches.append(sim.take_batch())
                sim.positions()
        return sim.positions(), sim.velocities(), sim.time, sim.collisions, batches

    a, b, c = run(20_000, False), run(20_000, False), run(6_000, True)
    for x, y in ((a, b), (a, c)):
        assert np.array_equal(x[0], y[0]) and np.array_equal(x[1], y[1])
        assert x[2] == y[2] and x[3] == y[3]
    assert sum(bb.collisions for bb in c[4]) == c[3]


def test_same_face_as_the_overlap_simulation():
    kw = dict(nu=0.3, e=0.5, L=12.0, seed=2)
    ev = core_sim(strategy="event", threads=3, **kw)
    ov = core_sim(threads=1, **kw)
    assert (ev.strategy, ov.strategy) == ("event", "overlap")
    np.testing.assert_array_equal(ev.positions(), ov.positions())  # same initial state
    np.testing.assert_array_equal(ev.velocities(), ov.velocities())
    assert ev.run_collisions(1000) and ev.collisions == 1000
    b = ev.take_batch()
    assert isinstance(b, _core.Batch) and b.as_dict().keys() == _core.Batch().as_dict().keys()
    assert b.steps == ev.steps and b.first_contacts == b.collisions == 1000
    assert b.overlap_all == b.overlap_max == 0.0
    assert b.zero_offset_instants == math.floor(ev.time)
    d = ev.diagnostics()
    assert isinstance(d, _core.EventDiagnostics) and d.events == ev.steps
    assert isinstance(ov.diagnostics(), _core.OverlapDiagnostics)
    # Asked for 3, but the event-driven strategy runs on one thread.
    assert ev.threads == 1 and ev.n_disks == ov.n_disks and 0 <= ev.offset < 12.0
    assert ev.take_spectrum() is None
    # The spectrum, when asked for, takes a snapshot at every zero of the offset.
    sp = core_sim(strategy="event", spectrum_grid=16, **kw)
    sp.run_collisions(1000)
    power, sigma2, snapshots = sp.take_spectrum()
    assert power.shape == (16, 16) and sigma2 > 0 and snapshots == math.floor(sp.time)


def test_checkpoint_continues_bit_for_bit():
    kw = dict(strategy="event", nu=0.45, e=0.7, L=20.82, seed=9)
    a = core_sim(**kw)
    a.run_collisions(20_000)
    b = _core.Simulation.from_checkpoint(a.checkpoint_bytes())
    for sim in (a, b):
        sim.run_collisions(20_000)
    assert np.array_equal(a.positions(), b.positions()) and a.take_batch() == b.take_batch()


def test_bad_input_raises_named_errors():
    kw = dict(nu=0.3, e=0.5, L=12.0, strategy="event")
    with pytest.raises(gs.ParameterError, match="tc"):
        core_sim(tc=-1.0, **kw)
    with pytest.raises(gs.ParameterError, match="^tc = "):
        gs.Scene(tc=-1.0, **kw)
    with pytest.raises(gs.ParameterError, match="nu"):
        core_sim(**dict(kw, nu=0.95))
    with pytest.raises(ValueError, match="threads"):
        core_sim(threads=0, **kw)
    with pytest.raises(ValueError, match="together"):
        core_sim(positions=np.zeros((2, 2)), **kw)
    with pytest.raises(gs.ParameterError, match="offset"):
        make([[1.0, 1.0], [3.0, 3.0]], [[0.0, 0.0], [0.0, 0.0]], offset=10.0)
    with pytest.raises(gs.SimulationError):
        make([[1.0, 1.0], [3.0, np.nan]], [[0.0, 0.0], [0.0, 0.0]])
    # Nothing moves and nothing slides: no event can happen. Waiting for collisions is an
    # error that says so; stepping just returns.
    still = make([[1.0, 1.0], [3.0, 3.0]], [[0.0, 0.0], [0.0, 0.0]], gamma=0.0)
    with pytest.raises(gs.SimulationError, match="nothing moves"):
        still.run_collisions(1)
    still.run_steps(10)
    assert still.collisions == 0
