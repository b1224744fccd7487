"""Checkpoint files (``.gsc``): the run protocol's state (JSON) and the core's state (bytes).

Layout: the magic line, then two length-prefixed blocks (JSON meta, core bytes), then the
SHA-256 of everything before it. A file that is truncated, corrupt or of another format version
raises :class:`~granshear.errors.CheckpointError` before anything of it is used. Writes go to a
temporary file in the same folder that is then renamed over the target, so a checkpoint on disk
is always whole.
"""

from __future__ import annotations

import hashlib
import json
import os
import struct
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .checks import path_option
from .errors import CheckpointError, ParameterError

__all__ = ["FORMAT_VERSION", "write_checkpoint", "read_checkpoint", "check_writable"]

MAGIC = b"GRANSHEAR-CHECKPOINT\n"
FORMAT_VERSION = 1
_LEN = struct.Struct("<Q")


def write_checkpoint(path: str | os.PathLike, meta: dict[str, Any], core: bytes) -> None:
    """Atomically write ``meta`` (JSON-serialisable) and the core state to ``path``."""
    path = Path(path_option("path", path))
    meta = dict(meta, format_version=FORMAT_VERSION)
    blob = json.dumps(meta).encode()
    body = MAGIC + _LEN.pack(len(blob)) + blob + _LEN.pack(len(core)) + core
    data = body + hashlib.sha256(body).digest()
    try:
        atomic_write(path, lambda tmp: Path(tmp).write_bytes(data))
    except OSError as err:
        raise CheckpointError(f"{path}: the checkpoint cannot be written ({err.strerror or err})"
                              ) from err


def check_writable(name: str, path: str | os.PathLike, *, folder: bool = False,
                   make_parents: bool = False) -> Path:
    """Refuse, before anything is computed, a path that cannot be written: a ParameterError
    naming ``name``, the parameter as the user wrote it (``"--out"``, or ``"checkpoint"`` for
    ``checkpoint = '...'``). A file must not be a folder and its folder must exist (or, with
    ``make_parents``, is made) and take new files; a folder (``folder=True``) is made with its
    parents, as its writer would, and must take new files."""
    path = Path(path)
    said = f"{name} {os.fspath(path)}" if name.startswith("-") else f"{name} = {str(path)!r}"
    if folder or make_parents:
        where = path if folder else path.absolute().parent
        if where.exists() and not where.is_dir():
            raise ParameterError(f"{said}: {where} is a file, not a folder")
        try:
            where.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise ParameterError(f"{said}: the folder {where} cannot be made "
                                 f"({err.strerror or err})") from err
    else:
        where = path.absolute().parent
        if not where.is_dir():
            raise ParameterError(f"{said}: its folder {where} does not exist")
    if not folder and path.is_dir():
        raise ParameterError(f"{said}: is a folder, not a file")
    try:  # a probe, not os.access: that says yes to root wherever it can write
        fd, probe = tempfile.mkstemp(prefix=".granshear-", suffix=".tmp", dir=where)
    except OSError as err:
        raise ParameterError(f"{said}: the folder {where} takes no new files "
                             f"({err.strerror or err})") from err
    os.close(fd)
    os.unlink(probe)
    return path


def atomic_write(path: str | os.PathLike, write: Callable[[str], Any]) -> None:
    """``write(tmp)`` to a temporary file beside ``path``, synced, then renamed over ``path``:
    a reader sees the old file or the whole new one, never part of it."""
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    except OSError as err:  # named by the target, not by the temporary file
        raise type(err)(err.errno, err.strerror, os.fspath(path)) from err
    os.close(fd)
    try:
        write(tmp)
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException as err:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(err, OSError) and err.filename == tmp:
            raise type(err)(err.errno, err.strerror, os.fspath(path)) from err
        raise


def read_checkpoint(path: str | os.PathLike) -> tuple[dict[str, Any], bytes]:
    """Read and verify a checkpoint; returns (meta, core bytes)."""
    path = path_option("path", path)
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise
    except OSError as err:
        raise CheckpointError(f"{path}: cannot be read ({err})") from err
    if not data.startswith(MAGIC):
        if data and MAGIC.startswith(data):
            raise CheckpointError(f"{path}: truncated ({len(data)} bytes, within the "
                                  "checkpoint's first line)")
        raise CheckpointError(f"{path}: not a granshear checkpoint")
    if len(data) < len(MAGIC) + 2 * _LEN.size + 32:
        raise CheckpointError(f"{path}: truncated ({len(data)} bytes)")
    body, digest = data[:-32], data[-32:]
    if hashlib.sha256(body).digest() != digest:
        raise CheckpointError(f"{path}: corrupt or truncated (checksum mismatch)")
    at = len(MAGIC)
    (n_meta,) = _LEN.unpack_from(body, at)
    at += _LEN.size
    meta = json.loads(body[at:at + n_meta])
    at += n_meta
    (n_core,) = _LEN.unpack_from(body, at)
    at += _LEN.size
    core = body[at:at + n_core]
    if at + n_core != len(body):
        raise CheckpointError(f"{path}: block lengths do not add up")
    if meta.get("format_version") != FORMAT_VERSION:
        raise CheckpointError(f"{path}: format version {meta.get('format_version')}, this "
                              f"granshear reads version {FORMAT_VERSION}")
    return meta, core
