"""A trajectory of the run: frames written to a GSD file as the run goes
(``simulate(..., trajectory="run.gsd", trajectory_every=0.05)``), any strategy.

A frame is written at a step (event) at or after every multiple of ``every`` units of strain
gamma t, with the exact time and sliding offset of that step, so the box tilt of every frame is
the offset the disks were at (:mod:`granshear.trajectory`). The runner asks before each advance
of the core how far it may go: the steps to the next multiple at the rate of the last advance,
so the core stops at the first step past each multiple when its step is fixed (the overlap
method between retunes, soft disks) and within a few events of it for the event-driven method.
Stopping the core more often never changes the flow. The file stays open for the run; its
frames are put on disk at least once a second and before every checkpoint, so a run that dies
loses at most its last second of frames, and a run resumed from a checkpoint has every frame up
to it (it drops those written after it, so the file holds each frame once).
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from typing import Any, ClassVar

from ..checkpoint import check_writable
from ..checks import path_option, real_option
from ..errors import CheckpointError, ParameterError
from .base import Measurement, RunView

__all__ = ["TrajectoryMeasure", "TrajectoryFile", "FLUSH_EVERY"]

#: Seconds of wall time between two flushes of the file to disk (also flushed at checkpoints).
FLUSH_EVERY = 1.0
#: The least strain between two frames.
MIN_EVERY = 1e-12
#: What ``trajectory`` is, for its errors.
GSD_HINT = " (the GSD file to write, simulate(..., trajectory='run.gsd'))"


def check_every(every: Any) -> float:
    """``trajectory_every``, checked (its lower bound keeps strain / every finite, whose floor
    ``before_steps`` takes)."""
    return real_option("trajectory_every", every, MIN_EVERY, why=" (in units of strain, gamma t)")


@dataclass(frozen=True)
class TrajectoryFile:
    """The trajectory a run wrote: its ``path``, the ``frames`` in it and their spacing
    ``every`` in units of strain."""

    path: str
    frames: int
    every: float

    def read(self) -> list[dict[str, Any]]:
        """The frames (:func:`granshear.trajectory.read_gsd`)."""
        from ..trajectory import read_gsd

        return read_gsd(self.path)


@dataclass(frozen=True)
class TrajectoryMeasure(Measurement):
    """Frames to the GSD file ``path`` every ``every`` units of strain (gamma t), a finite
    number >= 1e-12; both are checked against the scene, before the run, and named as
    ``simulate``'s ``trajectory`` and ``trajectory_every``."""

    path: str | None = None
    every: float = 0.1
    name: ClassVar[str] = "trajectory"
    watches_steps: ClassVar[bool] = True

    def check(self, scene) -> None:
        path = self._path()
        if not path:
            raise ParameterError(f"trajectory = {self.path!r}: an empty path{GSD_HINT}")
        check_writable("trajectory", path)
        check_every(self.every)
        from ..trajectory import _gsd

        _gsd()  # the gsd package, before anything is computed

    def _path(self) -> str:
        """``path`` as a str (a ParameterError for None, which ``check`` refuses first)."""
        return path_option("trajectory", self.path, why=GSD_HINT)

    def new_state(self) -> dict[str, Any]:
        # Frames written so far, the time of the next one, and the (time, steps) of the last
        # call (in the checkpointed state, so that a resumed run bounds its steps as the
        # uninterrupted one did and writes its frames at the same steps).
        return {"frames": 0, "next": 0.0, "last": None}

    def before_steps(self, state: dict[str, Any], run: RunView) -> int:
        sim, gamma = run.sim, run.scene.gamma
        if sim.time >= state["next"]:
            self._write(state, run)
            # The next multiple of `every` after now (a step may pass several).
            k = math.floor(sim.time * gamma / self.every) + 1
            state["next"] = k * self.every / gamma
        if sim.time <= 0.0 or sim.steps == 0:
            return 1
        # Steps per unit time of the last advance (exact for a fixed step) if it took a few,
        # at most twice the run's mean (a step that lands on a zero of the offset may be short).
        rate = sim.steps / sim.time
        last = state.get("last")
        state["last"] = [sim.time, sim.steps]
        if last is not None and sim.steps - last[1] >= 3 and sim.time > last[0]:
            rate = min((sim.steps - last[1]) / (sim.time - last[0]), 2.0 * rate)
        return max(1, math.floor((state["next"] - sim.time) * rate))

    def _write(self, state: dict[str, Any], run: RunView) -> None:
        from ..trajectory import _frame, _open, frame_of, truncate_gsd

        traj = self.__dict__.get("_file")
        if traj is None:  # the first frame of this process: a new file, or one to go on with
            path = self._path()
            frames = state["frames"]
            if frames == 0:
                traj = _open(path, "w", "single")
            else:
                traj = _whole(path, frames)
                if len(traj) > frames:  # frames written after the checkpoint resumed from
                    traj.close()
                    truncate_gsd(path, frames)
                    traj = _open(path, "a", "single")
            object.__setattr__(self, "_file", traj)  # not a field: the options stay as given
            object.__setattr__(self, "_flushed", time.monotonic())
        traj.append(_frame(frame_of(run.sim), run.scene._L, run.scene.gamma))
        state["frames"] += 1
        if time.monotonic() - self.__dict__["_flushed"] >= FLUSH_EVERY:
            self.before_checkpoint(state)

    def before_checkpoint(self, state: dict[str, Any]) -> None:
        traj = self.__dict__.get("_file")
        if traj is not None:
            traj.flush()
            object.__setattr__(self, "_flushed", time.monotonic())

    def result(self, state: dict[str, Any], run: RunView) -> dict[str, Any]:
        traj = self.__dict__.pop("_file", None)
        if traj is None and state["frames"]:  # a finished run read back: is its file there?
            traj = _whole(self._path(), state["frames"])
        if traj is not None:
            traj.close()
        return {self.name: TrajectoryFile(path=self._path(), frames=state["frames"],
                                          every=float(self.every))}


def _whole(path: str, frames: int) -> Any:
    """The trajectory file at ``path`` opened to go on with, holding at least the ``frames``
    the run had written at its checkpoint; else a CheckpointError."""
    from ..trajectory import _open

    traj = _open(path, "a", "single") if os.path.exists(path) else None
    if traj is None or len(traj) < frames:
        what = "is gone" if traj is None else f"holds {len(traj)} frames"
        if traj is not None:
            traj.close()
        raise CheckpointError(
            f"{path}: the trajectory this run writes {what}, the run had written {frames} at "
            "the checkpoint: put the whole file back to resume, or start the run again")
    return traj
