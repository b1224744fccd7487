"""The concentration spectrum (SPEC.md section 6): normalisation, filter, metrics and plots."""

import math

import numpy as np
import pytest

import granshear as gs
from granshear._core import concentration_field, concentration_spectrum
from granshear.spectrum import (
    DEFAULT_CELL_WIDTH,
    Spectrum,
    metrics,
    power_spectrum,
    spectrum_from_sums,
)

A = DEFAULT_CELL_WIDTH
L64 = 64 * A  # the classic L/d = 41.63


def area_fraction(n_disks, box_length):
    return n_disks * math.pi / 4.0 / box_length**2


def uniform_disks(rng, box_length, n_disks, n_snapshots=None):
    shape = (n_disks, 2) if n_snapshots is None else (n_snapshots, n_disks, 2)
    return rng.uniform(0.0, box_length, shape)


def ripple_disks(rng, box_length, n_disks, wavevector, kappa=0.6):
    """Disks drawn from nu0 (1 + kappa cos(2 pi (kx x + ky y)/L)) by rejection sampling."""
    kx, ky = wavevector
    kept = np.empty((0, 2))
    while len(kept) < n_disks:
        trial = rng.uniform(0.0, box_length, (2 * n_disks, 2))
        phase = 2.0 * np.pi * (kx * trial[:, 0] + ky * trial[:, 1]) / box_length
        accept = rng.uniform(0.0, 1.0 + kappa, len(trial)) < 1.0 + kappa * np.cos(phase)
        kept = np.concatenate([kept, trial[accept]])
    return kept[:n_disks]


def filter_taps(half_width=5, ic=1.0):
    """h(m), m = -M..M, from SPEC.md: g(k, l) = h(k) h(l)."""
    raw = np.sinc(np.arange(-half_width, half_width + 1) / (2.0 * ic))
    return raw / raw.sum()


def filter_transfer(n, half_width=5, ic=1.0):
    """H(k) = sum_m h(m) exp(-2 pi i k m/N) in FFT order (real: h is symmetric)."""
    taps = np.zeros(n)
    for m, h in zip(range(-half_width, half_width + 1), filter_taps(half_width, ic), strict=True):
        taps[m % n] += h
    return np.fft.fft(taps).real


def reference_power(field, cell_width):
    """F^2 = (N a)^2 |F_N|^2 with F_N = fft2(nu - nu0)/N^2, as SPEC.md defines it."""
    n = field.shape[0]
    f_n = np.fft.fft2(field - field.mean()) / n**2
    return (n * cell_width) ** 2 * np.abs(f_n) ** 2


@pytest.mark.parametrize("exact", [False, True])
def test_spectrum_parseval_every_snapshot(exact):
    rng = np.random.default_rng(11)
    n = 64
    side = n * A
    for positions in uniform_disks(rng, side, 700, n_snapshots=3):
        power, sigma2, count = concentration_spectrum(positions, side, n, exact=exact)
        field = concentration_field(positions, side, n, exact=exact)
        assert count == 1
        assert power.sum() / side**2 == pytest.approx(sigma2, rel=1e-12)
        assert sigma2 == pytest.approx(np.mean((field - field.mean()) ** 2), rel=1e-12)


@pytest.mark.parametrize("exact", [False, True])
def test_field_mean_equals_area_fraction(exact):
    rng = np.random.default_rng(2)
    side, n_disks = 50.0, 900
    field = concentration_field(uniform_disks(rng, side, n_disks), side, 77, exact=exact)
    assert field.mean() == pytest.approx(area_fraction(n_disks, side), rel=1e-13)


@pytest.mark.parametrize(("half_width", "ic"), [(5, 1.0), (3, 0.6), (8, 2.0)])
def test_filter_sums_to_one_and_follows_spec(half_width, ic):
    n, side = 32, 32 * A
    # One disk in cell (ix, iy) = (3, 30): the field is c0 g(k, l) around it, periodically.
    position = np.array([[3.5 * A, 30.5 * A]])
    field = concentration_field(position, side, n, half_width, ic)
    c0 = math.pi / (4.0 * A**2)
    taps = filter_taps(half_width, ic)
    expected = np.zeros((n, n))
    for l_shift, h_l in zip(range(-half_width, half_width + 1), taps, strict=True):
        for k_shift, h_k in zip(range(-half_width, half_width + 1), taps, strict=True):
            expected[(30 + l_shift) % n, (3 + k_shift) % n] = c0 * h_k * h_l
    assert np.sum(np.outer(taps, taps)) == pytest.approx(1.0, abs=1e-15)
    assert field.sum() * A**2 == pytest.approx(math.pi / 4.0, rel=1e-14)
    np.testing.assert_allclose(field, expected, rtol=0, atol=1e-14 * c0)


