"""`simulate`: the run protocol of SPEC section 4 on top of the Rust core.

The run goes in periods in which each disk has ``collisions_per_disk`` collisions on average.
Each period is split into ``BATCHES`` batches of equal collision count; the stresses of a period
are its ratio of sums, their errors the standard error of the batch means. Two successive
periods that agree (within 5% or 3 combined standard errors, for T11, T22 and -T21 of the total,
the errors counting only for values they resolve) mark the steady state; the next period is the
measured one (:mod:`.protocol`, pure).

With the profile measured (``measure=(..., "profile")``) the strip sums are taken at every batch,
and a run must also not drift (:mod:`granshear.bands`: no significant trend of the kinetic T11
against the imposed profile or of a band amplitude over its last periods). A drift seen in the
measured period sends the run on while periods are left; a run that ends drifting is not steady,
and its ``steady_reason`` says what drifted.

Every strategy (overlap, soft, event) goes through the same path: one ``_core.Simulation``, the
same batches, measurements and checkpoints; only the diagnostics differ (``Result.diagnostics``).
The loop is :mod:`.runner`, the Result :mod:`.assemble`.
"""

from __future__ import annotations

import math
import os
from typing import Any

from .. import _core
from ..checkpoint import check_writable, read_checkpoint
from ..checks import bool_option, int_option, path_option, real_option
from ..errors import CheckpointError, ParameterError
from ..measure import TrajectoryMeasure, measure_from_json, measure_to_json, parse_measure
from ..measure.trajectory import GSD_HINT, check_every
from ..result import Result
from ..scene import Scene, as_scene
from .protocol import BATCHES, STEADY_RTOL
from .runner import Run
from .state import RunState, scene_fields, scene_from_fields

__all__ = ["simulate", "resume", "BATCHES", "STEADY_RTOL", "MAX_COLLISIONS_PER_DISK"]


