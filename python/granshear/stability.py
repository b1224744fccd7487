"""Linear stability of uniform shear in the kinetic theory of :mod:`granshear.theory`.

The default (second-moment) closure linearises :func:`granshear.theory.full` itself about its
own steady shear: that theory's local balances of mass, momentum and second moment ``K``
(free-flight production, the collisional source (A) and the collisional stress (B), both with
the mean-velocity difference across a contact taken from the *perturbed* strain rate), closed
in space by the Enskog heat flux of elastic disks, ``q = -kappa grad T``. The Navier-Stokes
closure (Enskog hydrodynamics of disks, its own steady state) is there for comparison.
Derivation, closures and checks: ``docs/theory.md``, "Linear stability of uniform shear";
results: ``docs/stability.md``.

Units: d = gamma = 1 and the material density rho = 1 (so the mass per unit area is ``nu``).
Rates are per unit strain; lengths are in d. The state vector of a Fourier amplitude is
``(nu', u', v', K11', K12', K22')`` (second-moment) or ``(nu', u', v', T')`` (Navier-Stokes).
"""

# Symbols follow docs/theory.md (K, T, L, E, G = nu^2 g0), not PEP 8 case rules.

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ._arrays import float_or_read_only, read_only
from .checks import int_option, real_option
from .theory import (
    _DTHETA,
    _G0_RULE,
    _K1,
    _K2,
    _KK,
    _NU_RULE,
    _T_RULE,
    G0_FUNCTIONS,
    ParameterError,
    TheoryResult,
    _checked,
    _half_moments,
    _parameters,
    _Rule,
    full,
)

__all__ = [
    "CLOSURES",
    "CriticalSize",
    "LinearisedShear",
    "StabilityResult",
    "conductivity_enskog_elastic",
    "critical_size",
    "NU_MIN",
    "linearise",
    "mean_free_path",
    "navier_stokes_temperature",
    "shearing_wave_growth",
    "shearing_wave_history",
    "stability",
]

#: The closures of the linearised equations (docs/theory.md).
CLOSURES = ("second-moment", "navier-stokes")

#: Smallest area fraction of the sheared analysis (see :func:`linearise`).
NU_MIN = 1e-3

# Steady uniform shear has gamma = 1: E0 = sym(grad u) = (E11, E12, E22) and L0 = grad u.
_E0 = np.array([0.0, 0.5, 0.0])
_L0 = np.array([[0.0, 1.0], [0.0, 0.0]])


def conductivity_enskog_elastic(T, *, nu, g0):
    """Enskog thermal conductivity of elastic hard disks (first Sonine approximation).

    ``kappa = kappa0 [1 / g0 + 3 nu + (9/4 + 4/pi) nu^2 g0]`` with the dilute
    ``kappa0 = 4 mu0 = (sqrt(pi) / 2) rho d sqrt(T)`` (2-D Eucken ratio 4 for ``T = <C^2>/2``),
    so that the heat flux is ``q = -kappa grad T``.

    Parameters
    ----------
    T : array_like
        Granular temperature ``T / (gamma d)^2``.
    nu : array_like
        Area fraction.
    g0 : array_like
        ``g0(nu)`` (a value, not a name).

    Returns
    -------
    numpy.ndarray
        ``kappa / (rho d^2 gamma)``.
    """
    T = _checked("T", T, _T_RULE)
    nu = _checked("nu", nu, _NU_RULE)
    g0 = _checked("g0", g0, _G0_RULE)
    return 0.5 * np.sqrt(np.pi * T) * (1.0 / g0 + 3.0 * nu + (2.25 + 4.0 / np.pi) * nu**2 * g0)


# ---------------------------------------------------------------------------------------------
# Local collision terms for any second moment K and strain rate E
# ---------------------------------------------------------------------------------------------


def _collision_terms(K, E, e):
    """Angular integrals of (A) and (B) for rows of ``K`` and ``E`` (n, 3) as (11, 12, 22).

    The mean normal relative velocity at contact is ``mu = -k . E . k`` (d = 1), so that
    ``E = (0, 1/2, 0)`` is the steady shear of :mod:`granshear.theory`. Returns ``S`` (n, 3),
    the bracket of (A) integrated over theta, and ``int k_i k_j M2`` (n, 3), that of (B).
    """
    k11, k12, k22 = (K[:, i, None] for i in range(3))
    e11, e12, e22 = (E[:, i, None] for i in range(3))
    kKk = k11 * _K1**2 + 2.0 * k12 * _K1 * _K2 + k22 * _K2**2
    mu = -(e11 * _K1**2 + 2.0 * e12 * _K1 * _K2 + e22 * _K2**2)
    m1, m2, m3 = _half_moments(mu, np.sqrt(2.0 * kKk))
    Kk1 = k11 * _K1 + k12 * _K2
    Kk2 = k12 * _K1 + k22 * _K2
    sym = np.stack([2.0 * Kk1 * _K1, Kk1 * _K2 + _K1 * Kk2, 2.0 * Kk2 * _K2], 1)
    gain = 0.5 * (1.0 + e) * (_KK * m3[:, None, :]).sum(-1) * _DTHETA
    loss = 2.0 * (sym * m1[:, None, :]).sum(-1) * _DTHETA
    return gain - loss, (_KK * m2[:, None, :]).sum(-1) * _DTHETA


def _tensor(c):
    """(11, 12, 22) -> 2x2."""
    return np.array([[c[0], c[1]], [c[1], c[2]]])