def test_exact_form_spreads_true_overlap_areas():
    n, side = 32, 32 * A
    quarter = math.pi / 16.0
    # No filter (M = 0): the field is each cell's overlap area over a^2.
    corner = concentration_field(np.array([[5 * A, 7 * A]]), side, n, 0, exact=True)
    np.testing.assert_allclose(corner[6:8, 4:6] * A**2, quarter, rtol=1e-13)
    assert corner.sum() * A**2 == pytest.approx(math.pi / 4.0, rel=1e-14)
    # Disks straddling the periodic edges and the corner of the cell.
    for x, y in [(0.0, 0.0), (side - 1e-12, 0.2), (0.1, side - 0.3), (side / 2, 1e-9)]:
        field = concentration_field(np.array([[x, y]]), side, n, 0, exact=True)
        assert field.sum() * A**2 == pytest.approx(math.pi / 4.0, rel=1e-14)
        assert field.min() >= -1e-15
    wrapped = concentration_field(np.array([[0.0, 0.0]]), side, n, 0, exact=True)
    np.testing.assert_allclose(wrapped[np.ix_([-1, 0], [-1, 0])] * A**2, quarter, rtol=1e-13)


@pytest.mark.parametrize("exact", [False, True])
def test_rust_power_matches_numpy_fft2(exact):
    rng = np.random.default_rng(5)
    n, side = 48, 31.0
    positions = uniform_disks(rng, side, 400)
    field = concentration_field(positions, side, n, 4, 1.3, exact)
    power, _, _ = concentration_spectrum(positions, side, n, 4, 1.3, exact)
    reference = reference_power(field, side / n)
    np.testing.assert_allclose(power, reference, rtol=0, atol=1e-12 * reference.max())
    assert power[0, 0] == 0.0


@pytest.mark.parametrize(
    "wavevector", [(0, -5), (3, -4), (-3, -4), (5, -2), (-4, -1), (4, 0), (-2, 3)]
)
def test_ripple_gives_its_wavelength_and_angle(wavevector):
    rng = np.random.default_rng(abs(hash(wavevector)) % 2**32)
    kx, ky = wavevector
    n_disks = round(0.3 * L64**2 / (math.pi / 4.0))
    kappa = 0.6
    stack = np.stack([ripple_disks(rng, L64, n_disks, wavevector, kappa) for _ in range(8)])
    spec = power_spectrum(stack, L64)
    found = spec.metrics
    # A ripple along (kx, ky)/L is the SPEC.md pattern with these lambda and alpha.
    lambda_d = L64 / math.hypot(kx, ky)
    alpha = math.degrees(math.atan2(kx, -ky))
    alpha = alpha - 180.0 if alpha > 90.0 else alpha + 180.0 if alpha <= -90.0 else alpha

    def angle_error(value):
        # Directions alpha and alpha - 180 degrees are the same wave.
        return abs((value - alpha + 90.0) % 180.0 - 90.0)

    assert spec.grid == 64
    assert -90.0 < found["alpha_deg"] <= 90.0
    assert found["alpha_deg"] == pytest.approx(alpha, abs=found["alpha_err"])
    assert found["lambda_d"] == pytest.approx(lambda_d, abs=found["lambda_err"])
    assert angle_error(found["alpha_deg_refined"]) <= found["alpha_err"]
    assert found["lambda_d_refined"] == pytest.approx(lambda_d, abs=found["lambda_err"])
    # The peak holds the ripple's |F_N|^2 = (kappa nu0 H H / 2)^2 over the white noise of the
    # disks, (pi/4) nu0 (H H)^2 (see test_uniform_disks_white_noise_level).
    nu0 = area_fraction(n_disks, L64)
    transfer = filter_transfer(64)
    gain = (transfer[kx % 64] * transfer[ky % 64]) ** 2
    expected = (L64 * kappa * nu0 / 2.0) ** 2 * gain + math.pi / 4.0 * nu0 * gain
    assert found["F2max"] == pytest.approx(expected, rel=0.25)


