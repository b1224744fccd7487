"""The strip profiles of mean velocity and concentration, and the drift test."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .. import _core
from .._arrays import read_only
from ..bands import MODES, Drift, ProfileHistory, assess_drift, fourier_amplitudes
from ..checks import int_option
from .base import Measurement, RunView

#: The fewest strips: the band modes k = 1, 2, 3 (MODES) are resolved only by n > 2k strips.
MIN_STRIPS = 2 * max(MODES) + 1
#: The most strips (the core's bound).
MAX_STRIPS = _core.PROFILE_MAX_STRIPS


@dataclass(frozen=True)
class Profile:
    """The measured (strip- and time-averaged) mean-velocity and concentration profiles, and the
    kinetic stress against the measured profile beside the one against the imposed profile
    (SPEC section 4: a large-scale mode raises the latter).

    ``y`` strip centres in d; ``u`` measured mean velocity and ``u_imposed`` = gamma (y - L/2),
    both in gamma d; ``v`` the measured mean y-velocity (gamma d); ``nu`` the strip's area
    fraction; ``kinetic_stress`` and ``kinetic_stress_imposed`` (2, 2) in rho d^2 gamma^2. Their
    difference is the ``mean_flow_stress``, the strips' mean-flow energy (a band's): with
    du = u - u_imposed, ``(1/n) sum_j nu_j [[du du, du v], [v du, v v]]_j``.

    ``velocity_noise`` and ``concentration_noise`` are the root-mean-square Fourier amplitudes
    of strip means of independent disks, 2 sqrt(<C_x^2>/J)/gamma and 2 nu/sqrt(J) (see
    :mod:`granshear.bands`): a mode amplitude well above them is structure, not noise."""

    y: np.ndarray
    u: np.ndarray
    u_imposed: np.ndarray
    nu: np.ndarray
    kinetic_stress: np.ndarray
    kinetic_stress_imposed: np.ndarray
    v: np.ndarray
    velocity_noise: float
    concentration_noise: float

    @property
    def mean_flow_stress(self) -> np.ndarray:
        """(2, 2) the strips' mean-flow stress, kinetic_stress_imposed - kinetic_stress."""
        du = self.u - self.u_imposed
        return read_only([[np.mean(self.nu * du * du), np.mean(self.nu * du * self.v)],
                        [np.mean(self.nu * self.v * du), np.mean(self.nu * self.v * self.v)]])

    def u_modes(self, modes=MODES) -> np.ndarray:
        """Amplitudes A_k of u - u_imposed (gamma d) at k = ``modes``."""
        return fourier_amplitudes(self.u - self.u_imposed, modes)

    def nu_modes(self, modes=MODES) -> np.ndarray:
        """Amplitudes A_k of nu(y) at k = ``modes``."""
        return fourier_amplitudes(self.nu, modes)


