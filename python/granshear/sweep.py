"""Sweeps: `simulate` over a grid of scenes, in local processes or on a Dask cluster; with a
store (:mod:`granshear.store`), each point is kept on disk the moment it finishes, a rerun skips
the finished points, and running points checkpoint and resume."""

from __future__ import annotations

import dataclasses
import inspect
import itertools
import math
import multiprocessing
import numbers
import os
import sys
import warnings
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from .checks import MAX_SEEDS, as_float, bool_option, int_option, shown
from .errors import RUN_WARNINGS, CheckpointError, KeywordError, ParameterError
from .result import Stress
from .run import check_protocol, check_run_options, check_threads, resume, simulate
from .store import STATE_COLUMNS, Store, point_key, sweep_settings

__all__ = ["sweep", "run_point"]

#: Columns that lead every sweep table: the point asked for, then what became of it.
LEADING = ("nu_requested", "e", "L", "seed", "error", "steady", "steady_reason")


def _values(name: str, value: Any) -> list[float]:
    items = list(value) if isinstance(value, Iterable) and not isinstance(value, str) else [value]
    if not items:
        raise ParameterError(f"{name} is empty: give a number or a non-empty list of numbers")
    for v in items:
        if isinstance(v, bool) or not isinstance(v, numbers.Real):
            raise ParameterError(f"{name} must be a number or a list of numbers, got {v!r}")
        if not math.isfinite(as_float(v)):  # an int beyond the floats is inf
            raise ParameterError(f"{name} = {shown(v)}: the grid's values must be finite "
                                 "numbers")
    values = [float(v) for v in items]
    _once(name, value, values)
    return values


def _seeds(seeds: Any, name: str = "seeds") -> list[int]:
    """``n`` (seeds 1..n) or a list of seeds, Python or numpy integers."""
    if isinstance(seeds, numbers.Integral) and not isinstance(seeds, bool):
        return list(range(1, int_option(name, seeds, 1, MAX_SEEDS, why=" (seeds 1..n)") + 1))
    if not isinstance(seeds, Iterable) or isinstance(seeds, str):
        raise ParameterError(f"{name} must be an int or a list of ints, got {seeds!r}")
    items = list(seeds)
    if not items or any(isinstance(s, bool) or not isinstance(s, numbers.Integral) or s < 0
                        for s in items):
        raise ParameterError(f"{name} = {seeds!r}: give n >= 1 or a non-empty list of ints "
                             ">= 0")
    values = [int(s) for s in items]
    _once(name, seeds, values)
    return values


def _once(name: str, given: Any, values: list[Any]) -> None:
    """Refuse a value of the grid given twice: its points would be the same runs."""
    twice = sorted({v for v in values if values.count(v) > 1})
    if twice:
        raise ParameterError(f"{name} = {given!r}: {', '.join(map(str, twice))} is given more "
                             "than once (a point's run is the same every time)")


#: Measurements without a scalar summary for a row: what they give is not a column.
_NO_COLUMNS = {
    "snapshots": "snapshots are frames, not numbers of a row (keep_state=True keeps each "
                 "run's final state; simulate(..., measure=('stress', 'snapshots')) one "
                 "run's frames)",
    "trajectory": "a sweep writes no trajectories (simulate(..., trajectory=...) for a run)",
}


_SWEEP_OWN = ("besides nu, e, L, seeds, client, max_workers, progress, keep_state, store, "
              "retries, checkpoint_every")


