"""Stores: a sweep's points on disk as they finish, so that a campaign loses nothing.

``gs.sweep(..., store="runs/campaign")`` writes each point the moment it finishes, and running
the same sweep again reads the finished points back instead of computing them. A store is a
directory::

    manifest.json                    what the store holds: the granshear version and the settings
                                     shared by every point (scene fields, protocol, measurements)
    points/nu0.3_e0.5_L20.82_seed1.parquet   one finished point: its row of the sweep's table
    points/nu0.3_e0.5_L20.82_seed1.npz       its final state, when ``keep_state`` asked for it
    checkpoints/nu0.3_e0.5_L20.82_seed1.gsc  a point still running (``gs.resume`` format)

Why Parquet, one file per point: each file is written whole (to a temporary name, then renamed)
the moment its point finishes, so a crash can cost at most the points still running, and those
resume from their checkpoints; nothing is ever rewritten, so no crash can corrupt what is
already there. Parquet keeps the column types (floats bit for bit, ints, bools, strings, None)
and is read by pandas, polars, DuckDB, R's arrow and Spark alike: ``pd.read_parquet`` on one
file or on the list of ``points/*.parquet`` (not on the store's directory, which holds the
manifest, the checkpoints and the ``.npz`` states too), ``granshear.store.read_store(path)``
for the whole table. A signac workspace would serve
too, but adds a dependency and a JSON document per point that only signac's tools index.

A store holds the points of one granshear version and one set of shared settings; the grid
(nu, e, L, seeds) may grow from one sweep to the next. Opening it with another version or other
settings raises :class:`~granshear.errors.ParameterError` naming what differs: mixing them
would put rows that are not comparable in one table. One sweep at a time may write a store
(a worker left running by a killed driver may still update its point's checkpoint: runs are
deterministic, so whichever checkpoint a rerun resumes from, the point comes out the same).
"""

from __future__ import annotations

import dataclasses
import inspect
import json
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from ._core import __version__
from .checkpoint import atomic_write, check_writable
from .checks import path_option
from .errors import ParameterError

__all__ = ["Store", "read_store", "point_key", "sweep_settings", "FORMAT", "FORMAT_VERSION",
           "STATE_COLUMNS"]

FORMAT = "granshear-store"
FORMAT_VERSION = 1
#: Arguments of ``simulate`` that change how a point is run but not its result (bit for bit).
_NOT_SETTINGS = {"threads", "progress", "checkpoint", "checkpoint_every", "trajectory",
                 "trajectory_every"}
#: The final state of a point, kept with ``sweep(keep_state=...)``.
STATE_COLUMNS = ("final_positions", "final_velocities")


def _pyarrow() -> None:
    try:
        import pyarrow  # noqa: F401
    except ImportError as err:  # pragma: no cover - depends on the environment
        raise ImportError("stores write Parquet through pyarrow: pip install pyarrow") from err


def point_key(nu: float, e: float, L: float, seed: int) -> str:
    """The file name (without suffix) of a point: its grid values, exactly (``repr``)."""
    return f"nu{float(nu)!r}_e{float(e)!r}_L{float(L)!r}_seed{int(seed)}"


