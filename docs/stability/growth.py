"""How fast a band grows where uniform shear breaks up (issue 17): the band amplitude per batch
from the start of the run, against strain, and its growth rate per unit strain.

    python docs/stability/growth.py [--seeds 4] [--cells NU,E,L ...] [--out FILE.csv]
        [--series FILE.csv]
    python docs/stability/growth.py --plot SERIES.csv ...   # docs/figures/band_growth.png

Periods of 100 collisions per disk (batches of 10, about 10 strain units at nu = 0.1), the
profile measured; the amplitude is the larger of the first Fourier amplitudes (k = 1, 2, 3) of
u - u_imposed over its random level, batch by batch. The growth rate is the slope of
ln(amplitude) against strain over the rise: from the first batch to the first that reaches
half the plateau's logarithm above it (the plateau: the mean of the last third of the run).
Beside it, the exponent p of a power law ratio ~ strain^p over the same rise: an instability
grows exponentially (p rising with the strain), while a weakly damped mode driven by the
fluctuations grows like a random walk (p = 1/2) towards a level that does not grow with the
cell. The kinetic theory's rate of the same mode is
``gs.theory.stability(nu, e, L).layering_rate``. Every batch goes to ``--series``.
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


def power(strain: np.ndarray, ratio: np.ndarray) -> float:
    """Exponent p of ratio ~ strain^p over the first half of the run."""
    n = max(2, len(strain) // 2)
    return float(np.polyfit(np.log(strain[:n]), np.log(np.maximum(ratio[:n], 1e-12)), 1)[0])


def plot(series: list[Path], path: Path) -> None:
    """Band amplitude over its random level against strain, every run (log axes)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    df = pd.concat([pd.read_csv(f) for f in series], ignore_index=True)
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for i, ((nu, e, L), g) in enumerate(df.groupby(["nu", "e", "L"])):
        for k, (_, run) in enumerate(g.groupby("seed")):
            ax.plot(run["strain"], run["ratio"], color=f"C{i}", lw=0.8,
                    label=f"nu = {nu:g}, e = {e:g}, L/d = {L:g}" if k == 0 else None)
    ax.axhline(5.0, color="0.5", lw=0.8, ls=":")
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set(xscale="log", yscale="log", xlabel="strain gamma t",
           ylabel="band amplitude / random level",
           title="Mean-flow band from the start (batches of 10 collisions per disk)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--cells", nargs="+", default=[f"{nu},{e},{L}" for nu, e, L in CELLS],
                    metavar="NU,E,L")
    ap.add_argument("--out", type=Path, default=Path("docs/stability/growth.csv"))
    ap.add_argument("--series", type=Path, default=Path("docs/stability/growth_series.csv"))
    ap.add_argument("--plot", nargs="+", type=Path, default=None, metavar="SERIES.csv",
                    help="run nothing: draw these series into docs/figures/band_growth.png")
    a = ap.parse_args()
    if a.plot:
        plot(a.plot, Path("docs/figures/band_growth.png"))
        return
    rows, series = [], []
    for nu, e, L in (tuple(float(x) for x in c.split(",")) for c in a.cells):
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
            series += [dict(nu=nu, e=e, L=L, seed=seed, strain=float(t), ratio=float(x),
                            band_u=float(np.max(u)))
                       for t, x, u in zip(h.batch_time, ratio, h.batch_u_modes, strict=True)]
            rows.append(dict(nu=nu, e=e, L=L, seed=seed, batches=len(ratio),
                             strain=float(h.batch_time[-1]), first_ratio=float(ratio[0]),
                             plateau_ratio=float(np.mean(ratio[-max(1, len(ratio) // 3):])),
                             growth_rate=slope, rise_strain=span,
                             power=power(h.batch_time, ratio),
                             theory_rate_n1=float(theory.layering_rate[0]),
                             theory_largest=float(theory.growth_rate),
                             wall_time=time.perf_counter() - t0))
            print(rows[-1], flush=True)
    df = pd.DataFrame(rows)
    df.to_csv(a.out, index=False)
    pd.DataFrame(series).to_csv(a.series, index=False)
    g = df.groupby(["nu", "e", "L"])
    print(g[["growth_rate", "power", "rise_strain", "first_ratio", "plateau_ratio",
             "theory_rate_n1"]]
          .agg(["mean", "sem"]).to_string())


if __name__ == "__main__":
    main()
