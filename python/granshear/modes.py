"""A layering mode of the linear theory, put into a disk state and read back from the strips.

:mod:`granshear.stability` predicts how a layering mode (wave vector ``2 pi n / L`` across the
flow) of uniform shear grows or decays. Seeding that mode into a steady run and following its
amplitude measures the same rate in the simulation (``docs/stability/seeded.py``, results in
docs/stability.md, "A seeded mode")::

    mode = gs.modes.layering_mode(nu=0.5, e=0.9, L=131.0)
    pos, vel = gs.modes.seed(mode, sim.positions(), sim.velocities(), amplitude=0.05)
    seeded = gs._core.Simulation(scene.core_scene(), positions=pos, velocities=vel,
                                 offset=sim.offset, profile_strips=32)
    ...                                   # run a batch of duration t
    a = mode.amplitude(gs.modes.strip_fields(seeded.take_profile(), L=131.0, duration=t))

Units as in :mod:`granshear.stability` (d = gamma = 1, amplitudes in those units); the state
vector of a mode is ``(nu', u', v', K11', K12', K22')``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._arrays import read_only
from .bands import fourier_modes
from .checks import real_option
from .errors import ParameterError
from .measure.profile import strip_means
from .stability import _count, linearise
from .theory import _checked

__all__ = ["LayeringMode", "layering_mode", "seed", "strip_fields", "DEFAULT_AMPLITUDE"]

#: Largest seed amplitude k |u'| / gamma: beyond it the seeded shear-rate modulation is not small.
MAX_AMPLITUDE = 0.5
#: The seed's amplitude when none is given: a 5% modulation of the shear rate.
DEFAULT_AMPLITUDE = 0.05


@dataclass(frozen=True)
class LayeringMode:
    """The slowest layering mode ``n`` of the linearised theory in a cell of side ``L``.

    ``rate`` is its eigenvalue (per unit strain; real part positive: it grows), ``vector`` its
    amplitudes ``(nu', u', v', K11', K12', K22')`` with ``|u'| = 1`` and ``nu'`` real and
    non-negative (so the mode's ``nu'`` is on ``cos(k y)``), ``left`` the row of the inverse
    eigenvector matrix that projects a measured state on it (``left @ vector == 1``),
    ``rates`` all the layering rates of wave number n (``rate`` first, then by decreasing real
    part), ``second_moment`` the base state's ``K`` as (K11, K12, K22)."""

    nu: float
    e: float
    L: float
    n: int
    rate: complex
    vector: np.ndarray
    left: np.ndarray
    rates: np.ndarray
    second_moment: np.ndarray

    @property
    def wavenumber(self) -> float:
        """k = 2 pi n / L."""
        return 2.0 * math.pi * self.n / self.L

    def amplitude(self, fields: np.ndarray):
        """The mode's complex amplitude in measured ``fields`` (6,) from :func:`strip_fields`,
        or one for each column of (6, m)."""
        return self.left @ np.asarray(fields)


def _check_gamma(gamma) -> float:
    """A shear rate whose square is a normal number, so that fields in units of gamma d do not
    overflow for ordinary velocities."""
    return float(_checked("gamma", gamma, low=1e-100, high=1e100, low_inclusive=True,
                          rule="1e-100 <= gamma < 1e100"))


def _check_cell(L, n) -> tuple[float, int]:
    """A cell side L (the rule of :func:`granshear.stability.stability`) and a wave number n
    whose wavelength L / n is at least a diameter: shorter ones are below the theory's (and
    the strips') resolution."""
    L = float(_checked("L", L, low=1.0, high=np.inf, low_inclusive=True, rule="1 <= L/d < inf"))
    n = _count("n", n, 1)
    if n > L:
        raise ParameterError(f"n = {n} is out of range: 1 <= n <= L = {L} (a wavelength L / n "
                             "of at least one diameter)")
    return L, n


def layering_mode(*, nu: float, e: float, L: float, n: int = 1,
                  g0: str = "henderson") -> LayeringMode:
    """The layering mode ``n`` of the second-moment theory with the largest growth rate."""
    L, n = _check_cell(L, n)
    lin = linearise(nu=nu, e=e, g0=g0)
    k = 2.0 * math.pi * n / L
    s, V = np.linalg.eig(lin.matrix(0.0, k))
    order = np.argsort(-s.real)
    s, V = s[order], V[:, order]
    try:
        W = np.linalg.inv(V)
    except np.linalg.LinAlgError:
        W = np.full_like(V, np.nan)
    if not np.all(np.isfinite(W)):
        raise ParameterError(
            f"no layering mode at nu = {nu}, e = {e}, L = {L}: the theory's eigenvectors at "
            f"k = 2 pi n / L = {k:.4g} do not form a basis (a repeated rate); take a larger L")
    scale = abs(V[1, 0])
    x = V[:, 0] / scale
    phase = np.exp(-1j * np.angle(x[0])) if abs(x[0]) > 0 else np.exp(-1j * np.angle(x[1]))
    x = x * phase
    left = W[0] * scale / phase
    return LayeringMode(nu=float(nu), e=float(e), L=float(L), n=int(n), rate=complex(s[0]),
                        vector=read_only(x, None), left=read_only(left, None),
                        rates=read_only(s, None), second_moment=read_only(lin.second_moment, None))


