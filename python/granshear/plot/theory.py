"""Figures that compare simulated stresses with the kinetic theory of :mod:`granshear.theory`.

They redraw Hopkins & Louge (1991) Figs. 6-12. Simulation results come as a pandas DataFrame,
or a list of dicts, with one row per run and the flat columns ``nu, e, L, seed`` and
``{kinetic,collisional,total}_T{11,12,21,22}`` (dimensionless by ``rho d^2 gamma^2``, with
optional ``*_err`` columns), ``anisotropy_uu, anisotropy_vv, anisotropy_uv`` (the last is
``-<uv> / (<uu> + <vv>)``) and ``steady``. Rows with ``steady`` false are left out.

The runs of one ``(nu, e, L)`` are seeds: each point is their mean, with the standard error
across seeds as its error bar (for a single seed, the run's own ``*_err`` value if there is one).
A requested ``nu`` (or ``L``) selects the rows within 5 % of it, because a run reports the area
fraction its whole number of disks really gives (``L`` = 20.82 is "21").

matplotlib and pandas are imported inside the functions. Each function draws on ``ax`` if given,
else on a new :class:`matplotlib.figure.Figure` (not managed by pyplot), and returns the Figure.
"""

# L (cell side) and T11 follow the paper's notation, not PEP 8 case rules.


from __future__ import annotations

from itertools import cycle

import numpy as np

from .. import theory as kinetic_theory
from ..checks import bool_option, real_option
from ..errors import ParameterError

__all__ = ["anisotropy_vs_e", "excursion_vs_L", "stresses_vs_e"]

_GROUP = ["nu", "e", "L"]
_MARKERS = "os^Dvp<>h*"
_RTOL = 0.05
# name, tensor column suffix, sign, label, colour
_STRESS = (
    ("T11", "T11", 1.0, "$T_{11}$", "C0"),
    ("T22", "T22", 1.0, "$T_{22}$", "C1"),
    ("mT21", "T21", -1.0, "$-T_{21}$", "C2"),
)
_ANISOTROPY = (
    ("uu", r"$\langle uu\rangle/\mathrm{tr}$", "C0"),
    ("vv", r"$\langle vv\rangle/\mathrm{tr}$", "C1"),
    ("uv", r"$-\langle uv\rangle/\mathrm{tr}$", "C2"),
)
_STRESS_UNIT = r"$/\,\rho d^2\gamma^2$"


def _limit(kind):
    """The theory for a ``kind`` of stress: dilute for kinetic, dense for collisional."""
    limits = {
        "kinetic": ("dilute", kinetic_theory.dilute),
        "collisional": ("dense", kinetic_theory.dense),
    }
    if not isinstance(kind, str) or kind not in limits:
        raise ParameterError(f"kind = {kind!r} is unknown: use 'kinetic' or 'collisional'")
    return limits[kind]


def _fraction(nu, why=""):
    """A requested area fraction, 0 < nu < 1."""
    return real_option("nu", nu, 0.0, 1.0, lo_open=True, why=" (an area fraction)" + why)


def _table(data, columns):
    """``data`` as a DataFrame of steady runs having ``columns``."""
    import pandas as pd

    df = data if isinstance(data, pd.DataFrame) else pd.DataFrame(list(data))
    missing = [c for c in [*_GROUP, *columns] if c not in df.columns]
    if missing:
        raise ValueError(f"simulation data lack the columns {missing}")
    if "steady" in df.columns:
        df = df[df["steady"].astype(bool)]
    return df


def _near(values, target):
    return np.isclose(values, target, rtol=_RTOL, atol=0.0)


def _select(df, *, nu=None, L=None):
    """Rows near ``nu`` and ``L`` (either may be None: all)."""
    keep = np.ones(len(df), dtype=bool)
    if nu is not None:
        keep &= _near(df["nu"], nu)
    if L is not None:
        keep &= _near(df["L"], L)
    if not keep.any():
        raise ValueError(
            f"no steady simulation rows with nu = {nu} and L = {L}; the data have "
            f"nu in {sorted(set(df['nu'].round(4)))}, L in {sorted(set(df['L']))}"
        )
    return df[keep]


