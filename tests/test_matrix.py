"""The strategy x contact law x sizes x measurement x checkpoint matrix: every combination either
runs (finite stresses, every measurement present, resumable from its checkpoint bit for bit) or
is refused at ``Scene(...)`` with a ParameterError that says why."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import granshear as gs

STRATEGIES = ("overlap", "soft", "event")
LAWS = {"smooth": lambda: gs.Smooth(0.7), "rough": lambda: gs.Rough(0.7, 0.5, 0.4)}
SIZES = {"equal": None, "bidisperse": gs.Bidisperse(1.4, 0.5), "spread": gs.UniformSizes(1.3)}
MEASURE = ("stress", "spectrum", "collisions", "profile", "snapshots", "pair_correlation",
           "velocity_distribution")
RUN = dict(collisions_per_disk=15, max_periods=2, progress=False, threads=1)


def _scene(strategy, law, sizes):
    kw = dict(strategy=strategy, contact_time=0.01) if strategy == "soft" else dict(
        strategy=strategy)
    return gs.Scene(nu=0.3, L=12.0, seed=2, contact=LAWS[law](), diameters=SIZES[sizes], **kw)


@pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")
@pytest.mark.parametrize("strategy,law,sizes",
                         list(itertools.product(STRATEGIES, LAWS, SIZES)))
def test_every_combination_runs_or_is_refused(strategy, law, sizes, tmp_path):
    if strategy == "soft" and law == "rough":
        with pytest.raises(gs.ParameterError, match="tangential spring"):
            _scene(strategy, law, sizes)
        return
    scene = _scene(strategy, law, sizes)
    path = tmp_path / "run.gsc"
    r = gs.simulate(scene, measure=MEASURE, checkpoint=path, **RUN)
    assert r.strategy == strategy
    assert np.all(np.isfinite(r.stress.total)) and np.all(np.isfinite(r.stress.total_err))
    assert r.collisions > 0 and r.temperature > 0
    for name in MEASURE[1:]:
        got = r.spectrum if name == "spectrum" else r.measurements.get(name)
        assert got is not None, name
    assert (r.spin is not None) == (law == "rough")
    assert (r.diameters is not None) == (sizes != "equal")
    again = gs.resume(path, progress=False, threads=1)
    assert np.array_equal(again.stress.total, r.stress.total)
    assert np.array_equal(again.positions, r.positions)
