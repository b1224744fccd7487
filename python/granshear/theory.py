"""Kinetic theory of plane simple shear of smooth inelastic disks (Jenkins & Richman 1988).

The theory assumes an anisotropic Maxwellian single-disk distribution, molecular chaos with the
factor ``g0`` at contact and homogeneous steady simple shear ``u = (gamma y, 0)``. Three versions
are offered, each returning a :class:`TheoryResult`:

- :func:`dilute`: kinetic stresses only, equations (D1)-(D2) of THEORY.md (JR88 Eq. 67);
- :func:`dense`: collisional stresses only, equations (E1)-(E2) (JR88 Eqs. 80-81);
- :func:`full`: both, in one second-moment balance valid at any ``nu`` (not in the paper; derived
  in ``docs/theory.md``). It tends to :func:`dilute` as ``nu -> 0`` and to :func:`dense` as
  ``nu * g0 -> inf``.

The linear stability of the uniform shear of :func:`full` is in :mod:`granshear.stability`;
``stability``, ``critical_size``, ``StabilityResult`` and ``CriticalSize`` are also reachable
from here (``gs.theory.stability(nu=, e=, L=)``).

Units and signs (SPEC.md sections 1 and 5): d = m = gamma = 1. A second moment
``K_ij = <C_i C_j>`` is given in units of ``(gamma d)^2`` and a stress in units of
``rho d^2 gamma^2`` with ``rho = 4 m / (pi d^2)``. Stresses are pressure-like: normal stresses are
positive and ``T12 = T21 < 0``. A 2x2 array is ``[[T11, T12], [T21, T22]]``; index 1 is the flow
direction x, index 2 the gradient direction y.

Equation labels (A), (B), (D1), (D2), (E1), (E2) and the section numbers refer to THEORY.md;
``docs/theory.md`` restates them.
"""

# Symbols follow THEORY.md (K, T, G = nu g0, T11), not PEP 8 case rules.


from __future__ import annotations

import csv
from collections.abc import Callable
from dataclasses import dataclass
from importlib import resources
from typing import NamedTuple

import numpy as np
from scipy.special import ndtr

from ._arrays import float_or_read_only
from .checks import array_option
from .errors import ParameterError

__all__ = [
    "G0_FUNCTIONS",
    "ParameterError",
    "PublishedComparison",
    "TheoryResult",
    "compare_published",
    "dense",
    "dilute",
    "full",
    "g0_boltzmann",
    "g0_henderson",
    "g0_verlet_levesque",
    "published_values",
    "viscosity_dilute_elastic",
    "viscosity_enskog_elastic",
]

# ---------------------------------------------------------------------------------------------
# Radial distribution function at contact (THEORY.md section 5)
# ---------------------------------------------------------------------------------------------


class _Rule(NamedTuple):
    """An argument's range, ``lo <= x < hi`` (``lo < x`` if ``lo_open``), and ``text``, the
    range as the user reads it (in the message of a value outside)."""

    lo: float
    hi: float
    lo_open: bool
    text: str


# The rules of the helpers' arguments (the theories' own ranges are narrower: see _parameters).
_NU_RULE = _Rule(0.0, 1.0, False, "0 <= nu < 1, an area fraction")
_T_RULE = _Rule(0.0, np.inf, False, "0 <= T < inf, a granular temperature")
_G0_RULE = _Rule(0.0, np.inf, True, "0 < g0 < inf, a value of g0 at contact")
# The theories' own ranges. Nearer e = 1 (T ~ 1 / (1 - e^2)) the balances' Newton iteration
# stops converging (4 of 300 random points with 1 - e from 1e-9 to 1e-8, every nu at 1e-11;
# none of 3,000 from 1e-8 to 1e-6), and below nu = 1e-12 the temperatures and rates overflow.
_E_THEORY = _Rule(0.0, 1.0 - 1e-6, False, "0 <= e < 1 - 1e-6: no steady state at e = 1, and the "
                  "balances do not converge nearer")
_NU_THEORY = _Rule(1e-12, 0.9, False, "1e-12 <= nu < 0.9")


