"""The run protocol without a simulator: hand-made batches -> period stresses with error bars
-> the steady-state decision."""

import math

import numpy as np
import pytest

import granshear as gs
from granshear import _core
from granshear.run import protocol


def batch(kxx=1.0, kxy=-0.3, kyy=0.6, col=(0.5, -0.2, -0.2, 0.4), duration=1.0, **kw):
    """A batch whose kinetic and collisional stresses are the given ones (times duration)."""
    fields = dict(duration=duration, steps=100, kinetic=[kxx * duration, kxy * duration,
                                                         kyy * duration],
                  impulse_moment=[c * duration for c in col], collisions=50, first_contacts=45,
                  overlap_all=0.5, overlap_first=0.4, overlap_max=0.03, impact_speed=20.0,
                  dt_min=0.01, dt_max=0.02, zero_offset_instants=1, spin=[0.0] * 4)
    fields.update(kw)
    return _core.Batch(**fields)


SCALE = 1.0


def period(values, **kw):
    """A period of batches with kinetic T11 = each value."""
    return [batch(kxx=v, **kw) for v in values]


def test_batches_sum_with_plus():
    a, b = batch(duration=1.0), batch(duration=2.0)
    s = a + b
    assert s.duration == 3.0 and s.steps == 200 and s.collisions == 100
    assert s.kinetic == pytest.approx([3.0, -0.9, 1.8])
    assert s.overlap_max == 0.03 and s.dt_min == 0.01
    assert protocol.total([a, b]) == s and protocol.total([]) == _core.Batch()
    assert _core.Batch(**s.as_dict()) == s


def test_period_stress_is_the_ratio_of_sums():
    batches = [batch(kxx=1.0, duration=1.0), batch(kxx=2.0, duration=3.0)]
    s = protocol.period_stress(batches, SCALE)
    assert s.kinetic[0, 0] == pytest.approx((1.0 + 6.0) / 4.0)
    assert s.kinetic[0, 1] == s.kinetic[1, 0] == pytest.approx(-0.3)
    np.testing.assert_allclose(s.collisional, [[0.5, -0.2], [-0.2, 0.4]])
    assert protocol.period_stress(batches, 2.0).kinetic[0, 0] == pytest.approx(3.5)


def test_error_bars_are_the_standard_error_of_the_batch_means():
    values = [1.0, 1.2, 0.9, 1.1, 1.05, 0.95, 1.3, 0.8, 1.0, 1.15]
    s = protocol.period_stress(period(values), SCALE)
    mean = sum(values) / len(values)
    sem = math.sqrt(sum((v - mean) ** 2 for v in values) / (len(values) - 1) / len(values))
    assert s.kinetic_err[0, 0] == pytest.approx(sem, rel=1e-12)
    assert s.total_err[0, 0] == pytest.approx(sem, rel=1e-12)  # the collisional part is fixed
    assert s.collisional_err[0, 0] == pytest.approx(0.0, abs=1e-15)
    assert np.isnan(protocol.period_stress(period([1.0]), SCALE).total_err).all()


def test_two_agreeing_periods_are_steady_and_the_next_is_measured():
    noise = [0.0, 0.02, -0.02, 0.01, -0.01, 0.015, -0.015, 0.005, -0.005, 0.0]
    p1 = period([1.0 + n for n in noise])
    p2 = period([1.01 + n for n in noise])
    kw = dict(scale=SCALE, max_periods=6)
    assert protocol.after_period([p1], None, **kw) == (None, False)
    assert protocol.after_period([p1, p2], None, **kw) == (2, False)
    assert protocol.after_period([p1, p2, p2], 2, **kw) == (2, True)
    steady, reason = protocol.verdict(2, max_periods=6)
    assert steady and reason == "periods 1 and 2 agree"


def test_agreement_in_the_last_period_says_the_measured_period_was_one_of_the_two():
    """Periods 1 and 2 agree at max_periods = 2: no period after them was left, so the
    measured period is the second of them, and the reason says so."""
    noise = [0.0, 0.02, -0.02, 0.01, -0.01, 0.015, -0.015, 0.005, -0.005, 0.0]
    p1, p2 = period([1.0 + n for n in noise]), period([1.01 + n for n in noise])
    assert protocol.after_period([p1, p2], None, scale=SCALE, max_periods=2) == (2, True)
    steady, reason = protocol.verdict(2, max_periods=2)
    assert steady and reason == ("periods 1 and 2 agree, the last of max_periods = 2: the "
                                 "measured period is the second of them, not one after")
    r = gs.simulate(nu=0.3, e=0.5, L=16.0, seed=2, collisions_per_disk=50, max_periods=2,
                    progress=False)
    assert r.steady and r.measured_period == 2 and "not one after" in r.steady_reason


