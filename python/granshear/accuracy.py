"""What accuracy costs in time: every strategy's accuracy knob against the exact reference.

``accuracy_cost(scene)`` runs the overlap method over a ladder of tolerances (with the paper's
classic rule and with the contact-time correction), soft disks over a ladder of contact times
and the exact event-driven reference, each with several seeds, on the same scene; it returns a
table of wall time and stresses, with each stress's deviation from the reference, each ladder's
value extrapolated to a zero knob with its error (the best estimate where no exact strategy
runs), and draws the accuracy-cost front.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .checks import MAX_SEEDS, check_numbers, int_option
from .contact import Rough
from .errors import ParameterError
from .run import check_gamma, check_protocol, check_threads, simulate
from .scene import Scene, as_scene

__all__ = ["AccuracyCost", "accuracy_cost", "extrapolate", "TOLERANCES", "CONTACT_FRACTIONS",
           "CORRECTIONS"]

#: Overlap tolerances (fractions of d) of the default ladder.
TOLERANCES = (0.04, 0.02, 0.01, 0.005, 0.0025)
#: Soft-disk contact times of the default ladder, as fractions of the mean free time.
CONTACT_FRACTIONS = (0.08, 0.04, 0.02, 0.01)
#: The overlap method's rules, each run over the tolerance ladder: the paper's classic rule
#: (None) and the contact-time correction.
CORRECTIONS = (None, "contact_time")
#: The stresses compared: name, part, (i, j), sign.
_QUANTITIES = (("T11", "total", (0, 0), 1.0), ("T22", "total", (1, 1), 1.0),
               ("-T21", "total", (1, 0), -1.0), ("coll_T11", "collisional", (0, 0), 1.0),
               ("kin_T11", "kinetic", (0, 0), 1.0))


@dataclass(frozen=True)
class AccuracyCost:
    """The accuracy-cost table of one scene: one row per (strategy, knob); ``extrapolated``:
    one row per ladder (strategy), each stress extrapolated to a zero knob with its error."""

    scene: Scene
    table: Any  # pandas.DataFrame
    reference: str
    extrapolated: Any = None  # pandas.DataFrame

    def __str__(self) -> str:
        cols = ["strategy", "knob", "value", "wall_time"] + [
            c for q, *_ in _QUANTITIES for c in (q, f"{q}_dev")]
        out = self.table[cols].to_string(index=False, float_format=lambda v: f"{v:.4g}")
        if self.extrapolated is not None and not self.extrapolated.empty:
            ext = ["strategy"] + [c for q in ("T11", "T22", "-T21")
                                  for c in (q, f"{q}_err", f"{q}_dev")]
            out += "\n\nextrapolated to a zero knob (line through the 3 smallest):\n"
            out += self.extrapolated[ext].to_string(index=False,
                                                    float_format=lambda v: f"{v:.4g}")
        return out

    def plot(self, *, ax=None, path=None):
        """Largest |relative deviation| from the reference against wall time per run (log-log),
        one line per strategy; the knob's value labels each point."""
        from .plot.accuracy import accuracy_front

        return accuracy_front(self, ax=ax, path=path)


def _runs(scene: Scene, seeds: int, **kw: Any) -> list:
    return [simulate(dataclasses.replace(scene, seed=s), progress=False, **kw)
            for s in range(1, seeds + 1)]


def _row(strategy: str, knob: str, value: float | None, runs: list) -> dict[str, Any]:
    row: dict[str, Any] = dict(strategy=strategy, knob=knob, value=value, seeds=len(runs),
                               wall_time=float(np.mean([r.wall_time for r in runs])),
                               steady=all(r.steady for r in runs))
    for name, part, (i, j), sign in _QUANTITIES:
        v = np.array([sign * getattr(r.stress, part)[i, j] for r in runs])
        row[name] = float(v.mean())
        row[f"{name}_err"] = float(v.std(ddof=1) / math.sqrt(len(v))) if len(v) > 1 else math.nan
    return row


def _strategy_label(correction: str | None) -> str:
    return "overlap" if correction is None else f"overlap+{correction}"


