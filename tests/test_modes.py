"""The seeded layering mode (granshear.modes): the theory's eigenmode, put into a disk state
and read back from strip sums."""

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import granshear as gs
from granshear import _core
from granshear.modes import layering_mode, seed, strip_fields


def snapshot_sums(pos, vel, L, strips, gamma=1.0):
    """Strip sums of one instant (duration 1) in the layout of ``take_profile()``."""
    strip = np.minimum((pos[:, 1] / L * strips).astype(int), strips - 1)
    c = vel - np.stack([gamma * (pos[:, 1] - L / 2), np.zeros(len(pos))], 1)
    cols = [np.ones(len(pos)), c[:, 0], c[:, 1], c[:, 0] ** 2, c[:, 0] * c[:, 1], c[:, 1] ** 2]
    return np.stack([np.bincount(strip, w, minlength=strips) for w in cols], 1)


def uniform_state(mode, J, rng, gamma=1.0):
    """Disks at independent uniform positions with Gaussian velocities of covariance K0 about
    the imposed shear."""
    L = mode.L
    pos = rng.uniform(0.0, L, size=(J, 2))
    K = np.array([[mode.second_moment[0], mode.second_moment[1]],
                  [mode.second_moment[1], mode.second_moment[2]]]) * gamma**2
    c = rng.multivariate_normal([0.0, 0.0], K, size=J)
    vel = c + np.stack([gamma * (pos[:, 1] - L / 2), np.zeros(J)], 1)
    return pos, vel


def test_the_mode_is_the_theory_s_slowest_layering_mode_normalised():
    mode = layering_mode(nu=0.5, e=0.9, L=131.0)
    lin = gs.stability.linearise(nu=0.5, e=0.9)
    A = lin.matrix(0.0, mode.wavenumber)
    assert np.allclose(A @ mode.vector, mode.rate * mode.vector, atol=1e-9)
    assert mode.rate.real == pytest.approx(max(np.linalg.eigvals(A).real), abs=1e-12)
    assert mode.rate.real > 0  # above L_c = 92: it grows
    assert layering_mode(nu=0.5, e=0.9, L=60.0).rate.real < 0  # below L_c: it decays
    assert abs(mode.vector[1]) == pytest.approx(1.0)
    assert mode.vector[0].imag == pytest.approx(0.0, abs=1e-12) and mode.vector[0].real >= 0
    assert mode.amplitude(mode.vector) == pytest.approx(1.0)
    r = gs.theory.stability(nu=0.5, e=0.9, L=131.0)
    assert mode.rate.real == pytest.approx(r.layering_rate[0], rel=1e-6)


@pytest.mark.parametrize("nu, e, L, gamma", [(0.5, 0.9, 131.0, 1.0), (0.1, 0.2, 166.53, 2.5),
                                             (0.3, 0.5, 83.27, 0.5)])
def test_the_seed_puts_the_mode_s_amplitudes_into_the_strip_fields(nu, e, L, gamma):
    rng = np.random.default_rng(7)
    mode = layering_mode(nu=nu, e=e, L=L)
    J = 400_000
    pos, vel = uniform_state(mode, J, rng, gamma)
    amplitude = 0.05
    new_pos, new_vel = seed(mode, pos, vel, amplitude=amplitude, gamma=gamma)
    assert np.all((new_pos[:, 1] >= 0) & (new_pos[:, 1] < L))  # no disk crosses the boundary
    assert np.array_equal(new_pos[:, 0], pos[:, 0])
    assert new_vel.sum(0) == pytest.approx(vel.sum(0) + [
        gamma * (new_pos[:, 1] - pos[:, 1]).sum(), 0.0], abs=1e-6 * J)
    strips = 64
    before = strip_fields(snapshot_sums(pos, vel, L, strips, gamma), L, 1.0, gamma=gamma)
    after = strip_fields(snapshot_sums(new_pos, new_vel, L, strips, gamma), L, 1.0, gamma=gamma)
    # J disks are many more than the cell holds at nu: compare the relative density change.
    scale = nu / (J * math.pi / 4 / L**2)
    before[0] *= scale
    after[0] *= scale
    expected = mode.vector * amplitude / mode.wavenumber
    # The random level of each field's strip means (independent disks), as in granshear.bands.
    T = 0.5 * (mode.second_moment[0] + mode.second_moment[2])
    noise = np.array([2 * nu, 2 * math.sqrt(T), 2 * math.sqrt(T)] + [3 * T] * 3) / math.sqrt(J)
    assert np.all(np.abs(after - before - expected) < 5 * noise), (after - before, expected)
    # The seed is well above that level in every field it changes.
    assert np.abs(expected[1]) > 50 * noise[1]


