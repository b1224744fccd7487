"""Strategies agree where they should (issue 13): rough disks and disks of two sizes, the
event-driven strategy against the overlap method at a fine tolerance, total stresses within 2%
over several seeds. Long: run with ``pytest -m validate tests/test_agreement.py``."""

from __future__ import annotations

import numpy as np
import pytest

import granshear as gs

SEEDS = (1, 2, 3, 4)
COMPONENTS = {"T11": (0, 0), "T22": (1, 1), "-T21": (1, 0)}


def _mean_total(**scene) -> tuple[dict[str, float], dict[str, float]]:
    runs = [gs.simulate(seed=s, progress=False, threads=1, **scene) for s in SEEDS]
    out, err = {}, {}
    for name, (i, j) in COMPONENTS.items():
        sign = -1.0 if name.startswith("-") else 1.0
        vals = np.array([sign * r.stress.total[i, j] for r in runs])
        out[name] = float(vals.mean())
        err[name] = float(vals.std(ddof=1) / np.sqrt(len(vals)))
    return out, err


CASES = {
    "rough": dict(nu=0.3, contact=gs.Rough(0.9, 0.5, 0.4), L=41.63),
    "bidisperse": dict(nu=0.5, e=0.7, L=41.63, diameters=gs.Bidisperse(1.4, 0.5)),
}


@pytest.mark.validate
@pytest.mark.parametrize("case", sorted(CASES))
def test_event_and_fine_overlap_agree(case):
    scene = CASES[case]
    event, event_err = _mean_total(strategy="event", **scene)
    overlap, overlap_err = _mean_total(strategy="overlap", tolerance=0.001, **scene)
    for name, ref in event.items():
        rel = (overlap[name] - ref) / ref
        print(f"{case} {name}: event {ref:.4f} +- {event_err[name]:.4f}, overlap "
              f"{overlap[name]:.4f} +- {overlap_err[name]:.4f}, {100 * rel:+.2f}%")
        assert abs(rel) < 0.02, (case, name, rel)
