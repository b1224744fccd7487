"""The accuracy advisor: the strategy, knob and run length that reach a relative accuracy
target on a scene's stresses in the least wall time, from short pilot runs on that scene.

The cost model (every number in it is measured by the pilots; ``Advice.explain()`` prints it):

- **Error** of a run, for each of the total T11, T22 and -T21 (relative): the root-mean-square
  ``sqrt(bias^2 + se^2)``; the target is met when the worst of the three is at most it.
- **Bias**, first order in the knob: ``|a| knob``, where ``a`` is the slope of a straight line
  through the pilot ladder and the event-driven pilot at knob 0 (weighted by the pilots'
  errors), taken as ``|a|`` plus its standard error, so that an unresolved slope counts as the
  largest one the pilots allow. The knobs: the overlap tolerance (both rules) and the soft
  contact time over the mean free time. Event-driven hard disks have no bias (their TC time is
  the scene's; see docs/dense_inelastic.md where it matters).
- **Standard error** of the measured period, ``s / sqrt(collisions per disk)``, with ``s``
  pooled over the periods after the first of the pilots nearest the exact answer (the
  event-driven one and each ladder's finest knob), all strategies alike: the larger of what
  the periods' batch errors give and what the scatter of whole periods about each pilot's
  mean gives (batches of a few collisions per disk are correlated, and their errors low),
  the variance taken at its upper one-sigma bound (``1 + sqrt(2 / dof)`` times the estimate).
- **Wall time**: ``periods * collisions_per_disk * J / 2 * c(knob)``, ``periods`` = 3 (two that
  agree, then the measured one), ``c`` the cost per collision: ``alpha + beta / knob`` fitted
  on the pilot ladder (steps per collision grow as 1/knob; the contact-time ladder's ``beta``
  at least the classic one's), a constant for event-driven disks, ``beta / knob`` for soft
  disks from their one pilot.

For each ladder the knob (searched on a log grid within the pilots' range and a decade below)
and the period length that meet the target in the least time are kept; the pick is the fastest
ladder, unless ladders predicted within the pilots' timing noise of it (``tie_band``: at least
``TIE``, else twice the combined relative error of the two timed costs) are less biased: then
the least biased of those ties (the exact event-driven strategy first), so that timing noise
does not decide between ways that cost the same. The pilots run in rounds (the first seed of
every ladder point, then the next), so that a slow spell of the machine falls on all alike.
Soft disks are piloted for their bias only when their cost per collision at the coarsest knob,
with no bias at all, could beat the best hard-disk pick.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .checks import bool_option, check_numbers, int_option
from .errors import ParameterError
from .run import MAX_COLLISIONS_PER_DISK, check_gamma, check_threads
from .scene import Scene, as_scene

__all__ = ["advise", "Advice", "Candidate", "PILOT_TOLERANCES", "PERIODS", "MIN_CPD", "TIE"]

#: Overlap tolerances of the pilot ladder (each rule), as multiples of the scene's classic
#: tolerance (2% of d at nu = 0.1, 1% at 0.3, 0.5% at 0.6): the classic one is the finest.
PILOT_TOLERANCES = (4.0, 2.0, 1.0)
#: The soft-disk pilot's contact time, as a fraction of the mean free time (the cheapest knob).
PILOT_SOFT_FRACTION = 0.08
#: Periods of an advised run: two that agree, then the measured one.
PERIODS = 3
#: Shortest advised period (collisions per disk), to leave the start-up transient behind.
MIN_CPD = 100
#: Least relative difference of two predicted wall times that decides between them: closer
#: ones are a tie, which the less biased way wins (the pilots' timings on a shared machine
#: scatter by 10% and more from minute to minute).
TIE = 0.15
#: Area fraction from which, and restitution up to which, the default TC time is not small
#: enough for an exact event-driven anchor (docs/dense_inelastic.md).
DENSE_INELASTIC = (0.5, 0.3)
#: The stresses the target applies to: name, (i, j), sign.
_STRESSES = (("T11", (0, 0), 1.0), ("T22", (1, 1), 1.0), ("-T21", (1, 0), -1.0))
_LADDERS = {"overlap": ("tolerance", None), "overlap+contact_time": ("tolerance",
                                                                     "contact_time")}


@dataclass(frozen=True)
class Candidate:
    """One ladder's best way to the target: its knob, period length and the predicted error
    (worst stress; ``bias`` and ``se`` its parts) and wall time (``time_err`` the relative
    standard error of its timed cost per collision); ``note`` says why a ladder has no pick
    (not available, cannot reach the target, pruned) or that it won a tie. ``reach``: the least
    error its knobs tried give within the longest period ``simulate`` runs (NaN for a ladder
    not optimised: not available or pruned)."""

    strategy: str
    knob: str | None
    value: float | None
    collisions_per_disk: int | None
    bias: float
    se: float
    error: float
    wall_time: float
    note: str = ""
    time_err: float = 0.0
    reach: float = math.nan

    def line(self) -> str:
        if self.collisions_per_disk is None:
            return f"  {self.strategy:22s} -- {self.note}"
        knob = "exact" if self.value is None else f"{self.knob} = {self.value:.3g}"
        return (f"  {self.strategy:22s} {knob:28s} {self.collisions_per_disk:>9,d} per period"
                f"   error {100 * self.error:5.2f}% (bias {100 * self.bias:.2f}%, se "
                f"{100 * self.se:.2f}%)   {self.wall_time:9.3g} s {self.note}")


@dataclass(frozen=True)
class Advice:
    """What :func:`advise` found: the advised ``scene`` (strategy and knob set), its period
    length, the predicted error and wall time, every ladder's ``candidates``, the ``pilots``
    (a DataFrame, one row per pilot run) and the fitted ``model``. ``run()`` runs it."""

    scene: Scene
    target: float
    collisions_per_disk: int
    predicted_error: float
    predicted_wall_time: float
    candidates: tuple[Candidate, ...]
    pilots: Any = field(repr=False)
    pilot_wall_time: float = 0.0
    model: dict = field(default_factory=dict, repr=False)
    #: What the model cannot see, said in words (for example an event-driven reference whose
    #: TC time is not small enough for the flow).
    warnings: tuple[str, ...] = ()

    @property
    def strategy(self) -> str:
        return _label(self.scene)

    @property
    def ties(self) -> tuple[str, ...]:
        """The ladders predicted within the pilots' timing noise of the fastest, fastest first
        (the pick is the least biased of them); one name when nothing tied."""
        return tuple(c.strategy for c in _ties(self.candidates))

    def explain(self) -> str:
        """The pick, every ladder's best, and the measured model behind them."""
        m = self.model
        s = ", ".join(f"{q} {m['s'][q]:.3g}" for q, *_ in _STRESSES)
        lines = [
            f"target: {100 * self.target:g}% (root-mean-square relative error of T11, T22, "
            f"-T21, the worst of the three)",
            f"pick: {self.candidates[0].strategy}, "
            + ("exact" if self.candidates[0].value is None else
               f"{self.candidates[0].knob} = {self.candidates[0].value:.3g}")
            + f", {self.collisions_per_disk:,d} collisions per disk a period, "
              f"{PERIODS} periods: predicted error {100 * self.predicted_error:.2f}%, "
              f"wall time {self.predicted_wall_time:.3g} s",
            f"the pick, then every other ladder, fastest first (predicted wall times within "
            f"{100 * TIE:g}% or twice their timing errors tie: the least biased wins):",
            *(c.line() for c in self.candidates),
            f"model, measured by {len(self.pilots)} pilot points of {m['seeds']} "
            f"seed{'s' if m['seeds'] > 1 else ''} each "
            f"({self.pilot_wall_time:.3g} s in all):",
            f"  standard error = s / sqrt(collisions per disk), s: {s} (the larger of the "
            f"batch errors' and the scatter of whole periods about each pilot's mean, of the "
            f"pilots nearest the exact answer, the "
            f"variance times {m['margin']:.2f}, its upper one-sigma bound)",
        ]
        for lad, fit in m["ladders"].items():
            slopes = ", ".join(f"{q} {fit['slope'][q]:+.3g} ± {fit['slope_err'][q]:.2g}"
                               for q, *_ in _STRESSES)
            lines.append(f"  {lad}: bias = a x {fit['knob']}, a: {slopes}; cost per collision "
                         f"= {fit['alpha']:.3g} s + {fit['beta']:.3g} s / {fit['knob']} "
                         f"(timed to ± {100 * fit['cost_err']:.1f}%)")
        if "event" in m:
            lines.append(f"  event: no bias; cost per collision {m['event']['cost']:.3g} s "
                         f"(timed to ± {100 * m['event']['cost_err']:.1f}%)")
        lines += [f"warning: {w}" for w in self.warnings]
        return "\n".join(lines)

    __str__ = explain

    def run(self, **simulate_kwargs: Any):
        """Run the advice: ``simulate(advice.scene, collisions_per_disk=...)``."""
        from .run import simulate

        return simulate(self.scene, collisions_per_disk=self.collisions_per_disk,
                        **simulate_kwargs)


