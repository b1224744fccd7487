"""Figures of a size study (:func:`granshear.size_study`): stresses, microstructure and bands
against L/d, in the manner of Hopkins & Louge (1991) Figs. 11-13 extended to larger cells; the
band amplitude per period; and a snapshot of a large cell coloured by its mean-flow deviation.

The first three take ``SizeStudy.table`` (mean and standard error over seeds per (nu, e, L)),
``band_history`` takes ``SizeStudy.history``. matplotlib is imported inside the functions; each
returns a :class:`matplotlib.figure.Figure` (not managed by pyplot) and, given ``path``, saves
it as a PNG.
"""

from __future__ import annotations

import math

import numpy as np

from .. import _core
from ..bands import BAND_THRESHOLD
from ..checks import array_option, int_option, path_option, real_option
from ..errors import ParameterError
from ..measure import ProfileMeasure

__all__ = ["stresses_vs_size", "microstructure_vs_size", "bands_vs_size", "band_history",
           "profile_snapshot"]

_MARKERS = "os^Dvp<>h*"


def _figure(ncols: int, nrows: int = 1, width: float = 4.2, height: float = 3.6):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * ncols, height * nrows), layout="constrained")
    axes = np.atleast_2d(fig.subplots(nrows, ncols, squeeze=False))
    return fig, axes


def _styles(table):
    """(nu, e) -> (colour, marker): a colour per e, a marker per nu."""
    es = sorted(table["e"].unique())
    nus = sorted(table["nu_requested"].unique())
    return {(nu, e): (f"C{es.index(e) % 10}", _MARKERS[nus.index(nu) % len(_MARKERS)])
            for nu in nus for e in es}


def _series(ax, table, q: str, *, sign: float = 1.0, label_fmt="nu = {nu:g}, e = {e:g}",
            linestyle="-", filled=True, label_suffix=""):
    styles = _styles(table)
    for (nu, e), g in table.groupby(["nu_requested", "e"], sort=True):
        if f"{q}_mean" not in g:
            continue
        g = g.sort_values("L")
        m = sign * g[f"{q}_mean"].to_numpy(dtype=float)
        s = g[f"{q}_sem"].to_numpy(dtype=float)
        if not np.isfinite(m).any():
            continue
        colour, marker = styles[(nu, e)]
        ax.errorbar(g["L"], m, yerr=np.where(np.isfinite(s), s, 0.0), color=colour,
                    marker=marker, linestyle=linestyle, capsize=2,
                    markerfacecolor=colour if filled else "white",
                    label=label_fmt.format(nu=nu, e=e) + label_suffix)


def _finish(fig, axes, path, sizes=()):
    from matplotlib.ticker import NullFormatter

    for ax in np.ravel(axes):
        ax.set_xscale("log")
        if len(sizes):
            # The paper's cells by their rounded names (21, 42, 83, 167), the rest as they are.
            ax.set_xticks(sizes, labels=[f"{x:.0f}" for x in sizes], rotation=45)
            ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("L / d")
        ax.grid(True, which="both", alpha=0.3)
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def stresses_vs_size(table, *, path=None):
    """Total T11 and T22, total -T21, and the kinetic T11 against the imposed (solid) and the
    measured (dashed, open) profile, against L/d (log x), one line per (nu, e)."""
    path_option("path", path, none="not saved")
    fig, axes = _figure(3)
    a, b, c = axes[0]
    _series(a, table, "total_T11", label_suffix=": T11")
    _series(a, table, "total_T22", linestyle=":", filled=False, label_suffix=": T22")
    a.set_ylabel(r"$T_{11}$ (solid), $T_{22}$ (dotted)  $/\,\rho d^2\gamma^2$")
    _series(b, table, "total_T21", sign=-1.0)
    b.set_ylabel(r"$-T_{21}\,/\,\rho d^2\gamma^2$")
    _series(c, table, "kinetic_T11", label_suffix=": imposed")
    _series(c, table, "profile_kinetic_T11", linestyle="--", filled=False,
            label_suffix=": measured")
    c.set_ylabel(r"kinetic $T_{11}\,/\,\rho d^2\gamma^2$")
    c.set_title("imposed (solid) / measured (dashed) profile", fontsize=9)
    for ax in (a, b, c):
        ax.set_yscale("log")
    b.legend(fontsize=7)
    return _finish(fig, axes, path, sorted(table["L"].unique()))


