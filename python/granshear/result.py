"""What a run returns: stresses with error bars, the per-period history and diagnostics."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ._arrays import read_only
from ._jsontext import strict_json
from .scene import Scene

if TYPE_CHECKING:
    from .bands import Drift
    from .spectrum import Spectrum

__all__ = ["Stress", "Period", "Result", "OverlapDiagnostics", "SoftDiagnostics",
           "EventDiagnostics", "Diagnostics"]

_COMPONENTS = (("T11", 0, 0), ("T12", 0, 1), ("T21", 1, 0), ("T22", 1, 1))
_PARTS = ("kinetic", "collisional", "total")


@dataclass(frozen=True)
class Stress:
    """Stress tensors, dimensionless by rho d^2 gamma^2 with rho = 4 m / (pi d^2) (SPEC 5).

    Each is a (2, 2) array ``[[T11, T12], [T21, T22]]``, pressure-like: normal stresses are
    positive in compression and, for gamma > 0, ``T21 < 0``; ``shear_stress = -T21``.

    - ``kinetic``: T_k* = nu <C C> / (d gamma)^2, time-averaged, C the peculiar velocity.
    - ``collisional``: T_c* = (pi/4) sum_collisions d (m/2)(1 + e)(g.k) k k / (L^2 Theta).
    - ``*_err``: standard errors from the 10 batch means of the measured period. Batches of a
      few tens of collisions per disk are correlated in dense flows, which makes these low:
      at nu = 0.6 (periods of 500 collisions per disk) by about 30% against the scatter of
      independent runs (``docs/accuracy/noise_check.py``). For an error bar to publish, run
      seeds, or let :func:`granshear.advise` size the run (it measures the real scatter).
    """

    kinetic: np.ndarray
    collisional: np.ndarray
    kinetic_err: np.ndarray
    collisional_err: np.ndarray
    total_err: np.ndarray

    @property
    def total(self) -> np.ndarray:
        return read_only(self.kinetic + self.collisional)

    @property
    def shear_stress(self) -> float:
        """-T21 of the total stress."""
        return float(-self.total[1, 0])

    def table(self) -> str:
        """A readable table of T11, -T21, T22 (and T12) for each part, with errors."""
        rows = [("kinetic", self.kinetic, self.kinetic_err),
                ("collisional", self.collisional, self.collisional_err),
                ("total", self.total, self.total_err)]
        head = f"{'T / (rho d^2 gamma^2)':<22}" + "".join(
            f"{c:>18}" for c in ("T11", "-T21", "T22", "-T12"))
        lines = [head]
        for name, t, err in rows:
            vals = [(t[0, 0], err[0, 0]), (-t[1, 0], err[1, 0]),
                    (t[1, 1], err[1, 1]), (-t[0, 1], err[0, 1])]
            lines.append(f"{name:<22}" + "".join(f"{v:>10.4f} ± {s:<6.4f}" for v, s in vals))
        return "\n".join(lines)

    @staticmethod
    def columns() -> tuple[str, ...]:
        """The keys of :meth:`to_dict`, in its order: ``kinetic_T11``, ``kinetic_T11_err``, ...
        (a sweep's table has them even where every point failed)."""
        return tuple(f"{part}_{name}{err}" for part in _PARTS for name, _, _ in _COMPONENTS
                     for err in ("", "_err"))

    def to_dict(self) -> dict[str, float]:
        out: dict[str, float] = {}
        for part in _PARTS:
            t = getattr(self, part)
            err = getattr(self, f"{part}_err")
            for name, i, j in _COMPONENTS:
                out[f"{part}_{name}"] = float(t[i, j])
                out[f"{part}_{name}_err"] = float(err[i, j])
        return out


@dataclass(frozen=True)
class OverlapDiagnostics:
    """The overlap method's step controller: the last step ``dt``, ``dt_history`` (n, 2) of
    (time, dt) after every retune of the run, the retunes and how many the first-contact floor
    and the speed cap bound, and the neighbour-list rebuilds."""

    dt: float
    dt_history: np.ndarray = field(repr=False)
    retunes: int
    floor_bound: int
    cap_bound: int
    rebuilds: int
    #: Whether the batch sums' overlaps and steps mean something (detected overlaps, steps).
    overlaps: bool = field(default=True, init=False, repr=False)

    @property
    def controller(self) -> dict[str, int]:
        return {"retunes": self.retunes, "floor_bound": self.floor_bound,
                "cap_bound": self.cap_bound}


@dataclass(frozen=True)
class SoftDiagnostics:
    """Soft disks: the fixed step ``dt`` and the neighbour-list rebuilds."""

    dt: float
    rebuilds: int
    overlaps: bool = field(default=True, init=False, repr=False)


@dataclass(frozen=True)
class EventDiagnostics:
    """The event-driven method: the TC time ``tc``, the collisions it made elastic
    (``tc_fired``) and the events of the run."""

    tc: float
    tc_fired: int
    events: int
    #: Hard disks never overlap and there are no steps: those sums mean nothing here.
    overlaps: bool = field(default=False, init=False, repr=False)


Diagnostics = OverlapDiagnostics | SoftDiagnostics | EventDiagnostics


@dataclass(frozen=True)
class Period:
    """One period of the run protocol (each disk has `collisions_per_disk` collisions).
    ``mean_overlap``, ``repeat_fraction`` and ``dt_mean`` are None for the event-driven
    strategy (no overlaps, no steps).

    Units: ``duration`` and ``dt_mean`` (the mean step) are simulated time in 1/gamma,
    ``temperature`` is in (gamma d)^2 and the stresses in rho d^2 gamma^2 (docs/physics.md,
    "Units and conventions"), ``mean_overlap`` is a fraction of d, ``wall_time`` seconds on
    the clock."""

    index: int
    stress: Stress
    temperature: float
    duration: float
    steps: int
    collisions: int
    collisions_per_disk: float
    mean_overlap: float | None
    repeat_fraction: float | None
    dt_mean: float | None
    wall_time: float


@dataclass(frozen=True)
class Result:
    """The outcome of :func:`granshear.simulate`.

    ``stress`` holds the measured period's stresses; ``periods`` every period's, so the
    approach to the steady state can be checked. Counting convention: a collision involves two
    disks, so ``collisions_per_disk = 2 N_coll / J`` and ``steps_per_collision`` is the number of
    steps in the mean time between one disk's collisions, ``steps J / (2 N_coll)``. ``steps``
    and ``collisions`` count the whole run; ``collisions_per_disk``, ``steps_per_collision``,
    the overlaps and ``repeat_fraction`` the measured period, as the stresses do.

    The event-driven strategy has no steps and no overlaps: ``steps_per_collision``,
    ``mean_overlap``, ``mean_overlap_first``, ``max_overlap`` and ``repeat_fraction`` are None
    for it, ``steps`` counts its events, and its TC counts are in ``diagnostics``.
    """

    scene: Scene
    stress: Stress
    periods: tuple[Period, ...]
    temperature: float
    temperature_err: float
    anisotropy: dict[str, float]
    steps: int
    collisions: int
    collisions_per_disk: float
    steps_per_collision: float | None
    mean_overlap: float | None
    mean_overlap_first: float | None
    max_overlap: float | None
    repeat_fraction: float | None
    steady: bool
    steady_reason: str
    measured_period: int
    wall_time: float
    #: The threads its steps ran on: those asked for, except 1 for the event-driven strategy
    #: (sequential) and for cells of fewer than 4,096 disks (every pass on one thread).
    threads: int
    #: The overlap method's (time, dt) after every retune, (n, 2); empty for the others.
    dt_history: np.ndarray
    #: The overlap method's controller counts (retunes, floor_bound, cap_bound); {} otherwise.
    controller: dict[str, int]
    #: "overlap", "soft" or "event".
    strategy: str
    #: The typed diagnostics of the strategy that ran.
    diagnostics: Diagnostics = field(repr=False)
    #: The final state: positions (J, 2) in the cell, lab-frame velocities (J, 2), and the
    #: Lees-Edwards offset (d) at which the row of images above the cell is shifted.
    positions: np.ndarray = field(repr=False)
    velocities: np.ndarray = field(repr=False)
    offset: float = 0.0
    #: Disk diameters in d (disks of several sizes only; None for equal disks).
    diameters: np.ndarray | None = field(default=None, repr=False)
    meta: dict[str, Any] = field(default_factory=dict)
    #: The measured period's concentration spectrum (``measure=("stress", "spectrum")``).
    spectrum: Spectrum | None = field(default=None, repr=False)
    #: Rough disks: ``mean_spin`` (in gamma; the mean flow turns at -1/2), ``spin_temperature``
    #: I <w'^2> / m in (gamma d)^2, ``spin_temperature_ratio`` (to the translational T),
    #: ``couple_stress`` (x, y) in rho d^3 gamma^2 and ``stress_antisymmetric``,
    #: (T21 - T12) / 2 of the collisional stress.
    spin: dict[str, Any] | None = field(default=None, repr=False)
    #: The measured period's other measurements, by name (see ``pair_correlation`` etc.).
    measurements: dict[str, Any] = field(default_factory=dict, repr=False)
    #: ``simulate(..., accuracy=)``: the :class:`~granshear.advisor.Advice` that chose the run.
    advice: Any = field(default=None, repr=False)
    #: The stresses' drift test over the last periods (every run; a
    #: :class:`~granshear.bands.Drift`, its window None before the third period).
    stress_drift: Drift | None = field(default=None, repr=False)

    @property
    def pair_correlation(self):
        """g(r, theta) (``measure=(..., "pair_correlation")``), or None."""
        return self.measurements.get("pair_correlation")

    @property
    def velocity_distribution(self):
        """Distribution of the peculiar velocities (``"velocity_distribution"``), or None."""
        return self.measurements.get("velocity_distribution")

    @property
    def snapshots(self):
        """Frames at zero offset (``"snapshots"``), or None."""
        return self.measurements.get("snapshots")

    @property
    def trajectory(self):
        """The GSD file written as the run went (``simulate(..., trajectory=...)``): a
        :class:`~granshear.measure.TrajectoryFile` (``path``, ``frames``, ``every``), or None."""
        return self.measurements.get("trajectory")

    @property
    def profile(self):
        """Measured mean-velocity profile and the kinetic stress against it (``"profile"``)."""
        return self.measurements.get("profile")

    @property
    def profile_history(self):
        """Each period's profile, and per period and per batch the band amplitudes and both
        kinetic stresses, with the drift test (``"profile"``; a
        :class:`~granshear.bands.ProfileHistory`), or None."""
        return self.measurements.get("profile_history")

    @property
    def drift(self):
        """The drift test over the last periods (``"profile"``; a
        :class:`~granshear.bands.Drift`), or None. A drifting run is not ``steady``."""
        history = self.profile_history
        return history.drift if history is not None else None

    @property
    def collision_statistics(self):
        """Collision rate and impact speeds (``"collisions"``), or None."""
        return self.measurements.get("collisions")

    @property
    def n_disks(self) -> int:
        return self.scene.n_disks

    @property
    def nu(self) -> float:
        """The area fraction the disks really fill, J pi d^2 / (4 L^2)."""
        return self.scene.real_nu

    @property
    def L(self) -> float:  # noqa: N802 (the paper's symbol)
        return self.scene._L

    @property
    def e(self) -> float:
        return self.scene._e

    def __repr__(self) -> str:
        return (f"Result(nu={self.nu:.4f}, e={self.e}, L={self.L}, n_disks={self.n_disks}, "
                f"seed={self.scene.seed}, steady={self.steady}, "
                f"shear_stress={self.stress.shear_stress:.4f})")

    def summary(self) -> str:
        """The stress table with the scene, the protocol and the method's diagnostics."""
        s = self.scene
        state = (f"steady ({self.steady_reason}); measured over period {self.measured_period}"
                 if self.steady else f"NOT STEADY: {self.steady_reason}; values of the last period")
        tolerance = s.tolerance  # None only for the other strategies
        if self.strategy == "overlap" and tolerance is not None:
            rule = "" if s.correction is None else ", contact-time correction"
            knob = f"tolerance = {100 * tolerance:.3g}% of d{rule}"
        elif self.strategy == "soft":
            knob = f"soft disks, contact time {s.resolved_contact_time():.3g} / gamma"
        else:
            knob = "event-driven"
        if self.steps_per_collision is not None:
            method = (f"{self.steps} steps and {self.collisions} collisions in all; measured "
                      f"period: {self.collisions_per_disk:.0f} collisions per disk "
                      f"(counted 2 N/J), {self.steps_per_collision:.1f} steps per collision "
                      f"time, mean overlap "
                      f"{self.mean_overlap:.4f} d ({100 * (self.repeat_fraction or 0):.0f}% "
                      f"repeat contacts), ")
        else:
            d = self.diagnostics
            fired = f", {d.tc_fired} made elastic by the TC rule" if hasattr(d, "tc_fired") else ""
            method = (f"{self.steps} events and {self.collisions} collisions in all{fired}; "
                      f"measured period: {self.collisions_per_disk:.0f} collisions per disk "
                      f"(counted 2 N/J), ")
        lines = [
            f"granshear: nu = {self.nu:.4f} (J = {self.n_disks}), e = {s.e}, L/d = {s.L:.2f}, "
            f"{knob}, seed = {s.seed}",
            state,
            self.stress.table(),
            f"temperature T/(gamma d)^2 = {self.temperature:.4f} ± {self.temperature_err:.4f};"
            f" anisotropy <uu>/tr = {self.anisotropy['uu']:.4f}, <vv>/tr = "
            f"{self.anisotropy['vv']:.4f}, -<uv>/tr = {self.anisotropy['uv']:.4f}",
            f"{method}wall {self.wall_time:.2f} s on {self.threads} thread(s)",
        ]
        if self.spin is not None:
            lines.append(f"rough disks: mean spin {self.spin['mean_spin']:.4f} gamma, spin "
                         f"temperature / translational = {self.spin['spin_temperature_ratio']:.4f}")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """Flat, JSON-friendly: one row of a sweep's DataFrame. ``nu`` is the area fraction
        the disks fill, then how the run was made (:meth:`Scene.settings`), then what it
        measured."""
        d: dict[str, Any] = dict(nu=self.nu, **self.scene.settings(), n_disks=self.n_disks,
                                 steady=self.steady, steady_reason=self.steady_reason)
        d.update(self.stress.to_dict())
        d.update(
            temperature=self.temperature, temperature_err=self.temperature_err,
            anisotropy_uu=self.anisotropy["uu"], anisotropy_vv=self.anisotropy["vv"],
            anisotropy_uv=self.anisotropy["uv"], steps=self.steps, collisions=self.collisions,
            collisions_per_disk=self.collisions_per_disk,
            steps_per_collision=self.steps_per_collision, mean_overlap=self.mean_overlap,
            mean_overlap_first=self.mean_overlap_first, max_overlap=self.max_overlap,
            repeat_fraction=self.repeat_fraction, periods=len(self.periods),
            wall_time=self.wall_time, threads=self.threads,
        )
        d.update({f"controller_{k}": v for k, v in self.controller.items()})
        if isinstance(self.diagnostics, EventDiagnostics):
            d.update(tc=self.diagnostics.tc, tc_fired=self.diagnostics.tc_fired)
        if self.spin is not None:
            d.update({f"spin_{k}": v for k, v in self.spin.items() if not isinstance(v, list)})
        if self.spectrum is not None:
            d.update({f"spectrum_{k}": v for k, v in self.spectrum.metrics.items()})
            d["spectrum_n_snapshots"] = self.spectrum.n_snapshots
        if self.stress_drift is not None:
            trends = self.stress_drift.trends
            d["stress_drifting"] = self.stress_drift.drifting
            for q, name in (("T11", "total_T11"), ("T22", "total_T22"),
                            ("-T21", "total_minus_T21")):
                d[f"stress_drift_{q}_relative"] = (trends[name].relative_change
                                                   if name in trends else math.nan)
        if self.profile_history is not None:
            d.update(self.profile_history.to_dict())
        if (c := self.collision_statistics) is not None:
            d.update(collisions_rate_per_disk=float(c.rate_per_disk),
                     collisions_mean_impact_speed=float(c.mean_impact_speed))
        if (v := self.velocity_distribution) is not None:
            d.update(velocity_distribution_flatness_x=float(v.flatness_x),
                     velocity_distribution_flatness_y=float(v.flatness_y))
        if (g := self.pair_correlation) is not None:
            peak = int(np.argmax(g.g_r))  # its highest point: the contact shell
            d.update(pair_correlation_peak_r=float(g.r[peak]),
                     pair_correlation_peak_g=float(g.g_r[peak]))
        return d

    def plot_snapshot(self, *, path=None, title=None):
        """The disks in the cell at the end of the run, their sliding images at its final offset,
        and the shear arrows (HL91 Fig. 3)."""
        from .plot.microstructure import snapshot

        if title is None:
            title = f"nu = {self.nu:.3f}, e = {self.e}, L/d = {self.L:.2f}"
        return snapshot(self.positions, self.L, offset=self.offset, diameters=self.diameters,
                        path=path, title=title)

    def animate(self, path, *, frames: slice | None = None, **kwargs):
        """Write an animation (``.gif``, or ``.mp4`` with ffmpeg) of the cell and its sliding
        images, from the run's trajectory (``simulate(..., trajectory=...)``), else from its
        snapshots (``measure=(..., "snapshots")``, all at zero offset); ``frames`` picks some
        (``slice(-50, None)``: the last 50). Keywords go to
        :func:`granshear.plot.animation.animate`; returns the path written."""
        from .plot.animation import animate

        if self.trajectory is not None:
            chosen = self.trajectory.read()
        elif self.snapshots is not None and len(self.snapshots):
            chosen = list(self.snapshots)
        else:
            raise ValueError("this run kept no frames to animate: simulate(..., "
                             "trajectory='run.gsd') or measure=(..., 'snapshots')")
        kwargs.setdefault("title", f"nu = {self.nu:.3f}, e = {self.e}, L/d = {self.L:.2f}")
        return animate(chosen if frames is None else chosen[frames], path, L=self.L,
                       shear_rate=self.scene.gamma, **kwargs)

    def plot_spectrum(self, *, zoom=None, path=None):
        """Contours of <F^2> over the frequency square and a zoom on the peak (HL91 Figs 4-5)."""
        if self.spectrum is None:
            raise ValueError("this run measured no spectrum: simulate(..., measure=('stress', "
                             "'spectrum'))")
        from .plot.microstructure import spectrum

        return spectrum(self.spectrum, zoom=zoom, path=path)

    def theory(self, *, g0: str = "henderson"):
        """The kinetic theory beside these stresses: dilute for the kinetic part, dense for the
        collisional part, and the full theory for both (see :mod:`granshear.comparison`)."""
        from .comparison import compare_with_theory

        return compare_with_theory(self, g0=g0)

    def to_json(self) -> str:
        """:meth:`to_dict` as strict JSON: a value not measured (NaN) is null."""
        return strict_json(self.to_dict())