def _check_keywords(simulate_kwargs: dict[str, Any], entry: str = "sweep()",
                    besides: str = _SWEEP_OWN) -> None:
    """Refuse, before any run, a keyword that is neither a Scene field nor a run option (nor
    one of ``entry``'s own, named in ``besides``), and a measurement a row cannot hold."""
    from .scene import Scene, not_a_keyword

    fields = [f.name for f in dataclasses.fields(Scene)
              if f.init and f.name not in ("nu", "e", "L", "seed")]
    options = [n for n, p in inspect.signature(simulate).parameters.items()
               if p.kind is p.KEYWORD_ONLY and n not in ("progress", "checkpoint",
                                                          "trajectory", "checkpoint_every")]
    run_defaults = inspect.signature(simulate).parameters
    check_protocol(simulate_kwargs.get("collisions_per_disk"),
                   simulate_kwargs.get("max_periods", run_defaults["max_periods"].default))
    check_threads(simulate_kwargs.get("threads"))
    for name in simulate_kwargs:
        if name == "seed":
            raise ParameterError("seed: a sweep takes seeds= (n for 1..n, or a list)")
        if name not in fields and name not in options:
            raise KeywordError(not_a_keyword(name, entry, fields, options, besides=besides))
    from .measure import parse_measure

    for name in parse_measure(simulate_kwargs.get("measure", ("stress",))):
        if name in _NO_COLUMNS:
            raise ParameterError(f"measure = {name!r}: not in a sweep: {_NO_COLUMNS[name]}")


def _grid_e(e: Any, contact: Any) -> list[float]:
    """The grid's e; None is the contact law's (rough disks: the law holds e)."""
    held = getattr(contact, "e", None)
    if e is None:
        if held is None:
            raise ParameterError("e = None: give e (a number or a list), or a contact law that "
                                 "holds it, contact=granshear.Rough(e=..., mu=..., beta0=...)")
        return [float(held)]
    values = _values("e", e)
    if held is not None and any(v != held for v in values):
        raise ParameterError(
            f"e = {e!r} contradicts the contact law's e = {held}: a contact law holds one e, so "
            f"a sweep with contact= runs that e only (give e=None or e={held}; one sweep per "
            "contact law for several)")
    return values


def _check_workers(max_workers: Any) -> None:
    if max_workers is not None:
        int_option("max_workers", max_workers, 1, why=" (or None: one process per core)")


def run_point(task: dict[str, Any]) -> dict[str, Any]:
    """Run one point of a sweep; a failed run is returned, not raised.

    Parameters
    ----------
    task : dict
        Keyword arguments of :func:`granshear.simulate` (``nu``, ``e``, ``L``, ``seed`` and
        any others), and optionally ``keep_state = True`` to return the final state too. With
        ``checkpoint`` (a path), the run checkpoints there and, if that file is already there,
        resumes from it (a checkpoint that does not read is started afresh).

    Returns
    -------
    dict
        ``Result.to_dict()`` with ``error = None``, or the
        point's ``nu_requested, e, L, seed`` with ``error`` the exception's type and message.
        A run that reaches no steady state is not an error: its row has ``steady = False``
        and the reason in ``steady_reason``.
        With ``keep_state``, also ``final_positions`` and ``final_velocities``, (J, 2) arrays,
        and ``final_offset``, the Lees-Edwards offset they are at.
        With ``checkpoint``, also ``resumed``: whether the run went on from a checkpoint.
    """
    task = dict(task)
    keep = bool(task.pop("keep_state", False))
    try:
        # Not reaching a steady state (or the tolerance) is in the row (steady, steady_reason,
        # mean_overlap), not an error, even where warnings are made errors (python -W error
        # passes to spawned workers).
        with warnings.catch_warnings():
            for w in RUN_WARNINGS:
                warnings.simplefilter("ignore", w)
            result, resumed = _run(task)
        row = result.to_dict()
    except Exception as err:  # a failed point is reported in its row
        return _failed(task, err)
    row["error"] = None
    if task.get("checkpoint") is not None:
        row["resumed"] = resumed
    if keep:
        row["final_positions"] = result.positions
        row["final_velocities"] = result.velocities
        row["final_offset"] = result.offset
    return row


def _run(task: dict[str, Any]) -> tuple[Any, bool]:
    """The point's Result, from its checkpoint if there is one; and whether it resumed."""
    path = task.get("checkpoint")
    if path is not None and os.path.exists(path):
        try:
            return resume(path, threads=task.get("threads"), progress=False,
                          checkpoint_every=task.get("checkpoint_every", 60.0)), True
        except CheckpointError:
            pass  # unreadable: the point starts again from its initial state
    return simulate(**task), False