def check_target(name: str, value: Any) -> float:
    """A relative accuracy target (``advise``'s target, ``simulate``'s accuracy), checked
    under the name the caller gave it."""
    if (isinstance(value, bool) or not isinstance(value, (int, float, np.floating))
            or not 1e-4 < value < 0.5):
        raise ParameterError(f"{name} = {value!r} is out of range: a relative error, "
                             f"1e-4 < {name} < 0.5")
    return float(value)


def _label(scene: Scene) -> str:
    if scene.strategy == "overlap" and scene.correction is not None:
        return f"overlap+{scene.correction}"
    return scene.strategy


def _pilot(scene: Scene, cpd: int, threads: int | None):
    """One pilot run of 3 periods (a pilot that found no steady state, or whose controller
    lost its tolerance, still measures)."""
    import warnings

    from .errors import RUN_WARNINGS
    from .run import simulate

    with warnings.catch_warnings():
        for w in RUN_WARNINGS:
            warnings.simplefilter("ignore", w)
        return simulate(scene, collisions_per_disk=cpd, max_periods=PERIODS, threads=threads,
                        progress=False)


def _point(runs: list) -> dict[str, Any]:
    """Mean stresses over the periods after the first of every run, their standard error, the
    cost per collision, and the noise terms s^2 of each period."""
    # The cost per collision of the periods after the first: without the run's fixed costs.
    later = [p for r in runs for p in r.periods[1:]]
    out: dict[str, Any] = {"wall": sum(r.wall_time for r in runs),
                           "collisions": sum(r.collisions for r in runs),
                           "cost": _cost_per_collision(later),
                           "cost_err": _relative_error([p.wall_time / p.collisions
                                                        for p in later if p.collisions])}
    for q, (i, j), sign in _STRESSES:
        vals, s2 = [], []
        for r in runs:
            for p in r.periods[1:]:
                v = sign * p.stress.total[i, j]
                vals.append(v)
                s2.append((p.stress.total_err[i, j] / abs(v)) ** 2 * p.collisions_per_disk
                          if v != 0 else math.nan)
        v = np.array(vals)
        out[q] = float(v.mean())
        out[f"{q}_err"] = float(v.std(ddof=1) / math.sqrt(len(v))) if len(v) > 1 else math.nan
        out[f"{q}_s2"] = s2
        # The scatter of whole periods about the point's mean: it sees correlations longer
        # than a batch, which the batch errors miss.
        cpds = np.array([p.collisions_per_disk for r in runs for p in r.periods[1:]])
        out[f"{q}_block"] = (float(np.sum((v - v.mean()) ** 2 * cpds)) / v.mean() ** 2
                             if v.mean() != 0 else math.nan, len(v) - 1)
    return out


