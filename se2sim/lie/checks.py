"""Boundary checks for the planar groups and their callers: one place, one wording.

Each check raises with one line that names the argument (first; shapes that do not
broadcast are named in turn): ``TypeError`` for a value of the wrong kind (a string,
bytes, a bool, ``None``, a complex number, a datetime, an object array, an element of the
wrong group), ``ValueError`` for a value of the right kind that breaks a rule (not finite,
a wrong shape, out of range, batch shapes that do not broadcast). Numbers are Python ints
and floats, numpy integer and floating scalars and arrays, and (nested) lists or tuples of
them; a numpy object array is refused, whatever it holds. The world, the camera and the
motion helpers call the same checks, so one mistake gives one message wherever it is made.

Messages are built only when a check fails: the passing path is a few type tests.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = [
    "FROM_MATRIX_ATOL_MAX",
    "UNIT_TOLERANCE",
    "batch_shape",
    "broadcast_shapes",
    "check_rotation_block",
    "check_unit",
    "describe",
    "real_array",
    "real_number",
    "real_or_array",
    "stacked",
    "tail_shape",
    "tolerance",
    "unit_interval",
]

UNIT_TOLERANCE = 1e-9  # how far from 1 the |rotation| of user data may be
# The largest ``atol`` that ``from_matrix`` takes: a tolerance for rounding and sensor
# noise, below 1 so that no accepted matrix is singular (its projection never NaN).
FROM_MATRIX_ATOL_MAX = 0.1

_REAL_KINDS = frozenset("fiu")  # numpy dtype kinds taken as numbers: float, int, unsigned
_REFUSED_SCALARS = (str, bytes, bytearray, bool, np.bool_, complex, np.complexfloating,
                    np.datetime64, np.timedelta64)


def describe(value: Any) -> str:
    """A short, safe description of ``value`` for an error message: its type and, for a
    scalar, a repr cut to 40 characters; an array's dtype and shape."""
    if value is None:
        return "None"
    if isinstance(value, np.ndarray):
        return f"an array of {value.dtype} with shape {value.shape}"
    text = repr(value)
    if len(text) > 40:
        text = text[:37] + "..."
    return f"{type(value).__name__} {text}"


def _not_numeric(name: str, what: str) -> TypeError:
    return TypeError(f"{name} must be numeric (int or float), got {what}")


_ALL_REAL = object()  # what _first_non_real returns when every element is a real number


def _first_non_real(items: Any) -> Any:
    """The first element of nested lists/tuples/arrays that is not a real number (a bool
    counts as not real), or ``_ALL_REAL`` if there is none. Walks without recursion."""
    stack = [iter(items)]
    while stack:
        for item in stack[-1]:
            kind = type(item)
            if kind is float or kind is int:
                continue
            if kind is list or kind is tuple:
                stack.append(iter(item))
                break
            if isinstance(item, np.ndarray):
                if item.dtype.kind not in _REAL_KINDS:
                    return item
                continue
            if isinstance(item, _REFUSED_SCALARS) or not isinstance(item, numbers.Real):
                return item
        else:
            stack.pop()
    return _ALL_REAL


def real_array(name: str, value: Any) -> np.ndarray:
    """``value`` as a finite float64 array.

    ``TypeError`` naming ``name`` unless it holds numbers only (see the module docstring);
    ``ValueError`` if it is ragged or holds a NaN or an infinity."""
    if type(value) is np.ndarray:
        arr = value
        if arr.dtype.kind == "O":  # whatever it holds: an array of objects is not numbers
            raise _not_numeric(name, describe(value))
    else:
        if value is None or isinstance(value, _REFUSED_SCALARS):
            raise _not_numeric(name, describe(value))
        if isinstance(value, np.ma.MaskedArray):  # np.asarray would drop the mask
            raise TypeError(f"{name} must not be a masked array (its masked values would be "
                            "used): fill it (np.ma.filled) or leave them out first")
        try:
            arr = np.asarray(value)
        except (TypeError, ValueError):  # ragged nests, objects numpy cannot read
            if not isinstance(value, (list, tuple)):
                raise _not_numeric(name, describe(value)) from None
            bad = _first_non_real(value)
            if bad is not _ALL_REAL:
                raise _not_numeric(name, _holding(value, bad)) from None
            raise ValueError(f"{name} must be a regular array of numbers, got a ragged "
                             f"{type(value).__name__} (its rows differ in length or depth)"
                             ) from None
        if type(value) is list or type(value) is tuple:
            bad = _first_non_real(value)  # a bool hides in a float array
            if bad is not _ALL_REAL:
                raise _not_numeric(name, _holding(value, bad))
    if arr.dtype.kind not in _REAL_KINDS:
        arr = _from_objects(name, value, arr)
    if arr.dtype != np.float64:
        arr = arr.astype(np.float64)
    if not np.isfinite(arr).all():
        _raise_non_finite(name, arr)
    return arr


def _holding(container: Any, bad: Any) -> str:
    return f"a {type(container).__name__} holding {describe(bad)}"