def _failed(task: dict[str, Any], err: BaseException) -> dict[str, Any]:
    return dict(nu_requested=task["nu"], e=task["e"], L=task["L"], seed=task["seed"],
                error=f"{type(err).__name__}: {err}")


def _dask(client: Any) -> tuple[Any, Any, bool]:
    """The distributed module, the client, and whether the sweep opened it (and closes it)."""
    try:
        from dask import distributed
    except ImportError as err:
        raise ImportError('sweeps on a Dask cluster need dask.distributed: '
                          'pip install "granshear[dask]"') from err
    if isinstance(client, str):
        return distributed, distributed.Client(client), True
    if isinstance(client, distributed.Client):
        return distributed, client, False
    raise ParameterError("client must be None, a dask.distributed.Client or a scheduler "
                         f"address such as 'tcp://scheduler-host:8786', got "
                         f"{type(client).__name__}")


def sweep(*, nu: Any, e: Any, L: Any, seeds: int | Iterable[int] = 1,
          client: Any = None, max_workers: int | None = None, progress: bool | None = None,
          keep_state: bool | Callable[[float, float, float, int], bool] = False,
          store: str | os.PathLike | None = None, retries: int = 2,
          checkpoint_every: float = 60.0, **simulate_kwargs: Any):
    """Run :func:`granshear.simulate` over the grid nu x e x L x seeds.

    Parameters
    ----------
    nu, e, L : float or list of float
        Area fractions, coefficients of restitution and cell sides (in d); each a number or a
        list. The grid is their Cartesian product with the seeds, in that order. With a contact
        law (``contact=granshear.Rough(e=0.5, ...)``) the law holds e: give ``e=None`` (or
        that e); a sweep over e takes one sweep per contact law.
    seeds : int or list of int
        ``n`` means seeds 1, ..., n; or the seeds themselves, each once.
    client : None, dask.distributed.Client or str
        ``None`` runs the points in local processes (a ``ProcessPoolExecutor``); a Dask client,
        or the address of a Dask scheduler (``"tcp://host:8786"``), runs them on that cluster.
        granshear must be installed on its workers.
    max_workers : int, optional
        Processes of the local pool, >= 1 (default: one per core). Not used with a Dask
        client.
    progress : bool, optional
        A tqdm bar of finished points; by default only when stderr is a terminal.
    keep_state : bool or callable
        Also return the final positions and velocities of every run (``True``) or of the runs
        ``keep_state(nu, e, L, seed)`` picks (it is called here, not on the workers), in the
        columns ``final_positions`` and ``final_velocities`` ((J, 2) arrays; None in the
        other rows) and ``final_offset`` (the Lees-Edwards offset in d they are at; NaN in
        the other rows). Keep it to a few runs: the states travel back with the rows. Drop these
        columns before writing a CSV.
    store : path, optional
        A directory (:mod:`granshear.store`) that keeps every point the moment it finishes, as
        one Parquet file. Running the sweep again with the same store skips the finished points
        (they are read back) and returns the whole table; running points checkpoint into the
        store every ``checkpoint_every`` seconds and resume from there after a crash. A store
        of another granshear version or other shared settings (every argument but the grid,
        ``threads`` and ``progress``) is refused with a ParameterError naming what differs. On
        a Dask cluster the workers must see the store's directory (a shared file system).
        Failed points are not stored: a rerun tries them again.
    retries : int
        How many times a point whose worker died is started again, 0 <= retries <= 100 (from
        its checkpoint, with a store). On Dask, the scheduler first reschedules a lost
        worker's task by itself (up to ``distributed.scheduler.allowed-failures``); the sweep
        then submits it again up to ``retries`` times. A local pool breaks as a whole when one
        of its processes dies: every point still running or queued is then started again in a
        new pool, each such restart counting against its ``retries``.
    checkpoint_every : float
        Seconds of wall time between a running point's checkpoints (with a store), > 0.
    **simulate_kwargs
        Passed to every `simulate` call: scene fields (``tolerance``, ``gamma``,
        ``overlap_rule``, ...) and run options (``collisions_per_disk``, ``max_periods``,
        ``measure``). Each run uses ``threads=1`` unless ``threads`` is given. Any other
        keyword is refused with a ParameterError before anything runs, and so is
        ``measure="snapshots"`` (frames are no column of a row).

    Returns
    -------
    pandas.DataFrame
        One row per point, in grid order: ``Result.to_dict()`` (``nu`` is the area fraction
        the disks really fill, ``nu_requested`` the grid's: select on that; the measurements'
        scalar summaries among its columns), with ``error`` None or the
        exception of a failed point (``"ParameterError: nu = 0.95 is out of range: ..."``).
        A failed point never stops the sweep. Runs that reach no steady state have
        ``steady = False`` (their ``NoSteadyStateWarning`` stays in the worker). With a store,
        rows also have ``resumed`` (whether the point went on from a checkpoint), every
        finished row is the one read back from the store, and ``df.attrs["store"]`` counts the
        points ``loaded`` from it, ``computed`` now, ``resumed`` and ``failed``.

    Examples
    --------
    >>> from granshear.sweep import sweep
    >>> df = sweep(nu=[0.1, 0.3], e=0.5, L=20.82, seeds=2, collisions_per_disk=50,
    ...            max_workers=2, progress=False)
    >>> len(df), list(df.columns[:5])
    (4, ['nu_requested', 'e', 'L', 'seed', 'error'])
    """
    for name in ("progress", "checkpoint", "trajectory"):
        if name in simulate_kwargs:
            raise KeywordError(f"sweep() runs many points: it takes no {name!r} for simulate")
    _check_keywords(simulate_kwargs)
    _check_workers(max_workers)
    int_option("retries", retries, 0, 100)
    check_run_options(None, checkpoint_every, progress)
    if not callable(keep_state):
        keep_state = bool_option("keep_state", keep_state,
                                 why=" (or a function keep_state(nu, e, L, seed) -> bool)")
    common = {"threads": 1, **simulate_kwargs, "progress": False}
    tasks: list[dict[str, Any]] = [
        dict(common, nu=a, e=b, L=c, seed=s) for a, b, c, s in itertools.product(
            _values("nu", nu), _grid_e(e, simulate_kwargs.get("contact")), _values("L", L),
            _seeds(seeds))]
    for t in tasks:
        if keep_state is True or (callable(keep_state)
                                  and keep_state(t["nu"], t["e"], t["L"], t["seed"])):
            t["keep_state"] = True
    kept = _open_store(store, simulate_kwargs)
    keys = [_key(t) for t in tasks]
    todo = {k: t for k, t in enumerate(tasks) if kept is None or keys[k] not in kept}
    if kept is not None:
        for k, t in todo.items():
            # Absolute: a Dask worker may run in another folder.
            t.update(checkpoint=os.path.abspath(kept.checkpoint(keys[k])),
                     checkpoint_every=float(checkpoint_every))
        for k in set(range(len(tasks))) - set(todo):
            kept.discard_checkpoint(keys[k])  # left by a crash between row and clean-up
    if progress is None:
        progress = sys.stderr.isatty()
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), unit="run",
                   desc="granshear sweep")
    rows: list[dict[str, Any] | None] = [None] * len(tasks)

    def done(k: int, row: dict[str, Any]) -> None:
        if kept is not None and row["error"] is None:
            kept.write(keys[k], row)
        rows[k] = row
        if bar is not None:
            bar.update(1)
            bar.set_postfix(failed=sum(r is not None and r["error"] is not None for r in rows))

    try:
        if todo and client is None:
            _run_local(todo, max_workers, done, retries)
        elif todo:
            _run_dask(todo, client, done, retries)
    finally:
        if bar is not None:
            bar.close()
    if kept is not None:  # every finished row as the store holds it
        for k, t in enumerate(tasks):
            ran = rows[k]
            if ran is None or ran["error"] is None:
                row = kept.read(keys[k])
                rows[k] = row if t.get("keep_state") else _without_state(row)
    df = _table(rows)
    if kept is not None:
        # Every point of todo has its row (an error's if it failed).
        finished = [r for k, r in enumerate(rows) if k in todo and r is not None]
        df.attrs["store"] = dict(
            path=os.fspath(kept.path), loaded=len(tasks) - len(todo),
            computed=sum(r["error"] is None for r in finished),
            resumed=sum(bool(r.get("resumed")) for r in finished),
            failed=sum(r["error"] is not None for r in finished))
    return df


