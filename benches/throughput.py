"""End-to-end throughput through the Python API: ``python benches/throughput.py``.

One line per case: disk-steps per second, collisions per second and wall time for a fixed task
(default nu = 0.3, e = 0.5, L = 166.53, periods of 500 collisions per disk), for 1 and 2
threads, measured side by side in one run, the thread speed-up, and the time the start took
(placing the disks: ``--L 1618 --collisions-per-disk 1`` times that of a million disks).
"""

from __future__ import annotations

import argparse
import time

import granshear as gs


def measure(scene: gs.Scene, collisions_per_disk: int, threads: int) -> dict:
    t0 = time.perf_counter()
    sim = gs._core.Simulation(scene.core_scene(), threads=threads)
    start = time.perf_counter() - t0
    sim.run_collisions(sim.n_disks * 20)  # leave the start-up transient
    sim.take_batch()
    target = collisions_per_disk * sim.n_disks // 2
    t0 = time.perf_counter()
    sim.run_collisions(target)
    wall = time.perf_counter() - t0
    b = sim.take_batch()
    return dict(threads=threads, wall=wall, start=start, disk_steps=b.steps * sim.n_disks / wall,
                collisions=b.collisions / wall, steps=b.steps, n=sim.n_disks)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--nu", type=float, default=0.3)
    ap.add_argument("--e", type=float, default=0.5)
    ap.add_argument("--L", type=float, default=166.53)
    ap.add_argument("--collisions-per-disk", type=int, default=500)
    ap.add_argument("--repeat", type=int, default=2, help="alternate 1 and 2 threads this often")
    args = ap.parse_args()
    scene = gs.Scene(nu=args.nu, e=args.e, L=args.L, seed=1)
    print(f"granshear {gs.__version__} ({gs._core.BUILD_PROFILE}); nu = {args.nu}, e = {args.e}, "
          f"L = {args.L}, J = {scene.n_disks}, {args.collisions_per_disk} collisions per disk")
    best: dict[int, dict] = {}
    for _ in range(args.repeat):
        for threads in (1, 2):
            r = measure(scene, args.collisions_per_disk, threads)
            if threads not in best or r["wall"] < best[threads]["wall"]:
                best[threads] = r
    for t in (1, 2):
        r = best[t]
        print(f"threads={t}: {r['disk_steps'] / 1e6:7.2f} M disk-steps/s, "
              f"{r['collisions'] / 1e6:6.3f} M collisions/s, wall {r['wall']:6.2f} s "
              f"({r['steps']} steps); start {r['start']:.2f} s")
    print(f"speed-up 2 threads / 1 thread: {best[1]['wall'] / best[2]['wall']:.2f}")


if __name__ == "__main__":
    main()
