"""The :class:`~granshear.Result` of a finished run, from the protocol's state, the core and
the measurements."""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from typing import Any, TypedDict

import numpy as np

from .. import _core
from .._arrays import read_only
from ..bands import Drift
from ..contact import Rough
from ..errors import NoSteadyStateWarning, ToleranceWarning
from ..measure import Measurement, RunView
from ..result import (
    Diagnostics,
    EventDiagnostics,
    OverlapDiagnostics,
    Result,
    SoftDiagnostics,
)
from ..scene import Scene
from .protocol import BATCHES, period_record, stress_drift, stress_scale, total, verdict
from .state import RunState

__all__ = ["assemble", "diagnostics"]


def diagnostics(core: Any, dt_history: list) -> Diagnostics:
    """The Python diagnostics of the strategy that ran, from the core's (the overlap method's
    dt history is the run's, collected batch by batch)."""
    if isinstance(core, _core.OverlapDiagnostics):
        history = list(dt_history) + core.dt_history.tolist()
        return OverlapDiagnostics(
            dt=core.dt, dt_history=read_only(np.array(history, dtype=float).reshape(-1, 2)),
            retunes=core.retunes, floor_bound=core.floor_bound, cap_bound=core.cap_bound,
            rebuilds=core.rebuilds)
    if isinstance(core, _core.SoftDiagnostics):
        return SoftDiagnostics(dt=core.dt, rebuilds=core.rebuilds)
    return EventDiagnostics(tc=core.tc, tc_fired=core.tc_fired, events=core.events)


def spin(scene: Scene, batches: Sequence[_core.Batch], diameters: np.ndarray
         ) -> dict[str, Any] | None:
    """Rough disks: mean spin, spin temperature and couple stresses of the measured period.
    The core's spin sums weigh each disk by its inertia relative to a disk of diameter 1
    (r = d^4; 1 for equal disks): the mean spin is the inertia-weighted one, sum r w / sum r,
    and the spin temperature (1/J) sum I (w - mean)^2."""
    if not isinstance(scene.contact, Rough):
        return None
    g, L = scene.gamma, scene._L
    tot = total(batches)
    dur = tot.duration
    n = len(diameters)
    weight = float((diameters**4).sum()) if scene.diameters is not None else n
    w, w2, cxw, cyw = (s / dur for s in tot.spin)
    kxx, _, kyy = tot.kinetic
    t_trans = (kxx + kyy) / (2 * n * dur)
    inertia = 0.125  # m d^2 / 8 of a disk of diameter 1
    t_spin = inertia * (w2 - w**2 / weight) / n
    # Couple stress: the flux of spin carried by the disks, (1/L^2) sum I w C, per unit
    # length and dimensionless by rho d^3 gamma^2 (rho = 4 m/(pi d^2)). Collisions add no
    # flux of spin (both disks gain the same angular impulse); they drive the spin through
    # the antisymmetric part of the collisional stress.
    scale = stress_scale(L, g)
    col = np.array(tot.impulse_moment).reshape(2, 2) * scale / dur
    return {"mean_spin": float(w / weight / g), "spin_temperature": float(t_spin / g**2),
            "spin_temperature_ratio": float(t_spin / t_trans),
            "couple_stress": [float(inertia * cxw * scale), float(inertia * cyw * scale)],
            "stress_antisymmetric": float(0.5 * (col[1, 0] - col[0, 1]))}


class OverlapCounts(TypedDict):
    """The fields of the Result that ``overlap_counts`` gives."""

    steps_per_collision: float | None
    mean_overlap: float | None
    mean_overlap_first: float | None
    max_overlap: float | None
    repeat_fraction: float | None


def overlap_counts(tot: _core.Batch, n: int, *, overlaps: bool) -> OverlapCounts:
    """The step and overlap statistics of the measured period; None where the strategy has
    no steps and no overlaps (event-driven)."""
    if not overlaps:
        return OverlapCounts(steps_per_collision=None, mean_overlap=None,
                             mean_overlap_first=None, max_overlap=None, repeat_fraction=None)
    n_coll = tot.collisions
    return OverlapCounts(steps_per_collision=tot.steps * n / (2.0 * n_coll),
                         mean_overlap=tot.overlap_all / n_coll,
                         mean_overlap_first=tot.overlap_first / max(tot.first_contacts, 1),
                         max_overlap=float(tot.overlap_max),
                         repeat_fraction=1.0 - tot.first_contacts / n_coll)


#: A mean overlap beyond this many tolerances is the step controller losing hold of it.
TOLERANCE_HELD = 1.5