def g0_henderson(nu):
    """Henderson's radial distribution function at contact of hard disks.

    ``g0 = (1 - 7 nu / 16) / (1 - nu)^2``, from Henderson's equation of state
    ``Z = (1 + nu^2 / 8) / (1 - nu)^2 = 1 + 2 nu g0`` (THEORY.md section 5).

    Parameters
    ----------
    nu : array_like
        Area fraction.

    Returns
    -------
    numpy.ndarray
        ``g0(nu)``, same shape as ``nu``.
    """
    nu = _checked("nu", nu, _NU_RULE)
    return (1.0 - 7.0 * nu / 16.0) / (1.0 - nu) ** 2


def g0_verlet_levesque(nu):
    """Verlet-Levesque radial distribution function at contact of hard disks.

    Henderson's ``g0`` plus the correction ``-nu^3 / (128 (1 - nu)^4)``, i.e.
    ``Z = (1 + nu^2 / 8) / (1 - nu)^2 - nu^4 / (64 (1 - nu)^4)`` (THEORY.md section 5).

    Parameters
    ----------
    nu : array_like
        Area fraction.

    Returns
    -------
    numpy.ndarray
        ``g0(nu)``, same shape as ``nu``.
    """
    nu = _checked("nu", nu, _NU_RULE)
    return g0_henderson(nu) - nu**3 / (128.0 * (1.0 - nu) ** 4)


def g0_boltzmann(nu):
    """The strict Boltzmann limit ``g0 = 1`` (no excluded-area enhancement of collisions).

    Parameters
    ----------
    nu : array_like
        Area fraction.

    Returns
    -------
    numpy.ndarray
        Ones, same shape as ``nu``.
    """
    return np.ones_like(_checked("nu", nu, _NU_RULE))


G0_FUNCTIONS: dict[str, Callable] = {
    "henderson": g0_henderson,
    "verlet_levesque": g0_verlet_levesque,
    "boltzmann": g0_boltzmann,
}


def viscosity_dilute_elastic(T, *, g0=1.0):
    """Shear viscosity of a dilute gas of elastic hard disks.

    ``mu = (m / (2 d)) sqrt(T / pi) / g0`` (first Sonine/Grad approximation; the ``1 / g0`` is
    that of a collision frequency multiplied by ``g0``, as in the dilute limit). The elastic limit
    of :func:`dilute` gives ``-T12 = mu gamma`` (THEORY.md section 3).

    Parameters
    ----------
    T : array_like
        Granular temperature ``T / (gamma d)^2``.
    g0 : array_like, optional
        Radial distribution function at contact; 1 is the Boltzmann gas.

    Returns
    -------
    numpy.ndarray
        ``mu / (rho d^2 gamma)`` with ``rho = 4 m / (pi d^2)``: the units in which
        ``mu * gamma`` compares directly with :attr:`TheoryResult.shear_stress`. (With
        ``m = d = gamma = 1`` the viscosity itself is ``rho`` times this, ``rho = 4 / pi``.)
    """
    T = _checked("T", T, _T_RULE)
    g0 = _checked("g0", g0, _G0_RULE)
    return np.sqrt(np.pi * T) / (8.0 * g0)


def viscosity_enskog_elastic(T, *, nu, g0):
    """Enskog shear viscosity of elastic hard disks at area fraction ``nu``.

    ``mu = mu0 [(1 + nu g0)^2 / g0 + (8 / pi) nu^2 g0]`` with ``mu0 = (m / (2 d)) sqrt(T / pi)``:
    the kinetic part is ``mu0 (1 + nu g0) / g0`` and the collisional part
    ``mu0 [nu (1 + nu g0) + (8 / pi) nu^2 g0]``. This is the linearisation of :func:`full` for
    ``e -> 1`` (derived in ``docs/theory.md``), and the form quoted for the first-Sonine Enskog
    theory of hard disks, ``mu0 [1 / g0 + 2 nu + (1 + 8 / pi) nu^2 g0]``.

    Parameters
    ----------
    T : array_like
        Granular temperature ``T / (gamma d)^2``.
    nu : array_like
        Area fraction.
    g0 : array_like
        Radial distribution function at contact, ``g0(nu)`` (a value, not a name).

    Returns
    -------
    numpy.ndarray
        ``mu / (rho d^2 gamma)``, in the units of :func:`viscosity_dilute_elastic`.
    """
    T = _checked("T", T, _T_RULE)
    nu = _checked("nu", nu, _NU_RULE)
    g0 = _checked("g0", g0, _G0_RULE)
    mu0 = viscosity_dilute_elastic(T)
    return mu0 * ((1.0 + nu * g0) ** 2 / g0 + 8.0 / np.pi * nu**2 * g0)


