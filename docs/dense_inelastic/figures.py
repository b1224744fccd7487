"""The figures of docs/dense_inelastic.md from the study's JSON outputs:

    python docs/dense_inelastic/figures.py --out docs/dense_inelastic PART.json ...

A later file's row replaces an earlier one's for the same scene, method and knob (as in
`table.py`), so list the parts in the order the table takes them. Scenes with v0 are left out.

- `estimates.png`: for each scene, every estimate of the hard-disk T11 (the event-driven
  strategy at each TC time, the overlap method extrapolated to a zero tolerance with either
  rule, soft disks extrapolated to a zero contact time), relative to their weighted mean
  over the small-knob estimates (tc <= 1e-8 and the three extrapolations), one standard error
  either way.
- `ladders.png`: T11 along each ladder (TC time, tolerance, contact time) at nu = 0.6 and 0.7,
  with the weighted line of each overlap and soft ladder down to its value at zero.
- `seeds.png` (from rows that keep each seed's value, of any cell): each seed's T11 at each
  TC time.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from table import PAPER_L, in_paper_cell  # noqa: E402  (beside this script)

TCS = (1e-4, 1e-6, 1e-8, 1e-10)
#: The estimates of the limit, in the order drawn: (method, knob, label).
ESTIMATES = (
    ("event", 1e-4, "event, tc = 1e-4"),
    ("event", 1e-6, "event, tc = 1e-6 (default)"),
    ("event", 1e-8, "event, tc = 1e-8"),
    ("event", 1e-10, "event, tc = 1e-10"),
    ("overlap classic -> 0", 0.0, "overlap classic -> 0"),
    ("overlap contact_time -> 0", 0.0, "overlap corrected -> 0"),
    ("soft -> 0", 0.0, "soft -> 0"),
)
#: Those the reference line of a scene averages (the small-knob ones).
LIMITS = {("event", 1e-8), ("event", 1e-10), ("overlap classic -> 0", 0.0),
          ("overlap contact_time -> 0", 0.0), ("soft -> 0", 0.0)}
COLOURS = {0.0: "tab:blue", 0.1: "tab:orange", 0.2: "tab:green", 0.3: "tab:red"}


def load(paths: list[str]) -> dict:
    """(L, nu, e, method, knob) -> row, a later file's row replacing an earlier one's; v0
    scenes left out (L rounded to 0.01; rows without an L are of the paper's cell)."""
    rows = {}
    for path in paths:
        for r in json.load(open(path))["rows"]:
            if r.get("v0") is None:
                cell = PAPER_L if in_paper_cell(r) else round(r["L"], 2)
                rows[(cell, r["nu"], r["e"], r["method"], r["knob"])] = r
    return rows


def paper_cell(rows: dict) -> dict:
    """The rows of the paper's cell, keyed (nu, e, method, knob)."""
    return {key[1:]: r for key, r in rows.items() if key[0] == PAPER_L}


def scenes(rows: dict) -> list[tuple[float, float]]:
    return sorted({(nu, e) for nu, e, method, _ in rows if method == "event"})


def estimates(rows: dict, out: Path) -> None:
    style = {"event": ("o", None), "overlap classic -> 0": ("D", "tab:blue"),
             "overlap contact_time -> 0": ("s", "tab:orange"), "soft -> 0": ("v", "tab:green")}
    greys = dict(zip(TCS, ("0.75", "0.55", "0.3", "0.0"), strict=True))
    fig, ax = plt.subplots(figsize=(9.5, 7))
    labels, seen = [], set()
    for k, (nu, e) in enumerate(reversed(scenes(rows))):
        found = [(m, knob, lab, rows[(nu, e, m, knob)]) for m, knob, lab in ESTIMATES
                 if (nu, e, m, knob) in rows]
        lim = np.array([(r["mean"][0], r["err"][0]) for m, knob, _, r in found
                        if (m, knob) in LIMITS])
        w = 1.0 / lim[:, 1] ** 2
        ref = float(np.sum(w * lim[:, 0]) / np.sum(w))
        for n, (m, knob, lab, r) in enumerate(found):
            mark, colour = style[m]
            ax.errorbar(100 * (r["mean"][0] / ref - 1), k + 0.1 * (n - 3),
                        xerr=100 * r["err"][0] / ref, fmt=mark, ms=5, capsize=2,
                        color=colour or greys[knob], label=None if lab in seen else lab)
            seen.add(lab)
        labels.append(f"nu = {nu}, e = {e}\nT11 = {ref:.3f}")
    ax.axvline(0, color="k", lw=0.8)
    ax.set_yticks(range(len(labels)), labels, fontsize=8)
    ax.set_xlabel("T11 against the weighted mean of the small-knob estimates (%)")
    ax.set_title("Hard-disk T11 of dense inelastic shear, every estimate (L = 20.82)",
                 fontsize=10)
    handles, names = ax.get_legend_handles_labels()
    order = [names.index(lab) for _, _, lab in ESTIMATES if lab in names]
    ax.legend([handles[i] for i in order], [names[i] for i in order], fontsize=7,
              loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "estimates.png", dpi=130)
    plt.close(fig)


def ladder(ax, rows: dict, nu: float, method: str, scale: float = 1.0) -> None:
    """One ladder per e: its points, and for overlap and soft ladders the weighted line
    through the three smallest knobs down to the value at zero."""
    for e in sorted({e for n, e, m, _ in rows if n == nu and m == method}):
        pts = sorted((k, r) for (n, ee, m, k), r in rows.items()
                     if n == nu and ee == e and m == method)
        x = np.array([k for k, _ in pts]) * scale
        y = np.array([r["mean"][0] for _, r in pts])
        s = np.array([r["err"][0] for _, r in pts])
        ax.errorbar(x, y, yerr=s, fmt="o-", ms=4, capsize=2, color=COLOURS[e],
                    label=f"e = {e}")
        zero = rows.get((nu, e, f"{method} -> 0", 0.0))
        if zero is not None and len(x) >= 2:
            keep = np.argsort(x)[:3]
            slope, at0 = np.polyfit(x[keep], y[keep], 1, w=1 / s[keep])
            xs = np.array([0.0, x[keep].max()])
            ax.plot(xs, at0 + slope * xs, "--", color=COLOURS[e], lw=0.8)
            ax.errorbar([0.0], [zero["mean"][0]], yerr=[zero["err"][0]], fmt="D", ms=5,
                        capsize=2, color=COLOURS[e])


def ladders(rows: dict, out: Path) -> None:
    fig, axes = plt.subplots(2, 4, figsize=(13, 6.5), sharey="row")
    for row, nu in zip(axes, (0.6, 0.7), strict=True):
        ev = row[0]
        for e in sorted({e for n, e, m, _ in rows if n == nu and m == "event"}):
            pts = [(tc, rows[(nu, e, "event", tc)]) for tc in TCS if (nu, e, "event", tc) in rows]
            ev.errorbar([tc for tc, _ in pts], [r["mean"][0] for _, r in pts],
                        yerr=[r["err"][0] for _, r in pts], fmt="o-", ms=4, capsize=2,
                        color=COLOURS[e], label=f"e = {e}")
        ev.set_xscale("log")
        ev.invert_xaxis()
        ev.set_xlabel("TC time")
        ev.set_ylabel(f"T11 at nu = {nu}")
        ev.set_title(f"event-driven, nu = {nu}", fontsize=9)
        ev.legend(fontsize=7)
        for ax, method, name in ((row[1], "overlap classic", "overlap, classic rule"),
                                 (row[2], "overlap contact_time", "overlap, corrected rule")):
            ladder(ax, rows, nu, method, scale=100)
            ax.set_xlabel("tolerance (%)")
            ax.set_title(f"{name}, nu = {nu}", fontsize=9)
        ladder(row[3], rows, nu, "soft", scale=100)
        row[3].set_xlabel("contact time (% of the mean free time)")
        row[3].set_title(f"soft disks, nu = {nu}", fontsize=9)
        for ax in row:
            ax.grid(alpha=0.3)
    fig.suptitle("T11 along each ladder; diamonds: the weighted line's value at zero",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "ladders.png", dpi=130)
    plt.close(fig)


def seeds(rows: dict, out: Path) -> None:
    """`rows` of every cell, as `load` keys them."""
    kept = sorted({(cell, nu, e) for (cell, nu, e, m, _), r in rows.items()
                   if m == "event" and "values" in r})
    if not kept:
        return
    cells = sorted({cell for cell, _, _ in kept})
    pairs = sorted({(nu, e) for _, nu, e in kept})
    fig, axes = plt.subplots(len(cells), len(pairs), figsize=(4.5 * len(pairs), 3.6 * len(cells)),
                             sharey=True, squeeze=False)
    rng = np.random.default_rng(0)
    for row in axes:  # a cell without this scene keeps its panel empty: not drawn
        for ax in row:
            ax.set_visible(False)
    for cell, nu, e in kept:
        ax = axes[cells.index(cell)][pairs.index((nu, e))]
        ax.set_visible(True)
        for n, tc in enumerate(TCS):
            r = rows.get((cell, nu, e, "event", tc))
            if r is None or "values" not in r:
                continue
            v = np.array(r["values"])[:, 0]
            ax.plot(n + 0.15 * rng.standard_normal(len(v)), v, ".", color=COLOURS[e],
                    alpha=0.6)
            ax.errorbar([n + 0.35], [v.mean()], yerr=[v.std(ddof=1) / np.sqrt(len(v))],
                        fmt="_k", ms=12, capsize=3)
        ax.set_xticks(range(len(TCS)), [f"{tc:g}" for tc in TCS])
        ax.set_xlabel("TC time")
        ax.set_title(f"nu = {nu}, e = {e}, L = {cell:g}: each seed's T11", fontsize=9)
        ax.grid(alpha=0.3)
    for row in axes:
        row[0].set_ylabel("T11")
    fig.tight_layout()
    fig.savefig(out / "seeds.png", dpi=130)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("parts", nargs="+")
    ap.add_argument("--out", default="docs/dense_inelastic")
    a = ap.parse_args()
    rows = load(a.parts)
    out = Path(a.out)
    estimates(paper_cell(rows), out)
    ladders(paper_cell(rows), out)
    seeds(rows, out)


if __name__ == "__main__":
    main()
