"""Tests of granshear.stability: the linear stability of the theory's uniform shear.

The base state against granshear.theory.full, the long-wave layering rate against the
rheology of full, elastic disks at rest against Enskog hydrodynamics, convergence of the
shearing-wave integration, the conduction length as the scale of the unstable band, and the
parameter checks.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import granshear as gs
from granshear import stability, theory

CASES = [(0.1, 0.2), (0.1, 0.9), (0.3, 0.5), (0.5, 0.9), (0.7, 0.2)]


def _components(K):
    return np.array([K[0, 0], K[0, 1], K[1, 1]])


# --- The base state -------------------------------------------------------------------------


@pytest.mark.parametrize(("nu", "e"), CASES)
def test_base_state_is_the_steady_shear_of_full(nu, e):
    lin = stability.linearise(nu=nu, e=e)
    base = theory.full(nu=nu, e=e)
    K = _components(base.second_moment)
    np.testing.assert_array_equal(lin.second_moment, K)
    # The local collision terms used by the linearisation agree with full's own integrals...
    S, M2 = stability._collision_terms(K[None], stability._E0[None], e)
    own = theory._integrals(K[None], np.array([e]), shifted=True)
    np.testing.assert_allclose(S[0], (own.gain - own.loss)[0], rtol=0, atol=1e-13 * K.max())
    np.testing.assert_allclose(M2[0], own.stress[0], rtol=1e-13)
    # ...so K is steady for them: production + aleph / nu = 0, relative to its terms.
    production = stability._production(stability._tensor(K), stability._L0)
    aleph = 2 * (1 + e) / np.pi * nu * base.g0 * S[0]
    assert np.abs(production + aleph).max() < 1e-10 * np.abs(production).max()
    # The collisional stress of the linearisation is full's.
    collisional = (1 + e) / np.pi * nu**2 * base.g0 * M2[0]
    np.testing.assert_allclose(collisional, _components(base.collisional), rtol=1e-13)


@pytest.mark.parametrize(("nu", "e"), CASES)
def test_homogeneous_perturbations_conserve_mass_and_momentum_and_relax(nu, e):
    # At k = 0: three zero rates (mass, two momenta); the second moment relaxes back to full.
    s = np.linalg.eigvals(stability.linearise(nu=nu, e=e).coefficients[0])
    s = s[np.argsort(-s.real)]
    assert np.abs(s[:3]).max() < 1e-10 * np.abs(s).max()
    assert s[3].real < -1e-3


def _rheological_long_wave(nu, e, h=1e-5):
    """s / k^2 of the slowest layering mode as k -> 0, from full alone: with the normal stress
    T22 uniform and the local state the steady shear at the local nu and shear rate,
    s / k^2 = 2 T22^2 mu' / (nu T22' + 2 T22), mu = -T12 / T22, ' = d/dnu at gamma = 1."""
    r0, rp, rm = (theory.full(nu=x, e=e) for x in (nu, nu + h, nu - h))
    mu = [r.shear_stress / r.T22 for r in (rp, rm)]
    dmu = (mu[0] - mu[1]) / (2 * h)
    dT22 = (rp.T22 - rm.T22) / (2 * h)
    return 2 * r0.T22**2 * dmu / (nu * dT22 + 2 * r0.T22)


@pytest.mark.parametrize(("nu", "e"), [*CASES, (0.5, 0.5), (0.7, 0.9)])
def test_long_layering_waves_follow_the_rheology_of_full(nu, e):
    lin = stability.linearise(nu=nu, e=e)
    k = 1e-4
    rate = lin.rates(0.0, k)[0].real / k**2
    assert rate == pytest.approx(_rheological_long_wave(nu, e), rel=2e-3)


def _navier_stokes_rheology(nu, e):
    """(T22, -T12) of steady shear in the Navier-Stokes closure: p and mu gamma, gamma = 1."""
    g = float(theory.g0_henderson(nu))
    T = stability.navier_stokes_temperature(nu=nu, e=e)
    return nu * T * (1 + (1 + e) * nu * g), float(theory.viscosity_enskog_elastic(T, nu=nu, g0=g))


@pytest.mark.parametrize(("nu", "e"), [(0.1, 0.2), (0.1, 0.5), (0.3, 0.2), (0.5, 0.9)])
def test_long_layering_waves_follow_the_navier_stokes_rheology(nu, e):
    # The same long-wave law, with the Navier-Stokes closure's own steady stresses.
    h = 1e-5
    (p0, _), (pp, tp), (pm, tm) = (_navier_stokes_rheology(x, e) for x in (nu, nu + h, nu - h))
    dmu = (tp / pp - tm / pm) / (2 * h)
    expected = 2 * p0**2 * dmu / (nu * (pp - pm) / (2 * h) + 2 * p0)
    lin = stability.linearise(nu=nu, e=e, closure="navier-stokes")
    k = 1e-4
    assert lin.rates(0.0, k)[0].real / k**2 == pytest.approx(expected, rel=1e-4)


