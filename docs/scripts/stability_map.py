"""The onset map of the kinetic theory's linear stability, beside the size study's brackets.

    python docs/scripts/stability_map.py [--out docs/stability] [--figures docs/figures]

Writes to ``--out`` ``onset.csv`` (L_c/d against e for each nu), ``boundary.csv`` (the
restitution e*(nu) above which long layering waves grow), ``cells.csv`` (the modes of the
simulated cells) and ``convergence.csv``, and ``stability_onset.png`` and
``stability_dispersion.png`` to ``--figures``; prints
the tables of docs/stability.md. Theory only: about 30 s on one core, no simulation.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from granshear import stability

NU_MAP = (0.1, 0.3, 0.4, 0.5, 0.6, 0.7)
E_MAP = (0.0, 0.2, 0.35, 0.5, 0.7, 0.8, 0.9, 0.95, 0.99)
NU_BOUNDARY = (0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85)
# docs/size_study.md: (nu, e) -> (largest uniform L/d, smallest non-uniform L/d or None)
BRACKETS = {
    (0.1, 0.2): (166.53, 333.0),
    (0.1, 0.5): (166.53, 333.0),
    (0.1, 0.9): (2000.0, None),
    (0.3, 0.2): (333.0, 666.0),
    (0.3, 0.5): (2000.0, None),  # undecided at 2000 there, uniform in part D2 of the finer study
    (0.3, 0.9): (2000.0, None),  # the same
}
CELLS = (333.0, 666.0, 1000.0, 2000.0)
#: The finer study of issue 17 (docs/scripts/onset_study.py): one table.csv per part.
FINER = Path("docs/stability/onset_study")
#: The seeded layering modes' measured rates (docs/stability/seeded.py).
SEEDED = Path("docs/stability/seeded.csv")


def finer_cells() -> pd.DataFrame:
    """(nu, e, L, runs, not_uniform) of every cell of the finer study's parts run so far."""
    tables = [pd.read_csv(t) for t in sorted(FINER.glob("part*/table.csv"))]
    if not tables:
        return pd.DataFrame(columns=["nu", "e", "L", "runs", "not_uniform"])
    t = pd.concat(tables, ignore_index=True).rename(columns={"nu_requested": "nu"})
    return t[["nu", "e", "L", "runs", "not_uniform"]]


def onset_table() -> pd.DataFrame:
    rows = []
    for nu in NU_MAP:
        for e in E_MAP:
            c = stability.critical_size(nu=nu, e=e)
            ns = stability.critical_size(nu=nu, e=e, closure="navier-stokes")
            rows.append(
                dict(
                    nu=nu,
                    e=e,
                    L_c=c.L_c,
                    L_c_over_ell=c.L_c / c.conduction_length,
                    L_c_navier_stokes=ns.L_c,
                    mean_free_path=c.mean_free_path,
                    conduction_length=c.conduction_length,
                    long_wave_coefficient=c.long_wave_coefficient,
                    short_wave_edge=c.short_wave_edge,
                )
            )
    return pd.DataFrame(rows)


def boundary() -> pd.DataFrame:
    """e*(nu): long layering waves grow for e > e* (the sign change of the long-wave rate)."""

    def coefficient(e, nu):
        return stability.critical_size(nu=nu, e=e).long_wave_coefficient

    rows = []
    for nu in NU_BOUNDARY:
        grid = np.linspace(0.0, 0.999, 40)
        c = np.array([coefficient(e, nu) for e in grid])
        change = np.flatnonzero(np.diff(np.sign(c)) != 0)
        if len(change) == 0:
            rows.append(dict(nu=nu, e_star=math.nan, unstable_above=bool(c[0] > 0)))
            continue
        i = change[0]
        e_star = brentq(coefficient, grid[i], grid[i + 1], args=(nu,), xtol=1e-6)
        rows.append(dict(nu=nu, e_star=e_star, unstable_above=bool(c[i + 1] > 0)))
    return pd.DataFrame(rows)


