"""Stores: a sweep that keeps each point as it finishes, skips finished points on a rerun,
resumes running points from their checkpoints, and refuses a store of another version or scene.
"""

import json
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import granshear as gs
from granshear.store import Store, point_key, read_store, sweep_settings

pd = pytest.importorskip("pandas")
pytest.importorskip("pyarrow")

#: Points of about a quarter of a second each, checkpointing every 50 ms.
GRID = dict(nu=[0.2, 0.3], e=0.5, L=14.0, seeds=[1, 2, 3])
RUN = dict(collisions_per_disk=1000, max_periods=3)
#: What describes how a row was computed, not what it is.
HOW = ["wall_time", "resumed"]

DRIVER = """\
import sys
sys.path[:] = {path!r}
import granshear as gs

if __name__ == "__main__":
    gs.sweep(**{grid!r}, **{run!r}, store={store!r}, max_workers=1, progress=False,
             checkpoint_every=0.05)
"""


def physics(df):
    """The table without the columns that tell how a row was computed."""
    return df.drop(columns=[c for c in HOW if c in df.columns])


def finished(store):
    return sorted(p.name for p in (store / "points").glob("*.parquet"))


@pytest.fixture(scope="module")
def uninterrupted():
    return gs.sweep(**GRID, **RUN, max_workers=2, progress=False)