@pytest.mark.parametrize("nu", [0.1, 0.3, 0.5])
def test_navier_stokes_base_state_and_its_difference_from_full(nu):
    # Its own balance mu gamma^2 = Gamma holds exactly...
    g = float(theory.g0_henderson(nu))
    for e in (0.2, 0.9):
        T = stability.navier_stokes_temperature(nu=nu, e=e)
        mu = float(theory.viscosity_enskog_elastic(T, nu=nu, g0=g))
        dissipation = (1 - e**2) * 4 / math.sqrt(math.pi) * nu**2 * g * T**1.5
        assert mu == pytest.approx(dissipation, rel=1e-12)
    # ...it tends to full's temperature as e -> 1, at first order in 1 - e...
    for e in (0.99, 0.999, 0.9999):
        T_ns = stability.navier_stokes_temperature(nu=nu, e=e)
        ratio = T_ns / theory.full(nu=nu, e=e).temperature
        assert 0.5 * (1 - e) < ratio - 1 < 2.5 * (1 - e)
    # ...and is more than twice it at e = 0.5, where the second-moment closure is the one to use.
    T_ns = stability.navier_stokes_temperature(nu=nu, e=0.5)
    assert T_ns > 2 * theory.full(nu=nu, e=0.5).temperature


@pytest.mark.parametrize("nu", [0.5, 0.7])
def test_the_two_closures_agree_for_nearly_elastic_disks(nu):
    for e, tol in ((0.99, 0.03), (0.999, 3e-3)):
        a = stability.critical_size(nu=nu, e=e)
        b = stability.critical_size(nu=nu, e=e, closure="navier-stokes")
        assert b.L_c == pytest.approx(a.L_c, rel=tol)


# --- Elastic disks at rest ------------------------------------------------------------------


def _enskog_modes(nu, T, k):
    """Rates of Enskog hydrodynamics of elastic disks: shear, heat, sound (speed, damping)."""
    g = float(theory.g0_henderson(nu))
    h = 1e-6

    def p(n):
        return n * T * (1 + 2 * n * theory.g0_henderson(n))

    p_nu = (p(nu + h) - p(nu - h)) / (2 * h)
    p_T = p(nu) / T
    c2 = p_nu + T * p_T**2 / nu**2
    cp = 1 + T * p_T**2 / (nu**2 * p_nu)
    mu = float(theory.viscosity_enskog_elastic(T, nu=nu, g0=g))
    kappa = float(stability.conductivity_enskog_elastic(T, nu=nu, g0=g))
    zeta = 2 * nu**2 * g * math.sqrt(T / math.pi)  # bulk viscosity of the shifted collisions
    damping = 0.5 * k**2 * ((zeta + mu) / nu + kappa / nu * (1 - 1 / cp))
    return -mu * k**2 / nu, -kappa * k**2 / (nu * cp), math.sqrt(c2) * k, -damping


@pytest.mark.parametrize("closure", stability.CLOSURES)
@pytest.mark.parametrize("nu", [0.05, 0.3, 0.6])
def test_elastic_disks_at_rest_are_enskog_hydrodynamics(nu, closure):
    T, k = 2.0, 1e-3
    lin = stability.linearise(nu=nu, e=1.0, at_rest_temperature=T, closure=closure)
    s = lin.rates(k, 0.0)
    shear, heat, speed, damping = _enskog_modes(nu, T, k)
    real = s[np.abs(s.imag) < 1e-12 * abs(s).max()].real
    for expected in (shear, heat):
        assert np.min(np.abs(real - expected)) < 2e-3 * abs(expected)
    sound = s[s.imag > 0.5 * speed]
    assert len(sound) == 1
    assert sound[0].imag == pytest.approx(speed, rel=1e-4)
    assert sound[0].real == pytest.approx(damping, rel=2e-3)
    # The direction of k does not matter at rest.
    turned = lin.rates(0.0, k)
    np.testing.assert_allclose(np.sort(turned.real), np.sort(s.real), rtol=1e-9)
    np.testing.assert_allclose(np.sort(abs(turned.imag)), np.sort(abs(s.imag)), atol=1e-12)


@pytest.mark.parametrize("closure", stability.CLOSURES)
@pytest.mark.parametrize("nu", [0.05, 0.3, 0.6])
def test_elastic_disks_at_rest_have_neutral_modes_and_no_growth(nu, closure):
    lin = stability.linearise(nu=nu, e=1.0, at_rest_temperature=1.0, closure=closure)
    n = len(lin.coefficients[0])
    lam = float(stability.mean_free_path(nu, lin.g0))
    scale = np.abs(np.linalg.eigvals(lin.coefficients[0])).max()
    for kl in np.geomspace(1e-3, 10.0, 30):
        s = lin.rates(kl / lam, 0.0)
        assert s[0].real < 1e-12 * scale
    # Four hydrodynamic modes become neutral as k -> 0 (|s| ~ k); the two anisotropies of K
    # of the second-moment closure relax at a finite rate.
    for k in (1e-3 / lam, 1e-5 / lam):
        s = lin.rates(k, 0.0)
        assert np.abs(s[:4]).max() < 10 * k * math.sqrt(1.0 + 4 * nu * lin.g0)
        assert np.all(s[4:n].real < -0.1)