def seed(mode: LayeringMode, positions: np.ndarray, velocities: np.ndarray, *,
         amplitude: float = DEFAULT_AMPLITUDE, gamma: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """``positions`` and lab-frame ``velocities`` (copies) with the mode added, its ``u'`` of
    ``amplitude gamma / k`` (a shear-rate modulation of ``amplitude``).

    Each disk moves across the flow by ``xi(y) = -(nu' / (nu k)) sin(k y)`` (the ``nu'`` part;
    ``xi`` is zero at ``y = 0`` and ``L``, so no disk crosses the sliding boundary), keeps its
    velocity relative to the imposed shear, has that velocity mapped ``c -> (I + D) c`` with the
    symmetric ``D`` of ``D K0 + K0 D = K'(y)`` (the ``K'`` part, ``K0`` the theory's base state),
    and gets ``(u', v')(y)`` added; the total peculiar momentum stays what it was. An amplitude
    that would change the density or temperature by 90% of their values anywhere is refused."""
    if not isinstance(mode, LayeringMode):
        raise ParameterError(f"mode = {mode!r} must be a LayeringMode (from layering_mode)")
    amplitude = real_option("amplitude", amplitude, 0.0, MAX_AMPLITUDE, lo_open=True,
                            why=" (a shear-rate modulation)")
    gamma = _check_gamma(gamma)
    pos = np.array(positions, dtype=float)
    vel = np.array(velocities, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 2 or vel.shape != pos.shape:
        raise ParameterError("positions and velocities must be arrays of shape (n_disks, 2)")
    if not (np.isfinite(pos).all() and np.isfinite(vel).all()):
        raise ParameterError("positions and velocities must be finite")
    L, k = mode.L, mode.wavenumber
    x = mode.vector * (amplitude / k)
    # The seeded state must stay a state: the density and every second moment positive (and
    # the map y -> y + xi(y) one to one) wherever the wave is; keep them within 90% of that.
    T = 0.5 * (mode.second_moment[0] + mode.second_moment[2])
    reach = max(abs(x[0]) / mode.nu, float(np.max(np.abs(x[3:]))) / T)
    if reach >= 0.9:
        raise ParameterError(
            f"amplitude must be below {0.9 * amplitude / reach:.3g} for this mode (got "
            f"{amplitude!r}, which changes the density or temperature by up to {reach:.0%})")
    y0 = pos[:, 1]
    c = vel - np.stack([gamma * (y0 - L / 2), np.zeros_like(y0)], 1)
    pos[:, 1] = y0 - (x[0].real / mode.nu / k) * np.sin(k * y0)
    y = pos[:, 1]
    wave = np.exp(1j * k * y)
    # D K0 + K0 D = K' in units of gamma d (gamma^2 on both sides cancels).
    a, b, d = mode.second_moment
    M = np.array([[2 * a, 2 * b, 0.0], [b, a + d, b], [0.0, 2 * b, 2 * d]])
    Dxx, Dxy, Dyy = np.linalg.solve(M, np.stack([(x[j] * wave).real for j in (3, 4, 5)]))
    cx = c[:, 0] + Dxx * c[:, 0] + Dxy * c[:, 1] + (x[1] * wave).real * gamma
    cy = c[:, 1] + Dxy * c[:, 0] + Dyy * c[:, 1] + (x[2] * wave).real * gamma
    cx -= cx.mean() - c[:, 0].mean()
    cy -= cy.mean() - c[:, 1].mean()
    vel = np.stack([gamma * (y - L / 2) + cx, cy], 1)
    return pos, vel


def strip_fields(sums: np.ndarray, L: float, duration: float, n: int = 1,
                 gamma: float = 1.0) -> np.ndarray:
    """The complex Fourier coefficients (:func:`granshear.bands.fourier_modes`, wave number
    ``n``) of the strip fields (nu, u, v, K11, K12, K22) of a batch's strip sums
    (``take_profile()``, time-integrated over ``duration``): velocities against the imposed
    shear, ``K`` about each strip's mean velocity, in units of gamma d; NaN if the strips are too
    few for the mode."""
    L, n = _check_cell(L, n)
    duration = float(_checked("duration", duration, low=0.0, high=np.inf, low_inclusive=False,
                              rule="0 < duration < inf"))
    gamma = _check_gamma(gamma)
    _, nu, (u, v) = strip_means(sums, L, duration)
    count, _, _, cxx, cxy, cyy = np.asarray(sums, dtype=float).T
    per = np.maximum(count, 1e-300)  # an empty strip's sums are 0: its K is 0
    fields = (nu, u / gamma, v / gamma, (cxx / per - u * u) / gamma**2,
              (cxy / per - u * v) / gamma**2, (cyy / per - v * v) / gamma**2)
    out = np.array([fourier_modes(f, (n,))[0] for f in fields])
    if np.isinf(out).any():
        raise ParameterError(f"the strip fields overflow in units of gamma d: gamma = {gamma!r} "
                             "is too small a shear rate for these sums")
    return out
