"""A seeded layering mode (issue 17): its measured growth or decay against the theory's rate.

    python docs/stability/seeded.py [--cells NU,E,L ...] [--seeds 6] [--strain 3000]
        [--out docs/stability/seeded.csv] [--series docs/stability/seeded_series.parquet]
    python docs/stability/seeded.py --analyse [--series FILE.parquet] [--out FILE.csv]
    python docs/stability/seeded.py --plot SERIES.csv ...   # docs/figures/seeded_mode.png

Each run warms a cell up to its steady uniform shear (300 collisions per disk from the seed's
initial state, the overlap method's defaults), puts into it the theory's slowest layering mode
n = 1 (``gs.modes.seed``: its ``nu'``, ``u'``, ``v'`` and ``K'`` together, ``k |u'| = 0.05
gamma``, a 5% modulation of the shear rate), and follows the n = 1 Fourier amplitudes of the
strip fields batch by batch (5 strain units), projected on that mode (``gs.modes``). The
seed's part is the mean over seeds (the thermal part has a random phase: its mean is zero),
over the seed's own amplitude, fitted to ``B exp(s strain)`` from ``--skip`` on (by default
three e-foldings of the next layering mode, a sound wave, so that what the seed put into the
other modes has gone). ``s`` with a jackknife error over the seeds, beside the theory's
eigenvalue. Every run is kept in ``--series`` as it finishes: the same command resumes.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from pathlib import Path

import numpy as np
import pandas as pd

import granshear as gs
from granshear import _core, modes
from granshear.modes import layering_mode

CELLS = ((0.5, 0.9, 60.0), (0.5, 0.9, 131.0), (0.1, 0.2, 166.53), (0.1, 0.2, 333.0))
FIELDS = ("nu", "u", "v", "K11", "K12", "K22")


def seeded_run(nu: float, e: float, L: float, seed: int, strain: float, batch: float,
               amplitude: float, warm: int = 300) -> pd.DataFrame:
    """One run: warm up, seed the slowest layering mode (``gs.modes.seed``), record each
    batch's n = 1 strip fields."""
    scene = gs.Scene(nu=nu, e=e, L=L, seed=seed)
    warmup = _core.Simulation(scene.core_scene(), threads=1)
    warmup.run_collisions(warm * warmup.n_disks)
    mode = layering_mode(nu=nu, e=e, L=L)
    pos, vel = modes.seed(mode, warmup.positions(), warmup.velocities(), amplitude=amplitude,
                          gamma=scene.gamma)
    sim = _core.Simulation(scene.core_scene(), threads=1, positions=pos, velocities=vel,
                           offset=warmup.offset, profile_strips=max(8, round(L / 4)))
    rows = []
    t0, gamma = sim.time, scene.gamma
    rate = warmup.collisions / max(warmup.time, 1e-300)  # collisions per unit time, all disks
    per_batch = max(1, int(rate * batch / gamma))
    while (sim.time - t0) * gamma < strain:
        before = sim.time
        sim.run_collisions(per_batch)
        sim.take_batch()
        amp = modes.strip_fields(sim.take_profile(), L, sim.time - before, gamma=gamma)
        row = dict(nu=nu, e=e, L=L, seed=seed, strain=0.5 * (before + sim.time - 2 * t0) * gamma)
        for name, a_ in zip(FIELDS, amp, strict=True):
            row[f"{name}_re"], row[f"{name}_im"] = a_.real, a_.imag
        rows.append(row)
    return pd.DataFrame(rows)


def slow_projection(df: pd.DataFrame, mode: modes.LayeringMode) -> np.ndarray:
    """The mode's complex amplitude in each row (the seed's: ``amplitude / k``, real)."""
    return mode.amplitude(np.stack([df[f"{f}_re"].to_numpy() + 1j * df[f"{f}_im"].to_numpy()
                                    for f in FIELDS]))