def test_at_rest_needs_elastic_disks_and_a_temperature():
    with pytest.raises(gs.ParameterError, match=r"^e = 0.9 is out of range: .*\(e = 1 at rest"):
        stability.linearise(nu=0.3, e=0.9, at_rest_temperature=1.0)
    with pytest.raises(gs.ParameterError, match="^at_rest_temperature = 0.0 is out of range"):
        stability.linearise(nu=0.3, e=1.0, at_rest_temperature=0.0)


# --- Shearing waves: convergence of the integration -----------------------------------------


@pytest.mark.parametrize(("nu", "e", "L", "m"), [(0.1, 0.2, 333.0, 1), (0.5, 0.9, 100.0, 0)])
def test_shearing_wave_growth_converges_at_second_order(nu, e, L, m):
    lin = stability.linearise(nu=nu, e=e)
    k1 = 2 * math.pi / L
    g = [stability.shearing_wave_growth(lin, k1, m * k1, steps=n) for n in (8, 16, 32, 64, 128)]
    diffs = np.abs(np.diff(g))
    ratios = diffs[:-1] / diffs[1:]
    assert np.all((ratios > 3.5) & (ratios < 4.5)), ratios
    assert abs(g[3] - g[4]) < 1e-5 * max(1.0, abs(g[4]))


def test_layering_mode_propagator_is_exact_at_any_resolution():
    lin = stability.linearise(nu=0.5, e=0.9)
    ky = 2 * math.pi / 150.0
    coarse = stability.shearing_wave_growth(lin, 0.0, ky, strain=50.0, steps=4)
    fine = stability.shearing_wave_growth(lin, 0.0, ky, strain=50.0, steps=400)
    assert coarse == pytest.approx(fine, rel=1e-9)


# --- Critical size --------------------------------------------------------------------------


def test_the_unstable_band_scales_with_the_conduction_length():
    values = [stability.critical_size(nu=0.5, e=e) for e in (0.99, 0.999, 0.9999)]
    kl = [c.k_c * c.conduction_length for c in values]
    assert kl[0] > 0
    assert abs(kl[2] / kl[1] - 1) < 2e-3 and abs(kl[1] / kl[0] - 1) < 2e-2
    # So L_c grows like 1 / sqrt(1 - e^2): a factor sqrt(10) per decade of 1 - e.
    assert values[2].L_c / values[1].L_c == pytest.approx(math.sqrt(10), rel=2e-3)


def test_critical_size_and_the_cells_modes_agree():
    c = stability.critical_size(nu=0.5, e=0.9)
    assert 50 < c.L_c < 200 and "unstable" in c.verdict
    above = gs.theory.stability(nu=0.5, e=0.9, L=1.02 * c.L_c)
    below = gs.theory.stability(nu=0.5, e=0.9, L=0.98 * c.L_c)
    assert above.growing and above.layering_rate[0] > 0 and above.growth_rate > 0
    assert not below.growing and below.layering_rate[0] < 0
    assert above.base.limit == "full" and above.critical.L_c == c.L_c


@pytest.mark.parametrize(("nu", "e"), [(0.1, 0.2), (0.1, 0.5), (0.3, 0.2), (0.3, 0.9)])
def test_dilute_and_moderate_uniform_shear_has_no_critical_size(nu, e):
    c = stability.critical_size(nu=nu, e=e)
    assert c.L_c == math.inf and c.k_c == 0 and c.long_wave_coefficient < 0
    assert "no critical size" in c.verdict
    r = gs.theory.stability(nu=nu, e=e, L=2000.0, shearing_n=1, shearing_m=1, steps=16)
    assert not r.growing and np.all(r.layering_rate[r.layering_hydrodynamic] < 0)


def test_stability_result_shapes_and_read_only_arrays():
    r = gs.theory.stability(nu=0.3, e=0.5, L=200.0, shearing_n=2, shearing_m=2, steps=16)
    assert r.shearing_rate.shape == (2, 5) == r.shearing_hydrodynamic.shape
    assert len(r.layering_n) == len(r.layering_rate) == len(r.layering_hydrodynamic)
    assert r.layering_hydrodynamic.all()  # the default takes every mode inside the range
    with pytest.raises(ValueError):
        r.layering_rate[0] = 1.0
    with pytest.raises(AttributeError):
        r.L = 3.0


# --- Parameters -----------------------------------------------------------------------------


