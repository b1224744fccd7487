"""Large-scale structure: shear bands in the strip profile, and drift of a run from period to
period.

Shear bands are layers parallel to the flow, so they show in the strip-averaged (in x) profiles
of the mean velocity u(y) and of the concentration nu(y). Their strength is the amplitude of the
first Fourier modes in y of u(y) - u_imposed(y) (in gamma d) and of nu(y):

    A_k = (2/n) | sum_j x_j exp(-2 pi i k y_j / L) |,   y_j = (j + 1/2) L / n,  k = 1, 2, 3,

so that x_j = A sin(2 pi k y_j / L + phi) has A_k = A (for 2k < n). Strip means of independent
disks already have random Fourier amplitudes, of root-mean-square

    velocity:       2 sqrt(<C_x^2> / J) / gamma     (C_x against the measured profile),
    concentration:  2 nu / sqrt(J)                  (Poisson counts in the strips),

whatever the number n of strips (the strip means scatter like 1/sqrt(J / n) and the n strips
average that down by 1/sqrt(n)). These are the levels of *instantaneous* strip means; a time
average lowers the random part further, so comparing a time-averaged amplitude with them is on
the safe side. A run has a **band** when the largest amplitude of either profile exceeds
``BAND_THRESHOLD`` times its random level (it is real) *and* the band matters: its mean flow
carries at least ``BAND_SHARE`` of the kinetic T11 against the imposed profile, or its
concentration amplitude is at least ``BAND_SHARE`` of nu. (With enough disks any mode is above
its random level: in a million-disk cell a velocity mode of 0.05 gamma d is.)

A run **drifts** when a quantity has a trend over its last periods: a straight line fitted to the
per-batch values over the last ``DRIFT_PERIODS`` periods (the first period, the transient from the
initial state, excepted) changes across the window by more than ``DRIFT_RTOL`` of the mean *and*
``DRIFT_NSIGMA`` standard errors of that change (the rule of the steady-state test of two periods,
applied to a trend; the error allows for correlated batches, :func:`trend`), and, for a band
amplitude, by more than its random level. The quantities are the kinetic T11 against the imposed
profile (it takes in the mean-flow energy of a growing band) and the largest velocity and
concentration band amplitudes. Every run applies the same test to its total stresses
(:func:`granshear.run.protocol.stress_drift`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._arrays import read_only
from .checks import check_numbers, int_option, real_option
from .errors import ParameterError

__all__ = ["MODES", "BAND_THRESHOLD", "BAND_SHARE", "band_share", "DRIFT_PERIODS", "DRIFT_RTOL",
           "DRIFT_NSIGMA", "fourier_amplitudes", "fourier_modes", "Trend", "trend", "Drift",
           "assess_drift", "ProfileHistory"]

#: The Fourier modes k (in y, wavelength L/k) whose amplitudes are measured.
MODES = (1, 2, 3)
#: A band: the largest mode amplitude over this many times its random (independent-disk) level.
BAND_THRESHOLD = 5.0
#: ... and carries at least this share of the kinetic T11 (or of nu, for concentration).
BAND_SHARE = 0.02
#: Drift is judged over this many last periods (the first period excepted).
DRIFT_PERIODS = 3
#: A trend counts when its change across the window exceeds this fraction of the mean ...
DRIFT_RTOL = 0.05
#: ... and this many standard errors of the change.
DRIFT_NSIGMA = 3.0


def band_share(mean_flow_T11: Any, kinetic_T11_imposed: Any, band_nu: Any, nu: Any) -> Any:
    """How much a band matters: the larger of its mean flow's share of the kinetic T11 (against
    the imposed profile) and its concentration amplitude over the mean area fraction."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.fmax(np.asarray(mean_flow_T11) / np.asarray(kinetic_T11_imposed),
                       np.asarray(band_nu) / np.asarray(nu))