@dataclass(frozen=True)
class ProfileMeasure(Measurement):
    """Strip sums of the peculiar velocity in the core (``strips`` strips across y). Besides the
    measured period's :class:`Profile`, the run keeps each period's and the band amplitudes and
    kinetic stresses of each batch (:class:`~granshear.bands.ProfileHistory`), and judges
    whether the flow drifts.

    Parameters
    ----------
    strips : int, optional
        Strips across y: 7 <= strips <= 10^6, so that the band modes k = 1, 2, 3 are resolved
        (a mode needs 2k < strips), and at most the scene's disks (checked before the run);
        default one strip per 2 d, at least 7.
    """

    strips: int | None = None
    name: ClassVar[str] = "profile"

    def __post_init__(self) -> None:
        if self.strips is not None:
            why = (f" (the band modes k = {', '.join(map(str, MODES))} need more than 2k "
                   "strips)")
            object.__setattr__(self, "strips",
                               int_option("strips", self.strips, MIN_STRIPS, MAX_STRIPS, why))

    def check(self, scene: Any) -> None:
        if self.strips is not None:
            int_option("strips", self.strips, MIN_STRIPS, max(MIN_STRIPS, scene.n_disks),
                       why=f" for this scene (its {scene.n_disks} disks: a strip's mean needs "
                       "disks, and every strip is kept for every batch)")

    def resolved_strips(self, L: float) -> int:
        return self.strips if self.strips is not None else max(MIN_STRIPS, round(L / 2))

    def core_keywords(self, scene: Any) -> dict[str, Any]:
        return {"profile_strips": self.resolved_strips(scene.L)}

    def new_state(self) -> dict[str, Any]:
        # The open period's strip sums, every finished period's, and a record per batch.
        return {"open": None, "periods": [], "batches": []}

    def on_batch(self, state: dict[str, Any], run: RunView) -> None:
        """Take the strip sums of the batch just finished: add them to the open period's and
        keep the batch's band amplitudes and kinetic stresses."""
        sc, batch = run.scene, run.batch
        sums = run.sim.take_profile()
        if sums is None:
            return
        state["open"] = (sums if state["open"] is None
                         else np.asarray(state["open"]) + sums).tolist()
        p = self.from_core(sums, sc._L, sc.gamma, batch.duration)
        k, ki = p.kinetic_stress, p.kinetic_stress_imposed
        state["batches"].append(dict(
            period=run.period, time=float(run.sim.time * sc.gamma), duration=batch.duration,
            u_modes=p.u_modes().tolist(), nu_modes=p.nu_modes().tolist(),
            velocity_noise=p.velocity_noise, concentration_noise=p.concentration_noise,
            kinetic=[k[0, 0], k[0, 1], k[1, 1]], kinetic_imposed=[ki[0, 0], ki[0, 1], ki[1, 1]]))

    def on_period_end(self, state: dict[str, Any], run: RunView) -> None:
        state["periods"].append(state["open"])
        state["open"] = None

    def drift(self, state: dict[str, Any], run: RunView) -> Drift | None:
        """The drift test (granshear.bands) over the per-batch records of the last periods."""
        recs = state["batches"]
        if not recs:
            return None
        series = {"kinetic_T11_imposed": [r["kinetic_imposed"][0] for r in recs],
                  "band_u": _nanmax_rows([r["u_modes"] for r in recs]),
                  "band_nu": _nanmax_rows([r["nu_modes"] for r in recs])}
        floors = {"band_u": float(np.mean([r["velocity_noise"] for r in recs])),
                  "band_nu": float(np.mean([r["concentration_noise"] for r in recs]))}
        return assess_drift([r["period"] for r in recs], [r["time"] for r in recs], series,
                            floors)

    def result(self, state: dict[str, Any], run: RunView) -> dict[str, Any]:
        sc = run.scene
        if not state["periods"] or state["periods"][-1] is None:
            return {}
        periods = [self.from_core(sums, sc._L, sc.gamma, sum(b.duration for b in batches))
                   for sums, batches in zip(state["periods"], run.periods, strict=False)
                   if sums is not None]
        out: dict[str, Any] = {"profile": periods[-1]}
        drift = self.drift(state, run)
        if drift is not None:
            out["profile_history"] = ProfileHistory.from_records(periods, state["batches"], drift)
        return out

    def from_core(self, sums, L: float, gamma: float, duration: float) -> Profile:
        y, nu, (mean_cx, mean_cy) = strip_means(sums, L, duration)
        count, cx, cy, cxx, cxy, cyy = np.asarray(sums, dtype=float).T
        scale = math.pi / 4.0 / (L**2 * gamma**2 * duration)

        def tensor(xx, xy, yy):
            return read_only([[xx.sum(), xy.sum()], [xy.sum(), yy.sum()]]) * scale

        measured = tensor(cxx - mean_cx * cx, cxy - mean_cx * cy, cyy - mean_cy * cy)
        imposed = tensor(cxx, cxy, cyy)
        imposed_u = gamma * (y - L / 2)
        disks = count.sum() / duration  # J: every disk is in one strip at every instant
        c2 = (cxx - mean_cx * cx).sum() / count.sum() if count.sum() > 0 else 0.0
        return Profile(y=read_only(y), u=read_only((imposed_u + mean_cx) / gamma),
                       u_imposed=read_only(imposed_u / gamma), nu=read_only(nu),
                       kinetic_stress=read_only(measured), kinetic_stress_imposed=imposed,
                       v=read_only(mean_cy / gamma),
                       velocity_noise=2.0 * math.sqrt(max(c2, 0.0) / disks) / gamma,
                       concentration_noise=2.0 * float(nu.mean()) / math.sqrt(disks))


def strip_means(sums, L: float, duration: float):
    """From a batch's strip sums (``take_profile()``: per strip the time integrals of the disk
    count, sum C_x, C_y, C_x C_x, C_x C_y, C_y C_y over ``duration``, C against the imposed
    shear): the strip centres y, each strip's area fraction of equal disks, and its mean
    (C_x, C_y) (0 in a strip no disk visited)."""
    count, cx, cy = np.asarray(sums, dtype=float).T[:3]
    n = len(count)
    y = (np.arange(n) + 0.5) * L / n
    with np.errstate(invalid="ignore", divide="ignore"):
        mean_cx = np.where(count > 0, cx / count, 0.0)
        mean_cy = np.where(count > 0, cy / count, 0.0)
    nu = count / duration * (math.pi / 4) / (L * L / n)
    return y, nu, (mean_cx, mean_cy)


def _nanmax_rows(rows: list) -> list[float]:
    """The largest finite value of each row (NaN for a row with none)."""
    out = []
    for r in rows:
        a = np.asarray(r, dtype=float)
        a = a[np.isfinite(a)]
        out.append(float(a.max()) if len(a) else math.nan)
    return out
