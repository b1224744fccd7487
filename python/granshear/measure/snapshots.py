"""Snapshots: positions and velocities at zero offset."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .base import ZeroOffsetMeasurement, frozen


@dataclass(frozen=True)
class Snapshots:
    """Frames at zero offset: ``times`` (n,), ``positions`` and ``velocities`` (n, J, 2)."""

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray


@dataclass(frozen=True)
class SnapshotsMeasure(ZeroOffsetMeasurement):
    """Positions and lab-frame velocities every ``every`` units of strain (at D = 0), at most
    ``max_frames`` per period."""

    every: int = 1
    max_frames: int = 1000
    name: ClassVar[str] = "snapshots"

    def new_accumulator(self) -> dict:
        return {"count": 0, "times": [], "positions": [], "velocities": []}

    def sample(self, st: dict, pos, vel, time, L, gamma) -> None:
        st["count"] += 1
        if (st["count"] - 1) % self.every == 0 and len(st["times"]) < self.max_frames:
            st["times"].append(time)
            st["positions"].append(pos)
            st["velocities"].append(vel)

    def summarize(self, st: dict, *, L: float = 0.0, **_: Any) -> Snapshots:
        return Snapshots(times=frozen(st["times"]), positions=frozen(st["positions"]),
                         velocities=frozen(st["velocities"]))