def extrapolate(knob: Any, value: Any, err: Any, *, points: int = 3) -> tuple[float, float]:
    """The value at knob -> 0 of a ladder, and its standard error: a straight line through the
    ``points`` smallest knobs (both rules' errors are first order in the tolerance, the classic
    one's much larger), weighted by 1/err^2 where every error is known; its error from the
    fit's covariance, scaled up by the scatter about the line where that exceeds the errors.
    ``knob``, ``value`` and ``err`` are sequences of numbers of one length, NaN where unknown.
    NaN if fewer than two points are finite or their knobs are all one (an error of NaN for
    two points without errors)."""
    points = int_option("points", points, 2, why=" (a line needs two)")
    x, y, e = (np.array(check_numbers(name, a, ": one number per point of the ladder, NaN "
                                      "where unknown"))
               for name, a in (("knob", knob), ("value", value), ("err", err)))
    if not len(x) == len(y) == len(e):
        raise ParameterError(f"knob, value and err must have one length (one number per point "
                             f"of the ladder), got {len(x)}, {len(y)} and {len(e)}")
    keep = np.isfinite(x) & np.isfinite(y)
    x, y, e = x[keep], y[keep], e[keep]
    order = np.argsort(x)[:points]
    x, y, e = x[order], y[order], e[order]
    if len(x) < 2 or np.ptp(x) == 0.0:
        return math.nan, math.nan
    weighted = bool(np.all(np.isfinite(e)) and np.all(e > 0))
    # The fit in units of the data (the knob over its largest, the values and errors over
    # theirs), where no square over- or underflows; the intercept is the same. The weights are
    # relative to the smallest error, and ``unit`` is that error squared, in the values' unit.
    sy = max(float(np.abs(y).max()), float(e.max()) if weighted else 0.0) or 1.0
    x, y = x / np.abs(x).max(), y / sy
    w, unit = ((e.min() / e) ** 2, (e.min() / sy) ** 2) if weighted else (np.ones_like(x), 1.0)
    a = np.stack([np.ones_like(x), x], axis=1)
    cov = np.linalg.inv(a.T @ (w[:, None] * a))
    coef = cov @ a.T @ (w * y)
    dof = len(x) - 2
    if dof > 0:
        # The fit's own scatter, where it exceeds the errors (chi^2 per degree of freedom).
        chi2 = float(np.sum(w * (y - a @ coef) ** 2)) / dof
        cov = cov * (max(chi2, unit) if weighted else chi2)
    elif not weighted:
        return float(coef[0]) * sy, math.nan  # two points without errors: no error to give
    else:
        cov = cov * unit
    return float(coef[0]) * sy, float(math.sqrt(cov[0, 0])) * sy


def _extrapolations(table: Any) -> Any:
    import pandas as pd

    rows = []
    for strategy, part in table[table["strategy"] != "event"].groupby("strategy", sort=False):
        row: dict[str, Any] = dict(strategy=strategy, knob=part["knob"].iloc[0],
                                   points=min(3, len(part)))
        for name, *_ in _QUANTITIES:
            row[name], row[f"{name}_err"] = extrapolate(part["value"], part[name],
                                                        part[f"{name}_err"])
        rows.append(row)
    return pd.DataFrame(rows)