def cells() -> pd.DataFrame:
    """The modes of the size study's cells: layering rates, one-period shearing-wave growth and
    the n = 1 shearing wave's net growth over its passage through the hydrodynamic range."""
    rows = []
    for (nu, e), _ in BRACKETS.items():
        lin = stability.linearise(nu=nu, e=e)
        lam = float(stability.mean_free_path(lin.nu, lin.g0))
        for L in CELLS:
            r = stability.stability(nu=nu, e=e, L=L, shearing_n=1, shearing_m=2)
            history, W = stability.shearing_wave_history(
                lin, 2 * math.pi / L, k_max=stability.K_LAMBDA_MAX / lam
            )
            ns = stability.stability(
                nu=nu, e=e, L=L, closure="navier-stokes", shearing_n=0, shearing_m=0
            )
            rows.append(
                dict(
                    nu=nu,
                    e=e,
                    L=L,
                    navier_stokes_largest_layering_rate=ns.growth_rate,
                    layering_modes=int(r.layering_hydrodynamic.sum()),
                    layering_rate_n1=float(r.layering_rate[0]),
                    largest_layering_rate=r.growth_rate,
                    shearing_period_growth=float(np.nanmax(r.shearing_rate)),
                    history_log_growth=history,
                    history_strain=W,
                )
            )
    return pd.DataFrame(rows)


def convergence() -> pd.DataFrame:
    rows = []
    for nu, e, L, m in ((0.1, 0.2, 333.0, 1), (0.5, 0.9, 100.0, 0)):
        lin = stability.linearise(nu=nu, e=e)
        k1 = 2 * math.pi / L
        for steps in (8, 16, 32, 64, 128, 256, 512):
            g = stability.shearing_wave_growth(lin, k1, m * k1, steps=steps)
            rows.append(dict(nu=nu, e=e, L=L, m=m, steps=steps, growth=g))
    out = pd.DataFrame(rows)
    ref = out.groupby(["nu", "e"])["growth"].transform("last")
    out["error_vs_512"] = out["growth"] - ref
    return out


