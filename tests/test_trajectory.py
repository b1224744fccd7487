"""GSD trajectories: the sliding cell written as hoomd's 2-D triclinic box and read back."""

import numpy as np
import pytest
from helpers import core_sim

import granshear as gs
from granshear.trajectory import Trajectory, cell_to_box, read_gsd, truncate_gsd, write_gsd

hoomd = pytest.importorskip("gsd.hoomd")

L = 12.0


@pytest.fixture
def sim():
    return core_sim(nu=0.4, e=0.5, L=L, seed=3, threads=1)


def snapshots(sim, n, every):
    """n frames of `sim`, `every` steps apart (the offset is then rarely zero)."""
    out = []
    for _ in range(n):
        sim.run_steps(every)
        out.append(dict(positions=sim.positions(), velocities=sim.velocities(),
                        offset=sim.offset, step=sim.steps, time=sim.time))
    return out


def le_distances(pos, L, offset):
    """Pair distances through the nearest Lees-Edwards image (brute force, SPEC section 2)."""
    i, j = np.triu_indices(len(pos), 1)
    best = np.full(len(i), np.inf)
    for row in (-1, 0, 1):
        for col in (-2, -1, 0, 1, 2):
            dx = pos[i, 0] - pos[j, 0] - row * offset - col * L
            dy = pos[i, 1] - pos[j, 1] - row * L
            best = np.minimum(best, np.hypot(dx, dy))
    return best


def hoomd_min_image_distances(points, box):
    """Pair distances by hoomd's minimum-image rule in a triclinic box (y first, then x)."""
    Lx, Ly, _, xy = box[:4]
    i, j = np.triu_indices(len(points), 1)
    d = points[i, :2] - points[j, :2]
    img = np.rint(d[:, 1] / Ly)
    d[:, 1] -= img * Ly
    d[:, 0] -= img * xy * Ly
    d[:, 0] -= np.rint(d[:, 0] / Lx) * Lx
    return np.hypot(d[:, 0], d[:, 1])


def test_frames_are_2d_with_the_offset_as_tilt(sim, tmp_path):
    frames = snapshots(sim, 4, 37)
    assert any(f["offset"] > 0.1 * L for f in frames)
    assert write_gsd(tmp_path / "t.gsd", frames, L=L) == 4
    with hoomd.open(tmp_path / "t.gsd", "r") as traj:
        assert len(traj) == 4
        for f, ref in zip(traj, frames, strict=True):
            c = f.configuration
            assert c.dimensions == 2 and c.step == ref["step"]
            np.testing.assert_allclose(c.box, [L, L, 0.0, ref["offset"] / L, 0.0, 0.0],
                                       rtol=1e-7)
            p = f.particles
            assert p.N == sim.n_disks and list(p.types) == ["disk"]
            assert np.all(p.diameter == 1.0) and np.all(p.typeid == 0)
            assert np.all(p.position[:, 2] == 0.0) and np.all(p.velocity[:, 2] == 0.0)
            # Inside hoomd's parallelogram: |y'| <= L/2 and |x' - xy y'| <= L/2.
            xy = c.box[3]
            tol = 1e-5 * L
            assert np.all(np.abs(p.position[:, 1]) <= L / 2 + tol)
            assert np.all(np.abs(p.position[:, 0] - xy * p.position[:, 1]) <= L / 2 + tol)
            assert f.log["granshear/offset"][0] == ref["offset"]


def test_mapping_moves_disks_only_by_whole_cell_sides():
    """x' - (x - L/2) is a multiple of L and y' = y - L/2: the configuration is relabelled,
    not sheared by the tilt."""
    rng = np.random.default_rng(1)
    pos = rng.uniform(0, L, (500, 2))
    for offset in (0.0, 0.3 * L, 0.77 * L, np.nextafter(L, 0)):
        box = cell_to_box(pos, L, offset)
        shift = (box[:, 0] - (pos[:, 0] - L / 2)) / L
        np.testing.assert_allclose(shift, np.round(shift), atol=1e-12)
        np.testing.assert_array_equal(box[:, 1], pos[:, 1] - L / 2)
        xy = offset / L
        assert np.all(np.abs(box[:, 0] - xy * box[:, 1]) <= L / 2 + 1e-12)


@pytest.mark.parametrize("precision, atol", [("double", 1e-12), ("single", 2e-6 * L)])
def test_read_gsd_round_trip(sim, tmp_path, precision, atol):
    frames = snapshots(sim, 3, 53)
    write_gsd(tmp_path / "t.gsd", frames, L=L, precision=precision)
    back = read_gsd(tmp_path / "t.gsd")
    assert [b["step"] for b in back] == [f["step"] for f in frames]
    for b, f in zip(back, frames, strict=True):
        assert b["L"] == L and b["offset"] == f["offset"] and b["time"] == f["time"]
        assert b["positions"].dtype == np.float64
        assert np.all((b["positions"] >= 0) & (b["positions"] < L))
        # Compare through the images: a float32 x may come back on the other side of x = 0.
        d = b["positions"] - f["positions"]
        d[:, 0] -= L * np.round(d[:, 0] / L)
        assert np.abs(d).max() <= atol
        np.testing.assert_allclose(b["velocities"], f["velocities"], atol=atol * 10)


