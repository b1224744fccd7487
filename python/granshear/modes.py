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
from .checks import array_option, int_option, real_option
from .errors import ParameterError
from .measure.profile import strip_means
from .stability import _wave_range, linearise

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
        or one for each column of (6, m) (NaN where the strips do not resolve the mode)."""
        return self.left @ _fields(fields)


def _fields(value) -> np.ndarray:
    """Strip fields from :func:`strip_fields`, (6,) or (6, m), real or complex, NaN allowed
    (array_option takes finite reals only); else a ParameterError."""
    try:
        f = np.asarray(value)
    except ValueError:  # ragged
        f = None
    if f is None or f.dtype.kind not in "iufc" or f.ndim not in (1, 2) or len(f) != 6:
        got = "a ragged sequence" if f is None else f"{f.dtype} of shape {f.shape}"
        raise ParameterError("fields must be strip fields (nu, u, v, K11, K12, K22) from "
                             f"strip_fields: numbers of shape (6,) or (6, m), got {got}")
    return f


def _check_gamma(gamma) -> float:
    """A shear rate whose square is a normal number, so that fields in units of gamma d do not
    overflow for ordinary velocities."""
    return real_option("gamma", gamma, 1e-100, 1e100, why=" (a shear rate whose square is a "
                       "normal number)")


def _check_cell(L, n) -> tuple[float, int]:
    """A cell side L (the rule of :func:`granshear.stability.stability`) and a wave number n
    whose wavelength L / n is at least a diameter: shorter ones are below the theory's (and
    the strips') resolution."""
    L = real_option("L", L, 1.0, why=" (the cell side L/d)")
    n = int_option("n", n, 1, why=" (the wave number)")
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
    k_lim, why = _wave_range(lin)
    if k > k_lim:
        raise ParameterError(f"n = {n} is out of range for L = {L!r}: k = 2 pi n / L = {k:.4g} "
                             f"beyond {k_lim:.4g} 1/d ({why})")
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
    L, k = mode.L, mode.wavenumber
    pos = array_option("positions", positions, shape=(None, 2), lo=0.0, hi=L,
                       why=f" (disk centres (x, y) in the mode's cell, L = {L!r})")
    vel = array_option("velocities", velocities, shape=pos.shape,
                       why=" (lab-frame velocities, one (u, v) per disk of positions)")
    x = mode.vector * (amplitude / k)
    # The seeded state must stay a state: the density and every second moment positive (and
    # the map y -> y + xi(y) one to one) wherever the wave is; keep them within 90% of that.
    T = 0.5 * (mode.second_moment[0] + mode.second_moment[2])
    reach = max(abs(x[0]) / mode.nu, float(np.max(np.abs(x[3:]))) / T)
    if reach >= 0.9:
        raise ParameterError(
            f"amplitude must be below {0.9 * amplitude / reach:.3g} for this mode (got "
            f"{amplitude!r}, which changes the density or temperature by up to {reach:.0%})")
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is named below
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
    if not np.isfinite(vel).all():
        raise ParameterError(f"velocities up to {np.abs(c).max():.3g} against the shear (gamma = "
                             f"{gamma!r}) overflow once seeded: give them in smaller units")
    return pos, vel


def strip_fields(sums: np.ndarray, L: float, duration: float, n: int = 1,
                 gamma: float = 1.0) -> np.ndarray:
    """The complex Fourier coefficients (:func:`granshear.bands.fourier_modes`, wave number
    ``n``) of the strip fields (nu, u, v, K11, K12, K22) of a batch's strip sums
    (``take_profile()``, time-integrated over ``duration``): velocities against the imposed
    shear, ``K`` about each strip's mean velocity, in units of gamma d; NaN if the strips are too
    few for the mode."""
    L, n = _check_cell(L, n)
    duration = real_option("duration", duration, 0.0, lo_open=True, why=" (of the batch)")
    gamma = _check_gamma(gamma)
    sums = array_option("sums", sums, shape=(None, 6), why=" (take_profile()'s per strip "
                        "sums of count, C_x, C_y, C_x C_x, C_x C_y, C_y C_y)")
    if len(sums) == 0:
        raise ParameterError("sums holds no strip: shape (strips, 6) with strips >= 1")
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is named below
        _, nu, (u, v) = strip_means(sums, L, duration)
        count, _, _, cxx, cxy, cyy = sums.T
        per = np.maximum(count, 1e-300)  # an empty strip's sums are 0: its K is 0
        fields = (nu, u / gamma, v / gamma, (cxx / per - u * u) / gamma**2,
                  (cxy / per - u * v) / gamma**2, (cyy / per - v * v) / gamma**2)
    if not all(np.isfinite(f).all() for f in fields):
        raise ParameterError(f"the strip fields of these sums overflow in units of gamma d "
                             f"(gamma = {gamma!r}): a strip's count near 0 beside large sums, "
                             "or too small a shear rate")
    out = np.array([fourier_modes(f, (n,))[0] for f in fields])
    return out
