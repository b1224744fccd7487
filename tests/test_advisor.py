"""The accuracy advisor: its optimiser against the closed-form optimum, its fits on exact data,
a short advice on a small scene (finite, within its target, runnable), and its errors."""

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import granshear as gs
from granshear import advisor


def test_the_optimiser_finds_the_closed_form_optimum():
    # bias a k, cost beta / k, variance s: the wall time 3 J/2 s / (t^2 - a^2 k^2) * beta / k
    # is least at k = t / (a sqrt 3), where the bias is the target over sqrt 3.
    a, beta, s, t, half = 2.0, 1e-8, 0.09, 0.01, 500.0
    grid = np.geomspace(1e-4, 1e-2, 2001)
    c = advisor._best("overlap", "tolerance", grid, lambda q, k: a * k, lambda k: beta / k,
                      {"T11": s, "T22": s, "-T21": s}, t, half)
    k = t / (a * math.sqrt(3))
    least = advisor.PERIODS * half * s / (t**2 - (a * k) ** 2) * beta / k
    # The knob and period length are rounded to two digits: within 10% of the least time.
    assert least <= c.wall_time <= 1.1 * least
    assert c.value == pytest.approx(k, rel=0.15)
    assert c.bias == pytest.approx(a * c.value) and c.error <= t * 1.0001
    cpd = s / (t**2 - (a * c.value) ** 2)
    assert cpd <= c.collisions_per_disk <= 1.1 * cpd + 1
    assert c.wall_time == pytest.approx(advisor.PERIODS * c.collisions_per_disk * half
                                        * beta / c.value)


def test_a_bias_above_the_target_everywhere_has_no_pick():
    c = advisor._best("overlap", "tolerance", np.geomspace(0.01, 0.04, 5), lambda q, k: 1.0,
                      lambda k: 1.0, {"T11": 1.0, "T22": 1.0, "-T21": 1.0}, 0.01, 10.0)
    assert c.collisions_per_disk is None and c.wall_time == math.inf and "bias" in c.note


def test_the_line_and_cost_fits_recover_exact_data():
    x = np.array([0.0, 0.01, 0.02, 0.04])
    c0, c1, err = advisor._line(x, 2.0 - 3.0 * x, np.full(4, 0.01))
    assert (c0, c1) == pytest.approx((2.0, -3.0)) and err < 1.0
    knobs = np.array([0.01, 0.02, 0.04])
    assert advisor._cost_fit(knobs, 1e-6 + 2e-8 / knobs) == pytest.approx((1e-6, 2e-8))
    alpha, beta = advisor._cost_fit(knobs, 3e-8 / knobs - 1e-7)  # no negative fixed cost
    assert alpha == 0.0 and beta > 0
    # A flat cost (a corrected ladder whose work per collision hides its steps) takes the
    # floor given for beta, and alpha what is left.
    flat = np.full(3, 5e-7)
    assert advisor._cost_fit(knobs, flat) == pytest.approx((5e-7, 0.0))
    alpha, beta = advisor._cost_fit(knobs, flat, beta_min=1e-9)
    assert beta == 1e-9 and alpha == pytest.approx(5e-7 - 1e-9 * np.mean(1 / knobs))


def _candidate(strategy, wall, bias, time_err=0.0):
    return advisor.Candidate(strategy, "tolerance", 0.01, 1000, bias, 0.005,
                             math.hypot(bias, 0.005), wall, time_err=time_err)


def _advice(candidates):
    return advisor.Advice(scene=gs.Scene(nu=0.3, e=0.5, L=10.41), target=0.01,
                          collisions_per_disk=1000, predicted_error=0.01,
                          predicted_wall_time=candidates[0].wall_time,
                          candidates=tuple(candidates), pilots=None)


def test_a_tie_in_wall_time_goes_to_the_less_biased_way():
    # The two advices at nu = 0.6, 1% of docs/accuracy.md: 2.53 s event-driven against 2.55 s
    # corrected, and the other way round: either way the exact strategy.
    for event, corrected in ((2.53, 2.55), (2.55, 2.53)):
        ranked = advisor._pick([_candidate("overlap+contact_time", corrected, 0.004),
                                _candidate("event", event, 0.0)])
        assert ranked[0].strategy == "event"
        assert ("timing noise" in ranked[0].note) == (event > corrected)
        assert set(_advice(ranked).ties) == {"event", "overlap+contact_time"}
    # Out of the band the fastest wins, however biased.
    ranked = advisor._pick([_candidate("event", 3.0, 0.0),
                            _candidate("overlap+contact_time", 2.0, 0.004)])
    assert ranked[0].strategy == "overlap+contact_time" and ranked[0].note == ""
    assert _advice(ranked).ties == ("overlap+contact_time",)
    # Noisy timings widen the band: twice the combined error of the two costs.
    pick, _ = advisor._pick([_candidate("event", 3.0, 0.0, 0.2),
                             _candidate("overlap+contact_time", 2.0, 0.004, 0.2)])
    assert pick.strategy == "event"


