"""Hopkins & Louge's nu = 0.1, e = 0.2, L/d = 166.53 row: stresses and the five microstructure
metrics over several seeds beside the paper's, the two pictures, and the cost of measuring.

    python docs/scripts/microstructure.py [--seeds 4] [--out docs/figures]
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

import granshear as gs
from granshear.validate import paper_rows

SCENE = dict(nu=0.1, e=0.2, L=gs.CLASSIC_L[256])
METRICS = (("lambda_d", "lambda_d", 1.0), ("alpha_deg", "alpha_deg", 1.0),
           ("F2max", "F2max", 1.0), ("A025", "A025_x1e3", 1e3), ("PF025", "PF025_pct", 100.0))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--out", type=Path, default=Path("docs/figures"))
    args = ap.parse_args()
    paper = next(r for r in paper_rows() if r["L_over_d"] == 167)
    runs = [gs.simulate(**SCENE, seed=s, measure=("stress", "spectrum"), progress=False)
            for s in range(1, args.seeds + 1)]
    print(f"nu = 0.1, e = 0.2, L/d = 166.53 (J = {runs[0].n_disks}), {args.seeds} seeds; "
          f"wall per run {np.mean([r.wall_time for r in runs]):.1f} s")
    print(f"{'quantity':>12} {'granshear':>18} {'paper':>14}")
    for name, col, scale in METRICS:
        v = np.array([r.spectrum.metrics[name] for r in runs]) * scale
        err = paper.get(col.replace("lambda_d", "lambda_err").replace("alpha_deg", "alpha_err"))
        ptxt = f"{paper[col]:.3g}" + (f" ± {err:.2g}" if col in ("lambda_d", "alpha_deg") else "")
        print(f"{col:>12} {v.mean():>9.3g} ± {v.std(ddof=1) / math.sqrt(len(v)):<6.2g} {ptxt:>14}")
    from granshear.validate import COLUMNS

    for col, part, i, j, sign in COLUMNS:
        v = np.array([sign * getattr(r.stress, part)[i, j] for r in runs])
        print(f"{col:>12} {v.mean():>9.4f} ± {v.std(ddof=1) / math.sqrt(len(v)):<6.2g} "
              f"{paper[col]:>14.3f}")
    args.out.mkdir(parents=True, exist_ok=True)
    runs[0].plot_snapshot(path=args.out / "snapshot_nu0.1_e0.2_L166.png")
    runs[0].plot_spectrum(path=args.out / "spectrum_nu0.1_e0.2_L166.png")
    # The cost of measuring: the same run with and without the spectrum, alternated.
    walls: dict[bool, list[float]] = {False: [], True: []}
    for _ in range(2):
        for with_spectrum in (False, True):
            m = ("stress", "spectrum") if with_spectrum else ("stress",)
            t0 = time.perf_counter()
            gs.simulate(**SCENE, seed=1, measure=m, progress=False)
            walls[with_spectrum].append(time.perf_counter() - t0)
    a, b = min(walls[False]), min(walls[True])
    print(f"wall time without spectrum {a:.2f} s, with {b:.2f} s: ratio {b / a:.3f}")


if __name__ == "__main__":
    main()
