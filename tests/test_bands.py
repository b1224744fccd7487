"""Large-scale structure: band amplitudes of the strip profile, their random level, the two
kinetic stresses, and the drift test that keeps a drifting run from being steady."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import granshear as gs
from granshear.bands import (
    BAND_THRESHOLD,
    DRIFT_RTOL,
    assess_drift,
    fourier_amplitudes,
    trend,
)
from granshear.observers import ProfileMeasure


@settings(max_examples=60, deadline=None)
@given(amp=st.floats(0.0, 50.0), phase=st.floats(0.0, 2 * math.pi), k=st.integers(1, 3),
       n=st.integers(7, 200), offset=st.floats(-5.0, 5.0))
def test_amplitude_of_a_sine_profile_is_its_amplitude(amp, phase, k, n, offset):
    y = (np.arange(n) + 0.5) / n  # strip centres over L = 1
    a = fourier_amplitudes(offset + amp * np.sin(2 * np.pi * k * y + phase), (1, 2, 3))
    expected = np.where(np.arange(1, 4) == k, amp, 0.0)
    np.testing.assert_allclose(a, expected, atol=1e-9 * (1 + amp + abs(offset)))


def test_uniform_profile_has_no_band_and_unresolved_modes_are_nan():
    np.testing.assert_allclose(fourier_amplitudes(np.full(40, 0.3)), 0.0, atol=1e-15)
    a = fourier_amplitudes(np.ones(5))  # 5 strips resolve k = 1, 2 only
    assert a[:2] == pytest.approx([0.0, 0.0], abs=1e-15) and math.isnan(a[2])
    with pytest.raises(ValueError, match="1-D"):
        fourier_amplitudes(np.ones((3, 3)))


@pytest.mark.parametrize("args, words", [
    ((np.ones(8), 10**400), r"^modes = 1\S+ must be a sequence of numbers"),
    ((np.ones(8), [1, 10**400]), r"^modes = \[1, 1\S+\] is out of range: whole numbers k >= 1"),
    ((np.ones(8), [1.5]), r"^modes = \[1.5\] is out of range"),
    ((np.ones(8), [0]), r"^modes = \[0\] is out of range"),
    ((np.ones(8), [True]), r"^modes = \[True\] must be a sequence of numbers"),
    ((np.ones(8), "1"), r"^modes = '1' must be a sequence of numbers"),
    ((np.ones(8), [float("nan")]), r"^modes = \[nan\] is out of range"),
    (([10**400, 1, 2, 3],), r"^values must be a non-empty 1-D array of strip values, finite"),
    (("abc",), r"^values = 'abc' must be a sequence of numbers"),
    (([[1, 2], [3]],), r"^values = .* must be a sequence of numbers"),
    (([],), r"^values must be a non-empty 1-D array"),
])
def test_fourier_amplitudes_name_a_bad_argument(args, words):
    from granshear.bands import fourier_modes

    for f in (fourier_amplitudes, fourier_modes):
        with pytest.raises(gs.ParameterError, match=words):
            f(*args)


def test_an_empty_strip_is_nan_not_an_error():
    a = fourier_amplitudes(np.array([1.0, np.nan, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]))
    assert np.isnan(a).all()
    np.testing.assert_allclose(fourier_amplitudes(np.ones(8), [2.0]), [0.0], atol=1e-15)


@pytest.mark.parametrize("call, words", [
    (lambda: trend([1, 2, 3, 4], [1, 2, 3, 5], rtol="a"), r"^rtol = 'a' must be a number"),
    (lambda: trend([1, 2, 3, 4], [1, 2, 3, 5], rtol=10**400), r"^rtol = 1\S+ is out of range"),
    (lambda: trend([1, 2, 3, 4], [1, 2, 3, 5], nsigma=float("nan")), r"^nsigma = nan is out"),
    (lambda: trend([1, 2, 3, 4], [1, 2, 3, 5], floor=True), r"^floor = True must be a number"),
    (lambda: trend([1, 2, 3, 4], [1, 2, 3, 5], floor=-1.0), r"^floor = -1.0 is out of range"),
    (lambda: trend([1, 2, 3, 4], [1, 2, 3]), r"^t and values must have the same length"),
    (lambda: trend("abcd", [1, 2, 3, 4]), r"^t = 'abcd' must be a sequence of numbers"),
    (lambda: assess_drift([1, 2, 3, 3], [1, 2, 3, 4], {"a": [1, 2, 3, 4]}, periods="3"),
     r"^periods = '3' must be an integer, 1 <= periods"),
    (lambda: assess_drift([1, 2, 3, 3], [1, 2, 3, 4], {"a": [1, 2, 3, 4]}, periods=0),
     r"^periods = 0 is out of range"),
    (lambda: assess_drift([1, 2, 3, 3], [1, 2, 3, 4], {"a": [1, 2, 3, 4]}, rtol="a"),
     r"^rtol = 'a' must be a number"),
])
def test_trend_and_drift_name_a_bad_option(call, words):
    with pytest.raises(gs.ParameterError, match=words):
        call()


BP, BT, S = [1, 2, 2, 3, 3], [0.5, 1.5, 1.7, 2.5, 2.7], {"a": [1.0, 2.0, 2.1, 3.0, 3.2]}


@pytest.mark.parametrize("args, words", [
    (([1, 2, 3.5, 3, 3], BT, S), r"^batch_period = \[1, 2, 3.5, 3, 3\] is out of range: whole "
                                     r"numbers >= 1 \(the period of each batch\)$"),
    (([0, 2, 2, 3, 3], BT, S), r"^batch_period = \[0, 2, 2, 3, 3\] is out of range"),
    (([1, 2, 2, 3, True], BT, S), r"^batch_period = \[1, 2, 2, 3, True\] must be a sequence "
                                      r"of numbers \(the period 1, 2, ... of each batch\)$"),
    (("12233", BT, S), r"^batch_period = '12233' must be a sequence of numbers"),
    ((BP, BT[:4], S), r"^batch_period, batch_time and every series must have one length \(one "
                          r"value per batch\): 5 periods, 4 times, series of \[5\]$"),
    ((BP, BT, {"a": [1.0, 2.0]}), r"^batch_period, batch_time and every series must have one "
                                      r"length .* series of \[2\]$"),
    ((BP, [0.5, 1.5, "x", 2.5, 2.7], S), r"^batch_time = \[0.5, 1.5, 'x', 2.5, 2.7\] must be a "
                                             r"sequence of numbers \(the time of each batch\)$"),
    ((BP, BT, {"a": [1.0, 2.0, 2.1, 3.0, False]}), r"^series\['a'\] = \[1.0, 2.0, 2.1, 3.0, "
                                                       r"False\] must be a sequence of numbers"),
    ((BP, BT, {"a": "abcde"}), r"^series\['a'\] = 'abcde' must be a sequence of numbers"),
    ((BP, BT, [[1.0, 2.0, 2.1, 3.0, 3.2]]), r"^series and floors must be dicts of name -> "
                                                r"values .* got list and NoneType$"),
    ((BP, BT, S, {"a": -1.0}), r"^floors\['a'\] = -1.0 is out of range: a finite number, "
                                   r"0 <= floors\['a'\] \(a change that counts\)$"),
    ((BP, BT, S, {"a": "0"}), r"^floors\['a'\] = '0' must be a number"),
    ((BP, BT, S, [0.1]), r"^series and floors must be dicts .* got dict and list$"),
])
def test_assess_drift_names_a_bad_series(args, words):
    with pytest.raises(gs.ParameterError, match=words):
        assess_drift(*args)


def test_assess_drift_takes_nan_where_a_value_is_unknown():
    drift = assess_drift(BP, [0.5, 1.5, 1.7, 2.5, math.nan], {"a": [1.0, 2.0, math.nan, 3.0, 3.2]})
    assert drift.window == (2, 3) and not drift.drifting


def test_a_time_beyond_the_floats_is_left_out_like_a_nan():
    assert trend([1, 2, 3, 10**400], [1, 2, 3, 5]).change == pytest.approx(2.0)


def _strip_sums(y, c, L, n, duration=1.0):
    """The core's strip sums (count, C_x, C_y, C_xC_x, C_xC_y, C_yC_y) times dt of disks held
    at heights y with peculiar velocities c for a time ``duration``."""
    j = np.minimum((y / L * n).astype(int), n - 1)
    cols = [np.ones(len(y)), c[:, 0], c[:, 1], c[:, 0] ** 2, c[:, 0] * c[:, 1], c[:, 1] ** 2]
    return np.array([np.bincount(j, weights=w, minlength=n) for w in cols]).T * duration


def test_random_level_is_the_rms_amplitude_of_independent_disks():
    rng = np.random.default_rng(3)
    L, J, n, sigma = 60.0, 900, 30, 0.7
    amps_u, amps_nu, profiles = [], [], []
    for _ in range(400):
        y = rng.uniform(0, L, J)
        c = rng.normal(0.0, sigma, (J, 2))
        p = ProfileMeasure(strips=n).from_core(_strip_sums(y, c, L, n), L, 1.0, 1.0)
        amps_u.append(p.u_modes())
        amps_nu.append(p.nu_modes())
        profiles.append(p)
    rms_u = np.sqrt(np.mean(np.square(amps_u), axis=0))
    rms_nu = np.sqrt(np.mean(np.square(amps_nu), axis=0))
    # Disks spread uniformly are Poisson-like in the strips (multinomial: 1 - 1/n of it).
    np.testing.assert_allclose(rms_u, 2 * sigma / math.sqrt(J), rtol=0.1)
    np.testing.assert_allclose(rms_nu, np.mean([p.concentration_noise for p in profiles])
                               * math.sqrt(1 - 1 / n), rtol=0.1)
    assert np.mean([p.velocity_noise for p in profiles]) == pytest.approx(
        2 * sigma / math.sqrt(J), rel=0.03)


def test_kinetic_stresses_differ_by_exactly_the_mean_flow_energy():
    rng = np.random.default_rng(1)
    L, J, n, gamma, dur = 40.0, 2000, 20, 2.0, 3.0
    y = rng.uniform(0, L, J)
    c = rng.normal(0.0, 0.5, (J, 2))
    band = 4.0 * np.sin(2 * np.pi * y / L)  # a band of 4 gamma d, in the lab's units below
    c[:, 0] += gamma * band
    p = ProfileMeasure(strips=n).from_core(_strip_sums(y, c, L, n, dur), L, gamma, dur)
    gap = p.kinetic_stress_imposed - p.kinetic_stress
    np.testing.assert_allclose(gap, p.mean_flow_stress, rtol=1e-10, atol=1e-14)
    # The same by hand: (1/n) sum_j nu_j du_j^2, du_j the strip mean of C_x / gamma.
    strip = np.minimum((y / L * n).astype(int), n - 1)
    counts = np.bincount(strip, minlength=n)
    du = np.bincount(strip, weights=c[:, 0], minlength=n) / counts / gamma
    nu_j = counts * (math.pi / 4) / (L * L / n)
    assert gap[0, 0] == pytest.approx(np.mean(nu_j * du**2), rel=1e-10)
    assert gap[0, 0] > 0.5 * 0.5 * 16 * J * math.pi / 4 / L**2  # about nu A^2 / 2
    # The band is seen at k = 1 at about its amplitude, far above the random level.
    a = p.u_modes()
    assert a[0] == pytest.approx(4.0, rel=0.05) and a[1] < 0.3 and a[2] < 0.3
    assert a[0] > BAND_THRESHOLD * p.velocity_noise


def test_trend_flags_a_rising_series_and_not_a_flat_noisy_one():
    rng = np.random.default_rng(7)
    t = np.arange(30.0)
    flat = [trend(t, 1.0 + 0.05 * rng.normal(size=30)).drifting for _ in range(200)]
    assert sum(flat) <= 2  # 3 standard errors and 5%: almost never by chance
    rising = 1.0 + 0.01 * t + 0.05 * rng.normal(size=30)  # +30% over the window
    tr = trend(t, rising)
    assert tr.drifting and tr.change == pytest.approx(0.29, abs=0.08)
    # A trend smaller than 5% of the mean is no drift however well measured ...
    assert not trend(t, 1.0 + 0.001 * t).drifting
    # ... and neither is one within the floor (a band amplitude within its random level).
    assert not trend(t, 0.01 * t, floor=0.5).drifting
    assert trend(t, 0.01 * t, floor=0.2).drifting
    assert not trend([1.0, 2.0], [1.0, 5.0]).drifting  # too few points to tell


def _ar1(rng, n, rho, sd):
    """n values of AR(1) noise of lag-1 correlation rho and standard deviation sd."""
    x = np.empty(n)
    x[0] = sd * rng.normal()
    for k in range(1, n):
        x[k] = rho * x[k - 1] + math.sqrt(1.0 - rho * rho) * sd * rng.normal()
    return x


def test_slow_swings_of_a_steady_series_are_no_trend_and_a_real_trend_still_is():
    # Batches of a clustering flow are correlated: a swing lasts several batches. With the
    # errors of independent noise about a third of these steady series read as drifting;
    # from 30 points r is too uncertain to get down to the 0.3% of independent noise.
    rng = np.random.default_rng(11)
    t = np.arange(30.0)
    false = [trend(t, 1.0 + _ar1(rng, 30, 0.8, 0.05)).drifting for _ in range(400)]
    assert sum(false) <= 0.12 * 400  # about 7% (and 35% with independent errors)
    # A rise of 20% over the window through noise of this correlation (3%) is still seen.
    seen = [trend(t, 1.0 + 0.2 * t / 29 + _ar1(rng, 30, 0.8, 0.03)).drifting
            for _ in range(200)]
    assert sum(seen) >= 0.75 * 200


def test_drift_is_judged_over_the_last_periods_without_the_first():
    period = np.repeat(np.arange(1, 5), 10)
    t = np.arange(40.0)
    rng = np.random.default_rng(2)
    transient = np.where(period == 1, 0.5 + 0.05 * t, 1.0) + 0.01 * rng.normal(size=40)
    d = assess_drift(period, t, {"kinetic_T11_imposed": transient})
    assert not d.drifting and d.window == (2, 4) and "no drift over periods 2-4" in d.reason
    rising = 1.0 + 0.01 * t
    d = assess_drift(period, t, {"kinetic_T11_imposed": rising})
    assert d.drifting and d.reason.startswith("drifting: kinetic T11 (against the imposed "
                                              "profile) rose")
    assert d.trends["kinetic_T11_imposed"].relative_change > DRIFT_RTOL
    assert not assess_drift(period[:10], t[:10], {"x": rising[:10]}).drifting


# -- in a run ----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def small():
    return gs.simulate(nu=0.3, e=0.7, L=20.82, seed=1, collisions_per_disk=60, max_periods=6,
                       measure=("stress", "profile"), progress=False)


def test_small_cell_is_uniform_and_its_two_kinetic_stresses_agree(small):
    assert small.steady and "no drift" in small.steady_reason
    p, h = small.profile, small.profile_history
    # A uniform cell's strip means still carry some flow of their own: at this size and
    # length 0.8-3.6% of the kinetic T11 over seeds 1-8, 0.01-0.06% of T22 (measured).
    np.testing.assert_allclose(p.kinetic_stress, p.kinetic_stress_imposed, rtol=0.05)
    assert not h.band and h.band_ratio[-1] < BAND_THRESHOLD
    assert not small.drift.drifting


def test_history_has_every_period_and_batch(small):
    h, n = small.profile_history, len(small.periods)
    assert len(h.periods) == n and h.u_modes.shape == (n, 3) and h.kinetic_stress.shape == (n, 2, 2)
    assert h.batch_period.tolist() == [p for p in range(1, n + 1) for _ in range(gs.run.BATCHES)]
    assert np.all(np.diff(h.batch_time) > 0)
    # The last period of the history is the measured profile, and against the imposed profile
    # each period gives back that period's kinetic stress.
    np.testing.assert_array_equal(h.periods[-1].u, small.profile.u)
    for k, per in enumerate(small.periods):
        np.testing.assert_allclose(h.kinetic_stress_imposed[k], per.stress.kinetic, rtol=1e-9)
    # Batch values average, weighted by their durations, to the period's.
    last = h.batch_period == n
    w = h.batch_duration[last]
    np.testing.assert_allclose(np.tensordot(w, h.batch_kinetic_stress_imposed[last], 1) / w.sum(),
                               h.kinetic_stress_imposed[-1], rtol=1e-9)
    assert w.sum() == pytest.approx(small.periods[-1].duration, rel=1e-12)
    for arr in (h.u_modes, h.batch_time, h.batch_kinetic_stress):
        assert not arr.flags.writeable


@pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")
def test_to_dict_carries_bands_both_kinetic_stresses_and_drift(small):
    d = small.to_dict()
    for key in ("band_u_A1", "band_u_A2", "band_u_A3", "band_nu_A1", "band_u", "band_nu",
                "band_u_noise", "band_nu_noise", "band_ratio", "band", "drifting",
                "drift_reason", "drift_kinetic_T11_imposed_relative", "profile_kinetic_T11",
                "profile_kinetic_T11_imposed", "profile_mean_flow_T11", "period1_band_u",
                f"period{len(small.periods)}_kinetic_T11"):
        assert key in d, key
    assert d["profile_kinetic_T11_imposed"] == pytest.approx(d["kinetic_T11"], rel=1e-9)
    assert d["profile_kinetic_T11_imposed"] - d["profile_kinetic_T11"] == pytest.approx(
        d["profile_mean_flow_T11"], rel=1e-9)
    assert d["drifting"] is False and d["band"] is False
    assert "band_u" not in gs.simulate(nu=0.3, e=0.7, L=20.82, seed=1, collisions_per_disk=20,
                                       max_periods=2, progress=False).to_dict()


@pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")
def test_an_elastic_flow_heats_up_and_is_reported_drifting():
    r = gs.simulate(nu=0.3, e=1.0, L=20.82, seed=1, collisions_per_disk=30, max_periods=4,
                    measure=("stress", "profile"), progress=False)
    assert not r.steady and r.drift.drifting
    assert r.drift.trends["kinetic_T11_imposed"].change > 0
    assert "rose" in r.drift.reason


@pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")
def test_a_drift_in_the_measured_period_sends_the_run_on(monkeypatch, small):
    # Make the drift test fire once, at the period that would have been the measured one.
    from granshear import bands
    from granshear.measure import profile

    calls = {"n": 0}
    real = profile.assess_drift

    def flaky(*args, **kwargs):
        d = real(*args, **kwargs)
        calls["n"] += 1
        if calls["n"] == small.measured_period:
            return bands.Drift(drifting=True, reason="drifting: forced", window=d.window)
        return d

    monkeypatch.setattr(profile, "assess_drift", flaky)
    r = gs.simulate(nu=0.3, e=0.7, L=20.82, seed=1, collisions_per_disk=60, max_periods=6,
                    measure=("stress", "profile"), progress=False)
    assert len(r.periods) > len(small.periods)
    np.testing.assert_array_equal(r.periods[len(small.periods) - 1].stress.total,
                                  small.stress.total)


@pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")
def test_profile_history_survives_checkpoint_and_resume(tmp_path):
    kw = dict(nu=0.3, e=0.5, L=20.82, seed=2, collisions_per_disk=30, max_periods=3,
              measure=("stress", "profile"), progress=False)
    a = gs.simulate(**kw)
    path = tmp_path / "p.gsc"
    gs.simulate(**kw, checkpoint=path)
    b = gs.resume(path)
    np.testing.assert_array_equal(a.profile_history.batch_u_modes,
                                  b.profile_history.batch_u_modes)
    np.testing.assert_array_equal(a.profile_history.kinetic_stress,
                                  b.profile_history.kinetic_stress)
    assert a.drift.reason == b.drift.reason
