"""Every strategy over its whole parameter space: finite stresses, or a named error.

Tiny and crowded cells (L = 4, nu up to 0.85), fully inelastic and elastic disks, rough disks
and disks of two sizes, slow and fast shear: a run either gives finite stresses and
temperature or raises ParameterError (naming the parameter) or SimulationError (naming the
cause); never a silent NaN, never a panic, never a run that does not end.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import granshear as gs

SCENE_FIELDS = {"nu", "e", "L", "gamma", "contact", "diameters", "strategy", "contact_time",
                "steps_per_contact", "tc", "tolerance", "v0", "correction", "overlap_rule",
                "dt_floor",
                # the fields of the scene's values, named as the user spelled them
                "mu", "beta0", "ratio", "fraction", "max"}


@st.composite
def scenes(draw: st.DrawFn) -> dict:
    strategy = draw(st.sampled_from(["overlap", "soft", "event"]))
    e = draw(st.one_of(st.sampled_from([0.0, 1.0]), st.floats(0.0, 1.0)))
    kw = dict(nu=draw(st.floats(0.02, 0.85)), L=draw(st.floats(4.0, 14.0)),
              gamma=draw(st.floats(0.1, 10.0)), strategy=strategy, seed=draw(st.integers(0, 9)))
    if draw(st.booleans()):
        kw["contact"] = gs.Rough(e=e, mu=draw(st.floats(0.0, 1.0)),
                                 beta0=draw(st.floats(-1.0, 1.0)))
    elif draw(st.booleans()):
        kw["contact"] = gs.Smooth(e, v0=draw(st.floats(0.0, 2.0)))
    else:
        kw["e"] = e
    sizes = draw(st.sampled_from(["equal", "two", "spread"]))
    if sizes == "two":
        kw["diameters"] = gs.Bidisperse(ratio=draw(st.floats(1.0, 2.0)),
                                        fraction=draw(st.floats(0.0, 1.0)))
    elif sizes == "spread":
        kw["diameters"] = gs.UniformSizes(max=draw(st.floats(0.5, 3.0)))
    if strategy == "overlap" or draw(st.integers(0, 4)) == 0:  # elsewhere: refused, named
        kw["tolerance"] = draw(st.sampled_from([0.005, 0.02, 0.05]))
        kw["correction"] = draw(st.sampled_from([None, "contact_time"]))
    if strategy == "soft" and draw(st.booleans()):
        kw["contact_time"] = draw(st.floats(1e-3, 0.1))
    if strategy == "soft" and draw(st.booleans()):
        kw["steps_per_contact"] = draw(st.floats(5.0, 200.0))
    if strategy == "event" and draw(st.booleans()):
        kw["tc"] = draw(st.sampled_from([0.0, 1e-8, 1e-4]))
    return kw


@pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")
@pytest.mark.filterwarnings("ignore::granshear.ToleranceWarning")  # dense scenes: told, finite
@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(kw=scenes())
def test_finite_stresses_or_a_named_error(kw):
    try:
        scene = gs.Scene(**kw)
    except gs.ParameterError as err:
        assert str(err).split(" ")[0].strip(":=") in SCENE_FIELDS, err
        return
    try:
        r = gs.simulate(scene, collisions_per_disk=5, max_periods=2, progress=False)
    except gs.ParameterError as err:
        assert str(err).split(" ")[0].strip(":=") in SCENE_FIELDS, err
        return
    except gs.SimulationError as err:
        assert len(str(err)) > 20, err
        return
    s = r.stress
    for tensor in (s.kinetic, s.collisional):
        assert np.all(np.isfinite(tensor)), (kw, s)
    assert math.isfinite(r.temperature) and r.temperature >= 0.0, (kw, r.temperature)
