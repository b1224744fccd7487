"""Tests of granshear.plot.theory on synthetic simulation tables."""

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
pd = pytest.importorskip("pandas")
matplotlib.use("Agg")

from granshear import theory  # noqa: E402
from granshear.plot import theory as plot_theory  # noqa: E402

E_VALUES = (0.2, 0.5, 0.9)
L_VALUES = (20.82, 41.63)
# A run reports the area fraction its whole number of disks gives: 0.0996 for "0.1".
NU_RUN = {0.1: 0.0996, 0.6: 0.6012}
SEED_OFFSETS = (-0.02, 0.0, 0.02)  # relative offsets of the three seeds: mean offset 0


def _excess(cell):
    """Synthetic relative excess over the theory, growing with the cell size L/d as in HL91."""
    return 1e-3 * cell


def _rows():
    rows = []
    for nu in NU_RUN.values():
        for e in E_VALUES:
            kin = theory.dilute(nu=nu, e=e)
            col = theory.dense(nu=nu, e=e)
            for cell in L_VALUES:
                for seed, offset in enumerate(SEED_OFFSETS):
                    f = 1.0 + _excess(cell) + offset
                    row = {
                        "nu": nu,
                        "e": e,
                        "L": cell,
                        "seed": seed,
                        "n_disks": 100,
                        "steady": True,
                        "temperature": f * kin.temperature,
                    }
                    for part, res in (("kinetic", kin), ("collisional", col)):
                        for (i, j), name in np.ndenumerate([["T11", "T12"], ["T21", "T22"]]):
                            row[f"{part}_{name}"] = f * res.stress[i, j]
                            row[f"{part}_{name}_err"] = 0.01
                    for name in ("T11", "T12", "T21", "T22"):
                        row[f"total_{name}"] = row[f"kinetic_{name}"] + row[f"collisional_{name}"]
                    for k, name in enumerate(("uu", "vv", "uv")):
                        row[f"anisotropy_{name}"] = kin.anisotropy[k] * (1.0 + offset)
                    rows.append(row)
    # A run without a steady state (e = 1) must be left out.
    rows.append({**rows[0], "e": 1.0, "steady": False, "kinetic_T11": 1e9})
    return rows


@pytest.fixture
def data():
    return pd.DataFrame(_rows())


def _save(fig, tmp_path):
    path = tmp_path / "fig.png"
    fig.savefig(path)
    assert path.stat().st_size > 1000


def test_stresses_vs_e_kinetic(data, tmp_path):
    fig = plot_theory.stresses_vs_e(data, nu=0.1, kind="kinetic")
    ax = fig.axes[0]
    # 3 theory curves, and per L one errorbar (a line and a collection) per component
    assert len(ax.containers) == 3 * len(L_VALUES)
    assert len(ax.collections) == 3 * len(L_VALUES)
    assert len(ax.lines) == 3 + 3 * len(L_VALUES)
    assert "restitution" in ax.get_xlabel() and "kinetic stress" in ax.get_ylabel()
    theory_labels = [ln.get_label() for ln in ax.lines if "theory" in ln.get_label()]
    assert len(theory_labels) == 3 and all("dilute" in s for s in theory_labels)
    # The points are the seed means: the theory at the run's nu times (1 + excess)
    first = ax.containers[0]  # T11 at L = 20.82
    expected = theory.dilute(nu=NU_RUN[0.1], e=np.array(E_VALUES)).T11 * (1 + _excess(20.82))
    np.testing.assert_allclose(first.lines[0].get_ydata(), expected, rtol=1e-12)
    np.testing.assert_allclose(first.lines[0].get_xdata(), E_VALUES)
    # e = 1 (not steady) is not drawn
    assert max(max(c.lines[0].get_xdata()) for c in ax.containers) == 0.9
    _save(fig, tmp_path)


def test_error_bars_are_standard_errors_across_seeds(data):
    fig = plot_theory.stresses_vs_e(data, nu=0.1, kind="kinetic", L=21, theory=False)
    ax = fig.axes[0]
    assert len(ax.containers) == 3 and len(ax.lines) == 3
    segments = ax.containers[2].lines[2][0].get_segments()  # -T21
    half_bars = np.array([(s[1, 1] - s[0, 1]) / 2 for s in segments])
    mt21 = theory.dilute(nu=NU_RUN[0.1], e=np.array(E_VALUES)).shear_stress
    expected = mt21 * np.std(SEED_OFFSETS, ddof=1) / np.sqrt(len(SEED_OFFSETS))
    np.testing.assert_allclose(half_bars, expected, rtol=1e-10)


def test_single_seed_uses_the_runs_own_error(data):
    one = data[data["seed"] == 0]
    fig = plot_theory.stresses_vs_e(one, nu=0.1, kind="kinetic", L=21, theory=False)
    segments = fig.axes[0].containers[0].lines[2][0].get_segments()
    np.testing.assert_allclose([(s[1, 1] - s[0, 1]) / 2 for s in segments], 0.01)


