"""Strict JSON text of granshear's outputs: numpy values as lists and numbers, NaN and the
infinities as null (JSON has no such numbers; most readers other than Python's refuse them)."""

from __future__ import annotations

import json
import math
from typing import Any

__all__ = ["strict_json"]


def _strict(value: Any) -> Any:
    if hasattr(value, "tolist"):  # numpy scalars and arrays
        value = value.tolist()
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _strict(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_strict(v) for v in value]
    return value


def strict_json(value: Any) -> str:
    """``value`` as indented JSON; a non-finite float becomes null."""
    return json.dumps(_strict(value), indent=2, allow_nan=False)