def _seed_average(df, columns):
    """Mean and standard error across seeds of ``sign * df[column]`` per (nu, e, L).

    ``columns`` maps an output name to ``(column, sign)``. Returns a DataFrame with the
    group keys, ``name`` and ``name + "_err"``.
    """
    values = df[_GROUP].copy()
    for name, (column, sign) in columns.items():
        values[name] = sign * df[column]
        if f"{column}_err" in df.columns:
            values[f"{name}_own_err"] = df[f"{column}_err"]
    grouped = values.groupby(_GROUP, sort=True)
    out = grouped.size().rename("n_seeds").to_frame()
    for name in columns:
        out[name] = grouped[name].mean()
        err = grouped[name].std(ddof=1) / np.sqrt(grouped[name].count())
        if f"{name}_own_err" in values.columns:
            err = err.fillna(grouped[f"{name}_own_err"].mean())
        out[f"{name}_err"] = err.fillna(0.0)
    return out.reset_index()


def _axes(ax):
    if ax is None:
        from matplotlib.figure import Figure

        ax = Figure(figsize=(6.0, 4.5), layout="constrained").subplots()
    return ax.figure, ax


def _theory_e_grid(df):
    """Restitution values for theory curves: 0 to the largest simulated e (at least 0.95)."""
    return np.linspace(0.0, min(max(0.95, float(df["e"].max())), 0.99), 200)


def stresses_vs_e(data, *, nu, kind, L=None, theory=True, ax=None):
    """``T11``, ``T22`` and ``-T21`` against ``e`` at one area fraction (HL91 Figs. 6, 7, 9, 10).

    Parameters
    ----------
    data : pandas.DataFrame or list of dict
        Simulation results (see the module docstring).
    nu : float
        Area fraction; the theory curves are drawn at this value.
    kind : {"kinetic", "collisional"}
        Which part of the stress: kinetic, with the dilute theory (D2), or collisional, with the
        dense theory (E2), where ``T11 = T22`` (the ``T22`` curve is dashed over ``T11``).
    L : float, optional
        Cell side ``L/d``; by default every ``L`` in the data, one marker each.
    theory : bool, optional
        Draw the theory curves.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on.

    Returns
    -------
    matplotlib.figure.Figure
    """
    nu = _fraction(nu)
    limit_name, limit = _limit(kind)
    if L is not None:
        L = real_option("L", L, 0.0, lo_open=True, why=" (the cell side L/d; None: every L)")
    theory = bool_option("theory", theory)
    columns = {name: (f"{kind}_{suffix}", sign) for name, suffix, sign, _, _ in _STRESS}
    df = _select(_table(data, [c for c, _ in columns.values()]), nu=nu, L=L)
    avg = _seed_average(df, columns)
    fig, ax = _axes(ax)
    if theory:
        e = _theory_e_grid(df)
        res = limit(nu=nu, e=e)
        curves = {"T11": res.T11, "T22": res.T22, "mT21": res.shear_stress}
        for name, _, _, label, color in _STRESS:
            dashed = kind == "collisional" and name == "T22"
            ax.plot(
                e,
                curves[name],
                color=color,
                ls="--" if dashed else "-",
                label=f"{label} ({limit_name} theory)",
            )
    for marker, (L_d, group) in zip(cycle(_MARKERS), avg.groupby("L")):
        for name, _, _, label, color in _STRESS:
            ax.errorbar(
                group["e"].to_numpy(),
                group[name].to_numpy(),
                yerr=group[f"{name}_err"].to_numpy(),
                fmt=marker,
                color=color,
                mfc="none",
                label=f"{label}, L/d = {L_d:.3g}",
            )
    ax.set_xlabel("coefficient of restitution $e$")
    ax.set_ylabel(f"{kind} stress {_STRESS_UNIT}")
    ax.set_title(f"{kind} stresses, $\\nu$ = {nu:g}")
    ax.set_ylim(bottom=0.0)
    ax.legend(fontsize="small")
    return fig


