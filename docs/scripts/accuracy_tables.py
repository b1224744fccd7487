"""The accuracy-cost tables of README.md and docs/accuracy.md, from the CSVs that
``granshear accuracy ... --out docs/accuracy/nuX`` writes:

    python docs/scripts/accuracy_tables.py

Each table sits between ``<!-- accuracy table: docs/accuracy/nuX -->`` and
``<!-- end accuracy table -->``; this rewrites what is between them in both files. The
advisor's checked picks (``docs/accuracy/advisor_check.py``) sit between
``<!-- advisor table: docs/accuracy/advisor -->`` and ``<!-- end advisor table -->``, and each
ladder's best of the same advices between ``<!-- ladders table: docs/accuracy/advisor -->`` and
``<!-- end ladders table -->``.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[2]
FILES = (ROOT / "README.md", ROOT / "docs" / "accuracy.md")
NAMES = {"overlap": "overlap (classic)", "overlap+contact_time": "overlap (contact time)"}
BLOCK = re.compile(r"(<!-- accuracy table: (\S+) -->\n).*?(<!-- end accuracy table -->)",
                   re.S)
ADVISOR = re.compile(r"(<!-- advisor table: (\S+) -->\n).*?(<!-- end advisor table -->)", re.S)
LADDERS = re.compile(r"(<!-- ladders table: (\S+) -->\n).*?(<!-- end ladders table -->)", re.S)
STRESSES = ("T11", "T22", "-T21")
PICKS = {"event": "event-driven", "overlap": "overlap, classic",
         "overlap+contact_time": "overlap, contact time", "soft": "soft"}


def _knob(r: pd.Series) -> str:
    if r.strategy == "event":
        return "exact"
    if r.strategy.startswith("overlap"):
        return f"tolerance {100 * r.value:g}%"
    return f"t_c = {r.value:g} t_free"


def tables(folder: Path) -> str:
    t = pd.read_csv(folder / "accuracy.csv")
    x = pd.read_csv(folder / "extrapolated.csv")
    out = ["| strategy | knob | wall s/run | T11 | dev | T22 | dev | -T21 | dev |",
           "|---|---|---|---|---|---|---|---|---|"]
    for _, r in t.iterrows():
        out.append(f"| {NAMES.get(r.strategy, r.strategy)} | {_knob(r)} | {r.wall_time:.2f} | "
                   + " | ".join(f"{r[q]:.3f} | {100 * r[q + '_dev']:+.1f}%"
                                for q in ("T11", "T22", "-T21")) + " |")
    out += ["", "| ladder, extrapolated to a zero knob | T11 | dev | T22 | dev | -T21 | dev |",
            "|---|---|---|---|---|---|---|"]
    for _, r in x.iterrows():
        out.append(f"| {NAMES.get(r.strategy, r.strategy)} | "
                   + " | ".join(f"{r[q]:.3f} ± {r[q + '_err']:.3f} | {100 * r[q + '_dev']:+.1f}%"
                                for q in ("T11", "T22", "-T21")) + " |")
    return "\n".join(out) + "\n"


def advisor_table(out: Path) -> str:
    """The advisor's picks checked by running them (docs/accuracy/advisor_check.py)."""
    ref = pd.read_csv(out / "reference.csv")
    chk = pd.read_csv(out / "check.csv")
    lines = ["| nu | target | pick | period (collisions/disk) | predicted error (bias, se) | "
             "reached: T11, T22, -T21 | worst | wall s: pilots | run predicted | run taken |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for _, c in chk.sort_values(["nu", "target"], ascending=[True, False]).iterrows():
        knob = "" if pd.isna(c["value"]) else f" at {100 * c['value']:.2g}%"
        reached = ", ".join(f"{100 * c[f'{q}_rms_dev']:.2f}%" for q in STRESSES)
        lines.append(
            f"| {c['nu']:g} | {100 * c['target']:g}% | {PICKS[c['strategy']]}{knob} | "
            f"{int(c['collisions_per_disk']):,d} | {100 * c['predicted_error']:.2f}% "
            f"({100 * c['predicted_bias']:.2f}%, {100 * c['predicted_se']:.2f}%) | {reached} | "
            f"{100 * c['rms_dev']:.2f}% | {c['pilot_wall_time']:.1f} | "
            f"{c['predicted_wall_time']:.3g} | {c['wall_time']:.3g} |")
    errs = ", ".join(f"nu = {r['nu']:g}: {100 * max(r[f'{q}_err'] / r[q] for q in STRESSES):.2f}%"
                     for _, r in ref.iterrows())
    lines.append("")
    lines.append(f"Reference (event-driven, {int(ref['seeds'].iloc[0])} seeds of 3 periods of "
                 f"{int(ref['collisions_per_disk'].iloc[0]):,d} collisions per disk, the last "
                 f"two averaged): standard error {errs}.")
    return "\n".join(lines)


def ladders_table(out: Path) -> str:
    """Each ladder's best of the same advices, as predicted (wall time per run, its knob)."""
    chk = pd.read_csv(out / "check.csv")
    ladders = ("event", "overlap", "overlap+contact_time")
    lines = ["| nu | target | " + " | ".join(PICKS[s] for s in ladders) + " | pick |",
             "|---|---|---|---|---|---|"]
    for _, c in chk.sort_values(["nu", "target"], ascending=[True, False]).iterrows():
        cells = []
        for s in ladders:
            t, v = c[f"{s}_predicted_wall_time"], c[f"{s}_value"]
            if not math.isfinite(t):
                cells.append("not reached")
            else:
                cells.append(f"{t:.3g} s" + ("" if pd.isna(v) else f" at {100 * v:.2g}%"))
        lines.append(f"| {c['nu']:g} | {100 * c['target']:g}% | " + " | ".join(cells)
                     + f" | {PICKS[c['strategy']]} |")
    return "\n".join(lines)


def main() -> None:
    for path in FILES:
        text = path.read_text()
        new = BLOCK.sub(lambda m: m.group(1) + tables(ROOT / m.group(2)) + m.group(3), text)
        for pattern, table in ((ADVISOR, advisor_table), (LADDERS, ladders_table)):
            new = pattern.sub(lambda m, table=table: m.group(1) + table(ROOT / m.group(2))
                              + "\n" + m.group(3), new)
        if new != text:
            path.write_text(new)
            print(f"rewrote the tables of {path.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
