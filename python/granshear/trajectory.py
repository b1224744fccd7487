"""Snapshots as GSD trajectories (the hoomd schema), which OVITO, freud and hoomd read.

The sliding cell as a triclinic box
-----------------------------------
A disk at r = (x, y) in the cell [0, L)^2 and its Lees-Edwards images (SPEC section 2) are the
points r + n a1 + m a2 of the lattice a1 = (L, 0), a2 = (D, L), D the offset. That is hoomd's
(and freud's) triclinic box ``[Lx, Ly, Lz, xy, xz, yz] = [L, L, 0, D / L, 0, 0]``, whose
parallelogram is centred on the origin: y' in [-L/2, L/2) and x' - xy y' in [-L/2, L/2).
Lz = 0 is how hoomd (v3 and later) and freud mark a 2-D box; with Lz = 1 freud warns that the
z dimension has no effect.

Each disk is written at the *same* point of the lattice, moved by whole multiples of a1 (a plain
periodic copy, with the same velocity) into that parallelogram::

    y' = y - L/2,    x' = xy y' + wrap(x - L/2 - xy y'),    wrap(a) = a - L round(a / L).

The tempting ``x' = x - L/2 - xy (y - L/2)`` would instead shear the configuration by the tilt
(it is not a lattice translation). Positions are (J, 3) with z = 0, velocities (J, 3) lab-frame
(mean shear included), diameters in d (1 for equal disks), ``configuration.dimensions = 2``.
The schema stores the box in float32; the frame's log holds the exact ``granshear/offset`` (and
``granshear/time``, ``granshear/shear_rate``).

Three ways to a file: ``simulate(..., trajectory="run.gsd", trajectory_every=0.05)`` writes
frames as the run goes (any strategy; :mod:`granshear.measure.trajectory`);
``Result.snapshots.to_gsd(path)`` or ``write_gsd(path, result.snapshots)`` writes the snapshots
measured at zero offset; `Trajectory` records a ``_core.Simulation`` stepped by hand.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from .checks import array_option, int_option, path_option, real_option
from .errors import ParameterError

__all__ = ["write_gsd", "read_gsd", "Trajectory", "frame_of", "cell_to_box", "box_to_cell",
           "truncate_gsd"]

_MODES = {"w": "w", "wb": "w", "x": "x", "xb": "x", "a": "a", "ab": "a"}


def _gsd():
    try:
        import gsd.hoomd
    except ImportError as err:  # pragma: no cover - depends on the environment
        raise ImportError('GSD trajectories need the gsd package: pip install "granshear[gsd]"'
                          ) from err
    return gsd.hoomd


def _field(frame: Any, name: str, default: Any = None) -> Any:
    if isinstance(frame, Mapping):
        value = frame.get(name, default)
    else:
        value = getattr(frame, name, default)
    if value is None and default is None:
        raise ParameterError(f"a frame needs {name!r}")
    return value


def frame_of(sim: Any) -> dict[str, Any]:
    """The present state of a ``_core.Simulation`` as a frame of `write_gsd`."""
    sizes = sim.diameters()  # empty for equal disks
    return dict(positions=sim.positions(), velocities=sim.velocities(), offset=sim.offset,
                step=sim.steps, time=sim.time, diameters=sizes if len(sizes) else None)


def cell_to_box(positions: np.ndarray, L: float, offset: float) -> np.ndarray:
    """Cell coordinates in [0, L)^2 to the centred triclinic box of tilt D / L, (J, 3)."""
    xy = offset / L
    yb = positions[:, 1] - 0.5 * L
    a = positions[:, 0] - 0.5 * L - xy * yb
    out = np.zeros((len(positions), 3))
    out[:, 0] = xy * yb + a - L * np.round(a / L)
    out[:, 1] = yb
    return out


def box_to_cell(points: np.ndarray, velocities: np.ndarray, L: float,
                offset: float, shear_rate: float) -> tuple[np.ndarray, np.ndarray]:
    """The inverse of `cell_to_box`: positions in [0, L)^2 and their lab-frame velocities (a
    point that rounding put on the top edge re-enters at the bottom, SPEC section 2)."""
    x = np.asarray(points[:, 0], dtype=np.float64) + 0.5 * L
    y = np.asarray(points[:, 1], dtype=np.float64) + 0.5 * L
    u = np.asarray(velocities[:, 0], dtype=np.float64).copy()
    top = y >= L
    y[top] -= L
    x[top] -= offset
    u[top] -= shear_rate * L
    x %= L
    x[x >= L] = 0.0
    vel = np.column_stack([u, np.asarray(velocities[:, 1], dtype=np.float64)])
    return np.column_stack([x, y]), vel


def _open(path: str | os.PathLike, mode: str, precision: str):
    if not isinstance(mode, str) or mode not in _MODES:
        raise ParameterError(f"mode = {mode!r} is not one of {sorted(_MODES)}")
    if precision not in ("single", "double"):
        raise ParameterError(f"precision = {precision!r} is not one of 'single', 'double'")
    # Only a recent gsd takes `precision`; single is every version's default.
    extra = {"precision": precision} if precision == "double" else {}
    return _gsd().open(path_option("path", path), _MODES[mode], **extra)


def _side(L: Any) -> float:
    return real_option("L", L, 0.0, lo_open=True, why=" (give the side of the cell, in d)")


def _shear_rate(shear_rate: Any) -> float:
    return real_option("shear_rate", shear_rate, 0.0, why=" (gamma)")


def _checked(frame: Any, L: float) -> dict[str, Any]:
    """A frame's arrays and numbers, checked: a ParameterError naming the first bad one."""
    pos = array_option("positions", _field(frame, "positions"), shape=(None, 2),
                       why=" (disk centres, in d)")
    n = len(pos)
    vel = array_option("velocities", _field(frame, "velocities"), shape=(n, 2),
                       why=" (lab-frame disk velocities, one per position)")
    offset = real_option("offset", _field(frame, "offset"), 0.0,
                         why=" (the Lees-Edwards offset D, in d)")
    if not offset < L:
        raise ParameterError(f"offset = {offset} is out of range: 0 <= offset < L = {L}")
    sizes = (frame.get("diameters") if isinstance(frame, Mapping)
             else getattr(frame, "diameters", None))
    if sizes is not None:
        sizes = array_option("diameters", sizes, shape=(n,), lo=0.0, lo_open=True,
                             why=" (disk diameters, in d)")
    return dict(positions=pos, velocities=vel, offset=offset, diameters=sizes,
                step=int_option("step", _field(frame, "step"), 0, why=" (the frame's step)"),
                time=float(_field(frame, "time", np.nan)))


