"""granshear.sweep: a grid of runs in local processes or on a Dask cluster, one row per run."""

import math
import sys

import numpy as np
import pytest

import granshear as gs
from granshear.result import Stress
from granshear.sweep import run_point, sweep

pd = pytest.importorskip("pandas")

SMALL = dict(e=0.5, L=20.82, collisions_per_disk=30, max_periods=3)
STRESSES = ["total_T11", "total_T21", "total_T22", "kinetic_T11", "collisional_T11"]


def check_rows(df, grid):
    """Grid order, the leading columns, no error, finite stresses."""
    assert list(df.columns[:5]) == ["nu_requested", "e", "L", "seed", "error"]
    assert [tuple(r) for r in df[["nu_requested", "e", "L", "seed"]].itertuples(index=False)] \
        == grid
    ok = df[df["error"].isna()]
    assert np.all(np.isfinite(ok[STRESSES].to_numpy(dtype=float)))
    assert np.all(ok["n_disks"] > 0) and set(ok["threads"]) == {1}


def test_sweep_is_exported_at_the_top_level():
    assert gs.sweep is sweep


def test_local_process_pool():
    df = sweep(nu=[0.1, 0.3], seeds=2, max_workers=2, progress=False, **SMALL)
    grid = [(nu, 0.5, 20.82, s) for nu in (0.1, 0.3) for s in (1, 2)]
    check_rows(df, grid)
    assert df["error"].isna().all()
    assert df["nu"].tolist() == pytest.approx([0.0997, 0.0997, 0.3008, 0.3008], abs=1e-4)
    # The rows are the runs' own results, bit for bit.
    one = gs.simulate(nu=0.3, seed=2, threads=1, progress=False, **SMALL).to_dict()
    for key in STRESSES + ["steps", "collisions", "temperature"]:
        assert df.loc[3, key] == one[key]


def test_a_failed_point_is_reported_in_its_row():
    df = sweep(nu=[0.3, 0.95], seeds=[7], max_workers=2, progress=False, **SMALL)
    check_rows(df, [(0.3, 0.5, 20.82, 7), (0.95, 0.5, 20.82, 7)])
    assert df.loc[0, "error"] is None and bool(df.loc[0, "steady"]) in (True, False)
    assert df.loc[1, "error"].startswith("ParameterError: nu = 0.95 is out of range")
    assert math.isnan(df.loc[1, "total_T11"])


def test_a_sweep_whose_every_point_failed_has_the_stress_columns():
    df = sweep(nu=[0.95, 0.99], seeds=[7], max_workers=1, progress=False, **SMALL)
    assert df["error"].str.startswith("ParameterError").all()
    assert set(Stress.columns()) <= set(df.columns)
    assert df[list(Stress.columns())].isna().all().all()
    zero = np.zeros((2, 2))
    assert Stress.columns() == tuple(Stress(zero, zero, zero, zero, zero).to_dict())


def test_run_point_never_raises_for_a_run():
    row = run_point(dict(nu=0.3, e=2.0, L=20.82, seed=1, progress=False))
    assert row["error"].startswith("ParameterError: e = 2")
    assert (row["nu_requested"], row["e"], row["seed"]) == (0.3, 2.0, 1)
    row = run_point(dict(nu=0.3, e=0.5, L=20.82, seed=1, bogus=1))
    assert row["error"].startswith("KeywordError: bogus: not a keyword")


@pytest.mark.parametrize("kwargs, exc, match", [
    (dict(seeds=0), gs.ParameterError, "seeds = 0"),
    (dict(seeds=[]), gs.ParameterError, "seeds"),
    (dict(seeds=[1, -2]), gs.ParameterError, "seeds"),
    (dict(seeds=1.5), gs.ParameterError, "^seeds must be an int or a list of ints, got 1.5"),
    (dict(nu="0.3"), gs.ParameterError, "^nu must be a number or a list of numbers, got '0.3'"),
    (dict(e=[0.5, True]), gs.ParameterError, "^e must be a number .*, got True"),
    (dict(nu=[]), gs.ParameterError, "nu is empty"),
    (dict(checkpoint="x.gsc"), gs.KeywordError, "takes no 'checkpoint'"),
    (dict(client=42), gs.ParameterError, "^client must be"),
    (dict(bogus=3), gs.KeywordError, r"bogus: not a keyword of sweep\(\); it takes the "
                                       r"scene's fields tolerance, .*options .*max_periods"),
    (dict(tolerence=0.01), gs.KeywordError, r"tolerence: .* \(did you mean tolerance\?\)"),
    (dict(seed=3), gs.ParameterError, "a sweep takes seeds="),
    (dict(seeds=[1, 2, 1]), gs.ParameterError, r"seeds = \[1, 2, 1\]: 1 is given more than once"),
    (dict(e=[0.5, 0.7, 0.5]), gs.ParameterError, "e = .*: 0.5 is given more than once"),
    (dict(seeds=np.int64(0)), gs.ParameterError, "seeds = 0 is out of range"),
    (dict(seeds=10**400), gs.ParameterError, r"^seeds = 1\S+ is out of range: 1 <= seeds <= "),
    (dict(nu=10**400), gs.ParameterError, r"^nu = 1\S+: the grid's values must be finite"),
    (dict(L=[20.82, -(10**400)]), gs.ParameterError, r"^L = -1\S+: the grid's values"),
    (dict(max_workers=0), gs.ParameterError, "max_workers = 0 is out of range"),
    (dict(max_workers=-2), gs.ParameterError, "max_workers = -2 is out of range"),
    (dict(e=None), gs.ParameterError, "e = None: give e"),
    (dict(e=[0.5, 0.7], contact=gs.Rough(e=0.5, mu=0.5, beta0=0.3)), gs.ParameterError,
     "contradicts the contact law's e = 0.5"),
    (dict(measure=("stress", "snapshots")), gs.ParameterError, "measure = 'snapshots'"),
    (dict(measure=("stress", "bogus")), gs.ParameterError, "measure = 'bogus'"),
])
def test_bad_arguments(kwargs, exc, match):
    args = dict(nu=0.3, e=0.5, L=20.82, progress=False, collisions_per_disk=5)
    args.update(kwargs)
    with pytest.raises(exc, match=match):
        sweep(**args)


