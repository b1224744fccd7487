"""The ``granshear`` command: run one flow (and resume it), reproduce the paper's Table I, sweep
a grid, or study the cell size. The options shared by several commands (the scene, the
measurements, the output) are in :mod:`granshear.cli_options`.

``granshear --help`` lists the commands and ``granshear COMMAND --help`` explains each one.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path
from typing import Any

from . import __version__
from ._jsontext import strict_json
from .checkpoint import check_writable
from .cli_options import (
    add_format_option,
    add_measure_option,
    add_run_options,
    add_scene_options,
    add_table1_options,
    emit_row,
    measure_of,
    scene_kwargs,
    table_json,
    write_table,
)
from .errors import CheckpointError, ParameterError, SimulationError
from .run import resume, simulate
from .scene import CLASSIC_L

__all__ = ["main", "build_parser"]

_INTRO = """\
Simulate rapid granular shear flows of inelastic disks in a sliding periodic cell (the overlap
method of Hopkins & Louge 1991). A flow is fixed by three numbers: the area fraction nu of the
disks, their coefficient of restitution e, and the side L of the square cell in disk diameters.
Stresses are reported dimensionless, T / (rho d^2 gamma^2), with normal stresses positive in
compression and -T21 the shear stress.
"""

_RUN_EXAMPLES = f"""\
examples:
  granshear run --nu 0.3 --e 0.2 --L 83.27
        one flow: the stresses of each period and of the steady state, printed
  granshear run --nu 0.3 --e 0.2 --L 83.27 --out runs/a --spectrum
        also writes runs/a/result.json (and figures), and measures the microstructure
  granshear run --nu 0.6 --e 0.5 --L 20.82 --tolerance 0.0025
        a finer step than the classic one: slower, and a check of convergence
  granshear run --nu 0.6 --e 0.5 --L 41.63 --accuracy 0.01
        pilot runs pick the strategy, knob and period length that reach 1% fastest
  granshear run --nu 0.3 --e 0.5 --L 41.63 --strategy event --tc 1e-5
        exact event-driven hard disks (the reference), with a longer TC time
  granshear run --nu 0.3 --e 0.5 --L 41.63 --strategy soft --contact-time 0.01 \\
      --steps-per-contact 100
        spring-dashpot soft disks with a contact time of 0.01 / gamma, 100 steps each
  granshear run --nu 0.3 --e 0.7 --L 41.63 --rough 0.5 0.3 --bidisperse 1.4 0.5
        rough disks (mu = 0.5, beta0 = 0.3) of two sizes (half of them 1.4 d)
  granshear run --nu 0.3 --e 0.5 --L 41.63 --uniform-sizes 1.5 --overlap-rule first
        diameters spread over [d, 1.5 d]; the controller averages first contacts only
  granshear run --nu 0.1 --e 0.2 --L 83.27 --measure profile collisions snapshots
        also the strip profiles and bands, impact speeds and snapshots
  granshear run --nu 0.3 --e 0.2 --L 166.53 --checkpoint run.gsc --checkpoint-every 30
        checkpoints every 30 s (and on Ctrl-C); 'granshear resume run.gsc' finishes it
  granshear run --nu 0.3 --e 0.5 --L 20.82 --collisions-per-disk 20 --max-periods 3 \\
      --trajectory run.gsd --trajectory-every 0.25 --animate run.gif
        a GSD frame every 0.25 strain (OVITO, freud), and a gif of the sliding cell: about
        110 frames, 20 s to draw (a frame takes 0.2 s: keep a long run's frames few)
  granshear run --nu 0.6 --e 0.5 --L 41.63 --correction contact_time --tolerance 0.01
        the overlap method with each collision at its contact instant: about the classic
        rule's accuracy at a quarter of its tolerance
  granshear run --nu 0.3 --e 0.5 --L 20.82 --gamma 2 --dt-floor 0.2 --format json
        the flat numbers as JSON (--format csv: a header and one row)
  granshear run --nu 0.3 --e 0.5 --L 20.82 --seed 7 --collisions-per-disk 200 \\
      --max-periods 4 --threads 2 --no-progress
        another initial state, shorter periods, at most 4 of them, on 2 threads, no bar

The paper's cells are L = {CLASSIC_L[32]:.2f}, {CLASSIC_L[64]:.2f}, {CLASSIC_L[128]:.2f} and \
{CLASSIC_L[256]:.2f} (quoted as 21, 42, 83, 167).
"""

_RESUME_EXAMPLES = """\
examples:
  granshear resume run.gsc
        finish the run saved in run.gsc, bit for bit as if it had never stopped
  granshear resume run.gsc --threads 2 --format csv --out runs/a
        on two threads; print the numbers as CSV and write runs/a/result.json
"""

_TABLE_EXAMPLES = """\
'python -m granshear.validate' is the same command, with the same options.

examples:
  granshear table1
        the six L/d = 21 rows of Table I, 4 seeds each (a few minutes on 2 cores)
  granshear table1 --seeds 2 --collisions-per-disk 200
        a quicker, rougher look
  granshear table1 --L-over-d 167
        the L/d = 167 row (nu = 0.1, e = 0.2): larger and slower
"""

_SWEEP_EXAMPLES = """\
examples:
  granshear sweep --nu 0.1 0.3 --e 0.5 0.9 --L 20.82 --seeds 2 --out sweep.csv
        8 runs in local processes, one row each, saved as CSV (lists: spaces or commas)
  granshear sweep --nu 0.3 --e 0.2,0.5,0.8 --L 41.63 --scheduler tcp://scheduler-host:8786
        the same on a Dask cluster (pip install "granshear[dask]"; granshear on every worker)
  granshear sweep --nu 0.1 0.3 --e 0.5 0.9 --L 83.27 --seeds 4 --store runs/campaign
        each run kept in runs/campaign as it finishes; after a crash the same command
        skips the finished runs and resumes the running ones from their checkpoints
  granshear sweep --nu 0.1 0.3 --e 0.5 --L 41.63 --strategy event --rough 0.5 0.3 \\
      --measure spectrum collisions --format json --out sweep.json
        rough event-driven disks (one e: the contact law holds it), as JSON records

The column nu is the area fraction the disks really fill (J disks in the cell); the grid's
value is nu_requested. Every --measure but snapshots adds columns (docs/sweeps.md lists them).
The exit status is 1 when every run failed; a failed run among others is in its row's error
column (and counted on standard error), and the status stays 0.
"""


_STUDY_EXAMPLES = """\
examples:
  granshear study size --nu 0.1 0.3 --e 0.2 0.5 0.9 --L 20.82 41.63 83.27 --seeds 2 \\
      --collisions-per-disk 500 --max-periods 3 --out study
        18 cells x 2 seeds in local processes; study/report.md, CSV tables and figures
  granshear study size --nu 0.1 --e 0.2 --L 20.82 41.63 83.27 166.53 333 666 1000 2000 \\
      --seeds 4 --seeds-large 1 --large-from 300 --scheduler tcp://scheduler-host:8786
        the whole ladder on a Dask cluster, one seed for the cells of 300 d and more
  granshear study size --nu 0.1 --e 0.2 --L 2000 --seeds 1 --threads 2 --workers 1 \\
      --store runs/L2000 --checkpoint-every 600
        one big run on both cores of this machine, checkpointed every 10 minutes into
        runs/L2000: the same command after a crash resumes it
"""


def _floats(text: str) -> list[float]:
    try:
        values = [float(t) for t in text.split(",") if t.strip()]
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"not a comma-separated list of numbers: {text!r}"
                                         ) from err
    if not values:
        raise argparse.ArgumentTypeError("give at least one number")
    return values


def _seeds(text: str) -> int | list[int]:
    try:
        if "," in text:
            return [int(t) for t in text.split(",") if t.strip()]
        return int(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"not a number of seeds or a list of seeds: {text!r}"
                                         ) from err


def _add_flow_options(p: argparse.ArgumentParser) -> None:
    """--nu, --e and --L, briefly (``run`` explains them at length)."""
    p.add_argument("--nu", type=float, required=True, help="area fraction, 0 < nu < 0.9069")
    p.add_argument("--e", type=float, required=True, help="restitution, 0 <= e < 1")
    p.add_argument("--L", type=float, required=True, dest="L", help="cell side in d")


def _add_grid_options(p: argparse.ArgumentParser, L_help: str, *,  # noqa: N803
                      L_required: bool = True) -> None:
    """--nu, --e and --L of a grid of runs: lists, space- or comma-separated."""
    p.add_argument("--nu", type=_floats, nargs="+", required=True, metavar="NU",
                   help="area fractions, space- or comma-separated (0.1 0.3, or 0.1,0.3)")
    p.add_argument("--e", type=_floats, nargs="+", required=True, metavar="E",
                   help="coefficients of restitution, space- or comma-separated")
    p.add_argument("--L", type=_floats, nargs="+", required=L_required, default=None,
                   dest="L", metavar="L", help=f"{L_help}, space- or comma-separated")


def _add_trajectory_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--trajectory", type=Path, default=None, metavar="FILE",
                   help="write a GSD trajectory (OVITO, freud, hoomd) to FILE as the run goes")
    p.add_argument("--trajectory-every", type=float, default=0.1, metavar="STRAIN",
                   help="strain gamma t between two frames (default 0.1)")
    p.add_argument("--animate", type=Path, default=None, metavar="FILE",
                   help="write an animation (.gif, or .mp4 with ffmpeg) of the cell and its "
                        "sliding images, from the trajectory (or the snapshots)")


def _add_output_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", type=Path, default=None, metavar="DIR",
                   help="write DIR/result.json and the figures there")
    add_format_option(p)
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _add_store_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--store", type=Path, default=None, metavar="DIR",
                   help="keep every run in DIR the moment it finishes (one Parquet file each); "
                        "the same command again skips the finished runs and resumes the "
                        "running ones from their checkpoints in DIR")
    p.add_argument("--retries", type=int, default=2, metavar="N",
                   help="start a run whose worker died again up to N times (default 2)")
    p.add_argument("--checkpoint-every", type=float, default=60.0, metavar="SECONDS",
                   help="with --store: seconds between a running point's checkpoints "
                        "(default 60)")


_ACCURACY_EXAMPLES = """examples:
  granshear accuracy --nu 0.3 --e 0.5 --L 41.63 --out runs/accuracy
  granshear accuracy --nu 0.6 --e 0.5 --L 20.82 --seeds 2 --tolerances 0.02,0.005
"""


_ADVISE_EXAMPLES = """examples:
  granshear advise --nu 0.3 --e 0.5 --L 41.63 --target 0.01
  granshear advise --nu 0.6 --e 0.5 --L 41.63 --target 0.003 --run
  granshear run --nu 0.6 --e 0.5 --L 41.63 --accuracy 0.01
"""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``granshear`` command."""
    fmt = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(
        prog="granshear", description=_INTRO, formatter_class=fmt,
        epilog="Run 'granshear COMMAND --help' for the options and examples of each command.")
    parser.add_argument("--version", action="version", version=f"granshear {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    run = sub.add_parser(
        "run", formatter_class=fmt, epilog=_RUN_EXAMPLES,
        help="simulate one flow to its steady state and report its stresses",
        description="Simulate one flow: run periods (each disk collides N times in one) until\n"
                    "two successive periods agree, measure one more, and print the stresses\n"
                    "with their error bars and the method's diagnostics.")
    run.add_argument("--nu", type=float, required=True, help="area fraction of the disks, "
                     "0 < nu < 0.9069")
    run.add_argument("--e", type=float, required=True,
                     help="coefficient of restitution, 0 <= e <= 1 (e = 1 heats without bound)")
    run.add_argument("--L", type=float, required=True, dest="L",
                     help="side of the square cell in disk diameters, 4 <= L <= 1e5")
    run.add_argument("--seed", type=int, default=1, metavar="N",
                     help="seed of the initial state (default 1)")
    add_scene_options(run)
    add_run_options(run, cpd_default=None)
    run.add_argument("--accuracy", type=float, default=None, metavar="FRACTION",
                     help="a relative accuracy target for T11, T22 and -T21: pilot runs pick "
                          "the strategy, knob and period length that reach it fastest "
                          "('granshear advise' shows the pick alone)")
    run.add_argument("--threads", type=int, default=None, metavar="N",
                     help="worker threads (default: all cores; results do not depend on it)")
    add_measure_option(run)
    run.add_argument("--spectrum", action="store_true",
                     help="also measure the microstructure (the same as --measure spectrum)")
    run.add_argument("--checkpoint", type=Path, default=None, metavar="FILE",
                     help="checkpoint the run into FILE (every --checkpoint-every seconds, at "
                          "every period's end and on Ctrl-C); 'granshear resume FILE' goes on")
    run.add_argument("--checkpoint-every", type=float, default=60.0, metavar="SECONDS",
                     help="seconds between checkpoints (default 60)")
    _add_trajectory_options(run)
    _add_output_options(run)
    run.set_defaults(func=_cmd_run)

    res = sub.add_parser(
        "resume", formatter_class=fmt, epilog=_RESUME_EXAMPLES,
        help="finish a run from its checkpoint (granshear run --checkpoint FILE)",
        description="Finish the run saved in a checkpoint file, bit for bit as if it had never\n"
                    "stopped, and report it as 'granshear run' does. The checkpoint goes on\n"
                    "being updated; a trajectory the run was writing goes on too.")
    res.add_argument("checkpoint", type=Path, metavar="FILE", help="the checkpoint (.gsc)")
    res.add_argument("--threads", type=int, default=None, metavar="N",
                     help="worker threads (default: all cores; results do not depend on it)")
    res.add_argument("--checkpoint-every", type=float, default=60.0, metavar="SECONDS",
                     help="seconds between checkpoints (default 60)")
    res.add_argument("--animate", type=Path, default=None, metavar="FILE",
                     help="write an animation (.gif, or .mp4 with ffmpeg) of the run's "
                          "trajectory or snapshots")
    _add_output_options(res)
    res.set_defaults(func=_cmd_resume)

    table = sub.add_parser(
        "table1", aliases=["validate"], formatter_class=fmt, epilog=_TABLE_EXAMPLES,
        help="reproduce Table I of Hopkins & Louge (1991) beside the published values",
        description="Run the rows of Hopkins & Louge (1991), Table I, at one cell size with\n"
                    "several seeds, and print ours (mean +/- standard error over the seeds)\n"
                    "beside the published values shipped with granshear.")
    add_table1_options(table)
    table.set_defaults(func=_cmd_table1)

    sweep = sub.add_parser(
        "sweep", formatter_class=fmt, epilog=_SWEEP_EXAMPLES,
        help="run a grid of flows, locally or on a Dask cluster, into one table",
        description="Run every combination of the given nu, e, L and seeds, each run on one\n"
                    "thread, in local processes or on a Dask cluster. A run that fails is\n"
                    "reported in its row; the others go on. Lists take spaces or commas.")
    _add_grid_options(sweep, "cell sides in disk diameters")
    sweep.add_argument("--seeds", type=_seeds, default=1, metavar="N|LIST",
                       help="n for seeds 1..n, or a comma-separated list (default 1)")
    add_scene_options(sweep)
    add_run_options(sweep)
    add_measure_option(sweep)
    sweep.add_argument("--threads", type=int, default=None, metavar="N",
                       help="threads per run (default 1)")
    sweep.add_argument("--workers", type=int, default=None, metavar="N",
                       help="local processes (default: one per core)")
    sweep.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="run on the Dask cluster of this scheduler (tcp://host:8786)")
    _add_store_options(sweep)
    sweep.add_argument("--out", type=Path, default=None, metavar="FILE",
                       help="write the whole table (every column) to FILE: CSV, or JSON "
                            "records when FILE ends in .json")
    add_format_option(sweep)
    sweep.add_argument("--no-progress", action="store_true", help="no progress bar")
    sweep.set_defaults(func=_cmd_sweep)

    acc = sub.add_parser(
        "accuracy", formatter_class=fmt, epilog=_ACCURACY_EXAMPLES,
        help="what accuracy costs: every strategy's knob against the exact reference",
        description="Run the overlap method over a ladder of tolerances, soft disks over a\n"
                    "ladder of contact times and the exact event-driven reference on one\n"
                    "scene, several seeds each; print wall time and stresses with their\n"
                    "deviation from the reference, and draw the accuracy-cost front.")
    _add_flow_options(acc)
    acc.add_argument("--seeds", type=int, default=3, metavar="N", help="seeds per point (3)")
    acc.add_argument("--tolerances", type=_floats, default=None, metavar="LIST",
                     help="overlap tolerances, fractions of d (0.04,0.02,0.01,0.005,0.0025)")
    soft = acc.add_mutually_exclusive_group()
    soft.add_argument("--contact-fractions", type=_floats, default=None, metavar="LIST",
                      help="soft contact times as fractions of the mean free time "
                           "(0.08,0.04,0.02,0.01)")
    soft.add_argument("--no-soft", action="store_true",
                      help="leave out soft disks (their ladder costs the most)")
    add_run_options(acc)
    acc.add_argument("--out", type=Path, default=None, metavar="DIR",
                     help="write DIR/accuracy.csv, DIR/extrapolated.csv and DIR/accuracy.png")
    acc.set_defaults(func=_cmd_accuracy)

    adv = sub.add_parser(
        "advise", formatter_class=fmt, epilog=_ADVISE_EXAMPLES,
        help="which strategy, knob and run length reach an accuracy target fastest",
        description="Pilot a scene with short runs of every strategy (a few knobs each),\n"
                    "fit the cost model (bias first order in the knob, standard error as\n"
                    "1/sqrt(collisions), cost per collision) and print the pick for the\n"
                    "target with its predicted error and wall time, beside every ladder's.")
    _add_flow_options(adv)
    adv.add_argument("--seed", type=int, default=1, metavar="N",
                     help="first seed of the pilots and the seed of the run (default 1)")
    add_scene_options(adv)
    adv.add_argument("--target", type=float, default=0.01, metavar="FRACTION",
                     help="relative accuracy target (root-mean-square error) of T11, T22 and "
                          "-T21 (default 0.01)")
    adv.add_argument("--seeds", type=int, default=2, metavar="N",
                     help="pilot runs per ladder point (default 2)")
    adv.add_argument("--pilot-collisions-per-disk", type=int, default=500, metavar="N",
                     help="period length of the pilots, 3 periods each (default 500)")
    adv.add_argument("--threads", type=int, default=None, metavar="N",
                     help="threads of the pilots and of the advised run")
    adv.add_argument("--run", action="store_true", help="then run the pick and report it")
    adv.set_defaults(func=_cmd_advise)

    study = sub.add_parser(
        "study", formatter_class=fmt, help="studies over many runs: 'study size'",
        description="Studies that run many flows and report on them as a whole.")
    studies = study.add_subparsers(dest="study", metavar="STUDY", required=True)
    size = studies.add_parser(
        "size", formatter_class=fmt, epilog=_STUDY_EXAMPLES,
        help="stresses, microstructure and shear bands over a ladder of cell sizes",
        description="Run every nu, e and cell size L/d with several seeds (through the sweep:\n"
                    "local processes or a Dask cluster), measuring the stresses, the\n"
                    "concentration spectrum and the strip profile, and report the stresses\n"
                    "(kinetic T11 against the imposed and the measured profile), lambda/d,\n"
                    "<F^2>max and the band amplitude against L/d and per period, and the L/d at\n"
                    "which uniform shear stops being steady (the criterion is in the report).\n"
                    "Lists take spaces or commas: --L 20.82 41.63 or --L 20.82,41.63.")
    _add_grid_options(size, "cell sides in d (default the ladder 20.82 41.63 83.27 166.53 "
                            "333 666 1000 2000)", L_required=False)
    size.add_argument("--seeds", type=_seeds, default=2, metavar="N|LIST",
                      help="seeds of each size: n for 1..n, or a comma-separated list "
                           "(default 2)")
    size.add_argument("--seeds-large", type=_seeds, default=None, metavar="N|LIST",
                      help="seeds of the large cells, L >= --large-from (default: --seeds)")
    size.add_argument("--large-from", type=float, default=300.0, metavar="L",
                      help="cells of this side and more are large (default 300 d)")
    add_scene_options(size)
    add_run_options(size)
    size.add_argument("--threads", type=int, default=1, metavar="N",
                      help="threads per run (default 1; --threads 2 --workers 1 for one big "
                           "run on two cores)")
    size.add_argument("--workers", type=int, default=None, metavar="N",
                      help="local processes (default: one per core)")
    size.add_argument("--scheduler", default=None, metavar="ADDRESS",
                      help="run on the Dask cluster of this scheduler (tcp://host:8786)")
    size.add_argument("--no-spectrum", action="store_true",
                      help="do not measure the concentration spectrum (no lambda/d, F2max)")
    size.add_argument("--no-snapshot", action="store_true",
                      help="do not keep the final state of the largest cell")
    _add_store_options(size)
    size.add_argument("--out", type=Path, default=None, metavar="DIR",
                      help="write DIR/report.md, runs.csv, table.csv, history.csv, onset.csv "
                           "and the figures")
    size.add_argument("--no-progress", action="store_true", help="no progress bar")
    size.set_defaults(func=_cmd_study_size)
    return parser