def test_stresses_vs_e_collisional_from_a_list_of_dicts(tmp_path):
    fig = plot_theory.stresses_vs_e(_rows(), nu=0.6, kind="collisional", L=41.63)
    ax = fig.axes[0]
    assert len(ax.containers) == 3 and len(ax.lines) == 3 + 3
    assert "collisional stress" in ax.get_ylabel()
    curves = [ln for ln in ax.lines if "dense theory" in ln.get_label()]
    assert len(curves) == 3
    # T11 = T22 in the dense limit
    np.testing.assert_allclose(curves[0].get_ydata(), curves[1].get_ydata(), rtol=1e-14)
    assert curves[1].get_linestyle() == "--"
    _save(fig, tmp_path)


def test_draws_on_a_given_axes(data):
    from matplotlib.figure import Figure

    fig = Figure()
    ax = fig.subplots()
    assert plot_theory.stresses_vs_e(data, nu=0.1, kind="kinetic", ax=ax) is fig
    assert len(ax.lines) == 9


def test_anisotropy_vs_e(data, tmp_path):
    fig = plot_theory.anisotropy_vs_e(data, nu=0.1)
    ax = fig.axes[0]
    assert len(ax.containers) == 3 * len(L_VALUES)
    assert len(ax.lines) == 3 + 3 * len(L_VALUES)
    assert "restitution" in ax.get_xlabel() and "fraction" in ax.get_ylabel()
    np.testing.assert_allclose(
        ax.containers[0].lines[0].get_ydata(),
        theory.dilute(nu=0.1, e=np.array(E_VALUES)).anisotropy[:, 0],
    )
    _save(fig, tmp_path)
    every_nu = plot_theory.anisotropy_vs_e(data, theory=False).axes[0]
    assert len(every_nu.containers) == 3 * len(L_VALUES) * len(NU_RUN)
    assert len(every_nu.lines) == 3 * len(L_VALUES) * len(NU_RUN)


@pytest.mark.parametrize("kind, nu", [("kinetic", 0.1), ("collisional", 0.6)])
def test_excursion_vs_cell_size(data, tmp_path, kind, nu):
    fig = plot_theory.excursion_vs_L(data, nu=nu, kind=kind)
    ax = fig.axes[0]
    assert len(ax.containers) == 3 * len(E_VALUES)
    assert len(ax.lines) == 3 * len(E_VALUES) + 1  # and the zero line
    assert ax.get_xlabel() == "cell size $L/d$" and "theory" in ax.get_ylabel()
    assert ax.get_xscale() == "log"
    for container in ax.containers:
        line = container.lines[0]
        np.testing.assert_allclose(line.get_xdata(), L_VALUES)
        np.testing.assert_allclose(
            line.get_ydata(), [_excess(cell) for cell in L_VALUES], atol=1e-12
        )
    _save(fig, tmp_path)


def test_bad_arguments(data):
    with pytest.raises(ValueError, match="kind = 'total'"):
        plot_theory.stresses_vs_e(data, nu=0.1, kind="total")
    with pytest.raises(ValueError, match="no steady simulation rows"):
        plot_theory.stresses_vs_e(data, nu=0.3, kind="kinetic")
    with pytest.raises(ValueError, match="lack the columns"):
        plot_theory.excursion_vs_L(data.drop(columns="kinetic_T22"), nu=0.1, kind="kinetic")


@pytest.mark.parametrize("draw, words", [
    (lambda d: plot_theory.stresses_vs_e(d, nu="0.1", kind="kinetic"), r"^nu = '0.1' must be a"),
    (lambda d: plot_theory.stresses_vs_e(d, nu=10**400, kind="kinetic"), r"^nu = 1\S+ is out"),
    (lambda d: plot_theory.stresses_vs_e(d, nu=True, kind="kinetic"), r"^nu = True must be a"),
    (lambda d: plot_theory.stresses_vs_e(d, nu=float("nan"), kind="kinetic"), r"^nu = nan is"),
    (lambda d: plot_theory.stresses_vs_e(d, nu=0.1, kind=["kinetic"]), r"^kind = \['kinetic'\]"),
    (lambda d: plot_theory.stresses_vs_e(d, nu=0.1, kind="total"), r"^kind = 'total'"),
    (lambda d: plot_theory.stresses_vs_e(d, nu=0.1, kind="kinetic", L="20.82"),
     r"^L = '20.82' must be a number"),
    (lambda d: plot_theory.stresses_vs_e(d, nu=0.1, kind="kinetic", L=10**400),
     r"^L = 1\S+ is out of range"),
    (lambda d: plot_theory.stresses_vs_e(d, nu=0.1, kind="kinetic", theory="no"),
     r"^theory = 'no' must be True or False"),
    (lambda d: plot_theory.anisotropy_vs_e(d, nu=10**400), r"^nu = 1\S+ is out of range"),
    (lambda d: plot_theory.anisotropy_vs_e(d, nu="a"), r"^nu = 'a' must be a number"),
    (lambda d: plot_theory.anisotropy_vs_e(d, theory="no"), r"^theory = 'no' must be True"),
    (lambda d: plot_theory.excursion_vs_L(d, nu=10**400, kind="kinetic"), r"^nu = 1\S+ is"),
    (lambda d: plot_theory.excursion_vs_L(d, nu=-1, kind="kinetic"), r"^nu = -1 is out of"),
    (lambda d: plot_theory.excursion_vs_L(d, nu=0.1, kind=5), r"^kind = 5 is unknown"),
])
def test_bad_numbers_are_named(data, draw, words):
    from granshear.errors import ParameterError

    with pytest.raises(ParameterError, match=words):
        draw(data)