def test_triclinic_images_are_the_sliding_images(sim, tmp_path):
    """Pair distances by hoomd's minimum-image rule in the written box equal the Lees-Edwards
    nearest-image distances of the cell (for every pair closer than L/4), to the float32 the
    schema stores the box in."""
    frames = snapshots(sim, 3, 41)
    write_gsd(tmp_path / "t.gsd", frames, L=L, precision="double")
    with hoomd.open(tmp_path / "t.gsd", "r") as traj:
        for f, ref in zip(traj, frames, strict=True):
            got = hoomd_min_image_distances(f.particles.position, f.configuration.box)
            want = le_distances(ref["positions"], L, ref["offset"])
            near = want < L / 4
            np.testing.assert_allclose(got[near], want[near], atol=1e-6 * L)


def test_freud_reads_the_box_and_finds_the_sliding_neighbours(sim, tmp_path):
    freud = pytest.importorskip("freud")
    frames = snapshots(sim, 2, 61)
    write_gsd(tmp_path / "t.gsd", frames, L=L, precision="double")
    with hoomd.open(tmp_path / "t.gsd", "r") as traj:
        for f, ref in zip(traj, frames, strict=True):
            box = freud.box.Box.from_box(f.configuration.box, dimensions=2)
            assert box.is2D and box.xy == pytest.approx(ref["offset"] / L)
            points = f.particles.position
            nl = freud.locality.AABBQuery(box, points).query(
                points, dict(r_max=1.5, exclude_ii=True)).toNeighborList()
            pairs = {(min(a, b), max(a, b)) for a, b in nl[:]}
            d = le_distances(ref["positions"], L, ref["offset"])
            i, j = np.triu_indices(len(points), 1)
            assert pairs == {(a, b) for a, b in zip(i[d < 1.5], j[d < 1.5], strict=True)}


def test_trajectory_records_every_k_steps(sim, tmp_path):
    with Trajectory(tmp_path / "run.gsd", L=L) as traj:
        assert traj.run(sim, 250, every=100) == 3  # steps 0, 100, 200 (250 is not a multiple)
        traj.append(sim)
    back = read_gsd(tmp_path / "run.gsd")
    assert [b["step"] for b in back] == [0, 100, 200, 250]
    np.testing.assert_allclose(back[-1]["offset"], sim.offset)


def test_append_mode_and_errors(sim, tmp_path):
    frames = snapshots(sim, 2, 10)
    write_gsd(tmp_path / "t.gsd", frames, L=L, mode="wb")
    write_gsd(tmp_path / "t.gsd", frames[:1], L=L, mode="a")
    assert len(read_gsd(tmp_path / "t.gsd")) == 3
    with pytest.raises(gs.ParameterError, match=r"^mode = 'r' is not one of"):
        write_gsd(tmp_path / "u.gsd", frames, L=L, mode="r")
    bad = dict(frames[0], positions=np.zeros((3, 3)))
    with pytest.raises(gs.ParameterError, match=r"^positions must have shape \(n, 2\), got "
                                                r"\(3, 3\)"):
        write_gsd(tmp_path / "u.gsd", [bad], L=L)
    with pytest.raises(gs.ParameterError, match=r"^offset = 12.0 is out of range: 0 <= offset "
                                                r"< L = 12.0"):
        write_gsd(tmp_path / "u.gsd", [dict(frames[0], offset=L)], L=L)
    with pytest.raises(gs.ParameterError, match="^a frame needs 'step'"):
        write_gsd(tmp_path / "u.gsd", [{k: v for k, v in frames[0].items() if k != "step"}], L=L)
    assert not (tmp_path / "u.gsd").exists()


def _with(name, bad):
    """A frame with its ``name`` made ``bad(frame)``."""
    return lambda f: dict(f, **{name: bad(f)})


def _nan_at(a, i, j):
    a = np.array(a, dtype=float)
    a[i, j] = np.nan
    return a


