"""Shared helpers for the planar groups: input checks and scalar-or-array math.

The planar groups keep their parameters as complex numbers: a rotation by θ is
``cos θ + i sin θ`` and a translation ``(x, y)`` is ``x + i y``. A single element holds
Python ``complex`` values (fast: no numpy call per operation); a batch holds read-only
``complex128`` arrays of one common shape. The formulas of the groups are written once
and work on both, because ``*``, ``+``, ``.conjugate()``, ``.real`` and ``.imag`` mean the
same for a Python complex and for a numpy array. Only transcendental functions need a
dispatch, done here.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

PI = math.pi
Scalar = complex | np.ndarray  # a single element's part, or a batch of them
FloatOrArray = Any  # a float for a single element, a float64 array of its shape for a batch


def as_float_array(name: str, value: Any) -> np.ndarray:
    """``value`` as a finite float64 array; ``ValueError`` naming ``name`` otherwise."""
    if value is None:
        raise ValueError(f"{name} must be numeric, got None")
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{name} must be numeric, got {type(value).__name__}: {err}") from None
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))
        where = f" at index {tuple(int(i) for i in bad[0])}" if arr.ndim else ""
        raise ValueError(
            f"{name} must be finite; found {len(bad)} non-finite value(s){where}"
        )
    return arr


def float_or_array(name: str, value: Any) -> Any:
    """A finite Python float (fast path for scalars) or a finite float64 array."""
    if type(value) is float or type(value) is int:
        v = float(value)
        if not math.isfinite(v):
            raise ValueError(f"{name} must be finite, got {v}")
        return v
    arr = as_float_array(name, value)
    return arr if arr.ndim else float(arr)


def freeze(z: Any) -> Scalar:
    """Normalise a group part: 0-d results become Python complex, arrays become read-only."""
    if type(z) is complex:
        return z
    if isinstance(z, np.ndarray):
        if z.ndim == 0:
            return complex(z)
        if z.dtype != np.complex128:
            z = z.astype(np.complex128)
        z.flags.writeable = False
        return z
    return complex(z)


def shape_of(z: Scalar) -> tuple[int, ...]:
    return z.shape if isinstance(z, np.ndarray) else ()


def unit_from_angle(theta: Any) -> Scalar:
    """``cos θ + i sin θ`` for a float or an array of angles [rad]."""
    if isinstance(theta, np.ndarray):
        return np.cos(theta) + 1j * np.sin(theta)
    return complex(math.cos(theta), math.sin(theta))


def angle_of(z: Scalar) -> Any:
    """Angle of a unit complex in (-π, π] [rad] (atan2, exact at ±π)."""
    if isinstance(z, np.ndarray):
        theta = np.arctan2(z.imag, z.real)
        theta[theta == -PI] = PI
        return theta
    theta = math.atan2(z.imag, z.real)
    return PI if theta == -PI else theta


def half_angle_terms(theta: Any) -> tuple[Scalar, Any]:
    """``(e^{iθ/2}, sinc(θ/2))`` with ``sinc(a) = sin(a)/a`` and ``sinc(0) = 1``.

    These are the two factors of the SE(2) left Jacobian ``V(θ) v = v · sinc(θ/2) e^{iθ/2}``
    written with half angles: no cancellation anywhere, no dropped Taylor terms.
    """
    if isinstance(theta, np.ndarray):
        a = 0.5 * theta
        sin_a = np.sin(a)
        half = np.cos(a) + 1j * sin_a
        sinc = np.divide(sin_a, a, out=np.ones_like(a), where=a != 0.0)
        return half, sinc
    h = 0.5 * theta
    sin_h = math.sin(h)
    return complex(math.cos(h), sin_h), (sin_h / h if h != 0.0 else 1.0)


def points_to_complex(name: str, points: Any) -> np.ndarray:
    """Points ``(..., 2)`` [m] as complex ``x + iy`` of shape ``(...)``."""
    p = np.asarray(points, dtype=np.float64)
    if p.ndim == 0 or p.shape[-1] != 2:
        raise ValueError(f"{name} must have shape (..., 2), got {p.shape}")
    return np.ascontiguousarray(p).view(np.complex128)[..., 0]


def complex_to_points(z: Any) -> np.ndarray:
    """Complex ``x + iy`` back to float64 points ``(..., 2)``."""
    z = np.asarray(z, dtype=np.complex128)
    if z.ndim == 0:
        return np.array([z.real, z.imag])
    return np.ascontiguousarray(z)[..., None].view(np.float64)


def check_shape(name: str, arr: np.ndarray, tail: tuple[int, ...]) -> None:
    if arr.shape[arr.ndim - len(tail):] != tail or arr.ndim < len(tail):
        want = "(..., " + ", ".join(map(str, tail)) + ")"
        raise ValueError(f"{name} must have shape {want}, got {arr.shape}")


def check_tolerance(atol: Any) -> float:
    """``atol`` as a finite float ≥ 0; ``ValueError`` naming it otherwise."""
    if not (isinstance(atol, (int, float)) and not isinstance(atol, bool)
            and math.isfinite(atol) and atol >= 0):
        raise ValueError(f"atol must be a finite tolerance ≥ 0, got {atol!r}")
    return float(atol)


def check_rotation_block(name: str, R: np.ndarray, atol: float) -> None:
    """Raise unless every 2×2 block of ``R`` (..., 2, 2) is a proper rotation within ``atol``."""
    det = R[..., 0, 0] * R[..., 1, 1] - R[..., 0, 1] * R[..., 1, 0]
    if np.any(det < 0.0):
        worst = float(np.min(det))
        raise ValueError(
            f"{name} is a reflection, not a rotation: det = {worst:.3g} < 0"
        )
    gram = np.swapaxes(R, -1, -2) @ R
    err = float(np.max(np.abs(gram - np.eye(2)), initial=0.0))
    if err > atol:
        raise ValueError(
            f"{name} is not orthonormal: |RᵀR − I| = {err:.1e} > {atol:.0e}"
        )


def unit_from_matrix(R: np.ndarray) -> Scalar:
    """The nearest unit complex to the rotation block ``R`` (..., 2, 2)."""
    c = 0.5 * (R[..., 0, 0] + R[..., 1, 1])
    s = 0.5 * (R[..., 1, 0] - R[..., 0, 1])
    z = c + 1j * s
    return z / np.abs(z)


def allclose(a: Scalar, b: Scalar, atol: float) -> bool:
    return bool(np.all(np.abs(np.asarray(a) - np.asarray(b)) <= atol))
