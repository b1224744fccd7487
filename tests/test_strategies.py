"""The three strategies on the same scenes: the overlap method and soft disks converge toward
the exact event-driven stresses as their knobs shrink, and agree at the smallest knob."""

import dataclasses
import warnings

import numpy as np
import pytest

import granshear as gs
from granshear.accuracy import accuracy_cost

RUN = dict(collisions_per_disk=300, max_periods=4)


def mean_total(scene, seeds, run=RUN):
    rs = [gs.simulate(dataclasses.replace(scene, seed=s), **run) for s in seeds]
    t = np.array([r.stress.total for r in rs])
    return t.mean(axis=0), t.std(axis=0, ddof=1) / np.sqrt(len(rs))


@pytest.fixture(scope="module")
def dense_reference():
    scene = gs.Scene(nu=0.6, e=0.5, L=20.82, strategy="event")
    return scene, mean_total(scene, range(1, 5))


def test_event_strategy_runs_the_protocol(dense_reference):
    scene, (ref, err) = dense_reference
    r = gs.simulate(dataclasses.replace(scene, seed=1), **RUN)
    assert r.steady and r.scene.strategy == "event"
    assert ref[0, 0] > 0 and ref[1, 0] < 0 and np.all(err > 0)


def test_overlap_method_converges_to_the_event_driven_stresses(dense_reference):
    scene, (ref, err) = dense_reference
    dev = {}
    for tol in (0.02, 0.001):
        sc = scene.with_strategy("overlap", tolerance=tol)
        mean, e = mean_total(sc, range(1, 5))
        dev[tol] = np.abs(mean[0, 0] / ref[0, 0] - 1), np.hypot(e[0, 0], err[0, 0]) / ref[0, 0]
    assert dev[0.001][0] < dev[0.02][0]  # the deviation falls with the tolerance
    # At the small tolerance the two agree within their error bars (3 sigma) or 2%.
    assert dev[0.001][0] < max(3 * dev[0.001][1], 0.02), dev


def test_soft_disks_converge_to_the_event_driven_stresses(dense_reference):
    scene, (ref, err) = dense_reference
    t_free = gs.scene.mean_free_time(scene.real_nu, scene.e)
    dev = {}
    for frac in (0.2, 0.01):
        sc = scene.with_strategy("soft", contact_time=frac * t_free)
        mean, e = mean_total(sc, range(1, 3))
        dev[frac] = np.abs(mean[0, 0] / ref[0, 0] - 1), np.hypot(e[0, 0], err[0, 0]) / ref[0, 0]
    assert dev[0.01][0] < dev[0.2][0]
    assert dev[0.01][0] < max(3 * dev[0.01][1], 0.03), dev


def test_dilute_scene_all_three_agree():
    scene = gs.Scene(nu=0.1, e=0.5, L=20.82)
    seeds, run = range(1, 7), dict(collisions_per_disk=500, max_periods=6)
    ref, err = mean_total(scene.with_strategy("event"), seeds, run)
    for kw in (dict(strategy="overlap", tolerance=0.005), dict(strategy="soft")):
        mean, e = mean_total(scene.with_strategy(**kw), seeds, run)
        for i, j in ((0, 0), (1, 1), (1, 0)):
            assert abs(mean[i, j] - ref[i, j]) < max(3 * np.hypot(e[i, j], err[i, j]),
                                                     0.03 * abs(ref[i, j])), (kw, i, j)


def test_accuracy_cost_table_and_plot(tmp_path):
    pytest.importorskip("matplotlib")
    cost = accuracy_cost(nu=0.3, e=0.5, L=20.82, tolerances=(0.02, 0.005),
                         contact_fractions=(0.05,), seeds=2, collisions_per_disk=100,
                         max_periods=3)
    t = cost.table
    assert list(t["strategy"]) == ["overlap", "overlap", "overlap+contact_time",
                                   "overlap+contact_time", "soft", "event"]
    ext = cost.extrapolated
    assert list(ext["strategy"]) == ["overlap", "overlap+contact_time", "soft"]
    # Two points per ladder: the line through them (whatever its weights), at zero knob.
    lad = t[t.strategy == "overlap"]
    slope = (lad["T11"].iloc[0] - lad["T11"].iloc[1]) / (0.02 - 0.005)
    assert ext["T11"].iloc[0] == pytest.approx(lad["T11"].iloc[1] - 0.005 * slope)
    assert np.isfinite(ext["T11_err"].iloc[:2]).all() and np.isfinite(ext["T11_dev"].iloc[:2]).all()
    assert np.isnan(ext["T11"].iloc[2])  # one soft point: nothing to extrapolate
    assert np.all(t["wall_time"] > 0) and t.loc[t.strategy == "event", "max_dev"].iloc[0] == 0
    assert {"T11", "T11_err", "T11_dev", "-T21_dev", "max_dev"} <= set(t.columns)
    fig = cost.plot(path=tmp_path / "front.png")
    assert fig is not None and (tmp_path / "front.png").stat().st_size > 5000
    assert "overlap" in str(cost) and "extrapolated" in str(cost)