def microstructure_vs_size(table, *, path=None):
    """The dominant wavelength lambda/d and the peak height <F^2>max of the concentration
    spectrum against L/d (log-log), one line per (nu, e)."""
    path_option("path", path, none="not saved")
    fig, axes = _figure(2)
    a, b = axes[0]
    _series(a, table, "spectrum_lambda_d")
    a.set_ylabel(r"$\lambda / d$")
    _series(b, table, "spectrum_F2max")
    b.set_ylabel(r"$\langle F^2\rangle_{max}$")
    for ax in (a, b):
        ax.set_yscale("log")
    a.legend(fontsize=7)
    return _finish(fig, axes, path, sorted(table["L"].unique()))


def bands_vs_size(table, *, path=None):
    """Left: the band ratio (largest mode amplitude over its random level) against L/d, with
    the band threshold. Right: the velocity band amplitude in gamma d (solid) and its random
    level (dotted)."""
    path_option("path", path, none="not saved")
    fig, axes = _figure(2)
    a, b = axes[0]
    _series(a, table, "band_ratio")
    a.axhline(BAND_THRESHOLD, color="0.3", linestyle="--", label=f"band: > {BAND_THRESHOLD:g}")
    a.set_ylabel("band amplitude / random level")
    _series(b, table, "band_u")
    _series(b, table, "band_u_noise", linestyle=":", filled=False, label_suffix=": random")
    b.set_ylabel(r"band amplitude of $u - u_{imposed}$  ($\gamma d$)")
    for ax in (a, b):
        ax.set_yscale("log")
    a.legend(fontsize=7)
    return _finish(fig, axes, path, sorted(table["L"].unique()))


def band_history(history, *, path=None):
    """Per (nu, e): the band ratio (top) and the kinetic T11 against the imposed profile
    (bottom) against the period, one line per L/d (mean over seeds)."""
    path_option("path", path, none="not saved")
    from matplotlib import colormaps

    combos = sorted({(r.nu_requested, r.e) for r in history.itertuples()}) or [(math.nan,) * 2]
    fig, axes = _figure(len(combos), 2, width=3.6, height=3.0)
    sizes = sorted(history["L"].unique()) if len(history) else []
    cmap = colormaps["viridis"]
    for col, (nu, e) in enumerate(combos):
        top, bottom = axes[0, col], axes[1, col]
        h = history[(history["nu_requested"] == nu) & (history["e"] == e)]
        for L, g in h.groupby("L", sort=True):
            m = g.groupby("period")[["band_ratio", "kinetic_T11_imposed"]].mean()
            colour = cmap(sizes.index(L) / max(len(sizes) - 1, 1))
            top.plot(m.index, m["band_ratio"], marker="o", color=colour, label=f"L/d = {L:g}")
            bottom.plot(m.index, m["kinetic_T11_imposed"], marker="o", color=colour)
        top.axhline(BAND_THRESHOLD, color="0.3", linestyle="--")
        top.set_yscale("log")
        top.set_title(f"nu = {nu:g}, e = {e:g}", fontsize=10)
        top.set_ylabel("band amplitude / random level")
        bottom.set_ylabel(r"kinetic $T_{11}$ (imposed)")
        bottom.set_xlabel("period")
        for ax in (top, bottom):
            ax.grid(True, alpha=0.3)
        if col == 0 and sizes:
            top.legend(fontsize=7)
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


#: Above this many disks the snapshot shows the mean over FIELD_CELLS^2 square cells.
FIELD_FROM_DISKS = 50_000
FIELD_CELLS = 200