def _cost_per_collision(periods: list) -> float:
    """Wall time per collision over ``periods``."""
    return sum(p.wall_time for p in periods) / max(sum(p.collisions for p in periods), 1)


def _relative_error(values: list[float]) -> float:
    """The standard error of the mean of ``values`` relative to it (0 for fewer than two)."""
    v = np.array(values, dtype=float)
    if len(v) < 2 or not v.mean() > 0:
        return 0.0
    return float(v.std(ddof=1) / math.sqrt(len(v)) / v.mean())


def tie_band(a: Candidate, b: Candidate) -> float:
    """The relative difference of predicted wall times within which ``a`` and ``b`` tie."""
    return max(TIE, 2.0 * math.hypot(a.time_err, b.time_err))


def _ties(candidates) -> list[Candidate]:
    """The candidates predicted within the timing noise of the fastest, fastest first (none
    when no candidate reaches the target)."""
    ranked = sorted(candidates, key=lambda c: c.wall_time)
    fastest = ranked[0]
    return [c for c in ranked if math.isfinite(c.wall_time)
            and c.wall_time <= fastest.wall_time * (1.0 + tie_band(fastest, c))]


def _pick(candidates: list[Candidate]) -> list[Candidate]:
    """The pick first, then the other ladders fastest first. The pick is the fastest ladder,
    or the least biased of the ladders that tie with it (the fastest of equal bias)."""
    ranked = sorted(candidates, key=lambda c: c.wall_time)
    fastest = ranked[0]
    ties = _ties(ranked)
    if not ties:
        return ranked
    pick = min(ties, key=lambda c: (c.bias, c.wall_time))
    if pick is not fastest:
        pick = dataclasses.replace(
            pick, note=(f"(picked: within the pilots' timing noise, "
                        f"{100 * tie_band(fastest, pick):.0f}%, of {fastest.strategy}'s "
                        f"{fastest.wall_time:.3g} s, and less biased)"))
    return [pick] + [c for c in ranked if c.strategy != pick.strategy]