def _frame(frame: Any, L: float, shear_rate: float):
    """A frame as gsd writes it, checked first."""
    return _gsd_frame(_checked(frame, L), L, shear_rate)


def _gsd_frame(c: dict[str, Any], L: float, shear_rate: float):
    """A frame that `_checked` returned, as gsd writes it."""
    hoomd = _gsd()
    pos, offset, n = c["positions"], c["offset"], len(c["positions"])
    f = hoomd.Frame()
    f.configuration.step = c["step"]
    f.configuration.dimensions = 2
    f.configuration.box = [L, L, 0.0, offset / L, 0.0, 0.0]
    f.particles.N = n
    f.particles.types = ["disk"]
    f.particles.typeid = np.zeros(n, dtype=np.uint32)
    sizes = c["diameters"]
    f.particles.diameter = np.asarray(np.ones(n) if sizes is None else sizes, dtype=np.float32)
    f.particles.position = cell_to_box(pos, L, offset)
    v3 = np.zeros((n, 3))
    v3[:, :2] = c["velocities"]
    f.particles.velocity = v3
    f.log["granshear/offset"] = np.array([offset])
    f.log["granshear/time"] = np.array([c["time"]])
    f.log["granshear/shear_rate"] = np.array([float(shear_rate)])
    return f


def write_gsd(path: str | os.PathLike, frames: Iterable[Any], *, L: float | None = None,
              shear_rate: float | None = None, mode: str = "w",
              precision: str = "single") -> int:
    """Write snapshots of the sliding cell as 2-D GSD frames.

    Parameters
    ----------
    path : str or path-like
        The ``.gsd`` file.
    frames : iterable
        A run's ``Result.snapshots``, or dicts (or objects with these attributes):
        ``positions`` (J, 2) in [0, L)^2, ``velocities`` (J, 2) lab-frame, ``offset`` D in
        [0, L), ``step``; optionally ``time`` and ``diameters`` (J,) in d. All are checked
        (a ParameterError naming the first bad array) before the file is opened.
    L : float, optional
        Side of the cell, in d; by default that of ``frames`` (``Result.snapshots`` knows it).
    shear_rate : float, optional
        gamma, logged so that `read_gsd` can restore a disk that float32 rounding put on the top
        edge; by default that of ``frames`` (``Result.snapshots``), or 1.
    mode : {"w", "x", "a"}
        Overwrite, create exclusively, or append (``"wb"``, ``"xb"``, ``"ab"`` are accepted too).
    precision : {"single", "double"}
        Floats of the written arrays: the hoomd schema's float32 (what every reader expects), or
        float64 for an exact round trip (needs a gsd whose ``hoomd.open`` takes
        ``precision``, such as gsd 5; not every reader, OVITO included, takes float64 yet).

    Returns
    -------
    int
        Number of frames written.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import granshear as gs
    >>> sim = gs._core.Simulation(gs.Scene(nu=0.3, e=0.5, L=10.0, seed=1).core_scene())
    >>> sim.run_steps(100)
    >>> frame = dict(positions=sim.positions(), velocities=sim.velocities(),
    ...              offset=sim.offset, step=sim.steps, time=sim.time)
    >>> write_gsd(pathlib.Path(tempfile.mkdtemp()) / "one.gsd", [frame], L=10.0)
    1
    """
    if L is None:
        L = getattr(frames, "L", None)
    L = _side(L)
    if shear_rate is None:
        shear_rate = getattr(frames, "shear_rate", 1.0)
    shear_rate = _shear_rate(shear_rate)
    checked = [_checked(frame, L) for frame in frames]  # all, before the file is touched
    with _open(path, mode, precision) as traj:
        for c in checked:
            traj.append(_gsd_frame(c, L, shear_rate))
    return len(checked)


