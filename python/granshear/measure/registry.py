"""Measurements by name: ``simulate(..., measure=("stress", "spectrum", ...))``."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..errors import ParameterError
from .base import Measurement
from .collisions import CollisionsMeasure
from .pair_correlation import PairCorrelationMeasure
from .profile import ProfileMeasure
from .snapshots import SnapshotsMeasure
from .spectrum import SpectrumMeasure
from .trajectory import TrajectoryMeasure
from .velocity_distribution import VelocityDistributionMeasure

__all__ = ["KINDS", "parse_measure", "measure_to_json", "measure_from_json"]

#: Every measurement by name; stresses are always measured (they cost almost nothing).
KINDS: dict[str, type[Measurement]] = {
    kind.name: kind for kind in (SpectrumMeasure, SnapshotsMeasure, PairCorrelationMeasure,
                                 VelocityDistributionMeasure, CollisionsMeasure, ProfileMeasure,
                                 TrajectoryMeasure)
}
_NAMES = sorted(["stress", *KINDS])


def parse_measure(measure: Any) -> dict[str, Measurement]:
    """Names (``("stress", "spectrum")``) or measurement objects -> {name: measurement}
    (``"stress"`` is always on and not among them); None is the stresses alone."""
    if measure is None:
        return {}
    if isinstance(measure, (str, Measurement)):
        measure = (measure,)
    if isinstance(measure, Mapping):  # its values would be dropped: say what to give instead
        objects = ", ".join(f"{KINDS[k].__name__}(...)" for k in measure if k in KINDS)
        raise ParameterError(f"measure = {measure!r}: a dict is not read; give the names or "
                             f"the option objects{' (' + objects + ')' if objects else ''}")
    try:
        items = list(measure)
    except TypeError:
        raise ParameterError(f"measure = {measure!r} must be a name, an option object or a "
                             f"sequence of them, of {_NAMES}") from None
    out: dict[str, Measurement] = {}
    for m in items:
        name = m.name if isinstance(m, Measurement) else m if isinstance(m, str) else None
        if name in out:
            raise ParameterError(f"measure: {name!r} is given twice (one entry a measurement)")
        if isinstance(m, Measurement) and type(m) in KINDS.values():
            out[m.name] = m
        elif isinstance(m, str) and m in KINDS:
            out[m] = KINDS[m]()
        elif isinstance(m, type) and issubclass(m, Measurement) and m in KINDS.values():
            raise ParameterError(f"measure = {m.__name__}: give an option object, "
                                 f"{m.__name__}(...), or its name {m.name!r}")
        elif not (isinstance(m, str) and m == "stress"):
            raise ParameterError(f"measure = {m!r} is not one of {_NAMES} "
                                 "(or one of their option objects)")
    return out


def measure_to_json(parsed: dict[str, Measurement]) -> dict[str, Any]:
    return {name: m.options() for name, m in parsed.items()}


def measure_from_json(data: dict[str, Any]) -> dict[str, Measurement]:
    return {name: KINDS[name](**options) for name, options in data.items()}
