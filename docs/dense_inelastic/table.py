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


def main() -> None:
    # The cell of the table: rows of other cells (study.py --L) are left out.
    rows = [r for path in sys.argv[1:] for r in json.load(open(path))["rows"]
            if abs(r.get("L", 20.82) - 20.82) < 0.01]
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
