"""Helpers shared by the tests: core simulations from scene keywords or explicit states,
peculiar velocities."""

import math

import numpy as np

from granshear import _core

#: Keywords of ``_core.Simulation`` (the rest are ``_core.Scene``'s).
SIMULATION_KEYWORDS = {"threads", "positions", "velocities", "spins", "offset", "spectrum_grid",
                       "filter_half_width", "ic", "exact_field", "measure_impacts",
                       "profile_strips"}


def core_sim(**kw):
    """``_core.Simulation(_core.Scene(...), ...)`` from the keywords of both."""
    sim_kw = {k: kw.pop(k) for k in list(kw) if k in SIMULATION_KEYWORDS}
    kw.setdefault("initial_fluctuation", 0.1)  # (in gamma d for gamma = 1; also without shear)
    return _core.Simulation(_core.Scene(**kw), **sim_kw)


def from_state(positions, velocities, *, L, e=0.5, gamma=1.0, offset=0.0, **kw):
    """A core simulation (any strategy: ``strategy=...``) from positions and lab-frame
    velocities, (n, 2) each, in a cell of side L."""
    positions = np.asarray(positions, dtype=float)
    velocities = np.asarray(velocities, dtype=float)
    nu = len(positions) * math.pi / 4 / L**2
    return core_sim(nu=nu, e=e, L=L, gamma=gamma, positions=positions, velocities=velocities,
                    offset=offset, **kw)


def dt(sim):
    """The present step of a fixed- or controlled-step simulation."""
    return sim.diagnostics().dt


def peculiar_velocities(positions, velocities, L, gamma):
    """C = c - gamma (y - L/2) e_x."""
    c = np.array(velocities, dtype=float)
    c[:, 0] -= gamma * (np.asarray(positions)[:, 1] - L / 2)
    return c
