"""Tests of granshear.theory against THEORY.md's tables, HL91's printed values and known limits."""

import dataclasses
import re
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from granshear import theory

# THEORY.md section 3: e, kappa11, kappa12, kappa22, <uu>/tr, <vv>/tr, -<uv>/tr
DILUTE_TABLE = [
    (0.00, 0.057416, -0.016377, 0.011746, 0.8302, 0.1698, 0.2368),
    (0.10, 0.061162, -0.018435, 0.014597, 0.8073, 0.1927, 0.2433),
    (0.20, 0.066587, -0.021078, 0.018464, 0.7829, 0.2171, 0.2478),
    (0.30, 0.074231, -0.024514, 0.023861, 0.7567, 0.2433, 0.2499),
    (0.40, 0.085042, -0.029073, 0.031676, 0.7286, 0.2714, 0.2491),
    (0.50, 0.100771, -0.035298, 0.043549, 0.6982, 0.3018, 0.2446),
    (0.60, 0.124940, -0.044172, 0.062839, 0.6654, 0.3346, 0.2352),
    (0.70, 0.165770, -0.057686, 0.097536, 0.6296, 0.3704, 0.2191),
    (0.80, 0.247871, -0.080800, 0.171923, 0.5905, 0.4095, 0.1925),
    (0.90, 0.494071, -0.132287, 0.408364, 0.5475, 0.4525, 0.1466),
    (0.95, 0.985554, -0.202295, 0.894003, 0.5244, 0.4756, 0.1076),
]

# THEORY.md section 4: e, K11 = K22, K12, -K12/(K11 + K22), tau11 = tau22, -tau12
DENSE_TABLE = [
    (0.00, 0.047490, -0.012021, 0.1266, 0.115872, 0.085679),
    (0.10, 0.060646, -0.015414, 0.1271, 0.143210, 0.102885),
    (0.20, 0.077936, -0.019905, 0.1277, 0.178608, 0.123941),
    (0.30, 0.101306, -0.025937, 0.1280, 0.225937, 0.150291),
    (0.40, 0.134062, -0.034193, 0.1275, 0.291764, 0.184167),
    (0.50, 0.182235, -0.045789, 0.1256, 0.388089, 0.229227),
    (0.60, 0.258031, -0.062705, 0.1215, 0.539229, 0.291997),
    (0.70, 0.390172, -0.088916, 0.1139, 0.802495, 0.385678),
    (0.80, 0.665324, -0.134183, 0.1008, 1.351031, 0.543117),
    (0.90, 1.518210, -0.234858, 0.0773, 3.054018, 0.888860),
    (0.95, 3.249150, -0.370257, 0.0570, 6.514010, 1.356119),
]

# Half a unit of the last printed digit, with 1 % slack: the tables agree to their rounding,
# which is far inside the 0.5 % asked of them.
ROUND6 = 0.505e-6
ROUND4 = 0.505e-4


def _rel_to_published(computed, published):
    return abs(computed / published - 1.0)


# --- Solution tables ------------------------------------------------------------------------


@pytest.mark.parametrize("row", DILUTE_TABLE, ids=lambda r: f"e={r[0]}")
def test_dilute_table(row):
    e, k11, k12, k22, uu, vv, uv = row
    res = theory.dilute(e=e, nu=0.1)
    kappa = res.second_moment * (res.nu * res.g0) ** 2
    for computed, printed in [(kappa[0, 0], k11), (kappa[0, 1], k12), (kappa[1, 1], k22)]:
        assert computed == pytest.approx(printed, abs=ROUND6)
        assert _rel_to_published(computed, printed) < 5e-3
    assert kappa[1, 0] == kappa[0, 1]
    np.testing.assert_allclose(res.anisotropy, [uu, vv, uv], atol=ROUND4, rtol=0)


@pytest.mark.parametrize("row", DENSE_TABLE, ids=lambda r: f"e={r[0]}")
def test_dense_table(row):
    e, k11, k12, ratio, tau11, mtau12 = row
    res = theory.dense(nu=0.5, e=e)
    moment, tau = res.second_moment, res.stress / (res.nu**2 * res.g0)
    for computed, printed in [
        (moment[0, 0], k11),
        (moment[1, 1], k11),
        (moment[0, 1], k12),
        (tau[0, 0], tau11),
        (tau[1, 1], tau11),
        (-tau[1, 0], mtau12),
    ]:
        assert computed == pytest.approx(printed, abs=ROUND6)
        assert _rel_to_published(computed, printed) < 5e-3
    assert res.anisotropy[2] == pytest.approx(ratio, abs=ROUND4)
    assert res.temperature == pytest.approx(moment[0, 0], rel=1e-12)


