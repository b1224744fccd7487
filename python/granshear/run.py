"""`simulate`: the run protocol of SPEC section 4 on top of the Rust stepper.

The run goes in periods in which each disk has ``collisions_per_disk`` collisions on average.
Each period is split into ``BATCHES`` batches of equal collision count; the stresses of a period
are its ratio of sums, their errors the standard error of the batch means. Two successive
periods that agree (within 5% or 3 combined standard errors, for T11, T22 and -T21 of the total)
mark the steady state; the next period is the measured one.
"""

from __future__ import annotations

import math
import sys
import time
import warnings
from typing import Any

import numpy as np

from . import _core
from .errors import NoSteadyStateWarning, ParameterError
from .result import Period, Result, Stress, _frozen
from .scene import Scene

__all__ = ["simulate", "BATCHES", "STEADY_RTOL"]

BATCHES = 10
STEADY_RTOL = 0.05


def _check_int(name: str, value: object, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__}")
    if not lo <= int(value) <= hi:
        raise ParameterError(f"{name} = {value} is out of range: {lo} <= {name} <= {hi}")
    return int(value)


def _batch_tensors(b: dict, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """Kinetic and collisional stress of one batch (or of summed batches)."""
    kx, kxy, ky = b["kinetic"]
    kin = np.array([[kx, kxy], [kxy, ky]]) * scale / b["duration"]
    col = np.array(b["impulse_moment"]).reshape(2, 2) * scale / b["duration"]
    return kin, col


def _sum_batches(batches: list[dict]) -> dict:
    out: dict[str, Any] = {k: 0 for k in ("duration", "steps", "collisions", "first_contacts",
                                          "overlap_all", "overlap_first")}
    out["kinetic"] = np.zeros(3)
    out["impulse_moment"] = np.zeros(4)
    out["overlap_max"] = 0.0
    for b in batches:
        for k in ("duration", "steps", "collisions", "first_contacts", "overlap_all",
                  "overlap_first"):
            out[k] += b[k]
        out["kinetic"] = out["kinetic"] + np.asarray(b["kinetic"])
        out["impulse_moment"] = out["impulse_moment"] + np.asarray(b["impulse_moment"])
        out["overlap_max"] = max(out["overlap_max"], b["overlap_max"])
    return out


def _stress(batches: list[dict], scale: float) -> Stress:
    tot = _sum_batches(batches)
    kin, col = _batch_tensors(tot, scale)
    per = [_batch_tensors(b, scale) for b in batches]
    kins = np.array([p[0] for p in per])
    cols = np.array([p[1] for p in per])
    n = len(batches)

    def sem(a: np.ndarray) -> np.ndarray:
        return a.std(axis=0, ddof=1) / math.sqrt(n) if n > 1 else np.full((2, 2), np.nan)

    return Stress(kinetic=_frozen(kin), collisional=_frozen(col), kinetic_err=_frozen(sem(kins)),
                  collisional_err=_frozen(sem(cols)), total_err=_frozen(sem(kins + cols)))


def _agree(a: Stress, b: Stress) -> bool:
    for i, j in ((0, 0), (1, 1), (1, 0)):
        x, y = a.total[i, j], b.total[i, j]
        err = math.hypot(a.total_err[i, j], b.total_err[i, j])
        if not abs(x - y) <= max(STEADY_RTOL * abs(y), 3.0 * err):
            return False
    return True


def simulate(
    scene: Scene | None = None,
    *,
    collisions_per_disk: int = 500,
    max_periods: int = 6,
    threads: int | None = None,
    progress: bool | None = None,
    **scene_kwargs: Any,
) -> Result:
    """Run a scene to its steady state and measure its stresses.

    Parameters
    ----------
    scene : Scene, optional
        The scene; or give its fields as keywords (``nu=0.3, e=0.5, L=41.63, seed=1``).
    collisions_per_disk : int
        Length of a period: each disk has this many collisions on average (2 N_coll / J),
        1 <= collisions_per_disk <= 10^7. The paper used 500.
    max_periods : int
        At most this many periods, 2 <= max_periods <= 1000. When no two successive periods
        agree by then, the result is marked not steady and a ``NoSteadyStateWarning`` is issued.
    threads : int, optional
        Worker threads (default: all cores). Results do not depend on it, bit for bit.
    progress : bool, optional
        Show a tqdm bar; by default only when stderr is a terminal.

    Returns
    -------
    Result

    Examples
    --------
    >>> import granshear as gs
    >>> r = gs.simulate(nu=0.3, e=0.5, L=20.82, seed=1, collisions_per_disk=50, progress=False)
    >>> r.stress.total.shape
    (2, 2)
    """
    if scene is None:
        scene = Scene(**scene_kwargs)
    elif scene_kwargs:
        raise TypeError("give either a Scene or its fields as keywords, not both")
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a granshear.Scene, got {type(scene).__name__}")
    cpd = _check_int("collisions_per_disk", collisions_per_disk, 1, 10**7)
    max_periods = _check_int("max_periods", max_periods, 2, 1000)
    if threads is not None:
        threads = _check_int("threads", threads, 1, 1024)
    if progress is None:
        progress = sys.stderr.isatty()

    t0 = time.perf_counter()
    sim = _core.Simulation(threads=threads, **scene.core_kwargs())
    n = sim.n_disks
    per_batch = max(1, math.ceil(cpd * n / 2 / BATCHES))
    # T* = T / (rho d^2 gamma^2), rho = 4/pi: the sums over area L^2 times pi / 4.
    scale = math.pi / 4.0 / (scene.L**2 * scene.gamma**2)

    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=max_periods * BATCHES, unit="batch", desc="granshear", leave=False)

    periods: list[Period] = []
    period_batches: list[list[dict]] = []
    dt_history = []
    steady_at: int | None = None
    try:
        for p in range(1, max_periods + 1):
            tp = time.perf_counter()
            batches = []
            for _ in range(BATCHES):
                sim.run_collisions(per_batch)
                batches.append(sim.take_batch())
                dt_history.append(sim.take_dt_history())
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix(period=p, collisions_per_disk=2 * sim.collisions // n)
            period_batches.append(batches)
            periods.append(_period(p, batches, scale, n, scene.gamma, time.perf_counter() - tp))
            if steady_at is not None:
                break  # this was the measured period
            if scene.steady_possible and p >= 2 and _agree(periods[-1].stress, periods[-2].stress):
                steady_at = p
                if p == max_periods:
                    break
    finally:
        if bar is not None:
            bar.close()

    if not scene.steady_possible:
        steady, reason = False, "e = 1: nothing dissipates the viscous heating, no steady state"
    elif steady_at is None:
        steady, reason = False, f"no two successive periods agreed in {max_periods} periods"
    else:
        steady, reason = True, f"periods {steady_at - 1} and {steady_at} agree"
    if not steady:
        warnings.warn(f"{scene}: {reason}", NoSteadyStateWarning, stacklevel=2)

    batches = period_batches[-1]
    tot = _sum_batches(batches)
    kin_time = np.array([b["kinetic"] for b in batches])
    temps = (kin_time[:, 0] + kin_time[:, 2]) / (2 * n * np.array([b["duration"] for b in batches]))
    temp_scale = 1.0 / scene.gamma**2
    kxx, kxy, kyy = tot["kinetic"]
    tr = kxx + kyy
    hist = [h for h in dt_history if len(h)]
    all_b = [b for pb in period_batches for b in pb]
    return Result(
        scene=scene,
        stress=periods[-1].stress,
        periods=tuple(periods),
        temperature=float(periods[-1].temperature),
        temperature_err=float(temps.std(ddof=1) / math.sqrt(len(temps)) * temp_scale),
        anisotropy={"uu": float(kxx / tr), "vv": float(kyy / tr), "uv": float(-kxy / tr)},
        steps=int(sum(b["steps"] for b in all_b)),
        collisions=int(sim.collisions),
        collisions_per_disk=2.0 * tot["collisions"] / n,
        steps_per_collision=tot["steps"] * n / (2.0 * tot["collisions"]),
        mean_overlap=tot["overlap_all"] / tot["collisions"],
        mean_overlap_first=tot["overlap_first"] / max(tot["first_contacts"], 1),
        max_overlap=float(tot["overlap_max"]),
        repeat_fraction=1.0 - tot["first_contacts"] / tot["collisions"],
        steady=steady,
        steady_reason=reason,
        measured_period=len(periods),
        wall_time=time.perf_counter() - t0,
        threads=sim.threads,
        dt_history=_frozen(np.concatenate(hist) if hist else np.zeros((0, 2))),
        controller=dict(zip(("retunes", "floor_bound", "cap_bound"), sim.controller_counts,
                            strict=True)),
        positions=_frozen(sim.positions()),
        velocities=_frozen(sim.velocities()),
        meta={"version": _core.__version__, "build": _core.BUILD_PROFILE,
              "collisions_per_disk_per_period": cpd, "batches": BATCHES},
    )


def _period(index: int, batches: list[dict], scale: float, n: int, gamma: float,
            wall: float) -> Period:
    tot = _sum_batches(batches)
    kx, _, ky = tot["kinetic"]
    return Period(
        index=index,
        stress=_stress(batches, scale),
        temperature=(kx + ky) / (2 * n * tot["duration"]) / gamma**2,
        duration=tot["duration"],
        steps=int(tot["steps"]),
        collisions=int(tot["collisions"]),
        collisions_per_disk=2.0 * tot["collisions"] / n,
        mean_overlap=tot["overlap_all"] / max(tot["collisions"], 1),
        repeat_fraction=1.0 - tot["first_contacts"] / max(tot["collisions"], 1),
        dt_mean=tot["duration"] / max(tot["steps"], 1),
        wall_time=wall,
    )
