"""Every option of every measurement: a bad value is refused with a ParameterError naming it
(as the user wrote it) and its range when the measurement is made, before anything runs; the
least allowed values run to finite results."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import granshear as gs
from granshear import _core
from granshear.measure import (
    CollisionsMeasure,
    PairCorrelationMeasure,
    ProfileMeasure,
    SnapshotsMeasure,
    SpectrumMeasure,
    TrajectoryMeasure,
    VelocityDistributionMeasure,
    measure_from_json,
    measure_to_json,
    parse_measure,
)
from granshear.measure.spectrum import IC_RANGE

NAN, INF = float("nan"), float("inf")
#: Wrong in every option: not numbers, or not finite.
NOT_NUMBERS = ["1", [1], True, NAN, INF, -INF]

BAD = {
    (PairCorrelationMeasure, "r_max"): [0, -1.0, *NOT_NUMBERS],
    (PairCorrelationMeasure, "dr"): [0, 0.0, -0.05, 5.5, 1e-7, 5e-324, *NOT_NUMBERS],
    (PairCorrelationMeasure, "n_angles"): [0, -1, 2.0, 10**5, None, *NOT_NUMBERS],
    (SnapshotsMeasure, "every"): [0, -1, 0.5, 1.0, None, *NOT_NUMBERS],
    (SnapshotsMeasure, "max_frames"): [0, -3, 10.0, None, *NOT_NUMBERS],
    (VelocityDistributionMeasure, "bins"): [0, -3, 2.5, 10**7, None, *NOT_NUMBERS],
    (VelocityDistributionMeasure, "x_max"): [0, 0.0, -6.0, 0.5, 1e4, None, *NOT_NUMBERS],
    (ProfileMeasure, "strips"): [0, 1, 6, -7, 10**6 + 1, 8.0, *NOT_NUMBERS],
    (SpectrumMeasure, "grid"): [0, 7, 4097, 16.0, *NOT_NUMBERS],
    (SpectrumMeasure, "filter_half_width"): [-1, 2048, 1.0, None, *NOT_NUMBERS],
    (SpectrumMeasure, "ic"): [0, 0.0, -1.0, 1e-7, 1e-308, 1e7, None, *NOT_NUMBERS],
    (SpectrumMeasure, "exact"): ["yes", 1, None],
}
CASES = [(cls, name, value) for (cls, name), values in BAD.items() for value in values]


@pytest.mark.parametrize("cls, name, value", CASES,
                         ids=[f"{c.__name__}-{n}={v!r}" for c, n, v in CASES])
def test_a_bad_option_is_refused_when_made(cls, name, value):
    with pytest.raises(gs.ParameterError) as err:
        cls(**{name: value})
    assert f"{name} = " in str(err.value), err.value


@pytest.mark.parametrize("make, name", [
    (lambda: SpectrumMeasure(grid=0), "grid"),
    (lambda: SpectrumMeasure(grid=5000), "grid"),
    (lambda: ProfileMeasure(strips=0), "strips"),
])
def test_the_message_names_the_option_not_the_cores_keyword(make, name):
    with pytest.raises(gs.ParameterError, match=f"^{name} = .* <= {name} <= ") as err:
        make()
    assert "spectrum_grid" not in str(err.value) and "profile_strips" not in str(err.value)


def test_a_range_depends_on_the_other_options():
    with pytest.raises(gs.ParameterError, match="^dr = 3.0 .*0 < dr <= 2 "):
        PairCorrelationMeasure(r_max=2.0, dr=3.0)
    with pytest.raises(gs.ParameterError, match="n_angles = 2000: .* too many"):
        PairCorrelationMeasure(dr=0.005, n_angles=2000)  # 1000 x 2000 bins
    with pytest.raises(gs.ParameterError, match="^filter_half_width = 8 .* <= 7 "):
        SpectrumMeasure(grid=16, filter_half_width=8)
    with pytest.raises(gs.ParameterError, match="band modes"):
        ProfileMeasure(strips=6)


@pytest.fixture(scope="module")
def scene():
    return gs.Scene(nu=0.3, e=0.5, L=16.0)


def test_ranges_against_the_scene_are_checked_before_the_run(scene, tmp_path):
    with pytest.raises(gs.ParameterError, match=r"^r_max = 8.0 .*L/2"):
        PairCorrelationMeasure(r_max=8.0).check(scene)
    big = gs.Scene(nu=1e-5, e=0.5, L=3000.0)
    with pytest.raises(gs.ParameterError, match=r"^grid: the default for L = 3000.0 is N = "):
        SpectrumMeasure().check(big)
    SpectrumMeasure(grid=4096).check(big)
    small = gs.Scene(nu=0.3, e=0.5, L=5.0)  # the default grid is 8: M = 5 is too wide
    with pytest.raises(gs.ParameterError, match="^filter_half_width = 5 .*default grid"):
        SpectrumMeasure().check(small)
    SpectrumMeasure(filter_half_width=3).check(small)
    path = str(tmp_path / "t.gsd")
    for every in (0, -1.0, 5e-324, 1e-13, NAN, INF, 10**400, "1", True):
        with pytest.raises(gs.ParameterError, match="^trajectory_every = "):
            TrajectoryMeasure(path=path, every=every).check(scene)


def test_options_are_stored_as_plain_numbers():
    m = (SnapshotsMeasure(every=np.int64(3), max_frames=np.int32(5)),
         SpectrumMeasure(grid=np.int16(16), filter_half_width=np.uint8(2), ic=np.float32(2.0),
                         exact=np.bool_(True)),
         PairCorrelationMeasure(r_max=np.float32(2.0), dr=1, n_angles=np.int64(4)),
         VelocityDistributionMeasure(bins=np.int64(3), x_max=2), ProfileMeasure(strips=7))
    data = measure_to_json(parse_measure(m))
    assert json.loads(json.dumps(data)) == data
    assert data["snapshots"] == {"every": 3, "max_frames": 5}
    assert type(data["spectrum"]["exact"]) is bool and type(data["pair_correlation"]["dr"]) is float
    assert measure_from_json(data) == parse_measure(m)


def test_measure_none_and_bad_measures():
    assert parse_measure(None) == {} == parse_measure(("stress",))
    for bad, match in ((3, "must be a name"), ((SpectrumMeasure,), r"SpectrumMeasure\(...\)"),
                       ([np.zeros(2)], "is not one of"), (("rdf",), "is not one of"),
                       ({"spectrum": {"grid": 8}}, r"a dict is not read.*SpectrumMeasure\(")):
        with pytest.raises(gs.ParameterError, match=f"^measure = .*{match}"):
            parse_measure(bad)
    for twice in (("spectrum", "spectrum"), ("profile", ProfileMeasure(strips=8))):
        with pytest.raises(gs.ParameterError, match="is given twice"):
            parse_measure(twice)


def test_the_default_profile_resolves_the_band_modes_in_a_small_cell():
    assert ProfileMeasure().resolved_strips(4.0) == 7
    assert ProfileMeasure().resolved_strips(40.0) == 20


def test_a_profile_of_more_strips_than_disks_is_refused_before_the_run():
    """10^6 strips of a 55-disk cell took 88 s and 1.4 GB, every strip kept for every batch."""
    scene = gs.Scene(nu=0.3, e=0.5, L=12.0, seed=1)
    with pytest.raises(gs.ParameterError, match=r"^strips = 1000000 is out of range: 7 <= "
                                                r"strips <= 55 for this scene \(its 55 disks"):
        ProfileMeasure(strips=10**6).check(scene)
    ProfileMeasure(strips=55).check(scene)
    ProfileMeasure(strips=7).check(gs.Scene(nu=0.1, e=0.5, L=4.0, seed=1))  # 2 disks: 7 still


def test_the_ends_of_ic_give_a_finite_filter():
    pos = np.random.default_rng(0).uniform(0.0, 16.0, (60, 2))
    for ic in IC_RANGE:
        power = np.asarray(_core.concentration_spectrum(pos, 16.0, 8, 3, ic)[0])
        assert np.isfinite(power).all(), ic


def test_the_least_options_run_to_finite_results():
    m = (ProfileMeasure(strips=7), VelocityDistributionMeasure(bins=1, x_max=1),
         PairCorrelationMeasure(r_max=1.5, dr=1.5, n_angles=1),
         SnapshotsMeasure(every=1, max_frames=1),
         SpectrumMeasure(grid=8, filter_half_width=0, ic=IC_RANGE[0]), CollisionsMeasure())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gs.NoSteadyStateWarning)
        r = gs.simulate(nu=0.3, e=0.5, L=16, seed=1, collisions_per_disk=30, measure=m,
                        progress=False)
    p = r.profile
    assert len(p.y) == 7
    assert np.isfinite(p.u_modes()).all() and np.isfinite(p.nu_modes()).all()
    assert np.isfinite(p.mean_flow_stress).all()
    vd = r.measurements["velocity_distribution"]
    assert vd.p_x.shape == (1,) and np.isfinite([*vd.p_x, *vd.p_y]).all()
    assert vd.p_x[0] == pytest.approx(0.5)  # every disk in the one bin, of width 2 x_max
    pc = r.measurements["pair_correlation"]
    assert pc.g.shape == (1, 1) and np.isfinite(pc.g).all() and pc.g[0, 0] > 0
    assert len(r.snapshots) == 1
    assert r.spectrum.power.shape == (8, 8) and np.isfinite(r.spectrum.power).all()


#: Every option that takes a number, and its measurement.
NUMERIC = [(cls, name) for (cls, name) in BAD if name != "exact"]


@settings(max_examples=300, deadline=None)
@given(option=st.sampled_from(NUMERIC),
       value=st.one_of(st.integers(-10**6, 10**7), st.integers(), st.floats(),
                       st.floats(-1e4, 1e4), st.sampled_from([NAN, INF, 10**400, -0.0]),
                       st.builds(np.int64, st.integers(-2**63, 2**63 - 1)),
                       st.builds(np.float32, st.floats(width=32))))
def test_any_number_makes_the_measurement_or_a_named_error(option, value):
    cls, name = option
    try:
        m = cls(**{name: value})
    except gs.ParameterError as err:
        assert f"{name} = " in str(err), err
        return
    stored = getattr(m, name)
    assert type(stored) is int or (type(stored) is float and math.isfinite(stored)), stored
    assert stored == value
    assert measure_from_json(measure_to_json({m.name: m}))[m.name] == m