def _plain(value: Any) -> Any:
    """A setting as JSON: contact laws and sizes as tagged dicts, sequences as lists."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {"kind": type(value).__name__, **dataclasses.asdict(value)}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if hasattr(value, "item"):  # numpy scalars
        return value.item()
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return repr(value)


def sweep_settings(simulate_kwargs: dict[str, Any]) -> dict[str, Any]:
    """What every point of a sweep shares, defaults filled in: the scene fields besides
    nu, e, L and seed, the run protocol and the measurements (by their options). Threads,
    progress and checkpoints are left out: they do not change a result."""
    from .measure import measure_to_json, parse_measure
    from .run import simulate
    from .scene import Scene

    out: dict[str, Any] = {}
    for f in dataclasses.fields(Scene):
        if f.init and f.name not in ("nu", "e", "L", "seed"):
            out[f.name] = f.default
    for name, p in inspect.signature(simulate).parameters.items():
        if p.kind is p.KEYWORD_ONLY and name not in _NOT_SETTINGS:
            out[name] = p.default
    out.update({k: v for k, v in simulate_kwargs.items() if k not in _NOT_SETTINGS})
    out["measure"] = measure_to_json(parse_measure(out["measure"]))
    return {k: _plain(out[k]) for k in sorted(out)}


class Store:
    """A sweep's store directory (see the module's docstring).

    ``Store(path, settings)`` opens it for a sweep with these shared settings (from
    :func:`sweep_settings`), creating it if needed; a store of another granshear version or other
    settings is refused with a ParameterError. ``Store(path)`` opens an existing store to read.
    """

    def __init__(self, path: str | os.PathLike, settings: dict[str, Any] | None = None) -> None:
        self.path = Path(path_option("store", path))
        _pyarrow()
        self.points = self.path / "points"
        self.checkpoints = self.path / "checkpoints"
        manifest = self.path / "manifest.json"
        if settings is not None:  # a sweep's: refused now if it could not be written
            check_writable("store", self.path, folder=True)
        if manifest.exists():
            self.manifest = self._read_manifest(manifest)
            if settings is not None:
                self._check(settings)
        elif settings is None:
            raise ParameterError(f"store = {os.fspath(path)!r}: no granshear store there "
                                 "(no manifest.json)")
        else:
            if self.path.exists() and any(self.path.iterdir()):
                raise ParameterError(f"store = {os.fspath(path)!r} is a directory that is not "
                                     "a granshear store (no manifest.json) and not empty")
            self.manifest = {"format": FORMAT, "format_version": FORMAT_VERSION,
                             "granshear_version": __version__, "settings": settings}
            self.path.mkdir(parents=True, exist_ok=True)
            atomic_write(manifest, lambda tmp: Path(tmp).write_text(
                json.dumps(self.manifest, indent=2, sort_keys=True) + "\n"))
        self.points.mkdir(exist_ok=True)
        self.checkpoints.mkdir(exist_ok=True)
        if settings is not None:  # opened by the one sweep that writes it
            for tmp in [*self.points.glob("*.tmp"), *self.checkpoints.glob("*.tmp")]:
                tmp.unlink(missing_ok=True)  # half-written by a process that was killed

    def _read_manifest(self, manifest: Path) -> dict[str, Any]:
        try:
            data = json.loads(manifest.read_text())
        except (OSError, ValueError) as err:
            raise ParameterError(f"store = {os.fspath(self.path)!r}: its manifest.json does not "
                                 f"read ({err})") from err
        if data.get("format") != FORMAT or data.get("format_version") != FORMAT_VERSION:
            raise ParameterError(
                f"store = {os.fspath(self.path)!r} is of format {data.get('format')!r} version "
                f"{data.get('format_version')!r}; this granshear writes {FORMAT!r} version "
                f"{FORMAT_VERSION}")
        return data

    def _check(self, settings: dict[str, Any]) -> None:
        """Refuse a store of another granshear version or other shared settings."""
        have = dict(self.manifest["settings"], granshear_version=self.manifest.get(
            "granshear_version"))
        want = dict(settings, granshear_version=__version__)
        differ = [k for k in sorted(set(have) | set(want)) if have.get(k) != want.get(k)]
        if differ:
            what = "; ".join(f"{k}: the store has {have.get(k)!r}, this sweep {want.get(k)!r}"
                             for k in differ)
            raise ParameterError(
                f"store = {os.fspath(self.path)!r} holds points of another granshear version "
                f"or scene, which this sweep must not mix in ({what}). Give another store "
                f"directory")

    def _file(self, key: str, suffix: str) -> Path:
        return self.points / f"{key}{suffix}"

    def keys(self) -> Iterator[str]:
        """The finished points' keys."""
        return (p.name[: -len(".parquet")] for p in sorted(self.points.glob("*.parquet")))

    def __contains__(self, key: str) -> bool:
        return self._file(key, ".parquet").exists()

    def __len__(self) -> int:
        return sum(1 for _ in self.keys())

    def write(self, key: str, row: dict[str, Any]) -> None:
        """Store a finished point's row (and its final state, if the row carries one), then
        drop its checkpoint. The row's file is written last: once it is there, all is."""
        import numpy as np
        import pandas as pd

        if row.get("final_positions") is not None:
            arrays = {c: np.asarray(row[c]) for c in STATE_COLUMNS}

            def save_state(tmp: str) -> None:
                with open(tmp, "wb") as f:
                    # The stubs cannot say that no ** key is savez's allow_pickle (none is).
                    np.savez(f, **arrays)  # type: ignore[arg-type]

            atomic_write(self._file(key, ".npz"), save_state)
        flat = {k: v for k, v in row.items() if k not in STATE_COLUMNS}
        frame = pd.DataFrame([flat])
        atomic_write(self._file(key, ".parquet"),
                      lambda tmp: frame.to_parquet(tmp, engine="pyarrow", index=False))
        self.discard_checkpoint(key)

    def read(self, key: str) -> dict[str, Any]:
        """A finished point's row, as it was written (with its final state, if stored)."""
        import numpy as np
        import pandas as pd

        row = pd.read_parquet(self._file(key, ".parquet"), engine="pyarrow").to_dict(
            "records")[0]
        state = self._file(key, ".npz")
        if state.exists():
            with np.load(state) as data:
                row.update({c: data[c] for c in STATE_COLUMNS})
        return row

    def checkpoint(self, key: str) -> Path:
        """Where a running point keeps its checkpoint."""
        return self.checkpoints / f"{key}.gsc"

    def discard_checkpoint(self, key: str) -> None:
        self.checkpoint(key).unlink(missing_ok=True)

    def table(self):
        """Every finished point, one row each (in the order of their keys)."""
        import pandas as pd

        rows = [self.read(k) for k in self.keys()]
        return pd.DataFrame([{k: v for k, v in r.items() if k not in STATE_COLUMNS}
                             for r in rows])


def read_store(path: str | os.PathLike):
    """The table of every finished point of the store at ``path`` (a pandas DataFrame)."""
    return Store(path).table()