NOT_NUMBERS = r" must be an array of real numbers \(each a finite number, .*\), got "


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"nu": 0.95}, r"^nu = 0\.95 is out of range: .*\(0\.001 <= nu < 0\.9\)$"),
        ({"nu": 1e-4}, r"^nu = 0\.0001 is out of range: .*\(0\.001 <= nu < 0\.9\)$"),
        ({"e": 1.0}, r"^e = 1\.0 is out of range: .*\(0 <= e < 1 - 1e-6: no steady state"),
        ({"e": -0.1}, r"^e = -0\.1 is out of range"),
        ({"L": 0.5}, r"^L = 0\.5 is out of range: a finite number, 1 <= L \(the cell side L/d\)$"),
        ({"L": float("nan")}, r"^L = nan is out of range"),
        ({"L": "big"}, r"^L = 'big' must be a number, 1 <= L"),
        ({"L": [100.0, 200.0]}, r"^L = \[100.0, 200.0\] must be a number"),
        ({"n_max": 0}, r"^n_max = 0 is out of range: 1 <= n_max <= 100000$"),
        ({"steps": 2}, r"^steps = 2 is out of range: 4 <= steps <= 100000 per unit strain$"),
        ({"shearing_n": 1.5}, r"^shearing_n = 1.5 must be an integer, 0 <= shearing_n <= 1000$"),
        ({"g0": "torquato"}, r"g0 = 'torquato' is unknown"),
        ({"nu": [0.1, 0.2]}, r"nu and e must be scalars"),
        ({"closure": "burnett"}, r"closure = 'burnett' is unknown"),
    ],
)
def test_stability_refuses_parameters_outside_the_range(kwargs, match):
    args = {"nu": 0.3, "e": 0.5, "L": 100.0, **kwargs}
    with pytest.raises(gs.ParameterError, match=match):
        gs.theory.stability(**args)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"L": True}, r"^L = True must be a number, 1 <= L \(the cell side L/d\)$"),
        ({"L": "100"}, r"^L = '100' must be a number"),
        ({"L": 10**400}, r"^L = 1\.000e\+400 is out of range: a finite number, 1 <= L"),
        ({"e": False}, rf"^e{NOT_NUMBERS}False "),
        ({"nu": [True, 0.3]}, rf"^nu{NOT_NUMBERS}\[True, 0.3\] \(0.001 <= nu < 0.9\)$"),
        ({"steps": 64.0}, r"^steps = 64.0 must be an integer, 4 <= steps <= 100000"),
        ({"steps": 1e300}, r"^steps = 1e\+300 must be an integer, 4 <= steps <= 100000"),
        ({"steps": 10**400}, r"^steps = 1\S+ is out of range: 4 <= steps <= 100000"),
        ({"steps": np.True_}, r"^steps = np.True_ must be an integer"),
        ({"n_max": 10**30}, r"^n_max = 1.000e\+30 is out of range: 1 <= n_max <= 100000$"),
        ({"shearing_m": 10**30}, r"^shearing_m = 1\S+ is out of range: 0 <= shearing_m <= 1000"),
        ({"shearing_n": "2"}, r"^shearing_n = '2' must be an integer"),
        ({"shearing_n": True}, r"^shearing_n = True must be an integer"),
        ({"nu": 0.85, "L": 1e9}, r"^n_max: the default for L = 1000000000.0 is every "
                                 r"hydrodynamic layering mode"),
    ],
)
def test_stability_refuses_a_bool_a_string_and_a_count_beyond_its_bound(kwargs, match):
    args = {"nu": 0.3, "e": 0.5, "L": 100.0, **kwargs}
    with pytest.raises(gs.ParameterError, match=match):
        gs.theory.stability(**args)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"nu": True}, rf"^nu{NOT_NUMBERS}True \(0.001 <= nu < 0.9\)$"),
        ({"nu": "0.3"}, rf"^nu{NOT_NUMBERS}'0.3' "),
        ({"e": True, "at_rest_temperature": 1.0}, r"^e = True must be a number, 1 <= e <= 1 "
                                                  r"\(e = 1 at rest"),
        ({"e": 0.9, "at_rest_temperature": 1.0}, r"^e = 0.9 is out of range: a finite number, "
                                                 r"1 <= e <= 1 \(e = 1 at rest: only elastic"),
        ({"e": 1.0, "at_rest_temperature": True}, r"^at_rest_temperature = True must be a number"),
        ({"e": 1.0, "at_rest_temperature": 0.0}, r"^at_rest_temperature = 0.0 is out of range: "
                                                 r"a finite number, 1e-100 <= at_rest_tempera"),
        ({"e": 1.0, "at_rest_temperature": 1e300}, r"^at_rest_temperature = 1e\+300 is out of "
                                                   r"range: a finite number, 1e-100 <= "
                                                   r"at_rest_temperature <= 1\S+ \(K = T I"),
        ({"e": 1.0, "at_rest_temperature": [1.0]}, r"^at_rest_temperature = \[1.0\] must be a"),
    ],
)
@pytest.mark.parametrize("closure", stability.CLOSURES)
def test_linearise_names_a_bad_argument(kwargs, match, closure):
    with pytest.raises(gs.ParameterError, match=match):
        stability.linearise(**{"nu": 0.3, "e": 0.5, "closure": closure, **kwargs})


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: stability.conductivity_enskog_elastic(1.0, nu=10**400, g0=1.0),
         r"^nu = 1\.000e\+400 is out of range: .*\(0 <= nu < 1, an area fraction\)$"),
        (lambda: stability.conductivity_enskog_elastic("1", nu=0.3, g0=1.0),
         rf"^T{NOT_NUMBERS}'1'"),
        (lambda: stability.conductivity_enskog_elastic([1.0, np.nan], nu=0.3, g0=1.0),
         r"^T\[1\] = nan is out of range: each a finite number, 0 <= x \(0 <= T < inf"),
        (lambda: stability.conductivity_enskog_elastic(1.0, nu=[0.3, True], g0=1.0),
         rf"^nu{NOT_NUMBERS}\[0.3, True\] "),
        (lambda: stability.mean_free_path("a", 1.0), rf"^nu{NOT_NUMBERS}'a' \(0 < nu < 1\)$"),
        (lambda: stability.mean_free_path(0.3, -1.0), r"^g0 = -1.0 is out of range"),
        (lambda: stability.mean_free_path([[0.3], [0.0]], 1.0), r"^nu\[1, 0\] = 0.0 is out of"),
    ],
)
def test_the_helpers_name_a_bad_argument(call, match):
    with pytest.raises(gs.ParameterError, match=match):
        call()