def _production(K, L):
    """Free-flight production ``-(K L^T + L K^T)`` as (11, 12, 22), K and L 2x2."""
    P = -(K @ L.T + L @ K.T)
    return np.array([P[0, 0], P[0, 1], P[1, 1]])


# ---------------------------------------------------------------------------------------------
# The linearised equations
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class LinearisedShear:
    """The theory linearised about steady uniform shear: ``dx/dt = A(kx, ky) x``.

    ``A(kx, ky) = A0 + kx Ax + ky Ay + kx^2 Axx + kx ky Axy + ky^2 Ayy`` exactly (the equations
    have at most two derivatives). Build it with :func:`linearise`.

    Attributes
    ----------
    closure : str
        ``"second-moment"`` (the default: the equations of :func:`granshear.theory.full`, state
        ``(nu', u', v', K11', K12', K22')``) or ``"navier-stokes"`` (Enskog hydrodynamics, state
        ``(nu', u', v', T')``); see docs/theory.md.
    nu, e, g0 : float
        Area fraction, restitution and ``g0(nu)``.
    shear : float
        Shear rate of the base state: 1 for uniform shear, 0 for a fluid at rest.
    second_moment : numpy.ndarray, shape (3,)
        Base ``K`` as (K11, K12, K22), in ``(gamma d)^2`` (or in the units of ``T`` at rest);
        ``T I`` for the Navier-Stokes closure.
    conductivity : float
        ``kappa`` of the base state, :func:`conductivity_enskog_elastic`.
    coefficients : tuple of numpy.ndarray
        ``(A0, Ax, Ay, Axx, Axy, Ayy)``, each (n, n) and read-only (n = 6 or 4).
    """

    closure: str
    nu: float
    e: float
    g0: float
    shear: float
    second_moment: np.ndarray
    conductivity: float
    coefficients: tuple

    @property
    def temperature(self):
        """Base granular temperature ``(K11 + K22) / 2``."""
        return 0.5 * (self.second_moment[0] + self.second_moment[2])

    def matrix(self, kx, ky):
        """``A(kx, ky)``, (n, n) complex, for the wave vector ``(kx, ky)`` in units of 1/d,
        ``|k| lambda <= K_LAMBDA_LIMIT``."""
        kx, ky, _, _ = _wave_vector(self, kx, ky)
        A0, Ax, Ay, Axx, Axy, Ayy = self.coefficients
        return A0 + kx * Ax + ky * Ay + kx * kx * Axx + kx * ky * Axy + ky * ky * Ayy

    def rates(self, kx, ky):
        """Eigenvalues of ``A(kx, ky)``, largest real part first (the frozen-wave rates)."""
        s = np.linalg.eigvals(self.matrix(kx, ky))
        return s[np.argsort(-s.real)]

    def scale(self):
        """Diagonal scaling to the dimensionless amplitudes ``(nu'/nu, u'/sqrt(T), v'/sqrt(T),
        K'/T)``: the norm in which shearing-wave amplification is measured."""
        T = self.temperature
        n = len(self.coefficients[0])
        return np.array([1.0 / self.nu, T**-0.5, T**-0.5] + [1.0 / T] * (n - 3))


def _rhs_factory(nu, e, g, dg, K0, shear, kappa):
    """The linear right-hand side ``x -> dx/dt`` at one wave vector, from the base state."""
    E0 = shear * _E0
    L0 = shear * _L0
    K0t = _tensor(K0)
    cA = 2.0 * (1.0 + e) / np.pi  # aleph = cA nu^2 g0 S
    cT = (1.0 + e) / np.pi  # T^c = cT nu^2 g0 int kk M2
    G = nu * nu * g
    dG = 2.0 * nu * g + nu * nu * dg

    # Jacobians of S and int kk M2 in K and E by central differences (smooth integrands).
    h = 1e-6 * max(abs(K0).max(), 1e-300)
    rows_K = [K0 + s * h * np.eye(3)[j] for j in range(3) for s in (1, -1)]
    hE = 1e-6 * max(K0[0] + K0[2], 1e-300) ** 0.5
    rows_E = [E0 + s * hE * np.eye(3)[j] for j in range(3) for s in (1, -1)]
    K_in = np.array([K0] + rows_K + [K0] * 6)
    E_in = np.array([E0] + [E0] * 6 + rows_E)
    S, M2 = _collision_terms(K_in, E_in, e)
    S0, M20 = S[0], M2[0]
    S_K = np.stack([(S[1 + 2 * j] - S[2 + 2 * j]) / (2 * h) for j in range(3)], 1)
    M2_K = np.stack([(M2[1 + 2 * j] - M2[2 + 2 * j]) / (2 * h) for j in range(3)], 1)
    S_E = np.stack([(S[7 + 2 * j] - S[8 + 2 * j]) / (2 * hE) for j in range(3)], 1)
    M2_E = np.stack([(M2[7 + 2 * j] - M2[8 + 2 * j]) / (2 * hE) for j in range(3)], 1)

    def rhs(x, kx, ky):
        phi, u, v = x[0], x[1], x[2]
        k = x[3:6]
        Lp = 1j * np.array([[kx * u, ky * u], [kx * v, ky * v]])  # grad u', L_ij = d_j u_i
        Ep = np.array([Lp[0, 0], 0.5 * (Lp[0, 1] + Lp[1, 0]), Lp[1, 1]])
        # Stress P = nu K + T^c(nu, K, E), pressure-like; momentum nu Du/Dt = -div P.
        Pp = phi * (K0 + cT * dG * M20) + nu * k + cT * G * (M2_K @ k + M2_E @ Ep)
        du = -shear * v - 1j * (kx * Pp[0] + ky * Pp[1]) / nu
        dv = -1j * (kx * Pp[1] + ky * Pp[2]) / nu
        dphi = -1j * nu * (kx * u + ky * v)
        # Second moment: nu DK/Dt = -nu (K L^T + L K^T) + aleph(nu, K, E) - I div q.
        source = (
            phi * _production(K0t, L0)
            + nu * _production(_tensor(k), L0)
            + nu * _production(K0t, Lp)
            + cA * (dG * S0 * phi + G * (S_K @ k + S_E @ Ep))
        )
        heat = kappa * (kx * kx + ky * ky) * 0.5 * (k[0] + k[2])  # div q' = kappa k^2 T'
        source = source - heat * np.array([1.0, 0.0, 1.0])
        return np.concatenate([[dphi, du, dv], source / nu])

    return rhs


