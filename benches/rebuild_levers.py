"""Three ways to a cheaper rebuild of the neighbour list (issue 15), measured on steady shear
flows before building any: ``python benches/rebuild_levers.py``.

1. **Re-binning only the disks that left their cell.** The rebuild's grid is fixed in the lab
   frame and the flow streams past it at gamma (y - L/2). Printed: the share of disks whose
   cell at the end of a list's life differs from the one at its start.
2. **A staleness bound per strip of rows** instead of the whole cell's fastest disk. Each
   step the fastest peculiar speed of each of ``--strips`` horizontal strips is integrated
   into that strip's reach, as the stepper integrates the cell's; a strip's pairs reach into
   the strips beside it, so a strip is stale when 2 max(its reach, its neighbours') plus the
   shear's drift reaches the skin (`NeighbourList::note_shift`'s rule). Printed: how long
   the median strip's list would live against the cell's, and the rebuild work left (the
   mean over strips of the cell's list life over the strip's).
3. **A staleness bound from a speed limit v* instead of the fastest disk.** At the start of a
   list's life v* is set so that ``--hot`` of the disks are faster (a quantile of the peculiar
   speeds); a disk is *hot* from the first step it is faster than v* until the next rebuild,
   the others *cold*. The list need only hold the cold disks' pairs, so it is stale when
   2 reach + the shear's drift reaches the skin with reach the time integral of v*; the hot
   disks' contacts would be found every step by a search of the grid around each. Printed: how
   much longer the list would live, the hot disks' mean share over that life, and the rebuild
   work left (the cell's list life over the longer one).

The cell width and skin are the stepper's (`engine::overlap::skin`), the speeds those after
each step (the stepper takes them at mid-flight).
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import granshear as gs


def skin(nu: float) -> float:
    """`engine::overlap::skin` (cells large enough)."""
    return min(3.0, max(0.5, math.sqrt(1.5 / nu) - 1.0))


def life_of(reach: np.ndarray, times: np.ndarray, gamma: float, s: float) -> float:
    """When 2 reach + gamma t (1 + 4 reach) first reaches the skin (reach against time)."""
    stale = 2 * reach + gamma * times * (1 + 4 * reach) >= s
    return float(times[np.argmax(stale)]) if stale.any() else math.inf


def peculiar_speeds(sim, box: float) -> np.ndarray:
    """|C| of every disk now (the stream velocity of a unit shear rate taken off)."""
    p, v = np.asarray(sim.positions()), np.asarray(sim.velocities())
    return np.hypot(v[:, 0] - (np.mod(p[:, 1], box) - box / 2), v[:, 1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--nu", type=float, nargs="+", default=[0.1, 0.3, 0.6])
    ap.add_argument("--J", type=float, default=1e4, help="disks (the side L follows)")
    ap.add_argument("--warm-up", type=int, default=20000, help="steps to the steady flow")
    ap.add_argument("--lives", type=int, default=30, help="lists' lives averaged over")
    ap.add_argument("--strips", type=int, nargs="+", default=[16, 64])
    ap.add_argument("--hot", type=float, nargs="+", default=[0.003, 0.01, 0.03],
                    help="shares of hot disks at the start of a list's life")
    args = ap.parse_args()
    for nu in args.nu:
        box = math.sqrt(args.J * math.pi / 4 / nu)
        sim = gs._core.Simulation(gs.Scene(nu=nu, e=0.5, L=box, seed=1).core_scene(),
                                  threads=1)
        sim.run_steps(args.warm_up)
        s = skin(nu)
        n_cells = math.floor(box / (1.0 + s))
        w = box / n_cells
        moved, lives, rule = [], [], []
        median_gain, work = {m: [] for m in args.strips}, {m: [] for m in args.strips}
        hot_gain, hot_share = {f: [] for f in args.hot}, {f: [] for f in args.hot}
        for _ in range(args.lives):
            r = sim.diagnostics().rebuilds
            while sim.diagnostics().rebuilds == r:  # to the start of a list's life
                sim.run_steps(1)
            start, t0 = np.asarray(sim.positions()), sim.time
            c = peculiar_speeds(sim, box)
            v_star = {f: np.quantile(c, 1 - f) for f in args.hot}
            hot = {f: c > v_star[f] for f in args.hot}
            n_hot = {f: [] for f in args.hot}
            times, fastest = [], {m: [] for m in [1, *args.strips]}
            r, steps, life = sim.diagnostics().rebuilds, 0, None
            # Follow the flow to three times the list's life (a strip's list, or one bounded
            # by v*, may outlive the cell's).
            while life is None or steps < 3 * life:
                dt = sim.diagnostics().dt
                sim.run_steps(1)
                steps += 1
                c = peculiar_speeds(sim, box)
                y = np.mod(np.asarray(sim.positions())[:, 1], box)
                times.append(sim.time - t0)
                for f in args.hot:
                    hot[f] |= c > v_star[f]
                    n_hot[f].append(hot[f].mean())
                for m in fastest:
                    top = np.zeros(m)
                    np.maximum.at(top, np.minimum((y / box * m).astype(int), m - 1), c)
                    fastest[m].append(top * dt)
                if life is None and sim.diagnostics().rebuilds != r:
                    life = steps
                    end = np.floor(np.asarray(sim.positions()) / w) % n_cells
                    moved.append(np.any(np.floor(start / w) % n_cells != end, axis=1).mean())
                    lives.append(life)
            t = np.array(times)
            cell = life_of(np.cumsum(np.array(fastest[1])[:, 0]), t, 1.0, s)
            rule.append(cell / t[life - 1])
            for m in args.strips:
                reach = np.cumsum(np.array(fastest[m]), axis=0)  # (steps, m)
                pair_reach = np.maximum(reach, np.maximum(np.roll(reach, 1, axis=1),
                                                          np.roll(reach, -1, axis=1)))
                strip_lives = np.array([life_of(pair_reach[:, k], t, 1.0, s)
                                        for k in range(m)])
                strip_lives = np.minimum(strip_lives, t[2 * life - 1])  # followed no further
                median_gain[m].append(np.median(strip_lives) / cell)
                work[m].append(np.mean(cell / strip_lives))
            for f in args.hot:
                steady = np.full(len(t), v_star[f]) * np.diff(t, prepend=0.0)
                bounded = min(life_of(np.cumsum(steady), t, 1.0, s), t[-1])
                hot_gain[f].append(bounded / cell)
                hot_share[f].append(np.mean(n_hot[f][:np.searchsorted(t, bounded) + 1]))
        print(f"nu = {nu}: J = {sim.n_disks}, cells of {w:.3f} d, a list lives "
              f"{np.mean(lives):.1f} steps; disks in another cell after it: "
              f"{100 * np.mean(moved):.0f}% ({100 * min(moved):.0f}-{100 * max(moved):.0f}%); "
              f"the rule from these speeds gives {np.mean(rule):.2f} of the list's life")
        for m in args.strips:
            print(f"    {m} strips: the median strip's list would live "
                  f"{np.mean(median_gain[m]):.2f} times the cell's; rebuild work left "
                  f"{np.mean(work[m]):.2f} (at most: strips followed to twice the cell's life)")
        for f in args.hot:
            print(f"    v* with {100 * f:.1f}% hot at the start: the list would live "
                  f"{np.mean(hot_gain[f]):.2f} times the cell's ({min(hot_gain[f]):.2f}-"
                  f"{max(hot_gain[f]):.2f}); hot disks over its life "
                  f"{100 * np.mean(hot_share[f]):.2f}% on average; rebuild work left "
                  f"{np.mean(1 / np.array(hot_gain[f])):.2f}")


if __name__ == "__main__":
    main()