def _key(task: dict[str, Any]) -> str:
    return point_key(task["nu"], task["e"], task["L"], task["seed"])


def _open_store(store: Any, simulate_kwargs: dict[str, Any]) -> Any:
    return None if store is None else Store(store, sweep_settings(simulate_kwargs))


def _without_state(row: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in row.items() if k not in STATE_COLUMNS}


def _table(rows: list[Any]):
    """The sweep's DataFrame: the leading columns first; ``error`` None, not NaN, and so is
    a failed row's gap in a column the other rows fill with None. The stresses' columns are
    there (NaN) even where every point failed."""
    try:
        import pandas as pd
    except ImportError as err:
        raise ImportError("granshear.sweep returns a pandas.DataFrame: pip install pandas"
                          ) from err
    nones = {k for r in rows if r["error"] is None for k, v in r.items() if v is None}
    rows = [r if r["error"] is None else dict.fromkeys(nones) | r for r in rows]
    df = pd.DataFrame([_without_state(r) for r in rows])
    df["error"] = pd.Series([r["error"] for r in rows], dtype=object)
    for col in Stress.columns():
        if col not in df.columns:
            df[col] = math.nan
    if any("final_positions" in r for r in rows):
        for col in STATE_COLUMNS:
            df[col] = pd.Series([r.get(col) for r in rows], dtype=object)
    first = [c for c in LEADING if c in df.columns]
    return df[first + [c for c in df.columns if c not in first]]


