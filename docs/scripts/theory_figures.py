"""Hopkins & Louge's Figs. 6-10 redrawn with granshear: simulated stresses against e at
L/d = 20.82 (several seeds) beside the Jenkins-Richman theory.

    python docs/scripts/theory_figures.py [--seeds 4] [--out docs/figures]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

import granshear as gs
from granshear.plot import anisotropy_vs_e, stresses_vs_e

E_VALUES = (0.1, 0.3, 0.5, 0.7, 0.9)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--out", type=Path, default=Path("docs/figures"))
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    rows = [gs.simulate(nu=nu, e=e, L=gs.CLASSIC_L[32], seed=s, progress=False).to_dict()
            for nu in (0.1, 0.6) for e in E_VALUES for s in range(1, args.seeds + 1)]
    data = pd.DataFrame(rows)
    data.to_csv(args.out / "theory_runs.csv", index=False)
    figures = {
        "fig6_kinetic_nu0.1.png": stresses_vs_e(data, nu=0.1, kind="kinetic"),
        "fig7_collisional_nu0.1.png": stresses_vs_e(data, nu=0.1, kind="collisional"),
        "fig8_anisotropy_nu0.1.png": anisotropy_vs_e(data, nu=0.1),
        "fig9_collisional_nu0.6.png": stresses_vs_e(data, nu=0.6, kind="collisional"),
        "fig10_kinetic_nu0.6.png": stresses_vs_e(data, nu=0.6, kind="kinetic"),
    }
    for name, fig in figures.items():
        fig.savefig(args.out / name, dpi=110, bbox_inches="tight")
        print(args.out / name)
    cols = ["nu", "e", "kinetic_T11", "kinetic_T21", "kinetic_T22", "collisional_T11",
            "collisional_T21", "collisional_T22", "wall_time"]
    print(data[cols].groupby(["nu", "e"]).mean().round(4).to_string())


if __name__ == "__main__":
    main()