# ---------------------------------------------------------------------------------------------
# Results
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class TheoryResult:
    """Steady state of the kinetic theory at given ``nu`` and ``e``.

    Arrays are read-only. For scalar ``nu`` and ``e`` the leading shape is ``()``: ``stress`` is
    a plain (2, 2) array and the scalar fields are floats.

    Attributes
    ----------
    limit : str
        ``"dilute"``, ``"dense"`` or ``"full"``.
    nu, e : float or numpy.ndarray
        Area fraction and coefficient of restitution, broadcast against each other.
    g0 : float or numpy.ndarray
        Radial distribution function at contact, ``g0(nu)``.
    second_moment : numpy.ndarray, shape (..., 2, 2)
        ``K / (gamma d)^2 = [[K11, K12], [K21, K22]]`` with ``K_ij = <C_i C_j>``.
    stress : numpy.ndarray, shape (..., 2, 2)
        ``T / (rho d^2 gamma^2)``, pressure-like: kinetic (D2) for ``"dilute"``, collisional
        (E2) for ``"dense"``, their sum for ``"full"``.
    temperature : float or numpy.ndarray
        Granular temperature ``T / (gamma d)^2 = (K11 + K22) / 2``.
    anisotropy : numpy.ndarray, shape (..., 3)
        ``(<uu>, <vv>, -<uv>) / (<uu> + <vv>)``.
    dissipation : float or numpy.ndarray
        Collisional dissipation rate per unit area, ``Gamma / (rho d^2 gamma^3)``. In steady
        state it equals the work of the shear stress, ``shear_stress`` (gamma = 1).
    kinetic, collisional : numpy.ndarray or None, shape (..., 2, 2)
        The two parts of ``stress`` for ``"full"``; ``None`` for the limits.
    """

    limit: str
    nu: float | np.ndarray
    e: float | np.ndarray
    g0: float | np.ndarray
    second_moment: np.ndarray
    stress: np.ndarray
    temperature: float | np.ndarray
    anisotropy: np.ndarray
    dissipation: float | np.ndarray
    kinetic: np.ndarray | None = None
    collisional: np.ndarray | None = None

    @property
    def T11(self):
        """Normal stress in the flow direction, ``T11 / (rho d^2 gamma^2)``."""
        return self.stress[..., 0, 0]

    @property
    def T22(self):
        """Normal stress in the gradient direction, ``T22 / (rho d^2 gamma^2)``."""
        return self.stress[..., 1, 1]

    @property
    def shear_stress(self):
        """Shear stress ``-T21 / (rho d^2 gamma^2)``, positive for positive shear."""
        return -self.stress[..., 1, 0]


def _tensor(c):
    """(..., 3) components (11, 12, 22) -> symmetric (..., 2, 2) array."""
    rows = [np.stack([c[..., 0], c[..., 1]], -1), np.stack([c[..., 1], c[..., 2]], -1)]
    return np.stack(rows, -2)


def _result(limit, nu, e, g0, K, stress, dissipation, kinetic=None, collisional=None):
    """Assemble a :class:`TheoryResult` from (..., 3) component arrays."""
    trace = K[..., 0] + K[..., 2]
    anisotropy = np.stack([K[..., 0], K[..., 2], -K[..., 1]], -1) / trace[..., None]
    return TheoryResult(
        limit=limit,
        nu=float_or_read_only(nu),
        e=float_or_read_only(e),
        g0=float_or_read_only(g0),
        second_moment=float_or_read_only(_tensor(K)),
        stress=float_or_read_only(_tensor(stress)),
        temperature=float_or_read_only(trace / 2.0),
        anisotropy=float_or_read_only(anisotropy),
        dissipation=float_or_read_only(dissipation),
        kinetic=None if kinetic is None else float_or_read_only(_tensor(kinetic)),
        collisional=None if collisional is None else float_or_read_only(_tensor(collisional)),
    )


# ---------------------------------------------------------------------------------------------
# Parameters
# ---------------------------------------------------------------------------------------------


