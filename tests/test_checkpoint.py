"""Checkpoints: resumed runs equal uninterrupted ones bit for bit; bad files are refused."""

import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import granshear as gs

SCENE = dict(nu=0.3, e=0.5, L=120.0, seed=3)
RUN = dict(collisions_per_disk=400, max_periods=4, progress=False)


@pytest.fixture(scope="module")
def uninterrupted():
    r = gs.simulate(**SCENE, **RUN)
    assert r.wall_time > 1.0  # long enough to be interrupted in the middle
    return r


def interrupted_mid_run(path):
    from granshear.checkpoint import read_checkpoint

    meta, _ = read_checkpoint(path)
    return not meta["run"]["done"]


def same(a, b):
    assert np.array_equal(a.stress.kinetic, b.stress.kinetic)
    assert np.array_equal(a.stress.collisional, b.stress.collisional)
    assert np.array_equal(a.stress.kinetic_err, b.stress.kinetic_err)
    assert np.array_equal(a.positions, b.positions)
    assert np.array_equal(a.velocities, b.velocities)
    assert np.array_equal(a.dt_history, b.dt_history)
    assert [p.stress.total.tolist() for p in a.periods] == [
        p.stress.total.tolist() for p in b.periods]
    assert (a.steps, a.collisions, a.steady) == (b.steps, b.collisions, b.steady)


def test_checkpoint_at_the_end_resumes_to_the_same_result(tmp_path, uninterrupted):
    path = tmp_path / "run.gsc"
    r = gs.simulate(**SCENE, **RUN, checkpoint=path)
    same(r, uninterrupted)
    same(gs.resume(path), uninterrupted)  # already done: resume just rebuilds the result


def test_ctrl_c_writes_a_checkpoint_and_resume_finishes_identically(tmp_path, uninterrupted):
    path = tmp_path / "run.gsc"
    # Ctrl-C raises KeyboardInterrupt only where Python installed its handler: not in a
    # process started in the background by a shell, which inherits SIGINT ignored.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            gs.simulate(**SCENE, **RUN, checkpoint=path, threads=1)
    finally:
        signal.signal(signal.SIGINT, previous)
    # The run (several seconds) stopped where the signal came, not at its end.
    assert interrupted_mid_run(path)
    same(gs.resume(path, threads=2), uninterrupted)


def test_killed_process_resumes_identically(tmp_path, uninterrupted):
    path = tmp_path / "run.gsc"
    # A longer run than the others (more periods), so that it is still going when killed.
    run = dict(RUN, collisions_per_disk=400, max_periods=5)
    code = (f"import granshear as gs; gs.simulate(**{SCENE!r}, **{run!r}, "
            f"checkpoint={str(path)!r}, checkpoint_every=0.05, threads=1)")
    proc = subprocess.Popen([sys.executable, "-c", code])
    deadline = time.time() + 30
    while not path.exists() and time.time() < deadline:
        time.sleep(0.02)
    time.sleep(0.4)
    assert proc.poll() is None, "the run ended before it could be killed"
    proc.kill()
    proc.wait()
    assert interrupted_mid_run(path)
    same(gs.resume(path), gs.simulate(**SCENE, **run))


@pytest.fixture
def saved(tmp_path):
    path = tmp_path / "run.gsc"
    gs.simulate(nu=0.3, e=0.5, L=20.82, seed=1, collisions_per_disk=20, checkpoint=path)
    return path


