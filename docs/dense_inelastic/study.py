"""Dense, strongly inelastic shear: do the hard-disk methods converge to one answer?
(issue 14, item 2)

    python docs/dense_inelastic/study.py [--seeds 4] [--cpd 500] [--scenes 0.6,0.2 0.7,0.2]
        [--soft] [--ladders event classic contact_time] [--L 20.82] [--tcs 1e-6 1e-8]
        [--max-periods 6] [--drift] [--out FILE.json]

For each scene, L = 20.82 (or --L): the event-driven strategy over a ladder of TC times (how many
collisions the TC rule makes elastic, and the stresses), and the overlap method over a ladder
of tolerances with the classic rule and with the contact-time correction, each ladder
extrapolated to a zero tolerance (granshear.accuracy.extrapolate). With ``--soft``, instead:
soft disks over a ladder of contact times (fractions of the mean free time of the kinetic
theory), extrapolated to a zero contact time the same way. Total T11, T22, -T21 with the
standard error over seeds; wall time per run; per seed its values, the period measured and
each period's T11, temperature and duration. ``--max-periods`` is simulate's; ``--drift``
measures the profile as well, whose drift test sends a run that still drifts on.
"""

from __future__ import annotations

import argparse
import json
import time
import warnings

import numpy as np

import granshear as gs
from granshear.accuracy import extrapolate

SCENES = ((0.6, 0.2), (0.7, 0.2))
TCS = (1e-4, 1e-6, 1e-8, 1e-10)
TOLERANCES = (0.004, 0.002, 0.001)
#: Soft contact times, as fractions of the mean free time.
SOFT_FRACTIONS = (0.08, 0.04, 0.02)


def run(seeds: int, cpd: int, v0: float | None = None, L: float = gs.CLASSIC_L[32],
        max_periods: int = 6, drift: bool = False, **kw) -> dict:
    if v0 is not None:
        kw["contact"] = gs.Smooth(kw.pop("e"), v0=v0)
    vals, fired, steady, measured, history, wall = [], [], [], [], [], 0.0
    for seed in range(seeds):
        t = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", gs.NoSteadyStateWarning)
            r = gs.simulate(gs.Scene(L=L, seed=seed, **kw), collisions_per_disk=cpd,
                            max_periods=max_periods, progress=False, threads=1,
                            measure=("stress", "profile") if drift else ("stress",))
        wall += time.perf_counter() - t
        T = r.stress.kinetic + r.stress.collisional
        vals.append([T[0, 0], T[1, 1], -T[1, 0]])
        steady.append(bool(r.steady))
        measured.append(r.measured_period)
        history.append([[p.stress.total[0, 0], p.temperature, p.duration] for p in r.periods])
        if r.strategy == "event":
            fired.append(r.diagnostics.tc_fired / max(r.diagnostics.events, 1))
    v = np.array(vals)
    out = dict(mean=v.mean(0).tolist(), err=(v.std(0, ddof=1) / np.sqrt(seeds)).tolist(),
               wall=wall / seeds, steady=sum(steady), values=v.tolist(), measured=measured,
               periods=history)
    if fired:
        out["tc_fired_per_event"] = float(np.mean(fired))
        out["tc_fired"] = fired
    return out


def fmt(r: dict) -> str:
    return "  ".join(f"{m:.4f} +- {e:.4f}" for m, e in zip(r["mean"], r["err"], strict=True))


