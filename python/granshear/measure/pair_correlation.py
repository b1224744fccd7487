"""The pair correlation g(r, theta) at zero offset."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .._arrays import read_only
from ..checks import int_option, real_option
from ..errors import ParameterError
from .base import ZeroOffsetMeasurement

#: The most bins (radial times angular): the counts are kept, and checkpointed, as lists.
MAX_BINS = 10**6


@dataclass(frozen=True)
class PairCorrelation:
    """g(r, theta) of pair separations (theta folded into [0, 180) degrees, measured from the
    flow direction), its angular average g(r), and the bin centres."""

    r: np.ndarray
    theta_deg: np.ndarray
    g: np.ndarray
    g_r: np.ndarray
    n_samples: int


@dataclass(frozen=True)
class PairCorrelationMeasure(ZeroOffsetMeasurement):
    """g(r, theta) out to ``r_max`` (in d) in bins of ``dr`` and ``n_angles`` angles.

    Parameters
    ----------
    r_max : float
        The largest separation, in d: 0 < r_max < L/2 (checked against the scene).
    dr : float
        The radial bin width, in d: 0 < dr <= r_max; rounded so that a whole number of bins,
        round(r_max / dr), fills r_max.
    n_angles : int
        Angular bins over [0, 180) degrees: 1 <= n_angles, and at most 10^6 bins in all
        (round(r_max / dr) n_angles).
    """

    r_max: float = 5.0
    dr: float = 0.05
    n_angles: int = 36
    name: ClassVar[str] = "pair_correlation"

    def __post_init__(self) -> None:
        r_max = real_option("r_max", self.r_max, 0.0, lo_open=True,
                            why=", in d (and < L/2)")
        dr = real_option("dr", self.dr, 0.0, r_max, lo_open=True,
                         why=f" (r_max = {r_max!r} d: one bin at least)")
        n_angles = int_option("n_angles", self.n_angles, 1, MAX_BINS)
        radial = r_max / dr
        if radial > MAX_BINS or round(radial) * n_angles > MAX_BINS:
            raise ParameterError(
                f"r_max = {r_max!r}, dr = {dr!r}, n_angles = {n_angles}: round(r_max / dr) x "
                f"n_angles = {radial:.4g} x {n_angles} bins is too many: at most {MAX_BINS} (the "
                "counts are kept in checkpoints)")
        for field, value in (("r_max", r_max), ("dr", dr), ("n_angles", n_angles)):
            object.__setattr__(self, field, value)

    def _bins(self) -> tuple[np.ndarray, np.ndarray]:
        return (np.linspace(0.0, self.r_max, round(self.r_max / self.dr) + 1),
                np.linspace(0.0, math.pi, self.n_angles + 1))

    def new_accumulator(self) -> dict:
        r, t = self._bins()
        return {"n": 0, "n_disks": 0, "counts": np.zeros((len(r) - 1, len(t) - 1)).tolist()}

    def check(self, scene: Any) -> None:
        if not 0.0 < self.r_max < scene.L / 2:
            raise ParameterError(f"r_max = {self.r_max} is out of range: 0 < r_max < L/2 = "
                                 f"{scene.L / 2}")

    def sample(self, st: dict, pos, vel, time, L, gamma) -> None:
        from scipy.spatial import cKDTree

        tree = cKDTree(np.mod(pos, L), boxsize=L)
        pairs = tree.query_pairs(self.r_max, output_type="ndarray")
        d = pos[pairs[:, 0]] - pos[pairs[:, 1]]
        d -= L * np.round(d / L)
        r = np.hypot(d[:, 0], d[:, 1])
        theta = np.mod(np.arctan2(d[:, 1], d[:, 0]), math.pi)
        rb, tb = self._bins()
        h, _, _ = np.histogram2d(r, theta, bins=(rb, tb))
        st["counts"] = np.asarray(st["counts"]) + h
        st["n"] += 1
        st["n_disks"] = len(pos)

    def summarize(self, st: dict[str, Any], *, L: float, **_: Any) -> PairCorrelation | None:
        if st["n"] == 0:
            return None
        rb, tb = self._bins()
        j = st["n_disks"]
        # Ideal count of unordered pairs in a folded bin of area a: n_samples J (J-1) a / L^2.
        area = 0.5 * np.outer(rb[1:] ** 2 - rb[:-1] ** 2, np.diff(tb))
        g = np.array(st["counts"]) / (st["n"] * j * (j - 1) * area / L**2)
        return PairCorrelation(r=read_only(0.5 * (rb[1:] + rb[:-1])),
                               theta_deg=read_only(np.degrees(0.5 * (tb[1:] + tb[:-1]))),
                               g=read_only(g), g_r=read_only(g.mean(axis=1)), n_samples=st["n"])
