"""Validation against Hopkins & Louge (1991), Table I: ``python -m granshear.validate``, the
same command as ``granshear table1`` (the same options: ``--seeds``, ``--L-over-d``,
``--collisions-per-disk``, ``--max-periods``, ``--threads``).

Runs the rows of the paper at one cell size (L/d = 21 by default) with several seeds and prints
ours (mean +/- standard error across seeds) beside the paper's. The paper's values are single
runs with a statistical error of a few percent, taken here as 3%; a value agrees when it is
within 10% or within twice the combined uncertainty sqrt(sem^2 + (0.03 paper)^2), whichever is
larger.
"""

from __future__ import annotations

import csv
import math
from importlib import resources
from typing import Any

import numpy as np

from .checks import int_option
from .errors import ParameterError
from .run import simulate
from .scene import CLASSIC_L, Scene

__all__ = ["paper_rows", "paper_sizes", "validate", "format_table", "main"]

PAPER_REL_ERR = 0.03
AGREE_REL = 0.10
COLUMNS = (("kin_T11", "kinetic", 0, 0, 1), ("kin_mT21", "kinetic", 1, 0, -1),
           ("kin_T22", "kinetic", 1, 1, 1), ("coll_T11", "collisional", 0, 0, 1),
           ("coll_mT21", "collisional", 1, 0, -1), ("coll_T22", "collisional", 1, 1, 1))
_L_OF = {21: CLASSIC_L[32], 42: CLASSIC_L[64], 83: CLASSIC_L[128], 167: CLASSIC_L[256]}


def paper_rows() -> list[dict[str, float]]:
    """The rows of Hopkins & Louge (1991) Table I shipped with the package."""
    text = resources.files("granshear").joinpath("data/hopkins_louge_1991.csv").read_text()
    lines = [ln for ln in text.splitlines() if ln and not ln.startswith("#")]
    rows = []
    for r in csv.DictReader(lines):
        rows.append({k: float(v) for k, v in r.items() if v != ""})
    return rows


def paper_sizes() -> list[int]:
    """The cell sizes L/d, as the paper quotes them, of the rows shipped with the package."""
    return sorted({int(r["L_over_d"]) for r in paper_rows()})


def validate(*, L_over_d: int = 21, seeds: int = 4, collisions_per_disk: int = 500,  # noqa: N803
             max_periods: int = 6, threads: int | None = None,
             rows: list[tuple[float, float]] | None = None) -> list[dict[str, Any]]:
    """Run the paper's rows at one cell size with ``seeds`` seeds each; one dict per value."""
    if L_over_d not in paper_sizes():
        raise ParameterError(f"L_over_d = {L_over_d!r}: the paper's table has rows at L/d = "
                             f"{', '.join(map(str, paper_sizes()))} only")
    seeds = int_option("seeds", seeds, 1)
    out = []
    for row in paper_rows():
        if row["L_over_d"] != L_over_d:
            continue
        if rows is not None and (row["nu"], row["e"]) not in rows:
            continue
        results = [simulate(Scene(nu=row["nu"], e=row["e"], L=_L_OF[L_over_d], seed=s),
                            collisions_per_disk=collisions_per_disk, max_periods=max_periods,
                            threads=threads, progress=False) for s in range(1, seeds + 1)]
        for col, part, i, j, sign in COLUMNS:
            vals = np.array([sign * getattr(r.stress, part)[i, j] for r in results])
            mean = float(vals.mean())
            sem = float(vals.std(ddof=1) / math.sqrt(len(vals))) if len(vals) > 1 else math.nan
            paper = row[col]
            combined = math.hypot(sem if math.isfinite(sem) else 0.0, PAPER_REL_ERR * paper)
            rel = mean / paper - 1.0
            out.append(dict(nu=row["nu"], e=row["e"], L_over_d=L_over_d, quantity=col,
                            ours=mean, sem=sem, paper=paper, rel_diff=rel,
                            agrees=abs(mean - paper) <= max(AGREE_REL * paper, 2 * combined),
                            seeds=seeds, steady=all(r.steady for r in results),
                            wall_time=sum(r.wall_time for r in results)))
    return out


def format_table(rows: list[dict[str, Any]]) -> str:
    lines = [f"{'nu':>5} {'e':>4} {'quantity':>10} {'ours':>16} {'paper':>7} {'rel diff':>9}  ok",
             "-" * 60]
    for r in rows:
        lines.append(f"{r['nu']:>5} {r['e']:>4} {r['quantity']:>10} "
                     f"{r['ours']:>8.4f} ± {r['sem']:<6.4f} {r['paper']:>7.3f} "
                     f"{100 * r['rel_diff']:>+8.1f}%  {'yes' if r['agrees'] else 'NO'}")
    n_ok = sum(r["agrees"] for r in rows)
    lines.append(f"{n_ok} of {len(rows)} values agree (within 10% or twice the combined "
                 f"uncertainty, the paper's taken as {100 * PAPER_REL_ERR:.0f}%)")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """``python -m granshear.validate ARGS``: ``granshear table1 ARGS``; the exit status."""
    import sys

    from .cli import main as cli_main

    return cli_main(["table1", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    raise SystemExit(main())