def test_a_drifting_sequence_is_not_steady():
    noise = [0.0, 0.01, -0.01, 0.005, -0.005, 0.0, 0.01, -0.01, 0.005, -0.005]
    periods, steady_at, done = [], None, False
    for k in range(4):  # each period 20% hotter than the one before
        periods.append(period([1.2**k + n for n in noise]))
        steady_at, done = protocol.after_period(periods, steady_at, scale=SCALE, max_periods=4)
        assert steady_at is None
    assert done
    steady, reason = protocol.verdict(steady_at, max_periods=4)
    assert not steady and "no two successive periods agreed in 4 periods" in reason


def test_a_slow_rise_that_passes_two_periods_is_a_drift():
    """Total T11 rising 4% a period: each period agrees with the one before (within 5%), so the
    two-period test alone calls period 2 steady and measures period 3, on the way up. The
    stresses' drift test sees the rise across periods 2-3 and sends the run on to the end."""
    noise = [0.0, 0.004, -0.004, 0.002, -0.002, 0.003, -0.003, 0.001, -0.001, 0.0]
    rise = 0.04 * 1.5 / 10  # per batch: 4% a period of the total T11 (kinetic 1 + 0.5)
    periods, steady_at, done = [], None, False
    decisions = []
    for k in range(5):
        periods.append(period([1.0 + rise * (10 * k + j) + noise[j] for j in range(10)]))
        if k:  # within 5% of the period before
            assert protocol.agree(protocol.period_stress(periods[-1], SCALE),
                                  protocol.period_stress(periods[-2], SCALE))
        steady_at, done = protocol.after_period(periods, steady_at, scale=SCALE, max_periods=5)
        decisions.append(steady_at)
    assert decisions == [None, 2, None, None, None] and done
    d = protocol.stress_drift(periods, SCALE)
    assert d.drifting and d.window == (3, 5) and "drifting: T11 rose" in d.reason
    steady, reason = protocol.verdict(steady_at, max_periods=5, drift_reason=d.reason,
                                      drifting=d.drifting)
    assert not steady and reason == f"{d.reason} (no steady state in 5 periods)"
    # Batches 20-49: a change of 29 rises on a mean of 1.5 + 34.5 rises.
    assert d.trends["total_T11"].relative_change == pytest.approx(29 * rise / (1.5 + 34.5 * rise),
                                                                  rel=0.02)
    # The same periods without the rise: steady at 2, measured at 3, no drift.
    flat = [period([1.0 + n for n in noise]) for _ in range(3)]
    assert protocol.after_period(flat[:2], None, scale=SCALE, max_periods=5) == (2, False)
    assert protocol.after_period(flat, 2, scale=SCALE, max_periods=5) == (2, True)
    assert not protocol.stress_drift(flat, SCALE).drifting


def test_the_stress_drift_judges_two_periods_at_least():
    """A trend within the second period alone (10% across its ten batches, its mean that of the
    first) does not stop the two-period test: a line through one short period's batches is
    mostly noise. From the third period on the same trend counts."""
    p1 = period([1.0] * 10)
    p2 = period([0.95 + 0.1 * j / 9 for j in range(10)])
    assert protocol.stress_drift([p1, p2], SCALE).window is None
    assert protocol.after_period([p1, p2], None, scale=SCALE, max_periods=6) == (2, False)
    d = protocol.stress_drift([p1, p2, p2], SCALE)
    assert d.window == (2, 3) and not d.drifting  # the saw-tooth has no trend across both


def test_agreement_within_the_relative_tolerance_or_three_sigma():
    tight = period([1.0] * 10)
    # Total T11 = 1.5 (kinetic 1 + collisional 0.5); identical batches: no error bars.
    off = period([1.0 + 0.5 * protocol.STEADY_RTOL * 1.5] * 10)
    far = period([1.0 + 2.0 * protocol.STEADY_RTOL * 1.5] * 10)
    a, b, c = (protocol.period_stress(p, SCALE) for p in (tight, off, far))
    assert protocol.agree(b, a) and not protocol.agree(c, a)
    # With error bars, 3 combined standard errors are enough.
    noisy = period([1.0 + 0.2 * (-1) ** k for k in range(10)], duration=1.0)
    d = protocol.period_stress(noisy, SCALE)
    assert protocol.agree(d, c) == (abs(d.total[0, 0] - c.total[0, 0]) <= 3 * d.total_err[0, 0])