# --- Published values (HL91 Table I) --------------------------------------------------------


def test_published_values_are_the_packaged_csv():
    rows = theory.published_values()
    assert len(rows) == 6
    assert {r["limit"] for r in rows} == {"dilute", "dense"}
    for r in rows:
        assert set(r) == {"limit", "nu", "e", "T11", "mT21", "T22"}
        assert all(isinstance(r[k], float) for k in ("nu", "e", "T11", "mT21", "T22"))
    assert rows[0] == {
        "limit": "dilute",
        "nu": 0.1,
        "e": 0.2,
        "T11": 0.478,
        "mT21": 0.151,
        "T22": 0.133,
    }


def test_every_published_value_within_half_a_percent():
    rows = theory.compare_published()
    assert len(rows) == 3 * len(theory.published_values())
    for r in rows:
        assert abs(r.rel_diff) < 5e-3, r
        assert r.rel_diff == pytest.approx(r.computed / r.published - 1.0)
    # The largest difference is the dilute e = 0.2 T22 (0.133 printed, 0.1325 computed).
    assert max(abs(r.rel_diff) for r in rows) == pytest.approx(3.92e-3, abs=1e-5)


@pytest.mark.parametrize("row", theory.published_values(), ids=lambda r: f"{r['limit']}-{r['e']}")
def test_published_row_direct(row):
    limit = {"dilute": theory.dilute, "dense": theory.dense}[row["limit"]]
    res = limit(nu=row["nu"], e=row["e"])
    assert res.T11 == pytest.approx(row["T11"], rel=5e-3)
    assert res.shear_stress == pytest.approx(row["mT21"], rel=5e-3)
    assert res.T22 == pytest.approx(row["T22"], rel=5e-3)


# THEORY.md section 7: HL91's dense values at nu = 0.5 (not in the csv): e, T11 = T22, -T21
@pytest.mark.parametrize(
    "e, t11, mt21", [(0.2, 0.140, 0.097), (0.5, 0.303, 0.179), (0.9, 2.385, 0.694)]
)
def test_dense_nu_05_values_of_hl91(e, t11, mt21):
    res = theory.dense(nu=0.5, e=e)
    assert res.T11 == pytest.approx(t11, rel=5e-3)
    assert res.shear_stress == pytest.approx(mt21, rel=5e-3)


def test_boltzmann_dilute_is_1_393_times_larger():
    # THEORY.md section 3: with g0 = 1 the nu = 0.1 values are g0(0.1)^2 = 1.393 times larger.
    h = theory.dilute(e=0.2, nu=0.1)
    b = theory.dilute(e=0.2, nu=0.1, g0="boltzmann")
    np.testing.assert_allclose(b.stress / h.stress, theory.g0_henderson(0.1) ** 2, rtol=1e-12)
    assert b.T11 == pytest.approx(0.6659, abs=5e-5)


# --- Limits and scalings --------------------------------------------------------------------


@pytest.mark.parametrize("g0", ["boltzmann", "henderson"])
def test_elastic_limit_gives_the_dilute_viscosity(g0):
    e = np.array([0.999, 0.9999])
    res = theory.dilute(e=e, nu=0.1, g0=g0)
    ratio = res.shear_stress / (theory.viscosity_dilute_elastic(res.temperature, g0=res.g0) * 1.0)
    assert np.all(np.abs(ratio - 1.0) < 2.0 * (1.0 - e))
    assert abs(ratio[1] - 1.0) < abs(ratio[0] - 1.0) / 5.0


def test_viscosity_units():
    # mu = (m / 2d) sqrt(T / pi), divided by rho d^2 gamma = 4 / pi with m = d = gamma = 1
    assert theory.viscosity_dilute_elastic(np.pi) == pytest.approx(0.5 / (4.0 / np.pi))
    assert theory.viscosity_dilute_elastic(1.0, g0=2.0) == pytest.approx(np.sqrt(np.pi) / 16.0)


