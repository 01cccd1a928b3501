"""SO(2): planar rotations, batched, stored as unit complex numbers ``cos θ + i sin θ``."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from se2sim.lie import _common as c
from se2sim.lie._common import FloatOrArray


class SO2:
    """A planar rotation, or a batch of them with a numpy-style ``shape``.

    ``R_a_b`` rotates coordinates in frame b into frame a: ``p_a = R_a_b @ p_b``.
    Immutable; every operation returns a new object and broadcasts like numpy.
    The tangent (Lie algebra) coordinate is the angle ``ω`` [rad].
    """

    __slots__ = ("_z",)
    _z: c.Scalar

    def __init__(self, params: ArrayLike) -> None:
        """From parameters ``(..., 2)`` = ``(cos θ, sin θ)``; their norm must be 1 within 1e-9."""
        p = c.as_float_array("params", params)
        c.check_shape("params", p, (2,))
        z = c.freeze(p[..., 0] + 1j * p[..., 1])
        c.check_unit("params", z)
        self._z = z

    @classmethod
    def _make(cls, z: Any) -> SO2:
        out = object.__new__(cls)
        out._z = c.freeze(z)
        return out

    # -- constructors ---------------------------------------------------------------------
    @classmethod
    def identity(cls, shape: tuple[int, ...] = ()) -> SO2:
        """The identity rotation; ``shape`` makes a batch of them."""
        if shape == ():
            return cls._make(1.0 + 0j)
        return cls._make(np.ones(shape, dtype=np.complex128))

    @classmethod
    def from_angle(cls, theta: ArrayLike) -> SO2:
        """Rotation by ``theta`` [rad] (float or array; an array makes a batch)."""
        return cls._make(c.unit_from_angle(c.float_or_array("theta", theta)))

    @classmethod
    def from_matrix(cls, R: ArrayLike, atol: float = 1e-9) -> SO2:
        """From rotation matrices ``(..., 2, 2)``; checks shape, det = +1 and orthonormality.

        The input is projected to the nearest rotation (errors up to ``atol`` are accepted).
        """
        atol = c.check_tolerance(atol)
        M = c.as_float_array("R", R)
        c.check_shape("R", M, (2, 2))
        c.check_rotation_block("R", M, atol)
        return cls._make(c.unit_from_matrix(M))

    @classmethod
    def exp(cls, omega: ArrayLike) -> SO2:
        """Exponential map: the rotation by angle ``omega`` [rad]."""
        return cls.from_angle(omega)

    @classmethod
    def stack(cls, rotations: Sequence[SO2], axis: int = 0) -> SO2:
        """Stack rotations of one shape into a batch along a new ``axis``."""
        if len(rotations) == 0:
            raise ValueError("rotations must not be empty")
        return cls._make(np.stack([np.asarray(r._z) for r in rotations], axis=axis))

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
            return SO2._make(self._z * other._z)
        z = c.points_to_complex("points", other)
        return c.complex_to_points(self._z * z)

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
        """Whether every element is within ``atol`` of ``other`` (as unit complex numbers)."""
        return c.allclose(self._z, other._z, atol)

    # -- value semantics ------------------------------------------------------------------
    def __eq__(self, other: object) -> bool:
        """Exact equality: the same shape and bit-equal rotations (``allclose`` for a
        tolerance). A batch compares as a whole (one bool)."""
        if not isinstance(other, SO2):
            return NotImplemented
        return c.parts_equal(self._z, other._z)

    def __hash__(self) -> int:
        return hash(c.parts_key(self._z))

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
