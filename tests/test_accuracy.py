"""accuracy_cost's ladders: each refused by name before any run when it is not a sequence of
what it holds, an empty one meaning no such ladder, and at least one ladder left."""

import math
import re
import warnings

import pytest

import granshear as gs
import granshear.accuracy as acc

BASE = dict(nu=0.3, e=0.5, L=10.41)


@pytest.fixture
def no_run(monkeypatch):
    def simulate(*args, **kwargs):
        raise AssertionError("a run started")

    monkeypatch.setattr(acc, "simulate", simulate)


@pytest.mark.parametrize("kw, said", [
    (dict(tolerances=0.01), "tolerances = 0.01 must be a sequence of numbers: overlap "
                            "tolerances, each in (0, 0.1]"),
    (dict(tolerances=["abc"]), "tolerances = ['abc'] must be a sequence of numbers"),
    (dict(tolerances="0.01"), "tolerances = '0.01' must be a sequence of numbers"),
    (dict(tolerances=None), "tolerances = None must be a sequence of numbers"),
    (dict(tolerances=(0.02, 0.5)), "tolerances = (0.02, 0.5): tolerance = 0.5 is out of range"),
    (dict(tolerances=[10**400]), "tolerances = (inf,): tolerance = inf is out of range"),
    (dict(corrections="contact_time"), "corrections = 'contact_time' must be a sequence of "
                                       "overlap rules, each one of (None, 'contact_time')"),
    (dict(corrections=None), "corrections = None must be a sequence"),
    (dict(corrections=("classic",)), "corrections = ('classic',): correction = "),
    (dict(contact_fractions=0.05), "contact_fractions = 0.05 must be a sequence of numbers"),
    (dict(contact_fractions=[True]), "contact_fractions = [True] must be a sequence"),
    (dict(contact_fractions=(0.0,)), "contact_fractions = (0.0,): contact_time = 0"),
    (dict(corrections=(), contact_fractions=()), "no ladder to run"),
    (dict(tolerances=(), contact_fractions=()), "no ladder to run"),
    (dict(reference="overlap", corrections=()), "reference = 'overlap' needs tolerances")])
def test_bad_ladders_are_named_before_any_run(no_run, kw, said):
    with pytest.raises(gs.ParameterError, match=re.escape(said)):
        gs.accuracy_cost(**{**BASE, **kw})


@pytest.mark.parametrize("kw, said", [
    (dict(seeds=10**400), r"^seeds = 1\S+ is out of range: 1 <= seeds <= 1000000"),
    (dict(collisions_per_disk="500"), r"^collisions_per_disk = '500' must be an integer"),
    (dict(collisions_per_disk=0), r"^collisions_per_disk = 0 is out of range"),
    (dict(max_periods=10**400), r"^max_periods = 1\S+ is out of range"),
    (dict(threads=True), r"^threads = True must be an integer"),
    (dict(threads=0), r"^threads = 0 is out of range"),
])
def test_bad_run_options_are_named_before_any_run(no_run, kw, said):
    with pytest.raises(gs.ParameterError, match=said):
        gs.accuracy_cost(**{**BASE, **kw})


@pytest.mark.parametrize("points, said", [
    ("3", r"^points = '3' must be an integer, 2 <= points"),
    (True, r"^points = True must be an integer"),
    (1, r"^points = 1 is out of range: 2 <= points"),
])
def test_extrapolate_names_a_bad_number_of_points(points, said):
    with pytest.raises(gs.ParameterError, match=said):
        acc.extrapolate([1, 2, 3], [1, 2, 3], [1, 1, 1], points=points)


def test_rough_disks_without_an_overlap_ladder_have_no_ladder(no_run):
    with pytest.raises(gs.ParameterError, match="contact_fractions = \\(\\): no ladder to run"):
        gs.accuracy_cost(nu=0.3, L=10.41, contact=gs.Rough(0.5, 0.3, 0.1), corrections=())


def test_an_empty_ladder_is_left_out():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gs.NoSteadyStateWarning)
        cost = gs.accuracy_cost(**BASE, tolerances=[], contact_fractions=iter([0.05]),
                                seeds=1, collisions_per_disk=20, max_periods=2)
    assert list(cost.table["strategy"]) == ["soft", "event"]
    assert list(cost.extrapolated["strategy"]) == ["soft"]


@pytest.mark.parametrize("knob, value, err, said", [
    ([1, 2, 3], [1, 2], [1, 1, 1], r"^knob, value and err must have one length \(one number per "
                                   r"point of the ladder\), got 3, 2 and 3$"),
    ([1, 2, 3], [1, 2, 3], [], r"^knob, value and err must have one length .* got 3, 3 and 0$"),
    ("abc", [1, 2, 3], [1, 1, 1], r"^knob = 'abc' must be a sequence of numbers: one number per "
                                  r"point of the ladder, NaN where unknown$"),
    (0.01, [1], [1], r"^knob = 0.01 must be a sequence of numbers"),
    ([1, 2, 3], [True, 2, 3], [1, 1, 1], r"^value = \[True, 2, 3\] must be a sequence of numbers"),
    ([1, 2, 3], [1, 2, 3], [[1, 1, 1]], r"^err = \[\[1, 1, 1\]\] must be a sequence of numbers"),
    ([1, 2, 3], [1, 2, 3], [1, None, 1], r"^err = \[1, None, 1\] must be a sequence of numbers"),
    ([1, 2, 3], [1, 2, 3j], [1, 1, 1], r"^value = \[1, 2, 3j\] must be a sequence of numbers"),
])
def test_extrapolate_names_a_bad_ladder(knob, value, err, said):
    with pytest.raises(gs.ParameterError, match=said):
        acc.extrapolate(knob, value, err)


@pytest.mark.parametrize("knob, value, err, expected", [
    ([1.0, 1.0, 1.0], [1.0, 2.0, 3.0], [1.0, 1.0, 1.0], None),  # one knob: no line
    ([2.0, 2.0, math.nan], [1.0, 2.0, 3.0], [1.0, 1.0, 1.0], None),
    ([1e-300, 2e-300, 3e-300], [1.0, 2.0, 3.0], [1.0, 1.0, 1.0], (0.0, 1.5275252316519468)),
    ([1e300, 2e300, 3e300], [1.0, 2.0, 3.0], [1.0, 1.0, 1.0], (0.0, 1.5275252316519468)),
    ([1.0, 2.0, 3.0], [1.0, 2.0, 4.0], [1e-200] * 3, (-2 / 3, 0.6236095644623235)),
    ([1.0, 2.0, 3.0], [1.0, 2.0, 3.0], [1e300] * 3, (0.0, 1.5275252316519468e300)),
])
def test_extrapolate_has_no_numpy_error_at_the_extremes(knob, value, err, expected):
    # NaN where no line can be drawn (a LinAlgError before); knobs and errors near the ends of
    # the floats fit as in the middle of them (overflows and a singular matrix before).
    got = acc.extrapolate(knob, value, err)
    if expected is None:
        assert all(math.isnan(v) for v in got)
    else:
        assert got == pytest.approx(expected, abs=1e-12, rel=1e-9)


def test_extrapolate_takes_nan_and_a_pandas_column():
    pd = pytest.importorskip("pandas")
    knob = pd.Series([0.04, 0.02, 0.01, math.nan])
    value, err = [1.04, 1.02, 1.01, 5.0], [math.nan] * 4
    assert acc.extrapolate(knob, value, err) == pytest.approx((1.0, 0.0), abs=1e-9)