def test_numpy_integers_are_seeds():
    from granshear.sweep import _seeds

    assert _seeds(np.int64(2)) == [1, 2] and _seeds(np.arange(3, 6)) == [3, 4, 5]
    assert all(type(s) is int for s in _seeds(np.arange(3)))


def test_missing_dask_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "dask", None)
    with pytest.raises(ImportError, match=r'pip install "granshear\[dask\]"'):
        sweep(nu=0.3, e=0.5, L=20.82, client="tcp://127.0.0.1:1", progress=False)


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as c:
        yield c


@pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")
def test_dask_local_cluster(cluster):
    from dask.distributed import Client

    grid = [(nu, e, 20.82, 1) for nu in (0.1, 0.3) for e in (0.5, 0.9)]
    with Client(cluster) as client:
        df = sweep(nu=[0.1, 0.3], e=[0.5, 0.9], L=20.82, client=client, progress=False,
                   collisions_per_disk=30, max_periods=3)
        assert client.status == "running"  # a client it was given stays open
    check_rows(df, grid)
    assert df["error"].isna().all()
    local = sweep(nu=[0.1, 0.3], e=[0.5, 0.9], L=20.82, max_workers=2, progress=False,
                  collisions_per_disk=30, max_periods=3)
    np.testing.assert_array_equal(df[STRESSES].to_numpy(), local[STRESSES].to_numpy())


def test_dask_scheduler_address_and_a_failed_point(cluster):
    df = sweep(nu=[0.3, 0.95], client=cluster.scheduler_address, progress=False, **SMALL)
    check_rows(df, [(0.3, 0.5, 20.82, 1), (0.95, 0.5, 20.82, 1)])
    assert df.loc[0, "error"] is None
    assert df.loc[1, "error"].startswith("ParameterError: nu = 0.95")


def test_rough_disks_take_e_from_their_contact_law_and_measurements_add_columns():
    rough = gs.Rough(e=0.5, mu=0.5, beta0=0.3)
    measure = ("stress", "collisions", "velocity_distribution", "pair_correlation")
    df = sweep(nu=0.3, e=None, L=14.0, contact=rough, strategy="event", seeds=[2],
               collisions_per_disk=30, max_periods=2, max_workers=1, progress=False,
               measure=measure)
    assert df.loc[0, "error"] is None and df.loc[0, "e"] == 0.5
    assert df.loc[0, "nu_requested"] == 0.3 and df.loc[0, "nu"] != 0.3  # J whole disks
    r = gs.simulate(nu=0.3, L=14.0, contact=rough, strategy="event", seed=2, threads=1,
                    collisions_per_disk=30, max_periods=2, progress=False, measure=measure)
    c, v, g = r.collision_statistics, r.velocity_distribution, r.pair_correlation
    peak = int(np.argmax(g.g_r))
    assert df.loc[0, "collisions_rate_per_disk"] == c.rate_per_disk > 0
    assert df.loc[0, "collisions_mean_impact_speed"] == c.mean_impact_speed
    assert df.loc[0, "velocity_distribution_flatness_x"] == v.flatness_x
    assert df.loc[0, "velocity_distribution_flatness_y"] == v.flatness_y
    assert df.loc[0, "pair_correlation_peak_r"] == g.r[peak]
    assert df.loc[0, "pair_correlation_peak_g"] == g.g_r[peak] > 1


def test_a_failed_row_leaves_none_in_columns_of_objects():
    from granshear.sweep import _table

    rows = [dict(nu_requested=0.3, e=0.5, L=14.0, seed=1, error=None, correction=None,
                 total_T11=1.0),
            dict(nu_requested=0.95, e=0.5, L=14.0, seed=1, error="ParameterError: nu")]
    df = _table(rows)
    assert df["correction"].tolist() == [None, None]
    assert df["error"].tolist() == [None, "ParameterError: nu"]
    assert df["total_T11"].iloc[0] == 1.0 and math.isnan(df["total_T11"].iloc[1])


def test_more_workers_than_points_start_one_per_point():
    """Not one process more than there are points (a pool's queue counts in a C int)."""
    df = sweep(nu=0.3, e=0.5, L=10.0, collisions_per_disk=5, max_periods=2, progress=False,
               max_workers=10**400)
    assert df["error"].tolist() == [None]
