"""The smooth-disk step at two commits, side by side in one run:

    python benches/compare_commits.py REV_BEFORE [REV_AFTER=HEAD] [--nu 0.3 --L 166.53]

Builds ``examples/profile_step`` of each commit in a temporary git worktree (release), then
runs them alternately (single thread) and prints each one's best disk-steps per second and the
ratio after / before.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def build(rev: str, where: Path) -> Path:
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(where), rev],
                   check=True, capture_output=True)
    env = dict(os.environ, CARGO_TARGET_DIR=str(where / "target"))
    subprocess.run(["cargo", "build", "--release", "-q", "--example", "profile_step"],
                   cwd=where, check=True, env=env)
    return where / "target" / "release" / "examples" / "profile_step"


def speed(binary: Path, nu: float, L: float, steps: int) -> float:
    out = subprocess.run([str(binary), str(nu), str(L), str(steps)], capture_output=True,
                         text=True, check=True, env=dict(os.environ, RAYON_NUM_THREADS="1"))
    return float(re.search(r"([0-9.]+) M disk-steps/s", out.stdout).group(1))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("before")
    ap.add_argument("after", nargs="?", default="HEAD")
    ap.add_argument("--nu", type=float, default=0.3)
    ap.add_argument("--L", type=float, default=166.53)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        bins = {}
        try:
            for name, rev in (("before", args.before), ("after", args.after)):
                bins[name] = build(rev, Path(tmp) / name)
            best = {name: 0.0 for name in bins}
            for _ in range(args.rounds):
                for name, binary in bins.items():
                    best[name] = max(best[name], speed(binary, args.nu, args.L, args.steps))
        finally:
            for name in ("before", "after"):
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                                str(Path(tmp) / name)], capture_output=True)
    print(f"nu = {args.nu}, L = {args.L}, 1 thread, best of {args.rounds} alternated runs")
    for name, rev in (("before", args.before), ("after", args.after)):
        print(f"{name:>6} {rev:>12}: {best[name]:7.2f} M disk-steps/s")
    print(f"ratio after / before: {best['after'] / best['before']:.3f}")


if __name__ == "__main__":
    main()