def anisotropy_vs_e(data, *, nu=None, theory=True, ax=None):
    """Second-moment anisotropy against ``e`` (HL91 Fig. 8).

    The fractions ``<uu>``, ``<vv>`` and ``-<uv>`` of ``<uu> + <vv>``, with the dilute theory,
    where they depend on ``e`` only (THEORY.md section 3).

    Parameters
    ----------
    data : pandas.DataFrame or list of dict
        Simulation results (see the module docstring).
    nu : float, optional
        Area fraction; by default every ``nu`` in the data, one marker per ``(nu, L)``.
    theory : bool, optional
        Draw the dilute-theory curves.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if nu is not None:
        nu = _fraction(nu, " (None: every nu)")
    theory = bool_option("theory", theory)
    columns = {name: (f"anisotropy_{name}", 1.0) for name, _, _ in _ANISOTROPY}
    df = _select(_table(data, [c for c, _ in columns.values()]), nu=nu)
    avg = _seed_average(df, columns)
    fig, ax = _axes(ax)
    if theory:
        e = _theory_e_grid(df)
        # independent of nu and g0
        fractions = kinetic_theory.dilute(nu=0.1, e=e).anisotropy
        for i, (_, label, color) in enumerate(_ANISOTROPY):
            ax.plot(e, fractions[:, i], color=color, label=f"{label} (dilute theory)")
    for marker, ((nu_run, L_d), group) in zip(cycle(_MARKERS), avg.groupby(["nu", "L"])):
        for name, label, color in _ANISOTROPY:
            ax.errorbar(
                group["e"].to_numpy(),
                group[name].to_numpy(),
                yerr=group[f"{name}_err"].to_numpy(),
                fmt=marker,
                color=color,
                mfc="none",
                label=f"{label}, $\\nu$ = {nu_run:.3g}, L/d = {L_d:.3g}",
            )
    ax.set_xlabel("coefficient of restitution $e$")
    ax.set_ylabel(r"fraction of $\langle uu\rangle + \langle vv\rangle$")
    ax.set_ylim(0.0, 1.0)
    ax.legend(fontsize="small")
    return fig


def excursion_vs_L(data, *, nu, kind, ax=None):
    """Relative excursion of the simulated stresses from the theory against ``L/d``.

    ``(sim - theory) / theory`` of ``T11``, ``T22`` and ``-T21``, one marker per ``e``
    (HL91 Figs. 11, 12). The theory is evaluated at each run's own ``nu`` and ``e``: the dilute
    limit for ``kind = "kinetic"``, the dense limit for ``kind = "collisional"``.

    Parameters
    ----------
    data : pandas.DataFrame or list of dict
        Simulation results (see the module docstring).
    nu : float
        Area fraction.
    kind : {"kinetic", "collisional"}
        Which part of the stress.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on.

    Returns
    -------
    matplotlib.figure.Figure
    """
    nu = _fraction(nu)
    limit_name, limit = _limit(kind)
    columns = {name: (f"{kind}_{suffix}", sign) for name, suffix, sign, _, _ in _STRESS}
    df = _select(_table(data, [c for c, _ in columns.values()]), nu=nu)
    avg = _seed_average(df, columns)
    res = limit(nu=avg["nu"].to_numpy(), e=avg["e"].to_numpy())
    reference = {"T11": res.T11, "T22": res.T22, "mT21": res.shear_stress}
    fig, ax = _axes(ax)
    ax.axhline(0.0, color="k", lw=0.8)
    for marker, (e, group) in zip(cycle(_MARKERS), avg.groupby("e")):
        rows = group.index.to_numpy()
        for name, _, _, label, color in _STRESS:
            ref = reference[name][rows]
            ax.errorbar(
                group["L"].to_numpy(),
                group[name].to_numpy() / ref - 1.0,
                yerr=group[f"{name}_err"].to_numpy() / np.abs(ref),
                fmt=f"{marker}-",
                color=color,
                mfc="none",
                lw=0.8,
                label=f"{label}, e = {e:g}",
            )
    from matplotlib.ticker import NullLocator

    ax.set_xscale("log")  # the classic cells double in size: 21, 42, 83, 167
    cells = np.unique(avg["L"].to_numpy())
    ax.set_xticks(cells, [f"{c:.0f}" for c in cells])
    ax.xaxis.set_minor_locator(NullLocator())
    ax.set_xlabel("cell size $L/d$")
    ax.set_ylabel(f"(sim $-$ {limit_name} theory) / theory")
    ax.set_title(f"{kind} stresses, $\\nu$ = {nu:g}")
    ax.legend(fontsize="small", ncols=2)
    return fig
