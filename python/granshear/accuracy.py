"""What accuracy costs in time: every strategy's accuracy knob against the exact reference.

``accuracy_cost(scene)`` runs the overlap method over a ladder of tolerances, soft disks over a
ladder of contact times and the exact event-driven reference, each with several seeds, on the
same scene; it returns a table of wall time and stresses, with each stress's deviation from the
reference, and draws the accuracy-cost front.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .run import simulate
from .scene import Scene, mean_free_time

__all__ = ["AccuracyCost", "accuracy_cost", "TOLERANCES", "CONTACT_FRACTIONS"]

#: Overlap tolerances (fractions of d) of the default ladder.
TOLERANCES = (0.04, 0.02, 0.01, 0.005, 0.0025)
#: Soft-disk contact times of the default ladder, as fractions of the mean free time.
CONTACT_FRACTIONS = (0.08, 0.04, 0.02, 0.01)
#: The stresses compared: name, part, (i, j), sign.
_QUANTITIES = (("T11", "total", (0, 0), 1.0), ("T22", "total", (1, 1), 1.0),
               ("-T21", "total", (1, 0), -1.0), ("coll_T11", "collisional", (0, 0), 1.0),
               ("kin_T11", "kinetic", (0, 0), 1.0))


@dataclass(frozen=True)
class AccuracyCost:
    """The accuracy-cost table of one scene: one row per (strategy, knob)."""

    scene: Scene
    table: Any  # pandas.DataFrame
    reference: str

    def __str__(self) -> str:
        cols = ["strategy", "knob", "value", "wall_time"] + [
            c for q, *_ in _QUANTITIES for c in (q, f"{q}_dev")]
        return self.table[cols].to_string(index=False, float_format=lambda v: f"{v:.4g}")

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


def accuracy_cost(scene: Scene | None = None, *, tolerances=TOLERANCES,
                  contact_fractions=CONTACT_FRACTIONS, seeds: int = 3,
                  collisions_per_disk: int = 500, max_periods: int = 6, threads: int = 1,
                  reference: str = "event", **scene_kwargs: Any) -> AccuracyCost:
    """Run every strategy over its accuracy ladder on one scene.

    Parameters
    ----------
    scene : Scene, optional
        The scene (or its fields as keywords); its ``strategy`` and knobs are overridden.
    tolerances : sequence of float
        Overlap tolerances (fractions of d) to run.
    contact_fractions : sequence of float
        Soft-disk contact times, as fractions of the kinetic theory's mean free time.
    seeds : int
        Seeds per point (mean and standard error across seeds).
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
        and ``<q>_dev``, the relative deviation from the reference.
    """
    import pandas as pd

    if scene is None:
        scene = Scene(**scene_kwargs)
    run_kw = dict(collisions_per_disk=collisions_per_disk, max_periods=max_periods,
                  threads=threads)
    rows = []
    for tol in tolerances:
        sc = dataclasses.replace(scene, strategy="overlap", tolerance=float(tol))
        rows.append(_row("overlap", "tolerance", float(tol), _runs(sc, seeds, **run_kw)))
    t_free = mean_free_time(scene.real_nu, min(scene.e, 0.99)) / scene.gamma
    for frac in contact_fractions:
        sc = dataclasses.replace(scene, strategy="soft", contact_time=float(frac) * t_free)
        rows.append(_row("soft", "contact_time/t_free", float(frac),
                         _runs(sc, seeds, **run_kw)))
    if reference == "event":
        sc = dataclasses.replace(scene, strategy="event")
        rows.append(_row("event", "exact", None, _runs(sc, seeds, **run_kw)))
        ref = rows[-1]
    elif reference == "overlap":
        ref = rows[len(tolerances) - 1]
    else:
        raise ValueError(f"reference = {reference!r} is not one of 'event', 'overlap'")
    for row in rows:
        for name, *_ in _QUANTITIES:
            row[f"{name}_dev"] = row[name] / ref[name] - 1.0
        row["max_dev"] = max(abs(row[f"{q}_dev"]) for q in ("T11", "T22", "-T21"))
    return AccuracyCost(scene=scene, table=pd.DataFrame(rows), reference=reference)
