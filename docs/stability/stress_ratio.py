"""The long-wave law checked on the simulation's own rheology (issue 17): long layering waves
grow where the stress ratio mu = -T21 / T22 rises with nu at fixed e (docs/theory.md). This
measures mu(nu) around the cells of the seeded modes (docs/stability/seeded.py) and its slope,
beside the slope of ``gs.theory.full``'s ratio.

    python docs/stability/stress_ratio.py [--seeds 3] [--L 41.63]
        [--out docs/stability/stress_ratio.csv]

Each point: ``gs.simulate`` (the overlap method's defaults, periods of 500 collisions per disk),
total stresses of the measured period, mean over seeds with its standard error; the slope
d mu / d nu by a centred difference over the three densities of a row, its error from the
seeds' scatter.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd

import granshear as gs

#: (e, the three area fractions) around each seeded cell's nu.
ROWS = ((0.9, (0.45, 0.5, 0.55)), (0.7, (0.45, 0.5, 0.55)), (0.7, (0.55, 0.6, 0.65)),
        (0.5, (0.65, 0.7, 0.75)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--L", type=float, default=41.63)
    ap.add_argument("--out", type=Path, default=Path("docs/stability/stress_ratio.csv"))
    ap.add_argument("--correction", default=None, choices=("contact_time",),
                    help="the overlap method's contact-time correction (default: classic rule)")
    args = ap.parse_args()
    points = {}
    for e, nus in ROWS:
        for nu in nus:
            if (e, nu) in points:
                continue
            mus = []
            t0 = time.perf_counter()
            for seed in range(1, args.seeds + 1):
                scene = gs.Scene(nu=nu, e=e, L=args.L, seed=seed, correction=args.correction)
                r = gs.simulate(scene, threads=1, progress=False)
                T = r.stress.total
                mus.append(-T[1, 0] / T[1, 1])
            full = gs.theory.full(nu=nu, e=e).stress
            points[e, nu] = dict(e=e, nu=nu, mu=float(np.mean(mus)),
                                 mu_err=float(np.std(mus, ddof=1) / np.sqrt(len(mus))),
                                 mu_full=float(-full[1, 0] / full[1, 1]),
                                 wall_s=time.perf_counter() - t0)
            print(points[e, nu], flush=True)
    rows = []
    for e, (a, b, c) in ROWS:
        lo, mid, hi = points[e, a], points[e, b], points[e, c]
        h = c - a
        rows.append(dict(e=e, nu=b, mu=mid["mu"], mu_full=mid["mu_full"],
                         slope=(hi["mu"] - lo["mu"]) / h,
                         slope_err=float(np.hypot(hi["mu_err"], lo["mu_err"]) / h),
                         slope_full=(hi["mu_full"] - lo["mu_full"]) / h))
    df = pd.DataFrame(points.values())
    out = pd.DataFrame(rows)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(args.out.with_name(args.out.stem + "_points.csv"), index=False)
    out.to_csv(args.out, index=False)
    print(out.to_string(index=False))


if __name__ == "__main__":
    main()
