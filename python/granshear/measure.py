"""Measurements a run can switch on. Stresses are always measured (they cost almost nothing);
everything else is built only when asked for, in ``simulate(..., measure=(...))``."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import asdict, dataclass
from typing import Any

from .errors import ParameterError
from .spectrum import DEFAULT_CELL_WIDTH

__all__ = ["SpectrumMeasure", "parse_measure"]


@dataclass(frozen=True)
class SpectrumMeasure:
    """The time-averaged power spectrum of the filtered concentration field (SPEC section 6),
    from snapshots at every instant the sliding offset is zero (once per unit of strain).

    Parameters
    ----------
    grid : int, optional
        N, cells per side (N >= 8); default ``round(L / a)`` with a = 0.92/sqrt(2), which
        gives the paper's 32, 64, 128, 256 for its cells.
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
        return self.grid if self.grid is not None else max(8, round(L / DEFAULT_CELL_WIDTH))

    def core_kwargs(self, L: float) -> dict[str, Any]:
        return dict(spectrum_grid=self.resolved_grid(L), filter_half_width=self.filter_half_width,
                    ic=self.ic, exact_field=self.exact)


_NAMES = {"stress": None, "spectrum": SpectrumMeasure}


def parse_measure(measure: str | Iterable[Any]) -> dict[str, Any]:
    """``("stress", "spectrum")`` or measurement objects -> {name: options or None}."""
    if isinstance(measure, (str, SpectrumMeasure)):
        measure = (measure,)
    out: dict[str, Any] = {"stress": None}
    for m in measure:
        if isinstance(m, SpectrumMeasure):
            out["spectrum"] = m
        elif isinstance(m, str) and m in _NAMES:
            kind = _NAMES[m]
            out[m] = kind() if kind is not None else None
        else:
            raise ParameterError(f"measure = {m!r} is not one of {sorted(_NAMES)} "
                                 "(or a SpectrumMeasure)")
    return out


def measure_to_json(parsed: dict[str, Any]) -> dict[str, Any]:
    return {k: (asdict(v) if v is not None else None) for k, v in parsed.items()}


def measure_from_json(data: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in data.items():
        out[k] = SpectrumMeasure(**v) if k == "spectrum" else None
    return out
