"""The overlap strategy's contact-time correction: every contact law and size distribution,
checkpoints bit for bit, the same bits on any thread count, and refused where it has no
meaning. (Its exact two-body outcome is in test_core.py; its accuracy against the event-driven
reference in docs/accuracy/correction.md.)"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest

import granshear as gs
from granshear import _core

LAWS = {"smooth": lambda: gs.Smooth(0.5), "rough": lambda: gs.Rough(0.5, 0.5, 0.4)}
SIZES = {"equal": None, "bidisperse": gs.Bidisperse(1.4, 0.5)}
RUN = dict(collisions_per_disk=15, max_periods=2, progress=False)


def _scene(law: str, sizes: str, nu: float = 0.5) -> gs.Scene:
    return gs.Scene(nu=nu, L=12.0, seed=1, contact=LAWS[law](), diameters=SIZES[sizes],
                    correction="contact_time")


@pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")
@pytest.mark.parametrize("law,sizes", list(itertools.product(LAWS, SIZES)))
def test_corrected_runs_resume_bit_for_bit(law, sizes, tmp_path):
    path = tmp_path / "run.gsc"
    r = gs.simulate(_scene(law, sizes), checkpoint=path, threads=1, **RUN)
    assert np.all(np.isfinite(r.stress.total)) and r.collisions > 0
    classic = gs.simulate(dataclasses.replace(_scene(law, sizes), correction=None), threads=1,
                          **RUN)
    assert not np.array_equal(classic.stress.total, r.stress.total)
    again = gs.resume(path, progress=False, threads=1)
    assert np.array_equal(again.stress.total, r.stress.total)
    assert np.array_equal(again.positions, r.positions)


@pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")
def test_corrected_runs_give_the_same_bits_on_any_thread_count():
    scene = _scene("smooth", "equal", nu=0.6)
    old = _core.set_parallel_min_disks(0)  # every pass split into blocks, even in a small cell
    try:
        runs = [gs.simulate(scene, threads=t, **RUN) for t in (1, 2, 3)]
    finally:
        _core.set_parallel_min_disks(old)
    for other in runs[1:]:
        assert np.array_equal(runs[0].stress.total, other.stress.total)
        assert np.array_equal(runs[0].positions, other.positions)


@pytest.mark.parametrize("kw", [dict(strategy="event"), dict(strategy="soft",
                                                             contact_time=0.01)])
def test_only_the_overlap_strategy_takes_the_correction(kw):
    with pytest.raises(gs.ParameterError, match="^correction"):
        gs.Scene(nu=0.3, e=0.5, L=12.0, correction="contact_time", **kw)


def test_an_unknown_correction_is_a_parameter_error():
    with pytest.raises(gs.ParameterError, match="correction"):
        gs.Scene(nu=0.3, e=0.5, L=12.0, correction="midpoint")


def test_corrected_impacts_are_the_executed_collisions():
    """The corrected rule lists receding pairs too and may pass twice over them: its impact
    histogram holds exactly one entry per executed collision, none below zero."""
    sim = _core.Simulation(_scene("smooth", "equal", nu=0.6).core_scene(), threads=1,
                           measure_impacts=True)
    sim.run_steps(3000)
    _, _, below, counts, above = sim.take_impacts()
    assert sim.collisions > 1000
    assert int(counts.sum()) + below + above == sim.collisions