def read_gsd(path: str | os.PathLike) -> list[dict[str, Any]]:
    """Read a GSD file written by `write_gsd` (or by hoomd with a 2-D triclinic box).

    Returns
    -------
    list of dict
        One per frame: ``step``, ``L``, ``offset`` (D = xy L, or the exact logged value),
        ``time`` (NaN when not logged), ``positions`` (J, 2) in [0, L)^2 and ``velocities``
        (J, 2), both float64, ``diameters`` (J,), ``box`` (the six GSD box numbers).
    """
    out = []
    with _gsd().open(path_option("path", path), "r") as traj:
        for f in traj:
            box = np.asarray(f.configuration.box, dtype=np.float64)
            L = float(box[0])
            offset = float(f.log.get("granshear/offset", [box[3] * L])[0])
            gamma = float(f.log.get("granshear/shear_rate", [0.0])[0])
            vel = f.particles.velocity
            if vel is None:
                vel = np.zeros((f.particles.N, 3))
            pos, vel = box_to_cell(f.particles.position, vel, L, offset, gamma)
            sizes = f.particles.diameter
            out.append(dict(step=int(f.configuration.step), L=L, offset=offset,
                            time=float(f.log.get("granshear/time", [np.nan])[0]),
                            positions=pos, velocities=vel, box=box,
                            diameters=np.asarray(sizes if sizes is not None
                                                 else np.ones(len(pos)), dtype=np.float64)))
    return out


class Trajectory:
    """Record snapshots of a stepwise ``granshear._core.Simulation`` into a GSD file.

    Parameters
    ----------
    path : str or path-like
        The ``.gsd`` file, kept open until `close` (or the end of a ``with`` block).
    L : float
        Side of the simulation's cell, in d.
    shear_rate : float
        Its shear rate gamma.
    mode, precision : str
        As for `write_gsd`.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import granshear as gs
    >>> sim = gs._core.Simulation(gs.Scene(nu=0.3, e=0.5, L=10.0, seed=1).core_scene())
    >>> with Trajectory(pathlib.Path(tempfile.mkdtemp()) / "run.gsd", L=10.0) as traj:
    ...     traj.run(sim, 1000, every=100)  # frames at steps 0, 100, ..., 1000
    11
    """

    def __init__(self, path: str | os.PathLike, *, L: float,
                 shear_rate: float = 1.0, mode: str = "w", precision: str = "single") -> None:
        self.L = _side(L)
        self.shear_rate = _shear_rate(shear_rate)
        self.frames = 0
        self._file = _open(path, mode, precision)

    def append(self, sim: Any) -> None:
        """Write the simulation's present state as one frame."""
        self._file.append(_frame(frame_of(sim), self.L, self.shear_rate))
        self.frames += 1

    def run(self, sim: Any, steps: int, *, every: int) -> int:
        """Take `steps` steps, writing a frame now and after every `every` steps; returns the
        number of frames written by this call."""
        steps = int_option("steps", steps, 0)
        every = int_option("every", every, 1)
        before = self.frames
        self.append(sim)
        done = 0
        while done < steps:
            n = min(every, steps - done)
            sim.run_steps(n)
            done += n
            if n == every:
                self.append(sim)
        return self.frames - before

    def close(self) -> None:
        self._file.close()

    def __enter__(self) -> Trajectory:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def truncate_gsd(path: str | os.PathLike, frames: int) -> None:
    """Keep only the first ``frames`` frames of a GSD file (rewritten whole, then renamed over
    it): a run resumed from a checkpoint drops the frames written after that checkpoint."""
    import tempfile

    path = path_option("path", path)
    frames = int_option("frames", frames, 0)
    hoomd = _gsd()
    fd, tmp = tempfile.mkstemp(prefix=os.path.basename(path) + ".", suffix=".tmp",
                               dir=os.path.dirname(path) or ".")
    os.close(fd)
    try:
        with hoomd.open(path, "r") as old, hoomd.open(tmp, "w") as new:
            for i in range(min(frames, len(old))):
                new.append(old[i])
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
