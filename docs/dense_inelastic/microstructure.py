"""What the runs of the dense inelastic study look like inside (issue 14, item 2: clusters).

    python docs/dense_inelastic/microstructure.py [--nu 0.7] [--e 0.1] [--L 20.82] [--seeds 16]
        [--cpd 2000] [--tcs 1e-8 1e-10] [--v0 V0] [--every 0.2] [--max-periods 6] [--drift]
        [--out FILE.json]
        [--figure FILE.png --figure-seed 0 --figure-colour order|clusters]
    python docs/dense_inelastic/microstructure.py --summarise PART.json ...

Reruns the event-driven runs of study.py (the same scene, seed and period, so the same runs and
the same stresses) with a GSD trajectory written as they go (frames every ``--every`` strain:
writing frames moves no disk), and measures the frames of each run's measured period with freud:

- ``psi6_local``: the mean of |psi_6| over the disks (each with its 6 nearest neighbours), the
  local hexagonal order (1 on a triangular lattice, about 0.4-0.5 in a dense fluid);
  ``psi6_global``: |the mean of psi_6|, the order of one orientation across the cell, and
  ``psi6_angle`` its orientation (arg / 6, degrees: 0 when rows of disks lie along the flow).
- ``psi6_strip_max``: the largest |mean of psi_6| over the disks of a strip about 4 d high
  across the cell (a band of ordered layers shows there before it shows in the whole cell).
- ``touching_1e-2``: the fraction of disks within 1.01 d of another one; ``largest_1e-2``:
  the fraction of the disks in the largest cluster of such near contacts (freud.cluster), the
  clusters of piled-up collisions inelastic collapse makes; ``_1e-3`` the same within 1.001 d.
- ``density_contrast``: the standard deviation of the area fraction over strips of 2 d across
  y, over its mean; ``band``: the root-mean-square of the strips' mean x-velocity less the
  imposed profile, over gamma L / 2. Both from the period's mean strip profiles (structure
  that persists, not one frame's noise). ``noise``: the density contrast of independent
  disks in independent frames, sqrt(strips / (J frames)); a dense fluid's is below it.

Each run's total T11 is printed beside them.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
import warnings

import freud
import numpy as np

import granshear as gs
from granshear.trajectory import cell_to_box, read_gsd

#: Per-disk values of one frame, by name.
PerDisk = dict[str, np.ndarray]


def measured_frames(r: gs.Result, frames: list[dict]) -> tuple[list[dict], int]:
    """The frames within the measured period (``periods[measured_period - 1]``) and their
    number; if it has none (it covered less strain than a frame's), the last one before it."""
    durations = [p.duration for p in r.periods]
    start = sum(durations[: r.measured_period - 1])
    end = start + durations[r.measured_period - 1]
    within = [f for f in frames if start <= f["time"] <= end]
    return within or [f for f in frames if f["time"] <= end][-1:], len(within)


#: The height of the strips of psi6_strip_max (about), in d.
STRIP = 4.0
#: The radius of the neighbourhood the figure averages psi_6 over, in d.
COARSE = 2.5
#: Near contacts: centres closer than these (in d).
NEAR = {"1e-2": 1.01, "1e-3": 1.001}


def frame_system(f: dict) -> tuple[freud.box.Box, np.ndarray]:
    """A frame as freud takes it: the sliding cell as a tilted box, and the disks in it."""
    L, offset = f["L"], f["offset"]
    return (freud.box.Box(Lx=L, Ly=L, xy=offset / L, is2D=True),
            cell_to_box(f["positions"], L, offset))


def frame_order(f: dict) -> tuple[dict[str, float], PerDisk]:
    """psi_6 and the near-contact clusters of one frame, through the sliding box, and per disk
    its psi_6 ("order") and the size of its cluster of contacts within 1.001 d ("clusters")."""
    L = f["L"]
    box, points = frame_system(f)
    hexatic = freud.order.Hexatic(k=6)
    hexatic.compute((box, points), neighbors=dict(num_neighbors=6, exclude_ii=True))
    psi = hexatic.particle_order
    mean = np.mean(psi)
    n = max(1, round(L / STRIP))  # strips of equal height, about STRIP
    strips = np.minimum((f["positions"][:, 1] * (n / L)).astype(int), n - 1)
    in_strip = np.bincount(strips, weights=psi.real) + 1j * np.bincount(strips, weights=psi.imag)
    in_strip /= np.maximum(np.bincount(strips), 1)
    out = dict(psi6_local=float(np.mean(np.abs(psi))), psi6_global=float(abs(mean)),
               psi6_angle=float(np.degrees(np.angle(mean)) / 6),
               psi6_strip_max=float(np.abs(in_strip).max()))
    query = freud.locality.AABBQuery(box, points)
    per_disk = dict(order=psi)
    for name, r_max in NEAR.items():
        # One neighbour list a threshold: the near contacts and their clusters.
        nlist = query.query(points, dict(r_max=r_max, exclude_ii=True)).toNeighborList()
        clusters = freud.cluster.Cluster()
        clusters.compute((box, points), neighbors=nlist)
        out[f"touching_{name}"] = np.unique(nlist.query_point_indices).size / len(points)
        sizes = np.bincount(clusters.cluster_idx)
        out[f"largest_{name}"] = sizes.max() / len(points)
        if name == "1e-3":
            per_disk["clusters"] = sizes[clusters.cluster_idx]
    return out, per_disk


def strip_profiles(frames: list[dict], L: float, gamma: float) -> dict[str, float]:
    """Area fraction and mean x-velocity in strips of about 2 d, averaged over the frames."""
    n = max(1, round(L / 2))
    edges = np.linspace(0.0, L, n + 1)
    counts, momenta = np.zeros(n), np.zeros(n)
    for f in frames:
        y, u = f["positions"][:, 1], f["velocities"][:, 0]
        k = np.clip(np.searchsorted(edges, y, side="right") - 1, 0, n - 1)
        counts += np.bincount(k, minlength=n)
        momenta += np.bincount(k, weights=u, minlength=n)
    nu = counts / len(frames) * (np.pi / 4) / (L * L / n)
    centres = 0.5 * (edges[1:] + edges[:-1])
    u = momenta / np.maximum(counts, 1)
    du = u - gamma * (centres - L / 2)
    j = len(frames[0]["positions"])
    return dict(density_contrast=float(np.std(nu) / np.mean(nu)),
                band=float(np.sqrt(np.mean(du * du)) / (gamma * L / 2)),
                noise=float(np.sqrt(n / (j * len(frames)))))


def run(nu: float, e: float, L: float, seed: int, cpd: int, tc: float, v0: float | None,
        every: float, workdir: str, max_periods: int = 6, drift: bool = False
        ) -> tuple[dict, tuple[dict, PerDisk]]:
    """One run's measures, and its last measured frame with its per-disk measures."""
    contact = gs.Smooth(e, v0=v0) if v0 is not None else None
    kw = dict(contact=contact) if contact is not None else dict(e=e)
    scene = gs.Scene(nu=nu, L=L, seed=seed, strategy="event", tc=tc, **kw)
    path = os.path.join(workdir, f"run_{seed}_{tc:g}.gsd")
    t = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gs.NoSteadyStateWarning)
        r = gs.simulate(scene, collisions_per_disk=cpd, max_periods=max_periods,
                        progress=False, threads=1, trajectory=path, trajectory_every=every,
                        measure=("stress", "profile") if drift else ("stress",))
    wall = time.perf_counter() - t
    frames, within = measured_frames(r, read_gsd(path))
    os.remove(path)
    T = r.stress.kinetic + r.stress.collisional
    measured = [frame_order(f) for f in frames]
    orders = [o for o, _ in measured]
    out = dict(seed=seed, tc=tc, T11=float(T[0, 0]), steady=bool(r.steady),
               temperature=float(r.temperature), frames=within, wall=wall,
               tc_fired=r.diagnostics.tc_fired / max(r.diagnostics.events, 1))
    out.update({k: float(np.mean([o[k] for o in orders])) for k in orders[0]})
    out.update(strip_profiles(frames, L, scene.gamma))
    return out, (frames[-1], measured[-1][1])


