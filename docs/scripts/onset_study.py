"""The finer size study of issue 17: where uniform shear stops, around each onset, 4 seeds.

Runs through ``gs.size_study`` in parts that each fit a working session. Every part keeps its
runs in a store (``--store``, one Parquet file per run the moment it finishes, running ones
checkpointed every minute), so the same command after a crash or at the next session skips
what is done and resumes the rest. The store's finished runs are committed
(``docs/stability/onset_study/store/part<K>/points``, about 75 kB a run), so a fresh clone
resumes too; the checkpoints of running ones (tens of MB) are not. Periods of 500 collisions
per disk, the paper's protocol.

Parts (the L/d ladders bracket the onsets of docs/size_study.md and the theory's scale):

- A: nu = 0.1, e = 0.2, 0.35, 0.5; L/d = 208, 250, 291, 333, 416, 500; 4 seeds; 4 periods.
- B: nu = 0.1, e = 0.7, 0.9; L/d = 500, 666, 833, 1000; 4 seeds; 4 periods.
- C: nu = 0.3, e = 0.2, 0.35, 0.5; L/d = 333, 416, 500, 666; 4 seeds; 4 periods.
- D1, D2: nu = 0.3, e = 0.5 and 0.9, L/d = 1000 (D1) and 2000 (D2), 1 seed, 8 periods (the
  cells that docs/size_study.md left undecided).
- E: nu = 0.5, e = 0.2, 0.35, 0.5, 0.7, 0.9; L/d = 166.5, 333, 666; 4 seeds; up to 8 periods
  (at nu = 0.5 a period of 500 collisions per disk is short in strain: with 4 the start-up
  was still in the last three periods, and the drift test called the runs not steady).
- F: nu = 0.3, e = 0.7; L/d = 333, 500, 666; 4 seeds; 4 periods (the ladder's one missing
  restitution at nu = 0.3, between part C's e = 0.5 and part D's e = 0.9).

    python docs/scripts/onset_study.py --parts E --workers 1 --threads 1
    python docs/scripts/onset_study.py --combine   # one report from the parts in --out

Each part writes ``--out/part<K>/`` (report.md, runs.csv, table.csv, history.csv, onset.csv,
study.pkl) and appends its wall time to ``--out/wall_times.csv``.
"""

from __future__ import annotations

import argparse
import csv
import os
import time
from pathlib import Path

import granshear as gs

COMMON = dict(collisions_per_disk=500, large_from=1e9, snapshot=False)
PARTS = {
    "A": dict(nu=0.1, e=(0.2, 0.35, 0.5), L=(208.2, 250.0, 291.4, 333.0, 416.3, 500.0),
              seeds=4, max_periods=4),
    "B": dict(nu=0.1, e=(0.7, 0.9), L=(500.0, 666.0, 833.0, 1000.0), seeds=4, max_periods=4),
    "C": dict(nu=0.3, e=(0.2, 0.35, 0.5), L=(333.0, 416.3, 500.0, 666.0), seeds=4,
              max_periods=4),
    "D1": dict(nu=0.3, e=(0.5, 0.9), L=1000.0, seeds=1, max_periods=8, max_workers=1),
    "D2": dict(nu=0.3, e=(0.5, 0.9), L=2000.0, seeds=1, max_periods=8, threads=2,
               max_workers=1),
    "E": dict(nu=0.5, e=(0.2, 0.35, 0.5, 0.7, 0.9), L=(166.53, 333.0, 666.0), seeds=4,
              max_periods=8),
    "F": dict(nu=0.3, e=(0.7,), L=(333.0, 500.0, 666.0), seeds=4, max_periods=4),
}


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return os.uname().machine


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("docs/stability/onset_study"))
    ap.add_argument("--store", type=Path, default=Path("docs/stability/onset_study/store"),
                    help="directory of the per-run store (one subdirectory per part)")
    ap.add_argument("--workers", type=int, default=None, help="local processes")
    ap.add_argument("--scheduler", default=None, help="Dask scheduler address")
    ap.add_argument("--parts", nargs="+", default=[], choices=list(PARTS))
    ap.add_argument("--threads", type=int, default=None,
                    help="threads per run (the results are the same bits whatever the count)")
    ap.add_argument("--combine", action="store_true",
                    help="run nothing: combine the parts already in --out into one report")
    args = ap.parse_args()
    for k in args.parts:
        kw = dict(COMMON, **PARTS[k])
        kw.setdefault("max_workers", args.workers)
        if args.threads is not None:
            kw["threads"] = args.threads
        t0 = time.perf_counter()
        study = gs.size_study(**kw, client=args.scheduler, store=args.store / f"part{k}")
        wall = time.perf_counter() - t0
        out = args.out / f"part{k}"
        study.save(out)
        log = args.out / "wall_times.csv"
        new = not log.exists()
        with open(log, "a", newline="") as f:
            w = csv.writer(f, lineterminator="\n")
            if new:
                w.writerow(["part", "runs", "wall_s", "run_wall_s", "workers", "cpu"])
            # wall_s is this command's; run_wall_s adds up every run's own wall time
            # (runs resumed from the store keep theirs), the part's cost in run time.
            run_wall = float(study.runs["wall_time"].sum())
            w.writerow([k, len(study.runs), f"{wall:.0f}", f"{run_wall:.0f}",
                        kw["max_workers"], _cpu()])
        print(f"part {k}: {len(study.runs)} runs in {wall:.0f} s", flush=True)
    study = gs.SizeStudy.combine_saved([args.out / f"part{k}" for k in PARTS])
    if study is not None:
        study.save(args.out)
        print(study.report())


if __name__ == "__main__":
    main()