def _checked(name, value, rule):
    """``value``, a number or an array of them, as a float64 array (0-d for a number) in
    ``rule``: :func:`granshear.checks.array_option` with the rule's text in its message."""
    return array_option(name, value, lo=rule.lo, hi=rule.hi, lo_open=rule.lo_open,
                        hi_open=True, why=f" ({rule.text})")


def _parameters(nu, e, g0):
    """Validate and broadcast ``nu`` and ``e``; evaluate ``g0(nu)``."""
    e = _checked("e", e, _E_THEORY)
    nu = _checked("nu", nu, _NU_THEORY)
    try:
        nu, e = np.broadcast_arrays(nu, e)
    except ValueError:
        raise ParameterError(f"nu and e must broadcast against each other, got shapes "
                             f"{nu.shape} and {e.shape}") from None
    if isinstance(g0, str):
        if g0 not in G0_FUNCTIONS:
            raise ParameterError(
                f"g0 = {g0!r} is unknown: use one of {sorted(G0_FUNCTIONS)} or a callable g0(nu)"
            )
        g0 = G0_FUNCTIONS[g0]
    if not callable(g0):
        raise ParameterError(f"g0 = {g0!r} must be a name from G0_FUNCTIONS or a callable g0(nu)")
    try:
        values = g0(nu)
    except ParameterError:
        raise
    except (TypeError, ValueError, ArithmeticError) as err:
        raise ParameterError(f"g0(nu) failed: {err!r} (g0 is called with an array of nu)") \
            from err
    g = array_option("g0(nu)", values, lo=0.0, lo_open=True,
                     why=" (g0 at contact, for every nu)")
    try:
        g = np.broadcast_to(g, nu.shape)
    except ValueError:
        raise ParameterError(f"g0(nu) must have the shape of nu, {nu.shape}, got "
                             f"{g.shape}") from None
    return nu, e, g


# ---------------------------------------------------------------------------------------------
# Angular quadrature and Gaussian half-line moments (THEORY.md sections 2 and 6)
# ---------------------------------------------------------------------------------------------

# Midpoint rule on [0, 2 pi): spectrally accurate for these smooth periodic integrands. A
# multiple of 4 maps the grid onto itself under theta -> pi/2 - theta, so T11 = T22 holds to
# rounding in the dense limit.
_N_THETA = 128
_THETA = (np.arange(_N_THETA) + 0.5) * (2.0 * np.pi / _N_THETA)
_K1 = np.cos(_THETA)
_K2 = np.sin(_THETA)
_DTHETA = 2.0 * np.pi / _N_THETA
# k_i k_j for the components (11, 12, 22), shape (3, N)
_KK = np.stack([_K1 * _K1, _K1 * _K2, _K2 * _K2])
# Mean normal relative velocity at contact from the mean-flow difference, mu = -k1 k2 (gamma d = 1)
_SHIFT = -_K1 * _K2


def _half_moments(mu, sigma):
    """``M_n = int_0^inf s^n N(s; mu, sigma^2) ds`` for n = 1, 2, 3 (THEORY.md section 2)."""
    a = mu / sigma
    cdf = ndtr(a)
    pdf = np.exp(-0.5 * a * a) / np.sqrt(2.0 * np.pi)
    m1 = mu * cdf + sigma * pdf
    m2 = (mu * mu + sigma * sigma) * cdf + mu * sigma * pdf
    m3 = (mu**3 + 3.0 * mu * sigma**2) * cdf + (mu * mu + 2.0 * sigma**2) * sigma * pdf
    return m1, m2, m3


class _Integrals(NamedTuple):
    gain: np.ndarray  # int (1+e)/2 k_i k_j M3 dtheta, (n, 3)
    loss: np.ndarray  # int 2 ((K k)_i k_j + k_i (K k)_j) M1 dtheta, (n, 3)
    stress: np.ndarray  # int k_i k_j M2 dtheta, (n, 3)
    m3: np.ndarray  # int M3 dtheta, (n,)