def test_the_helpers_keep_a_number_a_number_and_an_array_its_shape():
    assert np.ndim(stability.mean_free_path(0.3, 2.0)) == 0
    assert stability.mean_free_path([0.1, 0.3], 2.0).shape == (2,)
    assert stability.conductivity_enskog_elastic([[1.0, 2.0]], nu=0.3, g0=2.0).shape == (1, 2)


# |k| lambda <= 15 at nu = 0.3, e = 0.5: lambda = 0.522, so |k| <= 28.73 (1/d).
K_LIM = r"\(in 1/d(?: at kx = \S+)?: \|k\| lambda <= 15 with lambda = 0\.5221 d, the mean free " \
        r"path: beyond, the linearised theory means nothing and its rates, ~ k\^2, overflow\)$"


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda lin: stability.shearing_wave_growth(lin, 0.0, 0.1, strain=0),
         r"^strain = 0 is out of range: a finite number, 1e-06 <= strain <= 1000000 \(gamma t\)$"),
        (lambda lin: stability.shearing_wave_growth(lin, 0.1, 0.1, strain=0),
         r"^strain = 0 is out of range: a finite number, 1e-06 <= strain <= 288.3"),
        (lambda lin: stability.shearing_wave_growth(lin, 0.0, 0.1, strain=1e-300),
         r"^strain = 1e-300 is out of range: a finite number, 1e-06 <= strain"),
        (lambda lin: stability.shearing_wave_growth(lin, 0.0, 0.1, strain=1e300),
         r"^strain = 1e\+300 is out of range: a finite number, 1e-06 <= strain <= 1000000 "),
        (lambda lin: stability.shearing_wave_growth(lin, 0.1, 0.1, strain=1e5),
         r"^strain = 100000.0 is out of range: a finite number, 1e-06 <= strain <= 288.3\S+ "
         r"\(gamma t: beyond it ky = ky0 - strain kx leaves the range \|ky\| <= 28.7319 at "
         r"kx = 0.1, \|k\| lambda <= 15 "),
        (lambda lin: stability.shearing_wave_growth(lin, -0.1, 0.1, strain=1e5),
         r"^strain = 100000.0 is out of range: a finite number, 1e-06 <= strain <= 286.3"),
        (lambda lin: stability.shearing_wave_growth(lin, 0.1, 0.1, steps=10**400),
         r"^steps = 1\S+ is out of range: 1 <= steps <= 100000"),
        (lambda lin: stability.shearing_wave_growth(lin, 0.1, 0.1, steps="a"),
         r"^steps = 'a' must be an integer"),
        (lambda lin: stability.shearing_wave_growth(lin, 0.1, 0.1, steps=-1),
         r"^steps = -1 is out of range"),
        (lambda lin: stability.shearing_wave_growth(lin, 10**400, 0.1), r"^kx = 1\S+ is out of"),
        (lambda lin: stability.shearing_wave_growth(lin, 1e200, 0.1),
         r"^kx = 1e\+200 is out of range: a finite number, -28.73\d* <= kx <= 28.73\d* " + K_LIM),
        (lambda lin: stability.shearing_wave_growth(lin, -1e10, 0.0), r"^kx = -10000000000.0 is "
                                                                      r"out of range: " + ".*"
                                                                      + K_LIM),
        (lambda lin: stability.shearing_wave_growth(lin, 0.1, 1e200),
         r"^ky0 = 1e\+200 is out of range: a finite number, -28.73\d* <= ky0 <= 28.73\d* "
         + K_LIM),
        (lambda lin: stability.shearing_wave_growth(lin, 20.0, 21.0),
         r"^ky0 = 21.0 is out of range: a finite number, -20.6\d* <= ky0 <= 20.6\d* \(in 1/d at "
         r"kx = 20.0: "),
        (lambda lin: stability.shearing_wave_growth(lin, "a", 0.1), r"^kx = 'a' must be a number"),
        (lambda lin: stability.shearing_wave_growth(lin, 0.1, math.nan), r"^ky0 = nan is out"),
        (lambda lin: stability.shearing_wave_growth(5, 0.1, 0.1), r"^lin = 5 must be a "
                                                                   r"LinearisedShear"),
        (lambda lin: stability.shearing_wave_history(lin, 0.1, k_max=10**400),
         r"^k_max = 1\S+ is out of range"),
        (lambda lin: stability.shearing_wave_history(lin, 0.1, k_max=1e200),
         r"^k_max = 1e\+200 is out of range: a finite number, 0 < k_max <= 28.73\d* " + K_LIM),
        (lambda lin: stability.shearing_wave_history(lin, 0.1, k_max="a"),
         r"^k_max = 'a' must be a number"),
        (lambda lin: stability.shearing_wave_history(lin, 0.0, k_max=1.0),
         r"^kx = 0.0 is out of range: a finite number, 0 < kx"),
        (lambda lin: stability.shearing_wave_history(lin, -0.1, k_max=1.0),
         r"^kx = -0.1 is out of range"),
        (lambda lin: stability.shearing_wave_history(lin, 1e-9, k_max=1.0),
         r"^kx = 1e-09 is out of range: the passage through \|k\| <= k_max"),
        (lambda lin: stability.shearing_wave_history(lin, 0.1, k_max=0.2, steps=10**400),
         r"^steps = 1\S+ is out of range"),
        (lambda lin: lin.matrix(1e200, 0.0), r"^kx = 1e\+200 is out of range: .*" + K_LIM),
        (lambda lin: lin.rates(1e200, 0.0), r"^kx = 1e\+200 is out of range: .*" + K_LIM),
        (lambda lin: lin.rates(0.0, -1e155), r"^ky = -1e\+155 is out of range: .*" + K_LIM),
        (lambda lin: lin.rates(20.0, 21.0), r"^ky = 21.0 is out of range: .*" + K_LIM),
        (lambda lin: lin.rates([0.1, 0.2], 0.0), r"^kx = \[0.1, 0.2\] must be a number"),
        (lambda lin: lin.matrix(0.1, "0"), r"^ky = '0' must be a number"),
    ],
)
def test_shearing_waves_name_a_bad_argument(call, match):
    lin = stability.linearise(nu=0.3, e=0.5)
    with pytest.raises(gs.ParameterError, match=match):
        call(lin)