def soft_ladder(a: argparse.Namespace, nu: float, e: float) -> list[dict]:
    """Soft disks at SOFT_FRACTIONS of the mean free time, and the line through them to 0."""
    t_free = gs.Scene(nu=nu, e=e, L=a.L).free_time
    rows, ladder = [], []
    for frac in a.soft_fractions:
        try:
            r = run(a.seeds, a.cpd, a.v0, a.L, a.max_periods, a.drift, nu=nu, e=e,
                    strategy="soft", contact_time=frac * t_free)
        except gs.ParameterError as err:
            print(f"  soft: refused ({err})", flush=True)
            return rows
        print(f"  soft t_c {frac:g} t_free: {fmt(r)}  steady {r['steady']}/{a.seeds}, "
              f"{r['wall']:.1f} s/run", flush=True)
        rows.append(dict(nu=nu, e=e, v0=a.v0, L=a.L, method="soft", knob=frac, **r))
        ladder.append(r)
    ext = [extrapolate(a.soft_fractions[:len(ladder)], [r["mean"][q] for r in ladder],
                       [r["err"][q] for r in ladder]) for q in range(3)]
    print("  soft extrapolated to 0: " + "  ".join(f"{m:.4f} +- {s:.4f}" for m, s in ext),
          flush=True)
    rows.append(dict(nu=nu, e=e, v0=a.v0, L=a.L, method="soft -> 0", knob=0.0,
                     mean=[m for m, _ in ext], err=[s for _, s in ext]))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--cpd", type=int, default=500)
    ap.add_argument("--scenes", nargs="+", default=[f"{nu},{e}" for nu, e in SCENES],
                    metavar="NU,E")
    ap.add_argument("--v0", type=float, default=None,
                    help="impacts slower than V0 (gamma d) are elastic: gs.Smooth(e, v0=V0)")
    ap.add_argument("--soft", action="store_true",
                    help="the soft-disk ladder (contact time to zero) instead")
    ap.add_argument("--soft-fractions", type=float, nargs="+", default=list(SOFT_FRACTIONS),
                    help="soft contact times, fractions of the mean free time")
    ap.add_argument("--ladders", nargs="+", default=["event", "classic", "contact_time"],
                    choices=["event", "classic", "contact_time"],
                    help="which ladders to run (default all three)")
    ap.add_argument("--L", type=float, default=gs.CLASSIC_L[32],
                    help="the cell's side (default the paper's 20.82)")
    ap.add_argument("--tcs", type=float, nargs="+", default=list(TCS),
                    help="the event-driven strategy's TC times")
    ap.add_argument("--max-periods", type=int, default=6,
                    help="simulate's max_periods (a run not steady by then measures its last)")
    ap.add_argument("--drift", action="store_true",
                    help='measure the profile too: its drift test sends a drifting run on')
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    rows = []
    for nu, e in (tuple(float(x) for x in sc.split(",")) for sc in a.scenes):
        v0 = "" if a.v0 is None else f", v0 = {a.v0:g}"
        print(f"nu = {nu}, e = {e}{v0}, L = {a.L:g} (T11, T22, -T21)", flush=True)
        if a.soft:
            rows += soft_ladder(a, nu, e)
            continue
        for tc in a.tcs if "event" in a.ladders else ():
            r = run(a.seeds, a.cpd, a.v0, a.L, a.max_periods, a.drift, nu=nu, e=e,
                    strategy="event", tc=tc)
            print(f"  event tc {tc:g}: {fmt(r)}  TC-elastic per event "
                  f"{r['tc_fired_per_event']:.3f}, steady {r['steady']}/{a.seeds}, "
                  f"{r['wall']:.1f} s/run", flush=True)
            rows.append(dict(nu=nu, e=e, v0=a.v0, L=a.L, method="event", knob=tc, **r))
        for rule in (None, "contact_time"):
            if (rule or "classic") not in a.ladders:
                continue
            ladder = []
            for tol in TOLERANCES:
                r = run(a.seeds, a.cpd, a.v0, a.L, a.max_periods, a.drift, nu=nu, e=e,
                        tolerance=tol, correction=rule)
                print(f"  overlap {rule or 'classic'} tol {tol:g}: {fmt(r)}  steady "
                      f"{r['steady']}/{a.seeds}, {r['wall']:.1f} s/run", flush=True)
                rows.append(dict(nu=nu, e=e, v0=a.v0, L=a.L,
                                 method=f"overlap {rule or 'classic'}", knob=tol, **r))
                ladder.append(r)
            ext = [extrapolate(TOLERANCES, [r["mean"][q] for r in ladder],
                               [r["err"][q] for r in ladder]) for q in range(3)]
            print(f"  overlap {rule or 'classic'} extrapolated to 0: "
                  + "  ".join(f"{m:.4f} +- {s:.4f}" for m, s in ext), flush=True)
            rows.append(dict(nu=nu, e=e, v0=a.v0, L=a.L,
                             method=f"overlap {rule or 'classic'} -> 0", knob=0.0,
                             mean=[m for m, _ in ext], err=[s for _, s in ext]))
    if a.out:
        with open(a.out, "w") as f:
            json.dump(dict(args=vars(a), rows=rows), f, indent=1)


if __name__ == "__main__":
    main()
