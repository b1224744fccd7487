"""The advisor checked by running it (issue 14): for each scene and target, ``gs.advise`` picks
a strategy, knob and period length; the pick is run 4 times (4 seeds), and the error it
reached (root-mean-square deviation over the runs) is measured against a long event-driven
reference with its own error bar.

    python docs/accuracy/advisor_check.py --part reference   # the references, 4 seeds each
    python docs/accuracy/advisor_check.py --part check       # advise and run every target
    python docs/scripts/accuracy_tables.py                   # the tables of README, docs

Each part appends one row per scene (or per scene and target) to its CSV in --out as soon as
it is done and skips the rows already there, so an interrupted part resumes where it stopped.
One thread throughout, so that wall times compare.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np
import pandas as pd

import granshear as gs

NU = (0.1, 0.3, 0.6)
TARGETS = (0.05, 0.01, 0.003)
E, L = 0.5, 41.63
Q = (("T11", (0, 0), 1.0), ("T22", (1, 1), 1.0), ("-T21", (1, 0), -1.0))


def _append(path: Path, row: dict) -> None:
    df = pd.DataFrame([row])
    df.to_csv(path, mode="a", header=not path.exists(), index=False)


def _done(path: Path, keys: list[str]) -> set:
    if not path.exists():
        return set()
    return set(map(tuple, pd.read_csv(path)[keys].itertuples(index=False)))


def reference(nu: float, seeds: int, cpd: int) -> dict:
    """Event-driven disks, ``seeds`` runs; every period after the first of each run averaged."""
    t0 = time.perf_counter()
    vals = {q: [] for q, *_ in Q}
    for s in range(1, seeds + 1):
        r = gs.simulate(nu=nu, e=E, L=L, seed=s, strategy="event", collisions_per_disk=cpd,
                        max_periods=3, threads=1, progress=False)
        for q, (i, j), sign in Q:
            vals[q].append(np.mean([sign * p.stress.total[i, j] for p in r.periods[1:]]))
    row = dict(nu=nu, e=E, L=L, seeds=seeds, collisions_per_disk=cpd,
               wall_time=time.perf_counter() - t0)
    for q, v in vals.items():
        row[q] = float(np.mean(v))
        row[f"{q}_err"] = float(np.std(v, ddof=1) / math.sqrt(len(v)))
    return row


def check(nu: float, target: float, ref: pd.Series, runs: int) -> dict:
    """Advise once (pilot seeds 101, 102), then run the advice ``runs`` times (seeds 201 on),
    as users would: the root-mean-square deviation from the reference over the runs is the
    error reached, to set beside the predicted one."""
    import dataclasses

    t0 = time.perf_counter()
    advice = gs.advise(gs.Scene(nu=nu, e=E, L=L, seed=101), target=target, threads=1)
    t_advice = time.perf_counter() - t0
    print(advice, flush=True)
    pick = advice.candidates[0]
    results = [gs.simulate(dataclasses.replace(advice.scene, seed=201 + k),
                           collisions_per_disk=advice.collisions_per_disk, threads=1,
                           progress=False) for k in range(runs)]
    row = dict(nu=nu, e=E, L=L, target=target, strategy=pick.strategy, knob=pick.knob,
               value=pick.value, collisions_per_disk=advice.collisions_per_disk,
               predicted_error=advice.predicted_error, predicted_bias=pick.bias,
               predicted_se=pick.se, predicted_wall_time=advice.predicted_wall_time,
               pilot_wall_time=t_advice, runs=runs,
               wall_time=float(np.mean([r.wall_time for r in results])),
               periods=float(np.mean([len(r.periods) for r in results])),
               steady=sum(r.steady for r in results))
    for c in sorted(advice.candidates, key=lambda c: c.strategy):  # each ladder's best
        row[f"{c.strategy}_predicted_wall_time"] = c.wall_time
        row[f"{c.strategy}_value"] = c.value
    rms = []
    for q, (i, j), sign in Q:
        dev = np.array([sign * r.stress.total[i, j] for r in results]) / ref[q] - 1.0
        row[f"{q}_mean_dev"] = float(dev.mean())
        row[f"{q}_rms_dev"] = float(np.sqrt(np.mean(dev**2)))
        row[f"{q}_ref_err"] = ref[f"{q}_err"] / ref[q]
        rms.append(row[f"{q}_rms_dev"])
    row["rms_dev"] = max(rms)
    print({k: row[k] for k in ("nu", "target", "rms_dev", "wall_time")}, flush=True)
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("docs/accuracy/advisor"))
    ap.add_argument("--part", choices=("reference", "check"))
    ap.add_argument("--nu", type=float, nargs="+", default=list(NU))
    ap.add_argument("--targets", type=float, nargs="+", default=list(TARGETS))
    ap.add_argument("--ref-seeds", type=int, default=4)
    ap.add_argument("--ref-cpd", type=int, default=20000)
    ap.add_argument("--runs", type=int, default=4, help="runs of each advice (seeds 201 on)")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    if args.part == "reference":
        path = args.out / "reference.csv"
        done = _done(path, ["nu"])
        for nu in args.nu:
            if (nu,) not in done:
                row = reference(nu, args.ref_seeds, args.ref_cpd)
                _append(path, row)
                print(row, flush=True)
    elif args.part == "check":
        ref = pd.read_csv(args.out / "reference.csv")
        path = args.out / "check.csv"
        done = _done(path, ["nu", "target"])
        for nu in args.nu:
            for target in args.targets:
                if (nu, target) not in done:
                    row = check(nu, target, ref[ref["nu"] == nu].iloc[0], args.runs)
                    _append(path, row)


if __name__ == "__main__":
    main()