@pytest.mark.parametrize(("nu", "e", "T"), [(0.001, 0.0, None), (0.001, 1 - 2e-6, None),
                                          (0.5, 1 - 2e-6, None), (0.8999999, 0.0, None),
                                          (0.3, 1.0, 1e100)])
@pytest.mark.parametrize("closure", stability.CLOSURES)
def test_shearing_waves_at_the_edges_of_the_ranges_are_finite(nu, e, T, closure):
    # Hot base states and the largest wave numbers, strains and steps: a finite growth (the
    # propagator is rescaled at each squaring and step), never numpy's LinAlgError.
    lin = stability.linearise(nu=nu, e=e, closure=closure, at_rest_temperature=T)
    lam = float(stability.mean_free_path(lin.nu, lin.g0))
    k = stability.K_LAMBDA_LIMIT / lam
    lo, hi = stability.STRAIN_RANGE
    for kx, ky0, kw in ((0.6 * k, 0.79 * k, {}), (0.0, k, {}), (0.0, -k, dict(strain=hi)),
                        (0.0, k / 2, dict(strain=hi, steps=1)), (k / 2, k / 2, {}),
                        (1e-300, 0.7 * k, {}), (5e-324, 5e-324, dict(strain=lo)),
                        (0.01 * k, 0.7 * k, dict(strain=140.0, steps=1000)),
                        (0.01 * k, 0.7 * k, dict(strain=140.0, steps=1))):
        g = stability.shearing_wave_growth(lin, kx, ky0, **kw)
        assert math.isfinite(g), (kx, ky0, kw, g)
    assert np.all(np.isfinite(lin.rates(k, 0.0)))
    growth, W = stability.shearing_wave_history(lin, 0.5 * k, k_max=k)
    assert math.isfinite(growth) and W > 0


