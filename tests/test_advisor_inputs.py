"""The advisor's input handling: options checked as simulate checks them and before any pilot,
numpy integers taken, pilot ladders refused by name, and periods within simulate's range."""

import math
import re
import warnings

import numpy as np
import pytest

import granshear as gs
from granshear import advisor
from granshear.run import MAX_COLLISIONS_PER_DISK, check_protocol

SCENE = dict(nu=0.3, e=0.5, L=12.0, seed=1)
QUICK = dict(target=0.1, seeds=1, pilot_collisions_per_disk=20)


class PilotStartedError(Exception):
    """Raised by a pilot: every check before it passed."""


@pytest.fixture
def no_pilot(monkeypatch):
    def pilot(*args, **kwargs):
        raise PilotStartedError

    monkeypatch.setattr(advisor, "_pilot", pilot)


def _message(call, **kw):
    with pytest.raises(gs.ParameterError) as err:
        call(**kw)
    return str(err.value)


@pytest.mark.parametrize("threads", [0, "2", 1.0, 2000])
def test_bad_threads_are_simulates_error_before_any_pilot(no_pilot, threads):
    plain = _message(gs.simulate, scene=gs.Scene(**SCENE), collisions_per_disk=20,
                     threads=threads)
    assert plain.startswith("threads = ")
    assert _message(gs.advise, scene=gs.Scene(**SCENE), threads=threads, **QUICK) == plain
    assert _message(gs.simulate, scene=gs.Scene(**SCENE), accuracy=0.1,
                    threads=threads) == plain


@pytest.mark.parametrize("kw", [
    dict(max_periods=0), dict(max_periods=2.5), dict(measure=("spectra",)),
    dict(measure=(gs.PairCorrelationMeasure(r_max=100.0),)),
    dict(checkpoint="/nonexist/x.gsc"), dict(checkpoint_every=0),
    dict(trajectory="/nonexist/t.gsd"), dict(trajectory="t.gsd", trajectory_every=0.0)])
def test_simulate_accuracy_checks_every_option_before_the_pilots(no_pilot, kw, tmp_path,
                                                                  monkeypatch):
    monkeypatch.chdir(tmp_path)
    plain = _message(gs.simulate, scene=gs.Scene(**SCENE), collisions_per_disk=20,
                     progress=False, **kw)
    assert _message(gs.simulate, scene=gs.Scene(**SCENE), accuracy=0.1, progress=False,
                    **kw) == plain


def test_simulate_accuracy_with_good_options_reaches_the_pilots(no_pilot, tmp_path):
    with pytest.raises(PilotStartedError):
        gs.simulate(gs.Scene(**SCENE), accuracy=0.1, threads=np.int64(1), max_periods=3,
                    measure=("stress", "spectrum"), checkpoint=tmp_path / "run.gsc",
                    trajectory=tmp_path / "run.gsd", progress=False)


@pytest.mark.parametrize("kw", [dict(seeds=np.int64(1)),
                                dict(pilot_collisions_per_disk=np.int64(20)),
                                dict(seeds=np.int32(16), threads=np.int64(1))])
def test_numpy_integers_are_taken(no_pilot, kw):
    with pytest.raises(PilotStartedError):
        gs.advise(gs.Scene(**SCENE), **{**QUICK, **kw})


@pytest.mark.parametrize("kw, said", [
    (dict(seeds=1.0), "seeds = 1.0 must be an integer, 1 <= seeds <= 16"),
    (dict(seeds=np.int64(17)), "seeds = 17 is out of range: 1 <= seeds <= 16"),
    (dict(seeds=True), "seeds = True must be an integer"),
    (dict(pilot_collisions_per_disk=np.int64(19)),
     "pilot_collisions_per_disk = 19 is out of range: 20 <= pilot_collisions_per_disk"),
    (dict(pilot_tolerances=0.01), "pilot_tolerances = 0.01 must be a sequence of numbers"),
    (dict(pilot_tolerances=["a", "b"]), "pilot_tolerances = ['a', 'b'] must be a sequence"),
    (dict(pilot_tolerances="ab"), "pilot_tolerances = 'ab' must be a sequence"),
    (dict(pilot_tolerances=[0.01, True]), "must be a sequence of numbers"),
    (dict(pilot_tolerances=[]), "at least two tolerances, each in"),
    (dict(pilot_tolerances=[0.01, 0.01]), "at least two tolerances, each in"),
    (dict(pilot_tolerances=[0.01, 0.2]), "each in (0, 0.1]")])
