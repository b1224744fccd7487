"""Do a run's batch errors tell its real scatter? (the advisor's noise model, issue 14)

    python docs/accuracy/noise_check.py NU [--seeds 16]

Event-driven runs of e = 0.5, L = 41.63, with periods of 500 and of 4000 collisions per disk:
s = relative standard deviation of the measured period's T11 over the seeds, times
sqrt(collisions per disk), beside the same from the runs' own batch errors (10 batches a
period). Measured (2026-12-18): nu = 0.6: seeds 0.382 and 0.394, batches 0.272 and 0.339;
nu = 0.3: seeds 0.210 and 0.193, batches 0.223 and 0.275.
"""

import argparse
import warnings

import numpy as np

import granshear as gs


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("nu", type=float)
    ap.add_argument("--seeds", type=int, default=16)
    a = ap.parse_args()
    warnings.simplefilter("ignore", gs.NoSteadyStateWarning)
    for cpd in (500, 4000):
        v, be = [], []
        for s in range(401, 401 + a.seeds):
            r = gs.simulate(nu=a.nu, e=0.5, L=41.63, seed=s, strategy="event",
                            collisions_per_disk=cpd, threads=1, progress=False)
            v.append(r.stress.total[0, 0])
            be.append(r.stress.total_err[0, 0] / r.stress.total[0, 0])
        v = np.array(v)
        print(f"nu = {a.nu}, {cpd} collisions per disk: s from the seeds "
              f"{v.std(ddof=1) / v.mean() * np.sqrt(cpd):.3f}, from the batch errors "
              f"{np.sqrt(np.mean(np.square(be))) * np.sqrt(cpd):.3f}", flush=True)


if __name__ == "__main__":
    main()