def simulate(
    scene: Scene | None = None,
    *,
    accuracy: float | None = None,
    collisions_per_disk: int | None = None,
    max_periods: int = 6,
    threads: int | None = None,
    progress: bool | None = None,
    measure: Any = ("stress",),
    checkpoint: str | os.PathLike | None = None,
    checkpoint_every: float = 60.0,
    trajectory: str | os.PathLike | None = None,
    trajectory_every: float = 0.1,
    **scene_kwargs: Any,
) -> Result:
    """Run a scene to its steady state and measure its stresses.

    Parameters
    ----------
    scene : Scene, optional
        The scene; or give its fields as keywords (``nu=0.3, e=0.5, L=41.63, seed=1``).
    accuracy : float, optional
        A relative accuracy target for the total T11, T22 and -T21 (root-mean-square error,
        bias and standard error together): :func:`granshear.advise` pilots the scene and picks
        the strategy, knob and period length that reach it in the least wall time; the run is
        that pick, and ``Result.advice`` says why. The scene's physics is kept, its strategy
        and knobs are chosen; ``collisions_per_disk`` must then be left out. The pilots
        measure the stresses only: other measurements asked for come on top of the predicted
        wall time.
    collisions_per_disk : int
        Length of a period: each disk has this many collisions on average (2 N_coll / J),
        1 <= collisions_per_disk <= 10^7. The paper used 500 (the default).
    max_periods : int
        At most this many periods, 2 <= max_periods <= 1000. When no two successive periods
        agree by then, the result is marked not steady and a ``NoSteadyStateWarning`` is issued.
    threads : int, optional
        Worker threads (default: all cores). Results do not depend on it, bit for bit. The
        overlap and soft strategies use them from 4,096 disks on (the passes of a step are
        too short below); the event-driven strategy runs on one.
    progress : bool, optional
        Show a tqdm bar; by default only when stderr is a terminal.
    measure : sequence
        What to measure besides the stresses (always on): ``"spectrum"`` (or a
        :class:`~granshear.SpectrumMeasure` with its options) for the concentration spectrum
        of the measured period; ``"profile"`` (or a :class:`~granshear.ProfileMeasure`) for the
        strip profiles, band amplitudes and the drift test (``Result.profile_history``); and
        the observers of :mod:`granshear.measure`. What is not asked for is not computed.
    checkpoint : path, optional
        Write the run's state here every ``checkpoint_every`` seconds of wall time, at the end
        of every period and on Ctrl-C; :func:`resume` finishes it, bit for bit as if it had
        never stopped.
    checkpoint_every : float
        Seconds of wall time between checkpoints, > 0.
    trajectory : path, optional
        Write frames of the run to this GSD file as it goes (:mod:`granshear.trajectory`: the
        sliding offset as the box tilt; OVITO, freud and hoomd read it), any strategy; a
        resumed run goes on writing it. ``Result.trajectory`` says where, and
        ``Result.animate(path)`` draws it.
    trajectory_every : float
        Strain (gamma t) between two frames, >= 1e-12: a frame at a step at or after each multiple
        (the first one, for a fixed step; within a few events, event-driven), with that step's
        exact time and offset.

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
    scene = as_scene(scene, scene_kwargs, simulate)
    if accuracy is not None:
        return _simulate_advised(scene, accuracy, collisions_per_disk, threads, progress,
                                 max_periods=max_periods, measure=measure,
                                 checkpoint=checkpoint, checkpoint_every=checkpoint_every,
                                 trajectory=trajectory, trajectory_every=trajectory_every)
    cpd, max_periods = check_protocol(collisions_per_disk, max_periods)
    threads, checkpoint_every, measured = _check_run(scene, threads, progress, checkpoint,
                                                     checkpoint_every, measure, trajectory,
                                                     trajectory_every)
    keywords: dict[str, Any] = {}
    for m in measured.values():
        keywords.update(m.core_keywords(scene))
    sim = _core.Simulation(scene.core_scene(), threads=threads, **keywords)
    state = RunState(scene_fields=scene_fields(scene), collisions_per_disk=cpd,
                     max_periods=max_periods,
                     per_batch=max(1, math.ceil(cpd * sim.n_disks / 2 / BATCHES)),
                     measure=measure_to_json(measured))
    # The measurements as a resumed run reads them back.
    return Run(scene, sim, state, measure_from_json(state.measure), checkpoint,
               float(checkpoint_every), progress).execute()


def check_gamma(scene: Scene) -> None:
    """The run protocols need shear: their stresses are scaled by gamma^2."""
    if not scene.gamma > 0.0:
        raise ParameterError(f"gamma = {scene.gamma} is out of range: the run protocol needs "
                             "gamma > 0 (its stresses are scaled by gamma^2)")


def _check_run(scene: Scene, threads: Any, progress: Any, checkpoint: Any,
               checkpoint_every: Any, measure: Any, trajectory: Any, trajectory_every: Any
               ) -> tuple[int | None, float, dict[str, Any]]:
    """simulate's checks of a run's options but its period length, before anything runs:
    ``threads``, ``checkpoint_every`` and the measurements (checked against the scene)."""
    threads, checkpoint_every = check_run_options(threads, checkpoint_every, progress)
    check_gamma(scene)
    if trajectory is None:
        check_every(trajectory_every)  # not ignored: a wrong one is a mistake either way
    if path_option("checkpoint", checkpoint, none="no checkpoints") is not None:
        check_writable("checkpoint", checkpoint)
    measured = parse_measure(measure)
    if trajectory is not None:
        path = path_option("trajectory", trajectory, why=GSD_HINT)
        # Absolute, so that a run resumed from another folder goes on writing the same file.
        measured["trajectory"] = TrajectoryMeasure(path=os.path.abspath(path) if path else path,
                                                   every=trajectory_every)
    for m in measured.values():
        m.check(scene)
    return threads, checkpoint_every, measured


def _simulate_advised(scene: Scene, accuracy: Any, collisions_per_disk: int | None,
                      threads: int | None, progress: bool | None, **kwargs: Any) -> Result:
    """``simulate(..., accuracy=)``: the advisor's pick, run; the Advice kept on the Result."""
    import dataclasses

    from ..advisor import advise, check_target

    if collisions_per_disk is not None:
        raise ParameterError(f"collisions_per_disk = {collisions_per_disk}: accuracy= chooses "
                             "the period length; give one or the other")
    target = check_target("accuracy", accuracy)
    # The run's other options before the pilots (minutes on a real scene); the measurements'
    # checks read the scene's L, which the advice keeps.
    check_protocol(None, kwargs["max_periods"])
    _check_run(scene, threads, progress, kwargs["checkpoint"], kwargs["checkpoint_every"],
               kwargs["measure"], kwargs["trajectory"], kwargs["trajectory_every"])
    advice = advise(scene, target=target, threads=threads)
    result = simulate(advice.scene, collisions_per_disk=advice.collisions_per_disk,
                      threads=threads, progress=progress, **kwargs)
    return dataclasses.replace(result, advice=advice)