def test_event_strategy_has_checkpoints_and_every_measurement(tmp_path):
    """The event-driven strategy goes through the same path as the others: measurements,
    checkpoints (bit for bit), rough disks and sizes; only its diagnostics differ."""
    kw = dict(nu=0.3, L=20.82, seed=1, strategy="event", collisions_per_disk=40,
              max_periods=3, measure=("stress", "spectrum", "pair_correlation", "collisions",
                                      "profile"))
    a = gs.simulate(e=0.5, **kw)
    assert a.strategy == "event" and isinstance(a.diagnostics, gs.EventDiagnostics)
    assert a.mean_overlap is None and a.steps_per_collision is None
    assert a.dt_history.shape == (0, 2) and a.controller == {}
    assert a.spectrum is not None and a.pair_correlation is not None and a.profile is not None
    gs.simulate(e=0.5, checkpoint=tmp_path / "e.gsc", **kw)
    b = gs.resume(tmp_path / "e.gsc")
    assert np.array_equal(a.stress.total, b.stress.total)
    assert np.array_equal(a.positions, b.positions)
    r = gs.simulate(contact=gs.Rough(0.8, 0.5, 0.4), diameters=gs.Bidisperse(1.4),
                    **dict(kw, measure=("stress",)))
    assert r.spin is not None and r.diameters is not None


@pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")
def test_strategies_report_their_own_diagnostics():
    run = dict(collisions_per_disk=30, max_periods=2, progress=False)
    o = gs.simulate(nu=0.3, e=0.5, L=20.82, **run)
    assert o.strategy == "overlap" and isinstance(o.diagnostics, gs.OverlapDiagnostics)
    assert o.controller == o.diagnostics.controller and o.controller["retunes"] > 0
    assert o.dt_history is o.diagnostics.dt_history and len(o.dt_history) > 0
    s = gs.simulate(nu=0.3, e=0.5, L=20.82, strategy="soft", **run)
    assert s.strategy == "soft" and isinstance(s.diagnostics, gs.SoftDiagnostics)
    assert s.diagnostics.dt == pytest.approx(s.scene.resolved_contact_time() / 50)
    assert s.controller == {} and s.dt_history.shape == (0, 2)
    assert "controller_retunes" not in s.to_dict()


def test_accuracy_cost_refuses_bad_arguments_before_any_run(monkeypatch):
    import granshear.accuracy as acc

    def no_run(*a, **k):
        raise AssertionError("a run started")

    monkeypatch.setattr(acc, "simulate", no_run)
    base = dict(nu=0.3, e=0.5, L=14.0)
    for kw, name in ((dict(seeds=0), "seeds"), (dict(reference="Event"), "reference"),
                     (dict(tolerances=(0.02, 0.5)), "tolerance"),
                     (dict(contact_fractions=(0.0,)), "contact_time"),
                     (dict(contact=gs.Rough(0.5, 0.3, 0.1), e=None, contact_fractions=(0.02,)),
                      "contact")):
        with pytest.raises(gs.ParameterError, match=name):
            accuracy_cost(**{**base, **kw})


def test_accuracy_cost_of_rough_disks_has_no_soft_ladder():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gs.NoSteadyStateWarning)
        cost = accuracy_cost(nu=0.3, L=14.0, contact=gs.Rough(0.5, 0.3, 0.1), seeds=1,
                             tolerances=(0.02,), corrections=(None,), collisions_per_disk=20,
                             max_periods=2)
    assert list(cost.table["strategy"]) == ["overlap", "event"]


@pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")  # two short periods
def test_a_controller_that_lost_its_tolerance_says_so():
    """At nu = 0.85 in a small cell the step sits at its floor and the mean overlap runs to
    several tolerances: a ToleranceWarning says so; at nu = 0.3 the tolerance is held."""
    with pytest.warns(gs.ToleranceWarning, match=r"times the tolerance \(dt at its floor"):
        r = gs.simulate(nu=0.85, e=0.9, L=10.0, seed=1, collisions_per_disk=50, max_periods=2,
                        progress=False)
    assert r.mean_overlap > 1.5 * r.scene.tolerance
    held = gs.simulate(nu=0.3, e=0.5, L=14.0, seed=1, collisions_per_disk=50, max_periods=2,
                       progress=False)  # a ToleranceWarning here fails (an error in the tests)
    assert held.mean_overlap < 1.5 * held.scene.tolerance