def coarse(f: dict, psi: np.ndarray) -> np.ndarray:
    """Each disk's psi_6 averaged over the disks within COARSE of it (itself included)."""
    box, points = frame_system(f)
    nlist = freud.locality.AABBQuery(box, points).query(
        points, dict(r_max=COARSE, exclude_ii=False)).toNeighborList()
    n = len(points)
    total = (np.bincount(nlist.query_point_indices, weights=psi[nlist.point_indices].real,
                         minlength=n)
             + 1j * np.bincount(nlist.query_point_indices,
                                weights=psi[nlist.point_indices].imag, minlength=n))
    return total / np.bincount(nlist.query_point_indices, minlength=n)


def draw(last: dict[float, tuple[dict, PerDisk]], seed: int, colour: str, path: str) -> None:
    """The last measured frame of seed ``seed`` at each TC time, each disk coloured by the
    orientation of the hexagonal order around it (``colour="order"``: arg psi_6 / 6 of its
    neighbourhood, degrees: 0 where disks sit in rows along the flow) or by the size of its
    cluster of near contacts (``"clusters"``: within 1.001 d, log10 of the disks in it)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(last), figsize=(6.2 * len(last), 6.4), squeeze=False)
    for ax, (tc, (f, per_disk)) in zip(axes[0], sorted(last.items(), reverse=True),
                                       strict=True):
        if colour == "order":
            values = np.degrees(np.angle(coarse(f, per_disk["order"]))) / 6
            look = dict(cmap="twilight", value_range=(-30.0, 30.0),
                        label=f"arg psi_6 / 6 within {COARSE:g} d (degrees)")
        else:
            values = np.log10(per_disk["clusters"])
            look = dict(cmap="magma_r", value_range=(0.0, np.log10(len(values))),
                        label="log10 disks in its cluster of contacts within 1.001 d")
        gs.plot.snapshot(f["positions"], f["L"], offset=f["offset"], values=values, ax=ax,
                         title=f"tc = {tc:g}, seed {seed}, strain {f['time']:.1f}", **look)
    fig.savefig(path, dpi=110, bbox_inches="tight")


COLUMNS = ("T11", "psi6_local", "psi6_global", "psi6_angle", "psi6_strip_max",
           *(f"{k}_{n}" for n in NEAR for k in ("touching", "largest")),
           "density_contrast", "band", "temperature", "tc_fired")


def summarise(path: str) -> None:
    """Each column's median (and range) over the seeds of each TC time of a part, and its
    correlation with T11 over those seeds."""
    with open(path) as f:
        part = json.load(f)
    a = part["args"]
    v0 = "" if a["v0"] is None else f", v0 = {a['v0']:g}"
    print(f"{path}: nu = {a['nu']}, e = {a['e']}{v0}, L = {a['L']:g}, {a['seeds']} seeds")
    for tc in a["tcs"]:
        rows = [r for r in part["rows"] if r["tc"] == tc]
        t11 = np.array([r["T11"] for r in rows])
        print(f"  tc {tc:g}: median [min, max], correlation with T11 over the seeds")
        for k in COLUMNS:
            v = np.array([r[k] for r in rows])
            corr = "" if k == "T11" else f"  {np.corrcoef(t11, v)[0, 1]:+.2f}"
            print(f"    {k:17s} {np.median(v):.4f} [{v.min():.4f}, {v.max():.4f}]{corr}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--summarise", nargs="+", metavar="FILE.json",
                    help="print the medians and correlations of parts run before, and stop")
    ap.add_argument("--nu", type=float, default=0.7)
    ap.add_argument("--e", type=float, default=0.1)
    ap.add_argument("--L", type=float, default=gs.CLASSIC_L[32],
                    help="the cell's side (default the paper's 20.82, as study.py)")
    ap.add_argument("--seeds", type=int, default=16)
    ap.add_argument("--cpd", type=int, default=2000)
    ap.add_argument("--tcs", type=float, nargs="+", default=[1e-8, 1e-10])
    ap.add_argument("--v0", type=float, default=None)
    ap.add_argument("--every", type=float, default=0.2, help="strain between frames")
    ap.add_argument("--max-periods", type=int, default=6,
                    help="simulate's max_periods (a run not steady by then measures its last)")
    ap.add_argument("--drift", action="store_true",
                    help="measure the profile too: its drift test sends a drifting run on")
    ap.add_argument("--out", default=None)
    ap.add_argument("--figure", default=None,
                    help="draw the last measured frame of --figure-seed at each TC time here")
    ap.add_argument("--figure-seed", type=int, default=0)
    ap.add_argument("--figure-colour", choices=["order", "clusters"], default="order")
    a = ap.parse_args()
    if a.summarise:
        for path in a.summarise:
            summarise(path)
        return
    v0 = "" if a.v0 is None else f", v0 = {a.v0:g}"
    print(f"nu = {a.nu}, e = {a.e}{v0}, L = {a.L:g}, {a.cpd} collisions per disk a period",
          flush=True)
    rows, last = [], {}
    with tempfile.TemporaryDirectory() as workdir:
        for tc in a.tcs:
            print(f"event tc {tc:g}: seed  " + "  ".join(COLUMNS) + "  frames  noise", flush=True)
            for seed in range(a.seeds):
                row, frame = run(a.nu, a.e, a.L, seed, a.cpd, tc, a.v0, a.every, workdir,
                                 a.max_periods, a.drift)
                rows.append(row)
                if seed == a.figure_seed:
                    last[tc] = frame
                print(f"  {seed:2d}  " + "  ".join(f"{row[k]:.4f}" for k in COLUMNS)
                      + f"  {row['frames']}  {row['noise']:.4f}"
                      + ("" if row["steady"] else "  (not steady)"), flush=True)
    if a.out:
        with open(a.out, "w") as f:
            json.dump(dict(args=vars(a), rows=rows), f, indent=1)
    if a.figure and last:
        draw(last, a.figure_seed, a.figure_colour, a.figure)


if __name__ == "__main__":
    main()