#: The longest period a run takes, in collisions per disk.
MAX_COLLISIONS_PER_DISK = 10**7


def check_protocol(collisions_per_disk: Any, max_periods: Any) -> tuple[int, int]:
    """The run protocol's ``collisions_per_disk`` (None: 500) and ``max_periods``, checked
    (``simulate``'s, and a sweep's before any of its runs)."""
    cpd = int_option("collisions_per_disk",
                     500 if collisions_per_disk is None else collisions_per_disk, 1,
                     MAX_COLLISIONS_PER_DISK)
    return cpd, int_option("max_periods", max_periods, 2, 1000)


def check_threads(threads: Any) -> int | None:
    """A run's ``threads`` (None: every core), checked."""
    return None if threads is None else int_option("threads", threads, 1, 1024)


#: What ``progress=None`` means, wherever a progress bar is asked for.
PROGRESS_NONE = "a bar when stderr is a terminal"


def check_run_options(threads: Any, checkpoint_every: Any,
                      progress: Any = None) -> tuple[int | None, float]:
    """``threads``, ``checkpoint_every`` and ``progress`` of a run, checked."""
    bool_option("progress", progress, none=PROGRESS_NONE)
    return check_threads(threads), real_option("checkpoint_every", checkpoint_every, 0.0,
                                               lo_open=True, why=" (seconds)")



def resume(path: str | os.PathLike, *, threads: int | None = None,
           progress: bool | None = None, checkpoint_every: float = 60.0) -> Result:
    """Finish the run saved in checkpoint ``path`` and return its :class:`Result`.

    The checkpoint goes on being updated at ``path``. Raises ``CheckpointError`` for a file that
    is truncated, corrupt, of another format or whose parts do not match.
    """
    path_option("path", path, why=": the checkpoint file to resume")
    threads, checkpoint_every = check_run_options(threads, checkpoint_every, progress)
    meta, core = read_checkpoint(path)
    try:
        scene = scene_from_fields(meta["scene"])
        state = RunState.from_json(meta["run"])
        measures = measure_from_json(state.measure)
    except ParameterError as err:
        raise CheckpointError(f"{path}: saved with a measurement this granshear refuses "
                              f"({err})") from err
    except (KeyError, TypeError, ValueError) as err:
        raise CheckpointError(f"{path}: the run's description does not parse ({err})") from err
    sim = _core.Simulation.from_checkpoint(core, threads=threads)
    if (sim.n_disks != scene.n_disks or sim.strategy != scene.strategy
            or state.scene_fields != meta["scene"]):
        raise CheckpointError(f"{path}: the core state does not belong to its scene")
    return Run(scene, sim, state, measures, path, checkpoint_every, progress).execute()