def test_a_drift_or_no_dissipation_keeps_a_run_from_steady():
    p = period([1.0] * 10)
    kw = dict(scale=SCALE, max_periods=6)
    assert protocol.after_period([p, p], None, drifting=True, **kw) == (None, False)
    # A drift in the measured period sends the run on.
    assert protocol.after_period([p, p, p], 2, drifting=True, **kw) == (None, False)
    assert protocol.after_period([p, p], None, steady_possible=False, **kw) == (None, False)
    assert protocol.verdict(2, max_periods=6, drift_reason="drifting: x", drifting=True) == (
        False, "drifting: x")
    assert not protocol.verdict(None, max_periods=6, steady_possible=False)[0]


def test_period_record_leaves_overlaps_out_for_the_event_strategy():
    p = period([1.0] * 10)
    r = protocol.period_record(1, p, scale=SCALE, n_disks=10, gamma=1.0, wall=0.5)
    assert r.mean_overlap == pytest.approx(0.01) and r.repeat_fraction == pytest.approx(0.1)
    assert r.collisions == 500 and r.steps == 1000 and r.collisions_per_disk == 100.0
    assert r.temperature == pytest.approx((1.0 + 0.6) / 20)
    e = protocol.period_record(1, p, scale=SCALE, n_disks=10, gamma=1.0, wall=0.5,
                               overlaps=False)
    assert e.mean_overlap is None and e.repeat_fraction is None and e.dt_mean is None


def test_errors_larger_than_the_values_agree_with_nothing():
    """The 3-sigma branch needs values its errors resolve: a period whose batches scatter by
    more than their mean (a flow that jammed within it) agrees only within the tolerance."""
    calm = protocol.period_stress(period([1.0 + 0.01 * (-1) ** k for k in range(10)]), SCALE)
    wild = protocol.period_stress(period([0.1] * 9 + [30.0]), SCALE)
    assert wild.total_err[0, 0] > wild.total[0, 0] / 3  # not resolved from zero
    x, y, err = wild.total[0, 0], calm.total[0, 0], np.hypot(wild.total_err[0, 0],
                                                             calm.total_err[0, 0])
    assert abs(x - y) <= 3 * err  # the old rule would have called them agreed
    assert not protocol.agree(wild, calm) and not protocol.agree(calm, wild)
    # Resolved values still agree through their errors.
    noisy = protocol.period_stress(period([1.0 + 0.2 * (-1) ** k for k in range(10)]), SCALE)
    assert noisy.total[0, 0] > 3 * noisy.total_err[0, 0]
    assert protocol.agree(noisy, calm)
    # And any two agree within the tolerance, errors or none.
    assert protocol.agree(wild, wild)


def test_a_run_without_steady_state_names_bursts_of_collisions():
    bursty = [1.0, 0.01, 0.02]
    steady, reason = protocol.verdict(None, max_periods=3, durations=bursty)
    assert not steady and "spread 100-fold" in reason and "v0" in reason
    assert "spread" not in protocol.verdict(None, max_periods=3, durations=[1.0, 0.5])[1]
    assert "spread" not in protocol.verdict(None, max_periods=3, durations=[0.0, 1.0])[1]


def test_a_jammed_event_driven_start_is_not_called_steady():
    """nu = 0.7, e = 0.2, tc = 1e-10, periods of 500 collisions per disk: the starting lattice
    jams in the second period (its collisions in a hundredth of the first period's time, T11
    about 100 with batch errors as large). It used to agree with the first period through those
    errors and be measured as steady, T11 = 76; now the run finds no steady state and says why."""
    with pytest.warns(gs.NoSteadyStateWarning, match="jammed or collapsed in bursts"):
        r = gs.simulate(nu=0.7, e=0.2, L=gs.CLASSIC_L[32], seed=0, strategy="event", tc=1e-10,
                        collisions_per_disk=500, progress=False, threads=1)
    assert not r.steady
    durations = [p.duration for p in r.periods]
    assert max(durations) > 100 * min(durations)


def test_a_run_keeps_its_stress_drift_test():
    """Every run's Result carries the stresses' drift test that let it be steady, and a
    sweep's row its relative trends."""
    r = gs.simulate(nu=0.3, e=0.7, L=20.82, seed=1, collisions_per_disk=60, progress=False,
                    threads=1)
    d = r.stress_drift
    assert r.steady and not d.drifting
    assert d.window == (max(2, r.measured_period - 2), r.measured_period)
    row = r.to_dict()
    assert row["stress_drifting"] is False
    assert row["stress_drift_T11_relative"] == d.trends["total_T11"].relative_change
    assert set(d.trends) == {"total_T11", "total_T22", "total_minus_T21"}
