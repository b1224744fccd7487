"""The checks of a user's numbers and paths, one definition: a ParameterError naming the option
as the user wrote it and its range, else the value as a plain Python number (a str for a
path)."""

from __future__ import annotations

import math
import numbers
import os
from typing import Any, overload

import numpy as np

from .errors import ParameterError

__all__ = ["int_option", "real_option", "bool_option", "path_option", "check_numbers",
           "array_option", "as_float", "shown", "MAX_SEEDS"]

#: The most seeds a point of a sweep or a ladder takes (each a run).
MAX_SEEDS = 10**6


def int_option(name: str, value: Any, lo: int, hi: int | None = None, why: str = "") -> int:
    """``value`` as an int (a Python or numpy integer, not a bool or a float) in
    ``lo <= value <= hi`` (no upper bound if ``hi`` is None); else a ParameterError naming
    ``name``, the range and ``why``."""
    bounds = f"{lo} <= {name}" + ("" if hi is None else f" <= {hi}")
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ParameterError(f"{name} = {value!r} must be an integer, {bounds}{why}")
    n = int(value)  # exact for any integral type
    if not (lo <= n and (hi is None or n <= hi)):
        raise ParameterError(f"{name} = {shown(value)} is out of range: {bounds}{why}")
    return n


def real_option(name: str, value: Any, lo: float, hi: float | None = None, *,
                lo_open: bool = False, why: str = "") -> float:
    """``value`` as a float (any real number but a bool), finite, in ``lo <= value <= hi``
    (``lo < value`` if ``lo_open``; no upper bound if ``hi`` is None); else a ParameterError
    naming ``name``, the range and ``why``."""
    bounds = f"{_num(lo)} {'<' if lo_open else '<='} {name}" + (
        "" if hi is None else f" <= {_num(hi)}")
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} = {value!r} must be a number, {bounds}{why}")
    x = as_float(value)
    if not (math.isfinite(x) and (lo < x if lo_open else lo <= x)
            and (hi is None or x <= hi)):
        given = shown(value) if isinstance(value, numbers.Integral) else repr(x)
        raise ParameterError(f"{name} = {given} is out of range: a finite number, {bounds}{why}")
    return x


# Without ``none``, None is refused: the result is a bool.
@overload
def bool_option(name: str, value: Any, *, why: str = "") -> bool: ...
@overload
def bool_option(name: str, value: Any, *, none: str, why: str = "") -> bool | None: ...
def bool_option(name: str, value: Any, *, none: str = "", why: str = "") -> bool | None:
    """``value``, True or False (a Python or numpy bool), or None where ``none`` says what None
    means; else a ParameterError naming ``name`` and ``why`` (a string such as "no" is not
    taken as true)."""
    if value is None and none:
        return None
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise ParameterError(f"{name} = {value!r} must be True or False"
                         + (f" (or None: {none})" if none else "") + why)


# Without ``none``, None is refused: the result is a str.
@overload
def path_option(name: str, value: Any, *, why: str = "") -> str: ...
@overload
def path_option(name: str, value: Any, *, none: str, why: str = "") -> str | None: ...
def path_option(name: str, value: Any, *, none: str = "", why: str = "") -> str | None:
    """``value``, a path (a str, or an os.PathLike naming a str), as a str; or None where
    ``none`` says what None means; else a ParameterError naming ``name`` and ``why``."""
    if value is None and none:
        return None
    path = os.fspath(value) if isinstance(value, (str, os.PathLike)) else None
    if not isinstance(path, str):
        raise ParameterError(f"{name} = {value!r} must be a path (str or os.PathLike)"
                             + (f" (or None: {none})" if none else "") + why)
    return path


def shown(value: Any) -> str:
    """``value`` for a message: an integer (Python or numpy) as its digits, in scientific
    notation beyond 20 of them (it may be beyond the floats); anything else as its repr."""
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        digits = str(abs(int(value)))
        if len(digits) > 20:
            sign = "-" if value < 0 else ""
            return f"{sign}{digits[0]}.{digits[1:4]}e+{len(digits) - 1}"
        return str(int(value))  # 17, not np.int64(17)
    return repr(value)


