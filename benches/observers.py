"""What each measurement costs: wall time of a run with one measurement switched on, as a
ratio to the same run measuring stresses only (observers do not change the flow, so the runs
are the same steps). ``python benches/observers.py [--nu 0.1 --e 0.2 --L 83.27]``."""

from __future__ import annotations

import argparse
import time

import granshear as gs

MEASURES = ("spectrum", "pair_correlation", "velocity_distribution", "snapshots", "collisions")


def wall(scene: gs.Scene, measure: tuple, cpd: int) -> float:
    t0 = time.perf_counter()
    gs.simulate(scene, measure=measure, collisions_per_disk=cpd, max_periods=3, threads=1,
                progress=False)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--nu", type=float, default=0.1)
    ap.add_argument("--e", type=float, default=0.2)
    ap.add_argument("--L", type=float, default=83.27)
    ap.add_argument("--collisions-per-disk", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    scene = gs.Scene(nu=args.nu, e=args.e, L=args.L, seed=1)
    best: dict[str, float] = {}
    for _ in range(args.rounds):
        for name in ("stress",) + MEASURES:
            t = wall(scene, ("stress", name), args.collisions_per_disk)
            best[name] = min(best.get(name, t), t)
    print(f"nu = {args.nu}, e = {args.e}, L = {args.L} (J = {scene.n_disks}), 3 periods of "
          f"{args.collisions_per_disk} collisions per disk, 1 thread, best of {args.rounds}")
    for name in ("stress",) + MEASURES:
        print(f"{name:>22}: {best[name]:6.2f} s  ratio {best[name] / best['stress']:.3f}")


if __name__ == "__main__":
    main()
