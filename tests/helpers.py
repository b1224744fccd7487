"""Helpers shared by the tests: simulations from explicit states, peculiar velocities."""

import math

import numpy as np


def from_state(engine, positions, velocities, *, L, e=0.5, gamma=1.0, offset=0.0, **kw):
    """`engine` (``_core.Simulation`` or ``_core.EventSimulation``) from positions and
    lab-frame velocities, (n, 2) each, in a cell of side L."""
    positions = np.asarray(positions, dtype=float)
    velocities = np.asarray(velocities, dtype=float)
    nu = len(positions) * math.pi / 4 / L**2
    return engine(area_fraction=nu, restitution=e, box_length=L, shear_rate=gamma,
                  positions=positions, velocities=velocities, offset=offset, **kw)


def peculiar_velocities(positions, velocities, L, gamma):
    """C = c - gamma (y - L/2) e_x."""
    c = np.array(velocities, dtype=float)
    c[:, 0] -= gamma * (np.asarray(positions)[:, 1] - L / 2)
    return c