def held_tolerance(scene: Scene, counts: OverlapCounts, diag: Diagnostics) -> None:
    """Warns ``ToleranceWarning`` where the measured period's mean overlap (of the collisions
    the controller averages over) is beyond ``TOLERANCE_HELD`` times the overlap method's
    tolerance."""
    tolerance = scene.tolerance  # None only where another strategy ran
    if not isinstance(diag, OverlapDiagnostics) or tolerance is None:
        return
    mean = counts["mean_overlap_first" if scene.overlap_rule == "first" else "mean_overlap"]
    if mean is None or not mean > TOLERANCE_HELD * tolerance:
        return
    warnings.warn(
        f"{scene}: the mean overlap was {mean:.3g} d, {mean / tolerance:.1f} times the "
        f"tolerance (dt at its floor in {diag.floor_bound} of {diag.retunes} retunes): the "
        "stresses carry the overlap method's error beyond its knob; strategy='event' has none, "
        "and a lower dt_floor lets the step follow", ToleranceWarning, stacklevel=5)


def strategy_fields(diag: Diagnostics) -> dict[str, Any]:
    """``diagnostics``, and the overlap method's ``dt_history`` and ``controller`` (empty for
    the others)."""
    if isinstance(diag, OverlapDiagnostics):
        return dict(diagnostics=diag, dt_history=diag.dt_history, controller=diag.controller)
    return dict(diagnostics=diag, dt_history=read_only(np.zeros((0, 2))), controller={})


def steadiness(scene: Scene, st: RunState, measures: Sequence[Measurement], view: RunView,
               stresses: Drift) -> tuple[bool, str]:
    """Whether the run is steady and why; warns ``NoSteadyStateWarning`` when it is not. The
    reason names the first drift found (the ``stresses``', then each measurement's), or else
    the first measurement's test that found none."""
    measured = [d for m in measures if (d := m.drift(st.states[m.name], view)) is not None]
    drift = next((d for d in (stresses, *measured) if d.drifting),
                 measured[0] if measured else None)
    steady, reason = verdict(st.steady_at, max_periods=st.max_periods,
                             steady_possible=scene.steady_possible,
                             drift_reason=drift.reason if drift is not None else None,
                             drifting=drift is not None and drift.drifting,
                             durations=[total(p).duration for p in st.periods])
    if not steady:
        warnings.warn(f"{scene}: {reason}", NoSteadyStateWarning, stacklevel=5)
    return steady, reason


def assemble(scene: Scene, sim: _core.Simulation, st: RunState,
             measures: Sequence[Measurement], view: RunView, *, wall: float) -> Result:
    """The Result of the finished run (warns ``NoSteadyStateWarning`` when not steady)."""
    n = sim.n_disks
    scale = stress_scale(scene._L, scene.gamma)
    diag = diagnostics(sim.diagnostics(), st.dt_history)
    periods = [period_record(i + 1, b, scale=scale, n_disks=n, gamma=scene.gamma, wall=w,
                             overlaps=diag.overlaps)
               for i, (b, w) in enumerate(zip(st.periods, st.period_walls, strict=True))]
    drift = stress_drift(st.periods, scale)
    steady, reason = steadiness(scene, st, measures, view, drift)
    measurements: dict[str, Any] = {}
    for m in measures:
        measurements.update(m.result(st.states[m.name], view))
    batches = st.periods[-1]
    tot = total(batches)
    counts = overlap_counts(tot, n, overlaps=diag.overlaps)
    held_tolerance(scene, counts, diag)
    temps = np.array([(b.kinetic[0] + b.kinetic[2]) / (2 * n * b.duration) for b in batches])
    kxx, kxy, kyy = tot.kinetic
    tr = kxx + kyy
    return Result(
        scene=scene,
        spectrum=measurements.pop("spectrum", None),
        spin=spin(scene, batches, sim.diameters() if scene.diameters is not None
                   else np.ones(n)),
        measurements=measurements,
        stress=periods[-1].stress,
        periods=tuple(periods),
        temperature=float(periods[-1].temperature),
        temperature_err=float(temps.std(ddof=1) / math.sqrt(len(temps)) / scene.gamma**2),
        anisotropy={"uu": float(kxx / tr), "vv": float(kyy / tr), "uv": float(-kxy / tr)},
        steps=int(sum(p.steps for p in periods)),
        collisions=int(sim.collisions),
        collisions_per_disk=2.0 * tot.collisions / n,
        **counts,
        steady=steady,
        steady_reason=reason,
        measured_period=len(periods),
        wall_time=wall,
        threads=sim.threads,
        strategy=sim.strategy,
        **strategy_fields(diag),
        positions=read_only(sim.positions()),
        diameters=read_only(sim.diameters()) if scene.diameters is not None else None,
        velocities=read_only(sim.velocities()),
        offset=float(sim.offset),
        meta={"version": _core.__version__, "build": _core.BUILD_PROFILE,
              "collisions_per_disk_per_period": st.collisions_per_disk, "batches": BATCHES},
        stress_drift=drift,
    )