def test_dense_normal_stresses_equal():
    e = np.linspace(0.0, 0.99, 34)
    for nu in (0.05, 0.5, 0.6, 0.85):
        res = theory.dense(nu=nu, e=e)
        np.testing.assert_allclose(res.T11, res.T22, rtol=1e-12, atol=0)
        np.testing.assert_allclose(
            res.second_moment[:, 0, 0], res.second_moment[:, 1, 1], rtol=1e-15, atol=0
        )


def test_dense_second_moment_independent_of_nu():
    e = np.array([0.0, 0.2, 0.5, 0.9])
    ref = theory.dense(nu=0.5, e=e)
    for nu in (0.01, 0.3, 0.6, 0.89):
        res = theory.dense(nu=nu, e=e)
        np.testing.assert_array_equal(res.second_moment, ref.second_moment)
        np.testing.assert_allclose(
            res.stress / (nu**2 * res.g0[:, None, None]),
            ref.stress / (0.5**2 * ref.g0[:, None, None]),
            rtol=1e-14,
        )


@settings(max_examples=40, deadline=None, database=None)
@given(
    nu=st.floats(1e-3, 0.899),
    e=st.floats(0.0, 0.99),
    g0=st.sampled_from(sorted(theory.G0_FUNCTIONS)),
)
def test_dilute_stress_scales_as_inverse_nu_g0_squared(nu, e, g0):
    res = theory.dilute(e=e, nu=nu, g0=g0)
    ref = theory.dilute(e=e, nu=0.1, g0=g0)
    np.testing.assert_allclose(
        res.stress * nu * res.g0**2, ref.stress * 0.1 * ref.g0**2, rtol=1e-13
    )
    np.testing.assert_allclose(res.anisotropy, ref.anisotropy, rtol=1e-14)


@pytest.mark.parametrize("limit", [theory.dilute, theory.dense, theory.full])
def test_energy_balance_shear_work_equals_dissipation(limit):
    # trace of the second-moment balance: -T12 gamma = Gamma
    e = np.array([0.0, 0.3, 0.7, 0.95])
    nu = np.array([0.05, 0.3, 0.6])[:, None]
    res = limit(nu=nu, e=e)
    np.testing.assert_allclose(res.shear_stress, res.dissipation, rtol=1e-10)


def test_isotropic_dissipation_formula():
    # THEORY.md section 2: Gamma = (4 / sqrt(pi)) (1 - e^2) rho nu^2 g0 T^(3/2) / d for K = T I,
    # mu = 0; the dilute anisotropy vanishes as e -> 1, where the formula must be approached.
    res = theory.dilute(e=0.9999, nu=0.1)
    expected = 4.0 / np.sqrt(np.pi) * (1 - 0.9999**2) * 0.1**2 * res.g0 * res.temperature**1.5
    assert res.dissipation == pytest.approx(expected, rel=1e-3)


# --- Full theory ----------------------------------------------------------------------------

E_FULL = np.array([0.0, 0.2, 0.5, 0.9, 0.99])


def test_full_parts_and_fields():
    res = theory.full(nu=0.3, e=E_FULL)
    assert res.limit == "full"
    np.testing.assert_allclose(res.kinetic + res.collisional, res.stress, rtol=1e-15)
    np.testing.assert_allclose(res.kinetic, 0.3 * res.second_moment, rtol=1e-15)
    assert np.all(res.collisional[:, 1, 0] < 0) and np.all(res.kinetic[:, 1, 0] < 0)
    for limit in (theory.dilute, theory.dense):
        r = limit(nu=0.3, e=0.5)
        assert r.kinetic is None and r.collisional is None


@pytest.mark.parametrize("nu", [1e-3, 1e-5])
def test_full_tends_to_dilute_as_nu_to_zero(nu):
    res = theory.full(nu=nu, e=E_FULL)
    dil = theory.dilute(nu=nu, e=E_FULL)
    nu_g0 = nu * res.g0.max()
    rel = np.abs(res.kinetic / dil.stress - 1.0)
    assert np.max(rel) < 3.0 * nu_g0  # the correction is O(nu g0)
    np.testing.assert_allclose(res.stress, dil.stress, rtol=4.0 * nu_g0)
    assert np.max(np.abs(res.collisional / res.kinetic)) < 3.0 * nu_g0


