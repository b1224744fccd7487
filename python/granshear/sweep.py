"""Sweeps: `simulate` over a grid of scenes, in local processes or on a Dask cluster."""

from __future__ import annotations

import itertools
import multiprocessing
import numbers
import os
import sys
import warnings
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any

from .errors import NoSteadyStateWarning, ParameterError
from .run import simulate

__all__ = ["sweep", "run_point"]

#: Columns that lead every sweep table: the point asked for, then what became of it.
LEADING = ("nu_requested", "e", "L", "seed", "error", "steady", "steady_reason")


def _values(name: str, value: Any) -> list[float]:
    items = list(value) if isinstance(value, Iterable) and not isinstance(value, str) else [value]
    if not items:
        raise ParameterError(f"{name} is empty: give a number or a non-empty list of numbers")
    for v in items:
        if isinstance(v, bool) or not isinstance(v, numbers.Real):
            raise TypeError(f"{name} must be a number or a list of numbers, got {v!r}")
    return [float(v) for v in items]


def _seeds(seeds: Any) -> list[int]:
    if isinstance(seeds, bool) or not isinstance(seeds, (int, Iterable)):
        raise TypeError(f"seeds must be an int or a list of ints, got {seeds!r}")
    if isinstance(seeds, int):
        if seeds < 1:
            raise ParameterError(f"seeds = {seeds} is out of range: seeds >= 1 (seeds 1..n)")
        return list(range(1, seeds + 1))
    items = list(seeds)
    if not items or any(isinstance(s, bool) or not isinstance(s, int) or s < 0 for s in items):
        raise ParameterError(f"seeds = {seeds!r}: give n >= 1 or a non-empty list of ints >= 0")
    return items


def run_point(task: dict[str, Any]) -> dict[str, Any]:
    """Run one point of a sweep; a failed run is returned, not raised.

    Parameters
    ----------
    task : dict
        Keyword arguments of :func:`granshear.simulate` (``nu``, ``e``, ``L``, ``seed`` and
        any others), and optionally ``keep_state = True`` to return the final state too.

    Returns
    -------
    dict
        ``Result.to_dict()`` with ``error = None``, or the point's ``nu_requested, e, L, seed``
        with ``error`` the exception's type and message. A run that reaches no steady state is
        not an error: its row has ``steady = False`` and the reason in ``steady_reason``.
        With ``keep_state``, also ``final_positions`` and ``final_velocities``, (J, 2) arrays.
    """
    task = dict(task)
    keep = bool(task.pop("keep_state", False))
    try:
        # Not reaching a steady state is in the row (steady, steady_reason), not an error,
        # even where warnings are made errors (python -W error passes to spawned workers).
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NoSteadyStateWarning)
            result = simulate(**task)
        row = result.to_dict()
    except Exception as err:  # a failed point is reported in its row
        return _failed(task, err)
    row["error"] = None
    if keep:
        row["final_positions"] = result.positions
        row["final_velocities"] = result.velocities
    return row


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
    raise TypeError("client must be None, a dask.distributed.Client or a scheduler address "
                    f"such as 'tcp://scheduler-host:8786', got {type(client).__name__}")


def sweep(*, nu: Any, e: Any, L: Any, seeds: int | Iterable[int] = 1,
          client: Any = None, max_workers: int | None = None, progress: bool | None = None,
          keep_state: bool | Callable[[float, float, float, int], bool] = False,
          **simulate_kwargs: Any):
    """Run :func:`granshear.simulate` over the grid nu x e x L x seeds.

    Parameters
    ----------
    nu, e, L : float or list of float
        Area fractions, coefficients of restitution and cell sides (in d); each a number or a
        list. The grid is their Cartesian product with the seeds, in that order.
    seeds : int or list of int
        ``n`` means seeds 1, ..., n; or the seeds themselves.
    client : None, dask.distributed.Client or str
        ``None`` runs the points in local processes (a ``ProcessPoolExecutor``); a Dask client,
        or the address of a Dask scheduler (``"tcp://host:8786"``), runs them on that cluster.
        granshear must be installed on its workers.
    max_workers : int, optional
        Processes of the local pool (default: one per core). Not used with a Dask client.
    progress : bool, optional
        A tqdm bar of finished points; by default only when stderr is a terminal.
    keep_state : bool or callable
        Also return the final positions and velocities of every run (``True``) or of the runs
        ``keep_state(nu, e, L, seed)`` picks (it is called here, not on the workers), in the
        columns ``final_positions`` and ``final_velocities`` ((J, 2) arrays; None in the
        other rows). Keep it to a few runs: the states travel back with the rows. Drop these
        columns before writing a CSV.
    **simulate_kwargs
        Passed to every `simulate` call: scene fields (``tolerance``, ``gamma``,
        ``overlap_rule``, ...) and run options (``collisions_per_disk``, ``max_periods``).
        Each run uses ``threads=1`` unless ``threads`` is given.

    Returns
    -------
    pandas.DataFrame
        One row per point, in grid order: ``Result.to_dict()`` (``nu`` is the area fraction
        the disks really fill, ``nu_requested`` the grid's), with ``error`` None or the
        exception of a failed point (``"ParameterError: nu = 0.95 is out of range: ..."``).
        A failed point never stops the sweep. Runs that reach no steady state have
        ``steady = False`` (their ``NoSteadyStateWarning`` stays in the worker).

    Examples
    --------
    >>> from granshear.sweep import sweep
    >>> df = sweep(nu=[0.1, 0.3], e=0.5, L=20.82, seeds=2, collisions_per_disk=50,
    ...            max_workers=2, progress=False)
    >>> len(df), list(df.columns[:5])
    (4, ['nu_requested', 'e', 'L', 'seed', 'error'])
    """
    try:
        import pandas as pd
    except ImportError as err:
        raise ImportError("granshear.sweep returns a pandas.DataFrame: pip install pandas"
                          ) from err
    for name in ("progress", "checkpoint"):
        if name in simulate_kwargs:
            raise TypeError(f"sweep() runs many points: it takes no {name!r} for simulate")
    common = {"threads": 1, **simulate_kwargs, "progress": False}
    tasks = [dict(common, nu=a, e=b, L=c, seed=s) for a, b, c, s in itertools.product(
        _values("nu", nu), _values("e", e), _values("L", L), _seeds(seeds))]
    for t in tasks:
        if keep_state is True or (callable(keep_state)
                                  and keep_state(t["nu"], t["e"], t["L"], t["seed"])):
            t["keep_state"] = True
    if progress is None:
        progress = sys.stderr.isatty()
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(tasks), unit="run", desc="granshear sweep")
    try:
        if client is None:
            rows = _run_local(tasks, max_workers, bar)
        else:
            rows = _run_dask(tasks, client, bar)
    finally:
        if bar is not None:
            bar.close()
    states = ("final_positions", "final_velocities")
    df = pd.DataFrame([{k: v for k, v in r.items() if k not in states} for r in rows])
    df["error"] = pd.Series([r["error"] for r in rows], dtype=object)  # None, not NaN
    if any("final_positions" in r for r in rows):
        for col in states:
            df[col] = pd.Series([r.get(col) for r in rows], dtype=object)
    first = [c for c in LEADING if c in df.columns]
    return df[first + [c for c in df.columns if c not in first]]


def _done(rows: list, k: int, row: dict[str, Any], bar: Any) -> None:
    rows[k] = row
    if bar is not None:
        bar.update(1)
        bar.set_postfix(failed=sum(r is not None and r["error"] is not None for r in rows))


def _run_local(tasks: list[dict[str, Any]], max_workers: int | None, bar: Any) -> list:
    rows: list = [None] * len(tasks)
    workers = max_workers or os.cpu_count() or 1
    # Spawned, not forked: the parent may hold running threads (rayon, tqdm).
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        index = {pool.submit(run_point, t): k for k, t in enumerate(tasks)}
        for fut in as_completed(index):
            k = index[fut]
            try:
                row = fut.result()
            except Exception as err:  # the worker itself died (BrokenProcessPool)
                row = _failed(tasks[k], err)
            _done(rows, k, row, bar)
    return rows


def _run_dask(tasks: list[dict[str, Any]], client: Any, bar: Any) -> list:
    distributed, client, owned = _dask(client)
    rows: list = [None] * len(tasks)
    try:
        futures = client.map(run_point, tasks, pure=False)
        index = {f.key: k for k, f in enumerate(futures)}
        for fut in distributed.as_completed(futures):
            k = index[fut.key]
            try:
                row = fut.result()
            except Exception as err:  # lost worker, or granshear missing on it
                row = _failed(tasks[k], err)
            _done(rows, k, row, bar)
    finally:
        if owned:
            client.close()
    return rows