def _from_objects(name: str, value: Any, arr: np.ndarray) -> np.ndarray:
    """An object array of real numbers (huge ints, fractions) as float64; ``TypeError``
    for every other dtype, naming what was found."""
    if arr.dtype.kind != "O":
        raise _not_numeric(name, describe(value) if arr.ndim == 0 or value is arr
                           else f"a {type(value).__name__} of {arr.dtype}")
    bad = _first_non_real(arr.ravel().tolist())
    if bad is not _ALL_REAL:
        raise _not_numeric(name, describe(value) if arr.ndim == 0 else _holding(value, bad))
    try:
        return arr.astype(np.float64)
    except OverflowError:
        raise ValueError(f"{name} must be finite; an integer in it is too large for a "
                         "float") from None


def _raise_non_finite(name: str, arr: np.ndarray) -> None:
    if arr.ndim == 0:
        raise ValueError(f"{name} must be finite, got {float(arr)}")
    bad = np.argwhere(~np.isfinite(arr))
    first = tuple(int(i) for i in bad[0])
    raise ValueError(f"{name} must be finite; found {len(bad)} non-finite value(s), the "
                     f"first {arr[first]} at index {first}")


def real_or_array(name: str, value: Any) -> Any:
    """A finite Python float (the fast path for ints and floats) or a finite float64 array
    (``real_array``)."""
    kind = type(value)
    if kind is float or kind is int:
        try:
            v = float(value)
        except OverflowError:
            raise ValueError(f"{name} must be finite; an int of {value.bit_length()} bits "
                             "is too large for a float") from None
        if not math.isfinite(v):
            raise ValueError(f"{name} must be finite, got {v}")
        return v
    arr = real_array(name, value)
    return arr if arr.ndim else float(arr)


def unit_interval(name: str, value: Any) -> Any:
    """``value`` as ``real_or_array`` reads it, every value in [0, 1] (an interpolation's
    fraction); ``ValueError`` naming ``name``, in one line with the values' extremes."""
    tt = real_or_array(name, value)
    if np.any(np.asarray(tt) < 0.0) or np.any(np.asarray(tt) > 1.0):
        got = (f"values from {float(np.min(tt))!r} to {float(np.max(tt))!r}" if np.ndim(tt)
               else repr(tt))
        raise ValueError(f"{name} must lie in [0, 1], got {got}")
    return tt


def real_number(name: str, value: Any) -> float:
    """``value`` (a single int or float, numpy's included; not a bool) as a float; finite
    or not, the caller checks its range. ``TypeError`` naming ``name`` otherwise."""
    if type(value) is float:
        return value
    is_real = isinstance(value, numbers.Real) and not isinstance(value, _REFUSED_SCALARS)
    if is_real:
        try:
            return float(value)
        except OverflowError:  # an int too large for a float
            return math.inf if value > 0 else -math.inf
    raise TypeError(f"{name} must be a real number (int or float), got {describe(value)}")


def tolerance(name: str, value: Any, upper: float = math.inf) -> float:
    """A tolerance: a finite real number in ``[0, upper]``; ``TypeError`` for a non-number,
    ``ValueError`` naming the range otherwise."""
    v = real_number(name, value)
    if not (0.0 <= v <= upper and math.isfinite(v)):
        rule = f"in [0, {upper:g}]" if math.isfinite(upper) else "≥ 0"
        raise ValueError(f"{name} must be a finite tolerance {rule}, got {value!r}")
    return v


def batch_shape(name: str, value: Any) -> tuple[int, ...]:
    """A batch shape: a tuple (or list) of ints ≥ 0, or one int ≥ 0 (numpy's shorthand for
    ``(n,)``); ``TypeError`` / ``ValueError`` naming ``name`` otherwise."""
    items = (value,) if _is_int(value) else value
    if not isinstance(items, (tuple, list)):
        raise TypeError(f"{name} must be a tuple of ints ≥ 0, got {describe(value)}")
    for n in items:
        if not _is_int(n):
            raise TypeError(f"{name} must be a tuple of ints ≥ 0, got {describe(value)}")
        if n < 0:
            raise ValueError(f"{name} must be a tuple of ints ≥ 0, got {tuple(items)}")
    shape = tuple(int(n) for n in items)
    if len(shape) > 32 or math.prod(shape) > MAX_BATCH:  # (numpy's own limits: ndim ≤ 64)
        raise ValueError(f"{name} {shape} is too large a batch: at most 32 dimensions and "
                         f"{MAX_BATCH:.0e} elements")
    return shape


MAX_BATCH = 10**12  # elements of a batch made from a shape (16 TB of complex pairs)


def _is_int(value: Any) -> bool:
    """An int or a numpy integer, not a bool (nor a ``timedelta64``, a numpy integer too)."""
    return type(value) is int or (isinstance(value, (int, np.integer)) and not isinstance(
        value, (bool, np.bool_, np.timedelta64)))


