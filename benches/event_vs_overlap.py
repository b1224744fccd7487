"""Collisions per second of the event-driven and the overlap method on the same scene, in one
run, one thread: ``python benches/event_vs_overlap.py [--nu 0.3 --e 0.5 --L 51.5]``.

Each simulation first runs 150 collisions per disk (the start-up transient), then 500 per disk
are timed (CPU time of this process)."""

from __future__ import annotations

import argparse
import time

from granshear import _core


def rate(sim, n: int) -> float:
    sim.run_collisions(150 * n)
    sim.take_batch()
    t0 = time.process_time()
    sim.run_collisions(500 * n)
    return 500 * n / (time.process_time() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--nu", type=float, default=0.3)
    ap.add_argument("--e", type=float, default=0.5)
    ap.add_argument("--L", type=float, default=51.5)
    args = ap.parse_args()
    kw = dict(nu=args.nu, e=args.e, L=args.L, seed=1)

    def sim(**scene):
        return _core.Simulation(_core.Scene(**kw, **scene), threads=1)

    n = _core.Scene(**kw).n_disks
    print(f"nu = {args.nu}, e = {args.e}, L = {args.L} (J = {n}), one thread")
    print(f"  event-driven:           {rate(sim(strategy='event'), n) / 1e6:.2f} M "
          "collisions/s")
    for tol in (0.01, 0.001):
        r = rate(sim(tolerance=tol), n)
        print(f"  overlap, tolerance {100 * tol:g}%: {r / 1e6:.2f} M collisions/s")


if __name__ == "__main__":
    main()