def _phase_sums(values: Any, modes: Any) -> tuple[np.ndarray, np.ndarray, int]:
    """``sum_j x_j exp(-2 pi i k (j + 1/2) / n)`` for each k of ``modes``, the k, and n."""
    x = np.array(check_numbers("values", values, ", a non-empty 1-D array of strip values"))
    if len(x) == 0 or np.isinf(x).any():
        raise ParameterError("values must be a non-empty 1-D array of strip values, finite or "
                             f"NaN (an empty strip), got {values!r}")
    k = np.array(check_numbers("modes", modes, " (the Fourier modes k = 1, 2, ...)"))
    if not all(m >= 1 and m.is_integer() for m in k.tolist()):
        raise ParameterError(f"modes = {modes!r} is out of range: whole numbers k >= 1 (the "
                             "Fourier modes)")
    n = len(x)
    phase = np.exp(-2j * np.pi * np.outer(k, np.arange(n) + 0.5) / n)
    return phase @ x, k, n


def fourier_amplitudes(values: Any, modes: Any = MODES) -> np.ndarray:
    """Amplitudes A_k of the Fourier modes ``modes`` of strip values ``values`` (n,) sampled at
    the strip centres (j + 1/2) L / n: ``A sin(2 pi k y / L + phi)`` gives A_k = A. A mode with
    2k >= n is not resolved by n strips: its amplitude is NaN."""
    sums, k, n = _phase_sums(values, modes)
    return np.where(2 * k < n, 2.0 * np.abs(sums) / n, np.nan)


def fourier_modes(values: Any, modes: Any = MODES) -> np.ndarray:
    """The complex coefficients ``c_k = (2/n) sum_j x_j exp(-2 pi i k y_j / L)`` of the same
    modes (``x = Re(c exp(2 pi i k y / L))`` gives c_k = c, and ``|c_k|`` is A_k); NaN where
    the strips do not resolve the mode."""
    sums, k, n = _phase_sums(values, modes)
    return np.where(2 * k < n, 2.0 * sums / n, np.nan)


@dataclass(frozen=True)
class Trend:
    """A straight line fitted to a series: its ``change`` across the series' span, that change's
    standard error ``err``, the ``threshold`` a change must pass, and whether it did."""

    change: float
    err: float
    threshold: float
    mean: float
    drifting: bool

    @property
    def relative_change(self) -> float:
        return self.change / abs(self.mean) if self.mean else math.nan


def trend(t: Any, values: Any, *, rtol: float = DRIFT_RTOL, nsigma: float = DRIFT_NSIGMA,
          floor: float = 0.0) -> Trend:
    """Least-squares line through ``values`` against ``t``: drifting when its change across
    the span of ``t`` exceeds ``rtol |mean|``, ``nsigma`` standard errors and ``floor``.
    Fewer than three finite points never drift.

    Successive batches of a run are correlated (a cluster outlives a batch), so the standard
    error is that of a line through AR(1) noise: the independent-noise error times
    sqrt((1 + r) / (1 - r)), r the lag-1 autocorrelation of the residuals in time order with
    its small-sample bias (about (1 + 4 r) / n for n points with their mean taken out) added
    back, clipped to [0, 0.9]. Without it, slow swings of a steady flow read as trends."""
    rtol = real_option("rtol", rtol, 0.0)
    nsigma = real_option("nsigma", nsigma, 0.0)
    floor = real_option("floor", floor, 0.0)
    t = np.array(check_numbers("t", t))
    v = np.array(check_numbers("values", values))
    if len(t) != len(v):
        raise ParameterError(f"t and values must have the same length, got {len(t)} and {len(v)}")
    ok = np.isfinite(t) & np.isfinite(v)
    t, v = t[ok], v[ok]
    mean = float(v.mean()) if len(v) else math.nan
    if len(v) < 3 or np.ptp(t) == 0.0:
        return Trend(change=math.nan, err=math.nan, threshold=math.nan, mean=mean,
                     drifting=False)
    order = np.argsort(t, kind="stable")
    t, v = t[order], v[order]
    tc = t - t.mean()
    sxx = float(tc @ tc)
    slope = float(tc @ (v - mean)) / sxx
    resid = v - mean - slope * tc
    ss = float(resid @ resid)
    se = math.sqrt(ss / (len(v) - 2) / sxx)
    r = float(resid[1:] @ resid[:-1]) / ss if ss > 0.0 else 0.0
    r = min(max(r + (1.0 + 4.0 * r) / len(v), 0.0), 0.9)
    se *= math.sqrt((1.0 + r) / (1.0 - r))
    span = float(np.ptp(t))
    change, err = slope * span, se * span
    threshold = max(rtol * abs(mean), nsigma * err, floor)
    return Trend(change=change, err=err, threshold=threshold, mean=mean,
                 drifting=bool(abs(change) > threshold))