def _line(x: np.ndarray, y: np.ndarray, err: np.ndarray) -> tuple[float, float, float]:
    """Weighted straight line y = c0 + c1 x: (c0, c1, standard error of c1), scaled up by the
    scatter about the line where it exceeds the errors."""
    w = 1.0 / np.maximum(err, 1e-12 * np.abs(y).max()) ** 2
    a = np.stack([np.ones_like(x), x], axis=1)
    cov = np.linalg.inv(a.T @ (w[:, None] * a))
    c = cov @ a.T @ (w * y)
    if len(x) > 2:
        cov = cov * max(1.0, float(np.sum(w * (y - a @ c) ** 2)) / (len(x) - 2))
    return float(c[0]), float(c[1]), float(math.sqrt(cov[1, 1]))


def _cost_fit(knobs: np.ndarray, costs: np.ndarray,
              beta_min: float = 0.0) -> tuple[float, float]:
    """cost = alpha + beta / knob, least squares with alpha >= 0 and beta >= beta_min."""
    a = np.stack([np.ones_like(knobs), 1.0 / knobs], axis=1)
    (alpha, beta), *_ = np.linalg.lstsq(a, costs, rcond=None)
    if alpha < 0:
        alpha = 0.0
        beta = max(beta_min, float(np.sum(costs / knobs) / np.sum(1.0 / knobs**2)))
    elif beta < beta_min:
        beta = beta_min
        alpha = max(0.0, float(np.mean(costs - beta / knobs)))
    return float(alpha), float(beta)