def _check_outputs(args: argparse.Namespace, frames: bool | None = None,
                   out_file: bool = False) -> None:
    """Every path the command writes (and its --workers), before it computes anything: a usage
    error naming the option otherwise. ``frames``: whether the run keeps frames for
    ``--animate``; ``out_file``: --out is a file (its folders made), not a folder."""
    for option in ("checkpoint", "trajectory"):
        if getattr(args, option, None) is not None:  # resume's checkpoint is no option
            name = "checkpoint" if args.command == "resume" else f"--{option}"
            check_writable(name, getattr(args, option))
    if getattr(args, "animate", None) is not None:
        from .plot.animation import check_animation

        if frames is False:
            raise ParameterError(f"--animate {args.animate}: the run keeps no frames to "
                                 "animate; give --trajectory FILE or --measure snapshots")
        check_animation("--animate", args.animate)
    if args.out is not None:
        check_writable("--out", args.out, folder=not out_file, make_parents=out_file)
    if getattr(args, "store", None) is not None:
        check_writable("--store", args.store, folder=True)
    if getattr(args, "workers", None) is not None and args.workers < 1:
        raise ParameterError(f"--workers {args.workers} is out of range: --workers >= 1")


def _cmd_run(args: argparse.Namespace) -> int:
    measure = measure_of(args)
    _check_outputs(args, frames=args.trajectory is not None or "snapshots" in measure)
    kwargs: dict[str, Any] = dict(
        nu=args.nu, e=args.e, L=args.L, seed=args.seed, **scene_kwargs(args, e=args.e),
        accuracy=args.accuracy, collisions_per_disk=args.collisions_per_disk,
        max_periods=args.max_periods,
        threads=args.threads, progress=False if args.no_progress else None, measure=measure,
        checkpoint=args.checkpoint, checkpoint_every=args.checkpoint_every,
        trajectory=args.trajectory, trajectory_every=args.trajectory_every)
    result = simulate(**kwargs)
    if getattr(result, "advice", None) is not None and args.format == "text":
        print(result.advice.explain() + "\n")
    return _report(result, args)