def test_truncated_checkpoint_is_refused(saved):
    data = saved.read_bytes()
    for cut in (10, len(data) // 2, len(data) - 1):
        saved.write_bytes(data[:cut])
        with pytest.raises(gs.CheckpointError, match="truncated"):
            gs.resume(saved)


def test_corrupt_checkpoint_is_refused(saved):
    data = bytearray(saved.read_bytes())
    data[len(data) // 2] ^= 0xFF
    saved.write_bytes(bytes(data))
    with pytest.raises(gs.CheckpointError, match="checksum"):
        gs.resume(saved)


def test_foreign_file_is_refused(tmp_path):
    p = tmp_path / "x.gsc"
    p.write_bytes(b"hello world" * 10)
    with pytest.raises(gs.CheckpointError, match="not a granshear checkpoint"):
        gs.resume(p)


def test_mismatched_checkpoint_is_refused(tmp_path, saved):
    from granshear.checkpoint import read_checkpoint, write_checkpoint

    other = tmp_path / "other.gsc"
    gs.simulate(nu=0.1, e=0.5, L=20.82, seed=1, collisions_per_disk=20, checkpoint=other)
    meta, _ = read_checkpoint(saved)
    _, core = read_checkpoint(other)
    write_checkpoint(saved, meta, core)  # a valid file whose parts belong to different runs
    with pytest.raises(gs.CheckpointError, match="does not belong"):
        gs.resume(saved)


def test_core_state_bytes_are_checked():
    with pytest.raises(gs.CheckpointError):
        gs._core.Simulation.from_checkpoint(b"GSHRcp01" + b"\x00" * 7)


@pytest.mark.parametrize("magic", [b"GSHRcp02", b"GSHRev01", b"GSHRev02"])
def test_states_of_an_earlier_layout_are_refused_by_name(magic):
    """The scene gained fields since these layouts: their bytes would be misread, not refused,
    by the present decoder, so the magic itself is refused."""
    real = gs._core.Simulation(gs.Scene(nu=0.3, e=0.5, L=12.0).core_scene(), threads=1)
    body = real.checkpoint_bytes()[8:]
    with pytest.raises(gs.CheckpointError, match="earlier granshear"):
        gs._core.Simulation.from_checkpoint(magic + body)


@pytest.mark.parametrize("kw, name", [(dict(threads=-1), "threads"), (dict(threads=2.5), "threads"),
                                      (dict(checkpoint_every=0), "checkpoint_every"),
                                      (dict(checkpoint_every=float("nan")), "checkpoint_every")])
def test_resume_checks_its_options_before_reading(tmp_path, kw, name):
    with pytest.raises(gs.ParameterError, match=f"^{name} = "):
        gs.resume(tmp_path / "none.gsc", **kw)


@pytest.mark.parametrize("bad", [5, True, 2.5, b"run.gsc", ["run.gsc"]])
def test_a_checkpoint_that_is_not_a_path_is_named_before_the_run(bad):
    with pytest.raises(gs.ParameterError, match=r"^checkpoint = .* must be a path \(str or "
                                                r"os.PathLike\) \(or None: no checkpoints\)"):
        gs.simulate(nu=0.3, e=0.5, L=10.0, collisions_per_disk=5, checkpoint=bad,
                    progress=False)


@pytest.mark.parametrize("bad", [None, 3, b"run.gsc"])
def test_resume_names_a_path_that_is_not_one(bad):
    with pytest.raises(gs.ParameterError, match=r"^path = .* must be a path \(str or "
                                                r"os.PathLike\): the checkpoint file"):
        gs.resume(bad)


@pytest.mark.parametrize("bad", [None, 3, b"run.gsc"])
def test_read_and_write_checkpoint_name_a_path_that_is_not_one(bad):
    from granshear.checkpoint import read_checkpoint, write_checkpoint

    for call in (lambda: read_checkpoint(bad), lambda: write_checkpoint(bad, {}, b"")):
        with pytest.raises(gs.ParameterError, match=r"^path = .* must be a path \(str or "
                                                    r"os.PathLike\)"):
            call()


def test_a_measurement_this_version_refuses_is_a_checkpoint_error(tmp_path):
    """A checkpoint saved with a measurement option that a later granshear refuses (here a
    profile of 4 strips, before 7 became the least) names the checkpoint and the option."""
    import json
    import warnings

    from granshear.checkpoint import read_checkpoint, write_checkpoint

    path = tmp_path / "run.gsc"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gs.NoSteadyStateWarning)  # two short periods
        gs.simulate(nu=0.3, e=0.5, L=10.0, collisions_per_disk=5, max_periods=2,
                    progress=False, measure=[gs.ProfileMeasure(strips=8)], checkpoint=path)
    meta, core = read_checkpoint(path)
    assert '"strips": 8' in json.dumps(meta)
    meta = json.loads(json.dumps(meta).replace('"strips": 8', '"strips": 4'))
    meta["run"]["done"] = False
    write_checkpoint(path, meta, core)
    with pytest.raises(gs.CheckpointError, match="refuses.*strips = 4"):
        gs.resume(path, progress=False)