def _best(strategy: str, knob: str | None, grid: np.ndarray, bias_of, cost_of,
          s: dict[str, float], target: float, half_disks: float,
          time_err: float = 0.0, max_cpd: int | None = None) -> Candidate:
    """The knob of ``grid`` (rounded to two digits, as advised) and the period length, at most
    ``max_cpd`` (default: the longest ``simulate`` runs), that meet ``target`` in the least
    time (``time_err``: the relative error of ``cost_of``)."""
    cap = MAX_COLLISIONS_PER_DISK if max_cpd is None else max_cpd
    best, reach, too_long = None, math.inf, False
    for k in sorted({float(f"{k:.2g}") for k in grid}):
        bias = {q: bias_of(q, k) for q, *_ in _STRESSES}
        reach = min(reach, max(math.hypot(bias[q], math.sqrt(s[q] / cap))
                               for q, *_ in _STRESSES))
        if max(bias.values()) >= target:
            continue
        cpd = max(s[q] / (target**2 - bias[q] ** 2) for q, *_ in _STRESSES)
        if not cpd <= cap:
            too_long = True
            continue
        cpd = min(_round_up(max(cpd, MIN_CPD)), cap)
        wall = PERIODS * cpd * half_disks * cost_of(k)
        if best is None or wall < best[0]:
            errs = {q: math.sqrt(s[q] / cpd) for q, *_ in _STRESSES}
            worst = max((math.hypot(bias[q], errs[q]), q) for q, *_ in _STRESSES)[1]
            best = (wall, k, cpd, bias[worst], errs[worst])
    if best is None:
        at = "" if knob is None else f" at every {knob} tried"
        note = (f"the target needs periods longer than simulate runs ({cap:,} collisions per "
                f"disk){at}: its least error within them is {reach:.3g}" if too_long else
                f"its bias exceeds the target{at}")
        return Candidate(strategy, knob, None, None, math.nan, math.nan, math.inf, math.inf,
                         note=note, reach=reach)
    wall, k, cpd, b, se = best
    return Candidate(strategy, knob, None if knob is None else k, cpd, b, se,
                     math.hypot(b, se), wall, time_err=time_err, reach=reach)


def _round_up(x: float) -> int:
    """x rounded up to two significant digits."""
    p = 10 ** max(0, int(math.floor(math.log10(x))) - 1)
    return int(math.ceil(x / p) * p)


def _noise(near: list[dict[str, Any]],
           notes: dict[str, str] | None = None) -> tuple[dict[str, float], dict[str, Any]]:
    """The variance term s^2 of each stress from the pilots ``near`` the exact answer: the
    larger of their batch errors' and of the scatter of their whole periods, times the upper
    one-sigma bound of a sample variance (relative error sqrt(2 / dof)), as the bias takes its
    slope's: the pilots' few periods do not undersell it. Also what the model prints.
    ``notes``: why pilots did not run, said when none measured."""
    s2 = {q: [x for r in near for x in r[f"{q}_s2"] if math.isfinite(x)]
          for q, *_ in _STRESSES}
    if not all(s2.values()):
        why = "".join(f"; {k}: {v}" for k, v in (notes or {}).items())
        raise ParameterError(f"the pilots measured no stress: no strategy runs this scene{why}")
    batch = {q: float(np.mean(v)) for q, v in s2.items()}
    block, dof = {}, 0
    for q, *_ in _STRESSES:
        parts = [r[f"{q}_block"] for r in near if math.isfinite(r[f"{q}_block"][0])]
        dof = sum(n for _, n in parts)
        block[q] = sum(x for x, _ in parts) / dof if dof > 0 else 0.0
    margin = 1.0 + math.sqrt(2.0 / dof) if dof > 0 else 2.0
    s = {q: margin * max(batch[q], block[q]) for q, *_ in _STRESSES}
    return s, {"s": {q: math.sqrt(v) for q, v in s.items()}, "margin": margin,
               "s_batches": {q: math.sqrt(v) for q, v in batch.items()},
               "s_periods": {q: math.sqrt(v) for q, v in block.items()}}


def _fit_ladder(event: dict | None, pts: list, knob: str,
                beta_min: float = 0.0) -> dict[str, Any]:
    """A ladder's bias slopes (relative, with their errors; through the event-driven pilot at
    knob 0 where there is one) and its cost per collision ``alpha + beta / knob`` (beta at
    least ``beta_min``)."""
    pts_all = ([(0.0, event)] if event is not None else []) + pts
    x = np.array([k for k, _ in pts_all])
    out: dict[str, Any] = {"knob": knob, "slope": {}, "slope_err": {}}
    for q, *_ in _STRESSES:
        y = np.array([p[q] for _, p in pts_all])
        e = np.array([p[f"{q}_err"] for _, p in pts_all])
        e = np.where(np.isfinite(e), e, np.nanmax(np.append(e, 1e-3 * abs(y).max())))
        c0, c1, c1_err = _line(x, y, e)
        out["slope"][q] = c1 / c0
        out["slope_err"][q] = c1_err / abs(c0)
    kx = np.array([k for k, _ in pts])
    out["alpha"], out["beta"] = _cost_fit(kx, np.array([p["cost"] for _, p in pts]), beta_min)
    out["range"] = (float(kx.min()), float(kx.max()))
    # The relative error of a timed cost, as one pilot point measures it.
    out["cost_err"] = float(math.sqrt(np.mean([p["cost_err"] ** 2 for _, p in pts])))
    return out


