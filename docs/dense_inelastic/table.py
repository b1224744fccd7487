"""The summary table of docs/dense_inelastic.md from the study's JSON outputs:

    python docs/dense_inelastic/table.py docs/dense_inelastic/part*.json

One row per scene: T11 of the event-driven strategy at each TC time, of the overlap method
extrapolated to a zero tolerance (classic and corrected) and of soft disks extrapolated to a
zero contact time (the last soft ladder given), each with its standard error.
"""

from __future__ import annotations

import json
import sys


def cell(r: dict) -> str:
    return f"{r['mean'][0]:.3f} ± {r['err'][0]:.3f}"


#: The paper's cell, `gs.CLASSIC_L[32]` = 20.817, that the table and the figures describe.
PAPER_L = 20.82


def in_paper_cell(row: dict) -> bool:
    """A row of the paper's cell (rows written before `study.py --L` carry no L: they are)."""
    return abs(row.get("L", PAPER_L) - PAPER_L) < 0.01


def main() -> None:
    rows = [r for path in sys.argv[1:] for r in json.load(open(path))["rows"]
            if in_paper_cell(r)]
    scenes = sorted({(r["nu"], r["e"], r.get("v0")) for r in rows},
                    key=lambda s: (s[0], s[1], s[2] or 0.0))
    print("| nu | e | v0 | event tc 1e-4 | 1e-6 (default) | 1e-8 | 1e-10 | classic -> 0 "
          "| corrected -> 0 | soft -> 0 |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for nu, e, v0 in scenes:
        mine = [r for r in rows if (r["nu"], r["e"], r.get("v0")) == (nu, e, v0)]
        ev = {r["knob"]: r for r in mine if r["method"] == "event"}
        ext = {r["method"]: r for r in mine if r["method"].endswith("-> 0")}
        if not ev:
            continue  # a soft ladder alone: its value joins the scene's row
        cols = [cell(ev[t]) for t in (1e-4, 1e-6, 1e-8, 1e-10)]
        cols += [cell(ext["overlap classic -> 0"]), cell(ext["overlap contact_time -> 0"])]
        soft = [r for r in rows if (r["nu"], r["e"], r.get("v0")) == (nu, e, v0)
                and r["method"] == "soft -> 0"]
        cols.append(cell(soft[-1]) if soft else "-")
        print(f"| {nu} | {e} | {v0 if v0 is not None else '-'} | " + " | ".join(cols) + " |")


if __name__ == "__main__":
    main()