def accuracy_cost(scene: Scene | None = None, *, tolerances=TOLERANCES,
                  corrections=CORRECTIONS, contact_fractions=None, seeds: int = 3,
                  collisions_per_disk: int = 500, max_periods: int = 6, threads: int = 1,
                  reference: str = "event", **scene_kwargs: Any) -> AccuracyCost:
    """Run every strategy over its accuracy ladder on one scene.

    Parameters
    ----------
    scene : Scene, optional
        The scene (or its fields as keywords); its ``strategy`` and knobs are overridden.
    tolerances : sequence of float
        Overlap tolerances (fractions of d) to run, each one the scene takes
        (0 < tolerance <= 0.1); empty for no overlap ladder.
    corrections : sequence of {None, "contact_time"}
        The overlap rules to run the tolerances with (strategy ``"overlap"`` for the classic
        rule, ``"overlap+contact_time"`` for the corrected one): a sequence, so
        ``("contact_time",)`` for the corrected rule alone; empty for no overlap ladder.
    contact_fractions : sequence of float, optional
        Soft-disk contact times, as fractions of the kinetic theory's mean free time; by
        default ``CONTACT_FRACTIONS``, or none where soft disks do not apply (rough disks);
        empty for no soft ladder. At least one ladder (overlap or soft) must be left.
    seeds : int
        Seeds per point, 1 to ``MAX_SEEDS`` (mean and standard error across seeds, which needs
        2).
    threads : int
        Threads per run (1 keeps wall times comparable between strategies).
    reference : {"event", "overlap"}
        What deviations are measured from: the exact event-driven strategy, or (where it is not
        available) the smallest overlap tolerance.

    Returns
    -------
    AccuracyCost
        ``table``: a pandas DataFrame with one row per (strategy, knob): wall time per run,
        T11, T22, -T21 (total), collisional and kinetic T11, each with its standard error,
        and ``<q>_dev``, the relative deviation from the reference. ``extrapolated``: each
        ladder's stresses extrapolated to a zero knob (:func:`extrapolate`), with their errors
        and deviations from the reference.
    """
    import pandas as pd

    scene = as_scene(scene, scene_kwargs, accuracy_cost)
    check_gamma(scene)
    int_option("seeds", seeds, 1, MAX_SEEDS, why=" (errors need 2)")
    check_protocol(collisions_per_disk, max_periods)
    check_threads(threads)
    if reference not in ("event", "overlap"):
        raise ParameterError(f"reference = {reference!r} is not one of 'event', 'overlap'")
    tolerances = check_numbers(
        "tolerances", tolerances,
        ": overlap tolerances, each in (0, 0.1] (a fraction of d); () for none")
    if isinstance(corrections, (str, bytes)) or not isinstance(corrections, Iterable):
        raise ParameterError(f"corrections = {corrections!r} must be a sequence of overlap "
                             f"rules, each one of {CORRECTIONS} (None the classic rule): "
                             "('contact_time',) for the corrected one alone")
    corrections = tuple(corrections)
    if contact_fractions is None:
        contact_fractions = () if isinstance(scene.contact, Rough) else CONTACT_FRACTIONS
    contact_fractions = check_numbers(
        "contact_fractions", contact_fractions,
        ": soft-disk contact times over the mean free time, each > 0; () for none")
    if reference == "overlap" and not (tolerances and corrections):
        raise ParameterError("reference = 'overlap' needs tolerances and a correction")
    if not (tolerances and corrections or contact_fractions):
        raise ParameterError(f"tolerances = {tolerances}, corrections = {corrections} and "
                             f"contact_fractions = {contact_fractions}: no ladder to run; "
                             "give tolerances and corrections (overlap) or contact_fractions "
                             "(soft disks)")

    def knob_scene(name: str, given: Any, strategy: str, **knobs: Any) -> Scene:
        try:
            return scene.with_strategy(strategy, **knobs)
        except ParameterError as err:
            raise ParameterError(f"{name} = {given!r}: {err}") from err

    # Every point's scene first: a knob the scene refuses is an error before any run.
    t_free = scene.free_time
    for c in corrections:
        knob_scene("corrections", corrections, "overlap", correction=c)
    ladders = [(_strategy_label(c), "tolerance", tol,
                knob_scene("tolerances", tolerances, "overlap", tolerance=tol, correction=c))
               for c in corrections for tol in tolerances]
    ladders += [("soft", "contact_time/t_free", frac,
                 knob_scene("contact_fractions", contact_fractions, "soft",
                            contact_time=frac * t_free))
                for frac in contact_fractions]
    if reference == "event":
        ladders.append(("event", "exact", None, scene.with_strategy("event")))
    run_kw = dict(collisions_per_disk=collisions_per_disk, max_periods=max_periods,
                  threads=threads)
    rows = [_row(label, knob, value, _runs(sc, seeds, **run_kw))
            for label, knob, value, sc in ladders]
    if reference == "event":
        ref = rows[-1]
    else:
        ref = min(rows[:len(tolerances)], key=lambda r: r["value"])
    for row in rows:
        for name, *_ in _QUANTITIES:
            row[f"{name}_dev"] = row[name] / ref[name] - 1.0
        row["max_dev"] = max(abs(row[f"{q}_dev"]) for q in ("T11", "T22", "-T21"))
    table = pd.DataFrame(rows)
    extrapolated = _extrapolations(table)
    for name, *_ in _QUANTITIES:
        extrapolated[f"{name}_dev"] = extrapolated[name] / ref[name] - 1.0
    return AccuracyCost(scene=scene, table=table, reference=reference,
                        extrapolated=extrapolated)