def test_a_wave_at_the_strain_s_end_of_the_range_is_followed():
    lin = stability.linearise(nu=0.3, e=0.5)
    k = stability.K_LAMBDA_LIMIT / float(stability.mean_free_path(lin.nu, lin.g0))
    assert math.isfinite(stability.shearing_wave_growth(lin, 0.01 * k, 0.7 * k, strain=140.0,
                                                        steps=stability.STEPS_MAX))
    # From ky0 = 0.9 k to -0.9 k over a strain of 1.8 k / kx: the whole way, and no further.
    kx = 0.001 * k
    edge = (0.9 * k + math.sqrt(k * k - kx * kx)) / kx
    assert math.isfinite(stability.shearing_wave_growth(lin, kx, 0.9 * k, strain=0.999 * edge))
    with pytest.raises(gs.ParameterError, match=r"^strain = \S+ is out of range"):
        stability.shearing_wave_growth(lin, kx, 0.9 * k, strain=1.001 * edge)


def test_critical_size_refuses_parameters_outside_the_range():
    with pytest.raises(gs.ParameterError, match=r"^nu = 0.0 is out of range"):
        gs.theory.critical_size(nu=0.0, e=0.5)
    with pytest.raises(gs.ParameterError, match=r"^e = 1.0 is out of range"):
        gs.theory.critical_size(nu=0.3, e=1.0)


@settings(max_examples=20, deadline=None, database=None)
@given(
    nu=st.floats(-0.1, 1.0, allow_nan=False),
    e=st.floats(-0.1, 1.1, allow_nan=False),
    L=st.floats(0.5, 2000.0, allow_nan=False),
    closure=st.sampled_from(stability.CLOSURES),
)
def test_stability_is_finite_or_a_named_error(nu, e, L, closure):
    try:
        r = gs.theory.stability(
            nu=nu, e=e, L=L, closure=closure, shearing_n=1, shearing_m=1, steps=8
        )
    except gs.ParameterError as err:
        assert any(name in str(err) for name in ("nu", "e", "L")), str(err)
        return
    assert np.all(np.isfinite(r.layering_rate))
    # Shearing waves are followed inside the closure's range only, and are finite there.
    assert np.array_equal(np.isfinite(r.shearing_rate), r.shearing_hydrodynamic)
    c = r.critical
    assert c.L_c == math.inf or (np.isfinite(c.L_c) and c.L_c > 0)
    assert np.isfinite(c.long_wave_coefficient) and c.conduction_length >= c.mean_free_path > 0


def test_shearing_wave_history_converges_and_is_empty_outside_the_range():
    lin = stability.linearise(nu=0.1, e=0.9)
    lam = float(stability.mean_free_path(lin.nu, lin.g0))
    k_max, kx = stability.K_LAMBDA_MAX / lam, 2 * math.pi / 333.0
    g = [stability.shearing_wave_history(lin, kx, k_max=k_max, steps=n) for n in (16, 32, 64)]
    strain = 2 * math.sqrt(k_max**2 - kx**2) / kx
    assert all(w == pytest.approx(strain) for _, w in g)
    d1, d2 = abs(g[0][0] - g[1][0]), abs(g[1][0] - g[2][0])
    assert 3.0 < d1 / d2 < 5.0 and d2 < 1e-3 * abs(g[2][0])
    assert g[2][0] < 0  # nearly elastic dilute disks: the wave decays over its passage
    growth, W = stability.shearing_wave_history(lin, 2 * k_max, k_max=k_max)
    assert math.isnan(growth) and W == 0.0


def test_modes_outside_the_hydrodynamic_range_are_flagged():
    r = gs.theory.stability(nu=0.1, e=0.2, L=100.0, n_max=40, shearing_n=3, shearing_m=1)
    lam = r.critical.mean_free_path
    k = 2 * math.pi * r.layering_n / r.L
    np.testing.assert_array_equal(r.layering_hydrodynamic, k * lam <= stability.K_LAMBDA_MAX)
    assert r.layering_hydrodynamic.any() and not r.layering_hydrodynamic.all()
    # The short-wave overstability of this flow lies beyond the range and is not counted.
    assert r.layering_rate[~r.layering_hydrodynamic].max() > 0 and not r.growing
    assert "short-wave" in r.critical.verdict and r.critical.short_wave_edge > 0.5
    assert np.isnan(r.shearing_rate[~r.shearing_hydrodynamic]).all()
    assert np.isfinite(r.shearing_rate[r.shearing_hydrodynamic]).all()


# --- The linearisation against the nonlinear equations ---------------------------------------