def test_full_dilute_correction_is_first_order():
    err = []
    for nu in (1e-3, 1e-5):
        res = theory.full(nu=nu, e=E_FULL, g0="boltzmann")
        dil = theory.dilute(nu=nu, e=E_FULL, g0="boltzmann")
        err.append(np.max(np.abs(res.kinetic / dil.stress - 1.0)))
    assert 50 < err[0] / err[1] < 200


def _constant_g0(value):
    return lambda nu: np.full(np.shape(nu), value)


@pytest.mark.parametrize("nu_g0", [1e4, 1e6])
def test_full_tends_to_dense_as_nu_g0_to_infinity(nu_g0):
    g0 = _constant_g0(nu_g0 / 0.5)
    res = theory.full(nu=0.5, e=E_FULL, g0=g0)
    den = theory.dense(nu=0.5, e=E_FULL, g0=g0)
    np.testing.assert_allclose(res.collisional, den.stress, rtol=10.0 / nu_g0)
    np.testing.assert_allclose(res.second_moment, den.second_moment, rtol=10.0 / nu_g0)
    assert np.max(np.abs(res.kinetic / res.collisional)) < 2.0 / nu_g0


@pytest.mark.parametrize("nu", [0.01, 0.1, 0.3, 0.6, 0.85])
def test_full_elastic_limit_is_the_enskog_viscosity(nu):
    # Linearising the full balance for e -> 1 gives the hard-disk Enskog viscosity, part by part.
    e = np.array([0.999, 0.9999])
    res = theory.full(nu=nu, e=e)
    g0 = res.g0
    mu = theory.viscosity_enskog_elastic(res.temperature, nu=nu, g0=g0)
    mu0 = theory.viscosity_dilute_elastic(res.temperature)
    kinetic = mu0 * (1 + nu * g0) / g0
    collisional = mu0 * (nu * (1 + nu * g0) + 8 / np.pi * nu**2 * g0)
    np.testing.assert_allclose(kinetic + collisional, mu, rtol=1e-14)
    np.testing.assert_allclose(mu, mu0 * (1 / g0 + 2 * nu + (1 + 8 / np.pi) * nu**2 * g0))
    for part, expected in ((res.kinetic, kinetic), (res.collisional, collisional)):
        ratio = -part[:, 1, 0] / expected
        assert np.all(np.abs(ratio - 1) < 2 * (1 - e))
    assert abs(res.shear_stress[1] / mu[1] - 1) < abs(res.shear_stress[0] / mu[0] - 1) / 5


def test_full_converges_everywhere():
    nu = np.array([1e-4, 0.01, 0.1, 0.3, 0.5, 0.7, 0.89])[:, None]
    e = np.array([0.0, 0.1, 0.5, 0.8, 0.95, 0.999])
    res = theory.full(nu=nu, e=e)
    assert res.stress.shape == (7, 6, 2, 2)
    assert np.all(res.T11 > res.T22) and np.all(res.shear_stress > 0)
    assert np.all(np.isfinite(res.stress))


# --- Vectorisation, shapes and read-only results --------------------------------------------


@pytest.mark.parametrize("limit", [theory.dilute, theory.dense, theory.full])
def test_vectorised_equals_scalar(limit):
    e = np.array([0.0, 0.25, 0.5, 0.9, 0.25])
    nu = np.array([0.1, 0.35, 0.6])[:, None]
    res = limit(nu=nu, e=e)
    assert res.stress.shape == (3, 5, 2, 2)
    assert res.second_moment.shape == (3, 5, 2, 2)
    assert res.anisotropy.shape == (3, 5, 3)
    assert res.nu.shape == res.e.shape == res.g0.shape == res.temperature.shape == (3, 5)
    for i in range(3):
        for j in range(5):
            one = limit(nu=float(nu[i, 0]), e=float(e[j]))
            np.testing.assert_allclose(res.stress[i, j], one.stress, rtol=1e-11, atol=0)
            np.testing.assert_allclose(res.second_moment[i, j], one.second_moment, rtol=1e-11)
            assert res.temperature[i, j] == pytest.approx(one.temperature, rel=1e-11)