def _cmd_resume(args: argparse.Namespace) -> int:
    if not args.checkpoint.exists():
        raise CheckpointError(f"{args.checkpoint}: no such checkpoint file")
    frames = None
    if args.animate is not None:
        from .checkpoint import read_checkpoint

        measured = read_checkpoint(args.checkpoint)[0].get("run", {}).get("measure", {})
        frames = "trajectory" in measured or "snapshots" in measured
    _check_outputs(args, frames=frames)
    return _report(resume(args.checkpoint, threads=args.threads,
                          progress=False if args.no_progress else None,
                          checkpoint_every=args.checkpoint_every), args)


def _report(result: Any, args: argparse.Namespace) -> int:
    """Print a run (as --format says), write --out DIR and --animate FILE."""
    out = print if args.format == "text" else _note
    print(result.summary() if args.format == "text" else emit_row([result.to_dict()],
                                                                    args.format))
    written = []
    if args.animate is not None:
        written.append(result.animate(args.animate,
                                      progress=False if args.no_progress else None))
    if args.out is not None:
        path = args.out / "result.json"
        path.write_text(strict_json(result.to_dict()) + "\n")
        written.append(path)
        figures = [("plot_snapshot", "snapshot.png")]
        asked = hasattr(args, "measure") and "spectrum" in measure_of(args)
        if asked or getattr(result, "spectrum", None) is not None:
            figures.append(("plot_spectrum", "spectrum.png"))
        for method, name in figures:
            try:
                getattr(result, method)(path=args.out / name)
            except ImportError as err:
                _note(f"granshear: note: no {name} ({err}); the figures need matplotlib: "
                      f'pip install "granshear[plot]"')
                continue
            written.append(args.out / name)
    if written:
        out("wrote " + ", ".join(str(p) for p in written))
    return 0


