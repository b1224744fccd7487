"""The size study of issue 9: stresses, microstructure and shear bands from L/d = 21 to 2,000.

nu = 0.1 and 0.3, e = 0.2, 0.5 and 0.9, periods of 500 collisions per disk (the paper's
protocol), in three parts that are combined into one report (`SizeStudy.combine`):

1. the ladder L/d = 20.82 ... 1000, 4 seeds up to the paper's largest cell, 1 seed from 300 d
   on, at most 4 periods, one run per core:

       granshear study size --nu 0.1 0.3 --e 0.2 0.5 0.9 \\
           --L 20.82 41.63 83.27 166.53 333 666 1000 --seeds 4 --seeds-large 1 \\
           --large-from 300 --collisions-per-disk 500 --max-periods 4 --out DIR/ladder

2. the issue's target run, nu = 0.1, e = 0.2, L/d = 2000 (509,000 disks), 3 periods (1,500
   collisions per disk) on both cores:

       granshear study size --nu 0.1 --e 0.2 --L 2000 --seeds 1 --threads 2 --workers 1 \\
           --collisions-per-disk 500 --max-periods 3 --out DIR/L2000_target

3. the other L/d = 2000 cells at nu = 0.1 (e = 0.5, 0.9), 3 periods, each on both cores;
4. the L/d = 2000 cells at nu = 0.3 (1.5 million disks; e = 0.2, 0.5, 0.9), 3 periods, each
   on both cores.

On a Dask cluster add ``--scheduler tcp://scheduler-host:8786``.

    python docs/scripts/size_study.py [--out docs/size_study] [--parts 1 2 3 4]
    python docs/scripts/size_study.py --combine    # one report from the parts in --out
    python docs/scripts/size_study.py --smoke      # two tiny cells, seconds: checks the path
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import granshear as gs

NU = (0.1, 0.3)
E = (0.2, 0.5, 0.9)
COMMON = dict(collisions_per_disk=500)
PARTS = {
    1: dict(nu=NU, e=E, L=gs.study.LADDER[:-1], seeds=4, seeds_large=1, large_from=300.0,
            max_periods=4, threads=1),
    2: dict(nu=0.1, e=0.2, L=2000.0, seeds=1, max_periods=3, threads=2, max_workers=1),
    3: dict(nu=0.1, e=(0.5, 0.9), L=2000.0, seeds=1, max_periods=3, threads=2, max_workers=1),
    4: dict(nu=0.3, e=E, L=2000.0, seeds=1, max_periods=3, threads=2, max_workers=1),
}
SMOKE = dict(nu=0.3, e=0.5, L=(10.41, 20.82), seeds=2, seeds_large=1, large_from=15.0,
             collisions_per_disk=30, max_periods=3)


def run_part(k: int, client, workers):
    kw = dict(PARTS[k], **COMMON)
    kw.setdefault("max_workers", workers)
    return gs.size_study(**kw, client=client)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("docs/size_study"))
    ap.add_argument("--scheduler", default=None, help="Dask scheduler address")
    ap.add_argument("--workers", type=int, default=None, help="local processes")
    ap.add_argument("--parts", type=int, nargs="+", default=list(PARTS), choices=list(PARTS))
    ap.add_argument("--smoke", action="store_true", help="two tiny cells only")
    ap.add_argument("--combine", action="store_true",
                    help="run nothing: combine the parts already in --out into one report")
    args = ap.parse_args()
    if args.smoke:
        study = gs.size_study(**SMOKE, client=args.scheduler, max_workers=args.workers)
        print(study.report())
        study.save(args.out)
        return
    for k in [] if args.combine else args.parts:
        t0 = time.perf_counter()
        study = run_part(k, args.scheduler, args.workers)
        wall = time.perf_counter() - t0
        study.save(args.out / f"part{k}")
        print(f"part {k}: {len(study.runs)} runs in {wall:.0f} s", flush=True)
    study = gs.SizeStudy.combine_saved([args.out / f"part{k}" for k in PARTS])
    if study is not None:
        study.save(args.out)
        print(study.report())


if __name__ == "__main__":
    main()