def figure(onset: pd.DataFrame, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
    theory_colours = {}
    for i, (nu, g) in enumerate(onset.groupby("nu")):
        colour = f"C{i}"
        theory_colours[round(float(nu), 3)] = colour
        ok = g[np.isfinite(g["L_c"])]
        if len(ok):
            ax.plot(ok["e"], ok["L_c"], "o-", color=colour, label=f"nu = {nu:g}")
            bx.plot(ok["e"], ok["L_c_over_ell"], "o-", color=colour, label=f"nu = {nu:g}")
        ns = g[np.isfinite(g["L_c_navier_stokes"])]
        if nu in (0.1, 0.3) and len(ns):
            ax.plot(ns["e"], ns["L_c_navier_stokes"], "x:", color=colour, label=f"NS, nu = {nu:g}")
    colours = {0.1: "k", 0.3: "m"}
    shift = {0.1: -0.012, 0.3: 0.012}  # side by side where both nu were run at one e
    for (nu, e), (low, high) in BRACKETS.items():
        c, x = colours[nu], e + shift[nu]
        if high is None:  # uniform up to `low` (or undecided beyond): an arrow upwards
            ax.annotate(
                "", xy=(x, 3.0 * low), xytext=(x, low), arrowprops=dict(arrowstyle="->", color=c)
            )
            ax.plot([x], [low], "_", color=c, ms=12, mew=2)
        else:
            ax.plot([x, x], [low, high], "-", color=c, lw=4, alpha=0.6)
    for nu, c in colours.items():
        ax.plot([], [], "-", color=c, lw=4, alpha=0.6, label=f"simulation, nu = {nu:g}")
    # The finer study: filled where at least half the seeds were not uniform, open where fewer;
    # in the colour of its nu (the theory's curve at nu = 0.5), side by side at one e.
    finer = finer_cells()
    beside = {0.1: -0.015, 0.3: 0.0, 0.5: 0.015}
    for _, r in finer.iterrows():
        nu = round(float(r["nu"]), 3)
        c = colours.get(nu, theory_colours.get(nu, "0.4"))
        broken = r["not_uniform"] >= 0.5 * r["runs"]
        x = r["e"] + beside.get(nu, 0.0)
        ax.plot([x], [r["L"]], "s", ms=4, color=c, mfc=c if broken else "none")
    if len(finer):
        ax.plot([], [], "s", ms=4, color="0.3",
                label="finer study, colour of its nu: not uniform (filled)")
    # The seeded modes (docs/stability/seeded.py): filled where the mode grew (rate two errors
    # above zero), open where it decayed, a cross where neither.
    if SEEDED.exists():
        seeded = pd.read_csv(SEEDED)
        for _, r in seeded.iterrows():
            nu = round(float(r["nu"]), 3)
            c = colours.get(nu, theory_colours.get(nu, "0.4"))
            rate, err = r["measured_rate"], 2.0 * r["error"]
            style = "*" if abs(rate) > err else "P"
            ax.plot([r["e"] - 0.02], [r["L"]], style, ms=8, color=c,
                    mfc=c if rate > err else "none")
        ax.plot([], [], "*", ms=8, color="0.3", label="seeded mode: grows (filled), decays")
        # Where one cell grew and a smaller one decayed: the simulation's bracket of L_c, in
        # conduction lengths on the right.
        for (nu, e), g in seeded.groupby(["nu", "e"]):
            grew = g[g["measured_rate"] > 2.0 * g["error"]]["L"]
            decayed = g[g["measured_rate"] < -2.0 * g["error"]]["L"]
            decayed = decayed[decayed < grew.min()] if len(grew) else decayed[:0]
            if not len(decayed):
                continue
            lin = stability.linearise(nu=nu, e=e)
            ell = float(stability.mean_free_path(lin.nu, lin.g0)) / math.sqrt(1.0 - e * e)
            c = theory_colours.get(round(float(nu), 3), "0.4")
            bx.plot([e, e], [decayed.max() / ell, grew.min() / ell], "-", color=c, lw=4,
                    alpha=0.5, label=f"seeded modes' bracket, nu = {nu:g}")
    ax.set(
        xlabel="e",
        ylabel="L_c / d",
        yscale="log",
        ylim=(15, 8000),
        title="second-moment (o), NS (x); simulation: bars, squares, stars",
    )
    ax.legend(fontsize=6, loc="upper left", ncol=3)
    bx.set(
        xlabel="e",
        ylabel="L_c sqrt(1 - e^2) / lambda",
        yscale="log",
        title="In conduction lengths",
    )
    bx.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def dispersion(path: Path) -> None:
    """Layering rate s(k) against k lambda for a few flows, both closures."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    kl = np.geomspace(1e-3, 3.0, 400)
    cases = ((0.1, 0.2), (0.3, 0.5), (0.5, 0.9), (0.7, 0.5))
    for i, (nu, e) in enumerate(cases):
        for closure, style in (("second-moment", "-"), ("navier-stokes", ":")):
            lin = stability.linearise(nu=nu, e=e, closure=closure)
            lam = float(stability.mean_free_path(lin.nu, lin.g0))
            r = stability._layering_rate(lin, kl / lam)
            label = f"nu = {nu:g}, e = {e:g}" if closure == "second-moment" else None
            ax.plot(kl, r, style, color=f"C{i}", label=label)
    ax.axvline(stability.K_LAMBDA_MAX, color="0.5", lw=0.8)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set(
        xscale="log",
        yscale="symlog",
        xlabel="k lambda (layering wave, k = (0, k))",
        ylabel="largest rate per unit strain",
        title="Layering rates: second-moment (solid), Navier-Stokes (dotted)",
    )
    ax.set_yscale("symlog", linthresh=1e-6)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", type=Path, default=Path("docs/stability"))
    ap.add_argument("--figures", type=Path, default=Path("docs/figures"))
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    args.figures.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    onset = onset_table()
    onset.to_csv(args.out / "onset.csv", index=False)
    edge = boundary()
    edge.to_csv(args.out / "boundary.csv", index=False)
    modes = cells()
    modes.to_csv(args.out / "cells.csv", index=False)
    conv = convergence()
    conv.to_csv(args.out / "convergence.csv", index=False)
    figure(onset, args.figures / "stability_onset.png")
    dispersion(args.figures / "stability_dispersion.png")
    pd.set_option("display.width", 200)
    for name, table in (("onset", onset), ("boundary", edge), ("cells", modes), ("conv", conv)):
        print(f"\n{name}\n{table.to_string(index=False, float_format=lambda v: f'{v:.5g}')}")
    print(f"\n{time.time() - t0:.1f} s")


if __name__ == "__main__":
    main()