def advise(scene: Scene | None = None, *, target: float = 0.01, seeds: int = 2,
           pilot_collisions_per_disk: int = 500, pilot_tolerances=None,
           soft: bool = True, threads: int | None = None, **scene_kwargs: Any) -> Advice:
    """Find the strategy, knob and period length that reach ``target`` on ``scene`` fastest.

    Parameters
    ----------
    scene : Scene, optional
        The scene (or its fields as keywords). Its strategy and knobs are what is chosen; its
        physics (nu, e, L, contact law, sizes, gamma) is kept, and so are the knobs of its own
        strategy for that strategy's ladder (an event-driven scene's ``tc``).
    target : float
        Relative accuracy wanted on the total T11, T22 and -T21: the root-mean-square error
        (bias and standard error together) of each, 1e-4 < target < 0.5.
    seeds : int
        Pilot runs per ladder point (seeds ``scene.seed`` onwards), 1 to 16.
    pilot_collisions_per_disk : int
        Period length of the pilots (3 periods each), 20 to 10^5.
    pilot_tolerances : sequence of float, optional
        The overlap tolerances piloted, with each rule (at least two different ones, each in
        (0, 0.1]); by default ``PILOT_TOLERANCES`` times the scene's classic tolerance.
    soft : bool
        Consider soft disks (piloted for their bias only when they could win).
    threads : int, optional
        Threads of the pilots, and so of the runs the prediction is for; checked as
        ``simulate`` checks it, before any pilot.

    Returns
    -------
    Advice
        ``print(advice)`` explains it; ``advice.run()`` or ``simulate(scene, accuracy=target)``
        runs it. Its period length is one ``simulate`` runs (at most
        ``granshear.run.MAX_COLLISIONS_PER_DISK`` collisions per disk).

    Raises
    ------
    ParameterError
        For an option out of range (before any pilot), and for a target no strategy reaches
        within the longest period ``simulate`` runs: the message gives the least error one
        reaches within it (rather than an advice that misses the target).
    """
    import pandas as pd

    scene = as_scene(scene, scene_kwargs, advise)
    check_gamma(scene)
    target = check_target("target", target)
    seeds = int_option("seeds", seeds, 1, 16)
    soft = bool_option("soft", soft)
    cpd = int_option("pilot_collisions_per_disk", pilot_collisions_per_disk, 20, 10**5)
    # Before any pilot: a pilot's ParameterError is taken as its strategy not running here.
    threads = check_threads(threads)
    if pilot_tolerances is None:
        classic = scene.with_strategy("overlap", tolerance=None).tolerance
        assert classic is not None  # an overlap scene's tolerance=None is the classic value
        pilot_tolerances = [min(0.1, m * classic) for m in PILOT_TOLERANCES]
    tols = sorted(set(check_numbers("pilot_tolerances", pilot_tolerances,
                                    ": at least two tolerances, each in (0, 0.1]")))
    if len(tols) < 2 or not all(0 < t <= 0.1 for t in tols):
        raise ParameterError(f"pilot_tolerances = {pilot_tolerances!r}: at least two "
                             "tolerances, each in (0, 0.1]")
    if not scene.steady_possible:
        raise ParameterError(f"e = {scene.e}: elastic disks heat for ever, so no run has a "
                             "steady state to be accurate about")

    t0 = time.perf_counter()
    rows: list[dict[str, Any]] = []
    notes: dict[str, str] = {}

    def pilot(specs: dict[tuple[str, float], dict[str, Any]]) -> dict[tuple, dict[str, Any]]:
        """The pilot points of ``scene`` with each spec's changes, keyed (ladder, knob), in
        rounds: the first seed of every spec, then the next, so that a slow spell of the
        machine falls on every ladder alike (their timed costs are compared). A spec the scene
        refuses has no point; its reason goes to ``notes``."""
        scenes: dict[tuple, Scene] = {}
        for key, changes in specs.items():
            try:
                scenes[key] = scene.with_strategy(**changes)
            except ParameterError as err:
                notes[key[0]] = f"not available for this scene: {err}"
        runs: dict[tuple, list] = {key: [] for key in scenes}
        for s in range(seeds):
            for key in list(runs):
                try:
                    runs[key].append(_pilot(dataclasses.replace(scenes[key],
                                                                seed=scene.seed + s),
                                            cpd, threads))
                except ParameterError as err:
                    notes[key[0]] = f"not available for this scene: {err}"
                    del runs[key]
        points = {key: _point(done) for key, done in runs.items()}
        rows.extend(dict(strategy=label, knob=knob, **p) for (label, knob), p in points.items())
        return points

    points = pilot({("event", 0.0): dict(strategy="event")}
                   | {(label, t): dict(strategy="overlap", tolerance=t, correction=correction)
                      for label, (_, correction) in _LADDERS.items() for t in tols})
    event = points.get(("event", 0.0))
    ladders = {label: [(t, points[label, t]) for t in tols if (label, t) in points]
               for label in _LADDERS}
    # The noise of the pilots nearest the exact answer (the event-driven one and each
    # ladder's finest): a coarse knob's flow fluctuates less (at nu = 0.6 a tolerance of 2%
    # gives half the scatter), and the advised runs are at fine knobs.
    near = ([event] if event is not None else []) + [min(pts, key=lambda tp: tp[0])[1]
                                                     for pts in ladders.values() if pts]
    s, noise = _noise(near, notes)
    half = scene.n_disks / 2.0
    model: dict[str, Any] = {"ladders": {}, "seeds": seeds, **noise}

    candidates: list[Candidate] = []
    for label, pts in ladders.items():
        if len(pts) < 2:
            candidates.append(Candidate(label, "tolerance", None, None, math.nan, math.nan,
                                        math.inf, math.inf,
                                        note=notes.get(label, "fewer than two pilots ran")))
            continue
        # A corrected step does all a classic one does: its cost per step (beta) is at least
        # the classic rule's, though the pilots' tolerances may be too few to show it (at
        # nu = 0.6 its cost per collision is flat from 2% to 0.5%, its work per collision
        # hiding the steps).
        beta_min = (model["ladders"].get("overlap", {}).get("beta", 0.0)
                    if label == "overlap+contact_time" else 0.0)
        f = model["ladders"][label] = _fit_ladder(event, pts, "tolerance", beta_min)
        lo, hi = f["range"]
        grid = np.geomspace(lo / 10, hi, 121)
        candidates.append(_best(
            label, "tolerance", grid,
            lambda q, k, f=f: (abs(f["slope"][q]) + f["slope_err"][q]) * k,
            lambda k, f=f: f["alpha"] + f["beta"] / k, s, target, half, f["cost_err"]))
    if event is not None:
        model["event"] = {"cost": event["cost"], "cost_err": event["cost_err"]}
        candidates.append(_best("event", None, np.array([0.0]), lambda q, k: 0.0,
                                lambda k: event["cost"], s, target, half, event["cost_err"]))
    else:
        candidates.append(Candidate("event", None, None, None, math.nan, math.nan, math.inf,
                                    math.inf, note=notes["event"]))
    if soft:
        candidates.append(_soft(scene, target, seeds, cpd, threads, s, half, event,
                                min(c.wall_time for c in candidates), pilot, model, notes))
    candidates = _pick(candidates)
    pick = candidates[0]
    if not math.isfinite(pick.wall_time):
        closest = min(candidates, key=lambda c: c.reach if math.isfinite(c.reach) else math.inf)
        least = (f"; the least error within it is {closest.reach:.3g} ({closest.strategy})"
                 if math.isfinite(closest.reach) else "")
        raise ParameterError(
            f"target = {target}: no strategy reaches it on this scene within the longest "
            f"period simulate runs ({MAX_COLLISIONS_PER_DISK:,} collisions per disk){least}: "
            "try a "
            "larger target")
    advised = _scene_of(scene, pick)
    warnings = []
    if scene.real_nu >= DENSE_INELASTIC[0] and scene._e <= DENSE_INELASTIC[1] and scene.tc is None:
        warnings.append(
            "dense and strongly inelastic: the event-driven pilot, the bias's anchor, uses the "
            "default TC time, up to 2% off in such flows (docs/dense_inelastic.md); give the "
            "scene strategy='event', tc=1e-8 (the event-driven ladder keeps it) for an "
            "anchor that has converged")
    return Advice(warnings=tuple(warnings), scene=advised, target=float(target),
                  collisions_per_disk=int(pick.collisions_per_disk or 0),
                  predicted_error=pick.error, predicted_wall_time=pick.wall_time,
                  candidates=tuple(candidates),
                  pilots=pd.DataFrame([{k: v for k, v in r.items()
                                        if not k.endswith(("_s2", "_block"))}
                                       for r in rows]),
                  pilot_wall_time=time.perf_counter() - t0, model=model)


