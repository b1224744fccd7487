"""Pictures of the microstructure: a snapshot of the disks and its power spectrum.

matplotlib is imported inside the functions, so granshear runs without it. Each function returns
its Figure and, given ``path``, also saves it as a PNG.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..checks import array_option, check_numbers, path_option, real_option
from ..errors import ParameterError
from ..spectrum import Spectrum

__all__ = ["snapshot", "spectrum", "sliding_images", "MAX_WINDOW_CELLS"]

#: The widest window of `sliding_images`, in cell sides: a snapshot spans 1, an animation at
#: most 3 (margin <= 1); the images, and the time, grow as its square.
MAX_WINDOW_CELLS = 10


def sliding_images(positions, L: float, offset: float, diameters, lo: float, hi: float):
    """Every Lees-Edwards image of the disks that reaches into the window [lo, hi)^2.

    The images of a disk at r are r + n a1 + m a2 with a1 = (L, 0) and a2 = (D, L), D the
    offset (SPEC section 2): the row of cells above slides by +D, the one below by -D.
    ``positions`` is (n, 2), ``diameters`` (n,) in 0 < d <= L (None: all 1), and the window
    0 < hi - lo <= MAX_WINDOW_CELLS L; else a ParameterError.

    Returns
    -------
    centres (n, 2), diameters (n,), ``own`` (n,) bool: True for the disks in the cell itself,
    and ``disk`` (n,): the index of the disk each image is of.
    """
    side = real_option("L", L, 0.0, lo_open=True, why=" (the side of the cell, in d)")
    offset = real_option("offset", offset, -math.inf, why=" (the Lees-Edwards offset D, in d)")
    lo = real_option("lo", lo, -math.inf, why=" (the window's lower edge, in d)")
    hi = real_option("hi", hi, -math.inf, why=" (the window's upper edge, in d)")
    if not 0.0 < hi - lo <= MAX_WINDOW_CELLS * side:
        raise ParameterError(f"lo = {lo!r}, hi = {hi!r}: the window [lo, hi) must have "
                             f"0 < hi - lo <= {MAX_WINDOW_CELLS} L = {MAX_WINDOW_CELLS * side:g}"
                             " (its width in d; L the side of the cell)")
    positions = array_option("positions", positions, shape=(None, 2),
                             why=" (disk centres, in d)") % side
    sizes = np.ones(len(positions)) if diameters is None else array_option(
        "diameters", diameters, shape=(len(positions),), lo=0.0, hi=side, lo_open=True,
        why=" (disk diameters, in d, none wider than the cell)")
    reach = 0.5 * (sizes.max() if len(sizes) else 1.0)
    offset %= side
    centres, radii, own, disk = [], [], [], []
    index = np.arange(len(positions))
    for m in range(math.floor((lo - reach) / side) - 1, math.ceil((hi + reach) / side) + 1):
        slide = m * offset
        for n in range(math.floor((lo - reach - slide) / side) - 1,
                       math.ceil((hi + reach - slide) / side) + 1):
            image = positions + np.array([n * side + slide, m * side])
            keep = np.all((image > lo - reach) & (image < hi + reach), axis=1)
            centres.append(image[keep])
            radii.append(sizes[keep])
            own.append(np.full(int(keep.sum()), m == 0 and n == 0))
            disk.append(index[keep])
    return (np.concatenate(centres), np.concatenate(radii), np.concatenate(own),
            np.concatenate(disk))


def snapshot(
    positions: np.ndarray,
    L: float,
    *,
    offset: float = 0.0,
    diameters=None,
    values=None,
    cmap=None,
    value_range: Sequence[float] | None = None,
    label: str | None = None,
    ax=None,
    path=None,
    title: str | None = None,
):
    """Draw the disks of one snapshot in the periodic cell, with the direction of shear.

    Disks of diameter d = 1 are drawn to scale. A disk cut by the border of the cell also
    appears on the other side: shifted by L across the left and right borders, and by (-/+ D,
    -/+ L) across the top and bottom ones, where D is the Lees-Edwards offset (SPEC.md section
    2). Arrows above and below the cell show the top boundary moving right and the bottom one
    moving left.

    Parameters
    ----------
    positions : array_like, shape (J, 2)
        Disk centres (x, y) in d; taken modulo L.
    L : float
        Side of the periodic cell, in d.
    offset : float, optional
        Lees-Edwards offset D in d: the row of images above the cell is shifted by +D in x.
    diameters : array_like, shape (J,), optional
        Disk diameters in d (default: all 1).
    values : array_like, shape (J,), optional
        A number per disk (a speed, an order parameter, ...): each disk and its images are
        filled by it through ``cmap`` (default "viridis"), over ``value_range`` (default the
        values' own), with a colour bar named ``label``. Without it the disks are grey.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new figure is made when None.
    path : str or path-like, optional
        Save the figure there as a PNG.
    title : str, optional
        Axes title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    path_option("path", path, none="not saved")
    side = real_option("L", L, 0.0, lo_open=True, why=" (the side of the cell, in d)")
    offset = real_option("offset", offset, -math.inf, why=" (the Lees-Edwards offset D, in d)")
    if value_range is not None:
        value_range = check_numbers("value_range", value_range, " (lo, hi) of the colour scale")
        if len(value_range) != 2 or not all(map(math.isfinite, value_range)):
            raise ParameterError(f"value_range = {value_range} must be two finite numbers "
                                 "(lo, hi)")
    positions = array_option("positions", positions, shape=(None, 2),
                             why=" (disk centres, in d)")
    if values is not None:
        values = array_option("values", values, shape=(len(positions),),
                              why=" (a number per disk, its colour)")
    images, sizes, _, disk = sliding_images(positions, side, offset, diameters, 0.0, side)
    import matplotlib.pyplot as plt
    from matplotlib.collections import EllipseCollection
    from matplotlib.patches import Rectangle

    if ax is None:
        fig, ax = plt.subplots(figsize=(6.0, 6.6))
    else:
        fig = ax.figure
    border = Rectangle((0.0, 0.0), side, side, fill=False, edgecolor="black", linewidth=1.2)
    ax.add_patch(border)
    disks = EllipseCollection(
        widths=sizes,
        heights=sizes,
        angles=0.0,
        units="xy",
        offsets=images,
        offset_transform=ax.transData,
        facecolors="0.55",
        edgecolors="0.15",
        linewidths=0.3,
    )
    if values is not None:
        disks.set_array(values[disk])
        disks.set_cmap(cmap or "viridis")
        lo, hi = value_range if value_range is not None else (values.min(), values.max())
        disks.set_clim(lo, hi)
    ax.add_collection(disks)
    disks.set_clip_path(border)  # after add_collection, which clips to the axes
    if values is not None:
        fig.colorbar(disks, ax=ax, label=label, shrink=0.8)
    margin = 0.09 * side
    arrow = {"arrowstyle": "-|>", "linewidth": 1.5, "color": "black", "mutation_scale": 15}
    ax.annotate(
        "",
        xy=(0.7 * side, side + margin / 2),
        xytext=(0.3 * side, side + margin / 2),
        arrowprops=arrow,
        annotation_clip=False,
    )
    ax.annotate(
        "",
        xy=(0.3 * side, -margin / 2),
        xytext=(0.7 * side, -margin / 2),
        arrowprops=arrow,
        annotation_clip=False,
    )
    ax.set_xlim(-0.02 * side, 1.02 * side)
    ax.set_ylim(-margin, side + margin)
    ax.set_aspect("equal")
    ax.set_xlabel("x / d")
    ax.set_ylabel("y / d")
    if title is not None:
        ax.set_title(title)
    if path is not None:
        fig.savefig(path, dpi=150, bbox_inches="tight")
    return fig


def spectrum(spec, *, zoom: float | None = None, path=None):
    """Contours of the power spectrum <F^2>: the whole frequency square and a zoom on its peak.

    The left panel covers every frequency of the grid (|f_x d|, |f_y d| <= 1/(2a)) with filled
    contours on a logarithmic scale, from <F^2>max / 1000 up. The right panel shows
    |f_x d|, |f_y d| <= ``zoom`` with contour lines at 1/8, 1/4 (bold), 1/2 and 3/4 of
    <F^2>max, the peak marked (both of its symmetric copies) and the cells of the A_0.25 area
    shaded.

    Parameters
    ----------
    spec : granshear.spectrum.Spectrum
        The spectrum to draw.
    zoom : float, optional
        Half-width of the zoomed window in 1/d; default 3 / (lambda/d), clipped to the grid.
    path : str or path-like, optional
        Save the figure there as a PNG.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if not isinstance(spec, Spectrum):
        raise ParameterError(f"spec = {spec!r} must be a granshear.spectrum.Spectrum "
                             "(power_spectrum, or a run's Result.spectrum)")
    if zoom is not None:
        zoom = real_option("zoom", zoom, 0.0, lo_open=True, why=" (a half-width, in 1/d)")
    path_option("path", path, none="not saved")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    metrics = spec.metrics
    f2max = metrics["F2max"]
    df = 1.0 / spec.box_length
    f_limit = -float(spec.fx[0])
    if zoom is None:
        lambda_d = metrics["lambda_d"]
        zoom = 3.0 / lambda_d if math.isfinite(lambda_d) else f_limit
    zoom = min(float(zoom), f_limit)

    fig, (ax_full, ax_zoom) = plt.subplots(1, 2, figsize=(11.5, 5.0), layout="constrained")
    ax_full.set_title(f"N = {spec.grid}, {spec.n_snapshots} snapshot(s)")
    ax_full.set_xlim(spec.fx[0], spec.fx[-1])
    ax_full.set_ylim(spec.fy[0], spec.fy[-1])
    ax_zoom.set_xlim(-zoom, zoom)
    ax_zoom.set_ylim(-zoom, zoom)
    if f2max > 0:
        levels = f2max * np.logspace(-3.0, 0.0, 13)
        shown = np.clip(spec.power, levels[0], None)
        filled = ax_full.contourf(
            spec.fx, spec.fy, shown, levels=levels, norm=LogNorm(), cmap="viridis"
        )
        fig.colorbar(
            filled,
            ax=ax_full,
            ticks=levels[::3],
            format="%.3g",
            label=r"$\langle F^2 \rangle / d^2$",
        )

        cells = np.append(spec.fx - df / 2, spec.fx[-1] + df / 2)
        region = np.ma.masked_where(~spec.peak_region(), np.ones(spec.power.shape))
        ax_zoom.pcolormesh(cells, cells, region, cmap="Oranges", vmin=0, vmax=2, alpha=0.6)
        ax_zoom.contour(
            spec.fx,
            spec.fy,
            spec.power / f2max,
            levels=[1 / 8, 1 / 4, 1 / 2, 3 / 4],
            colors="black",
            linewidths=[0.6, 1.8, 0.6, 0.6],
        )
        ax_zoom.text(
            0.02,
            0.98,
            "contours: 1/8, 1/4 (bold), 1/2, 3/4 of max\nshaded: $A_{0.25}$",
            transform=ax_zoom.transAxes,
            va="top",
            fontsize=8,
        )
        peak = np.array([metrics["fx_peak"], metrics["fy_peak"]])
        ax_zoom.plot([peak[0], -peak[0]], [peak[1], -peak[1]], "r+", markersize=12, mew=2)
        ax_zoom.set_title(
            rf"$\lambda/d$ = {metrics['lambda_d']:.2f}, $\alpha$ = {metrics['alpha_deg']:.1f}°,"
            rf" $PF_{{0.25}}$ = {metrics['PF025']:.3f}"
        )
    for ax in (ax_full, ax_zoom):
        ax.set_aspect("equal")
        ax.set_xlabel(r"$f_x d$")
        ax.set_ylabel(r"$f_y d$")
    if path is not None:
        fig.savefig(path, dpi=150)
    return fig
