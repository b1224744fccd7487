"""Physics of the overlap stepper through the Python API: conservation laws, exact two-body
outcomes, the sliding boundary, determinism."""

import math

import numpy as np
import pytest
from helpers import core_sim, dt, from_state, peculiar_velocities
from hypothesis import given, settings
from hypothesis import strategies as st

import granshear as gs
from granshear import _core


def make(positions, velocities, *, L=10.0, threads=1, **kw):
    return from_state(positions, velocities, L=L, threads=threads, **kw)


def peculiar(sim, L, gamma):
    return peculiar_velocities(sim.positions(), sim.velocities(), L, gamma)


@settings(max_examples=25, deadline=None)
@given(nu=st.floats(0.05, 0.7), e=st.floats(0.0, 1.0), L=st.floats(4.0, 30.0),
       seed=st.integers(0, 2**32))
def test_peculiar_momentum_is_conserved(nu, e, L, seed):
    try:
        sim = core_sim(nu=nu, e=e, L=L, seed=seed, threads=1)
    except gs.ParameterError:
        return  # too few disks, or not placeable in so small a cell
    sim.run_steps(400)
    px, py = sim.peculiar_momentum()
    # Momentum scale: sum over disks of |C| + gamma L / 2, the lab-frame velocities (positions
    # round to ulp(L) each step, which moves sum C_x by gamma ulp(L) even in free flight).
    scale = (np.abs(peculiar(sim, L, 1.0)).sum(axis=1) + L / 2).sum()
    assert sim.collisions > 0 or nu < 0.2
    assert abs(px) / scale < 1e-12 and abs(py) / scale < 1e-12


def test_energy_is_conserved_for_e1_without_shear():
    sim = core_sim(nu=0.4, e=1.0, L=20.0, gamma=0.0,
                           seed=3, initial_fluctuation=1.0, threads=1)
    e0 = sim.peculiar_energy()
    sim.run_steps(3000)
    assert sim.collisions > 10_000
    assert abs(sim.peculiar_energy() / e0 - 1.0) < 1e-12


def test_inelastic_collisions_lose_energy_without_shear():
    sim = core_sim(nu=0.4, e=0.8, L=20.0, gamma=0.0,
                           seed=3, initial_fluctuation=1.0, threads=1)
    e0 = sim.peculiar_energy()
    sim.run_steps(500)
    assert sim.peculiar_energy() < 0.9 * e0


@settings(max_examples=60, deadline=None)
@given(angle=st.floats(0, 2 * math.pi), e=st.floats(0, 1), speed=st.floats(0.1, 2.0),
       tx=st.floats(-1, 1))
def test_two_disk_collision_is_exact(angle, e, speed, tx):
    """Two overlapping, approaching disks: after one step their velocities are the exact
    outcome of the impulse rule along the line of centres at detection."""
    k = np.array([math.cos(angle), math.sin(angle)])
    t = np.array([-k[1], k[0]])
    ri = np.array([5.0, 5.0])
    rj = ri + 0.995 * k
    ci = speed * k + tx * t
    cj = -speed * k
    sim = make([ri, rj], [ci, cj], e=e, gamma=0.0)
    step = dt(sim)
    sim.run_steps(1)
    ri1, rj1 = ri + step * ci, rj + step * cj
    kk = (rj1 - ri1) / np.linalg.norm(rj1 - ri1)
    gk = (ci - cj) @ kk
    assert gk > 0
    p = 0.5 * (1 + e) * gk * kk
    vel = sim.velocities()
    np.testing.assert_allclose(vel[0], ci - p, atol=1e-12)
    np.testing.assert_allclose(vel[1], cj + p, atol=1e-12)
    assert sim.collisions == 1


@settings(max_examples=60, deadline=None)
@given(angle=st.floats(0, 2 * math.pi), e=st.floats(0, 1), speed=st.floats(0.1, 2.0),
       tx=st.floats(-1, 1), depth=st.floats(0.0005, 0.01))
def test_contact_time_correction_gives_the_exact_two_disk_outcome(angle, e, speed, tx, depth):
    """correction="contact_time": after the step that finds two disks overlapping, velocities
    and positions are those of the exact collision at the instant they touched (the
    event-driven outcome), not those of an impulse at the end of the step."""
    k = np.array([math.cos(angle), math.sin(angle)])
    t = np.array([-k[1], k[0]])
    ci, cj = speed * k + tx * t, -speed * k
    step = dt(make([[2.0, 2.0], [8.0, 8.0]], [ci, cj], e=e, gamma=0.0,
                   correction="contact_time"))
    # Start them so that they touch `depth` (in d, along g) before the end of the first step.
    g = ci - cj
    tau_true = depth / np.linalg.norm(g)
    ri = np.array([5.0, 5.0])
    # The contact point r_i - r_j = -k at time step - tau_true.
    rj = ri + k + (step - tau_true) * g
    sim = make([ri, rj], [ci, cj], e=e, gamma=0.0, correction="contact_time")
    assert dt(sim) == step
    sim.run_steps(1)
    gk = g @ k
    assert gk > 0 and sim.collisions == 1
    p = 0.5 * (1 + e) * gk * k
    vel = sim.velocities()
    np.testing.assert_allclose(vel[0], ci - p, atol=1e-12)
    np.testing.assert_allclose(vel[1], cj + p, atol=1e-12)
    at_contact = (ri + (step - tau_true) * ci, rj + (step - tau_true) * cj)
    exact = (at_contact[0] + tau_true * (ci - p), at_contact[1] + tau_true * (cj + p))
    np.testing.assert_allclose(sim.positions(), np.array(exact), atol=1e-11)