def _navier_stokes_factory(nu, e, g0f, T0, shear):
    """Linear right-hand side of Enskog hydrodynamics of disks (the Navier-Stokes closure).

    ``p = nu T (1 + (1+e) nu g0)``, bulk viscosity ``zeta = (1+e) nu^2 g0 sqrt(T / pi)``,
    shear viscosity :func:`~granshear.theory.viscosity_enskog_elastic`, conductivity
    :func:`conductivity_enskog_elastic`, dissipation
    ``(1 - e^2) nu^2 g0 [(4 / sqrt(pi)) T^(3/2) - (3/2) T div u]`` (docs/theory.md).
    """
    from .theory import viscosity_enskog_elastic

    def fields(n, T):
        g = float(g0f(n))
        return dict(
            p=n * T * (1.0 + (1.0 + e) * n * g),
            mu=float(viscosity_enskog_elastic(T, nu=n, g0=g)),
            gamma=(1.0 - e * e) * 4.0 / np.sqrt(np.pi) * n * n * g * T**1.5,
        )

    f0 = fields(nu, T0)
    hn, hT = 1e-6 * nu, 1e-6 * T0
    d_nu = {a: (fields(nu + hn, T0)[a] - fields(nu - hn, T0)[a]) / (2 * hn) for a in f0}
    d_T = {a: (fields(nu, T0 + hT)[a] - fields(nu, T0 - hT)[a]) / (2 * hT) for a in f0}
    g = float(g0f(nu))
    zeta = (1.0 + e) * nu * nu * g * np.sqrt(T0 / np.pi)
    kappa = float(conductivity_enskog_elastic(T0, nu=nu, g0=g))
    gamma_div = -1.5 * (1.0 - e * e) * nu * nu * g * T0  # d Gamma / d (div u)
    p0, mu0 = f0["p"], f0["mu"]

    def rhs(x, kx, ky):
        phi, u, v, theta = x
        div = 1j * (kx * u + ky * v)
        k2 = kx * kx + ky * ky
        pp = d_nu["p"] * phi + d_T["p"] * theta
        mup = d_nu["mu"] * phi + d_T["mu"] * theta
        du = -nu * shear * v - 1j * kx * pp + 1j * kx * zeta * div - mu0 * k2 * u
        du += 1j * ky * shear * mup
        dv = -1j * ky * pp + 1j * ky * zeta * div - mu0 * k2 * v + 1j * kx * shear * mup
        work = shear * shear * mup + 2j * shear * mu0 * (ky * u + kx * v) - p0 * div
        loss = d_nu["gamma"] * phi + d_T["gamma"] * theta + gamma_div * div
        dtheta = -kappa * k2 * theta + work - loss
        return np.array([-nu * div, du / nu, dv / nu, dtheta / nu])

    return rhs, kappa


def navier_stokes_temperature(*, nu, e, g0="henderson"):
    """Steady temperature of uniform shear in the Navier-Stokes closure, ``mu gamma^2 = Gamma``.

    ``T / (gamma d)^2 = sqrt(pi) f2 / (4 (1 - e^2) nu^2 g0)`` with
    ``mu = rho d sqrt(T) f2`` the Enskog viscosity. It tends to ``full(nu, e).temperature`` as
    ``e -> 1`` and exceeds it by a factor 2-5 at ``e = 0.2-0.5`` (docs/theory.md).
    """
    from .theory import viscosity_enskog_elastic

    nu, e, g = _parameters(nu, e, g0)
    f2 = viscosity_enskog_elastic(1.0, nu=nu, g0=g)
    return float_or_read_only(np.sqrt(np.pi) * f2 / (4.0 * (1.0 - e * e) * nu * nu * g))


def _assemble(rhs, n=6):
    """The six coefficient matrices of ``A(kx, ky)`` from the right-hand side at six wave
    vectors (``A`` is exactly quadratic in ``k``)."""

    def A(kx, ky):
        return np.stack([rhs(col, kx, ky) for col in np.eye(n, dtype=complex)], 1)

    A0 = A(0.0, 0.0)
    Apx, Amx, Apy, Amy = A(1.0, 0.0), A(-1.0, 0.0), A(0.0, 1.0), A(0.0, -1.0)
    Ax, Axx = 0.5 * (Apx - Amx), 0.5 * (Apx + Amx) - A0
    Ay, Ayy = 0.5 * (Apy - Amy), 0.5 * (Apy + Amy) - A0
    Axy = A(1.0, 1.0) - A0 - Ax - Ay - Axx - Ayy
    out = []
    for M in (A0, Ax, Ay, Axx, Axy, Ayy):
        M = np.array(M)
        M.flags.writeable = False
        out.append(M)
    return tuple(out)


def _g0_callable(g0):
    return G0_FUNCTIONS[g0] if isinstance(g0, str) else g0


def linearise(*, nu, e, g0="henderson", closure="second-moment", at_rest_temperature=None):
    """The theory linearised about a homogeneous state: uniform shear, or elastic disks at rest.

    By default the base state is steady uniform shear: ``K = full(nu=nu, e=e).second_moment``
    for the second-moment closure, ``T = navier_stokes_temperature(nu=nu, e=e)`` for the
    Navier-Stokes one (``0 <= e < 1``). With ``at_rest_temperature=T`` it is instead a fluid at
    rest with ``K = T I`` and no shear, which is steady only for elastic disks (``e = 1``,
    allowed here and only here): the limit in which both closures are Enskog hydrodynamics.

    Parameters
    ----------
    nu : float
        Area fraction, ``1e-3 <= nu < 0.9`` in shear (``0 < nu < 0.9`` at rest).
    e : float
        Coefficient of restitution, ``0 <= e < 1`` (``e = 1`` with ``at_rest_temperature``).
    g0 : str or callable, optional
        Radial distribution function at contact, as in :mod:`granshear.theory`.
    closure : str, optional
        ``"second-moment"`` (consistent with :func:`granshear.theory.full`, the default) or
        ``"navier-stokes"`` (Enskog hydrodynamics, for comparison); see docs/theory.md.
    at_rest_temperature : float, optional
        ``T`` of the fluid at rest, ``1e-100 <= T <= 1e100``; ``None`` (the default) for
        uniform shear.

    Returns
    -------
    LinearisedShear

    Raises
    ------
    ParameterError
        If a parameter is out of range.
    """
    if closure not in CLOSURES:
        raise ParameterError(f"closure = {closure!r} is unknown: use one of {list(CLOSURES)}")
    if at_rest_temperature is None:
        # Below nu = 1e-3 the slow layering rates, O(nu) in units of the mean free path, are lost
        # in the rounding of the fast ones; full itself overflows below nu ~ 1e-150.
        _checked("nu", nu, _Rule(NU_MIN, 0.9, False, f"{NU_MIN} <= nu < 0.9"))
        base = full(nu=nu, e=e, g0=g0)
        if np.ndim(base.nu) != 0:
            raise ParameterError("nu and e must be scalars here")
        K0 = np.array(
            [base.second_moment[0, 0], base.second_moment[0, 1], base.second_moment[1, 1]]
        )
        nu_f, e_f, g = base.nu, base.e, base.g0
        if closure == "navier-stokes":
            T_ns = navier_stokes_temperature(nu=nu_f, e=e_f, g0=g0)
            K0 = np.array([T_ns, 0.0, T_ns])
        shear = 1.0
    else:
        # T sets the unit of time at rest: beyond these its powers in the closures (T^(3/2),
        # 1 / T in the scaled amplitudes) and the rates (~ sqrt(T)) over- or underflow.
        T = real_option("at_rest_temperature", at_rest_temperature, *AT_REST_TEMPERATURE_RANGE,
                        why=" (K = T I, in the unit of the rates squared)")
        e_f = real_option("e", e, 1.0, 1.0, why=" (e = 1 at rest: only elastic disks are steady "
                          "without shear)")
        nu_a, _, g_a = _parameters(nu, 0.5, g0)  # validates nu and g0 (e checked above)
        if nu_a.ndim != 0:
            raise ParameterError("nu must be a scalar here")
        nu_f, g = float(nu_a), float(g_a)
        K0 = np.array([T, 0.0, T])
        shear = 0.0
    g0f = _g0_callable(g0)
    K0.flags.writeable = False
    if closure == "navier-stokes":
        rhs, kappa = _navier_stokes_factory(nu_f, e_f, g0f, float(K0[0]), shear)
        coefficients = _assemble(rhs, 4)
    else:
        hn = 1e-6 * nu_f
        dg = float((g0f(nu_f + hn) - g0f(nu_f - hn)) / (2.0 * hn))
        kappa = float(conductivity_enskog_elastic(0.5 * (K0[0] + K0[2]), nu=nu_f, g0=g))
        coefficients = _assemble(_rhs_factory(nu_f, e_f, g, dg, K0, shear, kappa))
    return LinearisedShear(
        closure=closure,
        nu=nu_f,
        e=e_f,
        g0=g,
        shear=shear,
        second_moment=K0,
        conductivity=kappa,
        coefficients=coefficients,
    )


# ---------------------------------------------------------------------------------------------
# Modes of the cell: layering modes and shearing waves
# ---------------------------------------------------------------------------------------------


def mean_free_path(nu, g0):
    """Mean free path of hard disks, ``lambda / d = pi / (8 sqrt(2) nu g0)``.

    ``lambda = <|C|> / omega`` with the Maxwellian ``<|C|> = sqrt(pi T / 2)`` and the
    collision frequency ``omega = 2 g0 n d sqrt(pi T)`` per disk (``n = 4 nu / (pi d^2)``).
    """
    nu = _checked("nu", nu, _Rule(0.0, 1.0, True, "0 < nu < 1"))
    g0 = _checked("g0", g0, _G0_RULE)
    return np.pi / (8.0 * np.sqrt(2.0) * nu * g0)