@given(walls=st.lists(st.floats(0.01, 100.0), min_size=2, max_size=4),
       biases=st.lists(st.floats(0.0, 0.01), min_size=4, max_size=4),
       errs=st.lists(st.floats(0.0, 0.3), min_size=4, max_size=4))
def test_the_pick_is_the_least_biased_of_the_ties_with_the_fastest(walls, biases, errs):
    names = ("event", "overlap", "overlap+contact_time", "soft")[:len(walls)]
    cands = [_candidate(n, w, b, e)
             for n, w, b, e in zip(names, walls, biases[:len(walls)], errs[:len(walls)],
                                   strict=True)]
    ranked = advisor._pick(cands)
    pick, fastest = ranked[0], min(cands, key=lambda c: c.wall_time)
    assert sorted(c.strategy for c in ranked) == sorted(c.strategy for c in cands)
    assert [c.wall_time for c in ranked[1:]] == sorted(c.wall_time for c in ranked[1:])
    assert pick.wall_time <= fastest.wall_time * (1 + advisor.tie_band(fastest, pick))
    for c in cands:  # no tie with the fastest is less biased than the pick
        if c.wall_time <= fastest.wall_time * (1 + advisor.tie_band(fastest, c)):
            assert pick.bias <= c.bias


def test_round_up_keeps_two_digits_and_never_rounds_down():
    for x in (1.0, 99.2, 101.0, 1234.0, 56789.1):
        r = advisor._round_up(x)
        assert r >= x and len(str(r).rstrip("0")) <= 2


@pytest.fixture(scope="module")
def advice():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gs.NoSteadyStateWarning)
        return gs.advise(gs.Scene(nu=0.3, e=0.5, L=10.41, seed=1), target=0.05, seeds=1,
                         pilot_collisions_per_disk=60, threads=1)


def test_an_advice_on_a_small_scene_meets_its_target(advice):
    assert advice.predicted_error <= 0.05 * 1.0001
    assert 0 < advice.predicted_wall_time < math.inf
    assert advice.collisions_per_disk >= advisor.MIN_CPD
    assert advice.strategy in ("overlap", "overlap+contact_time", "event", "soft")
    assert advice.scene.nu == 0.3 and advice.scene.e == 0.5 and advice.scene.L == 10.41
    ranked = [c.wall_time for c in advice.candidates]
    # The pick first, the others fastest first; the pick ties with the fastest at worst.
    assert ranked[1:] == sorted(ranked[1:]) and len(advice.candidates) == 4
    fastest = min(advice.candidates, key=lambda c: c.wall_time)
    pick = advice.candidates[0]
    assert pick.wall_time <= fastest.wall_time * (1 + advisor.tie_band(fastest, pick))
    assert advice.ties[0] == fastest.strategy and pick.strategy in advice.ties
    # The event pilot and 3 tolerances of each overlap rule, and one soft pilot unless its
    # measured cost pruned it (which depends on the machine's timings).
    soft = next(c for c in advice.candidates if c.strategy == "soft")
    assert len(advice.pilots) == 7 + (not soft.note.startswith("pruned"))
    text = advice.explain()
    assert advice.candidates[0].strategy in text and "standard error" in text


def test_the_advised_run_has_about_the_predicted_standard_error(advice):
    r = advice.run(threads=1, progress=False)
    assert r.scene.strategy == advice.scene.strategy
    # The model's s from the pilots' batch errors (periods of 60 collisions per disk) against
    # the advised run's (of its own period length): the error falls as 1/sqrt(collisions).
    for q, (i, j) in (("T11", (0, 0)), ("T22", (1, 1)), ("-T21", (1, 0))):
        s_run = r.stress.total_err[i, j] / abs(r.stress.total[i, j]) * math.sqrt(
            r.collisions_per_disk)
        assert 0.5 < s_run / advice.model["s_batches"][q] < 2.0
        assert advice.model["s"][q] >= advice.model["s_batches"][q]


def test_simulate_accuracy_runs_the_advice():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gs.NoSteadyStateWarning)
        r = gs.simulate(nu=0.3, e=0.5, L=10.41, seed=2, accuracy=0.08, threads=1,
                        progress=False)
    assert r.advice is not None and r.scene == r.advice.scene
    assert math.isclose(r.collisions_per_disk, r.advice.collisions_per_disk, rel_tol=0.05)