def test_bad_parameters_are_named():
    mode = layering_mode(nu=0.5, e=0.9, L=60.0)
    z = np.zeros((4, 2))
    with pytest.raises(gs.ParameterError, match="amplitude"):
        seed(mode, z, z, amplitude=0.0)
    with pytest.raises(gs.ParameterError, match="amplitude"):
        seed(mode, z, z, amplitude=0.8)
    dilute = layering_mode(nu=0.1, e=0.2, L=333.0)  # a long wave: large u' for k u'
    with pytest.raises(gs.ParameterError, match="must be below"):
        seed(dilute, z, z, amplitude=0.5)
    for bad, words in (("0.05", r"^amplitude = '0.05' must be a number, 0 < amplitude <= 0.5"),
                       (True, r"^amplitude = True must be a number"),
                       (10**400, r"^amplitude = 1\S+ is out of range"),
                       (float("nan"), r"^amplitude = nan is out of range")):
        with pytest.raises(gs.ParameterError, match=words):
            seed(mode, z, z, amplitude=bad)
    with pytest.raises(gs.ParameterError, match=r"^gamma = True must be a number, 1e-100 <= "
                                                r"gamma <= 1\S+ \(a shear rate whose square"):
        seed(mode, z, z, gamma=True)
    with pytest.raises(gs.ParameterError, match=r"^mode = 5 must be a LayeringMode"):
        seed(5, z, z)
    with pytest.raises(gs.ParameterError, match=r"^velocities must have shape \(4, 2\), got "
                                                r"\(3, 2\)"):
        seed(mode, z, np.zeros((3, 2)))
    for bad in (0, True, np.True_):
        with pytest.raises(gs.ParameterError, match=r"\bn = "):
            layering_mode(nu=0.5, e=0.9, L=60.0, n=bad)
    with pytest.raises(gs.ParameterError, match=r"\bL = "):
        layering_mode(nu=0.5, e=0.9, L=-1.0)
    # A side below a diameter (here subnormal: its wave number overflows), a wavelength below
    # one: named errors, not NaN.
    for L, n in ((2.225073858507e-311, 1), (0.5, 1), (60.0, 61), (60.0, 10**400)):
        with pytest.raises(gs.ParameterError):
            layering_mode(nu=0.5, e=0.0, L=L, n=n)
    with pytest.raises(gs.ParameterError):
        strip_fields(np.zeros((16, 6)), 1e-300, 1.0)
    # A shear rate whose square underflows: named, not an overflow of the fields.
    mode = layering_mode(nu=0.5, e=0.9, L=60.0)
    pos, vel = np.full((10, 2), 30.0), np.zeros((10, 2))
    for bad in (1e-200, 5e-324, 1e101):
        with pytest.raises(gs.ParameterError, match="gamma"):
            seed(mode, pos, vel, gamma=bad)
        with pytest.raises(gs.ParameterError, match="gamma"):
            strip_fields(np.ones((16, 6)), 60.0, 1.0, gamma=bad)
    with pytest.raises(gs.ParameterError):
        layering_mode(nu=0.95, e=0.9, L=60.0)


NOT_NUMBERS = r" must be an array of real numbers \(each a finite number.*\), got "
MODE = layering_mode(nu=0.5, e=0.9, L=60.0)
Z = np.full((4, 2), 30.0)