def test_scalar_result_shapes_and_types():
    res = theory.dilute(e=0.5, nu=0.1)
    assert res.stress.shape == (2, 2) and res.second_moment.shape == (2, 2)
    assert res.anisotropy.shape == (3,)
    for name in ("nu", "e", "g0", "temperature", "dissipation"):
        assert isinstance(getattr(res, name), float)
    assert res.T11 == res.stress[0, 0] and res.T22 == res.stress[1, 1]
    assert res.shear_stress == -res.stress[1, 0] > 0
    assert res.stress[0, 1] == res.stress[1, 0]
    assert res.temperature == pytest.approx(np.trace(res.second_moment) / 2)
    assert res.anisotropy[0] + res.anisotropy[1] == pytest.approx(1.0)


@pytest.mark.parametrize("limit", [theory.dilute, theory.dense, theory.full])
def test_results_are_read_only(limit):
    res = limit(nu=[0.1, 0.2], e=0.5)
    for name in ("nu", "e", "g0", "second_moment", "stress", "temperature", "anisotropy"):
        arr = getattr(res, name)
        assert not arr.flags.writeable
        with pytest.raises(ValueError):
            arr[...] = 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.limit = "other"


def test_g0_may_be_a_callable():
    a = theory.dilute(e=[0.2, 0.5], nu=0.3, g0=theory.g0_verlet_levesque)
    b = theory.dilute(e=[0.2, 0.5], nu=0.3, g0="verlet_levesque")
    np.testing.assert_array_equal(a.stress, b.stress)
    np.testing.assert_array_equal(a.g0, theory.g0_verlet_levesque(0.3))


# --- Parameter errors -----------------------------------------------------------------------


# A number's message names it as ``e = ...``, an array's element as ``e[1] = ...``.
AT = r"(\[[\d, ]+\])?"
NOT_NUMBERS = r" must be an array of real numbers \(each a finite number, .*\), got "


@pytest.mark.parametrize("limit", [theory.dilute, theory.dense, theory.full])
@pytest.mark.parametrize("e", [1.0, 1 - 1e-11, 1 - 1e-8, -0.1, 1.5, np.nan, np.inf, [0.5, 1.0],
                               [[0.5], [np.nan]]])
def test_bad_e(limit, e):
    with pytest.raises(ValueError, match=rf"^e{AT} = \S+ is out of range: each a finite number, "
                                         r"0 <= x, x < 0\.999999 \(0 <= e < 1 - 1e-6: no "
                                         r"steady state at e = 1, and the balances do not "
                                         r"converge nearer\)$") as info:
        limit(nu=0.3, e=e)
    assert isinstance(info.value, theory.ParameterError)


@pytest.mark.parametrize("limit", [theory.dilute, theory.dense, theory.full])
@pytest.mark.parametrize("nu", [0.0, 1e-150, -0.1, 0.9, 1.0, np.nan, -np.inf, [0.3, 0.95]])
def test_bad_nu(limit, nu):
    with pytest.raises(ValueError, match=rf"^nu{AT} = \S+ is out of range: .*\(1e-12 <= nu < "
                                         r"0\.9\)$"):
        limit(nu=nu, e=0.5)


def test_error_message_at_e_1():
    with pytest.raises(ValueError) as info:
        theory.dilute(e=1.0, nu=0.1)
    assert re.fullmatch(rf"e{AT} = 1\.0 is out of range: each a finite number, 0 <= x, "
                        r"x < 0\.999999 \(0 <= e < 1 - 1e-6: no steady state at e = 1, "
                        r"and the balances do not converge nearer\)", str(info.value))


def test_bad_g0_and_non_numbers():
    with pytest.raises(ValueError, match="g0 = 'carnahan' is unknown"):
        theory.dense(nu=0.5, e=0.5, g0="carnahan")
    with pytest.raises(ValueError, match="g0"):
        theory.dense(nu=0.5, e=0.5, g0=_constant_g0(-1.0))
    with pytest.raises(ValueError, match=rf"^e{NOT_NUMBERS}'x' \(0 <= e < 1"):
        theory.dense(nu=0.5, e="x")


