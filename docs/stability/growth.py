"""How fast a band grows where uniform shear breaks up (issue 17): the band amplitude per batch
from the start of the run, against strain, and its growth rate per unit strain.

    python docs/stability/growth.py [--seeds 4] [--out docs/stability/growth.csv]

Periods of 100 collisions per disk (batches of 10, about 10 strain units at nu = 0.1), the
profile measured; the amplitude is the larger of the first Fourier amplitudes (k = 1, 2, 3) of
u - u_imposed over its random level, batch by batch. The growth rate is the slope of
ln(amplitude) against strain over the rise: from the first batch to the first that reaches
half the plateau's logarithm above it (the plateau: the mean of the last third of the run).
The kinetic theory's rate of the same mode is ``gs.theory.stability(nu, e, L).layering_rate``.
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

import granshear as gs

CELLS = ((0.1, 0.2, 416.3), (0.1, 0.2, 500.0), (0.1, 0.5, 416.3), (0.1, 0.5, 500.0))


def rise_rate(strain: np.ndarray, ratio: np.ndarray) -> tuple[float, float]:
    """Slope of ln(ratio) against strain over the rise, and the strain the rise took."""
    logs = np.log(np.maximum(ratio, 1e-12))
    plateau = float(np.mean(logs[-max(1, len(logs) // 3):]))
    half = logs[0] + 0.5 * (plateau - logs[0])
    end = int(np.argmax(logs >= half)) if np.any(logs >= half) else len(logs) - 1
    end = max(end, 1)
    slope = np.polyfit(strain[:end + 1], logs[:end + 1], 1)[0]
    return float(slope), float(strain[end] - strain[0])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--out", type=Path, default=Path("docs/stability/growth.csv"))
    a = ap.parse_args()
    rows = []
    for nu, e, L in CELLS:
        theory = gs.theory.stability(nu=nu, e=e, L=L)
        for seed in range(1, a.seeds + 1):
            t0 = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", gs.NoSteadyStateWarning)
                r = gs.simulate(nu=nu, e=e, L=L, seed=seed, collisions_per_disk=100,
                                max_periods=8, measure=("stress", "profile"), threads=1,
                                progress=False)
            h = r.profile_history
            ratio = np.max(h.batch_u_modes, axis=1) / h.batch_velocity_noise
            slope, span = rise_rate(h.batch_time, ratio)
            rows.append(dict(nu=nu, e=e, L=L, seed=seed, batches=len(ratio),
                             strain=float(h.batch_time[-1]), first_ratio=float(ratio[0]),
                             plateau_ratio=float(np.mean(ratio[-max(1, len(ratio) // 3):])),
                             growth_rate=slope, rise_strain=span,
                             theory_rate_n1=float(theory.layering_rate[0]),
                             theory_largest=float(theory.growth_rate),
                             wall_time=time.perf_counter() - t0))
            print(rows[-1], flush=True)
    df = pd.DataFrame(rows)
    df.to_csv(a.out, index=False)
    g = df.groupby(["nu", "e", "L"])
    print(g[["growth_rate", "rise_strain", "first_ratio", "plateau_ratio", "theory_rate_n1"]]
          .agg(["mean", "sem"]).to_string())


if __name__ == "__main__":
    main()
