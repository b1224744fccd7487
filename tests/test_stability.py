"""Hard cases of the overlap stepper (issue: stability suite).

Every case checks the same invariants through ``check_state``: no NaN or inf, every disk inside
[0, L)^2, the largest overlap below the bound stated with the case, the total peculiar momentum
conserved relative to its scale sum_i |C_i|, and finite stresses. Cases marked ``slow`` run with
``pytest -m slow``. Cases named after a defect they found (controller collapse, stale speed
cap, wrap rounding, slow insertion) are its regression tests.
"""

import math
import time
import warnings

import numpy as np
import pytest
from helpers import core_sim, dt, from_state, peculiar_velocities

import granshear as gs

#: Drift of the peculiar momentum allowed, relative to sum |C|: rounding of a short run. Long runs
#: accumulate the rounding of y += v dt (a random walk), so they are held to LONG_MOMENTUM_RTOL.
MOMENTUM_RTOL = 1e-12
LONG_MOMENTUM_RTOL = 1e-9


def make(positions, velocities, *, L, threads=1, **kw):
    """A stepwise simulation from an explicit state."""
    return from_state(positions, velocities, L=L, threads=threads, **kw)


peculiar = peculiar_velocities


def image_separation(ri, rj, ci, cj, *, L, gamma, offset):
    """r_i - r_j and c_i - c_j through the nearest image of each j, by brute force over the
    images (rows above and below shifted by +/- offset in x and moving at +/- gamma L)."""
    best = np.full(len(ri), np.inf)
    r_best = np.zeros((len(ri), 2))
    g_best = np.zeros((len(ri), 2))
    for row in (-1, 0, 1):
        for col in (-2, -1, 0, 1, 2):
            r = ri - rj - [row * offset + col * L, row * L]
            g = ci - cj - [row * gamma * L, 0.0]
            r2 = (r**2).sum(axis=1)
            closer = r2 < best
            best[closer] = r2[closer]
            r_best[closer] = r[closer]
            g_best[closer] = g[closer]
    return r_best, g_best


def nearest_images(positions, velocities, L, gamma, offset):
    """Every pair i < j with its separation and velocity difference through the nearest image."""
    i, j = np.triu_indices(len(positions), 1)
    r, g = image_separation(positions[i], positions[j], velocities[i], velocities[j], L=L,
                            gamma=gamma, offset=offset)
    return i, j, r, g


def batch_stress(batch, L, gamma):
    """Kinetic and collisional stress of a batch, dimensionless by rho d^2 gamma^2."""
    scale = math.pi / 4 / (L**2 * gamma**2) / batch.duration
    kxx, kxy, kyy = batch.kinetic
    kinetic = np.array([[kxx, kxy], [kxy, kyy]]) * scale
    return kinetic, np.reshape(batch.impulse_moment, (2, 2)) * scale


def check_state(sim, *, L, gamma, max_overlap, momentum0=(0.0, 0.0), batch=None,
                momentum_rtol=MOMENTUM_RTOL):
    """The invariants of every case; returns the largest overlap seen and the batch used."""
    pos, vel = sim.positions(), sim.velocities()
    assert np.all(np.isfinite(pos)) and np.all(np.isfinite(vel))
    assert np.all((pos >= 0.0) & (pos < L)), "a disk left the cell"
    assert 0.0 <= sim.offset < L
    c = peculiar(pos, vel, L, gamma)
    drift = np.abs(c.sum(axis=0) - np.asarray(momentum0))
    assert np.all(drift <= momentum_rtol * np.abs(c).sum()), f"momentum drift {drift}"
    if batch is None:
        batch = sim.take_batch()
    overlap = batch.overlap_max
    if len(pos) <= 400:  # also from the positions, through every image
        _, _, r, _ = nearest_images(pos, vel, L, gamma, sim.offset)
        overlap = max(overlap, float((1.0 - np.sqrt((r**2).sum(axis=1))).max()))
    assert overlap < max_overlap, f"overlap {overlap:.4f} d >= {max_overlap} d"
    if batch.steps > 0:
        assert batch.duration > 0.0, "no time passed: the step collapsed to zero"
        for part in batch_stress(batch, L, gamma):
            assert np.all(np.isfinite(part))
    return overlap, batch