def test_same_pattern_same_power_on_two_grids():
    rng = np.random.default_rng(8)
    side = L64
    coarse = 64
    # Disks a quarter-cell into coarse cells sit in the same place on both grids, so the
    # deposits agree and F^2 differs only by the filter, which is defined in cells.
    cells = rng.integers(0, coarse, (800, 2))
    positions = (cells + 0.25) * (side / coarse)
    spectra = {}
    for n in (coarse, 2 * coarse):
        power, _, _ = concentration_spectrum(positions, side, n)
        transfer = filter_transfer(n)
        spectra[n] = power / np.outer(transfer, transfer) ** 2
    shared = np.r_[0 : coarse // 4, -(coarse // 4) : 0]
    low64 = spectra[coarse][np.ix_(shared, shared)]
    low128 = spectra[2 * coarse][np.ix_(shared, shared)]
    np.testing.assert_allclose(low128, low64, rtol=0, atol=1e-12 * low64.max())
    # A ripple's peak over the filter's gain there has the same height on both grids, up to
    # the placing of the disks in cells of different sizes.
    stack = np.stack([ripple_disks(rng, side, 700, (2, -3)) for _ in range(3)])
    peaks = []
    for n in (coarse, 2 * coarse):
        transfer = filter_transfer(n)
        gain = (transfer[2] * transfer[-3]) ** 2
        peaks.append(power_spectrum(stack, side, grid=n).metrics["F2max"] / gain)
    assert peaks[1] == pytest.approx(peaks[0], rel=0.03)


def test_uniform_disks_have_no_peak():
    rng = np.random.default_rng(3)
    n_disks = 1100
    nu = area_fraction(n_disks, L64)
    noise = power_spectrum(uniform_disks(rng, L64, n_disks), L64).metrics
    ripple = power_spectrum(ripple_disks(rng, L64, n_disks, (3, -4), kappa=1.0), L64).metrics
    # J independent disks: <F^2> = (pi/4) nu H(k)^2 H(l)^2 <= (pi/4) nu; in one snapshot the
    # largest of ~2000 exponentially distributed values stays within ~10 times that.
    assert noise["F2max"] < 12.0 * math.pi / 4.0 * nu
    assert noise["F2max"] < 0.05 * ripple["F2max"]
    assert noise["PF025"] < 0.08
    assert ripple["PF025"] > 0.25


def test_uniform_disks_white_noise_level():
    rng = np.random.default_rng(4)
    n, n_disks, n_snapshots = 64, 660, 40
    spec = power_spectrum(uniform_disks(rng, L64, n_disks, n_snapshots), L64, grid=n)
    transfer = np.fft.fftshift(filter_transfer(n))
    gain = np.outer(transfer, transfer) ** 2
    passband = gain > 0.25
    passband[n // 2, n // 2] = False
    level = np.mean(spec.power[passband] / gain[passband])
    assert level == pytest.approx(math.pi / 4.0 * area_fraction(n_disks, L64), rel=0.03)


def test_spectrum_from_sums_centres_and_averages():
    rng = np.random.default_rng(6)
    n, side = 16, 16 * A
    power_sum, sigma2_sum, count = concentration_spectrum(
        uniform_disks(rng, side, 120, n_snapshots=5), side, n
    )
    spec = spectrum_from_sums(power_sum, sigma2_sum, count, side)
    assert isinstance(spec, Spectrum)
    assert (spec.n_snapshots, spec.grid) == (5, n)
    assert spec.cell_width == pytest.approx(A)
    assert spec.box_length == pytest.approx(side)
    assert spec.sigma2 == pytest.approx(sigma2_sum / 5)
    np.testing.assert_array_equal(spec.power, np.fft.fftshift(power_sum / 5))
    np.testing.assert_allclose(spec.fx, np.arange(-n // 2, n // 2) / side, rtol=1e-15)
    np.testing.assert_array_equal(spec.fx, spec.fy)
    assert spec.power[n // 2, n // 2] == 0.0
    assert spec.power.sum() / side**2 == pytest.approx(spec.sigma2, rel=1e-12)


def test_spectrum_arrays_are_read_only():
    rng = np.random.default_rng(7)
    spec = power_spectrum(uniform_disks(rng, 20.0, 100), 20.0, grid=16)
    for array in (spec.power, spec.fx, spec.fy, spec.peak_region()):
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 1.0
    with pytest.raises(AttributeError):
        spec.sigma2 = 0.0


def test_positions_are_taken_modulo_the_cell():
    rng = np.random.default_rng(9)
    side = 30.0
    positions = uniform_disks(rng, side, 300)
    shifts = rng.integers(-2, 3, positions.shape) * side
    for exact in (False, True):
        power, sigma2, _ = concentration_spectrum(positions, side, 40, exact=exact)
        moved, moved_sigma2, _ = concentration_spectrum(positions + shifts, side, 40, exact=exact)
        np.testing.assert_allclose(moved, power, rtol=0, atol=1e-12 * power.max())
        assert moved_sigma2 == pytest.approx(sigma2, rel=1e-12)


def test_metrics_region_joins_across_the_periodic_border():
    n, a = 16, 1.0
    fx = fy = np.fft.fftshift(np.fft.fftfreq(n, d=a))
    power = np.full((n, n), 0.01)
    power[n // 2, n // 2] = 0.0
    # A hill on the f_y = -N/2 row continues on the top row (f_y = N/2 - 1) by periodicity.
    # Peak at (kx, ky) = (3, -8), its neighbour (3, 7) across the border, and their mirrors
    # (-3, 8) = (-3, -8) and (-3, -7).
    power[0, n // 2 + 3] = 4.0
    power[n - 1, n // 2 + 3] = 2.0
    power[0, n // 2 - 3] = 4.0
    power[1, n // 2 - 3] = 2.0
    sigma2 = power.sum() / (n * a) ** 2
    found = metrics(power, fx, fy, sigma2, n, a)
    assert found["F2max"] == 4.0
    assert found["A025"] == pytest.approx(4 / (n * a) ** 2)
    assert found["PF025"] == pytest.approx(12.0 / (n * a) ** 2 / sigma2)
    # On the Nyquist row both copies of the peak have f_y < 0.
    assert (abs(found["fx_peak"]), found["fy_peak"]) == (3 / n, -8 / n)


def test_metrics_without_power_are_nan():
    n = 16
    fx = np.fft.fftshift(np.fft.fftfreq(n))
    found = metrics(np.zeros((n, n)), fx, fx, 0.0, n, 1.0)
    assert found["F2max"] == 0.0
    assert math.isnan(found["lambda_d"]) and math.isnan(found["PF025"])


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda p: power_spectrum(p, L64, grid=4), "grid"),
        (lambda p: power_spectrum(p, L64, grid=-3), "grid"),
        (lambda p: power_spectrum(p, L64, grid=64, filter_half_width=32), "filter_half_width"),
        (lambda p: power_spectrum(p, L64, filter_half_width=-1), "filter_half_width"),
        (lambda p: power_spectrum(p, L64, ic=0.0), "ic"),
        (lambda p: power_spectrum(p, L64, ic=math.nan), "ic"),
        (lambda p: power_spectrum(p, -1.0), "L"),
        (lambda p: power_spectrum(p, math.inf), "L"),
        (lambda p: power_spectrum(p, L64, cell_width=0.0), "cell_width"),
        (lambda p: power_spectrum(p[:, :1], L64), "positions"),
        (lambda p: power_spectrum(p[None, None], L64), "positions"),
        (lambda p: power_spectrum(np.where(p > 20, np.nan, p), L64), "positions"),
        (lambda p: power_spectrum(np.empty((0, 5, 2)), L64), "positions"),
        (lambda p: concentration_field(np.stack([p, p]), L64, 64), "positions"),
        (lambda p: concentration_spectrum(p, 0.5, 64), "box_length"),
        (lambda p: spectrum_from_sums(np.zeros((8, 8)), 0.0, 0, L64), "n_snapshots"),
        (lambda p: spectrum_from_sums(np.zeros((8, 4)), 0.0, 1, L64), "power_sum"),
        (lambda p: spectrum_from_sums(np.zeros((8, 8)), 0.0, 1, -2.0), "box_length"),
    ],
)
def test_bad_arguments_raise_value_error_naming_them(call, name):
    positions = np.random.default_rng(1).uniform(0.0, L64, (50, 2))
    with pytest.raises(ValueError, match=name):
        call(positions)


@pytest.mark.parametrize(
    "args, words",
    [
        ((np.zeros((8, 8)), 0.0, "1", 16.0), r"^n_snapshots = '1' must be an integer, 1 <= "),
        ((np.zeros((8, 8)), 0.0, True, 16.0), r"^n_snapshots = True must be an integer"),
        ((np.zeros((8, 8)), 0.0, 1.0, 16.0), r"^n_snapshots = 1.0 must be an integer"),
        ((np.zeros((8, 8)), 0.0, 1, 10**400), r"^box_length = 1\S+ is out of range"),
        ((np.zeros((8, 8)), 0.0, 1, "16"), r"^box_length = '16' must be a number"),
        ((np.zeros((8, 4)), 0.0, 1, 16.0), r"^power_sum must be a square"),
    ],
)
def test_spectrum_from_sums_names_a_bad_argument(args, words):
    with pytest.raises(gs.ParameterError, match=words):
        spectrum_from_sums(*args)


NOT_NUMBERS = r" must be an array of real numbers \(each a finite number.*\), got "
P50 = np.random.default_rng(1).uniform(0.0, L64, (50, 2))


@pytest.mark.parametrize("positions, L, words", [
    (np.where(P50 > 40, np.nan, P50), L64, r"^positions\[\d+, \d\] = nan is out of range: each a "
                                           r"finite number \(disk centres \(x, y\), in d: shape "
                                           r"\(J, 2\) or \(n_snapshots, J, 2\)\)$"),
    (np.where(P50 > 40, -np.inf, P50)[None], L64, r"^positions\[0, \d+, \d\] = -inf is out of"),
    ([[True, 0.5], [1.0, 2.0]], L64, rf"^positions{NOT_NUMBERS}\[\[True, 0.5\], \[1.0, 2.0\]\] "),
    ("positions", L64, rf"^positions{NOT_NUMBERS}'positions' "),
    ([[1.0, 2.0], [1.0]], L64, rf"^positions{NOT_NUMBERS}"),
    (P50.astype(complex), L64, rf"^positions{NOT_NUMBERS}"),
    (np.zeros(2), L64, r"^positions must have shape \(n, 2\), got \(2,\) \(disk centres"),
    (P50[None, None], L64, r"^positions must have shape \(n, 2\), got \(1, 1, 50, 2\)"),
    (np.zeros((3, 50, 3)), L64, r"^positions must have shape \(n, n, 2\), got \(3, 50, 3\)"),
    (np.zeros((3, 0, 2)), L64, r"^positions holds no disk: shape \(3, 0, 2\), J >= 1 disks "),
    (np.zeros((0, 2)), L64, r"^positions holds no disk: shape \(0, 2\), J >= 1 disks \(disk "),
    (np.zeros((0, 5, 2)), L64, r"^positions holds no snapshot: shape \(0, 5, 2\) \(disk "),
    (P50, 1.0, r"^L = 1.0 is out of range: a finite number, 1 < L <= 1e\+12 \(the "
               r"side of the cell, in d: larger than a disk\)$"),
    (P50 * 1e300, 1e300, r"^L = 1e\+300 is out of range"),
])
def test_power_spectrum_names_bad_positions_and_sides(positions, L, words):
    with pytest.raises(gs.ParameterError, match=words):
        power_spectrum(positions, L, grid=16)


@pytest.mark.parametrize("args, words", [
    ((np.zeros((0, 0)), 0.0, 1, 16.0), r"^power_sum must be a square \(N, N\) array with 8 <= "
                                       r"N <= 4096 \(the grid of power_spectrum\), got shape "
                                       r"\(0, 0\)$"),
    ((np.zeros((2, 2)), 0.0, 1, 16.0), r"^power_sum must be a square .* got shape \(2, 2\)$"),
    ((np.zeros(8), 0.0, 1, 16.0), r"^power_sum must have shape \(n, n\), got \(8,\)"),
    ((np.full((8, 8), np.nan), 0.0, 1, 16.0), r"^power_sum\[0, 0\] = nan is out of range: each a "
                                              r"finite number, 0 <= x \(a sum of F\^2, in d\^2\)$"),
    ((-np.eye(8), 0.0, 1, 16.0), r"^power_sum\[0, 0\] = -1.0 is out of range"),
    (([[True] * 8] * 8, 0.0, 1, 16.0), rf"^power_sum{NOT_NUMBERS}"),
    (("power", 0.0, 1, 16.0), rf"^power_sum{NOT_NUMBERS}'power' "),
    ((np.zeros((8, 8)), "x", 1, 16.0), r"^sigma2_sum = 'x' must be a number, 0 <= sigma2_sum "),
    ((np.zeros((8, 8)), math.nan, 1, 16.0), r"^sigma2_sum = nan is out of range"),
    ((np.zeros((8, 8)), -1.0, 1, 16.0), r"^sigma2_sum = -1.0 is out of range"),
    ((np.zeros((8, 8)), 0.0, 1, 1.0), r"^box_length = 1.0 is out of range: a finite number, "
                                      r"1 < box_length <= 1e\+12 \(L, in d"),
])
def test_spectrum_from_sums_names_a_bad_array_or_sum(args, words):
    with pytest.raises(gs.ParameterError, match=words):
        spectrum_from_sums(*args)


F16 = np.fft.fftshift(np.fft.fftfreq(16))


@pytest.mark.parametrize("args, words", [
    ((np.ones((16, 8)), F16, F16, 1.0, 16, 1.0), r"^power must have shape \(16, 16\), got "
                                                r"\(16, 8\) \(<F\^2> in d\^2, centred\)$"),
    ((np.ones((16, 16)), F16[:8], F16, 1.0, 16, 1.0), r"^fx must have shape \(16,\), got \(8,\)"),
    ((np.ones((16, 16)), F16, F16 * np.nan, 1.0, 16, 1.0), r"^fy\[0\] = nan is out of range"),
    ((np.where(np.eye(16) > 0, np.nan, 1.0), F16, F16, 1.0, 16, 1.0), r"^power\[0, 0\] = nan"),
    ((-np.ones((16, 16)), F16, F16, 1.0, 16, 1.0), r"^power\[0, 0\] = -1.0 is out of range"),
    ((np.ones((16, 16)).tolist()[:-1] + [[True] * 16], F16, F16, 1.0, 16, 1.0),
     rf"^power{NOT_NUMBERS}"),
    ((np.ones((16, 16)), F16, "fy", 1.0, 16, 1.0), rf"^fy{NOT_NUMBERS}'fy' "),
    ((np.ones((16, 16)), F16, F16, math.nan, 16, 1.0), r"^sigma2 = nan is out of range"),
    ((np.ones((16, 16)), F16, F16, 1.0, 16.0, 1.0), r"^N = 16.0 must be an integer, 1 <= N"),
    ((np.ones((16, 16)), F16, F16, 1.0, 16, 0.0), r"^a = 0.0 is out of range: a finite number, "
                                                  r"0.0625 < a <= 6.25e\+10 \(the cell "
                                                  r"width in d: the box N a, N = 16, larger"),
    ((np.ones((16, 16)), F16, F16, 1.0, 16, 5e-324), r"^a = 5e-324 is out of range"),
])
def test_metrics_name_a_bad_argument(args, words):
    with pytest.raises(gs.ParameterError, match=words):
        metrics(*args)


def test_plot_snapshot_and_spectrum(tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from granshear.plot import microstructure

    rng = np.random.default_rng(12)
    side = 32 * A
    positions = ripple_disks(rng, side, 330, (1, -2))
    snapshot_png = tmp_path / "snapshot.png"
    fig = microstructure.snapshot(positions, side, offset=5.0, path=snapshot_png, title="ripple")
    assert isinstance(fig, matplotlib.figure.Figure)
    assert snapshot_png.stat().st_size > 10_000
    spec = power_spectrum(np.stack([ripple_disks(rng, side, 330, (1, -2)) for _ in range(4)]), side)
    spectrum_png = tmp_path / "spectrum.png"
    fig = microstructure.spectrum(spec, path=spectrum_png)
    assert len(fig.axes) >= 2
    assert spectrum_png.stat().st_size > 10_000
    _, ax = plt.subplots()
    assert microstructure.snapshot(positions, side, ax=ax) is ax.figure
    plt.close("all")


def test_snapshot_colours_each_disk_and_its_images_by_its_value(tmp_path):
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from granshear.plot import microstructure

    rng = np.random.default_rng(3)
    side = 12.0
    positions = rng.uniform(0.0, side, (40, 2))
    values = rng.uniform(-1.0, 1.0, 40)
    fig = microstructure.snapshot(positions, side, offset=2.5, values=values, label="v",
                                  value_range=(-1.0, 1.0))
    disks = fig.axes[0].collections[0]
    *_, disk = microstructure.sliding_images(positions, side, 2.5, None, 0.0, side)
    assert len(disk) > len(positions)  # some disks cut by the border show twice
    np.testing.assert_array_equal(disks.get_array(), values[disk])
    assert disks.get_clim() == (-1.0, 1.0)
    assert fig.axes[1].get_ylabel() == "v"  # the colour bar
    with pytest.raises(gs.ParameterError, match=r"^values must have shape \(40,\)"):
        microstructure.snapshot(positions, side, values=values[:-1])
    with pytest.raises(gs.ParameterError, match=r"^values\[\d+\] = nan is out of range: each "
                                                r"a finite number \(a number per disk"):
        microstructure.snapshot(positions, side, values=np.where(values > 0, np.nan, values))
    plt.close("all")