def profile_snapshot(positions, velocities, L: float, *, gamma: float = 1.0, strips=None,
                     path=None, title: str | None = None):
    """The disks of one state coloured by their velocity deviation from the imposed profile,
    u - u_imposed = c_x - gamma (y - L/2) (in gamma d), beside its strip average against y
    (a shear band shows as a wave across the cell).

    Parameters
    ----------
    positions, velocities : array_like, shape (J, 2)
        Disk centres (taken modulo L) and lab-frame velocities.
    L : float
        Side of the cell in d.
    gamma : float
        Shear rate.
    strips : int, optional
        Strips of the profile panel (default: the profile measurement's, one per 2 d and at
        least 7).
    """
    path_option("path", path, none="not saved")
    from matplotlib.colors import TwoSlopeNorm

    L = real_option("L", L, 0.0, lo_open=True, why=" (the side of the cell, in d)")
    gamma = real_option("gamma", gamma, 0.0, lo_open=True, why=" (the shear rate)")
    pos = np.mod(array_option("positions", positions, shape=(None, 2),
                              why=" (disk centres, in d)"), L)
    if len(pos) == 0:
        raise ParameterError("positions holds no disk: a snapshot needs J >= 1 disks")
    vel = array_option("velocities", velocities, shape=(len(pos), 2),
                       why=" (lab-frame disk velocities, one per position)")
    n = (ProfileMeasure().resolved_strips(L) if strips is None
         else int_option("strips", strips, 1, _core.PROFILE_MAX_STRIPS))
    du = (vel[:, 0] - gamma * (pos[:, 1] - L / 2)) / gamma
    j = np.minimum((pos[:, 1] / L * n).astype(int), n - 1)
    counts = np.bincount(j, minlength=n)
    with np.errstate(invalid="ignore", divide="ignore"):
        profile = np.bincount(j, weights=du, minlength=n) / counts
    y = (np.arange(n) + 0.5) * L / n

    from matplotlib.figure import Figure

    fig = Figure(figsize=(9.5, 6.0), layout="constrained")
    ax, side = fig.subplots(1, 2, gridspec_kw={"width_ratios": [3, 1]}, sharey=True)
    if len(pos) <= FIELD_FROM_DISKS:
        lim = float(np.percentile(np.abs(du), 99)) or 1.0
        points = 6.0 * 72 * 0.8 / L  # a disk's diameter in points, about
        art = ax.scatter(pos[:, 0], pos[:, 1], c=du, s=max(points**2, 0.02), cmap="RdBu_r",
                         norm=TwoSlopeNorm(0.0, -lim, lim), linewidths=0, rasterized=True)
        label = r"$u - u_{imposed}$  ($\gamma d$)"
    else:
        # Too many disks to see one by one: the mean of u - u_imposed over square cells.
        edges = np.linspace(0.0, L, FIELD_CELLS + 1)
        total, _, _ = np.histogram2d(pos[:, 0], pos[:, 1], bins=(edges, edges), weights=du)
        count, _, _ = np.histogram2d(pos[:, 0], pos[:, 1], bins=(edges, edges))
        with np.errstate(invalid="ignore", divide="ignore"):
            field = total / count
        lim = float(np.nanpercentile(np.abs(field), 99)) or 1.0
        art = ax.imshow(field.T, origin="lower", extent=(0, L, 0, L), cmap="RdBu_r",
                        norm=TwoSlopeNorm(0.0, -lim, lim), interpolation="nearest")
        label = (r"$u - u_{imposed}$  ($\gamma d$), mean over cells of "
                 f"{L / FIELD_CELLS:.3g} d")
    fig.colorbar(art, ax=side, label=label)
    ax.set_xlim(0, L)
    ax.set_ylim(0, L)
    ax.set_aspect("equal")
    ax.set_xlabel("x / d")
    ax.set_ylabel("y / d")
    if title:
        ax.set_title(title)
    side.plot(profile, y, color="C3")
    side.axvline(0.0, color="0.4", linewidth=0.8)
    side.set_xlabel(r"strip mean of $u - u_{imposed}$  ($\gamma d$)")
    side.grid(True, alpha=0.3)
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig
