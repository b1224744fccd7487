"""The run protocol, pure (no simulator): batches -> period stresses with error bars -> the
steady-state decision (SPEC section 4).

A period is ``BATCHES`` batches (``_core.Batch``) of equal collision count. Its stresses are
the ratio of its summed sums; their errors the standard error of the batch means. Two
successive periods that agree (within ``STEADY_RTOL`` or 3 combined standard errors, for T11,
T22 and -T21 of the total, the errors counting only for values they resolve) mark the steady
state; the next period is the measured one. The stresses must not drift either: a straight line
through the batch stresses of the last periods (:func:`granshear.bands.assess_drift`, the first
period excepted, at least two periods) whose change passes 5% and 3 standard errors sends the
run on (a slow rise passes the two-period test).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .. import _core
from .._arrays import read_only
from ..bands import Drift, assess_drift
from ..result import Period, Stress

__all__ = ["BATCHES", "STEADY_RTOL", "BURSTS", "stress_scale", "batch_tensors", "period_stress",
           "agree", "stress_drift", "after_period", "verdict", "period_record", "total"]

BATCHES = 10
STEADY_RTOL = 0.05
#: Periods of equal collision counts whose durations differ more than this many times: the
#: collision rate jumped (a flow that jammed or collapsed), named when no steady state is found.
BURSTS = 10.0

Batches = Sequence[_core.Batch]


def total(batches: Batches) -> _core.Batch:
    """The sum of batches (the empty batch for none)."""
    return sum(batches, _core.Batch())


def stress_scale(L: float, gamma: float) -> float:
    """T* = T / (rho d^2 gamma^2), rho = 4/pi: the sums over the area L^2, times pi / 4."""
    return math.pi / 4.0 / (L**2 * gamma**2)


def batch_tensors(b: _core.Batch, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """Kinetic and collisional stress (2, 2) of one batch (or of summed batches)."""
    kx, kxy, ky = b.kinetic
    kin = np.array([[kx, kxy], [kxy, ky]]) * scale / b.duration
    col = np.array(b.impulse_moment).reshape(2, 2) * scale / b.duration
    return kin, col


def period_stress(batches: Batches, scale: float) -> Stress:
    """The stresses of a period (ratio of its sums) and the standard errors of the batch means
    (NaN for a single batch)."""
    kin, col = batch_tensors(total(batches), scale)
    per = [batch_tensors(b, scale) for b in batches]
    kins = np.array([p[0] for p in per])
    cols = np.array([p[1] for p in per])
    n = len(batches)

    def sem(a: np.ndarray) -> np.ndarray:
        return a.std(axis=0, ddof=1) / math.sqrt(n) if n > 1 else np.full((2, 2), np.nan)

    return Stress(kinetic=read_only(kin), collisional=read_only(col),
                  kinetic_err=read_only(sem(kins)), collisional_err=read_only(sem(cols)),
                  total_err=read_only(sem(kins + cols)))


def agree(a: Stress, b: Stress, rtol: float = STEADY_RTOL) -> bool:
    """Whether T11, T22 and T21 of the totals agree within ``rtol`` of ``b`` or 3 combined
    standard errors. The errors count only where both values are resolved (each more than 3
    of its own standard errors from zero): a period whose batches scatter by more than its
    mean (a flow that jammed or collapsed within it) agrees with nothing through its errors."""
    for i, j in ((0, 0), (1, 1), (1, 0)):
        x, y = a.total[i, j], b.total[i, j]
        ex, ey = a.total_err[i, j], b.total_err[i, j]
        resolved = abs(x) > 3.0 * ex and abs(y) > 3.0 * ey
        within = abs(x - y) <= rtol * abs(y) or (
            resolved and abs(x - y) <= 3.0 * math.hypot(ex, ey))
        if not within:
            return False
    return True


def stress_drift(periods: Sequence[Batches], scale: float) -> Drift:
    """The drift test of the total T11, T22 and -T21 of each batch over the last periods (the
    first excepted), against the time at each batch's middle. It judges from the third period
    on, a window of at least two periods: within one, the two-period test decides (and a
    line through ten batches of a short period finds trends in noise)."""
    if len(periods) < 3:
        return Drift(drifting=False, reason="too few periods to judge a drift", window=None)
    batches = [b for p in periods for b in p]
    index = [i + 1 for i, p in enumerate(periods) for _ in p]
    durations = np.array([b.duration for b in batches])
    middle = np.cumsum(durations) - 0.5 * durations
    tensors = [kin + col for kin, col in (batch_tensors(b, scale) for b in batches)]
    series = {"total_T11": [t[0, 0] for t in tensors], "total_T22": [t[1, 1] for t in tensors],
              "total_minus_T21": [-t[1, 0] for t in tensors]}
    return assess_drift(index, middle, series)


def after_period(periods: Sequence[Batches], steady_at: int | None, *, scale: float,
                 max_periods: int, steady_possible: bool = True, drifting: bool = False
                 ) -> tuple[int | None, bool]:
    """The decision at the end of a period: (steady_at, done). ``steady_at`` is the period at
    which two successive periods first agreed (the next one is measured); a drift seen in the
    measured period (``drifting``, a measurement's, or the stresses' own) sends the run on
    while periods are left."""
    p = len(periods)
    drifting = drifting or stress_drift(periods, scale).drifting
    if steady_at is not None and not drifting:
        return steady_at, True  # this was the measured period
    steady_at = None
    if steady_possible and p >= 2 and not drifting and agree(
            period_stress(periods[-1], scale), period_stress(periods[-2], scale)):
        steady_at = p
    return steady_at, p == max_periods


def verdict(steady_at: int | None, *, max_periods: int, steady_possible: bool = True,
            drift_reason: str | None = None, drifting: bool = False,
            durations: Sequence[float] = ()) -> tuple[bool, str]:
    """Whether the run is steady, and why (or why not): a drift that kept it from steady, or
    ``durations``, the periods' (a spread of more than ``BURSTS`` times is named as the likely
    cause)."""
    if not steady_possible:
        return False, "e = 1: nothing dissipates the viscous heating, no steady state"
    if steady_at is None:
        reason = (f"{drift_reason} (no steady state in {max_periods} periods)"
                  if drifting and drift_reason is not None
                  else f"no two successive periods agreed in {max_periods} periods")
        lo, hi = min(durations, default=0.0), max(durations, default=0.0)
        if lo > 0.0 and hi > BURSTS * lo:
            reason += (f"; their durations spread {hi / lo:.0f}-fold "
                       "for the same collisions: the flow jammed or collapsed in bursts (longer "
                       "periods, a larger tc, or gs.Smooth(e, v0=...) for slow impacts elastic)")
        return False, reason
    reason = f"periods {steady_at - 1} and {steady_at} agree"
    if steady_at >= max_periods:  # the last two: no period after them was left to measure
        reason += (f", the last of max_periods = {max_periods}: the measured period is the "
                   "second of them, not one after")
    if drift_reason is not None:
        if drifting:
            return False, drift_reason
        reason = f"{reason}; {drift_reason}"
    return True, reason


def period_record(index: int, batches: Batches, *, scale: float, n_disks: int, gamma: float,
                  wall: float, overlaps: bool = True) -> Period:
    """The summary of one period; ``overlaps=False`` (event-driven: no overlaps, no steps)
    leaves the overlap and step fields None."""
    tot = total(batches)
    kx, _, ky = tot.kinetic
    n_coll = max(tot.collisions, 1)
    return Period(
        index=index,
        stress=period_stress(batches, scale),
        temperature=(kx + ky) / (2 * n_disks * tot.duration) / gamma**2,
        duration=tot.duration,
        steps=int(tot.steps),
        collisions=int(tot.collisions),
        collisions_per_disk=2.0 * tot.collisions / n_disks,
        mean_overlap=tot.overlap_all / n_coll if overlaps else None,
        repeat_fraction=1.0 - tot.first_contacts / n_coll if overlaps else None,
        dt_mean=tot.duration / max(tot.steps, 1) if overlaps else None,
        wall_time=wall,
    )