def _nonlinear_rhs(fields, box, e):
    """d/dt of (nu, u', v', K11, K12, K22) on a periodic grid (n, n, 6), in the frame moving
    with the mean shear (its advection is what k(t) of a shearing wave carries): the local
    balances of the second-moment closure, evaluated point by point, with spectral gradients."""
    n = fields.shape[0]
    k = 2 * np.pi * np.fft.fftfreq(n, d=box / n)
    kx, ky = np.meshgrid(k, k, indexing="ij")

    def grad(f):
        fh = np.fft.fft2(f)
        return np.real(np.fft.ifft2(1j * kx * fh)), np.real(np.fft.ifft2(1j * ky * fh))

    nu, u, v = fields[..., 0], fields[..., 1], fields[..., 2]
    K = fields[..., 3:6]
    (ux, uy), (vx, vy) = grad(u), grad(v)
    L = np.zeros(nu.shape + (2, 2))
    L[..., 0, 0], L[..., 0, 1], L[..., 1, 0], L[..., 1, 1] = ux, 1.0 + uy, vx, vy
    E = np.stack([L[..., 0, 0], 0.5 * (L[..., 0, 1] + L[..., 1, 0]), L[..., 1, 1]], -1)
    g = theory.g0_henderson(nu)
    S, M2 = stability._collision_terms(K.reshape(-1, 3), E.reshape(-1, 3), e)
    S, M2 = S.reshape(K.shape), M2.reshape(K.shape)
    P = nu[..., None] * K + ((1 + e) / np.pi * nu**2 * g)[..., None] * M2
    aleph = (2 * (1 + e) / np.pi * nu**2 * g)[..., None] * S
    rows = [np.stack([K[..., 0], K[..., 1]], -1), np.stack([K[..., 1], K[..., 2]], -1)]
    Kt = np.stack(rows, -2)
    prod = -(Kt @ np.swapaxes(L, -1, -2) + L @ Kt)
    T = 0.5 * (K[..., 0] + K[..., 2])
    kappa = stability.conductivity_enskog_elastic(T, nu=nu, g0=g)
    Tx, Ty = grad(T)
    div_q = -(grad(kappa * Tx)[0] + grad(kappa * Ty)[1])
    (P11x, _), (P12x, P12y), (_, P22y) = (grad(P[..., i]) for i in range(3))
    out = np.empty_like(fields)
    out[..., 0] = -(grad(nu * u)[0] + grad(nu * v)[1])
    out[..., 1] = -(u * ux + v * uy) - v - (P11x + P12y) / nu
    out[..., 2] = -(u * vx + v * vy) - (P12x + P22y) / nu
    adv = [u * grad(K[..., i])[0] + v * grad(K[..., i])[1] for i in range(3)]
    production = np.stack([prod[..., 0, 0], prod[..., 0, 1], prod[..., 1, 1]], -1)
    source = production + aleph / nu[..., None]
    heat = (div_q / nu)[..., None] * np.array([1.0, 0.0, 1.0])
    out[..., 3:6] = -np.stack(adv, -1) + source - heat
    return out


@pytest.mark.parametrize(("nu", "e"), [(0.1, 0.5), (0.5, 0.9)])
@pytest.mark.parametrize("mode", [(0, 1), (1, 0), (1, -2)])
def test_the_linearisation_is_that_of_the_nonlinear_equations(nu, e, mode):
    lin = stability.linearise(nu=nu, e=e)
    n, box = 8, 40.0
    x = np.arange(n) * box / n
    X, Y = np.meshgrid(x, x, indexing="ij")
    kx, ky = 2 * np.pi * np.array(mode) / box
    wave = np.exp(1j * (kx * X + ky * Y))
    # A mixed perturbation of every field, each of order its own scale.
    unit = np.array([0.2, 0.3, 0.07j, 0.4, -0.06j, 0.15])
    amplitude = unit / lin.scale()
    base = np.zeros((n, n, 6))
    base[..., 0] = nu
    base[..., 3:6] = lin.second_moment
    eps = 1e-5
    pert = np.real(amplitude[None, None, :] * wave[..., None])
    plus, minus = (_nonlinear_rhs(base + s * eps * pert, box, e) for s in (1, -1))
    diff = (plus - minus) / (2 * eps)
    # The response of Re(a e^{ik.r}) is Re((A a) e^{ik.r}): project on e^{ik.r}.
    response = 2 * (diff * np.conj(wave)[..., None]).mean(axis=(0, 1))
    expected = lin.matrix(kx, ky) @ amplitude
    D = lin.scale()
    # Agreement to 1e-9 is found; a 1 % change of any coefficient matrix shows at 4e-4 or more.
    scale = np.abs(D * expected).max()
    np.testing.assert_allclose(D * response, D * expected, rtol=0, atol=1e-7 * scale)


@pytest.mark.validate
def test_critical_size_exists_exactly_where_the_stress_ratio_rises_with_density():
    # Over the whole map: a finite L_c where d(-T12/T22)/dnu > 0 in full, none where it falls.
    checked = 0
    for nu in np.linspace(0.05, 0.85, 17):
        for e in np.linspace(0.0, 0.98, 15):
            slope = _rheological_long_wave(nu, e)
            if abs(slope) < 1e-6:
                continue  # on the boundary e*(nu) itself
            c = stability.critical_size(nu=nu, e=e)
            assert math.isfinite(c.L_c) == (slope > 0), (nu, e, slope, c.L_c)
            assert np.sign(c.long_wave_coefficient) == np.sign(slope)
            checked += 1
    assert checked > 240
