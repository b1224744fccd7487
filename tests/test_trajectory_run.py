"""Trajectories from a run: ``simulate(..., trajectory=...)`` for every strategy, the snapshots
as GSD, and the animation of the sliding cell."""

import math
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import granshear as gs
from granshear.trajectory import read_gsd, write_gsd

hoomd = pytest.importorskip("gsd.hoomd")
pytestmark = pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")

L = 10.0
RUN = dict(nu=0.3, e=0.5, L=L, seed=1, collisions_per_disk=20, max_periods=2, threads=1,
           progress=False)
EVERY = 0.25


@pytest.fixture(scope="module", params=["overlap", "soft", "event"])
def recorded(request, tmp_path_factory):
    """A run of each strategy with and without a trajectory, and the file it wrote."""
    path = tmp_path_factory.mktemp("traj") / f"{request.param}.gsd"
    plain = gs.simulate(**RUN, strategy=request.param)
    traced = gs.simulate(**RUN, strategy=request.param, trajectory=path,
                         trajectory_every=EVERY)
    return plain, traced, path


def test_writing_a_trajectory_does_not_change_the_run(recorded):
    plain, traced, _ = recorded
    assert np.array_equal(plain.stress.total, traced.stress.total)
    assert np.array_equal(plain.positions, traced.positions)
    assert (plain.steps, plain.collisions) == (traced.steps, traced.collisions)


def test_every_frame_has_the_sliding_offset_as_its_box_tilt(recorded):
    _, traced, path = recorded
    assert traced.trajectory.path == str(path) and traced.trajectory.every == EVERY
    with hoomd.open(path, "r") as traj:
        assert len(traj) == traced.trajectory.frames > 10
        times = []
        for f in traj:
            box, t = f.configuration.box, f.log["granshear/time"][0]
            offset = f.log["granshear/offset"][0]
            assert f.configuration.dimensions == 2 and box[2] == 0.0
            # D = gamma L t modulo L at that instant, and the tilt xy = D / L (float32).
            assert offset == pytest.approx(math.fmod(L * t, L), abs=1e-9 * L)
            assert box[3] * L == pytest.approx(offset, abs=1e-6 * L)
            assert f.particles.N == traced.n_disks
            times.append(t)
    # A frame at the first step at or after each multiple of the strain between frames.
    times = np.array(times)
    assert times[0] == 0.0 and np.all(np.diff(times) > 0)
    k = np.floor(times / EVERY + 1e-9)
    assert np.all(np.diff(k) >= 1)
    assert np.all(times - k * EVERY < EVERY)


def test_freud_reads_the_sliding_box_of_every_frame(recorded):
    freud = pytest.importorskip("freud")
    _, _, path = recorded
    back = read_gsd(path)
    with hoomd.open(path, "r") as traj:
        for f, ref in zip(traj, back, strict=True):
            box = freud.box.Box.from_box(f.configuration.box, dimensions=2)
            assert box.is2D and box.xy * L == pytest.approx(ref["offset"], abs=1e-5 * L)
            # freud's minimum-image distance of each disk to its nearest neighbour is >= the
            # contact distance (up to the overlaps a soft or overlap run allows).
            nl = freud.locality.AABBQuery(box, f.particles.position).query(
                f.particles.position, dict(num_neighbors=1, exclude_ii=True)).toNeighborList()
            assert nl.distances.min() > 0.8


def frames(path) -> int:
    try:
        with hoomd.open(path, "r") as traj:
            return len(traj)
    except (FileNotFoundError, RuntimeError, OSError):  # not there yet, or being created
        return 0


def test_ovito_reads_the_sliding_cell_of_every_frame(recorded):
    ovito_io = pytest.importorskip("ovito.io")
    _, traced, path = recorded
    pipeline = ovito_io.import_file(str(path))
    assert pipeline.source.num_frames == traced.trajectory.frames
    for k, ref in enumerate(read_gsd(path)):
        cell = pipeline.compute(k).cell
        assert cell.is2D
        # The cell's second vector is (D, L): the sliding offset as the tilt.
        assert cell[0, 1] == pytest.approx(ref["offset"], abs=1e-5 * L)
        assert cell[1, 1] == pytest.approx(L)


def test_a_killed_run_resumed_writes_each_frame_once(tmp_path):
    """A run with a trajectory and checkpoints is killed, then resumed: the file is that of an
    uninterrupted run, frame for frame."""
    run = dict(RUN, L=14.0, collisions_per_disk=600, max_periods=3)
    whole = tmp_path / "whole.gsd"
    gs.simulate(**run, trajectory=whole, trajectory_every=0.5)
    path, check = tmp_path / "cut.gsd", tmp_path / "run.gsc"
    code = (f"import sys; sys.path[:] = {sys.path!r}; import granshear as gs; "
            f"gs.simulate(**{run!r}, trajectory={str(path)!r}, trajectory_every=0.5, "
            f"checkpoint={str(check)!r}, checkpoint_every=0.05)")
    proc = subprocess.Popen([sys.executable, "-c", code])
    deadline = time.monotonic() + 30
    while not (check.exists() and frames(path) > 20):
        assert proc.poll() is None, "the run ended before it could be killed"
        assert time.monotonic() < deadline
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    r = gs.resume(check)
    a, b = read_gsd(whole), read_gsd(path)
    assert r.trajectory.frames == len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        assert (x["step"], x["time"], x["offset"]) == (y["step"], y["time"], y["offset"])
        np.testing.assert_array_equal(x["positions"], y["positions"])