def check_result(r, *, max_overlap):
    """The invariants for a `simulate` result (its final state and its measured stresses)."""
    L, gamma = r.scene.L, r.scene.gamma
    pos, vel = np.asarray(r.positions), np.asarray(r.velocities)
    assert np.all(np.isfinite(pos)) and np.all(np.isfinite(vel))
    assert np.all((pos >= 0.0) & (pos < L))
    c = peculiar(pos, vel, L, gamma)
    assert np.all(np.abs(c.sum(axis=0)) <= MOMENTUM_RTOL * np.abs(c).sum())
    assert r.max_overlap < max_overlap
    for t in (r.stress.kinetic, r.stress.collisional, r.stress.total_err):
        assert np.all(np.isfinite(t))


# -- near jamming -----------------------------------------------------------------------------


@pytest.mark.parametrize("e", [0.2, 0.5, 0.9])
def test_near_jamming_state_stays_valid(e):
    """nu = 0.8 (random close packing of disks is about 0.82 to 0.84): overlaps stay below
    0.1 d."""
    L = gs.CLASSIC_L[32]
    sim = core_sim(nu=0.8, e=e, L=L, seed=1, threads=1)
    for _ in range(5):
        sim.run_collisions(20 * sim.n_disks // 2, 5000)
        check_state(sim, L=L, gamma=1.0, max_overlap=0.1)


@pytest.mark.parametrize("e", [0.2, 0.5, 0.9])
def test_near_jamming_step_does_not_collapse(e):
    """Four seeds: the step stays above 1e-3 tolerance d / (gamma d), the stresses stay
    physical (the paper's largest dense values are below 10; 1e3 is a generous bound) and
    overlaps below 0.2 d. (Not whether the run is steady: in periods of 100 collisions per disk
    the stresses of this near-jammed flow jump by a factor 2 from period to period.)"""
    for seed in (1, 2, 3, 4):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", gs.NoSteadyStateWarning)
            warnings.simplefilter("ignore", gs.ToleranceWarning)  # near jamming: expected
            r = gs.simulate(nu=0.8, e=e, L=gs.CLASSIC_L[32], seed=seed,
                            collisions_per_disk=100, progress=False, threads=1)
        check_result(r, max_overlap=0.2)
        assert r.dt_history[:, 1].min() > 1e-3 * r.scene.tolerance, f"seed {seed}"
        assert np.all(np.abs(r.stress.total) < 1e3), f"seed {seed}"


def test_dense_plastic_small_cells_step_does_not_collapse():
    """nu = 0.7, e = 0 in cells of 4, 4.5, 5 and 6 d, seeds 1 to 6: after 2e4 steps the step is
    still above 1e-3 tolerance d / (gamma d)."""
    for L in (4.0, 4.5, 5.0, 6.0):
        for seed in range(1, 7):
            sim = core_sim(nu=0.7, e=0.0, L=L, seed=seed,
                                   threads=1)
            sim.run_steps(20_000)
            assert dt(sim) > 1e-3 * 0.005, f"L = {L}, seed {seed}: dt = {dt(sim):.1e}"
            check_state(sim, L=L, gamma=1.0, max_overlap=0.25)


# -- fully plastic ----------------------------------------------------------------------------


@pytest.mark.parametrize("nu, bound", [(0.1, 0.25), (0.3, 0.15), (0.6, 0.1)])
def test_fully_plastic_collisions(nu, bound):
    """e = 0, fully plastic (a collision ends the pair's normal approach and nothing more): the
    flow still reaches a steady state with physical signs, the mean overlap stays near the
    tolerance and the largest below the stated bound."""
    r = gs.simulate(nu=nu, e=0.0, L=gs.CLASSIC_L[32], seed=1, collisions_per_disk=100,
                    progress=False, threads=1)
    check_result(r, max_overlap=bound)
    assert r.steady
    s = r.stress.total
    assert s[0, 0] > 0 and s[1, 1] > 0 and s[1, 0] < 0
    assert r.mean_overlap == pytest.approx(r.scene.tolerance, rel=0.25)


# -- elastic disks under shear ----------------------------------------------------------------


def test_elastic_shear_heats_without_bound_and_says_so():
    """e = 1 under shear: simulate reports no steady state; each period is hotter, its step
    shorter, and its mean overlap still at the tolerance."""
    with pytest.warns(gs.NoSteadyStateWarning, match="no steady state"):
        r = gs.simulate(nu=0.3, e=1.0, L=gs.CLASSIC_L[32], seed=1, collisions_per_disk=50,
                        max_periods=4, progress=False, threads=1)
    assert not r.steady and "e = 1" in r.steady_reason
    check_result(r, max_overlap=0.2)
    assert np.all(np.diff([p.temperature for p in r.periods]) > 0)
    assert np.all(np.diff([p.dt_mean for p in r.periods]) < 0)
    for p in r.periods[1:]:
        assert p.mean_overlap == pytest.approx(r.scene.tolerance, rel=0.15)


@pytest.mark.parametrize("gamma", [1.0, 1e6])
def test_elastic_shear_energy_balance_while_dt_shrinks(gamma):
    """With e = 1 the peculiar energy grows by exactly the shear work
    -gamma (int sum C_x C_y dt + sum r_y P_x), the collisional part computed with the contact
    distance d (SPEC 5) rather than the detected |r_ij| = d - overlap: so the balance holds to
    about the mean overlap, while the temperature grows a hundredfold and dt shrinks."""
    L = gs.CLASSIC_L[32]
    sim = core_sim(nu=0.3, e=1.0, L=L, gamma=gamma,
                           seed=3, initial_fluctuation=0.1 * gamma, threads=1)
    energy0, dt0 = sim.peculiar_energy(), dt(sim)
    energy = energy0
    sim.take_batch()
    for _ in range(6):
        sim.run_steps(3000)
        b = sim.take_batch()
        work = -gamma * (b.kinetic[1] + b.impulse_moment[2])
        e1 = sim.peculiar_energy()
        mean_overlap = b.overlap_all / b.collisions
        assert abs(e1 - energy - work) <= 3 * mean_overlap * abs(work)
        assert mean_overlap == pytest.approx(0.01, rel=0.15)
        check_state(sim, L=L, gamma=gamma, max_overlap=0.1, batch=b)
        energy = e1
    assert energy > 100 * energy0 and dt(sim) < 0.25 * dt0


# -- small cells ------------------------------------------------------------------------------


@pytest.mark.parametrize("L", [4.0, 4.5, 5.0, 6.0])
@pytest.mark.parametrize("nu", [0.3, 0.6])
@pytest.mark.parametrize("e", [0.0, 0.5, 1.0])
def test_small_cells_find_every_contact(L, nu, e):
    """L = 4 to 6 (each disk a few d from its own images): after every step, a pair that still
    overlaps and approaches must share a disk with another contact (the method's
    multiple-contact approximation); otherwise a contact was missed. Overlaps stay below
    0.25 d."""
    sim = core_sim(nu=nu, e=e, L=L, seed=1, threads=1)
    sim.run_steps(20_000)
    check_state(sim, L=L, gamma=1.0, max_overlap=0.25)
    for _ in range(300):
        sim.run_steps(1)
        pos, vel = sim.positions(), sim.velocities()
        i, j, r, g = nearest_images(pos, vel, L, 1.0, sim.offset)
        dist = np.sqrt((r**2).sum(axis=1))
        touching = dist < 1.0
        # Approaching, beyond the rounding left by a plastic (e = 0) impulse.
        approach = touching & ((g * r).sum(axis=1) < -1e-9 * np.linalg.norm(g, axis=1) * dist)
        contacts = np.bincount(np.concatenate([i[touching], j[touching]]), minlength=len(pos))
        lone = approach & (contacts[i] == 1) & (contacts[j] == 1)
        assert not lone.any(), f"missed contacts: {np.column_stack([i, j])[lone]}"
    check_state(sim, L=L, gamma=1.0, max_overlap=0.25)


@pytest.mark.parametrize("L, nu", [(4.0, 0.1), (6.0, 0.05)])
def test_two_disk_cells_respect_the_speed_cap(L, nu):
    """Two disks, e = 0, seeds 1 to 4, 3e5 steps: no overlap beyond the cap's 0.5 d."""
    for seed in (1, 2, 3, 4):
        sim = core_sim(nu=nu, e=0.0, L=L, seed=seed,
                               threads=1)
        sim.run_steps(300_000)
        check_state(sim, L=L, gamma=1.0, max_overlap=0.5, momentum_rtol=LONG_MOMENTUM_RTOL)


# -- disks exactly on the boundary and in the corners ----------------------------------------


def into_cell(x, y, u, L, gamma, offset):
    """SPEC 2: bring an image point into the cell (through the top: y -= L, x -= D,
    u -= gamma L; through the bottom the reverse), then wrap x. A point below the bottom by
    less than half an ulp of L is at y = 0 (y + L would round to L)."""
    if y >= L:
        x, y, u = x - offset, y - L, u - gamma * L
    elif y < 0 and y + L < L:
        x, y, u = x + offset, y + L, u + gamma * L
    elif y < 0:
        y = 0.0
    x %= L
    return (0.0 if x >= L else x), y, u


def boundary_pairs(L, gamma, offset):
    """Five isolated pairs: the first disk of each exactly on the boundary, in a corner or one
    ulp inside it, the second placed through an image (across an edge or a corner) so that they
    overlap by 0.08 d and approach with peculiar speed 0.3 each. Points above the top edge are
    placed at x + D, so that the pairs keep their distances whatever the offset D."""
    ulp_in = math.nextafter(L, 0.0)
    anchors = [((0.0, 0.0), 225.0),                     # the corner, partner across both edges
               (((0.5 * L + offset) % L, L), 270.0),    # on the top edge (re-enters at y = 0)
               ((L, 0.75 * L), 180.0),                  # on the right edge (x = L is x = 0)
               ((ulp_in, 0.3 * L), 30.0),               # one ulp inside the right edge
               (((0.7 * L + offset) % L, ulp_in), 80.0)]  # one ulp below the top edge
    pos, vel = [], []
    for (x, y), angle in anchors:
        k = np.array([math.cos(math.radians(angle)), math.sin(math.radians(angle))])
        for (px, py), c in (((x, y), 0.3 * k), ((x + 0.92 * k[0], y + 0.92 * k[1]), -0.3 * k)):
            u = c[0] + gamma * (py - L / 2)  # lab velocity of the image point
            px, py, u = into_cell(px, py, u, L, gamma, offset)
            pos.append((px, py))
            vel.append((u, c[1]))
    return np.array(pos), np.array(vel)


def reference_step(pos, vel, *, dt, L, gamma, e, offset):
    """One overlap step of isolated pairs in NumPy: flight, wraps, impulses."""
    to_zero = (L - offset) / (gamma * L)
    if to_zero <= dt:
        dt, offset = to_zero, 0.0
    else:
        offset = (offset + gamma * L * dt) % L
    pos, vel = pos + dt * vel, vel.copy()
    for k in range(len(pos)):
        pos[k, 0], pos[k, 1], vel[k, 0] = into_cell(*pos[k], vel[k, 0], L, gamma, offset)
    i, j, r, g = nearest_images(pos, vel, L, gamma, offset)
    dist = np.sqrt((r**2).sum(axis=1))
    for a, b, rr, gg, d in zip(i, j, r, g, dist, strict=True):
        k = -rr / d
        if d < 1.0 and gg @ k > 0:
            p = 0.5 * (1 + e) * (gg @ k) * k
            vel[a] -= p
            vel[b] += p
    return pos, vel, offset


@pytest.mark.parametrize("offset_frac", [
    0.0, 0.25, 0.5, 0.73,
    # D one ulp below L: the step lands on D = 0 after dt ~ 1e-16, and the corner disk, moving
    # down from y = 0, leaves the cell by less than an ulp.
    "ulp",
])
def test_disks_on_the_boundary_and_in_the_corners(offset_frac):
    """The first step matches a NumPy reference (positions through their images, peculiar
    velocities) to 1e-12, with the offset at 0, L/4, L/2, 0.73 L or one ulp below L (the step
    then lands on D = 0 after dt ~ 1e-16); then 500 steps keep every invariant."""
    L, gamma, e = 10.0, 1.0, 0.5
    offset = math.nextafter(L, 0.0) if offset_frac == "ulp" else offset_frac * L
    pos, vel = boundary_pairs(L, gamma, offset)
    i, j, r, _ = nearest_images(pos, vel, L, gamma, offset)
    touching = np.sqrt((r**2).sum(axis=1)) < 1.0
    assert np.array_equal(np.column_stack([i, j])[touching], [[2 * k, 2 * k + 1] for k in range(5)])

    sim = make(pos, vel, L=L, e=e, gamma=gamma, offset=offset)
    momentum0 = peculiar(pos, vel, L, gamma).sum(axis=0)
    ref_pos, ref_vel, ref_offset = reference_step(pos, vel, dt=dt(sim), L=L, gamma=gamma, e=e,
                                                  offset=offset)
    sim.run_steps(1)
    assert sim.collisions == 5
    assert sim.offset == pytest.approx(ref_offset, abs=1e-12)
    got = sim.positions()
    assert np.all((got >= 0.0) & (got < L))
    zero = np.zeros_like(got)
    r, _ = image_separation(got, ref_pos, zero, zero, L=L, gamma=gamma, offset=sim.offset)
    assert np.abs(r).max() < 1e-12
    np.testing.assert_allclose(peculiar(got, sim.velocities(), L, gamma),
                               peculiar(ref_pos, ref_vel, L, gamma), atol=1e-12)
    sim.run_steps(500)
    check_state(sim, L=L, gamma=gamma, max_overlap=0.15, momentum0=momentum0)


def test_leaving_through_the_bottom_by_less_than_an_ulp():
    """A disk at y = 0 moving down by 3e-17 in one step re-enters at the top (or stays at
    y = 0) with a consistent velocity: the peculiar momentum stays zero."""
    L = 10.0
    sim = make([[3.0, 0.0], [7.0, 5.0]], [[-L / 2, -1e-15], [0.0, 1e-15]], L=L, offset=2.5)
    sim.run_steps(1)
    check_state(sim, L=L, gamma=1.0, max_overlap=1e-12)


# -- gamma invariance -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def gamma_runs():
    return {g: gs.simulate(nu=0.3, e=0.5, L=gs.CLASSIC_L[32], seed=4, collisions_per_disk=200,
                           gamma=g, progress=False, threads=1) for g in (1e-6, 1.0, 1e6)}


@pytest.mark.parametrize("gamma", [1e-6, 1e6])
def test_dimensionless_results_do_not_depend_on_gamma(gamma_runs, gamma):
    """gamma = 1e-6 and 1e6 against 1: the same dimensionless stresses (within 4 standard
    errors plus 2%), temperature, step gamma dt and overlaps; all invariants hold."""
    r, ref = gamma_runs[gamma], gamma_runs[1.0]
    check_result(r, max_overlap=0.15)
    err = np.hypot(r.stress.total_err, ref.stress.total_err)
    assert np.all(np.abs(r.stress.total - ref.stress.total)
                  <= 4 * err + 0.02 * np.abs(ref.stress.total))
    assert abs(r.temperature - ref.temperature) <= (
        4 * math.hypot(r.temperature_err, ref.temperature_err) + 0.02 * ref.temperature)
    assert r.mean_overlap == pytest.approx(ref.mean_overlap, rel=0.05)
    gdt = gamma * r.periods[-1].dt_mean
    assert gdt == pytest.approx(ref.periods[-1].dt_mean, rel=0.05)


# -- long runs (pytest -m slow) ---------------------------------------------------------------


@pytest.mark.slow
def test_ten_million_steps():
    """10^7 steps of 14 disks in a 6 x 6 cell (nu = 0.3, e = 0.5): 1.4e5 units of strain, so the
    offset wraps (and is landed on at zero) 1.4e5 times, and about as many disks cross the
    sliding boundary; the y-momentum stays below 1e-12 of sum |C|, the x-momentum drifts less
    than 1e-9 of it plus what gamma P_y adds over the run, and overlaps stay below 0.25 d."""
    L = 6.0
    sim = core_sim(nu=0.3, e=0.5, L=L, seed=1, threads=1)
    zeros, py_seen = 0, 0.0
    for _ in range(10):
        sim.run_steps(1_000_000)
        b = sim.take_batch()
        zeros += b.zero_offset_instants
        c = peculiar(sim.positions(), sim.velocities(), L, 1.0)
        # The y-momentum stays at rounding level; the x-momentum of the peculiar motion changes
        # at the rate -gamma P_y (d/dt sum (u - gamma y) = -gamma sum v), so its rounding adds up
        # over the 1.4e5 units of time: allow that on top of the random walk.
        py_seen = max(py_seen, abs(c[:, 1].sum()))
        assert py_seen <= 1e-12 * np.abs(c).sum()
        rtol = LONG_MOMENTUM_RTOL + 2.0 * sim.time * py_seen / np.abs(c).sum()
        check_state(sim, L=L, gamma=1.0, max_overlap=0.25, batch=b, momentum_rtol=rtol)
    assert sim.steps == 10_000_000
    assert abs(zeros - sim.time) <= 1.0 and zeros > 100_000


@pytest.mark.parametrize("L", [gs.CLASSIC_L[64], pytest.param(gs.CLASSIC_L[128],
                                                               marks=pytest.mark.slow)])
@pytest.mark.parametrize("rule", ["all", "first"])
def test_dense_inelastic_repeat_contacts(L, rule):
    """nu = 0.6, e = 0.2: most detected collisions are repeat contacts. The controller neither
    collapses nor runs away (every retuned dt within a factor 20 of the median, every period's
    mean step within a factor 2 of the others), the run ends in a bounded number of steps
    (2 to 30 steps per collision time) and reports what it did."""
    r = gs.simulate(nu=0.6, e=0.2, L=L, seed=1, overlap_rule=rule, progress=False, threads=2)
    check_result(r, max_overlap=0.1 if rule == "all" else 0.4)
    assert r.steady and r.repeat_fraction > 0.6
    dts = r.dt_history[:, 1]
    median = np.median(dts)
    assert dts.min() > median / 20 and dts.max() < 20 * median
    means = [p.dt_mean for p in r.periods]
    assert max(means) < 2 * min(means)
    assert 2 < r.steps_per_collision < 30
    assert r.steps < len(r.periods) * 30 * 500
    assert r.controller["retunes"] == len(dts)
    if rule == "all":
        assert r.mean_overlap == pytest.approx(r.scene.tolerance, rel=0.1)
    else:
        assert r.mean_overlap_first == pytest.approx(r.scene.tolerance, rel=0.1)


@pytest.mark.slow
@pytest.mark.parametrize("nu", [
    0.1, 0.3, 0.45,
    0.5,
    0.6, 0.85,
])
def test_a_million_disks_start_without_overlap(nu):
    """10^6 disks are placed (random insertion up to nu = 0.45, a perturbed lattice above)
    without any overlap (checked with a periodic k-d tree), with zero peculiar momentum; then a
    few steps keep every invariant. The time it took is printed, not asserted (a benchmark's
    business: ``benches/throughput.py --L 1618 --collisions-per-disk 1``)."""
    cKDTree = pytest.importorskip("scipy.spatial").cKDTree
    L = math.sqrt(1e6 * math.pi / 4 / nu)
    t0 = time.perf_counter()
    sim = core_sim(nu=nu, e=0.5, L=L, seed=1, threads=2)
    wall = time.perf_counter() - t0
    assert sim.n_disks == 1_000_000
    pos = sim.positions()
    assert not cKDTree(pos, boxsize=L).query_pairs(1.0 - 1e-12)
    check_state(sim, L=L, gamma=1.0, max_overlap=1e-12)
    sim.run_steps(5)
    check_state(sim, L=L, gamma=1.0, max_overlap=0.05)
    print(f"\nnu = {nu}: 10^6 disks placed in {wall:.1f} s")

