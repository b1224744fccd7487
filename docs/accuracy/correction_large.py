"""The overlap rules against the event-driven reference in a larger cell
(docs/accuracy/correction.md):

    python docs/accuracy/correction_large.py 0.6 0.5 0.02 0.01 [--seeds 16] [--seed0 0]
        [--cpd 1000] [--L 41.63] [--rule contact_time|classic] [--cache DIR]

The event-driven mean of seeds 0-15 is the reference (kept in --cache, computed once); each
tolerance runs --seeds seeds from --seed0 with the rule, on one thread, and prints the
deviation of total T11, T22, -T21 with its error (the largest of the three, the reference's
included), the steps per run and the wall time of all its runs.
"""

from __future__ import annotations

import argparse
import json
import time
import warnings
from pathlib import Path

import numpy as np

import granshear as gs


def run(nu: float, e: float, L: float, seeds: range, cpd: int, **kw) -> tuple:
    vals, wall, steps = [], 0.0, 0
    for seed in seeds:
        t = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", gs.NoSteadyStateWarning)
            r = gs.simulate(gs.Scene(L=L, seed=seed, nu=nu, e=e, **kw),
                            collisions_per_disk=cpd, progress=False, threads=1)
        wall += time.perf_counter() - t
        steps += r.steps
        T = r.stress.kinetic + r.stress.collisional
        vals.append([T[0, 0], T[1, 1], -T[1, 0]])
    v = np.array(vals)
    return v.mean(0), v.std(0, ddof=1) / np.sqrt(len(v)), wall, steps / len(v)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("nu", type=float)
    ap.add_argument("e", type=float)
    ap.add_argument("tolerances", type=float, nargs="*")
    ap.add_argument("--seeds", type=int, default=16)
    ap.add_argument("--seed0", type=int, default=0)
    ap.add_argument("--cpd", type=int, default=1000)
    ap.add_argument("--L", type=float, default=41.63)
    ap.add_argument("--rule", default="contact_time", choices=["contact_time", "classic"])
    ap.add_argument("--cache", type=Path, default=Path("."))
    a = ap.parse_args()
    cache = a.cache / f"event_ref_{a.nu}_{a.e}_{a.L}_16_{a.cpd}.json"
    if cache.exists():
        ref, ref_err = (np.array(x) for x in json.loads(cache.read_text()))
    else:
        ref, ref_err, wall, _ = run(a.nu, a.e, a.L, range(16), a.cpd, strategy="event")
        cache.write_text(json.dumps([ref.tolist(), ref_err.tolist()]))
        print(f"event {ref.round(4)} +- {ref_err.round(4)}, {wall:.1f} s", flush=True)
    seeds = range(a.seed0, a.seed0 + a.seeds)
    for tol in a.tolerances:
        kw = {} if a.rule == "classic" else {"correction": a.rule}
        m, err, wall, steps = run(a.nu, a.e, a.L, seeds, a.cpd, tolerance=tol, **kw)
        dev = 100 * (m / ref - 1)
        dev_err = 100 * np.sqrt((err / ref) ** 2 + (ref_err * m / ref**2) ** 2)
        print(f"nu = {a.nu}, e = {a.e}, {a.rule} at {tol:g}: T11 {dev[0]:+.2f}% "
              f"T22 {dev[1]:+.2f}% -T21 {dev[2]:+.2f}% (+- {dev_err.max():.2f}%), "
              f"{steps:.0f} steps per run, {wall:.1f} s", flush=True)


if __name__ == "__main__":
    main()