def _trajectory_of(path, frames):
    """A run's trajectory measurement stepped until it has written `frames` frames to `path`
    (flushed, still open): the measurement, its state, the run's view and the simulation."""
    from granshear.measure import RunView, TrajectoryMeasure

    scene = gs.Scene(nu=0.3, e=0.5, L=L, seed=1)
    sim = gs._core.Simulation(scene.core_scene(), threads=1)
    measure = TrajectoryMeasure(path=str(path), every=0.5)
    state = measure.new_state()
    view = RunView(sim=sim, scene=scene, periods=[], current=[])
    for _ in range(1000):
        if state["frames"] == frames:
            break
        sim.run_steps(measure.before_steps(state, view))
    measure.before_checkpoint(state)
    return measure, state, view, sim


def test_frames_written_after_the_checkpoint_are_dropped_on_resume(tmp_path):
    """A file with more frames than the checkpoint's state counts (written after it, before a
    crash) is cut back to that count before the next frame is appended."""
    from granshear.measure import TrajectoryMeasure

    path = tmp_path / "t.gsd"
    _, state, view, sim = _trajectory_of(path, 4)
    written = read_gsd(path)
    assert len(written) == state["frames"] == 4
    again = TrajectoryMeasure(path=str(path), every=0.5)  # a resumed run: a new process
    cut = dict(state, frames=2)
    again.before_steps(dict(cut, next=0.0), view)
    again.result(cut, view)  # closes the file
    back = read_gsd(path)
    assert len(back) == 3
    for a, b in zip(back[:2], written[:2], strict=True):
        assert a["step"] == b["step"]
        np.testing.assert_array_equal(a["positions"], b["positions"])
    assert back[2]["step"] == sim.steps


def test_a_resumed_run_whose_trajectory_is_gone_or_short_says_so(tmp_path):
    """A run resumed after its trajectory was deleted or cut short would append to a file that
    lacks its first frames: it stops with a CheckpointError at its first frame instead."""
    from granshear.measure import TrajectoryMeasure

    path = tmp_path / "t.gsd"
    first, state, view, _ = _trajectory_of(path, 3)
    first.result(state, view)  # closes the file
    write_gsd(path, read_gsd(path)[:2], L=L)  # cut short
    again = TrajectoryMeasure(path=str(path), every=0.5)  # a resumed run: a new process
    with pytest.raises(gs.CheckpointError, match="holds 2 frames, the run had written 3"):
        again.before_steps(dict(state, next=0.0), view)
    path.unlink()
    with pytest.raises(gs.CheckpointError, match="is gone, the run had written 3"):
        again.before_steps(dict(state, next=0.0), view)
    assert not path.exists()


def test_snapshots_to_gsd_and_write_gsd_take_the_cell_from_the_snapshots(tmp_path):
    r = gs.simulate(**RUN, gamma=2.0, measure=("stress", "snapshots"))
    snaps = r.snapshots
    assert snaps.L == L and snaps.shear_rate == 2.0 and len(snaps) >= 2
    assert snaps.to_gsd(tmp_path / "a.gsd") == len(snaps)
    assert write_gsd(tmp_path / "b.gsd", snaps) == len(snaps)
    for name in ("a.gsd", "b.gsd"):
        back = read_gsd(tmp_path / name)
        assert [f["step"] for f in back] == snaps.steps.tolist()
        assert [f["time"] for f in back] == snaps.times.tolist()
        for f, pos in zip(back, snaps.positions, strict=True):
            assert f["L"] == L and f["offset"] == 0.0 and f["box"][3] == 0.0
            d = f["positions"] - pos
            d[:, 0] -= L * np.round(d[:, 0] / L)
            assert np.abs(d).max() < 1e-5
    with hoomd.open(tmp_path / "a.gsd", "r") as traj:
        assert traj[0].log["granshear/shear_rate"][0] == 2.0
    with pytest.raises(ValueError, match="give the side of the cell"):
        write_gsd(tmp_path / "c.gsd", list(snaps))


