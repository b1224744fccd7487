"""Read-only copies: how the package hands out arrays, so that a result shares no memory with
the state it came from and cannot be changed by accident."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["read_only", "float_or_read_only"]


def read_only(a: Any, dtype: Any = np.float64) -> np.ndarray:
    """A read-only C-ordered copy of ``a`` as ``dtype`` (``None``: the type numpy infers)."""
    arr = np.array(a, dtype=dtype, order="C")
    arr.flags.writeable = False
    return arr


def float_or_read_only(a: Any) -> float | np.ndarray:
    """A float for a scalar, else a read-only float64 copy."""
    arr = read_only(a)
    return float(arr) if arr.ndim == 0 else arr
