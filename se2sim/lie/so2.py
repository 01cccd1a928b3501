"""SO(2): planar rotations, batched, stored as unit complex numbers ``cos θ + i sin θ``."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from se2sim.lie import _common as c
from se2sim.lie import checks as v
from se2sim.lie._common import FloatOrArray
from se2sim.lie.checks import FROM_MATRIX_ATOL_MAX

__all__ = ["SO2", "require_so2"]


class SO2:
    """A planar rotation, or a batch of them with a numpy-style ``shape``.

    ``R_a_b`` rotates coordinates in frame b into frame a: ``p_a = R_a_b @ p_b``.
    Immutable; every operation returns a new object and broadcasts like numpy.
    The tangent (Lie algebra) coordinate is the angle ``ω`` [rad].

    ``==`` compares the stored values exactly (``allclose`` takes a tolerance): a ``bool``
    for two single rotations, which hash by value; elementwise, a bool array of the
    broadcast shape, where either side is a batch (unhashable, as a numpy array is).
    """

    __array_ufunc__ = None  # numpy defers to our operators: ``array @ R`` is __rmatmul__
    __slots__ = ("_z",)
    _z: c.Scalar

    def __init__(self, params: ArrayLike) -> None:
        """From parameters ``(..., 2)`` = ``(cos θ, sin θ)``; their norm must be 1 within 1e-9."""
        p = v.real_array("params", params)
        v.tail_shape("params", p, (2,))
        z = c.freeze(p[..., 0] + 1j * p[..., 1])
        v.check_unit("params", z)
        self._z = z

    @classmethod
    def _make(cls, z: Any) -> SO2:
        out = object.__new__(cls)
        out._z = c.freeze(z)
        return out

    # -- constructors ---------------------------------------------------------------------
    @classmethod
    def identity(cls, shape: tuple[int, ...] = ()) -> SO2:
        """The identity rotation; ``shape`` (a tuple of ints ≥ 0) makes a batch of them."""
        if type(shape) is tuple and not shape:
            return cls._make(1.0 + 0j)
        shape = v.batch_shape("shape", shape)
        return cls._make(np.ones(shape, dtype=np.complex128))

    @classmethod
    def from_angle(cls, theta: ArrayLike) -> SO2:
        """Rotation by ``theta`` [rad] (float or array; an array makes a batch)."""
        return cls._make(c.unit_from_angle(v.real_or_array("theta", theta)))

    @classmethod
    def from_matrix(cls, R: ArrayLike, atol: float = 1e-9) -> SO2:
        """From rotation matrices ``(..., 2, 2)``; checks shape, det = +1 and orthonormality.

        The input is projected to the nearest rotation (errors up to ``atol`` are accepted,
        ``atol`` in [0, ``FROM_MATRIX_ATOL_MAX``]).
        """
        atol = v.tolerance("atol", atol, FROM_MATRIX_ATOL_MAX)
        M = v.real_array("R", R)
        v.tail_shape("R", M, (2, 2))
        v.check_rotation_block("R", M, atol)
        return cls._make(c.unit_from_matrix(M))

    @classmethod
    def exp(cls, omega: ArrayLike) -> SO2:
        """Exponential map: the rotation by angle ``omega`` [rad]."""
        return cls._make(c.unit_from_angle(v.real_or_array("omega", omega)))

    @classmethod
    def stack(cls, rotations: Sequence[SO2], axis: int = 0) -> SO2:
        """Stack rotations of one shape into a batch along a new ``axis``; ``rotations``: a
        non-empty sequence of ``SO2``."""
        return v.stacked("rotations", rotations, axis, SO2, lambda items: cls._make(
            c.stack_parts([r._z for r in items], axis)))

    # -- accessors ------------------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, ...]:
        """Batch shape, like a numpy array's (``()`` for a single rotation)."""
        return c.shape_of(self._z)

    @property
    def angle(self) -> FloatOrArray:
        """Rotation angle in (-π, π] [rad]: a float, or an array of ``shape``."""
        return c.angle_of(self._z)

    @property
    def params(self) -> np.ndarray:
        """``(..., 2)`` float64 array ``(cos θ, sin θ)``."""
        return c.complex_to_points(self._z)

    def as_matrix(self) -> np.ndarray:
        """Rotation matrices ``(..., 2, 2)``."""
        z = np.asarray(self._z)
        cos, sin = z.real, z.imag
        return np.stack([np.stack([cos, -sin], -1), np.stack([sin, cos], -1)], -2)

    # -- group operations -----------------------------------------------------------------
    def __matmul__(self, other: Any) -> Any:
        """``R1 @ R2`` composes; ``R @ p`` rotates points ``p`` of shape ``(..., 2)``."""
        if isinstance(other, SO2):
            try:
                return SO2._make(self._z * other._z)
            except ValueError:
                v.broadcast_shapes(left=self.shape, right=other.shape)  # names the shapes
                raise
        if type(other) is np.ndarray and other.dtype == np.float64:
            p = other
        else:
            from se2sim.lie.se2 import SE2  # (se2 imports this module: no cycle at load)

            if isinstance(other, SE2):
                raise TypeError("SO2 @ SE2 is not defined: compose the pure rotation "
                                "SE2.from_rotation_translation(R, (0, 0)) @ T instead")
            p = v.real_array("points", other)
        v.tail_shape("points", p, (2,))
        if not np.isfinite(p).all():
            v.real_array("points", p)  # raises, naming the first non-finite value
        z = np.ascontiguousarray(p).view(np.complex128)[..., 0]
        try:
            return c.complex_to_points(self._z * z)
        except ValueError:
            v.broadcast_shapes(rotation=self.shape, points=z.shape)  # names the shapes
            raise

    def __rmatmul__(self, other: Any) -> Any:
        """``x @ SO2`` for an ``x`` that is not a group element: a ``TypeError`` that says
        which way round (points go on the right: ``R @ points``)."""
        raise TypeError(f"{type(other).__name__} @ SO2 is not defined: points go on the right, "
                        "R @ points with points (..., 2)")

    def inverse(self) -> SO2:
        """``R⁻¹ = Rᵀ`` (as ``conj(z) / |z|²``, exact also for a slightly drifted ``z``)."""
        z = self._z
        return SO2._make(z.conjugate() / (z.real * z.real + z.imag * z.imag))

    def log(self) -> FloatOrArray:
        """Logarithm: the angle ω in (-π, π] [rad]."""
        return self.angle

    def normalized(self) -> SO2:
        """Projected back onto the unit circle (removes accumulated rounding drift)."""
        return SO2._make(self._z / abs(self._z) if not isinstance(self._z, np.ndarray)
                         else self._z / np.abs(self._z))

    def allclose(self, other: SO2, atol: float = 1e-9) -> bool:
        """Whether every element is within ``atol`` (finite, ≥ 0) of ``other`` (broadcast),
        as unit complex numbers."""
        require_so2("other", other)
        atol = v.tolerance("atol", atol)
        if other.shape and other.shape != self.shape:
            v.broadcast_shapes(rotation=self.shape, other=other.shape)
        return bool(np.all(np.abs(np.asarray(self._z) - np.asarray(other._z)) <= atol))

    # -- value semantics ------------------------------------------------------------------
    def __eq__(self, other: object) -> Any:
        """Exact equality of the stored values: a ``bool`` for two single rotations, else
        a bool array of the broadcast shape (see the class docstring)."""
        if not isinstance(other, SO2):
            return NotImplemented
        z1, z2 = self._z, other._z
        if type(z1) is complex and type(z2) is complex:
            return z1 == z2
        if other.shape and other.shape != self.shape:
            v.broadcast_shapes(rotation=self.shape, other=other.shape)
        return np.equal(z1, z2)

    __ne__ = c.not_equal  # (not ==, elementwise for batches)

    def __hash__(self) -> int:
        """By value, for a single rotation; a batch is unhashable (``TypeError``)."""
        if type(self._z) is not complex:
            raise TypeError(f"a batch of SO2 (shape {self.shape}) is unhashable, as a numpy "
                            "array is; hash single rotations")
        return hash(self._z)

    # -- batch protocol -------------------------------------------------------------------
    def __len__(self) -> int:
        if not isinstance(self._z, np.ndarray):
            raise TypeError("len() of a single SO2 (shape ())")
        return len(self._z)

    def __getitem__(self, index: Any) -> SO2:
        if not isinstance(self._z, np.ndarray):
            raise TypeError("a single SO2 (shape ()) cannot be indexed")
        return SO2._make(self._z[index])

    def __iter__(self) -> Iterator[SO2]:
        for i in range(len(self)):
            yield self[i]

    def __repr__(self) -> str:
        if not isinstance(self._z, np.ndarray):
            return f"SO2(angle={self.angle!r})"
        with np.printoptions(precision=6, threshold=8, edgeitems=2):
            return f"SO2(shape={self.shape}, angle={np.array2string(self.angle)})"


def require_so2(name: str, value: Any) -> SO2:
    """``value`` if it is an ``SO2``; ``TypeError`` naming ``name`` otherwise."""
    if not isinstance(value, SO2):
        raise TypeError(f"{name} must be an SO2, got {type(value).__name__}")
    return value