def _note(text: str) -> None:
    print(text, file=sys.stderr)


def _cmd_table1(args: argparse.Namespace) -> int:
    from .validate import format_table, paper_sizes, validate

    sizes = paper_sizes()
    if args.L_over_d not in sizes:
        raise ParameterError(f"--L-over-d {args.L_over_d}: the paper's table has rows at "
                             f"L/d = {', '.join(map(str, sizes))} only")
    if args.seeds < 1:
        raise ParameterError(f"--seeds {args.seeds} is out of range: --seeds >= 1")
    rows = validate(L_over_d=args.L_over_d, seeds=args.seeds,
                    collisions_per_disk=args.collisions_per_disk,
                    max_periods=args.max_periods, threads=args.threads)
    print(f"Hopkins & Louge (1991), Table I, L/d = {args.L_over_d}: granshear (mean ± standard "
          f"error over {args.seeds} seeds) beside the published values")
    print(format_table(rows))
    return 0


#: The columns `granshear sweep` prints (the CSV holds every column).
SWEEP_COLUMNS = ("nu_requested", "e", "L", "seed", "n_disks", "steady", "total_T11",
                 "total_T21", "total_T22", "temperature", "collisions_per_disk",
                 "steps_per_collision", "wall_time", "error")


def _cmd_sweep(args: argparse.Namespace) -> int:
    from .sweep import sweep

    nu, e, L = _flat(args.nu), _flat(args.e), _flat(args.L)
    extra = scene_kwargs(args, e=e[0] if e is not None and len(e) == 1 else None)
    if args.threads is not None:
        extra["threads"] = args.threads
    _check_outputs(args, out_file=True)
    df = sweep(nu=nu, e=e, L=L, seeds=args.seeds, client=args.scheduler,
               max_workers=args.workers, progress=False if args.no_progress else None,
               collisions_per_disk=args.collisions_per_disk, max_periods=args.max_periods,
               measure=measure_of(args), **_store_args(args), **extra)
    if args.out is not None:
        write_table(df, args.out)
    import pandas as pd

    if args.format == "json":
        print(table_json(df))
    elif args.format == "csv":
        print(df.to_csv(index=False), end="")
    else:
        with pd.option_context("display.width", 200, "display.max_columns", None,
                               "display.max_colwidth", 60):
            print(df[[c for c in SWEEP_COLUMNS if c in df.columns]].to_string(index=False))
    out = print if args.format == "text" else _note
    failed = int(df["error"].notna().sum())
    out(f"{len(df)} runs, {failed} failed" + (f"; table written to {args.out}"
                                               if args.out is not None else ""))
    _print_store(df.attrs.get("store"), out)
    if failed and failed == len(df):
        _note(f"granshear: error: every run failed ({failed} of {failed}; see the error column)")
        return 1
    if failed:
        _note(f"granshear: note: {failed} of {len(df)} runs failed (see the error column)")
    return 0


def _store_args(args: argparse.Namespace) -> dict[str, Any]:
    return dict(store=args.store, retries=args.retries, checkpoint_every=args.checkpoint_every)


def _print_store(counts: dict[str, Any] | None, out: Any = print) -> None:
    if counts is not None:
        out(f"store {counts['path']}: {counts['loaded']} runs read back, {counts['computed']} "
              f"computed now ({counts['resumed']} resumed from a checkpoint), "
              f"{counts['failed']} failed")


def _cmd_accuracy(args: argparse.Namespace) -> int:
    from .accuracy import TOLERANCES, accuracy_cost

    _check_outputs(args)
    cost = accuracy_cost(nu=args.nu, e=args.e, L=args.L, seeds=args.seeds,
                         tolerances=args.tolerances or TOLERANCES,
                         contact_fractions=() if args.no_soft else args.contact_fractions,
                         collisions_per_disk=args.collisions_per_disk,
                         max_periods=args.max_periods)
    print(cost)
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        cost.table.to_csv(args.out / "accuracy.csv", index=False)
        cost.extrapolated.to_csv(args.out / "extrapolated.csv", index=False)
        try:
            cost.plot(path=args.out / "accuracy.png")
        except ImportError:
            print('granshear: no figure without matplotlib: pip install "granshear[plot]"')
    return 0


def _cmd_advise(args: argparse.Namespace) -> int:
    from .advisor import advise
    from .scene import Scene

    scene = Scene(nu=args.nu, e=args.e, L=args.L, seed=args.seed,
                  **scene_kwargs(args, e=args.e))
    advice = advise(scene, target=args.target, seeds=args.seeds,
                    pilot_collisions_per_disk=args.pilot_collisions_per_disk,
                    threads=args.threads)
    print(advice.explain())
    if args.run:
        print()
        print(advice.run(threads=args.threads, progress=False).summary())
    return 0


def _flat(lists: list[list[float]] | None) -> list[float] | None:
    return None if lists is None else [x for part in lists for x in part]


def _cmd_study_size(args: argparse.Namespace) -> int:
    from .study import LADDER, size_study

    _check_outputs(args)
    e = _flat(args.e)
    study = size_study(
        nu=_flat(args.nu), e=e, L=_flat(args.L) or list(LADDER), seeds=args.seeds,
        seeds_large=args.seeds_large, large_from=args.large_from, client=args.scheduler,
        max_workers=args.workers, threads=args.threads,
        collisions_per_disk=args.collisions_per_disk, max_periods=args.max_periods,
        spectrum=not args.no_spectrum, snapshot=not args.no_snapshot,
        progress=False if args.no_progress else None, **_store_args(args),
        **scene_kwargs(args, e=e[0] if e is not None and len(e) == 1 else None))
    print(study.report())
    failed, runs = int(study.runs["error"].notna().sum()), len(study.runs)
    where = (f"the error column of {args.out / 'runs.csv'}" if args.out is not None
             else "--out DIR writes runs.csv, whose error column says why")
    if failed:
        what = "error: all" if failed == runs else f"note: {failed} of"
        errors = list(dict.fromkeys(study.runs["error"].dropna()))
        print(f"granshear: {what} {runs} runs failed ({where}): " + "; ".join(errors[:3])
              + ("; ..." if len(errors) > 3 else ""), file=sys.stderr)
    if args.out is not None:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            print('granshear: note: no figures without matplotlib: pip install '
                  '"granshear[plot]"', file=sys.stderr)
        written = study.save(args.out)
        print("wrote " + ", ".join(str(p) for p in written))
    return 1 if failed == runs else 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``granshear`` command; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        # Warnings (a run without a steady state) are told once each, after the output.
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            status = args.func(args)
        for w in caught:
            print(f"granshear: warning: {w.message}", file=sys.stderr)
        return status
    except ParameterError as err:
        print(f"granshear: error: {err}", file=sys.stderr)
        return 2
    except CheckpointError as err:
        print(f"granshear: error: {err}", file=sys.stderr)
        return 2
    except SimulationError as err:
        print(f"granshear: the simulation failed: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("granshear: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
