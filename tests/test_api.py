"""The public API: validation of every parameter, the shape of results, the run protocol."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import granshear as gs


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(nu=0.0, e=0.5, L=20), "nu"),
        (dict(nu=-0.1, e=0.5, L=20), "nu"),
        (dict(nu=0.95, e=0.5, L=20), "nu"),
        (dict(nu=0.001, e=0.5, L=20), "nu"),  # fewer than 2 disks
        (dict(nu=0.3, e=-0.1, L=20), "e"),
        (dict(nu=0.3, e=1.01, L=20), "e"),
        (dict(nu=0.3, e=0.5, L=3.9), "L"),
        (dict(nu=0.3, e=0.5, L=20, tolerance=0.0), "tolerance"),
        (dict(nu=0.3, e=0.5, L=20, tolerance=0.2), "tolerance"),
        (dict(nu=0.3, e=0.5, L=20, gamma=-1.0), "gamma"),
        (dict(nu=0.3, e=0.5, L=20, gamma=1e-300), "gamma"),  # its gamma^2 is 0
        (dict(nu=0.3, e=0.5, L=20, dt_floor=2.0), "dt_floor"),
        (dict(nu=float("nan"), e=0.5, L=20), "nu"),
        (dict(nu=0.3, e=float("inf"), L=20), "e"),
        (dict(nu=0.3, e=0.5, L=float("nan")), "L"),
        # Ints beyond the floats: out of range, not an OverflowError.
        (dict(nu=10**400, e=0.5, L=20), "nu"),
        (dict(nu=0.3, e=-(10**400), L=20), "e"),
        (dict(nu=0.3, e=0.5, L=10**400), "L"),
        (dict(nu=0.3, e=0.5, L=20, gamma=10**400), "gamma"),
        (dict(nu=0.3, e=0.5, L=20, tolerance=10**400), "tolerance"),
        (dict(nu=0.3, e=0.5, L=20, dt_floor=10**400), "dt_floor"),
        (dict(nu=0.3, e=0.5, L=20, strategy="soft", contact_time=10**400), "contact_time"),
        (dict(nu=0.3, e=0.5, L=20, strategy="soft", steps_per_contact=10**400),
         "steps_per_contact"),
        (dict(nu=0.3, e=0.5, L=20, strategy="event", tc=10**400), "tc"),
        (dict(nu=0.3, L=20, contact=gs.Rough(0.5, 10**400, 0.1)), "mu"),
        (dict(nu=0.3, L=20, contact=gs.Smooth(0.5, v0=10**400)), "v0"),
        (dict(nu=0.3, e=0.5, L=20, diameters=gs.Bidisperse(10**400)), "ratio"),
        (dict(nu=0.3, e=0.5, L=20, diameters=gs.UniformSizes(10**400)), "max"),
    ],
)
def test_bad_scene_names_the_parameter_and_range(kwargs, name):
    with pytest.raises(gs.ParameterError, match=rf"^{name} = .* out of range: ") as info:
        gs.Scene(**kwargs)
    assert isinstance(info.value, ValueError)


def test_an_int_beyond_the_floats_is_shown_as_given_and_out_of_the_range_it_names():
    with pytest.raises(gs.ParameterError,
                       match=r"^L = 1\.000e\+400 is out of range: 4 <= L <= 1e5 \(in units"):
        gs.Scene(nu=0.3, e=0.5, L=10**400)
    with pytest.raises(gs.ParameterError, match=r"^e = -1\.000e\+400 is out of range: 0 <= e"):
        gs.Scene(nu=0.3, e=-(10**400), L=20)
    with pytest.raises(gs.ParameterError, match=r"^contact_time = 1\.000e\+400 is out of range: "):
        gs.Scene(nu=0.3, e=0.5, L=20).with_strategy("soft", contact_time=10**400)
    with pytest.raises(gs.ParameterError, match=r"^beta0 = -1\.000e\+400 is out of range: -1 <="):
        gs.Scene(nu=0.3, L=20, contact=gs.Rough(0.5, 0.1, -(10**400)))
    with pytest.raises(gs.ParameterError, match=r"^ratio = 1\.000e\+400 is out of range: 1 <="):
        gs.Scene(nu=0.3, e=0.5, L=20, diameters=gs.Bidisperse(10**400))
    with pytest.raises(gs.ParameterError, match=r"^L = inf is out of range: "):  # a float's inf
        gs.Scene(nu=0.3, e=0.5, L=float("inf"))


def test_any_real_number_is_a_number_of_the_scene():
    from fractions import Fraction

    assert gs.Scene(nu=0.3, e=0.5, L=Fraction(41, 2)).L == 20.5


def test_overpacked_scene_is_a_parameter_error():
    # 17 disks (nu = 0.85) do not fit a 4 x 4 periodic cell in any lattice the initializer has.
    with pytest.raises(gs.ParameterError, match="cannot be placed: 17 disks of diameter 1 "):
        gs.simulate(nu=0.85, e=0.5, L=4.0, collisions_per_disk=5)
    with pytest.raises(gs.ParameterError, match="5 disks, the largest of diameter 10, do not"):
        gs.simulate(nu=0.8, e=0.5, L=16.0, diameters=gs.Bidisperse(10), collisions_per_disk=5)


@pytest.mark.parametrize("kwargs, name", [(dict(nu="0.3", e=0.5, L=20), "nu"),
                                          (dict(nu=0.3, e=None, L=20), "e"),
                                          (dict(nu=0.3, e=0.5, L=20, seed=1.5), "seed"),
                                          (dict(nu=0.3, e=0.5, L=20, seed=-1), "seed"),
                                          (dict(nu=0.3, e=0.5, L=20, tc="x"), "tc"),
                                          (dict(nu=0.3, L=20, contact=gs.Rough(0.5, "a", 0.1)),
                                           "contact"),
                                          (dict(nu=None, e=0.5, L=20), "nu"),
                                          (dict(nu=0.3, e=0.5, L=20, seed=None), "seed"),
                                          (dict(nu=0.3, e=0.5, L=20, dt_floor=None), "dt_floor"),
                                          (dict(nu=0.3, e=0.5, L=20, strategy=None), "strategy"),
                                          (dict(nu=0.3, e=0.5, L=20, overlap_rule=None),
                                           "overlap_rule")])
def test_wrong_types_are_parameter_errors_naming_the_field(kwargs, name):
    with pytest.raises(gs.ParameterError, match=rf"^{name}\b"):
        gs.Scene(**kwargs)


@pytest.mark.parametrize("kwargs, name", [
    (dict(nu=0.3, e=0.5, L=20, strategy="soft", contact=gs.Rough(0.5, 0.3, 0.2)), "contact"),
    (dict(nu=0.3, e=0.5, L=20, strategy="montecarlo"), "strategy"),
    (dict(nu=0.3, e=0.5, L=20, overlap_rule="some"), "overlap_rule"),
    (dict(nu=0.3, e=0.5, L=20, contact=gs.Rough(0.9, 0.5, 0.4)), "e"),
    (dict(nu=0.3, e=0.5, L=20, diameters=gs.Bidisperse(1.4), ), None),
    (dict(nu=0.3, e=0.5, L=20, diameters=gs.Bidisperse(0.5)), "ratio|size"),
])
def test_invalid_combinations_fail_at_creation(kwargs, name):
    if name is None:  # a valid scene, for contrast
        assert gs.Scene(**kwargs).n_disks > 0
        return
    with pytest.raises(gs.ParameterError, match=name):
        gs.Scene(**kwargs)


@pytest.mark.parametrize("kwargs", [
    dict(strategy="event", tolerance=0.02), dict(strategy="soft", tolerance=0.001),
    dict(strategy="event", overlap_rule="first"), dict(strategy="soft", dt_floor=0.3),
    dict(strategy="event", contact_time=0.5), dict(contact_time=0.5),
    dict(strategy="event", steps_per_contact=7.0), dict(tc=0.1), dict(strategy="soft", tc=0.1),
])
def test_a_knob_of_another_strategy_is_refused_not_ignored(kwargs):
    """A user who tightens the tolerance of an event-driven run must not believe it tighter."""
    name = next(k for k in kwargs if k != "strategy")
    with pytest.raises(gs.ParameterError, match=rf"^{name}: a knob of strategy"):
        gs.Scene(nu=0.3, e=0.5, L=20, **kwargs)


def test_each_strategy_takes_its_own_knobs():
    assert gs.Scene(nu=0.3, e=0.5, L=14, strategy="soft", steps_per_contact=20,
                    ).steps_per_contact == 20.0
    assert gs.Scene(nu=0.3, e=0.5, L=14, strategy="soft", contact_time=0.01,
                    steps_per_contact=20).resolved_contact_time() == 0.01
    assert gs.Scene(nu=0.3, e=0.5, L=14, strategy="event", tc=0.0).tc == 0.0
    s = gs.Scene(nu=0.3, e=0.5, L=14, tolerance=0.02, overlap_rule="first", dt_floor=0.3,
                 correction="contact_time")
    assert (s.tolerance, s.overlap_rule, s.dt_floor) == (0.02, "first", 0.3)


def test_with_strategy_keeps_the_flow_and_the_new_strategy_s_knobs():
    import dataclasses

    rough = gs.Rough(0.5, 0.3, 0.2)
    s = gs.Scene(nu=0.3, L=20, seed=4, contact=rough, tolerance=0.02, dt_floor=0.3,
                 correction="contact_time")
    event = s.with_strategy("event", tc=1e-5)
    assert (event.tolerance, event.dt_floor, event.correction, event.tc) == (None, 0.1, None, 1e-5)
    assert (event.nu, event.L, event.seed, event.contact) == (0.3, 20.0, 4, rough)
    again = s.with_strategy("overlap", tolerance=0.01)
    assert (again.tolerance, again.dt_floor, again.correction) == (0.01, 0.3, "contact_time")
    assert event.with_strategy("overlap").tolerance == gs.Scene(nu=0.3, e=0.5, L=20).tolerance
    # A scene's resolved classic tolerance is not a knob given: replace() may change strategy.
    plain = gs.Scene(nu=0.3, e=0.5, L=20)
    assert dataclasses.replace(plain, strategy="soft").tolerance is None
    with pytest.raises(gs.ParameterError, match="^tolerance"):
        dataclasses.replace(s, strategy="event")


def test_a_result_row_says_how_the_run_was_made():
    """Rows of runs made differently differ where they were made differently, and share
    their columns (a sweep's table, the store's files)."""
    run = dict(collisions_per_disk=20, max_periods=2, progress=False, threads=1)
    base = dict(nu=0.3, L=14.0, seed=1)
    scenes = [gs.Scene(**base, e=0.5), gs.Scene(**base, e=0.5, correction="contact_time",
                                                 dt_floor=0.3),
              gs.Scene(**base, contact=gs.Rough(0.5, 0.3, 0.1),
                       diameters=gs.UniformSizes(1.5)),
              gs.Scene(**base, e=0.5, strategy="event", tc=1e-5),
              gs.Scene(**base, e=0.5, strategy="soft", diameters=gs.Bidisperse(1.4, 0.3))]
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gs.NoSteadyStateWarning)
        rows = [gs.simulate(sc, **run).to_dict() for sc in scenes]
    leading = [list(r)[:len(scenes[0].settings()) + 1] for r in rows]
    assert all(keys == ["nu", *scenes[0].settings()] for keys in leading)
    for sc, r in zip(scenes, rows, strict=True):
        assert {k: r[k] for k in sc.settings()} == {**sc.settings(), "tc": r["tc"]}
    assert (rows[1]["correction"], rows[1]["dt_floor"]) == ("contact_time", 0.3)
    assert rows[0]["correction"] is None and rows[0]["dt_floor"] == 0.1
    assert (rows[2]["contact"], rows[2]["mu"], rows[2]["beta0"]) == ("rough", 0.3, 0.1)
    assert (rows[2]["diameters"], rows[2]["size_max"]) == ("uniform", 1.5)
    assert rows[3]["tc"] == 1e-5 and rows[3]["tolerance"] is None
    assert rows[4]["contact_time"] == scenes[4].resolved_contact_time()
    assert (rows[4]["size_ratio"], rows[4]["large_fraction"]) == (1.4, 0.3)


def test_a_default_contact_time_out_of_range_says_it_is_the_default():
    with pytest.raises(gs.ParameterError, match=r"^contact_time: the default, .*contact_time"):
        gs.Scene(nu=0.3, e=0.5, L=14, strategy="soft", gamma=1e-6)


def test_a_misspelt_keyword_is_named_with_what_it_may_have_meant():
    # A KeywordError: a ParameterError, and a TypeError as Python's own for such a keyword.
    with pytest.raises(gs.KeywordError, match=r"^colisions_per_disk: not a keyword of simulate"
                                              r"\(\) \(did you mean collisions_per_disk\?\)"):
        gs.simulate(nu=0.3, e=0.5, L=14, colisions_per_disk=20)
    with pytest.raises(TypeError, match=r"tolerence: .* \(did you mean tolerance\?\)"):
        gs.accuracy_cost(nu=0.3, e=0.5, L=14, tolerence=0.01)
    with pytest.raises(gs.ParameterError, match=r"tolerence: .* \(did you mean tolerance\?\)"):
        gs.sweep(nu=0.3, e=0.5, L=14, tolerence=0.01)
    with pytest.raises(gs.KeywordError, match="not both"):
        gs.simulate(gs.Scene(nu=0.3, e=0.5, L=14), nu=0.3)
    with pytest.raises(gs.ParameterError, match="^scene must be a granshear.Scene, got int"):
        gs.simulate(3)
    with pytest.raises(gs.ParameterError, match=r"^seed = .* 0 <= seed < 2\^64"):
        gs.Scene(nu=0.3, e=0.5, L=14, seed=2**64)


def test_mu_without_beta0_is_refused():
    with pytest.raises(gs.ParameterError, match="^contact.*beta0"):
        gs.Scene(nu=0.3, L=20.0, contact=gs.Rough(0.5, 0.5, None))
    with pytest.raises(gs.ParameterError, match="beta0"):
        gs._core.Scene(nu=0.3, e=0.5, L=20.0, mu=0.5)


def test_rough_soft_disks_are_refused_with_a_reason():
    with pytest.raises(gs.ParameterError, match="^contact.*soft") as info:
        gs.Scene(nu=0.3, L=20, strategy="soft", contact=gs.Rough(0.5, 0.3, 0.2))
    assert "tangential spring" in str(info.value)


@pytest.mark.parametrize("kwargs, name", [(dict(collisions_per_disk=0), "collisions_per_disk"),
                                          (dict(max_periods=1), "max_periods"),
                                          (dict(threads=0), "threads"),
                                          (dict(threads=1.5), "threads"),
                                          (dict(gamma=0.0), "gamma")])
def test_bad_run_arguments(kwargs, name):
    with pytest.raises(gs.ParameterError, match=name):
        gs.simulate(nu=0.3, e=0.5, L=20.82, **kwargs)


@settings(max_examples=40, deadline=None)
@given(nu=st.floats(-1, 2), e=st.floats(-1, 2), L=st.floats(-10, 100))
def test_scene_is_valid_or_a_parameter_error(nu, e, L):
    try:
        s = gs.Scene(nu=nu, e=e, L=L)
    except gs.ParameterError as err:
        assert str(err).split(" = ")[0] in ("nu", "e", "L")
    else:
        assert 0 < s.nu < 0.907 and 0 <= s.e <= 1 and L >= 4
        assert s.n_disks >= 2 and abs(s.real_nu - s.n_disks * math.pi / 4 / L**2) < 1e-12


def test_classic_tolerance_and_real_nu():
    s = gs.Scene(nu=0.3, e=0.5, L=gs.CLASSIC_L[64])
    assert s.tolerance == pytest.approx(0.01)
    assert s.n_disks == round(0.3 * s.L**2 / (math.pi / 4))
    assert gs.CLASSIC_L[32] == pytest.approx(20.82, abs=0.005)


@pytest.fixture(scope="module")
def result():
    return gs.simulate(nu=0.3, e=0.5, L=20.82, seed=1, collisions_per_disk=100, progress=False)


def test_result_arrays_are_read_only_float64(result):
    for arr in (result.stress.kinetic, result.stress.collisional, result.stress.total,
                result.stress.kinetic_err, result.positions, result.dt_history):
        assert arr.dtype == np.float64 and not arr.flags.writeable
    with pytest.raises(ValueError):
        result.stress.kinetic[0, 0] = 1.0


def test_result_physics_signs(result):
    s = result.stress
    assert s.kinetic[0, 0] > 0 and s.kinetic[1, 1] > 0 and s.kinetic[1, 0] < 0
    assert s.collisional[0, 0] > 0 and s.collisional[1, 0] < 0
    assert s.kinetic[0, 1] == s.kinetic[1, 0]  # kinetic stress is symmetric
    assert s.shear_stress == pytest.approx(-s.total[1, 0])
    assert np.all(s.kinetic_err > 0) and np.all(np.isfinite(s.collisional_err))
    a = result.anisotropy
    assert a["uu"] + a["vv"] == pytest.approx(1.0)
    assert a["uu"] > a["vv"] and a["uv"] > 0
    # T = <C.C>/2 and T_k = nu <CC>: the trace of the kinetic stress is 2 nu T.
    assert np.trace(s.kinetic) == pytest.approx(2 * result.nu * result.temperature, rel=1e-9)


def test_result_protocol_and_counts(result):
    assert result.steady and len(result.periods) >= 3
    assert result.collisions_per_disk == pytest.approx(100, rel=0.02)
    assert result.collisions == sum(p.collisions for p in result.periods)
    assert result.steps == sum(p.steps for p in result.periods)
    assert result.mean_overlap == pytest.approx(result.scene.tolerance, rel=0.1)
    assert 0 <= result.repeat_fraction < 0.2
    assert result.steps_per_collision > 5
    d = result.to_dict()
    assert d["kinetic_T11"] == result.stress.kinetic[0, 0] and d["n_disks"] == result.n_disks
    text = result.stress.table()
    assert "kinetic" in text and "collisional" in text and "-T21" in text
    assert "steady" in result.summary() and "Result(nu=" in repr(result)


def test_elastic_shear_reports_no_steady_state():
    with pytest.warns(gs.NoSteadyStateWarning, match="no steady state"):
        r = gs.simulate(nu=0.3, e=1.0, L=20.82, collisions_per_disk=30, max_periods=3)
    assert not r.steady and "e = 1" in r.steady_reason
    assert "NOT STEADY" in r.summary()
    # Heating without bound: every period hotter than the one before.
    temps = [p.temperature for p in r.periods]
    assert all(b > a for a, b in zip(temps, temps[1:], strict=False))
    assert np.all(np.isfinite(r.stress.total))


def test_results_do_not_depend_on_gamma_exactly_for_powers_of_two():
    """gamma = 2^k scales every velocity and step exactly in floating point: same bits."""
    a = gs.simulate(nu=0.3, e=0.5, L=20.82, seed=4, collisions_per_disk=30, gamma=1.0)
    for g in (2.0**-20, 2.0**20):
        b = gs.simulate(nu=0.3, e=0.5, L=20.82, seed=4, collisions_per_disk=30, gamma=g)
        np.testing.assert_allclose(b.stress.total, a.stress.total, rtol=1e-12)


def test_dimensionless_stresses_agree_for_gamma_1e6_and_1e_minus_6():
    """Other rates round differently, so trajectories part; the statistics must agree."""
    runs = [gs.simulate(nu=0.3, e=0.5, L=20.82, seed=4, collisions_per_disk=200, gamma=g)
            for g in (1e-6, 1.0, 1e6)]
    ref = runs[1].stress
    for r in (runs[0], runs[2]):
        err = np.hypot(r.stress.total_err, ref.total_err)
        assert np.all(np.abs(r.stress.total - ref.total) <= 4 * err + 0.02 * np.abs(ref.total))


def test_scene_is_picklable_and_rebuilds_its_core_scene():
    import pickle

    s = gs.Scene(nu=0.3, L=20.82, seed=4, contact=gs.Rough(0.7, 0.5, 0.4),
                 diameters=gs.UniformSizes(1.2))
    t = pickle.loads(pickle.dumps(s))
    assert t == s and t.n_disks == s.n_disks and t.real_nu == s.real_nu
    core = t.core_scene()
    assert isinstance(core, gs._core.Scene) and core is not s.core_scene()
    assert (core.n_disks, core.real_nu, core.tolerance, core.strategy) == (
        s.n_disks, s.real_nu, s.tolerance, "overlap")
    soft = gs.Scene(nu=0.3, e=0.5, L=20.82, strategy="soft")
    assert soft.core_scene().strategy == "soft" and soft.resolved_contact_time() > 0


@pytest.mark.parametrize("call, name", [
    (lambda s: gs.simulate(s, progress="yes", collisions_per_disk=5), "progress"),
    (lambda s: gs.simulate(s, trajectory_every=-5, collisions_per_disk=5), "trajectory_every"),
    (lambda s: gs.sweep(nu=0.3, e=0.5, L=12, keep_state="yes"), "keep_state"),
    (lambda s: gs.sweep(nu=0.3, e=0.5, L=12, progress="no"), "progress"),
    (lambda s: gs.advise(s, soft="no"), "soft"),
    (lambda s: gs.size_study(nu=0.3, e=0.5, L=[12], spectrum="no"), "spectrum"),
    (lambda s: gs.resume("nowhere.gsc", progress=1), "progress"),
])
def test_a_switch_is_true_or_false_not_a_truthy_value(call, name):
    """A string such as "no" would have been taken as true, and an option given without its
    use (trajectory_every without a trajectory) ignored: both are refused, naming them."""
    with pytest.raises(gs.ParameterError, match=rf"^{name} = "):
        call(gs.Scene(nu=0.3, e=0.5, L=12.0, seed=1))