@pytest.mark.parametrize("limit", [theory.dilute, theory.dense, theory.full])
@pytest.mark.parametrize("kw, said", [
    (dict(e=False), rf"^e{NOT_NUMBERS}False \(0 <= e < 1 - 1e-6: no steady state at e = 1, "),
    (dict(e=np.False_), rf"^e{NOT_NUMBERS}np.False_ "),
    (dict(e=[True, False]), rf"^e{NOT_NUMBERS}\[True, False\] "),
    (dict(e=[True, 0.5]), rf"^e{NOT_NUMBERS}\[True, 0.5\] \(0 <= e < 1"),
    (dict(nu=[0.3, np.True_]), rf"^nu{NOT_NUMBERS}\[0.3, np.True_\] \(1e-12 <= nu < 0.9\)$"),
    (dict(e="0.5"), rf"^e{NOT_NUMBERS}'0.5' "),
    (dict(e=0.5 + 0j), rf"^e{NOT_NUMBERS}\(0.5\+0j\) "),
    (dict(e=None), rf"^e{NOT_NUMBERS}None "),
    (dict(e=[[0.5], [0.5, 0.6]]), rf"^e{NOT_NUMBERS}\[\[0.5\], \[0.5, 0.6\]\] "),
    (dict(nu=True), rf"^nu{NOT_NUMBERS}True \(1e-12 <= nu < 0.9\)$"),
    (dict(nu=10**400), rf"^nu{AT} = 1\.000e\+400 is out of range: .*\(1e-12 <= nu < 0.9\)$"),
    (dict(nu=[0.3, 10**400]), r"^nu\[1\] = 1\.000e\+400 is out of range"),
    (dict(nu=np.inf), rf"^nu{AT} = inf is out of range"),  # a float's inf stays inf
    (dict(nu=np.array([[0.3, 0.3], [0.3, np.nan]])), r"^nu\[1, 1\] = nan is out of range"),
    (dict(nu=[0.3, 0.4], e=[0.2, 0.5, 0.9]), r"^nu and e must broadcast against each other, "
                                             r"got shapes \(2,\) and \(3,\)"),
    (dict(g0=lambda nu: "x"), r"^g0\(nu\) must be an array of real numbers .*, got 'x' "
                              r"\(g0 at contact, for every nu\)$"),
    (dict(g0=lambda nu: -nu), rf"^g0\(nu\){AT} = -0.3 is out of range: each a finite number, "
                              r"0 < x \(g0 at contact, for every nu\)$"),
    (dict(g0=lambda nu: [True]), r"^g0\(nu\) must be an array of real numbers"),
    (dict(g0=lambda nu: np.ones(3)), r"^g0\(nu\) must have the shape of nu, \(\), got \(3,\)"),
    (dict(g0=_constant_g0(np.inf)), rf"^g0\(nu\){AT} = inf is out of range"),
    (dict(g0=len), r"^g0\(nu\) failed: TypeError\(.*\(g0 is called with an array of nu\)$"),
])
def test_a_bool_a_string_or_a_huge_int_is_not_a_number_here(limit, kw, said):
    with pytest.raises(theory.ParameterError, match=said):
        limit(**{"nu": 0.3, "e": 0.5, **kw})


@pytest.mark.parametrize("call, said", [
    (lambda: theory.g0_henderson("0.5"), rf"^nu{NOT_NUMBERS}'0.5' \(0 <= nu < 1, an area "
                                         r"fraction\)$"),
    (lambda: theory.g0_henderson(10**400),
     rf"^nu{AT} = 1\.000e\+400 is out of range: .*\(0 <= nu < 1"),
    (lambda: theory.g0_henderson(1.0), rf"^nu{AT} = 1.0 is out of range"),
    (lambda: theory.g0_henderson([0.5, True]), rf"^nu{NOT_NUMBERS}\[0.5, True\] \(0 <= nu < 1"),
    (lambda: theory.g0_verlet_levesque(-0.1), rf"^nu{AT} = -0.1 is out of range"),
    (lambda: theory.g0_verlet_levesque([[0.1, 0.2]] * 2 + [[0.1, np.nan]]), r"^nu\[2, 1\] = nan"),
    (lambda: theory.g0_boltzmann(True), rf"^nu{NOT_NUMBERS}True "),
    (lambda: theory.g0_boltzmann([0.1, np.inf]), r"^nu\[1\] = inf is out of range"),
    (lambda: theory.viscosity_dilute_elastic(10**400),
     rf"^T{AT} = 1\.000e\+400 is out of range: .*\(0 <= T < inf, a granular temperature\)$"),
    (lambda: theory.viscosity_dilute_elastic(-1.0), rf"^T{AT} = -1.0 is out of range"),
    (lambda: theory.viscosity_dilute_elastic([1.0, "2"]), rf"^T{NOT_NUMBERS}\[1.0, '2'\] "),
    (lambda: theory.viscosity_dilute_elastic(1.0, g0=0.0), rf"^g0{AT} = 0.0 is out of range: "
                                                           r".*\(0 < g0 < inf"),
    (lambda: theory.viscosity_enskog_elastic(1.0, nu="a", g0=1.0), rf"^nu{NOT_NUMBERS}'a' "),
    (lambda: theory.viscosity_enskog_elastic(np.nan, nu=0.3, g0=1.0), rf"^T{AT} = nan is out of"),
    (lambda: theory.viscosity_enskog_elastic(1.0, nu=0.3, g0=True), rf"^g0{NOT_NUMBERS}True "),
    (lambda: theory.viscosity_enskog_elastic(1.0, nu=0.3, g0=[2.0, False]), r"^g0 must be an "),
])
def test_the_helpers_name_a_bad_argument(call, said):
    with pytest.raises(theory.ParameterError, match=said):
        call()


