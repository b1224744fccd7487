"""The size study of issue 9: stresses, microstructure and shear bands from L/d = 21 to 2,000.

nu = 0.1 and 0.3, e = 0.2, 0.5 and 0.9, L/d = 20.82, 41.63, 83.27, 166.53, 333, 666, 1000,
2000; 4 seeds up to the paper's largest cell, 1 seed from 300 d on; periods of 500 collisions
per disk (the paper's protocol), up to 6 periods where the flow has not settled. The same on the
command line:

    granshear study size --nu 0.1 0.3 --e 0.2 0.5 0.9 \\
        --L 20.82 41.63 83.27 166.53 333 666 1000 2000 \\
        --seeds 4 --seeds-large 1 --large-from 300 \\
        --collisions-per-disk 500 --max-periods 6 --out docs/size_study

on a Dask cluster add ``--scheduler tcp://scheduler-host:8786``. One big run on both cores of
one machine (the L/d = 2000 target of the issue):

    granshear study size --nu 0.1 --e 0.2 --L 2000 --seeds 1 --threads 2 --workers 1 \\
        --collisions-per-disk 500 --max-periods 3 --out docs/size_study/L2000

Run as a script:

    python docs/scripts/size_study.py [--out docs/size_study] [--scheduler ADDRESS]
    python docs/scripts/size_study.py --smoke      # two tiny cells, seconds: checks the path
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import granshear as gs

NU = (0.1, 0.3)
E = (0.2, 0.5, 0.9)
LADDER = gs.study.LADDER
STUDY = dict(seeds=4, seeds_large=1, large_from=300.0, collisions_per_disk=500, max_periods=6)
SMOKE = dict(nu=0.3, e=0.5, L=(10.41, 20.82), seeds=2, seeds_large=1, large_from=15.0,
             collisions_per_disk=30, max_periods=3)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("docs/size_study"))
    ap.add_argument("--scheduler", default=None, help="Dask scheduler address")
    ap.add_argument("--workers", type=int, default=None, help="local processes")
    ap.add_argument("--threads", type=int, default=1, help="threads per run")
    ap.add_argument("--smoke", action="store_true", help="two tiny cells only")
    args = ap.parse_args()
    kw = dict(SMOKE) if args.smoke else dict(nu=NU, e=E, L=LADDER, **STUDY)
    t0 = time.perf_counter()
    study = gs.size_study(**kw, client=args.scheduler, max_workers=args.workers,
                          threads=args.threads)
    print(study.report())
    written = study.save(args.out)
    print(f"{len(study.runs)} runs in {time.perf_counter() - t0:.0f} s; wrote "
          + ", ".join(str(p) for p in written))


if __name__ == "__main__":
    main()
