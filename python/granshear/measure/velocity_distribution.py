"""The distribution of the peculiar velocities at zero offset."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .._arrays import read_only
from ..checks import int_option, real_option
from .base import ZeroOffsetMeasurement

#: The most bins: the counts are kept, and checkpointed, as lists.
MAX_BINS = 10**6
#: The widest range, in rms.
MAX_X = 1000.0


def _peculiar(pos: np.ndarray, vel: np.ndarray, L: float, gamma: float) -> np.ndarray:
    c = vel.copy()
    c[:, 0] -= gamma * (pos[:, 1] - L / 2)
    return c


@dataclass(frozen=True)
class VelocityDistribution:
    """Distribution of the peculiar velocity components scaled by their rms in each sample:
    ``x`` (bin centres), ``p_x``, ``p_y`` (normalised densities), and the flatness
    <C^4>/<C^2>^2 of each component (3 for a Gaussian)."""

    x: np.ndarray
    p_x: np.ndarray
    p_y: np.ndarray
    flatness_x: float
    flatness_y: float
    n_samples: int


@dataclass(frozen=True)
class VelocityDistributionMeasure(ZeroOffsetMeasurement):
    """Histogram of C_x / rms and C_y / rms over [-x_max, x_max] in ``bins`` bins.

    Parameters
    ----------
    bins : int
        Bins over the range: 1 <= bins <= 10^6.
    x_max : float
        Half-width of the range, in rms: 1 <= x_max <= 1000. It holds the rms, so every sample
        has a disk in it (the mean of (C/rms)^2 is 1) and the densities are finite.
    """

    bins: int = 120
    x_max: float = 6.0
    name: ClassVar[str] = "velocity_distribution"

    def __post_init__(self) -> None:
        object.__setattr__(self, "bins", int_option("bins", self.bins, 1, MAX_BINS))
        object.__setattr__(self, "x_max", real_option(
            "x_max", self.x_max, 1.0, MAX_X,
            why=", in rms (the range must hold the rms, so every sample counts)"))

    def new_accumulator(self) -> dict:
        return {"n": 0, "hx": [0] * self.bins, "hy": [0] * self.bins, "m2": [0.0, 0.0],
                "m4": [0.0, 0.0]}

    def sample(self, st: dict, pos, vel, time, L, gamma) -> None:
        c = _peculiar(pos, vel, L, gamma)
        edges = np.linspace(-self.x_max, self.x_max, self.bins + 1)
        for k, key in ((0, "hx"), (1, "hy")):
            rms = math.sqrt(float(np.mean(c[:, k] ** 2))) or 1.0
            h, _ = np.histogram(c[:, k] / rms, bins=edges)
            st[key] = np.asarray(st[key]) + h
            st["m2"][k] += float(np.mean(c[:, k] ** 2))
            st["m4"][k] += float(np.mean(c[:, k] ** 4))
        st["n"] += 1

    def summarize(self, st: dict, *, L: float = 0.0, **_: Any) -> VelocityDistribution | None:
        if st["n"] == 0:
            return None
        edges = np.linspace(-self.x_max, self.x_max, self.bins + 1)
        width = edges[1] - edges[0]
        px, py = (np.array(st[k], dtype=float) for k in ("hx", "hy"))
        n = st["n"]
        flat = [(st["m4"][k] / n) / (st["m2"][k] / n) ** 2 for k in (0, 1)]
        return VelocityDistribution(
            x=read_only(0.5 * (edges[1:] + edges[:-1])), p_x=read_only(px / px.sum() / width),
            p_y=read_only(py / py.sum() / width), flatness_x=flat[0], flatness_y=flat[1],
            n_samples=n)