def _integrals(K, e, *, shifted):
    """Angular integrals of (A) and (B) for second moments ``K`` (n, 3) and restitution ``e`` (n,).

    ``shifted`` keeps the exact mean-velocity difference across a contact, ``mu = -k1 k2``;
    otherwise ``mu = 0`` (dilute limit). ``S = gain - loss`` is the bracket of (A) integrated
    over theta, so that the collisional source is ``aleph = ((1+e) m d g0 n^2 / 2) S``.
    """
    k11, k12, k22 = (K[:, i, None] for i in range(3))
    kKk = k11 * _K1**2 + 2.0 * k12 * _K1 * _K2 + k22 * _K2**2
    Kk1 = k11 * _K1 + k12 * _K2
    Kk2 = k12 * _K1 + k22 * _K2
    mu = _SHIFT if shifted else np.zeros_like(_SHIFT)
    m1, m2, m3 = _half_moments(mu, np.sqrt(2.0 * kKk))
    sym = np.stack([2.0 * Kk1 * _K1, Kk1 * _K2 + _K1 * Kk2, 2.0 * Kk2 * _K2], 1)  # (n, 3, N)

    def integral(f):
        return f.sum(axis=-1) * _DTHETA

    return _Integrals(
        gain=0.5 * (1.0 + e[:, None]) * integral(_KK * m3[:, None, :]),
        loss=2.0 * integral(sym * m1[:, None, :]),
        stress=integral(_KK * m2[:, None, :]),
        m3=integral(m3),
    )


def _production(K):
    """Kinetic production ``K . grad u + (K . grad u)^T`` in simple shear, as (11, 12, 22)."""
    return np.stack([2.0 * K[:, 1], K[:, 2], np.zeros(len(K))], 1)


# ---------------------------------------------------------------------------------------------
# Vectorised Newton iteration
# ---------------------------------------------------------------------------------------------

_RTOL = 1e-12
_MAX_ITER = 100
_MAX_HALVINGS = 40


def _newton(residual, x0, params, admissible, what):
    """Solve ``residual(x, *params) = 0`` row by row, all rows at once.

    ``residual`` returns ``(F, scale)`` with ``F`` of the shape of ``x`` (n, m) and ``scale`` (n,)
    the size of the terms that ``F`` balances; a row has converged when
    ``max |F| / scale < 1e-12``. The Jacobian is by central differences; each step is halved
    until the point is ``admissible`` and the relative residual decreases.
    """
    x = np.array(x0, dtype=float)
    f, scale = residual(x, *params)
    err = np.max(np.abs(f), axis=1) / scale
    for _ in range(_MAX_ITER):
        active = ~(err < _RTOL)  # NaN counts as not converged
        if not active.any():
            return x
        xa, fa, erra = x[active], f[active], err[active]
        pa = tuple(p[active] for p in params)
        h = 1e-6 * np.max(np.abs(xa), axis=1)
        jac = np.empty(xa.shape + (xa.shape[1],))
        for j in range(xa.shape[1]):
            dx = np.zeros_like(xa)
            dx[:, j] = h
            df = residual(xa + dx, *pa)[0] - residual(xa - dx, *pa)[0]
            jac[:, :, j] = df / (2.0 * h[:, None])
        step = np.linalg.solve(jac, -fa[..., None])[..., 0]
        lam = np.ones(len(xa))
        todo = np.ones(len(xa), dtype=bool)
        for _ in range(_MAX_HALVINGS):
            trial = xa[todo] + lam[todo, None] * step[todo]
            ok = admissible(trial)
            f_t, s_t = residual(np.where(ok[:, None], trial, xa[todo]), *(p[todo] for p in pa))
            err_t = np.max(np.abs(f_t), axis=1) / s_t
            ok &= (err_t < erra[todo]) | (err_t < _RTOL)
            idx = np.flatnonzero(todo)[ok]
            xa[idx], fa[idx], erra[idx] = trial[ok], f_t[ok], err_t[ok]
            todo[idx] = False
            if not todo.any():
                break
            lam[todo] /= 2.0
        x[active], f[active], err[active] = xa, fa, erra
    bad = ~(err < _RTOL)
    worst = np.nan_to_num(err[bad], nan=np.inf).max()
    raise ValueError(
        f"the {what} did not converge (relative residual {worst:.1e}) "
        f"for {bad.sum()} of {len(x)} parameter sets"
    )


def _positive_definite(K):
    """Rows (K11, K12, K22) that are positive-definite second moments."""
    return (K[:, 0] > 0) & (K[:, 2] > 0) & (K[:, 0] * K[:, 2] > K[:, 1] ** 2)


