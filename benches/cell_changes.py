"""How many disks change cell of the rebuild's grid over a neighbour list's life, in a steady
shear flow: ``python benches/cell_changes.py``.

The question behind it (issue 15): would re-binning only the disks that left their cell make
the rebuild cheaper? The grid is fixed in the lab frame, and the flow streams past it at
gamma (y - L/2), so over a list's life most disks away from the middle rows move on by a cell
or more. One line per area fraction: the disks, the grid's cell width (contact + skin, as the
stepper takes it, rounded so that whole cells fill the side), the steps between rebuilds and
the share of disks whose cell at the end of a list's life differs from the one at its start.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import granshear as gs


def cell_width(nu: float, box_length: float) -> float:
    """Contact + skin (`engine::overlap::skin`), widened so that whole cells fill the side."""
    skin = min(3.0, max(0.5, math.sqrt(1.5 / nu) - 1.0))
    return box_length / math.floor(box_length / (1.0 + skin))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--nu", type=float, nargs="+", default=[0.1, 0.3, 0.6])
    ap.add_argument("--J", type=float, default=1e4, help="disks (the side L follows)")
    ap.add_argument("--warm-up", type=int, default=20000, help="steps to the steady flow")
    ap.add_argument("--lives", type=int, default=50, help="lists' lives averaged over")
    args = ap.parse_args()
    for nu in args.nu:
        box = math.sqrt(args.J * math.pi / 4 / nu)
        sim = gs._core.Simulation(gs.Scene(nu=nu, e=0.5, L=box, seed=1).core_scene(),
                                  threads=1)
        sim.run_steps(args.warm_up)
        w = cell_width(nu, box)
        rebuilds0, steps0 = sim.diagnostics().rebuilds, sim.steps
        moved = []
        for _ in range(args.lives):
            # A list's life: from just after one rebuild to the next.
            r = sim.diagnostics().rebuilds
            while sim.diagnostics().rebuilds == r:
                sim.run_steps(1)
            before = np.floor(np.asarray(sim.positions()) / w)
            r = sim.diagnostics().rebuilds
            while sim.diagnostics().rebuilds == r:
                sim.run_steps(1)
            after = np.floor(np.asarray(sim.positions()) / w)
            # Whole-cell moves only (positions unwrapped between rebuilds; cells modulo the side).
            n = round(box / w)
            moved.append(np.any((before % n) != (after % n), axis=1).mean())
        life = (sim.steps - steps0) / (sim.diagnostics().rebuilds - rebuilds0)
        print(f"nu = {nu}: J = {sim.n_disks}, L = {box:.2f}, cell {w:.3f} d, a list lives "
              f"{life:.1f} steps, disks in another cell after it: {100 * np.mean(moved):.0f}% "
              f"({100 * min(moved):.0f}-{100 * max(moved):.0f}%)")


if __name__ == "__main__":
    main()
