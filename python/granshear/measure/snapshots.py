"""Snapshots: positions and velocities at zero offset."""

from __future__ import annotations

import os
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from .._arrays import read_only
from ..checks import int_option
from .base import RunView, ZeroOffsetMeasurement


@dataclass(frozen=True)
class Snapshots:
    """Frames at zero offset: ``times`` (n,), ``positions`` and ``velocities`` (n, J, 2), the
    core's ``steps`` (n,) at each, in a cell of side ``L`` sheared at ``shear_rate``;
    ``diameters`` (J,) for disks of several sizes (None for equal disks).

    Iterating gives the frames as the dicts :func:`granshear.trajectory.write_gsd` takes (and
    :func:`granshear.plot.animation.animate` draws)."""

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    L: float = float("nan")
    shear_rate: float = 1.0
    steps: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    diameters: np.ndarray | None = field(default=None, repr=False)

    def __len__(self) -> int:
        return len(self.times)

    def __iter__(self) -> Iterator[dict[str, Any]]:
        steps = self.steps if len(self.steps) == len(self.times) else range(len(self.times))
        for t, pos, vel, step in zip(self.times, self.positions, self.velocities, steps,
                                     strict=True):
            yield dict(positions=pos, velocities=vel, offset=0.0, step=int(step),
                       time=float(t), diameters=self.diameters)

    def to_gsd(self, path: str | os.PathLike, **kwargs: Any) -> int:
        """Write the frames to a GSD file (:func:`granshear.trajectory.write_gsd`, whose
        keywords ``mode`` and ``precision`` pass through); returns the frames written."""
        from ..trajectory import write_gsd

        return write_gsd(path, self, **kwargs)


@dataclass(frozen=True)
class SnapshotsMeasure(ZeroOffsetMeasurement):
    """Positions and lab-frame velocities every ``every`` units of strain (at D = 0), at most
    ``max_frames`` per period.

    Parameters
    ----------
    every : int
        Keep one zero-offset instant (one per unit of strain) in ``every``: an integer >= 1.
    max_frames : int
        At most this many frames per period: an integer >= 1.
    """

    every: int = 1
    max_frames: int = 1000
    name: ClassVar[str] = "snapshots"

    def __post_init__(self) -> None:
        why = " (the zero-offset instants come once per unit of strain)"
        object.__setattr__(self, "every", int_option("every", self.every, 1, why=why))
        object.__setattr__(self, "max_frames", int_option("max_frames", self.max_frames, 1))

    def new_accumulator(self) -> dict:
        return {"count": 0, "times": [], "positions": [], "velocities": [], "steps": []}

    def sample(self, st: dict, pos, vel, time, L, gamma) -> None:
        st["count"] += 1
        if (st["count"] - 1) % self.every == 0 and len(st["times"]) < self.max_frames:
            st["times"].append(time)
            st["positions"].append(pos)
            st["velocities"].append(vel)

    def on_zero_offset(self, state: dict[str, Any], run: RunView) -> None:
        acc = state["open"]
        kept = len(acc["times"])
        super().on_zero_offset(state, run)
        if len(acc["times"]) > kept:
            acc.setdefault("steps", []).append(run.sim.steps)

    def summarize(self, st: dict, *, L: float = float("nan"), gamma: float = 1.0,
                  diameters: np.ndarray | None = None, **_: Any) -> Snapshots:
        return Snapshots(times=read_only(st["times"]), positions=read_only(st["positions"]),
                         velocities=read_only(st["velocities"]), L=float(L),
                         shear_rate=float(gamma),
                         steps=np.asarray(st.get("steps", []), dtype=np.int64),
                         diameters=diameters)

    def result(self, state: dict[str, Any], run: RunView) -> dict[str, Any]:
        acc = state["last"] if state["last"] is not None else self.new_accumulator()
        sizes = run.scene.diameters is not None
        return {self.name: self.summarize(
            acc, L=run.scene._L, gamma=run.scene.gamma,
            diameters=read_only(run.sim.diameters()) if sizes else None)}