# ---------------------------------------------------------------------------------------------
# Dilute limit: kinetic stresses (THEORY.md section 3)
# ---------------------------------------------------------------------------------------------


def _dilute_residual(kappa, e):
    """(D1): ``B(kappa) = (2 (1+e) / pi) S(kappa)``, S the integral of (A) with ``mu = 0``.

    With ``mu = 0``, ``M1 = sigma / sqrt(2 pi)`` and ``M3 = sqrt(2 / pi) sigma^3``, and this is
    (D1) as printed, with its factor ``4 (1+e) / pi^(3/2)``.
    """
    c = 2.0 * (1.0 + e[:, None]) / np.pi
    i = _integrals(kappa, e, shifted=False)
    production = _production(kappa)
    f = production - c * (i.gain - i.loss)
    scale = np.max(np.maximum(np.abs(production), c * np.maximum(abs(i.gain), abs(i.loss))), 1)
    return f, scale


def _solve_dilute(e):
    """``kappa = (nu g0)^2 K / (gamma d)^2`` (n, 3) for unique restitution values ``e`` (n,)."""
    t = 0.05 / (1.0 - e)
    start = np.stack([t, -0.3 * t, 0.8 * t], 1)  # THEORY.md section 6
    return _newton(_dilute_residual, start, (e,), _positive_definite, "dilute balance (D1)")


def dilute(*, e, nu, g0="henderson"):
    """Dilute limit: kinetic stresses of JR88 (THEORY.md section 3, JR88 Eq. 67).

    Solves the kinetic second-moment balance (D1) for ``kappa = (nu g0)^2 K / (gamma d)^2``,
    which depends on ``e`` only, and returns ``K / (gamma d)^2 = kappa / (nu g0)^2`` and the
    kinetic stress (D2), ``T^k / (rho d^2 gamma^2) = kappa / (nu g0^2)``.

    Parameters
    ----------
    e : array_like
        Coefficient of normal restitution, ``0 <= e < 1 - 1e-6``.
    nu : array_like
        Area fraction, ``1e-12 <= nu < 0.9``; broadcast against ``e``.
    g0 : str or callable, optional
        Radial distribution function at contact: a name from :data:`G0_FUNCTIONS` or a callable
        ``g0(nu)``. ``"boltzmann"`` (``g0 = 1``) is the strict Boltzmann limit; HL91's numbers
        keep Henderson's ``g0`` in the collision frequency (the default).

    Returns
    -------
    TheoryResult
        With ``limit = "dilute"``.

    Raises
    ------
    ParameterError
        (a ``ValueError``) if ``e`` or ``nu`` is out of range or not finite.
    """
    nu, e, g = _parameters(nu, e, g0)
    e_unique, inverse = np.unique(e, return_inverse=True)
    kappa = _solve_dilute(e_unique)
    m3 = _integrals(kappa, e_unique, shifted=False).m3
    kappa = kappa[inverse].reshape(e.shape + (3,))
    G = (nu * g)[..., None]
    # Dissipation, (1 - e^2) nu^2 g0 / (2 pi) int M3; M3 scales as K^(3/2) at mu = 0.
    dissipation = (1.0 - e**2) / (2.0 * np.pi * nu * g**2) * m3[inverse].reshape(e.shape)
    return _result("dilute", nu, e, g, kappa / G**2, kappa / (nu * g**2)[..., None], dissipation)


# ---------------------------------------------------------------------------------------------
# Dense limit: collisional stresses (THEORY.md section 4)
# ---------------------------------------------------------------------------------------------


def _dense_residual(x, e):
    """(E1) with ``K11 = K22 = x[:, 0]``, ``K12 = x[:, 1]``: the trace and the 12 equations."""
    K = np.stack([x[:, 0], x[:, 1], x[:, 0]], 1)
    i = _integrals(K, e, shifted=True)
    s = i.gain - i.loss
    f = np.stack([s[:, 0] + s[:, 2], s[:, 1]], 1)
    scale = np.max(np.maximum(abs(i.gain), abs(i.loss)), 1)
    return f, scale


def _solve_dense(e):
    """``K / (gamma d)^2`` (n, 3) of (E1) for unique restitution values ``e`` (n,)."""
    a = 0.1 / (1.0 - e)  # THEORY.md section 6
    start = np.stack([a, -0.15 * a], 1)
    x = _newton(
        _dense_residual, start, (e,), lambda x: x[:, 0] > abs(x[:, 1]), "dense balance (E1)"
    )
    return np.stack([x[:, 0], x[:, 1], x[:, 0]], 1)