@pytest.mark.parametrize("positions, velocities, said", [
    (np.array([[30.0, np.nan]]), np.zeros((1, 2)), r"^positions\[0, 1\] = nan is out of range: "
     r"each a finite number, 0 <= x, x <= 60 \(disk centres \(x, y\) in the mode's cell"),
    ([[30.0, 30.0], [30.0, 61.0]], np.zeros((2, 2)), r"^positions\[1, 1\] = 61.0 is out of range"),
    ([[-0.5, 30.0]], np.zeros((1, 2)), r"^positions\[0, 0\] = -0.5 is out of range"),
    ([[True, 30.0]], np.zeros((1, 2)), rf"^positions{NOT_NUMBERS}\[\[True, 30.0\]\] "),
    ("abc", np.zeros((1, 2)), rf"^positions{NOT_NUMBERS}'abc' "),
    ([[30.0, 30.0], [30.0]], np.zeros((2, 2)), rf"^positions{NOT_NUMBERS}"),
    (np.zeros(2), np.zeros(2), r"^positions must have shape \(n, 2\), got \(2,\) \(disk"),
    (np.zeros((3, 3)), np.zeros((3, 3)), r"^positions must have shape \(n, 2\), got \(3, 3\)"),
    (Z, [[0.0, 0.0]] * 3 + [[0.0, np.inf]], r"^velocities\[3, 1\] = inf is out of range: "
                                            r"each a finite number \(lab-frame velocities"),
    (Z, [[0.0, 0.0]] * 3 + [[0.0, False]], rf"^velocities{NOT_NUMBERS}"),
    (Z, np.zeros((4, 2)).astype(complex), rf"^velocities{NOT_NUMBERS}"),
    (Z, np.zeros((2, 4)), r"^velocities must have shape \(4, 2\), got \(2, 4\)"),
    (Z, np.full((4, 2), 1e308), r"^velocities up to 1.+308 against the shear \(gamma = 1.0\) "
                                r"overflow once seeded"),
])
def test_seed_names_a_bad_array(positions, velocities, said):
    with pytest.raises(gs.ParameterError, match=said):
        seed(MODE, positions, velocities)


@pytest.mark.parametrize("sums, said", [
    (np.zeros((16, 5)), r"^sums must have shape \(n, 6\), got \(16, 5\) \(take_profile\(\)'s"),
    (np.zeros(6), r"^sums must have shape \(n, 6\), got \(6,\)"),
    (np.where(np.eye(16, 6) > 0, np.nan, 1.0), r"^sums\[0, 0\] = nan is out of range"),
    ([[1.0] * 6] * 15 + [[1.0] * 5 + [True]], rf"^sums{NOT_NUMBERS}"),
    ("sums", rf"^sums{NOT_NUMBERS}'sums' "),
    (np.zeros((0, 6)), r"^sums holds no strip: shape \(strips, 6\) with strips >= 1$"),
    (np.array([[1e-310, 1.0, 1.0, 1e308, 1.0, 1.0]] * 16), r"^the strip fields of these sums "
                                                          r"overflow in units of gamma d"),
    (np.array([[1.0, 1e200, 1.0, 1e308, 1.0, 1.0]] * 16), r"^the strip fields of these sums "),
])
def test_strip_fields_names_bad_sums(sums, said):
    with pytest.raises(gs.ParameterError, match=said):
        strip_fields(sums, 60.0, 1.0)


@pytest.mark.parametrize("fields", [np.zeros(5), np.zeros((6, 2, 2)), "abcdef", [1.0] * 5 + ["x"],
                                    [[1.0]] * 5 + [[1.0, 2.0]], [True] * 6, None])
def test_the_amplitude_names_bad_fields(fields):
    with pytest.raises(gs.ParameterError, match=r"^fields must be strip fields \(nu, u, v, K11, "
                                                r"K12, K22\) from strip_fields: numbers of shape"):
        MODE.amplitude(fields)


def test_the_amplitude_takes_unresolved_fields_and_columns():
    # Two strips do not resolve n = 1: strip_fields gives NaN, and so does the amplitude.
    fields = strip_fields(np.ones((2, 6)), 60.0, 1.0)
    assert np.isnan(fields).all() and np.isnan(MODE.amplitude(fields))
    both = np.stack([MODE.vector, 2 * MODE.vector], 1)
    assert MODE.amplitude(both) == pytest.approx([1.0, 2.0])


