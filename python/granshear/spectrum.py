"""The microstructure spectrum: the power spectrum of the filtered concentration field.

SPEC.md section 6. The cell of side L (in disk diameters d) is cut into N x N square cells of
width a = L/N. Each disk adds c0 g(k, l) to the cells around its own (c0 = pi/(4 a^2), g a
normalised product of sincs over -M..M), which gives the concentration field nu(i, j) with mean
nu0 = nu. One snapshot has

    F_N(k, l) = (1/N^2) sum_{i,j} [nu(i, j) - nu0] exp(-2 pi i (k i + l j)/N),
    F^2 = (N a)^2 |F_N|^2   at   f_x = k/(N a),  f_y = l/(N a)   (1/d),
    sigma^2 = (1/N^2) sum_{i,j} [nu(i, j) - nu0]^2 = (1/(N a))^2 sum_{k,l} F^2   (Parseval),

and <F^2>, <sigma^2> are their averages over snapshots. F^2 has units of d^2, and its
normalisation does not depend on N; the filter does, being defined in cells: it scales F^2 by
[H(k) H(l)]^2 with H(k) = sum_m h(m) exp(-2 pi i k m/N), g(k, l) = h(k) h(l), which at a given
low frequency is closer to 1 on a finer grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .checks import array_option, bool_option, int_option, real_option
from .errors import ParameterError

__all__ = [
    "DEFAULT_CELL_WIDTH",
    "Spectrum",
    "metrics",
    "power_spectrum",
    "spectrum_from_sums",
]

#: Default cell width a of the spectral grid, in d (SPEC.md section 1).
DEFAULT_CELL_WIDTH = 0.92 / math.sqrt(2.0)
#: The largest side of the cell, in d: beyond it float64 coordinates in the cell resolve less
#: than 1e-4 of a diameter.
_L_MAX = 1e12


@dataclass(frozen=True)
class Spectrum:
    """The time-averaged power spectrum <F^2> of the concentration field.

    Attributes
    ----------
    power : ndarray, shape (N, N), float64, read-only
        <F^2> in d^2, zero frequency at the centre (index N // 2): axis 0 is f_y, axis 1 is
        f_x, so ``power[i, j]`` is at ``(fx[j], fy[i])``. The f = 0 cell holds 0.
    fx, fy : ndarray, shape (N,), float64, read-only
        Frequencies in 1/d, centred: k/(N a) for k = -N/2 .. N/2 - 1.
    sigma2 : float
        <sigma^2>, the mean variance of the concentration field.
    n_snapshots : int
        Number of snapshots averaged.
    grid : int
        N, the number of cells along each side.
    cell_width : float
        a = L/N, in d.
    metrics : dict
        The peak metrics of SPEC.md section 6; see :func:`metrics`.
    """

    power: np.ndarray = field(repr=False)
    fx: np.ndarray = field(repr=False)
    fy: np.ndarray = field(repr=False)
    sigma2: float
    n_snapshots: int
    grid: int
    cell_width: float
    metrics: dict

    @property
    def box_length(self) -> float:
        """L = N a, the side of the periodic cell, in d."""
        return self.grid * self.cell_width

    def peak_region(self) -> np.ndarray:
        """The A_0.25 area: the cells of ``power`` that ``metrics`` counts in A025 and PF025.

        Returns
        -------
        ndarray, shape (N, N), bool, read-only
            True in the connected region around the peak where <F^2> >= <F^2>max / 4 and in
            its mirror image around the symmetric peak; all False if there is no power.
        """
        peak = _peak_index(self.power)
        if peak is None:
            region = np.zeros(self.power.shape, dtype=bool)
        else:
            region = _peak_region(self.power, *peak)
        region.flags.writeable = False
        return region


def spectrum_from_sums(
    power_sum: np.ndarray, sigma2_sum: float, n_snapshots: int, box_length: float
) -> Spectrum:
    """Build a :class:`Spectrum` from accumulated sums over snapshots.

    Parameters
    ----------
    power_sum : array_like, shape (N, N)
        Sum over snapshots of F^2 = (N a)^2 |F_N|^2 in d^2, FFT order (``power_sum[l, k]`` at
        f_x = k/(N a), f_y = l/(N a), with indices above N/2 standing for negative
        frequencies), as returned by ``granshear._core.concentration_spectrum``.
    sigma2_sum : float
        Sum over snapshots of sigma^2, >= 0.
    n_snapshots : int
        Number of snapshots in the sums, >= 1.
    box_length : float
        L, the side of the periodic cell, in d (1 < L <= 1e12).

    Returns
    -------
    Spectrum
        The averages <F^2> = power_sum / n_snapshots (centred) and <sigma^2>, with metrics.
    """
    from ._core import SPECTRUM_GRID_RANGE

    n_snapshots = int_option("n_snapshots", n_snapshots, 1)
    box_length = real_option("box_length", box_length, 1.0, _L_MAX, lo_open=True,
                             why=" (L, in d: larger than a disk)")
    sigma2_sum = real_option("sigma2_sum", sigma2_sum, 0.0, why=" (a sum of variances)")
    power_sum = array_option("power_sum", power_sum, shape=(None, None), lo=0.0,
                             why=" (a sum of F^2, in d^2)")
    n = power_sum.shape[0]
    lo, hi = SPECTRUM_GRID_RANGE
    if power_sum.shape[1] != n or not lo <= n <= hi:
        raise ParameterError(f"power_sum must be a square (N, N) array with {lo} <= N <= {hi} "
                             f"(the grid of power_spectrum), got shape {power_sum.shape}")
    a = box_length / n
    power = np.fft.fftshift(power_sum / n_snapshots)
    frequencies = np.fft.fftshift(np.fft.fftfreq(n, d=a))
    fx = frequencies
    fy = frequencies.copy()
    for array in (power, fx, fy):
        array.flags.writeable = False
    sigma2 = sigma2_sum / n_snapshots
    return Spectrum(
        power=power,
        fx=fx,
        fy=fy,
        sigma2=sigma2,
        n_snapshots=n_snapshots,
        grid=n,
        cell_width=a,
        metrics=metrics(power, fx, fy, sigma2, n, a),
    )


def power_spectrum(
    positions: np.ndarray,
    L: float,
    *,
    grid: int | None = None,
    cell_width: float = DEFAULT_CELL_WIDTH,
    filter_half_width: int = 5,
    ic: float = 1.0,
    exact: bool = False,
) -> Spectrum:
    """The power spectrum <F^2> of the concentration field over snapshots of disk positions.

    Parameters
    ----------
    positions : array_like, shape (n_snapshots, J, 2) or (J, 2)
        Centres (x, y) of J >= 1 disks of diameter d = 1 in each snapshot, in d, finite. They
        are taken modulo L, so any periodic image will do. Take snapshots when the Lees-Edwards
        offset is zero, where the field is exactly periodic.
    L : float
        Side of the square periodic cell, in d (1 < L <= 1e12).
    grid : int, optional
        N, the number of cells along each side (N >= 8). Default: round(L / cell_width).
    cell_width : float, optional
        Target cell width a in d when ``grid`` is None; default 0.92/sqrt(2).
    filter_half_width : int, optional
        M, the half-width of the filter stencil in cells (0 <= M < N/2); default 5.
    ic : float, optional
        Filter parameter (1e-6 <= ic <= 1e6): g is built from sinc(k/(2 ic)), a low-pass
        filter with cutoff 1/(4 ic a) in 1/d; default 1.
    exact : bool, optional
        Spread each disk's true overlap area with the cells through the filter instead of
        putting its whole area in the cell of its centre (slower); default False.

    Returns
    -------
    Spectrum
        <F^2>, <sigma^2> and the peak metrics.

    Examples
    --------
    >>> import numpy as np
    >>> from granshear.spectrum import power_spectrum
    >>> rng = np.random.default_rng(1)
    >>> spec = power_spectrum(rng.uniform(0, 41.63, (4, 660, 2)), 41.63)
    >>> spec.grid, spec.power.shape
    (64, (64, 64))
    """
    from ._core import SPECTRUM_GRID_RANGE, concentration_spectrum
    from .measure.spectrum import IC_RANGE

    box_length = real_option("L", L, 1.0, _L_MAX, lo_open=True,
                             why=" (the side of the cell, in d: larger than a disk)")
    derived = ""
    if grid is None:
        cell_width = real_option("cell_width", cell_width, 0.0, lo_open=True, why=" (in d)")
        # An inf ratio (a tiny cell_width) is refused as a grid of 2^63 cells.
        grid = round(min(box_length / cell_width, 2.0**63))
        derived = f" (L / cell_width = {box_length:g} / {cell_width:g}: give grid or cell_width)"
    grid = int_option("grid", grid, *SPECTRUM_GRID_RANGE, why=" cells per side" + derived)
    filter_half_width = int_option("filter_half_width", filter_half_width, 0, (grid - 1) // 2,
                                   f" cells (less than half the grid, N = {grid})")
    ic = real_option("ic", ic, *IC_RANGE)
    exact = bool_option("exact", exact)
    why = " (disk centres (x, y), in d: shape (J, 2) or (n_snapshots, J, 2))"
    try:
        shape = (None, None, 2) if np.ndim(positions) == 3 else (None, 2)
    except ValueError:  # ragged: array_option names it
        shape = None
    positions = array_option("positions", positions, shape=shape, why=why)
    if positions.ndim == 3 and len(positions) == 0:
        raise ParameterError(f"positions holds no snapshot: shape {positions.shape}{why}")
    if positions.shape[-2] == 0:
        raise ParameterError(f"positions holds no disk: shape {positions.shape}, J >= 1 disks"
                             f"{why}")
    power_sum, sigma2_sum, n_snapshots = concentration_spectrum(
        positions, box_length, grid, filter_half_width, ic, exact
    )
    return spectrum_from_sums(power_sum, sigma2_sum, n_snapshots, box_length)


def metrics(
    power: np.ndarray,
    fx: np.ndarray,
    fy: np.ndarray,
    sigma2: float,
    N: int,
    a: float,
) -> dict:
    """Peak metrics of a centred power spectrum <F^2> (SPEC.md section 6).

    The peak is the largest <F^2> away from f = 0. Of its two symmetric copies the one with
    f_y < 0 (or f_y = 0 and f_x > 0) is reported, so that the ripple
    nu - nu0 = kappa cos[2 pi (d/lambda)(x sin(alpha) - y cos(alpha))], whose peaks lie at
    (f_x, f_y) = +/-(sin(alpha), -cos(alpha)) / (lambda/d), gives alpha in (-90, 90] degrees.

    Parameters
    ----------
    power : ndarray, shape (N, N)
        <F^2> in d^2, centred (axis 0: f_y, axis 1: f_x; f = 0 at index N // 2), >= 0.
    fx, fy : ndarray, shape (N,)
        Centred frequencies in 1/d.
    sigma2 : float
        <sigma^2>, the total power: (1/(N a))^2 sum <F^2>, >= 0.
    N : int
        Number of cells along each side, >= 1.
    a : float
        Cell width in d: the box N a in 1 < N a <= 1e12, as the L of :func:`power_spectrum`.

    Returns
    -------
    dict
        ``lambda_d``
            lambda/d = 1/|f*| at the grid peak f* = (fx_peak, fy_peak).
        ``lambda_err``
            Resolution uncertainty (lambda/d)^2 / (2 N a).
        ``alpha_deg``, ``alpha_err``
            alpha = atan2(f_x*, -f_y*), the angle between the vertical axis and the wave
            vector, and its resolution uncertainty (lambda/d) / (2 N a), both in degrees.
        ``F2max``
            <F^2>max, the height of the peak, in d^2.
        ``A025``
            Area in frequency space (cells times (1/(N a))^2, in 1/d^2) of the connected
            region around the peak where <F^2> >= <F^2>max / 4 (4-connected, the grid being
            periodic), together with its mirror region around the symmetric peak.
        ``PF025``
            (1/(N a))^2 sum over A025 of <F^2> / <sigma^2>, the fraction of the power there.
        ``fx_peak``, ``fy_peak``
            f* in 1/d.
        ``lambda_d_refined``, ``alpha_deg_refined``
            The same from a sub-cell peak: along each axis the parabola through the logarithms
            of the peak and its two neighbours, a Gaussian fit, moves the peak by
            0.5 (ln P- - ln P+) / (ln P- - 2 ln P0 + ln P+) cells (at most half a cell). An
            axis on which a neighbour has no power (the f = 0 cell) is not moved.

        Every value is NaN (F2max is 0) when the spectrum has no power away from f = 0.
    """
    n = int_option("N", N, 1, why=" (cells per side)")
    a = real_option("a", a, 1.0 / n, _L_MAX / n, lo_open=True,
                    why=f" (the cell width in d: the box N a, N = {n}, larger than a disk)")
    sigma2 = real_option("sigma2", sigma2, 0.0, why=" (a variance)")
    power = array_option("power", power, shape=(n, n), lo=0.0, why=" (<F^2> in d^2, centred)")
    fx = array_option("fx", fx, shape=(n,), why=" (centred frequencies, in 1/d)")
    fy = array_option("fy", fy, shape=(n,), why=" (centred frequencies, in 1/d)")
    df = 1.0 / (n * a)
    peak = _peak_index(power)
    if peak is None:
        result = dict.fromkeys(_METRIC_KEYS, math.nan)
        result["F2max"] = 0.0
        return result
    iy, ix = peak
    f2max = float(power[iy, ix])
    fx_peak, fy_peak = float(fx[ix]), float(fy[iy])
    lambda_d = 1.0 / math.hypot(fx_peak, fy_peak)
    region = _peak_region(power, iy, ix)
    dx = _log_parabola_offset(power[iy, (ix - 1) % n], f2max, power[iy, (ix + 1) % n])
    dy = _log_parabola_offset(power[(iy - 1) % n, ix], f2max, power[(iy + 1) % n, ix])
    fx_refined, fy_refined = fx_peak + dx * df, fy_peak + dy * df
    return {
        "lambda_d": lambda_d,
        "lambda_err": lambda_d**2 * df / 2.0,
        "alpha_deg": _alpha_deg(fx_peak, fy_peak),
        "alpha_err": math.degrees(lambda_d * df / 2.0),
        "F2max": f2max,
        "A025": float(region.sum()) * df**2,
        "PF025": float(power[region].sum()) * df**2 / sigma2 if sigma2 > 0 else math.nan,
        "fx_peak": fx_peak,
        "fy_peak": fy_peak,
        "lambda_d_refined": 1.0 / math.hypot(fx_refined, fy_refined),
        "alpha_deg_refined": _alpha_deg(fx_refined, fy_refined),
    }


_METRIC_KEYS = (
    "lambda_d",
    "lambda_err",
    "alpha_deg",
    "alpha_err",
    "F2max",
    "A025",
    "PF025",
    "fx_peak",
    "fy_peak",
    "lambda_d_refined",
    "alpha_deg_refined",
)


def _mirror(n: int) -> np.ndarray:
    """Index map i -> index of -f for a centred axis of length n (f = 0 at n // 2)."""
    return (2 * (n // 2) - np.arange(n)) % n


def _peak_index(power: np.ndarray) -> tuple[int, int] | None:
    """(iy, ix) of the largest power away from f = 0, on the f_y < 0 side; None if no power."""
    n = power.shape[0]
    centre = n // 2
    search = power.copy()
    search[centre, centre] = -np.inf
    iy, ix = np.unravel_index(np.argmax(search), search.shape)
    if not search[iy, ix] > 0.0:
        return None
    ky, kx = iy - centre, ix - centre
    if ky > 0 or (ky == 0 and kx < 0):
        mirror = _mirror(n)
        iy, ix = mirror[iy], mirror[ix]
    return int(iy), int(ix)


def _peak_region(power: np.ndarray, iy: int, ix: int) -> np.ndarray:
    """Cells >= power[iy, ix]/4 connected to (iy, ix) on the periodic grid, plus their mirror."""
    from scipy import ndimage

    mask = power >= power[iy, ix] / 4.0
    labels, count = ndimage.label(mask)
    # Regions that meet across the periodic edges are one region.
    root = list(range(count + 1))

    def find(label: int) -> int:
        while root[label] != label:
            root[label] = root[root[label]]
            label = root[label]
        return label

    for first, last in ((labels[0, :], labels[-1, :]), (labels[:, 0], labels[:, -1])):
        for p, q in zip(first.tolist(), last.tolist(), strict=True):
            if p and q:
                root[find(p)] = find(q)
    roots = np.array([find(label) for label in range(count + 1)])
    region = roots[labels] == roots[labels[iy, ix]]
    mirror = _mirror(power.shape[0])
    return region | region[np.ix_(mirror, mirror)]


def _log_parabola_offset(minus: float, centre: float, plus: float) -> float:
    """Vertex of the parabola through (-1, ln minus), (0, ln centre), (1, ln plus), in cells."""
    if not (minus > 0.0 and plus > 0.0):
        return 0.0
    lm, l0, lp = math.log(minus), math.log(centre), math.log(plus)
    curvature = lm - 2.0 * l0 + lp
    if not curvature < 0.0:
        return 0.0
    return min(0.5, max(-0.5, 0.5 * (lm - lp) / curvature))


def _alpha_deg(fx: float, fy: float) -> float:
    """Angle in (-90, 90] degrees between the vertical axis and the wave vector +/-(fx, fy)."""
    alpha = math.degrees(math.atan2(fx, -fy))
    if alpha > 90.0:
        alpha -= 180.0
    elif alpha <= -90.0:
        alpha += 180.0
    return alpha
