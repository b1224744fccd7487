"""The smooth-disk step (and the event-driven collision rate) at two commits, side by side:

    python benches/compare_commits.py REV_BEFORE [REV_AFTER=HEAD] [--nu 0.3 0.6 --L 162.4 513.5]
        [--J 1e4 1e5] [--threads 1 [2]] [--rule classic] [--event] [--instructions]

Builds ``examples/profile_step`` of each commit in a temporary git worktree (release), then
runs them alternately and prints each one's best (and median) disk-steps per second and the
ratio after / before, for every (nu, L), or with ``--J`` for every (nu, number of disks) (L
from nu and J: J = 4 nu L^2 / pi). With several ``--threads`` every count runs in each
round, and each commit's rate on the most threads over that on the fewest is printed too.
With ``--event`` it also builds a small event-driven driver against each commit (the module
path of the event strategy moved between commits, so the driver is written into each worktree
with that commit's path) and compares collisions per second.
``--rule contact_time`` steps with the contact-time correction instead of the classic rule
(the controller's dt in both).

With ``--instructions`` it counts instructions instead of timing (valgrind's callgrind, one
thread): the same for the same binary and input whatever else the machine does, so it tells a
change of the work per step from the noise of a shared machine. The count per step (per
collision) is the difference of two runs of n and 2n steps (collisions), so the set-up cancels.
"""

from __future__ import annotations

import argparse
import itertools
import math
import os
import re
import statistics
import subprocess
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

EVENT_DRIVER = """\
use {path}::EventSimulation;
use granshear::Params;

fn main() {{
    let a: Vec<String> = std::env::args().collect();
    let nu: f64 = a[1].parse().unwrap();
    let l: f64 = a[2].parse().unwrap();
    let per_disk: u64 = a[3].parse().unwrap();
    let mut sim = EventSimulation::new(Params::new(nu, 0.5, l), None).unwrap();
    let n = sim.n_disks() as u64;
    sim.run_collisions(20 * n, u64::MAX).unwrap();
    sim.take_batch();
    let t = std::time::Instant::now();
    sim.run_collisions(per_disk * n / 2, u64::MAX).unwrap();
    let rate = (per_disk * n / 2) as f64 / t.elapsed().as_secs_f64() / 1e6;
    println!("J = {{n}}, {{rate:.3}} M collisions/s");
}}
"""


def build(rev: str, where: Path, event: bool) -> dict[str, Path]:
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(where), rev],
                   check=True, capture_output=True)
    env = dict(os.environ, CARGO_TARGET_DIR=str(where / "target"))
    examples = ["profile_step"]
    if event:
        path = ("granshear::engine::event" if (where / "src" / "engine").is_dir()
                else "granshear::event")
        (where / "examples" / "profile_event_rate.rs").write_text(EVENT_DRIVER.format(path=path))
        examples.append("profile_event_rate")
    for ex in examples:
        subprocess.run(["cargo", "build", "--release", "-q", "--example", ex], cwd=where,
                       check=True, env=env)
    return {ex: where / "target" / "release" / "examples" / ex for ex in examples}


def rate(binary: Path, args: list[str], threads: int, unit: str) -> float:
    out = subprocess.run([str(binary), *args], capture_output=True, text=True, check=True,
                         env=dict(os.environ, RAYON_NUM_THREADS=str(threads)))
    return float(re.search(rf"([0-9.]+) M {unit}", out.stdout).group(1))


def instructions(binary: Path, args: list[str]) -> int:
    out = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null",
                          str(binary), *args], capture_output=True, text=True, check=True,
                         env=dict(os.environ, RAYON_NUM_THREADS="1"))
    return int(re.search(r"Collected : (\d+)", out.stderr).group(1))


def per_unit(binary: Path, head: list[str], n: int, tail: list[str] = ()) -> float:
    """Instructions per step (or collision per disk) from runs of n and 2n (the arguments
    ``head``, the count, ``tail``)."""
    return (instructions(binary, [*head, str(2 * n), *tail])
            - instructions(binary, [*head, str(n), *tail])) / n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("before")
    ap.add_argument("after", nargs="?", default="HEAD")
    ap.add_argument("--nu", type=float, nargs="+", default=[0.3])
    ap.add_argument("--L", type=float, nargs="+", default=[166.53])
    ap.add_argument("--J", type=float, nargs="+", default=None,
                    help="numbers of disks instead of --L: each nu gets the L that holds J")
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--threads", type=int, nargs="+", default=[1])
    ap.add_argument("--rule", choices=["classic", "contact_time"], default="classic",
                    help="the overlap rule of the step")
    ap.add_argument("--event", action="store_true",
                    help="also compare the event-driven collision rate")
    ap.add_argument("--collisions-per-disk", type=int, default=100)
    ap.add_argument("--instructions", action="store_true",
                    help="count instructions (callgrind) instead of timing")
    args = ap.parse_args()
    if args.J:
        cases = [(nu, round(math.sqrt(j * math.pi / (4 * nu)), 2))
                 for j, nu in itertools.product(args.J, args.nu)]
    else:
        cases = list(itertools.product(args.nu, args.L))
    if args.instructions:
        return count_instructions(args, cases)
    with tempfile.TemporaryDirectory() as tmp:
        bins = {}
        try:
            for name, rev in (("before", args.before), ("after", args.after)):
                bins[name] = build(rev, Path(tmp) / name, args.event)
            runs: dict[tuple, list[float]] = {}
            for _ in range(args.rounds):
                for (nu, L), name in itertools.product(cases, bins):
                    for threads in args.threads:
                        r = rate(bins[name]["profile_step"],
                                 [str(nu), str(L), str(args.steps), args.rule],
                                 threads, "disk-steps/s")
                        runs.setdefault(("step", nu, L, threads, name), []).append(r)
                    if args.event:
                        r = rate(bins[name]["profile_event_rate"],
                                 [str(nu), str(L), str(args.collisions_per_disk)], 1,
                                 "collisions/s")
                        runs.setdefault(("event", nu, L, 1, name), []).append(r)
        finally:
            for name in ("before", "after"):
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                                str(Path(tmp) / name)], capture_output=True)
    print(f"{args.before} -> {args.after}, {args.rule} rule, best (median) of {args.rounds} "
          "alternated runs")
    kinds = [("step", "M disk-steps/s", t) for t in args.threads]
    if args.event:
        kinds.append(("event", "M collisions/s", 1))
    best = {k: max(v) for k, v in runs.items()}
    median = {k: statistics.median(v) for k, v in runs.items()}
    for kind, unit, threads in kinds:
        for nu, L in cases:
            b, a = best[(kind, nu, L, threads, "before")], best[(kind, nu, L, threads, "after")]
            mb, ma = (median[(kind, nu, L, threads, k)] for k in ("before", "after"))
            print(f"{kind:>5} nu = {nu}, L = {L}, {threads} thread(s): before {b:8.3f} "
                  f"({mb:.3f}), after {a:8.3f} ({ma:.3f}) {unit}, ratio {a / b:.3f} "
                  f"({ma / mb:.3f})")
    lo, hi = min(args.threads), max(args.threads)
    if lo != hi:
        for nu, L in cases:
            ratios = []
            for name in ("before", "after"):
                one, many = (("step", nu, L, t, name) for t in (lo, hi))
                ratios.append(f"{name} {best[many] / best[one]:.2f} "
                              f"({median[many] / median[one]:.2f})")
            print(f" step nu = {nu}, L = {L}, {hi} threads over {lo}: " + ", ".join(ratios))


def count_instructions(args: argparse.Namespace, cases: list) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        try:
            bins = {name: build(rev, Path(tmp) / name, args.event)
                    for name, rev in (("before", args.before), ("after", args.after))}
            print(f"{args.before} -> {args.after}, {args.rule} rule: instructions (callgrind), "
                  "after / before")
            for nu, L in cases:
                head = [str(nu), str(L)]
                # profile_step takes its steps twice (warm-up, then timed).
                b, a = (per_unit(bins[k]["profile_step"], head, args.steps, [args.rule]) / 2
                        for k in bins)
                print(f" step nu = {nu}, L = {L}: {b:.4g} -> {a:.4g} per step, "
                      f"ratio {a / b:.4f}")
                if args.event:
                    b, a = (per_unit(bins[k]["profile_event_rate"], head,
                                     args.collisions_per_disk) for k in bins)
                    print(f"event nu = {nu}, L = {L}: {b:.4g} -> {a:.4g} per collision per "
                          f"disk, ratio {a / b:.4f}")
        finally:
            for name in ("before", "after"):
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                                str(Path(tmp) / name)], capture_output=True)


if __name__ == "__main__":
    main()