def test_a_driver_killed_mid_sweep_loses_nothing(tmp_path, uninterrupted):
    """SIGKILL the driver while a point runs, then rerun: the finished points are read back
    (their files untouched), the running one resumes from its checkpoint, and the table is
    that of an uninterrupted sweep."""
    store = tmp_path / "store"
    script = tmp_path / "driver.py"
    script.write_text(DRIVER.format(path=sys.path, grid=GRID, run=RUN, store=str(store)))
    driver = subprocess.Popen([sys.executable, str(script)], start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while not (len(finished(store)) >= 2 and any((store / "checkpoints").glob("*.gsc"))):
            assert driver.poll() is None, "the sweep ended before it could be killed"
            assert time.monotonic() < deadline
            time.sleep(0.005)
        os.kill(driver.pid, signal.SIGKILL)
    finally:
        try:
            os.killpg(driver.pid, signal.SIGKILL)  # the driver's pool worker, orphaned
        except ProcessLookupError:
            pass  # it is gone already
        driver.wait()
    before = {name: (store / "points" / name).stat().st_mtime_ns for name in finished(store)}
    running = sorted(p.stem for p in (store / "checkpoints").glob("*.gsc"))

    df = gs.sweep(**GRID, **RUN, store=store, max_workers=1, progress=False)
    counts = df.attrs["store"]
    after = {name: (store / "points" / name).stat().st_mtime_ns for name in before}
    print(f"\nkilled after {len(before)} of {len(df)} points: {sorted(before)}; running "
          f"(checkpointed): {running}\nrerun: {counts}\ntables equal: "
          f"{physics(df).equals(physics(uninterrupted))}")
    assert after == before  # no finished point computed (or written) twice
    assert counts["loaded"] == len(before) and counts["failed"] == 0
    assert counts["computed"] == len(df) - len(before)
    assert counts["resumed"] >= 1 and df["resumed"].sum() == counts["resumed"]
    resumed = sorted(point_key(r.nu_requested, r.e, r.L, r.seed)
                     for r in df[df["resumed"]].itertuples())
    assert resumed == running  # the point running at the kill, and only it, resumed
    pd.testing.assert_frame_equal(physics(df), physics(uninterrupted))
    assert not any((store / "checkpoints").iterdir())  # finished points leave no checkpoint
    # A third run computes nothing.
    again = gs.sweep(**GRID, **RUN, store=store, max_workers=1, progress=False)
    assert again.attrs["store"]["computed"] == 0
    pd.testing.assert_frame_equal(again, df)


def test_a_grown_grid_computes_only_the_new_points(tmp_path):
    small = dict(e=0.5, L=10.0, collisions_per_disk=20, max_periods=2, progress=False,
                 max_workers=1)
    first = gs.sweep(nu=0.3, seeds=2, store=tmp_path, **small)
    assert first.attrs["store"] == dict(path=str(tmp_path), loaded=0, computed=2, resumed=0,
                                        failed=0)
    grown = gs.sweep(nu=[0.3, 0.95, 0.2], seeds=2, store=tmp_path, **small)
    assert grown.attrs["store"] == dict(path=str(tmp_path), loaded=2, computed=2, resumed=0,
                                        failed=2)
    assert grown["error"].iloc[2].startswith("ParameterError: nu = 0.95")  # not stored
    assert len(Store(tmp_path)) == 4
    # The same rows (a failed row in the table makes its columns of objects).
    pd.testing.assert_frame_equal(physics(grown.iloc[:2]), physics(first), check_dtype=False)
    table = read_store(tmp_path)
    assert sorted(zip(table["nu_requested"], table["seed"], strict=True)) == [
        (0.2, 1), (0.2, 2), (0.3, 1), (0.3, 2)]
    # Each point is a Parquet file pandas reads by itself, and all of them as a list.
    one = pd.read_parquet(tmp_path / "points" / f"{point_key(0.2, 0.5, 10.0, 1)}.parquet")
    assert one["total_T11"].iloc[0] == grown["total_T11"].iloc[4]
    every = pd.read_parquet(sorted((tmp_path / "points").glob("*.parquet")))
    assert sorted(every["total_T11"]) == sorted(table["total_T11"])


def test_kept_states_come_back_from_the_store(tmp_path):
    args = dict(nu=0.3, e=0.5, L=10.0, seeds=2, collisions_per_disk=20, max_periods=2,
                progress=False, max_workers=1, keep_state=lambda nu, e, L, s: s == 2)
    first = gs.sweep(store=tmp_path, **args)
    again = gs.sweep(store=tmp_path, **args)
    assert again.attrs["store"]["loaded"] == 2
    assert first["final_positions"].iloc[0] is None and again["final_positions"].iloc[0] is None
    for col in ("final_positions", "final_velocities"):
        np.testing.assert_array_equal(again[col].iloc[1], first[col].iloc[1])
        assert again[col].iloc[1].shape == (first["n_disks"].iloc[1], 2)
    assert again["final_offset"].iloc[1] == first["final_offset"].iloc[1]


SMALL = dict(nu=0.3, e=0.5, L=10.0, seeds=1, collisions_per_disk=20, max_periods=2,
             progress=False, max_workers=1)


@pytest.mark.parametrize("change, named", [
    (dict(collisions_per_disk=30), "collisions_per_disk: the store has 20, this sweep 30"),
    (dict(strategy="event"), "strategy: the store has 'overlap', this sweep 'event'"),
    (dict(measure=("stress", "profile")), "measure: the store has {}"),
    (dict(diameters=gs.Bidisperse(ratio=1.4, fraction=0.5)), "diameters: the store has None"),
])
def test_a_store_of_another_scene_is_refused(tmp_path, change, named):
    gs.sweep(store=tmp_path, **SMALL)
    with pytest.raises(gs.ParameterError, match="another granshear version or scene") as err:
        gs.sweep(store=tmp_path, **dict(SMALL, **change))
    assert named in str(err.value) and str(tmp_path) in str(err.value)
    # Threads do not change a result: the same store serves.
    assert gs.sweep(store=tmp_path, threads=2, **SMALL).attrs["store"]["loaded"] == 1


def test_a_store_of_another_version_is_refused(tmp_path):
    gs.sweep(store=tmp_path, **SMALL)
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert manifest["granshear_version"] == gs.__version__
    assert manifest["settings"] == sweep_settings(dict(collisions_per_disk=20, max_periods=2))
    manifest["granshear_version"] = "0.0.1"
    (tmp_path / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(gs.ParameterError, match=f"granshear_version: the store has '0.0.1', "
                                                f"this sweep '{gs.__version__}'"):
        gs.sweep(store=tmp_path, **SMALL)


def test_what_is_not_a_store_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(gs.ParameterError, match="not a granshear store"):
        gs.sweep(store=tmp_path, **SMALL)
    with pytest.raises(gs.ParameterError, match="no granshear store there"):
        read_store(tmp_path / "nothing")
    (tmp_path / "s").mkdir()
    (tmp_path / "s" / "manifest.json").write_text('{"format": "other"}')
    with pytest.raises(gs.ParameterError, match="of format 'other'"):
        gs.sweep(store=tmp_path / "s", **SMALL)


@pytest.mark.parametrize("kwargs, exc, match", [
    (dict(retries=-1), gs.ParameterError, "retries = -1 is out of range"),
    (dict(retries=True), gs.ParameterError, "retries = True"),
    (dict(checkpoint_every=0), gs.ParameterError, "checkpoint_every = 0 is out of range"),
    (dict(store=3), gs.ParameterError, r"^store = 3 must be a path \(str or os.PathLike\)"),
    (dict(store=b"runs"), gs.ParameterError, r"^store = b'runs' must be a path"),
])
def test_bad_store_arguments(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        gs.sweep(**dict(SMALL, **kwargs))


@pytest.mark.parametrize("path", [None, 3, True])
def test_read_store_refuses_what_is_not_a_path(path):
    with pytest.raises(gs.ParameterError, match=rf"^store = {path} must be a path"):
        read_store(path)


def test_an_unreadable_checkpoint_starts_the_point_afresh(tmp_path):
    """A point whose checkpoint does not read (a disk gone bad) runs from its start."""
    from granshear.sweep import run_point

    path = tmp_path / "p.gsc"
    path.write_bytes(b"not a checkpoint")
    task = dict(nu=0.3, e=0.5, L=10.0, seed=1, collisions_per_disk=20, max_periods=2,
                progress=False, threads=1)
    row = run_point(dict(task, checkpoint=str(path), checkpoint_every=60.0))
    assert row["error"] is None and row["resumed"] is False
    assert row["total_T11"] == gs.simulate(**task).to_dict()["total_T11"]


def test_size_study_keeps_its_runs_in_a_store(tmp_path):
    args = dict(nu=0.3, e=0.5, L=[10.0, 12.0], seeds=1, collisions_per_disk=20, max_periods=2,
                max_workers=1, progress=False, spectrum=False, store=tmp_path)
    first = gs.size_study(**args)
    assert len(Store(tmp_path)) == 2
    again = gs.size_study(**args)
    pd.testing.assert_frame_equal(again.runs, first.runs)
    assert set(again.snapshots) == set(first.snapshots) == {(0.3, 0.5, 12.0, 1)}


def kill_when_checkpointed(store, pids) -> threading.Thread:
    """A thread that SIGKILLs the processes ``pids()`` names once a point has checkpointed."""
    def run() -> None:
        deadline = time.monotonic() + 60
        while not any((store / "checkpoints").glob("*.gsc")):
            if time.monotonic() > deadline:
                return
            time.sleep(0.005)
        for pid in pids():
            os.kill(pid, signal.SIGKILL)

    thread = threading.Thread(target=run)
    thread.start()
    return thread


POINT = dict(nu=0.3, e=0.5, L=14.0, seeds=1, collisions_per_disk=3000, max_periods=3)


def test_a_local_worker_killed_during_a_point(tmp_path):
    """The pool's process is killed while it runs a checkpointed point: the pool is lost, the
    point starts again in a new pool from its checkpoint, and ends as an uninterrupted run."""
    import multiprocessing

    ref = gs.sweep(**POINT, max_workers=1, progress=False)
    store = tmp_path / "store"
    killer = kill_when_checkpointed(store, lambda: [
        p.pid for p in multiprocessing.active_children() if p.name.startswith("SpawnProcess")])
    df = gs.sweep(**POINT, max_workers=1, store=store, checkpoint_every=0.05, progress=False)
    killer.join()
    assert df["error"].iloc[0] is None and bool(df["resumed"].iloc[0])
    pd.testing.assert_frame_equal(physics(df), physics(ref))
    # Without retries, the lost point is a failed row (and is not stored).
    store2 = tmp_path / "store2"
    killer = kill_when_checkpointed(store2, lambda: [
        p.pid for p in multiprocessing.active_children() if p.name.startswith("SpawnProcess")])
    df = gs.sweep(**POINT, max_workers=1, store=store2, checkpoint_every=0.05, retries=0,
                  progress=False)
    killer.join()
    assert df["error"].iloc[0].startswith("BrokenProcessPool") and len(Store(store2)) == 0


@pytest.fixture(scope="module")
def reference_point():
    return gs.sweep(**POINT, max_workers=1, progress=False)


@pytest.mark.parametrize("allowed_failures, retries, resumes", [
    (None, 0, True),  # Dask reschedules the lost worker's task by itself
    (0, 1, True),  # Dask gives up at once (KilledWorker): the sweep submits the point again
    pytest.param(0, 0, False, marks=pytest.mark.slow),  # nobody tries again: a failed row
])
def test_a_dask_worker_killed_during_a_point(tmp_path, reference_point, allowed_failures,
                                             retries, resumes):
    """The one worker of a local cluster is killed (SIGKILL) while it runs a point that has
    checkpointed; its nanny starts a new worker, the point is run there again (by the
    scheduler, or by the sweep's retries) and resumes from its checkpoint to the value of an
    uninterrupted run."""
    dask = pytest.importorskip("dask")
    distributed = pytest.importorskip("dask.distributed")
    store = tmp_path / "store"
    config = {} if allowed_failures is None else {
        "distributed.scheduler.allowed-failures": allowed_failures}
    with dask.config.set(config), \
            distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                     dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        (pid,) = client.run(os.getpid).values()
        killer = kill_when_checkpointed(store, lambda: [pid])
        df = gs.sweep(**POINT, client=client, store=store, checkpoint_every=0.05,
                      retries=retries, progress=False)
        killer.join()
        client.wait_for_workers(1, timeout=30)
        (new_pid,) = client.run(os.getpid).values()
    assert new_pid != pid  # the worker was killed and replaced
    if not resumes:
        assert "KilledWorker" in df["error"].iloc[0] and len(Store(store)) == 0
        return
    assert df["error"].iloc[0] is None and bool(df["resumed"].iloc[0])
    pd.testing.assert_frame_equal(physics(df), physics(reference_point))


def test_the_command_line_sweep_and_study_keep_a_store(tmp_path, capsys):
    from granshear import cli

    grid = ["--nu", "0.3", "--e", "0.5", "--L", "10", "--seeds", "2",
            "--collisions-per-disk", "20", "--max-periods", "2", "--workers", "1",
            "--no-progress", "--retries", "1", "--checkpoint-every", "5"]
    sweep = ["sweep", *grid, "--store", str(tmp_path / "sweep")]
    assert cli.main(sweep) == 0
    assert "0 runs read back, 2 computed now (0 resumed" in capsys.readouterr().out
    assert cli.main(sweep) == 0
    assert "2 runs read back, 0 computed now" in capsys.readouterr().out
    study = ["study", "size", *grid, "--no-spectrum", "--store", str(tmp_path / "study")]
    assert cli.main(study) == 0 and cli.main(study) == 0
    assert len(Store(tmp_path / "study")) == 2
    with pytest.raises(SystemExit):
        cli.main(["sweep", "--help"])
    assert "--store DIR" in capsys.readouterr().out