def fit_rate(strain: np.ndarray, a: np.ndarray) -> float:
    """s of a B exp(s t) least-squares fit of the real series a(t), |s| <= 0.1."""
    from scipy.optimize import curve_fit

    p0 = (float(np.mean(a[: max(1, len(a) // 10)])), 0.0)
    (B, s), _ = curve_fit(lambda t, B, s: B * np.exp(s * (t - strain[0])), strain, a, p0=p0,
                          bounds=([-np.inf, -0.1], [np.inf, 0.1]), maxfev=20000)
    return float(s)


def read_series(path: Path) -> pd.DataFrame:
    """A series file (``.parquet`` or ``.csv``); empty if there is none yet."""
    if not path.exists():
        return pd.DataFrame()
    return pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)


def write_series(df: pd.DataFrame, path: Path) -> None:
    """Replace ``path`` whole (a reader never sees half a file)."""
    part = path.with_name(path.name + ".part")
    if path.suffix == ".parquet":
        df.to_parquet(part, index=False)
    else:
        df.to_csv(part, index=False)
    os.replace(part, path)


def seed_share(df: pd.DataFrame, mode: modes.LayeringMode) -> np.ndarray:
    """The mode's amplitude over the seed's (``amplitude / k``: real, so the real part)."""
    amplitude = float(df["amplitude"].iloc[0])
    return (slow_projection(df, mode) / (amplitude / mode.wavenumber)).real


def analyse(series: pd.DataFrame, skip: float) -> pd.DataFrame:
    """Per cell: the fitted rate of the mean over seeds of the mode's share of the seed, its
    jackknife error over the seeds, the same fit of u' alone, and the theory's rate."""
    out = []
    for (nu, e, L), g in series.groupby(["nu", "e", "L"]):
        mode = layering_mode(nu=nu, e=e, L=L)
        seeds = sorted(g["seed"].unique())
        per = {sd: g[g["seed"] == sd].sort_values("strain") for sd in seeds}
        n = min(len(d) for d in per.values())
        t = per[seeds[0]]["strain"].to_numpy()[:n]
        a = np.stack([seed_share(per[sd].iloc[:n], mode) for sd in seeds])
        u = np.stack([per[sd]["u_re"].to_numpy()[:n] for sd in seeds])
        keep = t >= skip
        rate = fit_rate(t[keep], a.mean(0)[keep])
        rate_u = fit_rate(t[keep], u.mean(0)[keep])
        m = len(seeds)
        err = math.nan
        if m > 1:
            jack = np.array([fit_rate(t[keep], np.delete(a, i, 0).mean(0)[keep])
                             for i in range(m)])
            err = math.sqrt((m - 1) / m * np.sum((jack - jack.mean()) ** 2))
        out.append(dict(nu=nu, e=e, L=L, seeds=m, strain=float(t[-1]), skip=skip,
                        measured_rate=rate, error=err, measured_rate_u=rate_u,
                        theory_rate=mode.rate.real, next_theory_rate=float(mode.rates[1].real),
                        share_start=float(a.mean(0)[keep][0]),
                        share_end=float(a.mean(0)[keep][-1]),
                        thermal_share=float(np.std(a[:, keep] - a.mean(0)[keep])),
                        wall_s_per_run=float(g.groupby("seed")["wall_s"].first().mean())))
    return pd.DataFrame(out)


def plot(series: pd.DataFrame, path: Path) -> None:
    """Each cell's mode amplitude over the seed's, every seed and their mean, beside the
    theory's exp(s strain) from the mean's first batch."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cells = list(series.groupby(["nu", "e", "L"]))
    cols = min(4, len(cells))
    rows = -(-len(cells) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.3 * cols, 2.9 * rows), squeeze=False)
    for ax in axes.flat[len(cells):]:
        ax.set_visible(False)
    for ax, ((nu, e, L), g) in zip(axes.flat, cells, strict=False):
        mode = layering_mode(nu=nu, e=e, L=L)
        curves = []
        for _, d in g.groupby("seed"):
            d = d.sort_values("strain")
            a = seed_share(d, mode)
            ax.plot(d["strain"], a, color="0.8", lw=0.6)
            curves.append(a)
        n = min(len(c) for c in curves)
        t = g[g["seed"] == g["seed"].min()].sort_values("strain")["strain"].to_numpy()[:n]
        mean = np.mean([c[:n] for c in curves], 0)
        s = mode.rate.real
        ax.plot(t, mean, color="k", lw=1.2, label=f"mean of {len(curves)} seeds")
        ax.plot(t, mean[0] * np.exp(s * (t - t[0])), "r--", lw=1, label=f"theory, s = {s:+.1e}")
        ax.axhline(0, color="0.5", lw=0.5)
        ax.set_title(f"nu = {nu}, e = {e}, L/d = {L:g}", fontsize=9)
        ax.set_xlabel("strain")
        ax.legend(fontsize=7)
    for ax in axes[:, 0]:
        ax.set_ylabel("mode / seed")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cells", nargs="+", default=None, help="NU,E,L")
    ap.add_argument("--seeds", type=int, default=6)
    ap.add_argument("--strain", type=float, default=3000.0)
    ap.add_argument("--batch", type=float, default=5.0, help="strain per batch")
    ap.add_argument("--amplitude", type=float, default=modes.DEFAULT_AMPLITUDE,
                    help="k A / gamma of the seed")
    ap.add_argument("--skip", type=float, default=None,
                    help="fit from this strain on (default: 3 e-foldings of the next mode)")
    ap.add_argument("--out", type=Path, default=Path("docs/stability/seeded.csv"))
    ap.add_argument("--series", type=Path, default=Path("docs/stability/seeded_series.parquet"))
    ap.add_argument("--plot", type=Path, nargs="+", default=None,
                    help="plot these series files (one figure) and stop")
    ap.add_argument("--analyse", action="store_true",
                    help="run nothing: fit the cells --series holds (or those of --cells)")
    args = ap.parse_args()
    if args.plot is not None:
        plot(pd.concat([read_series(f) for f in args.plot], ignore_index=True),
             Path("docs/figures/seeded_mode.png"))
        return
    done = read_series(args.series)
    if args.cells is not None:
        cells = [tuple(map(float, c.split(","))) for c in args.cells]
    elif args.analyse:
        cells = sorted(set(map(tuple, done[["nu", "e", "L"]].to_numpy().tolist())))
    else:
        cells = CELLS
    for nu, e, L in [] if args.analyse else cells:
        for seed in range(1, args.seeds + 1):
            if len(done) and ((done["nu"] == nu) & (done["e"] == e) & (done["L"] == L)
                              & (done["seed"] == seed)).any():
                continue
            t0 = time.perf_counter()
            df = seeded_run(nu, e, L, seed, args.strain, args.batch, args.amplitude)
            df["wall_s"] = time.perf_counter() - t0
            df["amplitude"] = args.amplitude
            done = pd.concat([done, df], ignore_index=True)
            write_series(done, args.series)  # a checkpoint: every finished run kept
            print(f"nu={nu} e={e} L={L} seed={seed}: {time.perf_counter() - t0:.0f} s",
                  flush=True)
    rows = []
    for nu, e, L in cells:
        g = done[(done["nu"] == nu) & (done["e"] == e) & (done["L"] == L)]
        next_rate = layering_mode(nu=nu, e=e, L=L).rates[1].real
        skip = args.skip if args.skip is not None else min(3.0 / abs(next_rate),
                                                           0.5 * g["strain"].max())
        rows.append(analyse(g, skip))
    table = pd.concat(rows, ignore_index=True)
    table.to_csv(args.out, index=False)
    print(table.to_string(index=False))


if __name__ == "__main__":
    main()