def _check_linearised(lin):
    if not isinstance(lin, LinearisedShear):
        raise ParameterError(f"lin = {lin!r} must be a LinearisedShear (from linearise)")


def _wave_range(lin):
    """The largest ``|k|`` (1/d) of a wave of ``lin``, ``K_LAMBDA_LIMIT / lambda``, and the
    reason, for a message."""
    lam = float(mean_free_path(lin.nu, lin.g0))
    why = (f"|k| lambda <= {K_LAMBDA_LIMIT:g} with lambda = {lam:.4g} d, the mean free path: "
           "beyond, the linearised theory means nothing and its rates, ~ k^2, overflow")
    return K_LAMBDA_LIMIT / lam, why


def _wave_vector(lin, kx, ky, ky_name="ky"):
    """``(kx, ky)`` as floats, each finite and ``|k| <= K_LAMBDA_LIMIT / lambda``, with
    ``room``, the largest ``|ky|`` at this kx, and the reason, for a message; else a
    ParameterError naming the one beyond it."""
    k_lim, why = _wave_range(lin)
    kx = real_option("kx", kx, -k_lim, k_lim, why=f" (in 1/d: {why})")
    room = math.sqrt((k_lim - abs(kx)) * (k_lim + abs(kx)))
    ky = real_option(ky_name, ky, -room, room, why=f" (in 1/d at kx = {kx!r}: {why})")
    return kx, ky, room, why


def _expm(M):
    """``exp(M) = exp(c) E`` for a stack of small matrices (n, m, m), as ``(E, c)`` with ``E``
    of order 1 (so that neither a fast decay nor a fast growth under- or overflows): scaling
    and squaring of a degree-12 Taylor polynomial (relative error below 1e-14 once
    ``|M| / 2^s <= 1/2``), ``E`` rescaled after each squaring."""
    norm = np.abs(M).sum(-2).max(-1)  # 1-norm of each matrix
    s = np.maximum(0, np.ceil(np.log2(np.maximum(norm, 1e-300) / 0.5))).astype(int)
    X = M / (2.0**s)[:, None, None]
    eye = np.broadcast_to(np.eye(M.shape[-1], dtype=M.dtype), M.shape)
    E = eye.copy()
    term = eye.copy()
    for j in range(1, 13):
        term = term @ X / j
        E = E + term
    log_size = np.zeros(len(M))
    for level in range(s.max()):
        square = s > level
        E2 = E[square] @ E[square]
        size = np.abs(E2).max((-2, -1))
        E[square] = E2 / size[:, None, None]
        log_size[square] = 2.0 * log_size[square] + np.log(size)
    return E, log_size


def _propagator(lin, kx, ky0, strain, steps):
    """Propagator of ``dx/dt = A(kx, ky0 - t kx) x`` over ``0 <= t <= strain`` (gamma = 1), in
    the scaled amplitudes of :meth:`LinearisedShear.scale` (which keep the matrices balanced
    however hot the base state), as ``exp(log_scale) P`` with ``P`` of order 1.

    Exponential midpoint rule (second-order Magnus): ``steps`` factors
    ``exp(h A(t_j + h/2))``, exact for a layering mode (``kx = 0``).
    """
    h = strain / steps
    ky = ky0 - (np.arange(steps) + 0.5) * h * kx
    D = lin.scale()
    A0, Ax, Ay, Axx, Axy, Ayy = (D[:, None] * M / D[None, :] for M in lin.coefficients)
    A = (A0 + kx * Ax + kx * kx * Axx)[None] + ky[:, None, None] * (Ay + kx * Axy)[None]
    A = A + (ky * ky)[:, None, None] * Ayy[None]
    factors, log_sizes = _expm(h * A)
    P = np.eye(len(A0), dtype=complex)
    log_scale = float(log_sizes.sum())
    for F in factors:
        P = F @ P
        size = np.abs(P).max()
        P /= size
        log_scale += np.log(size)
    return P, log_scale


def _log_growth(P, log_scale):
    """``ln`` of the largest singular value of ``exp(log_scale) P`` (scaled amplitudes)."""
    s_max = np.linalg.svd(P, compute_uv=False)[0]
    return float(np.log(s_max) + log_scale)


def shearing_wave_growth(lin, kx, ky0, *, strain=1.0, steps=64):
    """Growth of a shearing wave over ``strain``, per unit strain.

    The wave starts at ``(kx, ky0)`` and is advected by the mean shear,
    ``ky(t) = ky0 - gamma t kx``, as a Fourier mode of the Lees-Edwards cell is. Returns
    ``ln(s_max) / strain`` with ``s_max`` the largest singular value of the propagator in the
    dimensionless amplitudes of :meth:`LinearisedShear.scale` (the optimal initial perturbation).

    Parameters
    ----------
    lin : LinearisedShear
    kx, ky0 : float
        Wave vector at the start, in 1/d, ``|k| lambda <= K_LAMBDA_LIMIT``.
    strain : float, optional
        ``gamma t`` over which the wave is followed, in ``STRAIN_RANGE`` and short enough that
        ``ky(t)`` stays in ``|k| lambda <= K_LAMBDA_LIMIT``; 1 is one period of the cell's
        offset.
    steps : int, optional
        Steps of the exponential midpoint rule (error O(steps^-2)), ``1 <= steps <= STEPS_MAX``.

    Returns
    -------
    float
    """
    _check_linearised(lin)
    kx, ky0, room, why = _wave_vector(lin, kx, ky0, "ky0")
    strain_lo, strain_hi = STRAIN_RANGE
    why_strain = " (gamma t)"
    if kx != 0.0:
        # ky(t) = ky0 - t kx must stay inside |ky| <= room too.
        leaves = (math.copysign(1.0, kx) * ky0 + room) / abs(kx)
        if leaves < strain_hi:
            strain_hi = leaves
            why_strain = (f" (gamma t: beyond it ky = ky0 - strain kx leaves the range "
                          f"|ky| <= {room:.6g} at kx = {kx!r}, {why})")
    strain = real_option("strain", strain, strain_lo, strain_hi, why=why_strain)
    steps = int_option("steps", steps, 1, STEPS_MAX)
    return _log_growth(*_propagator(lin, kx, ky0, strain, steps)) / strain