@pytest.mark.parametrize("direction", [+1, -1])
def test_wrap_keeps_peculiar_velocity(direction):
    L, gamma = 10.0, 1.0
    y0 = L - 0.05 if direction > 0 else 0.05
    pos = [[3.0, y0], [7.0, 5.0]]
    c = np.array([[0.3, direction * 2.0], [0.0, 0.0]])
    vel = c.copy()
    vel[:, 0] += gamma * (np.array(pos)[:, 1] - L / 2)
    sim = make(pos, vel, gamma=gamma, offset=3.7)
    sim.run_steps(5)
    y = sim.positions()[0, 1]
    assert (y < 1.0) if direction > 0 else (y > L - 1.0)  # it went through
    # In free flight C_x drifts by -gamma v t (u is constant while y changes); the wrap itself
    # must add nothing to that.
    expect = c[0] - [gamma * c[0, 1] * sim.time, 0.0]
    np.testing.assert_allclose(peculiar(sim, L, gamma)[0], expect, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(offset=st.floats(0.0, 9.99), angle=st.floats(0.3, math.pi - 0.3), e=st.floats(0, 1))
def test_pair_across_sliding_boundary_collides_as_in_interior(offset, angle, e):
    """Disks 0, 1 straddle the top/bottom boundary (1 is seen through its upper image); disks 2,
    3 are the same pair, same peculiar velocities, in the interior."""
    L, gamma = 10.0, 1.0
    k = np.array([math.cos(angle), math.sin(angle)])  # from i up to j
    ci, cj = np.array([0.2, 0.5]), np.array([-0.1, -0.6])
    ri = np.array([2.0, L - 0.2])
    rj_image = ri + 0.99 * k  # above the top: y > L
    rj = np.array([(rj_image[0] - offset) % L, rj_image[1] - L])
    si, sj = np.array([6.5, 4.0]), np.array([6.5, 4.0]) + 0.99 * k
    pos = np.array([ri, rj, si, sj])
    c = np.array([ci, cj, ci, cj])
    vel = c.copy()
    vel[:, 0] += gamma * (pos[:, 1] - L / 2)
    sim = make(pos, vel, L=L, gamma=gamma, offset=offset, e=e)
    sim.run_steps(1)
    dc = peculiar(sim, L, gamma) - c
    assert sim.collisions == 2
    np.testing.assert_allclose(dc[0], dc[2], atol=1e-12)
    np.testing.assert_allclose(dc[1], dc[3], atol=1e-12)


def test_deterministic_across_thread_counts():
    """24,000 disks, enough for the parallel paths (flight, search, impulse pass): 1 and 2
    threads bitwise equal."""
    runs = []
    for threads in (1, 2, 2):
        sim = core_sim(nu=0.3, e=0.5, L=250.0, seed=5,
                               threads=threads)
        sim.run_steps(150)
        runs.append((sim.positions(), sim.velocities(), sim.take_batch()))
    for pos, vel, batch in runs[1:]:
        assert np.array_equal(pos, runs[0][0]) and np.array_equal(vel, runs[0][1])
        assert batch == runs[0][2]


def test_simulate_is_deterministic_across_thread_counts():
    a = gs.simulate(nu=0.3, e=0.5, L=20.82, seed=2, collisions_per_disk=40, threads=1)
    b = gs.simulate(nu=0.3, e=0.5, L=20.82, seed=2, collisions_per_disk=40, threads=2)
    assert np.array_equal(a.stress.kinetic, b.stress.kinetic)
    assert np.array_equal(a.stress.collisional, b.stress.collisional)
    assert np.array_equal(a.positions, b.positions)


def test_offset_stays_wrapped_and_snapshots_land_on_zero():
    sim = core_sim(nu=0.3, e=0.5, L=10.0, seed=1)
    sim.run_steps(5000)
    b = sim.take_batch()
    assert 0.0 <= sim.offset < 10.0
    # The stepper lands on every zero of the offset: one per unit of strain.
    assert b.zero_offset_instants == math.floor(sim.time + 1e-12)


def test_uniform_shear_of_a_lattice_has_no_kinetic_stress():
    """Disks moving exactly with the imposed profile and never touching: zero kinetic stress."""
    L = 12.0
    xs, ys = np.meshgrid(np.arange(0.5, L, 2.0), np.arange(0.5, L, 2.0))
    pos = np.column_stack([xs.ravel(), ys.ravel()])
    vel = np.zeros_like(pos)
    vel[:, 0] = pos[:, 1] - L / 2
    sim = make(pos, vel, L=L)
    sim.run_steps(10)
    b = sim.take_batch()
    assert b.collisions == 0
    assert max(abs(x) for x in b.kinetic) < 1e-20


@pytest.mark.parametrize("scene", [dict(nu=0.3, e=0.5), dict(nu=0.6, e=0.2),
                                   dict(nu=0.3, e=0.5, mu=0.5, beta0=0.4),
                                   dict(nu=0.3, e=0.5, size_ratio=1.4)])
def test_parallel_passes_on_a_small_scene_are_bitwise_serial(scene):
    """With the threshold at 0 every pass of a step runs in parallel even for 150 disks:
    1, 2 and 3 threads give the same bits (positions, velocities, spins, batch sums, dt)."""
    old = _core.set_parallel_min_disks(0)
    try:
        runs = []
        for threads in (1, 2, 3):
            sim = core_sim(L=20.82, seed=7, threads=threads, **scene)
            sim.run_steps(600)
            runs.append((sim.positions(), sim.velocities(), sim.spins(), sim.take_batch(),
                         sim.diagnostics().dt))
    finally:
        assert _core.set_parallel_min_disks(old) == 0
    for pos, vel, spins, batch, step in runs[1:]:
        assert np.array_equal(pos, runs[0][0]) and np.array_equal(vel, runs[0][1])
        assert np.array_equal(spins, runs[0][2])
        assert batch == runs[0][3] and step == runs[0][4]


def test_simulate_is_deterministic_with_parallel_passes_forced():
    old = _core.set_parallel_min_disks(0)
    try:
        a, b, c = (gs.simulate(nu=0.3, e=0.5, L=20.82, seed=3, collisions_per_disk=30,
                               threads=t) for t in (1, 2, 3))
    finally:
        _core.set_parallel_min_disks(old)
    for r in (b, c):
        assert np.array_equal(r.stress.total, a.stress.total)
        assert np.array_equal(r.positions, a.positions)
        assert np.array_equal(r.dt_history, a.dt_history)


@pytest.mark.parametrize("e", [0.5, 0.9, 1.0])
@pytest.mark.parametrize("t1,t2", [(0.2, 0.5), (0.1, 0.9), (0.6, 0.7)])
def test_contact_time_correction_gives_the_exact_chain_of_two_collisions(e, t1, t2):
    """Disk a hits disk b at t1 within a step, and b then hits disk c at t2 in the same step.
    b and c do not overlap at the end of the step on their lines at its start (b was at rest):
    the corrected step finds their contact around b after the first collision, and ends
    where the event-driven solution does."""
    v = 2.0
    vel = [[v, 0.0], [0.0, 0.0], [0.0, 0.0]]
    pos0 = [[2.0, 5.0], [4.0, 5.0], [6.0, 5.0]]
    step = dt(make(pos0, vel, e=e, gamma=0.0, correction="contact_time"))
    t1, t2 = t1 * step, t2 * step
    # Head on, equal masses: a keeps v (1 - e) / 2, b takes v (1 + e) / 2, and so on.
    va, vb = v * (1 - e) / 2, v * (1 + e) / 2
    vb2, vc = vb * (1 - e) / 2, vb * (1 + e) / 2
    xa = 2.0
    xb = xa + 1.0 + v * t1
    xc = xb + 1.0 + vb * (t2 - t1)
    sim = make([[xa, 5.0], [xb, 5.0], [xc, 5.0]], vel, e=e, gamma=0.0,
               correction="contact_time")
    assert dt(sim) == step
    sim.run_steps(1)
    assert sim.collisions == 2
    exact_x = [xa + v * t1 + va * (step - t1),
               xb + vb * (t2 - t1) + vb2 * (step - t2),
               xc + vc * (step - t2)]
    np.testing.assert_allclose(sim.velocities(), [[va, 0], [vb2, 0], [vc, 0]], atol=1e-12)
    np.testing.assert_allclose(sim.positions()[:, 0], exact_x, atol=1e-11)
    # On their lines at the start of the step, b and c stay apart: the classic rule misses
    # their collision in this step.
    classic = make([[xa, 5.0], [xb, 5.0], [xc, 5.0]], vel, e=e, gamma=0.0)
    classic.run_steps(1)
    assert classic.collisions == 1