def _soft(scene: Scene, target: float, seeds: int, cpd: int, threads: int | None,
          s: dict[str, float], half: float, event: dict | None, best_wall: float, pilot,
          model: dict, notes: dict) -> Candidate:
    """Soft disks: their cost at the coarsest knob first (one short run); their bias only when,
    with no bias at all, they could beat ``best_wall``."""
    frac = PILOT_SOFT_FRACTION
    soft: dict[str, Any] = dict(strategy="soft", contact_time=frac * scene.free_time)
    try:
        probe = _pilot(scene.with_strategy(**soft), max(20, cpd // 10), threads)
    except ParameterError as err:
        return Candidate("soft", "contact_time/t_free", None, None, math.nan, math.nan,
                         math.inf, math.inf, note=f"not available for this scene: {err}")
    cost = _cost_per_collision(probe.periods[1:])
    floor = PERIODS * _round_up(max(max(s.values()) / target**2, MIN_CPD)) * half * cost
    if floor > best_wall:
        return Candidate("soft", "contact_time/t_free", None, None, math.nan, math.nan,
                         math.inf, math.inf,
                         note=f"pruned: at t_c = {frac:g} t_free, with no bias at all, it would "
                              f"take {floor:.3g} s, more than the best pick's {best_wall:.3g} s")
    point = pilot({("soft", frac): soft}).get(("soft", frac))
    if point is None or event is None:
        return Candidate("soft", "contact_time/t_free", None, None, math.nan, math.nan,
                         math.inf, math.inf,
                         note=notes.get("soft", "no event-driven pilot to measure its bias"))
    slope = {q: abs(point[q] / event[q] - 1.0) / frac
             + math.hypot(point[f"{q}_err"] / point[q], event[f"{q}_err"] / event[q]) / frac
             for q, *_ in _STRESSES}
    beta = point["cost"] * frac
    model["soft"] = {"slope": slope, "beta": beta}
    return _best("soft", "contact_time/t_free", np.geomspace(frac / 16, frac, 41),
                 lambda q, k: slope[q] * k, lambda k: beta / k, s, target, half,
                 point["cost_err"])


def _scene_of(scene: Scene, pick: Candidate) -> Scene:
    if pick.strategy == "event":
        return scene.with_strategy("event")
    if pick.strategy == "soft":
        assert pick.value is not None  # a ladder's pick (finite wall time) has its knob's value
        return scene.with_strategy("soft", contact_time=float(pick.value) * scene.free_time)
    correction = _LADDERS[pick.strategy][1]
    return scene.with_strategy("overlap", tolerance=pick.value, correction=correction)