def test_the_helpers_keep_a_number_a_number_and_an_array_its_shape():
    assert np.ndim(theory.g0_henderson(0.5)) == 0 and theory.g0_henderson(0.5) == 3.125
    assert theory.g0_henderson(np.full((2, 3), 0.5)).shape == (2, 3)
    assert theory.viscosity_dilute_elastic([1, 4], g0=[[1.0], [2.0]]).shape == (2, 2)
    assert isinstance(theory.full(nu=0.3, e=0.5).temperature, float)


def test_parameter_error_is_the_package_one():
    errors = pytest.importorskip("granshear.errors")
    assert theory.ParameterError is errors.ParameterError


def test_no_convergence_raises(monkeypatch):
    monkeypatch.setattr(theory, "_MAX_ITER", 1)
    with pytest.raises(ValueError, match="did not converge"):
        theory.dilute(e=[0.2, 0.5], nu=0.1)


# --- Radial distribution functions ----------------------------------------------------------


def test_g0_values():
    assert theory.g0_henderson(0.1) == pytest.approx(1.18056, abs=5e-6)
    assert theory.g0_henderson(0.5) == pytest.approx(3.125, rel=1e-15)
    assert theory.g0_henderson(0.6) == pytest.approx(4.6094, abs=5e-5)
    nu = np.array([[0.1, 0.5], [0.6, 0.8]])
    np.testing.assert_array_equal(theory.g0_boltzmann(nu), np.ones((2, 2)))
    vl = theory.g0_verlet_levesque(nu)
    np.testing.assert_allclose(vl, theory.g0_henderson(nu) - nu**3 / (128 * (1 - nu) ** 4))
    assert vl.shape == (2, 2) and np.all(vl < theory.g0_henderson(nu))
    assert set(theory.G0_FUNCTIONS) == {"henderson", "verlet_levesque", "boltzmann"}


def test_henderson_equation_of_state():
    nu = np.linspace(0.01, 0.89, 50)
    z = (1 + nu**2 / 8) / (1 - nu) ** 2
    np.testing.assert_allclose(1 + 2 * nu * theory.g0_henderson(nu), z, rtol=1e-14)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(limit=st.sampled_from([theory.dilute, theory.dense, theory.full]),
       nu=st.one_of(st.floats(1e-12, 0.9, exclude_max=True),
                    st.floats(-1.0, 2.0), st.sampled_from([1e-12, 0.8999999999])),
       e=st.one_of(st.floats(0.0, 1.0 - 1e-6, exclude_max=True),
                   st.floats(1.0 - 1e-6, 1.0), st.floats(-1.0, 2.0)),
       g0=st.sampled_from(sorted(theory.G0_FUNCTIONS)))
def test_every_theory_is_finite_or_a_named_error_over_its_whole_range(limit, nu, e, g0):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow of numpy's on the way either
        try:
            r = limit(nu=nu, e=e, g0=g0)
        except theory.ParameterError as err:
            assert re.match(r"^(nu|e) = ", str(err)), str(err)
            return
    assert np.all(np.isfinite([r.temperature, r.shear_stress, r.T11, r.T22]))
    assert r.temperature > 0 and r.shear_stress > 0
