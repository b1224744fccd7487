"""`simulate`: the run protocol of SPEC section 4 on top of the Rust stepper.

The run goes in periods in which each disk has ``collisions_per_disk`` collisions on average.
Each period is split into ``BATCHES`` batches of equal collision count; the stresses of a period
are its ratio of sums, their errors the standard error of the batch means. Two successive
periods that agree (within 5% or 3 combined standard errors, for T11, T22 and -T21 of the total)
mark the steady state; the next period is the measured one.

With the profile measured (``measure=(..., "profile")``) the strip sums are taken at every batch,
and a run must also not drift (:mod:`granshear.bands`: no significant trend of the kinetic T11
against the imposed profile or of a band amplitude over its last periods). A drift seen in the
measured period sends the run on while periods are left; a run that ends drifting is not steady,
and its ``steady_reason`` says what drifted.
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
import time
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _core
from .bands import Drift, ProfileHistory, assess_drift
from .checkpoint import read_checkpoint, write_checkpoint
from .contact import Bidisperse, Rough, Smooth, UniformSizes
from .errors import CheckpointError, NoSteadyStateWarning, ParameterError
from .measure import ZERO_OFFSET_OBSERVERS, measure_from_json, measure_to_json, parse_measure
from .result import Period, Result, Stress, _frozen
from .scene import Scene

__all__ = ["simulate", "resume", "BATCHES", "STEADY_RTOL"]

BATCHES = 10
STEADY_RTOL = 0.05


def _check_int(name: str, value: object, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__}")
    if not lo <= int(value) <= hi:
        raise ParameterError(f"{name} = {value} is out of range: {lo} <= {name} <= {hi}")
    return int(value)


def _batch_tensors(b: dict, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """Kinetic and collisional stress of one batch (or of summed batches)."""
    kx, kxy, ky = b["kinetic"]
    kin = np.array([[kx, kxy], [kxy, ky]]) * scale / b["duration"]
    col = np.array(b["impulse_moment"]).reshape(2, 2) * scale / b["duration"]
    return kin, col


def _sum_batches(batches: list[dict]) -> dict:
    out: dict[str, Any] = {k: 0 for k in ("duration", "steps", "collisions", "first_contacts",
                                          "overlap_all", "overlap_first")}
    out["kinetic"] = np.zeros(3)
    out["impulse_moment"] = np.zeros(4)
    out["overlap_max"] = 0.0
    for b in batches:
        for k in ("duration", "steps", "collisions", "first_contacts", "overlap_all",
                  "overlap_first"):
            out[k] += b[k]
        out["kinetic"] = out["kinetic"] + np.asarray(b["kinetic"])
        out["impulse_moment"] = out["impulse_moment"] + np.asarray(b["impulse_moment"])
        out["overlap_max"] = max(out["overlap_max"], b["overlap_max"])
    return out


def _stress(batches: list[dict], scale: float) -> Stress:
    tot = _sum_batches(batches)
    kin, col = _batch_tensors(tot, scale)
    per = [_batch_tensors(b, scale) for b in batches]
    kins = np.array([p[0] for p in per])
    cols = np.array([p[1] for p in per])
    n = len(batches)

    def sem(a: np.ndarray) -> np.ndarray:
        return a.std(axis=0, ddof=1) / math.sqrt(n) if n > 1 else np.full((2, 2), np.nan)

    return Stress(kinetic=_frozen(kin), collisional=_frozen(col), kinetic_err=_frozen(sem(kins)),
                  collisional_err=_frozen(sem(cols)), total_err=_frozen(sem(kins + cols)))


def _agree(a: Stress, b: Stress) -> bool:
    for i, j in ((0, 0), (1, 1), (1, 0)):
        x, y = a.total[i, j], b.total[i, j]
        err = math.hypot(a.total_err[i, j], b.total_err[i, j])
        if not abs(x - y) <= max(STEADY_RTOL * abs(y), 3.0 * err):
            return False
    return True


def simulate(
    scene: Scene | None = None,
    *,
    collisions_per_disk: int = 500,
    max_periods: int = 6,
    threads: int | None = None,
    progress: bool | None = None,
    measure: Any = ("stress",),
    checkpoint: str | os.PathLike | None = None,
    checkpoint_every: float = 60.0,
    **scene_kwargs: Any,
) -> Result:
    """Run a scene to its steady state and measure its stresses.

    Parameters
    ----------
    scene : Scene, optional
        The scene; or give its fields as keywords (``nu=0.3, e=0.5, L=41.63, seed=1``).
    collisions_per_disk : int
        Length of a period: each disk has this many collisions on average (2 N_coll / J),
        1 <= collisions_per_disk <= 10^7. The paper used 500.
    max_periods : int
        At most this many periods, 2 <= max_periods <= 1000. When no two successive periods
        agree by then, the result is marked not steady and a ``NoSteadyStateWarning`` is issued.
    threads : int, optional
        Worker threads (default: all cores). Results do not depend on it, bit for bit.
    progress : bool, optional
        Show a tqdm bar; by default only when stderr is a terminal.
    measure : sequence
        What to measure besides the stresses (always on): ``"spectrum"`` (or a
        :class:`~granshear.SpectrumMeasure` with its options) for the concentration spectrum
        of the measured period; ``"profile"`` (or a :class:`~granshear.ProfileMeasure`) for the
        strip profiles, band amplitudes and the drift test (``Result.profile_history``); and
        the observers of :mod:`granshear.observers`. What is not asked for is not computed.
    checkpoint : path, optional
        Write the run's state here every ``checkpoint_every`` seconds of wall time, at the end
        of every period and on Ctrl-C; :func:`resume` finishes it, bit for bit as if it had
        never stopped.
    checkpoint_every : float
        Seconds of wall time between checkpoints, > 0.

    Returns
    -------
    Result

    Examples
    --------
    >>> import granshear as gs
    >>> r = gs.simulate(nu=0.3, e=0.5, L=20.82, seed=1, collisions_per_disk=50, progress=False)
    >>> r.stress.total.shape
    (2, 2)
    """
    if scene is None:
        scene = Scene(**scene_kwargs)
    elif scene_kwargs:
        raise TypeError("give either a Scene or its fields as keywords, not both")
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a granshear.Scene, got {type(scene).__name__}")
    cpd = _check_int("collisions_per_disk", collisions_per_disk, 1, 10**7)
    max_periods = _check_int("max_periods", max_periods, 2, 1000)
    if threads is not None:
        threads = _check_int("threads", threads, 1, 1024)
    if not (isinstance(checkpoint_every, (int, float)) and checkpoint_every > 0):
        raise ParameterError(f"checkpoint_every = {checkpoint_every} is out of range: > 0 s")
    measured = parse_measure(measure)
    if scene.strategy == "event":
        unsupported = sorted(k for k in measured if k not in ("stress", "spectrum"))
        # (the event strategy measures stresses and the spectrum only)
        if unsupported:
            raise ParameterError(f"measure = {unsupported} is not available with the "
                                 "event-driven strategy (stress, spectrum)")
        if checkpoint is not None:
            raise ParameterError("checkpoint is not available with the event-driven strategy")
        engine = _core.EventSimulation
    else:
        engine = _core.Simulation
    sim = engine(threads=threads, **scene.core_kwargs(), **_observer_kwargs(measured, scene))
    state = _RunState(scene_fields=_scene_fields(scene), collisions_per_disk=cpd,
                      max_periods=max_periods,
                      per_batch=max(1, math.ceil(cpd * sim.n_disks / 2 / BATCHES)),
                      measure=measure_to_json(measured))
    return _Run(scene, sim, state, checkpoint, float(checkpoint_every), progress).execute()


def resume(path: str | os.PathLike, *, threads: int | None = None,
           progress: bool | None = None, checkpoint_every: float = 60.0) -> Result:
    """Finish the run saved in checkpoint ``path`` and return its :class:`Result`.

    The checkpoint goes on being updated at ``path``. Raises ``CheckpointError`` for a file that
    is truncated, corrupt, of another format or whose parts do not match.
    """
    meta, core = read_checkpoint(path)
    try:
        scene = _scene_from_fields(meta["scene"])
        state = _RunState(**meta["run"])
    except (KeyError, TypeError, ValueError) as err:
        raise CheckpointError(f"{path}: the run's description does not parse ({err})") from err
    sim = _core.Simulation.from_checkpoint(core, threads=threads)  # event runs save none
    if sim.n_disks != scene.n_disks or state.scene_fields != meta["scene"]:
        raise CheckpointError(f"{path}: the core state does not belong to its scene")
    return _Run(scene, sim, state, path, float(checkpoint_every), progress).execute()


def _jsonable(x: Any) -> Any:
    """Arrays (of the observers' states) as nested lists, for a checkpoint's JSON."""
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return x.tolist()
    return x


def _observer_kwargs(measured: dict[str, Any], scene: Scene) -> dict[str, Any]:
    """What the core must measure itself: the spectrum and the impact speeds."""
    out: dict[str, Any] = {}
    if measured.get("spectrum") is not None:
        out.update(measured["spectrum"].core_kwargs(scene.L))
    if measured.get("collisions") is not None:
        out.update(measure_impacts=True)
    if measured.get("profile") is not None:
        out.update(profile_strips=measured["profile"].resolved_strips(scene.L))
    return out


def _scene_fields(scene: Scene) -> dict[str, Any]:
    """The scene's inputs, JSON-friendly (the contact law as a tagged dict)."""
    out = {f.name: getattr(scene, f.name) for f in dataclasses.fields(scene) if f.init}
    out["contact"] = {"law": type(scene.contact).__name__, **dataclasses.asdict(scene.contact)}
    if scene.diameters is not None:
        out["diameters"] = {"kind": type(scene.diameters).__name__,
                            **dataclasses.asdict(scene.diameters)}
    return out


def _scene_from_fields(fields: dict[str, Any]) -> Scene:
    fields = dict(fields)
    law = dict(fields.pop("contact"))
    law_kind = {"Smooth": Smooth, "Rough": Rough}[law.pop("law")]
    if fields.get("diameters") is not None:
        sizes = dict(fields["diameters"])
        size_kind = {"Bidisperse": Bidisperse, "UniformSizes": UniformSizes}[sizes.pop("kind")]
        fields["diameters"] = size_kind(**sizes)
    return Scene(**fields, contact=law_kind(**law))


@dataclass
class _RunState:
    """The protocol's progress: everything a checkpoint needs besides the core state."""

    scene_fields: dict[str, Any]
    collisions_per_disk: int
    max_periods: int
    per_batch: int
    periods: list[list[dict]] = field(default_factory=list)
    current: list[dict] = field(default_factory=list)
    period_walls: list[float] = field(default_factory=list)
    dt_history: list[list[float]] = field(default_factory=list)
    steady_at: int | None = None
    wall_before: float = 0.0
    done: bool = False
    measure: dict[str, Any] = field(default_factory=lambda: {"stress": None})
    #: The last finished period's spectrum sums: (power_sum, sigma2, count); the power sum is
    #: an array in memory (a 2000 d cell's is 9 million values) and nested lists in a checkpoint.
    spectrum: list | None = None
    #: Zero-offset observers: the open period's states, and the last finished period's.
    observing: dict[str, Any] = field(default_factory=dict)
    observed: dict[str, Any] = field(default_factory=dict)
    last_sample_time: float = -1.0
    #: The last finished period's impact-speed histogram and strip sums from the core.
    impacts: list | None = None
    profile: list | None = None
    #: The profile (``measure=(..., "profile")``): every finished period's strip sums, the open
    #: period's, and a record per batch (band amplitudes, both kinetic stresses).
    profile_periods: list = field(default_factory=list)
    profile_open: list | None = None
    profile_batches: list = field(default_factory=list)


class _Run:
    """Drives the core through the protocol; can stop at any chunk and go on from a checkpoint."""

    def __init__(self, scene: Scene, sim: Any, state: _RunState,
                 checkpoint: str | os.PathLike | None, every: float,
                 progress: bool | None) -> None:
        self.scene, self.sim, self.state = scene, sim, state
        self.path, self.every = checkpoint, every
        self.progress = sys.stderr.isatty() if progress is None else progress
        self.t0 = time.perf_counter()
        self.last_save = self.t0
        # About a tenth of a second of stepping between two looks at the clock.
        self.chunk = max(1, 5_000_000 // sim.n_disks)
        measured = measure_from_json(state.measure)
        self.observers = [measured[k] for k in ZERO_OFFSET_OBSERVERS if measured.get(k)]
        self.collisions = measured.get("collisions")
        self.profile = measured.get("profile")
        for obs in self.observers:
            state.observing.setdefault(obs.name, obs.new_state())

    def wall(self) -> float:
        return self.state.wall_before + time.perf_counter() - self.t0

    def save(self) -> None:
        if self.path is None:
            return
        st = dataclasses.replace(self.state, wall_before=self.wall())
        write_checkpoint(self.path, {"scene": st.scene_fields, "run": _jsonable(
            dataclasses.asdict(st)), "version": _core.__version__}, self.sim.checkpoint_bytes())
        self.last_save = time.perf_counter()

    def execute(self) -> Result:
        bar = None
        if self.progress:
            from tqdm.auto import tqdm

            bar = tqdm(total=self.state.max_periods * BATCHES, unit="batch", desc="granshear",
                       leave=False, initial=len(self.state.periods) * BATCHES
                       + len(self.state.current))
        try:
            self._loop(bar)
        except KeyboardInterrupt:
            self.save()
            raise
        finally:
            if bar is not None:
                bar.close()
        self.save()
        return self._result()

    def _loop(self, bar: Any) -> None:
        st, sim, n = self.state, self.sim, self.sim.n_disks
        tp = time.perf_counter()
        sampling = bool(self.observers)
        while not st.done:
            while True:
                reached = (sim.run_collisions(st.per_batch, self.chunk, sampling) if sampling
                           else sim.run_collisions(st.per_batch, self.chunk))
                if sampling and sim.offset == 0.0 and sim.time != st.last_sample_time:
                    self._sample()
                if reached:
                    break
                if time.perf_counter() - self.last_save >= self.every:
                    self.save()
            st.current.append(sim.take_batch())
            if self.profile is not None:
                self._profile_batch(st.current[-1])
            st.dt_history.extend(sim.take_dt_history().tolist())
            if bar is not None:
                bar.update(1)
                bar.set_postfix(period=len(st.periods) + 1,
                                collisions_per_disk=2 * sim.collisions // n)
            if len(st.current) < BATCHES:
                continue
            st.periods.append(st.current)
            st.current = []
            spec = sim.take_spectrum()
            if spec is not None:
                st.spectrum = [spec[0], spec[1], spec[2]]
            if self.profile is not None:
                st.profile = st.profile_open
                st.profile_periods.append(st.profile_open)
                st.profile_open = None
            impacts = sim.take_impacts() if self.collisions is not None else None
            if impacts is not None:
                st.impacts = [impacts[0], impacts[1], impacts[2], impacts[3].tolist(), impacts[4]]
            st.observed = st.observing
            st.observing = {obs.name: obs.new_state() for obs in self.observers}
            st.period_walls.append(time.perf_counter() - tp)
            tp = time.perf_counter()
            p = len(st.periods)
            drifting = self.profile is not None and self._drift().drifting
            if st.steady_at is not None and not drifting:
                st.done = True  # this was the measured period
            else:
                # A drift seen in the measured period sends the run on, if periods are left.
                st.steady_at = None
                if (self.scene.steady_possible and p >= 2 and not drifting
                        and _agree(*self._last_two())):
                    st.steady_at = p
                st.done = p == st.max_periods
            self.save()

    def _profile_batch(self, batch: dict) -> None:
        """Take the strip sums of the batch just finished: add them to the open period's and
        keep the batch's band amplitudes and kinetic stresses."""
        st, sc = self.state, self.scene
        sums = self.sim.take_profile()
        st.profile_open = (sums if st.profile_open is None
                           else np.asarray(st.profile_open) + sums).tolist()
        p = self.profile.from_core(sums, sc.L, sc.gamma, batch["duration"])
        k, ki = p.kinetic_stress, p.kinetic_stress_imposed
        st.profile_batches.append(dict(
            period=len(st.periods) + 1, time=float(self.sim.time * sc.gamma),
            duration=batch["duration"],
            u_modes=p.u_modes().tolist(), nu_modes=p.nu_modes().tolist(),
            velocity_noise=p.velocity_noise, concentration_noise=p.concentration_noise,
            kinetic=[k[0, 0], k[0, 1], k[1, 1]], kinetic_imposed=[ki[0, 0], ki[0, 1], ki[1, 1]]))

    def _profile_periods(self) -> list:
        st, sc = self.state, self.scene
        return [self.profile.from_core(sums, sc.L, sc.gamma, sum(b["duration"] for b in batches))
                for sums, batches in zip(st.profile_periods, st.periods, strict=False)]

    def _drift(self) -> Drift:
        """The drift test (granshear.bands) over the per-batch records of the last periods."""
        st = self.state
        recs = st.profile_batches
        series = {"kinetic_T11_imposed": [r["kinetic_imposed"][0] for r in recs],
                  "band_u": _nanmax_rows([r["u_modes"] for r in recs]),
                  "band_nu": _nanmax_rows([r["nu_modes"] for r in recs])}
        floors = {"band_u": float(np.mean([r["velocity_noise"] for r in recs])) if recs else 0.0,
                  "band_nu": (float(np.mean([r["concentration_noise"] for r in recs]))
                              if recs else 0.0)}
        return assess_drift([r["period"] for r in recs], [r["time"] for r in recs], series,
                            floors)

    def _sample(self) -> None:
        """Feed the zero-offset observers the present state (D = 0: plainly periodic)."""
        st, sim, sc = self.state, self.sim, self.scene
        pos, vel = sim.positions(), sim.velocities()
        for obs in self.observers:
            obs.sample(st.observing[obs.name], pos, vel, sim.time, sc.L, sc.gamma)
        st.last_sample_time = sim.time

    def _measurements(self) -> dict[str, Any]:
        st, sc = self.state, self.scene
        out = {obs.name: obs.result(st.observed.get(obs.name, obs.new_state()), L=sc.L)
               for obs in self.observers}
        if self.profile is not None and st.profile is not None:
            out["profile"] = self.profile.from_core(
                st.profile, sc.L, sc.gamma, sum(b["duration"] for b in st.periods[-1]))
            if st.profile_periods:
                out["profile_history"] = ProfileHistory.from_records(
                    self._profile_periods(), st.profile_batches, self._drift())
        if self.collisions is not None and st.impacts is not None:
            out["collisions"] = self.collisions.from_core(st.periods[-1], st.impacts,
                                                          self.sim.n_disks, sc.gamma)
        return out

    def _last_two(self) -> tuple[Stress, Stress]:
        scale = self._scale()
        return _stress(self.state.periods[-1], scale), _stress(self.state.periods[-2], scale)

    def _spin(self, batches: list[dict]) -> dict[str, Any] | None:
        """Rough disks: mean spin, spin temperature and couple stresses of the measured period."""
        if not isinstance(self.scene.contact, Rough):
            return None
        n, g, L = self.sim.n_disks, self.scene.gamma, self.scene.L
        dur = sum(b["duration"] for b in batches)
        w, w2, cxw, cyw = (sum(b["spin"][k] for b in batches) / dur for k in range(4))
        tot = _sum_batches(batches)
        kxx, _, kyy = tot["kinetic"]
        t_trans = (kxx + kyy) / (2 * n * dur)
        inertia = 0.125  # m d^2 / 8
        t_spin = inertia * (w2 / n - (w / n) ** 2)
        # Couple stress: the flux of spin carried by the disks, (1/L^2) sum I w C, per unit
        # length and dimensionless by rho d^3 gamma^2 (rho = 4 m/(pi d^2)). Collisions add no
        # flux of spin (both disks gain the same angular impulse); they drive the spin through
        # the antisymmetric part of the collisional stress.
        scale = math.pi / 4.0 / (L**2 * g**2)
        col = np.array(tot["impulse_moment"]).reshape(2, 2) * scale / dur
        return {"mean_spin": float(w / n / g), "spin_temperature": float(t_spin / g**2),
                "spin_temperature_ratio": float(t_spin / t_trans),
                "couple_stress": [float(inertia * cxw * scale), float(inertia * cyw * scale)],
                "stress_antisymmetric": float(0.5 * (col[1, 0] - col[0, 1]))}

    def _scale(self) -> float:
        # T* = T / (rho d^2 gamma^2), rho = 4/pi: the sums over area L^2 times pi / 4.
        return math.pi / 4.0 / (self.scene.L**2 * self.scene.gamma**2)

    def _result(self) -> Result:
        scene, st, sim, n = self.scene, self.state, self.sim, self.sim.n_disks
        scale = self._scale()
        periods = [_period(i + 1, b, scale, n, scene.gamma, w)
                   for i, (b, w) in enumerate(zip(st.periods, st.period_walls, strict=True))]
        if not scene.steady_possible:
            steady, reason = False, "e = 1: nothing dissipates the viscous heating, no steady state"
        elif st.steady_at is None:
            steady, reason = False, f"no two successive periods agreed in {st.max_periods} periods"
        else:
            steady, reason = True, f"periods {st.steady_at - 1} and {st.steady_at} agree"
        if self.profile is not None and st.profile_batches:
            drift = self._drift()
            if steady and drift.drifting:
                steady, reason = False, drift.reason
            elif steady:
                reason = f"{reason}; {drift.reason}"
        if not steady:
            warnings.warn(f"{scene}: {reason}", NoSteadyStateWarning, stacklevel=3)
        batches = st.periods[-1]
        tot = _sum_batches(batches)
        kin_time = np.array([b["kinetic"] for b in batches])
        temps = (kin_time[:, 0] + kin_time[:, 2]) / (
            2 * n * np.array([b["duration"] for b in batches]))
        kxx, kxy, kyy = tot["kinetic"]
        tr = kxx + kyy
        all_b = [b for pb in st.periods for b in pb]
        spectrum = None
        if st.spectrum is not None and st.spectrum[2] > 0:
            from .spectrum import spectrum_from_sums

            spectrum = spectrum_from_sums(np.asarray(st.spectrum[0]), st.spectrum[1],
                                          st.spectrum[2], scene.L)
        return Result(
            scene=scene,
            spectrum=spectrum,
            spin=self._spin(batches),
            measurements=self._measurements(),
            stress=periods[-1].stress,
            periods=tuple(periods),
            temperature=float(periods[-1].temperature),
            temperature_err=float(temps.std(ddof=1) / math.sqrt(len(temps)) / scene.gamma**2),
            anisotropy={"uu": float(kxx / tr), "vv": float(kyy / tr), "uv": float(-kxy / tr)},
            steps=int(sum(b["steps"] for b in all_b)),
            collisions=int(sim.collisions),
            collisions_per_disk=2.0 * tot["collisions"] / n,
            steps_per_collision=tot["steps"] * n / (2.0 * tot["collisions"]),
            mean_overlap=tot["overlap_all"] / tot["collisions"],
            mean_overlap_first=tot["overlap_first"] / max(tot["first_contacts"], 1),
            max_overlap=float(tot["overlap_max"]),
            repeat_fraction=1.0 - tot["first_contacts"] / tot["collisions"],
            steady=steady,
            steady_reason=reason,
            measured_period=len(periods),
            wall_time=self.wall(),
            threads=sim.threads,
            dt_history=_frozen(np.array(st.dt_history, dtype=float).reshape(-1, 2)),
            controller=dict(zip(("retunes", "floor_bound", "cap_bound"), sim.controller_counts,
                                strict=True)),
            positions=_frozen(sim.positions()),
            diameters=_frozen(sim.diameters()) if scene.diameters is not None else None,
            velocities=_frozen(sim.velocities()),
            meta={"version": _core.__version__, "build": _core.BUILD_PROFILE,
                  "collisions_per_disk_per_period": st.collisions_per_disk, "batches": BATCHES},
        )


def _period(index: int, batches: list[dict], scale: float, n: int, gamma: float,
            wall: float) -> Period:
    tot = _sum_batches(batches)
    kx, _, ky = tot["kinetic"]
    return Period(
        index=index,
        stress=_stress(batches, scale),
        temperature=(kx + ky) / (2 * n * tot["duration"]) / gamma**2,
        duration=tot["duration"],
        steps=int(tot["steps"]),
        collisions=int(tot["collisions"]),
        collisions_per_disk=2.0 * tot["collisions"] / n,
        mean_overlap=tot["overlap_all"] / max(tot["collisions"], 1),
        repeat_fraction=1.0 - tot["first_contacts"] / max(tot["collisions"], 1),
        dt_mean=tot["duration"] / max(tot["steps"], 1),
        wall_time=wall,
    )


def _nanmax_rows(rows: list) -> list[float]:
    """The largest finite value of each row (NaN for a row with none)."""
    out = []
    for r in rows:
        a = np.asarray(r, dtype=float)
        a = a[np.isfinite(a)]
        out.append(float(a.max()) if len(a) else math.nan)
    return out
