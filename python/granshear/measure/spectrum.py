"""The concentration spectrum of the measured period (SPEC section 6), summed in the core."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ..spectrum import DEFAULT_CELL_WIDTH, spectrum_from_sums
from .base import Measurement, RunView

__all__ = ["SpectrumMeasure", "fft_friendly"]


@dataclass(frozen=True)
class SpectrumMeasure(Measurement):
    """The time-averaged power spectrum of the filtered concentration field (SPEC section 6),
    from snapshots at every instant the sliding offset is zero (once per unit of strain).

    Parameters
    ----------
    grid : int, optional
        N, cells per side (N >= 8); default the number with no prime factor above 5 nearest
        to ``L / a``, a = 0.92/sqrt(2), for fast FFTs (cells within 4% of a from N = 100 on,
        1.5% from N = 1000 on): the paper's 32, 64, 128, 256 for its cells, 3072 for
        L = 2000 (not 3075 = 3 x 5^2 x 41).
    filter_half_width : int
        M, half-width of the sinc filter stencil in cells (default 5, M < N/2).
    ic : float
        Filter parameter (default 1): the cut-off is 1/(4 ic a) in 1/d.
    exact : bool
        Deposit each disk's true overlap area with the cells (slower) instead of its whole
        area in the cell of its centre.
    """

    grid: int | None = None
    filter_half_width: int = 5
    ic: float = 1.0
    exact: bool = False
    name: ClassVar[str] = "spectrum"

    def resolved_grid(self, L: float) -> int:
        if self.grid is not None:
            return self.grid
        return fft_friendly(max(8, round(L / DEFAULT_CELL_WIDTH)))

    def core_keywords(self, scene: Any) -> dict[str, Any]:
        return dict(spectrum_grid=self.resolved_grid(scene.L),
                    filter_half_width=self.filter_half_width, ic=self.ic, exact_field=self.exact)

    def new_state(self) -> dict[str, Any]:
        # The last finished period's sums: (power_sum, sigma2, count); the power sum is an
        # array in memory (a 2000 d cell's is 9 million values) and nested lists in a checkpoint.
        return {"sums": None}

    def on_period_end(self, state: dict[str, Any], run: RunView) -> None:
        spec = run.sim.take_spectrum()
        if spec is not None:
            state["sums"] = [spec[0], spec[1], spec[2]]

    def result(self, state: dict[str, Any], run: RunView) -> dict[str, Any]:
        sums = state["sums"]
        if sums is None or sums[2] == 0:
            return {}
        return {self.name: spectrum_from_sums(np.asarray(sums[0]), sums[1], sums[2],
                                              run.scene.L)}


def fft_friendly(n: int) -> int:
    """The number nearest to ``n`` (the larger on a tie) with no prime factor above 5."""

    def smooth(m: int) -> bool:
        for p in (2, 3, 5):
            while m % p == 0:
                m //= p
        return m == 1

    for step in range(n):
        for m in (n + step, n - step):
            if m >= 1 and smooth(m):
                return m
    return n