def _run_local(tasks: dict[int, dict[str, Any]], max_workers: int | None,
               done: Callable[[int, dict[str, Any]], None], retries: int) -> None:
    pending = dict(tasks)
    restarts = dict.fromkeys(pending, 0)
    # No more processes than points; the pool sizes its queue by this, a C int.
    workers = min(max_workers or os.cpu_count() or 1, len(tasks))
    # Spawned, not forked: the parent may hold running threads (rayon, tqdm).
    ctx = multiprocessing.get_context("spawn")
    while pending:
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            index = {pool.submit(run_point, t): k for k, t in pending.items()}
            for fut in as_completed(index):
                k = index[fut]
                try:
                    row = fut.result()
                except BrokenProcessPool as err:  # a worker died: the pool is lost
                    restarts[k] += 1
                    if restarts[k] <= retries:
                        continue  # again in a new pool
                    row = _failed(pending[k], err)
                except Exception as err:
                    row = _failed(pending[k], err)
                del pending[k]
                done(k, row)


def _run_dask(tasks: dict[int, dict[str, Any]], client: Any,
              done: Callable[[int, dict[str, Any]], None], retries: int) -> None:
    distributed, client, owned = _dask(client)
    index: dict[str, int] = {}
    restarts = dict.fromkeys(tasks, 0)
    queue = distributed.as_completed()

    def submit(k: int) -> None:
        fut = client.submit(run_point, tasks[k], pure=False)
        index[fut.key] = k
        queue.add(fut)

    try:
        for k in tasks:
            submit(k)
        for fut in queue:
            k = index.pop(fut.key)
            try:
                row = fut.result()
            except Exception as err:  # lost worker (KilledWorker), or granshear missing on it
                restarts[k] += 1
                if restarts[k] <= retries:
                    submit(k)
                    continue
                row = _failed(tasks[k], err)
            done(k, row)
    finally:
        if owned:
            client.close()