def shearing_wave_history(lin, kx, *, k_max, steps=64):
    """Net growth of a shearing wave over its passage through ``|k| <= k_max``.

    The wave enters at ``ky = +sqrt(k_max^2 - kx^2)`` (leading), is swung through ``ky = 0`` by
    the shear and leaves at ``ky = -sqrt(k_max^2 - kx^2)`` (trailing), over the strain
    ``W = 2 sqrt(k_max^2 - kx^2) / kx``. Outside ``|k| <= k_max`` it decays (see
    docs/theory.md), so this is the whole growth the wave can have inside the closure's range.

    Parameters
    ----------
    lin : LinearisedShear
    kx : float
        ``kx > 0`` of the wave, in 1/d.
    k_max : float
        Largest ``|k|`` followed, in 1/d, ``k_max lambda <= K_LAMBDA_LIMIT``.
    steps : int, optional
        Steps per unit strain.

    Returns
    -------
    (float, float)
        ``ln(s_max)`` of the optimal perturbation (as in :func:`shearing_wave_growth`) and the
        strain ``W``; ``(nan, 0)`` if ``kx >= k_max``.
    """
    _check_linearised(lin)
    k_lim, why = _wave_range(lin)
    kx = real_option("kx", kx, 0.0, lo_open=True, why=" (in 1/d)")
    k_max = real_option("k_max", k_max, 0.0, k_lim, lo_open=True, why=f" (in 1/d: {why})")
    steps = int_option("steps", steps, 1, STEPS_MAX)
    if kx >= k_max:
        return float("nan"), 0.0
    ky0 = math.sqrt((k_max - kx) * (k_max + kx))
    W = 2.0 * ky0 / kx
    if not steps * W <= STEPS_MAX:
        raise ParameterError(f"kx = {kx!r} is out of range: the passage through |k| <= k_max = "
                             f"{k_max!r} takes a strain of {W:.4g}, at {steps} steps each more "
                             f"than STEPS_MAX = {STEPS_MAX} steps (take a larger kx or fewer "
                             "steps)")
    P, log_scale = _propagator(lin, kx, ky0, W, max(4, math.ceil(steps * W)))
    return _log_growth(P, log_scale), float(W)


# ---------------------------------------------------------------------------------------------
# Critical size of the cell
# ---------------------------------------------------------------------------------------------

#: Wave numbers ``k lambda`` above this are outside the hydrodynamic range of the closure.
K_LAMBDA_MAX = 0.5
#: The largest ``|k| lambda`` at which the linearised theory is evaluated: far outside the
#: hydrodynamic range, far enough to see its short-wave artefact (CriticalSize.short_wave_edge).
#: Beyond it the theory means nothing, and its rates (~ k^2) overflow long before k does.
K_LAMBDA_LIMIT = 30 * K_LAMBDA_MAX
#: The strains a shearing wave is followed over: below, ln(s_max) (known to rounding) over the
#: strain is noise; above, a million periods of the offset, more than any run.
STRAIN_RANGE = (1e-6, 1e6)
#: The temperatures of a fluid at rest that :func:`linearise` takes.
AT_REST_TEMPERATURE_RANGE = (1e-100, 1e100)
#: The largest counts :func:`stability` takes: layering modes ``n_max``, shearing waves
#: ``shearing_n`` and ``shearing_m``, and integration steps (per unit strain).
N_MAX = 100_000
SHEARING_MAX = 1000
STEPS_MAX = 100_000


@dataclass(frozen=True)
class CriticalSize:
    """Where the theory's uniform shear first has a growing layering mode in the cell.

    Attributes
    ----------
    nu, e : float
        Area fraction and restitution.
    L_c : float
        Critical cell size ``L_c / d = 2 pi / k_c``: the cell's longest layering mode
        ``k = 2 pi / L`` grows for ``L > L_c``; ``inf`` when the long layering waves are stable.
    k_c : float
        Upper edge of the long-wave unstable band, in 1/d (0 when there is none).
    mean_free_path : float
        ``lambda / d`` (:func:`mean_free_path`).
    conduction_length : float
        ``lambda / sqrt(1 - e^2)``, in d.
    long_wave_coefficient : float
        ``s / (k lambda)^2`` of the least stable layering mode at ``k ell = 1e-4``, the
        long-wave limit: its sign decides whether a band of growing layering waves exists.
    short_wave_edge : float
        Smallest ``k lambda`` (up to ``K_LAMBDA_LIMIT``) of a growing layering mode above the
        long-wave band: the short-wave artefact of docs/theory.md; ``nan`` if none.
    verdict : str
        One sentence: what the theory predicts.
    """

    nu: float
    e: float
    L_c: float
    k_c: float
    mean_free_path: float
    conduction_length: float
    long_wave_coefficient: float
    short_wave_edge: float
    verdict: str