def test_a_mode_beyond_the_theory_s_wave_numbers_is_named():
    # nu = 0.001: lambda = 277 d, so k = 2 pi / 10 is k lambda = 174, beyond 15.
    with pytest.raises(gs.ParameterError, match=r"^n = 1 is out of range for L = 10.0: k = 2 pi "
                                                r"n / L = 0.6283 beyond 0.0541 1/d \(\|k\| lambda "
                                                r"<= 15 with lambda = 277.2 d"):
        layering_mode(nu=0.001, e=0.5, L=10.0)


@settings(max_examples=60, deadline=None)
@example(nu=0.5, e=0.0, L=2.225073858507e-311, amplitude=0.0, gamma=0.0, duration=0.0)
@example(nu=0.5, e=0.0, L=1.0, amplitude=0.5, gamma=5e-324, duration=0.0)
@given(nu=st.floats(-0.1, 1.0), e=st.floats(-0.1, 1.1), L=st.floats(-10.0, 5000.0),
       amplitude=st.floats(-0.1, 1.0), gamma=st.floats(-1.0, 5.0),
       duration=st.floats(-1.0, 10.0))
def test_every_parameter_gives_finite_values_or_a_named_error(nu, e, L, amplitude, gamma,
                                                              duration):
    rng = np.random.default_rng(1)
    try:
        mode = layering_mode(nu=nu, e=e, L=L)
        assert np.isfinite(mode.rate) and np.all(np.isfinite(mode.vector))
        pos = rng.uniform(0.0, L, size=(200, 2))
        vel = rng.normal(size=(200, 2))
        new_pos, new_vel = seed(mode, pos, vel, amplitude=amplitude, gamma=gamma)
        assert np.all(np.isfinite(new_pos)) and np.all(np.isfinite(new_vel))
        sums = snapshot_sums(new_pos, new_vel, L, 16, gamma) * max(duration, 0.0)
        fields = strip_fields(sums, L, duration, gamma=gamma)
        assert np.all(np.isfinite(fields))
        assert np.isfinite(mode.amplitude(fields))
    except gs.ParameterError:
        pass


@pytest.mark.slow
def test_a_seeded_mode_decays_at_the_theory_s_rate_below_the_critical_size():
    """nu = 0.5, e = 0.9, L = 60 (below L_c = 92): the seeded mode's mean over seeds decays at
    the theory's rate, -1.35e-3 per unit strain (docs/stability.md measures -1.18e-3 +- 0.19e-3
    over 3,000 strain units and 6 seeds)."""
    nu, e, L = 0.5, 0.9, 60.0
    mode = layering_mode(nu=nu, e=e, L=L)
    curves = []
    for s in (1, 2, 3):
        scene = gs.Scene(nu=nu, e=e, L=L, seed=s)
        warm = _core.Simulation(scene.core_scene(), threads=1)
        warm.run_collisions(300 * warm.n_disks)
        pos, vel = seed(mode, warm.positions(), warm.velocities(), amplitude=0.05)
        sim = _core.Simulation(scene.core_scene(), threads=1, positions=pos, velocities=vel,
                               offset=warm.offset, profile_strips=16)
        per = int(warm.collisions / warm.time * 5.0)  # about 5 strain units a batch
        t, a = [], []
        while sim.time < 800.0:
            t0 = sim.time
            sim.run_collisions(per)
            sim.take_batch()
            t.append(0.5 * (t0 + sim.time))
            a.append(mode.amplitude(strip_fields(sim.take_profile(), L, sim.time - t0)))
        curves.append((np.array(t), np.array(a)))
    n = min(len(c[0]) for c in curves)
    t = curves[0][0][:n]
    mean = np.mean([c[1][:n] for c in curves], 0)
    phase = mode.amplitude(mode.vector)
    series = (mean / phase).real
    keep = t > 20.0
    rate = np.polyfit(t[keep], np.log(np.maximum(series[keep], 1e-3)), 1)[0]
    assert np.all(np.isfinite(series))
    assert rate == pytest.approx(mode.rate.real, rel=0.4), (rate, mode.rate.real)