def _num(x: float) -> str:
    """A bound as written: 1000000 rather than 1000000.0, 1e-06 and 1e+12 as they are."""
    x = float(x)
    if x.is_integer():
        if abs(x) < 1e7:
            return str(int(x))
        mantissa, exponent = f"{x:.15e}".split("e")
        return f"{mantissa.rstrip('0').rstrip('.')}e{exponent}"
    return repr(x)


def check_numbers(name: str, value: Any, why: str = "") -> tuple[float, ...]:
    """``value``, a sequence of real numbers (not a string, nor a single number), as floats;
    else a ParameterError naming ``name``, ``why`` saying what they are. Their range is the
    caller's to check."""
    try:
        items = None if isinstance(value, (str, bytes)) else list(value)
    except TypeError:
        items = None
    if items is None or not all(isinstance(x, numbers.Real) and not isinstance(x, bool)
                                for x in items):
        raise ParameterError(f"{name} = {value!r} must be a sequence of numbers{why}")
    return tuple(map(as_float, items))


def array_option(name: str, value: Any, *, shape: tuple[int | None, ...] | None = None,
                 lo: float = -math.inf, hi: float = math.inf, lo_open: bool = False,
                 hi_open: bool = False, why: str = "") -> np.ndarray:
    """``value``, an array of real numbers (not bools, strings or complex numbers), as a new
    float64 array, of ``shape`` if given (None in it: any length on that axis), every element
    finite and in ``lo <= x <= hi`` (``<`` where ``lo_open`` / ``hi_open``); else a
    ParameterError naming ``name``, the first bad element's index and value, the rule and
    ``why``."""
    rule = "each a finite number" + (
        "" if lo == -math.inf else f", {_num(lo)} {'<' if lo_open else '<='} x") + (
        "" if hi == math.inf else f", x {'<' if hi_open else '<='} {_num(hi)}")
    arr = None
    try:
        raw = np.asarray(value)
        if raw.dtype.kind in "iuf" and not isinstance(value, np.ndarray):
            # A list numpy read as numbers may hold bools ([True, 0.5] is [1.0, 0.5] to it).
            if any(isinstance(x, (bool, np.bool_)) for x in np.asarray(value, dtype=object).flat):
                raw = np.asarray(value, dtype=object)
        if raw.dtype.kind in "iuf":
            arr = np.array(raw, dtype=np.float64)
        elif raw.dtype.kind == "O" and all(isinstance(x, numbers.Real) and not isinstance(
                x, (bool, np.bool_)) for x in raw.flat):  # a huge int among the numbers
            arr = np.array([as_float(x) for x in raw.flat], dtype=np.float64).reshape(raw.shape)
    except (TypeError, ValueError):  # ragged
        pass
    if arr is None:
        raise ParameterError(f"{name} must be an array of real numbers ({rule}), got "
                             f"{_short(value)}{why}")
    if shape is not None and (arr.ndim != len(shape) or any(
            want is not None and got != want
            for got, want in zip(arr.shape, shape, strict=True))):
        wanted = "(" + ", ".join("n" if w is None else str(w) for w in shape) + (
            ",)" if len(shape) == 1 else ")")
        raise ParameterError(f"{name} must have shape {wanted}, got {arr.shape}{why}")
    bad = ~np.isfinite(arr) | ((arr <= lo) if lo_open else (arr < lo)) | (
        (arr >= hi) if hi_open else (arr > hi))
    if bad.any():
        index = tuple(int(k) for k in np.argwhere(bad)[0])
        at = f"[{', '.join(map(str, index))}]" if index else ""  # a number: no index
        given = raw[index] if raw.dtype.kind == "O" else None  # an int beyond the floats
        said = shown(given) if isinstance(given, numbers.Integral) else repr(float(arr[index]))
        raise ParameterError(f"{name}{at} = {said} is out of range: {rule}{why}")
    return arr


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def as_float(x: Any) -> float:
    """``float(x)``, and +-inf for an int beyond the floats (which a range check then refuses)."""
    try:
        return float(x)
    except OverflowError:  # an int beyond the floats
        return math.inf if x > 0 else -math.inf
