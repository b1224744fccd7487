"""Measurements a run can switch on. Stresses are always measured (they cost almost nothing);
everything else is built only when asked for, in ``simulate(..., measure=(...))``."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from .errors import ParameterError
from .observers import (
    CollisionsMeasure,
    PairCorrelationMeasure,
    ProfileMeasure,
    SnapshotsMeasure,
    VelocityDistributionMeasure,
)
from .spectrum import DEFAULT_CELL_WIDTH

__all__ = ["SpectrumMeasure", "parse_measure", "ZERO_OFFSET_OBSERVERS"]


@dataclass(frozen=True)
class SpectrumMeasure:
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

    def resolved_grid(self, L: float) -> int:
        if self.grid is not None:
            return self.grid
        return fft_friendly(max(8, round(L / DEFAULT_CELL_WIDTH)))

    def core_kwargs(self, L: float) -> dict[str, Any]:
        return dict(spectrum_grid=self.resolved_grid(L), filter_half_width=self.filter_half_width,
                    ic=self.ic, exact_field=self.exact)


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


_NAMES: dict[str, Any] = {
    "stress": None,
    "spectrum": SpectrumMeasure,
    "snapshots": SnapshotsMeasure,
    "pair_correlation": PairCorrelationMeasure,
    "velocity_distribution": VelocityDistributionMeasure,
    "collisions": CollisionsMeasure,
    "profile": ProfileMeasure,
}
#: Measurements sampled at the instants the sliding offset is zero, in Python.
ZERO_OFFSET_OBSERVERS = ("snapshots", "pair_correlation", "velocity_distribution")
_KINDS = {kind: name for name, kind in _NAMES.items() if kind is not None}


def parse_measure(measure: Any) -> dict[str, Any]:
    """Names (``("stress", "spectrum")``) or measurement objects -> {name: options or None}."""
    if isinstance(measure, str) or type(measure) in _KINDS:
        measure = (measure,)
    out: dict[str, Any] = {"stress": None}
    for m in measure:
        if type(m) in _KINDS:
            out[_KINDS[type(m)]] = m
        elif isinstance(m, str) and m in _NAMES:
            kind = _NAMES[m]
            out[m] = kind() if kind is not None else None
        else:
            raise ParameterError(f"measure = {m!r} is not one of {sorted(_NAMES)} "
                                 "(or one of their option objects)")
    return out


def measure_to_json(parsed: dict[str, Any]) -> dict[str, Any]:
    def fields(v: Any) -> dict[str, Any]:
        d = asdict(v)
        d.pop("name", None)
        return d

    return {k: (fields(v) if v is not None else None) for k, v in parsed.items()}


def measure_from_json(data: dict[str, Any]) -> dict[str, Any]:
    return {k: (_NAMES[k](**v) if v is not None else None) for k, v in data.items()}