@pytest.mark.parametrize("kw, name", [
    (dict(target=0.0), "target"), (dict(target=0.7), "target"), (dict(seeds=0), "seeds"),
    (dict(pilot_collisions_per_disk=5), "pilot_collisions_per_disk"),
    (dict(pilot_tolerances=(0.01,)), "pilot_tolerances")])
def test_bad_advisor_input_names_the_parameter(kw, name):
    with pytest.raises(gs.ParameterError, match=name):
        gs.advise(gs.Scene(nu=0.3, e=0.5, L=10.41), **kw)


def test_elastic_disks_have_no_steady_state_to_advise_on():
    with pytest.raises(gs.ParameterError, match="e = 1"):
        gs.advise(gs.Scene(nu=0.3, e=1.0, L=10.41))


def test_accuracy_and_collisions_per_disk_exclude_each_other():
    with pytest.raises(gs.ParameterError, match="collisions_per_disk = 100: accuracy"):
        gs.simulate(nu=0.3, e=0.5, L=10.41, accuracy=0.01, collisions_per_disk=100)
    for bad in ("1%", 0.0, 0.7, True):
        with pytest.raises(gs.ParameterError, match="accuracy = .* 1e-4 < accuracy < 0.5"):
            gs.simulate(nu=0.3, e=0.5, L=10.41, accuracy=bad)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(nu=st.floats(0.05, 0.75), e=st.floats(0.0, 0.95), L=st.floats(6.0, 12.0),
       target=st.floats(0.01, 0.3))
def test_every_advice_is_finite_or_a_named_error(nu, e, L, target):
    try:
        scene = gs.Scene(nu=nu, e=e, L=L, seed=3)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", gs.NoSteadyStateWarning)
            a = gs.advise(scene, target=target, seeds=1, pilot_collisions_per_disk=20,
                          threads=1)
    except (gs.ParameterError, gs.SimulationError) as err:
        assert str(err)
        return
    assert math.isfinite(a.predicted_error) and a.predicted_error <= target * 1.0001
    assert math.isfinite(a.predicted_wall_time) and a.predicted_wall_time > 0
    assert a.collisions_per_disk >= advisor.MIN_CPD
    for c in a.candidates:
        assert c.collisions_per_disk is None or (math.isfinite(c.error) and c.error <= target
                                                 * 1.0001)


def test_a_dense_inelastic_scene_is_warned_about_its_event_anchor(monkeypatch):
    piloted = []
    real_pilot = advisor._pilot
    monkeypatch.setattr(advisor, "_pilot",
                        lambda scene, *a: piloted.append(scene) or real_pilot(scene, *a))
    kw = dict(target=0.08, seeds=1, pilot_collisions_per_disk=30, threads=1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gs.NoSteadyStateWarning)
        plain = gs.advise(gs.Scene(nu=0.6, e=0.2, L=10.41, seed=1), **kw)
        fine = gs.advise(gs.Scene(nu=0.6, e=0.2, L=10.41, seed=1, strategy="event", tc=1e-8),
                         **kw)
    assert len(plain.warnings) == 1 and "strategy='event', tc=1e-8" in plain.warnings[0]
    assert "warning: dense and strongly inelastic" in plain.explain()
    assert fine.warnings == ()
    # The anchor of each advice: the default TC time for the plain scene, the scene's own for
    # the fine one (which strategy then wins depends on the pilots' wall times, not tested).
    anchors = [s.tc for s in piloted if s.strategy == "event"]
    assert anchors == [None, 1e-8]
    if fine.scene.strategy == "event":
        assert fine.scene.tc == 1e-8


@pytest.mark.parametrize("extra", [dict(contact=gs.Rough(0.5, mu=0.3, beta0=0.2)),
                                   dict(contact=gs.Smooth(0.5, v0=0.01)),
                                   dict(e=0.7, diameters=gs.Bidisperse(1.4, 0.5))])
def test_an_advice_keeps_the_scenes_effects_and_names_what_cannot_run_them(extra):
    scene = gs.Scene(nu=0.3, L=12.0, seed=1, **extra)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gs.NoSteadyStateWarning)
        a = gs.advise(scene, target=0.08, seeds=1, pilot_collisions_per_disk=30, threads=1)
    assert (a.scene.contact, a.scene.diameters) == (scene.contact, scene.diameters)
    soft = next(c for c in a.candidates if c.strategy == "soft")
    if "diameters" not in extra:  # rough disks and v0 have no soft-disk strategy
        assert soft.note.startswith("not available for this scene") and soft.wall_time == math.inf
    assert math.isfinite(a.predicted_wall_time)
