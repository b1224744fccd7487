"""The concentration spectrum of the measured period (SPEC section 6), summed in the core."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .. import _core
from ..checks import int_option, real_option
from ..errors import ParameterError
from ..spectrum import DEFAULT_CELL_WIDTH, spectrum_from_sums
from .base import Measurement, RunView

__all__ = ["SpectrumMeasure", "fft_friendly"]

#: The core's bounds on the grid, cells per side.
MIN_GRID, MAX_GRID = _core.SPECTRUM_GRID_RANGE
#: The range of ic; a far smaller one overflows the filter's taps to NaN (1e-308 does).
IC_RANGE = (1e-6, 1e6)


@dataclass(frozen=True)
class SpectrumMeasure(Measurement):
    """The time-averaged power spectrum of the filtered concentration field (SPEC section 6),
    from snapshots at every instant the sliding offset is zero (once per unit of strain).

    Parameters
    ----------
    grid : int, optional
        N, cells per side, 8 <= N <= 4096; default the number with no prime factor above 5
        nearest to ``L / a``, a = 0.92/sqrt(2), for fast FFTs (cells within 4% of a from
        N = 100 on, 1.5% from N = 1000 on): the paper's 32, 64, 128, 256 for its cells, 3072
        for L = 2000 (not 3075 = 3 x 5^2 x 41). From L = 2737.14 on the default is past 4096:
        give a grid.
    filter_half_width : int
        M, half-width of the sinc filter stencil in cells (default 5, 0 <= M < N/2).
    ic : float
        Filter parameter (default 1, 1e-6 <= ic <= 1e6): the cut-off is 1/(4 ic a) in 1/d.
    exact : bool
        Deposit each disk's true overlap area with the cells (slower) instead of its whole
        area in the cell of its centre.
    """

    grid: int | None = None
    filter_half_width: int = 5
    ic: float = 1.0
    exact: bool = False
    name: ClassVar[str] = "spectrum"

    def __post_init__(self) -> None:
        if self.grid is not None:
            object.__setattr__(self, "grid", int_option("grid", self.grid, MIN_GRID, MAX_GRID,
                                                        " cells per side"))
        n = self.grid if self.grid is not None else MAX_GRID  # the scene's grid: in check
        object.__setattr__(self, "filter_half_width", int_option(
            "filter_half_width", self.filter_half_width, 0, (n - 1) // 2,
            f" cells (less than half the grid, N {'=' if self.grid else '<='} {n})"))
        object.__setattr__(self, "ic", real_option("ic", self.ic, *IC_RANGE))
        if not isinstance(self.exact, (bool, np.bool_)):
            raise ParameterError(f"exact = {self.exact!r} must be True or False")
        object.__setattr__(self, "exact", bool(self.exact))

    def check(self, scene: Any) -> None:
        n = self.resolved_grid(scene.L)
        if n > MAX_GRID:
            raise ParameterError(f"grid: the default for L = {scene.L} is N = {n} cells per "
                                 f"side, above {MAX_GRID}: give SpectrumMeasure(grid=...), "
                                 f"{MIN_GRID} <= grid <= {MAX_GRID}")
        if 2 * self.filter_half_width >= n:
            raise ParameterError(
                f"filter_half_width = {self.filter_half_width} is out of range: less than half "
                f"the grid, M < N/2 = {n / 2} (the default grid for L = {scene.L}); give a "
                "smaller filter_half_width or a larger grid")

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
                                              run.scene._L)}


def fft_friendly(n: int) -> int:
    """The number nearest to ``n`` (the larger on a tie) with no prime factor above 5."""
    n = int_option("n", n, 1)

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