def _layering_rate(lin, ky):
    """Largest real part of the eigenvalues of ``A(0, ky)``, for each ``ky`` (array in, out)."""
    ky = np.asarray(ky, dtype=float)
    A0, _, Ay, _, _, Ayy = lin.coefficients
    A = A0 + ky[..., None, None] * Ay + (ky * ky)[..., None, None] * Ayy
    return np.linalg.eigvals(A).real.max(-1)


def _critical(lin, lam, ell):
    """``(k_c, long-wave coefficient, short-wave edge)`` from the layering rates of ``lin``.

    The rates are sampled from ``k ell = 1e-4`` (``ell`` the conduction length, the scale of the
    band) to ``k lambda = K_LAMBDA_LIMIT``; ``k_c`` is refined by Brent's method.
    """
    k = np.geomspace(1e-4 / ell, K_LAMBDA_LIMIT / lam, 321)
    r = _layering_rate(lin, k)
    coefficient = r[0] / (k[0] * lam) ** 2
    k_c = 0.0
    band_end = 0
    if r[0] > 0:
        neg = np.flatnonzero(r <= 0)
        band_end = neg[0] if len(neg) else len(k)
        if band_end == len(k):
            k_c = np.inf
        else:
            a, b = k[band_end - 1], k[band_end]
            k_c = brentq(lambda x: float(_layering_rate(lin, x)), a, b, xtol=1e-10 * b)
    later = np.flatnonzero(r[band_end:] > 0)
    short = float(k[band_end + later[0]] * lam) if len(later) else float("nan")
    return k_c, coefficient, short


def critical_size(*, nu, e, g0="henderson", closure="second-moment"):
    """Critical cell size ``L_c / d`` above which a layering mode of uniform shear grows.

    Layering modes have their wave vector across the flow, ``k = (0, 2 pi n / L)``; their rates
    are the eigenvalues of :meth:`LinearisedShear.matrix`. ``L_c = 2 pi / k_c`` with ``k_c``
    the upper edge of the unstable band that starts at ``k -> 0``. When the long layering waves
    are stable the theory predicts no critical size (``L_c = inf``). Shearing waves do not
    enter ``L_c``: see :func:`stability` and docs/theory.md.

    Parameters
    ----------
    nu : float
        Area fraction, ``1e-3 <= nu < 0.9``.
    e : float
        Coefficient of restitution, ``0 <= e < 1``.
    g0 : str or callable, optional
        Radial distribution function at contact, as in :mod:`granshear.theory`.
    closure : str, optional
        ``"second-moment"`` (the default) or ``"navier-stokes"``, as in :func:`linearise`.

    Returns
    -------
    CriticalSize

    Raises
    ------
    ParameterError
        If ``nu``, ``e`` or ``g0`` is out of range.
    """
    return _critical_size(linearise(nu=nu, e=e, g0=g0, closure=closure))


def _critical_size(lin):
    """:class:`CriticalSize` of a linearised uniform shear."""
    lam = float(mean_free_path(lin.nu, lin.g0))
    ell = lam / np.sqrt(1.0 - lin.e**2)
    k_c, coefficient, short = _critical(lin, lam, ell)
    if k_c > 0:
        L_c = 2.0 * np.pi / k_c
        verdict = (
            f"long layering waves grow: uniform shear is linearly unstable in cells with "
            f"L/d > {L_c:.4g} ({L_c / ell:.4g} conduction lengths)"
        )
    else:
        L_c = np.inf
        verdict = (
            "long layering waves decay: the theory predicts no critical size (uniform shear is "
            "linearly stable to layering modes in every cell)"
        )
    if np.isfinite(short):
        verdict += (
            f"; a short-wave overstability from k lambda = {short:.3g}, outside the closure's "
            "hydrodynamic range, is not counted"
        )
    return CriticalSize(
        nu=lin.nu,
        e=lin.e,
        L_c=float(L_c),
        k_c=float(k_c),
        mean_free_path=lam,
        conduction_length=float(ell),
        long_wave_coefficient=float(coefficient),
        short_wave_edge=short,
        verdict=verdict,
    )