@pytest.mark.parametrize("change, words", [
    (_with("positions", lambda f: _nan_at(f["positions"], 2, 1)),
     r"^positions\[2, 1\] = nan is out of range: each a finite number \(disk centres"),
    (_with("positions", lambda f: f["positions"][:, :1]),
     r"^positions must have shape \(n, 2\), got \(\d+, 1\)"),
    (_with("positions", lambda f: [[True, 0.5]] * len(f["positions"])),
     r"^positions must be an array of real numbers \(each a finite number\)"),
    (_with("positions", lambda f: [["1", "2"]] * len(f["positions"])),
     r"^positions must be an array of real numbers"),
    (_with("velocities", lambda f: _nan_at(f["velocities"], 0, 0)),
     r"^velocities\[0, 0\] = nan is out of range: each a finite number \(lab-frame disk "
     r"velocities"),
    (_with("velocities", lambda f: f["velocities"][:-1]),
     r"^velocities must have shape \(\d+, 2\), got \(\d+, 2\) \(lab-frame disk velocities, one "
     r"per position\)"),
    (_with("velocities", lambda f: [[0.0, "x"]] * len(f["velocities"])),
     r"^velocities must be an array of real numbers"),
    (_with("diameters", lambda f: -np.ones(len(f["positions"]))),
     r"^diameters\[0\] = -1.0 is out of range: each a finite number, 0 < x \(disk diameters, "
     r"in d\)"),
    (_with("diameters", lambda f: np.zeros(len(f["positions"]))),
     r"^diameters\[0\] = 0.0 is out of range"),
    (_with("diameters", lambda f: [True] * len(f["positions"])),
     r"^diameters must be an array of real numbers"),
    (_with("diameters", lambda f: np.ones(len(f["positions"]) + 1)),
     r"^diameters must have shape \(\d+,\), got \(\d+,\)"),
    (_with("offset", lambda f: "0"), r"^offset = '0' must be a number, 0 <= offset"),
    (_with("offset", lambda f: -1.0), r"^offset = -1.0 is out of range"),
    (_with("step", lambda f: 1.5), r"^step = 1.5 must be an integer, 0 <= step"),
    (_with("step", lambda f: -1), r"^step = -1 is out of range"),
])
def test_write_gsd_refuses_a_bad_frame_before_touching_the_file(sim, tmp_path, change, words):
    first, second = snapshots(sim, 2, 10)
    write_gsd(tmp_path / "old.gsd", [first], L=L)
    before = (tmp_path / "old.gsd").read_bytes()
    for mode in ("w", "a"):
        with pytest.raises(gs.ParameterError, match=words):  # the second frame the bad one
            write_gsd(tmp_path / "old.gsd", [first, change(second)], L=L, mode=mode)
        assert (tmp_path / "old.gsd").read_bytes() == before
    with pytest.raises(gs.ParameterError, match=words):
        write_gsd(tmp_path / "new.gsd", iter([first, change(second)]), L=L)
    assert not (tmp_path / "new.gsd").exists()


@pytest.mark.parametrize("kw, words", [
    (dict(L=10**400), r"^L = 1\S+ is out of range: a finite number, 0 < L \(give the side"),
    (dict(L="12"), r"^L = '12' must be a number"),
    (dict(L=True), r"^L = True must be a number"),
    (dict(L=None), r"^L = None must be a number, 0 < L \(give the side of the cell"),
    (dict(L=float("nan")), r"^L = nan is out of range"),
    (dict(L=L, shear_rate=10**400), r"^shear_rate = 1\S+ is out of range"),
    (dict(L=L, shear_rate="1"), r"^shear_rate = '1' must be a number"),
    (dict(L=L, shear_rate=-1.0), r"^shear_rate = -1.0 is out of range"),
    (dict(L=L, mode=["w"]), r"^mode = \['w'\] is not one of"),
    (dict(L=L, precision=32), r"^precision = 32 is not one of"),
])
def test_write_gsd_names_a_bad_number(sim, tmp_path, kw, words):
    frames = snapshots(sim, 1, 10)
    with pytest.raises(gs.ParameterError, match=words):
        write_gsd(tmp_path / "t.gsd", frames, **kw)
    assert not (tmp_path / "t.gsd").exists()


def test_trajectory_and_truncate_name_a_bad_number(sim, tmp_path):
    for kw, words in ((dict(L=10**400), r"^L = 1\S+ is out of range"),
                      (dict(L="12"), r"^L = '12' must be a number"),
                      (dict(L=L, shear_rate=True), r"^shear_rate = True must be a number")):
        with pytest.raises(gs.ParameterError, match=words):
            Trajectory(tmp_path / "t.gsd", **kw)
    with Trajectory(tmp_path / "t.gsd", L=L) as traj:
        for kw, words in ((dict(steps="10", every=1), r"^steps = '10' must be an integer"),
                          (dict(steps=-1, every=1), r"^steps = -1 is out of range: 0 <= steps"),
                          (dict(steps=10, every=0), r"^every = 0 is out of range: 1 <= every"),
                          (dict(steps=10, every=2.5), r"^every = 2.5 must be an integer")):
            with pytest.raises(gs.ParameterError, match=words):
                traj.run(sim, **kw)
        assert traj.frames == 0
    for frames, words in (("1", r"^frames = '1' must be an integer"),
                          (-1, r"^frames = -1 is out of range: 0 <= frames")):
        with pytest.raises(gs.ParameterError, match=words):
            truncate_gsd(tmp_path / "t.gsd", frames)


@pytest.mark.parametrize("bad", [None, 3, b"t.gsd"])
def test_a_path_that_is_not_one_is_named(sim, bad):
    frames = snapshots(sim, 1, 10)
    for call in (lambda: write_gsd(bad, frames, L=L), lambda: read_gsd(bad),
                 lambda: Trajectory(bad, L=L), lambda: truncate_gsd(bad, 1)):
        with pytest.raises(gs.ParameterError, match=r"^path = .* must be a path \(str or "
                                                    r"os.PathLike\)"):
            call()