@dataclass(frozen=True)
class Drift:
    """The drift test over the last periods (see the module's docstring): ``drifting``, a
    sentence saying why (or why not), the ``window`` of periods (first, last) and the trend of
    each quantity by name (``kinetic_T11_imposed``, ``band_u``, ``band_nu``; the stresses'
    ``total_T11``, ``total_T22``, ``total_minus_T21``)."""

    drifting: bool
    reason: str
    window: tuple[int, int] | None
    trends: dict[str, Trend] = field(default_factory=dict)


_LABELS = {"total_T11": "T11", "total_T22": "T22", "total_minus_T21": "-T21",
           "kinetic_T11_imposed": "kinetic T11 (against the imposed profile)",
           "band_u": "the velocity band amplitude", "band_nu": "the concentration band amplitude"}


def assess_drift(batch_period: Any, batch_time: Any, series: dict[str, Any],
                 floors: dict[str, float] | None = None, *, periods: int = DRIFT_PERIODS,
                 rtol: float = DRIFT_RTOL, nsigma: float = DRIFT_NSIGMA) -> Drift:
    """The drift test of per-batch ``series`` (name -> (B,) values, NaN where unknown) over the
    last ``periods`` periods of ``batch_period`` (B,), the periods 1, 2, ... of the batches,
    the first period excepted, against ``batch_time`` (B,); ``floors``: name -> the smallest
    change that counts (>= 0)."""
    periods = int_option("periods", periods, 1)
    rtol = real_option("rtol", rtol, 0.0)
    nsigma = real_option("nsigma", nsigma, 0.0)
    bp = np.array(check_numbers("batch_period", batch_period, " (the period 1, 2, ... of each "
                                "batch)"))
    if not all(p >= 1 and p.is_integer() for p in bp.tolist()):
        raise ParameterError(f"batch_period = {batch_period!r} is out of range: whole numbers "
                             ">= 1 (the period of each batch)")
    batches = len(bp)
    t = np.array(check_numbers("batch_time", batch_time, " (the time of each batch)"))
    if not isinstance(series, dict) or not isinstance(floors, dict | None):
        raise ParameterError(f"series and floors must be dicts of name -> values (floors: "
                             f"name -> number, or None), got {type(series).__name__} and "
                             f"{type(floors).__name__}")
    values = {name: np.array(check_numbers(f"series[{name!r}]", v, " (one value per batch)"))
              for name, v in series.items()}
    floors = {name: real_option(f"floors[{name!r}]", f, 0.0, why=" (a change that counts)")
              for name, f in (floors or {}).items()}
    lengths = {len(t)} | {len(v) for v in values.values()}
    if lengths - {batches}:
        raise ParameterError(f"batch_period, batch_time and every series must have one length "
                             f"(one value per batch): {batches} periods, {len(t)} times, "
                             f"series of {sorted({len(v) for v in values.values()})}")
    if batches == 0 or bp.max() < 2:
        return Drift(drifting=False, reason="too few periods to judge a drift", window=None)
    last = int(bp.max())
    first = max(2, last - periods + 1)
    sel = bp >= first
    t = t[sel]
    trends = {name: trend(t, v[sel], rtol=rtol, nsigma=nsigma, floor=floors.get(name, 0.0))
              for name, v in values.items()}
    bad = [name for name, tr in trends.items() if tr.drifting]
    where = f"periods {first}-{last}" if first < last else f"period {last}"
    if bad:
        name = bad[0]
        tr = trends[name]
        reason = (f"drifting: {_LABELS.get(name, name)} "
                  f"{'rose' if tr.change > 0 else 'fell'} by {tr.change:.3g} "
                  f"({100 * tr.relative_change:+.1f}%) over {where}, beyond "
                  f"{100 * rtol:g}% and {nsigma:g} standard errors ({nsigma * tr.err:.3g})")
    else:
        reason = f"no drift over {where}"
    return Drift(drifting=bool(bad), reason=reason, window=(first, last), trends=trends)