# ---------------------------------------------------------------------------------------------
# The cell's modes
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class StabilityResult:
    """Growth rates of the modes of a Lees-Edwards cell of side ``L`` in uniform shear.

    Rates are per unit strain (units of gamma). Arrays are read-only.

    Attributes
    ----------
    nu, e, L : float
        Area fraction, restitution and cell side ``L / d``.
    base : TheoryResult
        :func:`granshear.theory.full` at ``nu, e``: the state linearised about for the
        second-moment closure; the Navier-Stokes closure has its own
        (``linearised.temperature``, :func:`navier_stokes_temperature`).
    linearised : LinearisedShear
    layering_n : numpy.ndarray of int
        ``n`` of the layering modes ``k = (0, 2 pi n / L)``.
    layering_rate : numpy.ndarray
        Largest real part of the eigenvalues for each ``n`` (exponential growth when > 0).
    layering_hydrodynamic : numpy.ndarray of bool
        ``k lambda <= K_LAMBDA_MAX``: inside the closure's range.
    shearing_n, shearing_m : numpy.ndarray of int
        Labels of the shearing waves, ``k = 2 pi (n, m) / L`` at the start of a period.
    shearing_rate : numpy.ndarray, shape (len(shearing_n), len(shearing_m))
        Growth per unit strain over one period of the offset (strain 1), from
        ``(n, m)`` to ``(n, m - n)`` (:func:`shearing_wave_growth`); ``nan`` for a wave outside
        the hydrodynamic range, which is not followed.
    shearing_hydrodynamic : numpy.ndarray of bool, same shape
        The wave stays within ``k lambda <= K_LAMBDA_MAX`` over the period.
    critical : CriticalSize
    """

    nu: float
    e: float
    L: float
    base: TheoryResult
    linearised: LinearisedShear
    layering_n: np.ndarray
    layering_rate: np.ndarray
    layering_hydrodynamic: np.ndarray
    shearing_n: np.ndarray
    shearing_m: np.ndarray
    shearing_rate: np.ndarray
    shearing_hydrodynamic: np.ndarray
    critical: CriticalSize

    @property
    def growing(self):
        """Whether a layering mode of the cell grows inside the hydrodynamic range."""
        rates = self.layering_rate[self.layering_hydrodynamic]
        return bool(rates.size and rates.max() > 0)

    @property
    def growth_rate(self):
        """Largest layering rate inside the hydrodynamic range (``-inf`` if no mode is)."""
        rates = self.layering_rate[self.layering_hydrodynamic]
        return float(rates.max()) if rates.size else -np.inf


def stability(
    *,
    nu,
    e,
    L,
    g0="henderson",
    closure="second-moment",
    n_max=None,
    shearing_n=2,
    shearing_m=3,
    steps=64,
):
    """Linear stability of the uniform shear of the theory in a Lees-Edwards cell of side L.

    Parameters
    ----------
    nu : float
        Area fraction, ``1e-3 <= nu < 0.9``.
    e : float
        Coefficient of restitution, ``0 <= e < 1``.
    L : float
        Cell side ``L / d``, ``L >= 1``.
    g0 : str or callable, optional
        Radial distribution function at contact, as in :mod:`granshear.theory`.
    closure : str, optional
        ``"second-moment"`` (the default, consistent with :func:`granshear.theory.full`) or
        ``"navier-stokes"`` (Enskog hydrodynamics), as in :func:`linearise`.
    n_max : int, optional
        Largest layering ``n``, ``1 <= n_max <= N_MAX``; by default every mode with
        ``k lambda <= K_LAMBDA_MAX`` (at least 1).
    shearing_n, shearing_m : int, optional
        Shearing waves ``n = 1..shearing_n`` and ``m = -shearing_m..shearing_m``, each
        ``0 <= ... <= SHEARING_MAX``.
    steps : int, optional
        Steps per unit strain of the shearing-wave integration (``4 <= steps <= STEPS_MAX``).

    Returns
    -------
    StabilityResult

    Raises
    ------
    ParameterError
        If a parameter is out of range; the message names it and the range.
    """
    L = real_option("L", L, 1.0, why=" (the cell side L/d)")
    shearing_n = int_option("shearing_n", shearing_n, 0, SHEARING_MAX)
    shearing_m = int_option("shearing_m", shearing_m, 0, SHEARING_MAX)
    steps = int_option("steps", steps, 4, STEPS_MAX, why=" per unit strain")
    if n_max is not None:
        n_max = int_option("n_max", n_max, 1, N_MAX)
    lin = linearise(nu=nu, e=e, g0=g0, closure=closure)
    lam = float(mean_free_path(lin.nu, lin.g0))
    k1 = 2.0 * np.pi / L
    if n_max is None:
        modes = K_LAMBDA_MAX / (k1 * lam)
        if not modes < N_MAX + 1:
            raise ParameterError(f"n_max: the default for L = {L} is every hydrodynamic layering "
                                 f"mode, {modes:.4g} of them, above {N_MAX}: give n_max, "
                                 f"1 <= n_max <= {N_MAX}")
        n_max = max(1, int(modes))
    n = np.arange(1, n_max + 1)
    layering = _layering_rate(lin, k1 * n)
    sn = np.arange(1, shearing_n + 1)
    sm = np.arange(-shearing_m, shearing_m + 1)
    rate = np.empty((len(sn), len(sm)))
    hydro = np.empty((len(sn), len(sm)), dtype=bool)
    for a, i in enumerate(sn):
        for b, j in enumerate(sm):
            k_top = k1 * np.hypot(i, max(abs(j), abs(j - i)))
            hydro[a, b] = k_top * lam <= K_LAMBDA_MAX
            # Outside the closure's range the wave is not followed (its rates can overflow).
            rate[a, b] = (
                shearing_wave_growth(lin, k1 * i, k1 * j, steps=steps) if hydro[a, b] else np.nan
            )
    crit = _critical_size(lin)
    return StabilityResult(
        nu=lin.nu,
        e=lin.e,
        L=L,
        base=full(nu=lin.nu, e=lin.e, g0=g0),
        linearised=lin,
        layering_n=read_only(n, dtype=None),
        layering_rate=read_only(layering, dtype=None),
        layering_hydrodynamic=read_only(n * k1 * lam <= K_LAMBDA_MAX, dtype=None),
        shearing_n=read_only(sn, dtype=None),
        shearing_m=read_only(sm, dtype=None),
        shearing_rate=read_only(rate, dtype=None),
        shearing_hydrodynamic=read_only(hydro, dtype=None),
        critical=crit,
    )
