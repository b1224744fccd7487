"""Wall time to a 1% answer, classic rule against the contact-time correction (issue 14's
second target), three rounds:

    python docs/accuracy/wall_to_1pct.py [--nu 0.5 --e 0.7 --classic 0.00125 --corrected 0.04]

Each round is one accuracy_cost call (L = 41.63, 3 seeds): the classic rule at ``--classic``
and the corrected one at ``--corrected`` (each rule's first rung within 1% of the event-driven
reference in the 8- and 32-seed studies of correction.md), side by side on the same seeds; it
prints their wall times a run, the ratio and the table. Outputs in wall_to_1pct.txt.
"""

import argparse

import granshear as gs

ap = argparse.ArgumentParser()
ap.add_argument("--nu", type=float, default=0.5)
ap.add_argument("--e", type=float, default=0.7)
ap.add_argument("--classic", type=float, default=0.00125)
ap.add_argument("--corrected", type=float, default=0.04)
a = ap.parse_args()
for r in range(1, 4):
    ac = gs.accuracy_cost(nu=a.nu, e=a.e, L=41.63, tolerances=(a.corrected, a.classic),
                          contact_fractions=(), seeds=3)
    t = ac.table.set_index(["strategy", "value"])["wall_time"]
    classic, corrected = t[("overlap", a.classic)], t[("overlap+contact_time", a.corrected)]
    print(f"round {r}: classic at {100 * a.classic:g}% {classic:.3f} s a run, corrected at "
          f"{100 * a.corrected:g}% {corrected:.3f} s, ratio {classic / corrected:.2f}",
          flush=True)
    print(ac.table[["strategy", "knob", "value", "wall_time", "T11_dev", "T22_dev",
                    "-T21_dev"]].to_string(index=False, float_format=lambda v: f"{v:.4g}"),
          flush=True)