def test_bad_pilot_options_are_named_before_any_pilot(no_pilot, kw, said):
    with pytest.raises(gs.ParameterError, match=re.escape(said)):
        gs.advise(gs.Scene(**SCENE), **{**QUICK, **kw})


def test_pilot_tolerances_take_any_sequence_of_numbers(no_pilot):
    for tols in (np.array([0.02, 0.01]), (np.float32(0.02), 0.01), iter([0.02, 0.01])):
        with pytest.raises(PilotStartedError):
            gs.advise(gs.Scene(**SCENE), pilot_tolerances=tols, **QUICK)


def test_the_longest_period_is_simulates():
    longest = MAX_COLLISIONS_PER_DISK
    assert check_protocol(longest, 2)[0] == longest
    with pytest.raises(gs.ParameterError, match="collisions_per_disk"):
        check_protocol(longest + 1, 2)


def test_the_optimiser_keeps_within_the_longest_period():
    # The closed-form case of test_advisor (its optimum needs 1350 collisions per disk) with
    # at most 1000: a finer knob, whose bias leaves room for the standard error of 1000.
    a, beta, s, t, half = 2.0, 1e-8, 0.09, 0.01, 500.0
    grid, var = np.geomspace(1e-4, 1e-2, 2001), {"T11": s, "T22": s, "-T21": s}
    free = advisor._best("overlap", "tolerance", grid, lambda q, k: a * k,
                         lambda k: beta / k, var, t, half, max_cpd=10**9)
    assert free.collisions_per_disk > 1000
    c = advisor._best("overlap", "tolerance", grid, lambda q, k: a * k, lambda k: beta / k,
                      var, t, half, max_cpd=1000)
    assert c.collisions_per_disk <= 1000 and c.error <= t
    assert a * c.value <= math.sqrt(t**2 - s / 1000)
    # No bias, but more collisions needed than a period can have: no pick, and the least
    # error within the longest period said.
    c = advisor._best("event", None, np.array([0.0]), lambda q, k: 0.0, lambda k: beta, var,
                      t, half, max_cpd=500)
    assert c.collisions_per_disk is None and c.wall_time == math.inf
    assert c.reach == pytest.approx(math.sqrt(s / 500)) and "500 collisions" in c.note


def test_a_target_beyond_the_longest_period_is_named_with_what_is_reachable():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gs.NoSteadyStateWarning)
        with pytest.raises(gs.ParameterError) as err:
            gs.advise(gs.Scene(**SCENE), target=0.0002, seeds=1, pilot_collisions_per_disk=20,
                      threads=1)
    said = str(err.value)
    assert said.startswith("target = 0.0002: no strategy reaches it")
    assert f"{MAX_COLLISIONS_PER_DISK:,} collisions per disk" in said
    reach = float(said.split("the least error within it is ")[1].split()[0])
    assert 0.0002 < reach < 0.001


def test_pilots_that_all_fail_say_why(monkeypatch):
    def pilot(*args, **kwargs):
        raise gs.ParameterError("the reason")

    monkeypatch.setattr(advisor, "_pilot", pilot)
    with pytest.raises(gs.ParameterError,
                       match="no strategy runs this scene; event: not available for this "
                             "scene: the reason; overlap: "):
        gs.advise(gs.Scene(**SCENE), **QUICK, threads=1)


def test_a_scene_without_shear_is_simulates_error_before_any_pilot(no_pilot):
    scene = gs.Scene(**SCENE, gamma=0.0)
    plain = _message(gs.simulate, scene=scene, collisions_per_disk=20)
    assert plain.startswith("gamma = 0.0 is out of range")
    assert _message(gs.advise, scene=scene, **QUICK) == plain
    assert _message(gs.accuracy_cost, scene=scene, seeds=1) == plain