def test_disks_of_several_sizes_keep_their_diameters(tmp_path):
    sizes = gs.Bidisperse(ratio=1.4, fraction=0.5)
    r = gs.simulate(**RUN, diameters=sizes, trajectory=tmp_path / "t.gsd",
                    trajectory_every=1.0, measure=("stress", "snapshots"))
    for f in read_gsd(tmp_path / "t.gsd"):
        np.testing.assert_allclose(f["diameters"], r.diameters, rtol=1e-7)
    r.snapshots.to_gsd(tmp_path / "s.gsd")
    np.testing.assert_allclose(read_gsd(tmp_path / "s.gsd")[0]["diameters"], r.diameters,
                               rtol=1e-7)


@pytest.mark.parametrize("kwargs, match", [
    (dict(trajectory_every=0), "trajectory_every = 0 is out of range"),
    (dict(trajectory_every=float("inf")), "trajectory_every = inf is out of range"),
    (dict(trajectory_every="1"), "trajectory_every = '1' must be a number"),
    (dict(trajectory="/no/such/folder/t.gsd"), "its folder /no/such/folder does not exist"),
    (dict(trajectory=3), r"^trajectory = 3 must be a path \(str or os.PathLike\) \(the GSD file"),
    (dict(trajectory=b"t.gsd"), r"^trajectory = b't.gsd' must be a path"),
    (dict(trajectory=""), r"^trajectory = '': an empty path \(the GSD file"),
    (dict(trajectory=None, measure=("stress", gs.measure.TrajectoryMeasure(path=True))),
     "^trajectory = True must be a path"),
    (dict(trajectory=None, measure=("stress", "trajectory")), "trajectory = None"),
])
def test_bad_trajectory_arguments(tmp_path, kwargs, match):
    args = dict(RUN, trajectory=tmp_path / "t.gsd")
    args.update(kwargs)
    with pytest.raises(gs.ParameterError, match=match):
        gs.simulate(**args)


def test_animate_writes_a_gif_of_the_sliding_cell(tmp_path):
    pytest.importorskip("matplotlib")
    from PIL import Image

    r = gs.simulate(**RUN, trajectory=tmp_path / "t.gsd", trajectory_every=2.0)
    out = r.animate(tmp_path / "a.gif", fps=5, dpi=40)
    with Image.open(out) as gif:
        assert gif.n_frames == r.trajectory.frames
        size = gif.size
    assert min(size) > 150
    # From the snapshots when there is no trajectory.
    s = gs.simulate(**RUN, measure=(gs.SnapshotsMeasure(every=4),))
    with Image.open(s.animate(tmp_path / "s.gif", dpi=40)) as gif:
        assert gif.n_frames == len(s.snapshots)
    with Image.open(r.animate(tmp_path / "last.gif", frames=slice(-3, None), dpi=40)) as gif:
        assert gif.n_frames == 3
    with pytest.raises(ValueError, match="kept no frames to animate"):
        gs.simulate(**RUN).animate(tmp_path / "x.gif")
    with pytest.raises(gs.ParameterError, match="an animation is written as one of"):
        r.animate(tmp_path / "a.avi")


def test_mp4_needs_ffmpeg(tmp_path):
    animation = pytest.importorskip("matplotlib.animation")
    if animation.writers.is_available("ffmpeg"):
        pytest.skip("ffmpeg is here: the mp4 is written")
    r = gs.simulate(**RUN, trajectory=tmp_path / "t.gsd", trajectory_every=1.0)
    with pytest.raises(gs.ParameterError, match="^path = .*a.mp4: an .mp4 needs ffmpeg"):
        r.animate(tmp_path / "a.mp4")


def test_the_images_around_the_cell_slide_by_the_offset():
    from granshear.plot import sliding_images

    pos = np.array([[1.0, 2.0], [7.5, 9.5]])
    centres, sizes, own, disk = sliding_images(pos, L, 3.0, None, -2.0, L + 2.0)
    np.testing.assert_array_equal(centres[own], pos)
    np.testing.assert_array_equal(disk[own], [0, 1])
    # Each image is its own disk moved by n (L, 0) + m (D, L).
    shift = centres - pos[disk]
    m = np.round(shift[:, 1] / L)
    np.testing.assert_allclose(shift[:, 1], m * L)
    n = (shift[:, 0] - 3.0 * m) / L
    np.testing.assert_allclose(n, np.round(n), atol=1e-12)
    above = {tuple(c) for c in centres if c[1] > L}
    assert (1.0 + 3.0, 2.0 + L) in above and (1.0 + 3.0 - L, 2.0 + L) not in above
    below = {tuple(c) for c in centres if c[1] < 0}
    assert (7.5 - 3.0, 9.5 - L) in below
    assert np.all(sizes == 1.0)


def test_a_finished_run_read_back_without_its_trajectory_says_so(tmp_path):
    r = gs.simulate(**RUN, trajectory=tmp_path / "t.gsd", checkpoint=tmp_path / "t.gsc")
    assert r.trajectory.frames > 0
    (tmp_path / "t.gsd").unlink()
    with pytest.raises(gs.CheckpointError, match=r"t.gsd: the trajectory this run writes is gone"):
        gs.resume(tmp_path / "t.gsc")