@dataclass(frozen=True)
class ProfileHistory:
    """The strip profile over time (``measure=(..., "profile")``): each period's
    :class:`~granshear.observers.Profile` and, per period and per batch (a tenth of a period),
    the band amplitudes and both kinetic stresses.

    Per period (first axis: periods 1..P): ``u_modes``, ``nu_modes`` (P, K) the amplitudes A_k
    of u - u_imposed (gamma d) and of nu at k = ``modes``; ``velocity_noise``,
    ``concentration_noise`` (P,) their random levels; ``kinetic_stress`` (against each period's
    measured profile) and ``kinetic_stress_imposed`` (P, 2, 2) in rho d^2 gamma^2, whose
    difference is the mean-flow stress of the band.

    Per batch (first axis: batches in order): ``batch_period`` (B,) the period of each batch,
    ``batch_time`` (B,) the strain gamma t at its end, ``batch_duration`` (B,) its length
    (in 1/gamma, as ``Period.duration``), and ``batch_u_modes``,
    ``batch_nu_modes``, ``batch_velocity_noise``, ``batch_concentration_noise``,
    ``batch_kinetic_stress`` (against the batch's own measured profile) and
    ``batch_kinetic_stress_imposed`` as above.

    ``drift`` is the drift test over the last periods (:func:`assess_drift`).
    """

    modes: tuple[int, ...]
    periods: tuple[Any, ...]
    u_modes: np.ndarray
    nu_modes: np.ndarray
    velocity_noise: np.ndarray
    concentration_noise: np.ndarray
    kinetic_stress: np.ndarray
    kinetic_stress_imposed: np.ndarray
    batch_period: np.ndarray
    batch_time: np.ndarray
    batch_duration: np.ndarray
    batch_u_modes: np.ndarray
    batch_nu_modes: np.ndarray
    batch_velocity_noise: np.ndarray
    batch_concentration_noise: np.ndarray
    batch_kinetic_stress: np.ndarray
    batch_kinetic_stress_imposed: np.ndarray
    drift: Drift

    @property
    def band_u(self) -> np.ndarray:
        """(P,) the largest velocity mode amplitude of each period, in gamma d."""
        return read_only(_nanmax(self.u_modes))

    @property
    def band_nu(self) -> np.ndarray:
        """(P,) the largest concentration mode amplitude of each period."""
        return read_only(_nanmax(self.nu_modes))

    @property
    def band_ratio(self) -> np.ndarray:
        """(P,) the larger of band_u / velocity_noise and band_nu / concentration_noise."""
        with np.errstate(invalid="ignore", divide="ignore"):
            r = np.fmax(self.band_u / self.velocity_noise,
                        self.band_nu / self.concentration_noise)
        return read_only(r)

    @property
    def band_share(self) -> np.ndarray:
        """(P,) how much each period's band matters (:func:`band_share`)."""
        imposed, measured = self.kinetic_stress_imposed[:, 0, 0], self.kinetic_stress[:, 0, 0]
        nu = np.array([np.mean(p.nu) for p in self.periods])
        return read_only(band_share(imposed - measured, imposed, self.band_nu, nu))

    @property
    def band(self) -> bool:
        """Whether the last period has a band: band_ratio > BAND_THRESHOLD and
        band_share >= BAND_SHARE."""
        if not len(self.band_ratio):
            return False
        return bool(self.band_ratio[-1] > BAND_THRESHOLD and self.band_share[-1] >= BAND_SHARE)

    @classmethod
    def from_records(cls, periods: list, batches: list[dict], drift: Drift,
                     modes: tuple[int, ...] = MODES) -> ProfileHistory:
        """From each period's Profile and the per-batch records of the run protocol."""
        k = len(modes)

        def stack(profiles: Any, attr: str, shape: tuple[int, ...]) -> np.ndarray:
            vals = [getattr(p, attr) if not isinstance(p, dict) else p[attr] for p in profiles]
            return read_only(np.array(vals, dtype=np.float64).reshape((len(vals),) + shape))

        def tensors(rows: list, key: str) -> np.ndarray:
            a = np.array([r[key] for r in rows], dtype=np.float64).reshape(-1, 3)
            return read_only(np.stack([a[:, [0, 1]], a[:, [1, 2]]], axis=1))

        return cls(
            modes=tuple(modes), periods=tuple(periods),
            u_modes=read_only(np.array([fourier_amplitudes(p.u - p.u_imposed, modes)
                                      for p in periods]).reshape(-1, k)),
            nu_modes=read_only(np.array([fourier_amplitudes(p.nu, modes)
                                       for p in periods]).reshape(-1, k)),
            velocity_noise=stack(periods, "velocity_noise", ()),
            concentration_noise=stack(periods, "concentration_noise", ()),
            kinetic_stress=stack(periods, "kinetic_stress", (2, 2)),
            kinetic_stress_imposed=stack(periods, "kinetic_stress_imposed", (2, 2)),
            batch_period=read_only([b["period"] for b in batches], dtype=np.int64),
            batch_time=read_only([b["time"] for b in batches]),
            batch_duration=read_only([b["duration"] for b in batches]),
            batch_u_modes=stack(batches, "u_modes", (k,)),
            batch_nu_modes=stack(batches, "nu_modes", (k,)),
            batch_velocity_noise=stack(batches, "velocity_noise", ()),
            batch_concentration_noise=stack(batches, "concentration_noise", ()),
            batch_kinetic_stress=tensors(batches, "kinetic"),
            batch_kinetic_stress_imposed=tensors(batches, "kinetic_imposed"),
            drift=drift,
        )

    def to_dict(self) -> dict[str, Any]:
        """Flat columns for a sweep's row: the last period's band amplitudes and both kinetic
        stresses, the drift test, and per-period series ``period<i>_...``."""
        d: dict[str, Any] = {}
        if not self.periods:
            return d
        last = self.periods[-1]
        for name, i, j in (("T11", 0, 0), ("T22", 1, 1), ("T21", 1, 0)):
            d[f"profile_kinetic_{name}"] = float(last.kinetic_stress[i, j])
            d[f"profile_kinetic_{name}_imposed"] = float(last.kinetic_stress_imposed[i, j])
            d[f"profile_mean_flow_{name}"] = float(last.mean_flow_stress[i, j])
        for n, k in enumerate(self.modes):
            d[f"band_u_A{k}"] = float(self.u_modes[-1, n])
            d[f"band_nu_A{k}"] = float(self.nu_modes[-1, n])
        d.update(band_u=float(self.band_u[-1]), band_nu=float(self.band_nu[-1]),
                 band_u_noise=float(self.velocity_noise[-1]),
                 band_nu_noise=float(self.concentration_noise[-1]),
                 band_ratio=float(self.band_ratio[-1]), band_share=float(self.band_share[-1]),
                 band=self.band,
                 drifting=self.drift.drifting, drift_reason=self.drift.reason)
        for name, tr in self.drift.trends.items():
            d[f"drift_{name}_change"] = tr.change
            d[f"drift_{name}_relative"] = tr.relative_change
        for p in range(len(self.periods)):
            d[f"period{p + 1}_kinetic_T11_imposed"] = float(self.kinetic_stress_imposed[p, 0, 0])
            d[f"period{p + 1}_kinetic_T11"] = float(self.kinetic_stress[p, 0, 0])
            d[f"period{p + 1}_band_u"] = float(self.band_u[p])
            d[f"period{p + 1}_band_nu"] = float(self.band_nu[p])
            d[f"period{p + 1}_band_ratio"] = float(self.band_ratio[p])
        return d


def _nanmax(a: np.ndarray) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    if a.size == 0:
        return np.zeros(a.shape[:1])
    out = np.full(a.shape[0], np.nan)
    ok = np.isfinite(a).any(axis=1)
    out[ok] = np.nanmax(a[ok], axis=1)
    return out
