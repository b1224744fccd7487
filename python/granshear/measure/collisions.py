"""Collision statistics: rate, impact speeds (histogrammed in the core), repeats."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .. import _core
from .._arrays import read_only
from .base import Measurement, RunView


@dataclass(frozen=True)
class CollisionStatistics:
    """Collision rate per disk (2 N / (J Theta), in gamma), mean impact speed g . k (gamma d),
    the share of repeat contacts, and the impact-speed density on log bins."""

    rate_per_disk: float
    mean_impact_speed: float
    repeat_fraction: float
    impact_speed: np.ndarray
    impact_density: np.ndarray


@dataclass(frozen=True)
class CollisionsMeasure(Measurement):
    """Collision statistics; the impact speeds of all detected contacts are histogrammed in
    the core (only when this is asked for)."""

    name: ClassVar[str] = "collisions"

    def core_keywords(self, scene: Any) -> dict[str, Any]:
        return {"measure_impacts": True}

    def new_state(self) -> dict[str, Any]:
        return {"impacts": None}

    def on_period_end(self, state: dict[str, Any], run: RunView) -> None:
        impacts = run.sim.take_impacts()
        if impacts is not None:
            lo, per_decade, under, counts, over = impacts
            state["impacts"] = [lo, per_decade, under, counts.tolist(), over]

    def result(self, state: dict[str, Any], run: RunView) -> dict[str, Any]:
        if state["impacts"] is None:
            return {}
        return {self.name: self.from_core(run.last_period, state["impacts"], run.sim.n_disks,
                                          run.scene.gamma)}

    def from_core(self, batches: Any, impacts: Any, n_disks: int, gamma: float
                  ) -> CollisionStatistics:
        b = sum(batches, _core.Batch())
        n, dur, first = b.collisions, b.duration, b.first_contacts
        lo, per_decade, _under, counts, _over = impacts
        k = np.arange(len(counts) + 1)
        edges = lo * 10.0 ** (k / per_decade)
        counts = np.asarray(counts, dtype=float)
        density = counts / max(counts.sum(), 1.0) / np.diff(edges)
        return CollisionStatistics(
            rate_per_disk=2.0 * n / (n_disks * dur) / gamma,
            mean_impact_speed=b.impact_speed / max(n, 1) / gamma,
            repeat_fraction=1.0 - first / max(n, 1),
            impact_speed=read_only(np.sqrt(edges[1:] * edges[:-1]) / gamma),
            impact_density=read_only(density * gamma))