def dense(*, nu, e, g0="henderson"):
    """Dense limit: collisional stresses of JR88 (THEORY.md section 4, JR88 Eqs. 80-81).

    Solves the collisional second-moment balance (E1), with the exact mean-velocity difference
    across a contact, for ``K / (gamma d)^2``, which depends on ``e`` only and has
    ``K11 = K22``; returns it and the collisional stress (E2),
    ``T^c / (rho d^2 gamma^2) = nu^2 g0 tau(e)``, with ``T11 = T22``.

    Parameters
    ----------
    nu : array_like
        Area fraction, ``1e-12 <= nu < 0.9``; broadcast against ``e``.
    e : array_like
        Coefficient of normal restitution, ``0 <= e < 1 - 1e-6``.
    g0 : str or callable, optional
        Radial distribution function at contact: a name from :data:`G0_FUNCTIONS` or a callable
        ``g0(nu)``. Henderson's (the default) reproduces HL91's Table I.

    Returns
    -------
    TheoryResult
        With ``limit = "dense"``.

    Raises
    ------
    ParameterError
        (a ``ValueError``) if ``e`` or ``nu`` is out of range or not finite.
    """
    nu, e, g = _parameters(nu, e, g0)
    e_unique, inverse = np.unique(e, return_inverse=True)
    K = _solve_dense(e_unique)
    i = _integrals(K, e_unique, shifted=True)
    shape = e.shape
    tau = ((1.0 + e_unique[:, None]) / np.pi * i.stress)[inverse].reshape(shape + (3,))
    # Dissipation (1 - e^2) nu^2 g0 / (2 pi) int M3
    m3 = i.m3[inverse].reshape(shape)
    dissipation = (1.0 - e**2) * nu**2 * g / (2.0 * np.pi) * m3
    stress = (nu**2 * g)[..., None] * tau
    return _result("dense", nu, e, g, K[inverse].reshape(shape + (3,)), stress, dissipation)


# ---------------------------------------------------------------------------------------------
# Full theory: kinetic and collisional terms together (docs/theory.md)
# ---------------------------------------------------------------------------------------------


def _full_residual(K, e, G):
    """``B(K) = (2 (1+e) G / pi) S(K)``, S the integral of (A) with the exact shift, G = nu g0."""
    c = 2.0 * (1.0 + e[:, None]) * G[:, None] / np.pi
    i = _integrals(K, e, shifted=True)
    production = _production(K)
    f = production - c * (i.gain - i.loss)
    scale = np.max(np.maximum(np.abs(production), c * np.maximum(abs(i.gain), abs(i.loss))), 1)
    return f, scale


