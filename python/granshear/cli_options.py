"""The command line's options for a scene, its measurements and its output, shared by
``granshear run``, ``resume``, ``sweep`` and ``study size`` (:mod:`granshear.cli` holds the
commands). Each option is a field of :class:`~granshear.Scene` or an argument of
:func:`~granshear.simulate`; what is not given keeps the API's default."""

from __future__ import annotations

import argparse
import csv
import io
from pathlib import Path
from typing import Any

from ._jsontext import strict_json
from .contact import Bidisperse, Rough, UniformSizes
from .errors import ParameterError
from .scene import STRATEGIES

__all__ = ["add_scene_options", "scene_kwargs", "add_measure_option", "measure_of",
           "add_run_options", "add_table1_options", "add_format_option", "emit_row",
           "table_json", "write_table", "MEASURE_NAMES"]

#: Measurements by name (``--measure``); the trajectory has its own options.
MEASURE_NAMES = ("spectrum", "pair_correlation", "velocity_distribution", "snapshots",
                 "collisions", "profile")


def add_scene_options(p: argparse.ArgumentParser) -> None:
    """Every field of a Scene besides nu, e, L and the seed (each command adds those)."""
    g = p.add_argument_group("scene (defaults: those of granshear.Scene)")
    g.add_argument("--strategy", choices=STRATEGIES, default=None,
                   help="overlap (default: the hard-disk overlap method), soft "
                        "(spring-dashpot disks) or event (exact event-driven hard disks)")
    g.add_argument("--tolerance", type=float, default=None, metavar="FRACTION",
                   help="overlap method: target mean overlap of collisions as a fraction of d "
                        "(default: the classic 2%% at nu = 0.1, 1%% at 0.3, 0.5%% at 0.6); "
                        "halving it doubles the cost")
    g.add_argument("--overlap-rule", choices=("all", "first"), default=None,
                   help="overlap method: average the overlap over all detected collisions "
                        "(default, the paper's) or over first contacts only")
    g.add_argument("--dt-floor", type=float, default=None, metavar="FRACTION",
                   help="overlap method: the step never falls below this fraction of what the "
                        "first contacts ask for (default 0.1)")
    g.add_argument("--correction", choices=("contact_time",), default=None,
                   help="overlap method: apply each collision at its contact instant within "
                        "the step (default: the paper's classic rule, at the end of the step)")
    g.add_argument("--contact-time", type=float, default=None, metavar="T",
                   help="soft disks: duration of a contact in 1/gamma (default: 2%% of the "
                        "kinetic theory's mean free time)")
    g.add_argument("--steps-per-contact", type=float, default=None, metavar="N",
                   help="soft disks: steps per contact (default 50)")
    g.add_argument("--tc", type=float, default=None, metavar="T",
                   help="event-driven: the TC time against inelastic collapse, in 1/gamma "
                        "(default 1e-6; 0 turns it off)")
    g.add_argument("--gamma", type=float, default=None, metavar="RATE",
                   help="shear rate (default 1; the scaled stresses do not depend on it)")
    g.add_argument("--rough", type=float, nargs=2, default=None, metavar=("MU", "BETA0"),
                   help="rough disks (Walton's law): friction 0 <= MU <= 1e6 and tangential "
                        "restitution BETA0 in [-1, 1] (default: smooth disks)")
    sizes = g.add_mutually_exclusive_group()
    sizes.add_argument("--bidisperse", type=float, nargs=2, default=None,
                       metavar=("RATIO", "FRACTION"),
                       help="two sizes: a number FRACTION of large disks of diameter RATIO d "
                            "(default: equal disks)")
    sizes.add_argument("--uniform-sizes", type=float, default=None, metavar="MAX",
                       help="diameters spread evenly over [d, MAX d]")


#: Scene fields given as plain options, by their argparse names.
_FIELDS = ("strategy", "tolerance", "overlap_rule", "dt_floor", "correction", "contact_time",
           "steps_per_contact", "tc", "gamma")


def scene_kwargs(args: argparse.Namespace, e: float | None = None) -> dict[str, Any]:
    """The Scene fields the options give (none that was left out); with ``--rough``, the
    contact law of restitution ``e``."""
    out = {k: getattr(args, k) for k in _FIELDS if getattr(args, k) is not None}
    if args.rough is not None:
        if e is None:
            raise ParameterError("--rough: rough disks need one e (give a single --e)")
        out["contact"] = Rough(e=e, mu=args.rough[0], beta0=args.rough[1])
    if args.bidisperse is not None:
        out["diameters"] = Bidisperse(ratio=args.bidisperse[0], fraction=args.bidisperse[1])
    elif args.uniform_sizes is not None:
        out["diameters"] = UniformSizes(max=args.uniform_sizes)
    return out


def add_measure_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--measure", nargs="+", choices=MEASURE_NAMES, default=[], metavar="NAME",
                   help="also measure these, besides the stresses: "
                        + ", ".join(MEASURE_NAMES))


def measure_of(args: argparse.Namespace) -> tuple[str, ...]:
    names = list(dict.fromkeys(args.measure + (["spectrum"] if getattr(
        args, "spectrum", False) else [])))
    return ("stress", *names)


def add_run_options(p: argparse.ArgumentParser, cpd_default: int | None = 500) -> None:
    p.add_argument("--collisions-per-disk", type=int, default=cpd_default, metavar="N",
                   help="length of a period: each disk collides N times on average "
                        "(default 500, the paper's)")
    p.add_argument("--max-periods", type=int, default=6, metavar="N",
                   help="give up on a steady state after N periods (default 6)")


def add_table1_options(p: argparse.ArgumentParser) -> None:
    """The options of ``granshear table1`` (``python -m granshear.validate`` is that command)."""
    p.add_argument("--seeds", type=int, default=4, metavar="N",
                   help="seeds per row (default 4)")
    p.add_argument("--L-over-d", type=int, default=21, dest="L_over_d", metavar="N",
                   help="cell size of the rows to run, as the paper quotes it (default 21)")
    add_run_options(p)
    p.add_argument("--threads", type=int, default=None, metavar="N",
                   help="worker threads per run (default: all cores)")


def add_format_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--format", choices=("text", "json", "csv"), default="text",
                   help="what is printed: the readable summary (default), or the flat numbers "
                        "as JSON or as CSV (a header and one row per run)")


def emit_row(rows: list[dict[str, Any]], fmt: str) -> str:
    """Rows as JSON (one object, or a list) or CSV (the union of their columns)."""
    if fmt == "json":
        return strict_json(rows[0] if len(rows) == 1 else rows)
    columns = list(dict.fromkeys(k for r in rows for k in r))
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buf.getvalue().rstrip("\n")


def table_json(df: Any) -> str:
    """A sweep's table as JSON records, every float to the last bit, missing values null."""
    rows = df.astype(object).where(df.notna(), None).to_dict("records")
    return strict_json(rows)


def write_table(df: Any, path: Path) -> None:
    """A sweep's table to ``path``: JSON records for ``.json``, else CSV."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix.lower() == ".json":
        path.write_text(table_json(df) + "\n")
    else:
        df.to_csv(path, index=False)