def tail_shape(name: str, arr: np.ndarray, tail: tuple[int, ...]) -> None:
    """``ValueError`` naming ``name`` unless ``arr.shape`` ends in ``tail``."""
    if arr.ndim < len(tail) or arr.shape[arr.ndim - len(tail):] != tail:
        want = "(..., " + ", ".join(map(str, tail)) + ")"
        raise ValueError(f"{name} must have shape {want}, got {arr.shape}")


def broadcast_shapes(**shapes: tuple[int, ...]) -> tuple[int, ...]:
    """The broadcast of the named batch shapes; ``ValueError`` naming each otherwise, e.g.
    ``broadcast_shapes(self=(2,), other=(3,))``."""
    try:
        return np.broadcast_shapes(*shapes.values())
    except ValueError:
        named = ", ".join(f"{name} {shape}" for name, shape in shapes.items())
        raise ValueError(f"batch shapes do not broadcast together: {named}") from None


def check_unit(name: str, z: Any) -> None:
    """``ValueError`` naming ``name`` unless every unit complex in ``z`` (a rotation: a
    Python complex or an array) has ``||z| − 1| ≤ UNIT_TOLERANCE`` (NaN fails too)."""
    if type(z) is complex:
        error = abs(abs(z) - 1.0)
    else:
        error = float(np.max(np.abs(np.abs(z) - 1.0), initial=0.0))
    if not error <= UNIT_TOLERANCE:
        raise ValueError(f"{name} is off the unit circle: ||R| − 1| = {error:.1e} > "
                         f"{UNIT_TOLERANCE:.0e} (use .normalized())")


def check_rotation_block(name: str, R: np.ndarray, atol: float) -> float:
    """``ValueError`` naming ``name`` unless every ``(..., n, n)`` block of ``R`` (n = 2 or
    3) is a proper rotation within ``atol``: a reflection (``det < 0``) is named as one.
    Returns ``max |RᵀR − I|``."""
    n = R.shape[-1]
    if n == 2:
        det = R[..., 0, 0] * R[..., 1, 1] - R[..., 0, 1] * R[..., 1, 0]
    else:
        det = np.linalg.det(R) if R.size else np.ones(R.shape[:-2])
    if np.any(det < 0.0):
        worst = float(np.min(det))
        raise ValueError(f"{name} is a reflection, not a rotation: det = {worst:.3g} < 0")
    gram = np.swapaxes(R, -1, -2) @ R
    err = float(np.max(np.abs(gram - np.eye(n)), initial=0.0))
    if err > atol:
        raise ValueError(f"{name} is not orthonormal: |RᵀR − I| = {err:.1e} > {atol:.0e}")
    return err


def stacked(name: str, items: Any, axis: Any, kind: type[Any],
            build: Callable[[list[Any]], Any]) -> Any:
    """``build(items)`` for ``items``, a sequence of ``kind`` elements of one shape that
    ``np.stack`` can stack along ``axis``; ``TypeError`` / ``ValueError`` naming ``name``,
    the element and the shapes otherwise. ``build`` stacks the elements' parts with numpy,
    which refuses parts of different shapes: the shapes are compared one by one only then,
    for the message (a recording stacks 1000 single poses a flush)."""
    if (isinstance(items, (str, bytes)) or not hasattr(items, "__iter__")
            or (isinstance(items, kind) and items.shape == ())
            or (isinstance(items, np.ndarray) and items.ndim == 0)):
        what = (f"a single {kind.__name__}" if isinstance(items, kind) else
                "a 0-d array" if isinstance(items, np.ndarray) else type(items).__name__)
        raise TypeError(f"{name} must be a sequence of {kind.__name__}, got {what}")
    items = list(items)
    if not items:
        raise ValueError(f"{name} must not be empty (the empty batch is "
                         f"{kind.__name__}.identity(shape=(0,)))")
    if not _is_int(axis):
        raise TypeError(f"axis must be an int, got {describe(axis)}")
    if not all(type(item) is kind for item in items):
        for i, item in enumerate(items):
            if not isinstance(item, kind):
                raise TypeError(f"{name}[{i}] must be an {kind.__name__}, got "
                                f"{type(item).__name__}")
    shape = items[0].shape
    ndim = len(shape) + 1
    if not -ndim <= axis < ndim:
        _one_shape(name, items, shape)  # (items of two shapes: that is the mistake to name)
        raise ValueError(f"axis must be in [{-ndim}, {ndim - 1}] to stack {name} of shape "
                         f"{shape}, got {axis}")
    try:
        return build(items)
    except ValueError:
        _one_shape(name, items, shape)
        raise


def _one_shape(name: str, items: list[Any], shape: tuple[int, ...]) -> None:
    """``ValueError`` naming the first of ``items`` whose shape is not ``shape``."""
    for i, item in enumerate(items):
        if item.shape != shape:
            raise ValueError(f"{name} must have one shape: {name}[0] has shape {shape}, "
                             f"{name}[{i}] has {item.shape}")