def full(*, nu, e, g0="henderson"):
    """Kinetic and collisional stresses together, at any area fraction (beyond JR88).

    Same assumptions as the two limits (anisotropic Maxwellian, molecular chaos with ``g0``,
    exact mean-velocity difference across a contact). The steady second-moment balance of
    homogeneous simple shear is

        ``rho nu (K . grad u + (K . grad u)^T) = aleph(K)``,

    with ``aleph`` the collisional source (A) evaluated with the exact shift, which contains the
    work of the collisional stress. In units ``gamma d = 1`` it reads
    ``B(K) = (2 (1+e) nu g0 / pi) S(K)`` (see ``docs/theory.md``), so ``K / (gamma d)^2``
    depends on ``e`` and ``nu g0`` only. The stress is the kinetic ``nu K`` plus the
    collisional (B).

    It tends to :func:`dilute` as ``nu -> 0`` (``nu g0^2 T^k -> kappa(e)``, relative correction
    ``O(nu g0)``) and to :func:`dense` as ``nu g0 -> inf`` (relative correction
    ``O(1 / (nu g0))``).

    Parameters
    ----------
    nu : array_like
        Area fraction, ``1e-12 <= nu < 0.9``; broadcast against ``e``.
    e : array_like
        Coefficient of normal restitution, ``0 <= e < 1 - 1e-6``.
    g0 : str or callable, optional
        Radial distribution function at contact: a name from :data:`G0_FUNCTIONS` or a callable
        ``g0(nu)``.

    Returns
    -------
    TheoryResult
        With ``limit = "full"``; ``stress = kinetic + collisional``.

    Raises
    ------
    ParameterError
        (a ``ValueError``) if ``e`` or ``nu`` is out of range or not finite.
    """
    nu, e, g = _parameters(nu, e, g0)
    shape = e.shape
    pairs, inverse = np.unique(
        np.stack([e.ravel(), (nu * g).ravel()], 1), axis=0, return_inverse=True
    )
    inverse = inverse.ravel()
    e_u, G_u = pairs[:, 0], pairs[:, 1]
    # Start from the sum of the two limits: each dominates at its own end.
    e_lim, e_inv = np.unique(e_u, return_inverse=True)
    start = _solve_dilute(e_lim)[e_inv] / G_u[:, None] ** 2 + _solve_dense(e_lim)[e_inv]
    K = _newton(_full_residual, start, (e_u, G_u), _positive_definite, "full balance")
    i = _integrals(K, e_u, shifted=True)

    def per_point(x):
        return x[inverse].reshape(shape + x.shape[1:])

    K_pt = per_point(K)
    kinetic = nu[..., None] * K_pt
    collisional = ((1.0 + e) * nu**2 * g / np.pi)[..., None] * per_point(i.stress)
    dissipation = (1.0 - e**2) * nu**2 * g / (2.0 * np.pi) * per_point(i.m3)
    return _result(
        "full",
        nu,
        e,
        g,
        K_pt,
        kinetic + collisional,
        dissipation,
        kinetic=kinetic,
        collisional=collisional,
    )


# ---------------------------------------------------------------------------------------------
# Published values (HL91 Table I, theory columns)
# ---------------------------------------------------------------------------------------------

_COMPONENTS = {"T11": (0, 0, 1.0), "mT21": (1, 0, -1.0), "T22": (1, 1, 1.0)}


def published_values():
    """JR88 theory values as printed in Hopkins & Louge (1991), Table I.

    Read from the packaged ``data/jenkins_richman_1988.csv``.

    Returns
    -------
    list of dict
        One dict per row with keys ``limit`` (``"dilute"``: kinetic stresses, ``"dense"``:
        collisional stresses), ``nu``, ``e``, ``T11``, ``mT21`` (``-T21``) and ``T22``, the
        stresses in units of ``rho d^2 gamma^2``.
    """
    source = resources.files(__package__).joinpath("data", "jenkins_richman_1988.csv")
    with source.open("r", encoding="utf-8") as fh:
        rows = csv.DictReader(line for line in fh if not line.startswith("#"))
        return [{k: v if k == "limit" else float(v) for k, v in row.items()} for row in rows]


class PublishedComparison(NamedTuple):
    """One published value next to the value computed here."""

    limit: str
    nu: float
    e: float
    component: str  # "T11", "mT21" (-T21) or "T22"
    published: float
    computed: float
    rel_diff: float  # (computed - published) / published


def compare_published():
    """Compare every value of :func:`published_values` with :func:`dilute` or :func:`dense`.

    Uses Henderson's ``g0``, as HL91 did (THEORY.md section 7).

    Returns
    -------
    list of PublishedComparison
        One row per published number (three per table row).
    """
    rows = []
    for row in published_values():
        limit = {"dilute": dilute, "dense": dense}[row["limit"]]
        stress = limit(nu=row["nu"], e=row["e"]).stress
        for name, (i, j, sign) in _COMPONENTS.items():
            computed = float(sign * stress[i, j])
            rows.append(
                PublishedComparison(
                    row["limit"],
                    row["nu"],
                    row["e"],
                    name,
                    row[name],
                    computed,
                    computed / row[name] - 1.0,
                )
            )
    return rows


# ---------------------------------------------------------------------------------------------
# Linear stability of the uniform shear above (granshear.stability), re-exported here
# ---------------------------------------------------------------------------------------------

_STABILITY = ("CriticalSize", "StabilityResult", "critical_size", "stability")


def __getattr__(name):
    """``stability``, ``critical_size`` and their results, from :mod:`granshear.stability`
    (imported on first use: it imports this module)."""
    if name in _STABILITY and __package__:
        import importlib

        return getattr(importlib.import_module(".stability", __package__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
