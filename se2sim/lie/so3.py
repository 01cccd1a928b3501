"""SO(3): rotations in space, batched, stored as unit quaternions (two complex numbers).

``R_a_b`` rotates coordinates in frame b into frame a: ``p_a = R_a_b @ p_b``. The tangent
(Lie algebra) coordinate is the rotation vector ``ω = θ k`` [rad] (exponential
coordinates). Quaternions are scalar first, ``(w, x, y, z)``, returned with ``w ≥ 0``.

Storage, chosen by measurement (``benchmarks/bench_se3.py``; 2 shared cores, numpy 2.4,
CPython 3.11): the quaternion ``w + x i + y j + z k`` as the complex pair ``a = w + i x``,
``b = y + i z`` (formulas in ``_quat``). A single rotation holds two Python ``complex`` (no
numpy call: compose 0.64 µs against spatialmath's 12 µs, median of ``bench_se3.py --quick``
on a busy machine), a batch two read-only ``complex128`` arrays, and one set of formulas
serves both, as SE2's complex numbers do. Against the alternatives, per element of a batch
of 10⁵: a quaternion product is 4 complex products (≈ 2.4 ns each, SIMD) where four float
arrays take 16 products and 12 sums (≈ 1 ns each), and 3×3 matrices take 27 products and 18
sums and twice the memory; for one element, four Python floats take 28 arithmetic steps
against 8 with complex numbers. Matrices are made on demand (``as_matrix``). A single
rotation's ``log`` is compiled (``_native.log_into``: 0.2 µs against 0.46 µs for the same
formulas in Python, the same bits; the Python formulas run where it is not built).

Validation at the boundary: ``from_quaternion`` refuses ``||q| − 1| > UNIT_TOLERANCE``
(1e-9) instead of normalising silently; ``from_matrix`` refuses reflections,
non-orthonormal, non-finite and mis-shaped input, each by name.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from se2sim.lie import _quat as q
from se2sim.lie import _rot3
from se2sim.lie import checks as v
from se2sim.lie._common import (
    FloatOrArray,
    compiled_or_python,
    freeze,
    native_module,
    not_equal,
    shape_of,
    stack_parts,
)
from se2sim.lie.checks import FROM_MATRIX_ATOL_MAX, UNIT_TOLERANCE

__all__ = ["SO3", "check_unit_quaternion", "quat_parts", "require_so3"]

_sqrt, _atan2, _copysign = math.sqrt, math.atan2, math.copysign
_empty = np.empty
# A fresh 3-vector from three floats as np.empty(3) filled by pack_into (native float64, as
# np.empty's): ≈ 195 ns, against 215 for three item assignments and 250 for
# np.array((x, y, z)) (python 3.11, numpy 2.4). Any: numpy's stubs do not declare the buffer
# protocol that pack_into writes through.
_pack3: Any = struct.Struct("3d").pack_into

# from_matrix: matrices off orthonormal by more than this are projected onto SO(3) by SVD
# first (below it, Shepperd's quaternion is already the nearest rotation to rounding).
PROJECT_ABOVE = 1e-14


class SO3:
    """A 3D rotation, or a batch of them with a numpy-style ``shape``.

    Immutable; operations return new objects and broadcast like numpy. ``==`` compares
    the rotations exactly (``q`` and ``−q`` are the same rotation): a ``bool`` for two
    single rotations, which hash by value, else a bool array of the broadcast shape (a
    batch is unhashable). ``allclose`` takes a tolerance.
    """

    __array_ufunc__ = None  # numpy defers to our operators: ``array @ R`` is __rmatmul__
    __slots__ = ("_a", "_b")
    _a: Any  # w + i x
    _b: Any  # y + i z

    def __init__(self, params: ArrayLike) -> None:
        """From quaternions ``(..., 4)`` = ``(w, x, y, z)``, of norm 1 within 1e-9."""
        a, b = quat_parts("params", params)
        self._a, self._b = a, b

    @classmethod
    def _make(cls, a: Any, b: Any) -> SO3:
        """Trusted constructor: ``(a, b)`` a unit quaternion, equal shapes."""
        out = object.__new__(cls)
        out._a = freeze(a)
        out._b = freeze(b)
        return out

    # -- constructors ---------------------------------------------------------------------
    @classmethod
    def identity(cls, shape: tuple[int, ...] = ()) -> SO3:
        """The identity rotation; ``shape`` (a tuple of ints ≥ 0) makes a batch of them."""
        if type(shape) is tuple and not shape:
            return cls._make(1.0 + 0j, 0j)
        shape = v.batch_shape("shape", shape)
        return cls._make(np.ones(shape, np.complex128), np.zeros(shape, np.complex128))

    @classmethod
    def from_quaternion(cls, quaternion: ArrayLike) -> SO3:
        """From unit quaternions ``(..., 4)`` ``(w, x, y, z)``; ``ValueError`` if
        ``||q| − 1| > 1e-9`` (``UNIT_TOLERANCE``): normalise it yourself if you mean to."""
        return cls._make(*quat_parts("quaternion", quaternion))

    @classmethod
    def from_matrix(cls, R: ArrayLike, atol: float = 1e-9) -> SO3:
        """From rotation matrices ``(..., 3, 3)``.

        Checks the shape, finiteness, ``det R > 0`` (a reflection is named as one) and
        ``|RᵀR − I| ≤ atol``, ``atol`` in [0, ``FROM_MATRIX_ATOL_MAX``]. A matrix off by more
        than 1e-14 is projected onto the nearest rotation (SVD); the quaternion is then
        read by Shepperd's method (stable at θ = π about any axis)."""
        atol = v.tolerance("atol", atol, FROM_MATRIX_ATOL_MAX)
        M = v.real_array("R", R)
        v.tail_shape("R", M, (3, 3))
        return cls._make(*_parts_from_matrix("R", M, atol))

    @classmethod
    def exp(cls, omega: ArrayLike) -> SO3:
        """Exponential map of rotation vectors ``omega`` ``(..., 3)`` [rad]."""
        if type(omega) is tuple and len(omega) == 3 and all(type(x) is float for x in omega):
            wx, wy, wz = omega
        else:
            arr = omega if type(omega) is np.ndarray and omega.dtype == np.float64 else \
                v.real_array("omega", omega)
            if arr.shape != (3,):
                v.tail_shape("omega", arr, (3,))
                return cls._make(*q.exp_batch(arr, "omega"))  # (it checks finiteness)
            wx, wy, wz = arr.tolist()
        if not (math.isfinite(wx) and math.isfinite(wy) and math.isfinite(wz)):
            raise ValueError(f"omega must be finite, got {omega!r}")
        a, b = q.exp_single(wx, wy, wz)
        out = object.__new__(cls)
        out._a, out._b = a, b
        return out

    @classmethod
    def rot_x(cls, angle: ArrayLike) -> SO3:
        """Rotation by ``angle`` [rad] about x (the lecture's R_x)."""
        c, s = _half_cos_sin(v.real_or_array("angle", angle))
        return cls._make(c + 1j * s, 0.0 * s + 0j)

    @classmethod
    def rot_y(cls, angle: ArrayLike) -> SO3:
        """Rotation by ``angle`` [rad] about y (the lecture's R_y)."""
        c, s = _half_cos_sin(v.real_or_array("angle", angle))
        return cls._make(c + 0j, s + 0j)

    @classmethod
    def rot_z(cls, angle: ArrayLike) -> SO3:
        """Rotation by ``angle`` [rad] about z (the lecture's R_z)."""
        c, s = _half_cos_sin(v.real_or_array("angle", angle))
        return cls._make(c + 0j, 1j * s)

    @classmethod
    def from_axis_angle(cls, axis: ArrayLike, angle: ArrayLike) -> SO3:
        """Rotation by ``angle`` [rad] about ``axis`` ``(..., 3)`` (any non-zero length: it is
        a direction), broadcast together."""
        k = v.real_array("axis", axis)
        v.tail_shape("axis", k, (3,))
        th = v.real_array("angle", angle)
        v.broadcast_shapes(axis=k.shape[:-1], angle=th.shape)
        norm = np.linalg.norm(k, axis=-1)
        if np.any(norm == 0.0):
            raise ValueError("axis must be a non-zero direction, got a zero vector")
        k = k / norm[..., None]
        c, s = np.cos(0.5 * th), np.sin(0.5 * th)
        return cls._make(c + 1j * (s * k[..., 0]), s * k[..., 1] + 1j * (s * k[..., 2]))

    @classmethod
    def from_euler_zyz(cls, phi: ArrayLike, theta: ArrayLike, psi: ArrayLike) -> SO3:
        """``Rz(phi) Ry(theta) Rz(psi)`` [rad], broadcast together."""
        angles = _angles(phi=phi, theta=theta, psi=psi)
        return cls.rot_z(angles[0]) @ cls.rot_y(angles[1]) @ cls.rot_z(angles[2])

    @classmethod
    def from_rpy(cls, roll: ArrayLike, pitch: ArrayLike, yaw: ArrayLike) -> SO3:
        """``Rz(yaw) Ry(pitch) Rx(roll)`` [rad] (roll about x first, in the fixed frame)."""
        roll, pitch, yaw = _angles(roll=roll, pitch=pitch, yaw=yaw)
        return cls.rot_z(yaw) @ cls.rot_y(pitch) @ cls.rot_x(roll)

    @classmethod
    def from_6d(cls, r6: ArrayLike) -> SO3:
        """From ``(..., 6)`` = the first two columns of R (any two non-parallel vectors:
        orthonormalised by Gram–Schmidt; zero or parallel columns are a ``ValueError``)."""
        R = _rot3.matrix_from_6d("r6", r6)
        return cls._make(*_complex_pair(q.quat_from_matrix(R)))

    @classmethod
    def stack(cls, rotations: Sequence[SO3], axis: int = 0) -> SO3:
        """Stack rotations of one shape into a batch along a new ``axis``; ``rotations``: a
        non-empty sequence of ``SO3``."""
        return v.stacked("rotations", rotations, axis, SO3, lambda items: cls._make(
            stack_parts([R._a for R in items], axis), stack_parts([R._b for R in items], axis)))

    @staticmethod
    def interpolate(R0: SO3, R1: SO3, t: ArrayLike) -> SO3:
        """Geodesic ``R0 @ Exp(t · Log(R0⁻¹ R1))`` for ``t`` in [0, 1] (array ``t`` batches)."""
        require_so3("R0", R0)
        require_so3("R1", R1)
        tt = v.unit_interval("t", t)
        v.broadcast_shapes(R0=R0.shape, R1=R1.shape, t=np.shape(tt))
        return R0 @ SO3.exp(R1.rminus(R0) * np.asarray(tt)[..., None])

    # -- accessors and representations ------------------------------------------------------
    @property
    def shape(self) -> tuple[int, ...]:
        """Batch shape, like a numpy array's (``()`` for a single rotation)."""
        return shape_of(self._a)

    @property
    def params(self) -> np.ndarray:
        """The stored quaternions ``(..., 4)`` ``(w, x, y, z)`` (either sign; see
        ``as_quaternion`` for ``w ≥ 0``)."""
        return _params(self._a, self._b)

    def as_quaternion(self) -> np.ndarray:
        """Unit quaternions ``(..., 4)`` ``(w, x, y, z)`` with ``w ≥ 0``; at ``w = 0`` (θ = π)
        the first non-zero of ``x, y, z`` is positive."""
        return canonical(self.params)

    def as_matrix(self) -> np.ndarray:
        """Rotation matrices ``(..., 3, 3)``."""
        return q.matrix_from_quat(self._a, self._b)

    def as_axis_angle(self) -> tuple[np.ndarray, FloatOrArray]:
        """``(axis, angle)``: unit axes ``(..., 3)`` and angles in [0, π] [rad]; the axis is
        ``(0, 0, 1)`` at angle 0, and at π it follows ``as_quaternion``'s sign rule."""
        qc = self.as_quaternion()
        u = qc[..., 1:]
        s = np.linalg.norm(u, axis=-1)
        angle = 2.0 * np.arctan2(s, qc[..., 0])
        axis = np.divide(u, s[..., None], out=np.broadcast_to((0.0, 0.0, 1.0), u.shape).copy(),
                         where=s[..., None] != 0.0)
        return axis, (float(angle) if angle.ndim == 0 else angle)

    def as_euler_zyz(self) -> tuple[FloatOrArray, FloatOrArray, FloatOrArray]:
        """``(phi, theta, psi)`` [rad] with ``R = Rz(φ) Ry(θ) Rz(ψ)``: θ in [0, π], φ and ψ in
        (−π, π]; at θ = 0 or π (``|sin θ| ≤ 1.8e-15``) ψ = 0 and φ carries the turn."""
        return _floats(_rot3.euler_zyz_from_matrix(self.as_matrix()))

    def as_rpy(self) -> tuple[FloatOrArray, FloatOrArray, FloatOrArray]:
        """``(roll, pitch, yaw)`` [rad] with ``R = Rz(yaw) Ry(pitch) Rx(roll)``: pitch in
        [−π/2, π/2], roll and yaw in (−π, π]; at pitch = ±π/2 (``|cos pitch| ≤ 1.8e-15``)
        yaw = 0 and roll carries the turn."""
        return _floats(_rot3.rpy_from_matrix(self.as_matrix()))

    def as_6d(self) -> np.ndarray:
        """``(..., 6)``: the first column of R, then the second."""
        R = self.as_matrix()
        return np.concatenate([R[..., :, 0], R[..., :, 1]], axis=-1)

    # -- group operations -----------------------------------------------------------------
    def __matmul__(self, other: Any) -> Any:
        """``R1 @ R2`` composes; ``R @ p`` rotates points ``p`` ``(..., 3)``."""
        if type(other) is SO3:
            a1, b1, a2, b2 = self._a, self._b, other._a, other._b
            if type(a1) is complex and type(a2) is complex:
                out = object.__new__(SO3)  # single rotations: skip _make
                out._a = a1 * a2 - b1 * b2.conjugate()
                out._b = a1 * b2 + b1 * a2.conjugate()
                return out
            try:
                return SO3._make(*q.qmul(a1, b1, a2, b2))
            except ValueError:
                v.broadcast_shapes(left=self.shape, right=other.shape)  # names the shapes
                raise
        if isinstance(other, SO3):
            return SO3._make(*q.qmul(self._a, self._b, other._a, other._b))
        from se2sim.lie.se3 import SE3  # (se3 imports this module: no cycle at load)

        if isinstance(other, SE3):
            raise TypeError("SO3 @ SE3 is not defined: compose the pure rotation "
                            "SE3.from_rotation_translation(R, (0, 0, 0)) @ T instead")
        return rotate_points(self._a, self._b, other, "rotation", self.shape)

    def __rmatmul__(self, other: Any) -> Any:
        """``x @ SO3`` for a non-group ``x``: a ``TypeError`` (points go on the right)."""
        raise TypeError(f"{type(other).__name__} @ SO3 is not defined: points go on the right, "
                        "R @ points with points (..., 3)")

    def inverse(self) -> SO3:
        """``R⁻¹ = Rᵀ``: the conjugate quaternion divided by ``|q|²`` (so that rounding drift
        of ``|q|`` cancels in ``R @ R⁻¹``)."""
        a, b = self._a, self._b
        n = q.abs2(a) + q.abs2(b)
        return SO3._make(a.conjugate() / n, -b / n)

    def log(self) -> np.ndarray:
        """Logarithm: rotation vectors ``(..., 3)`` [rad], ``|ω|`` in [0, π] (``_quat``; a
        single rotation's in C where it is built, ``_log_single_into``'s bits)."""
        a = self._a
        if type(a) is complex:
            out = _empty(3)
            if not _log_into(a, self._b, out):  # (compiled; False: not finite, Python's)
                _log_single_into(a, self._b, out)
            return out
        return q.log_batch(a, self._b)

    def adjoint(self) -> np.ndarray:
        """Adjoint ``(..., 3, 3)``: ``Ad(R) ω = Log(R Exp(ω) R⁻¹)``, which is R itself."""
        return self.as_matrix()

    def rplus(self, omega: ArrayLike) -> SO3:
        """Body-frame increment ``R ⊕ ω = R @ Exp(ω)``."""
        return self @ SO3.exp(omega)

    def lplus(self, omega: ArrayLike) -> SO3:
        """World-frame increment ``ω ⊕ R = Exp(ω) @ R``."""
        return SO3.exp(omega) @ self

    def rminus(self, other: SO3) -> np.ndarray:
        """Body-frame difference ``Log(U⁻¹ R)``: ``U.rplus(R.rminus(U))`` is R to rounding."""
        _same_batch(self, require_so3("other", other))
        return (other.inverse() @ self).log()

    def lminus(self, other: SO3) -> np.ndarray:
        """World-frame difference ``Log(R U⁻¹)``: ``U.lplus(R.lminus(U))`` is R to rounding."""
        _same_batch(self, require_so3("other", other))
        return (self @ other.inverse()).log()

    def normalized(self) -> SO3:
        """Projected back onto the unit sphere (removes accumulated rounding drift)."""
        a, b = self._a, self._b
        n = np.sqrt(q.abs2(a) + q.abs2(b))
        return SO3._make(a / n, b / n)

    def allclose(self, other: SO3, atol: float = 1e-9) -> bool:
        """Whether every rotation is within ``atol`` (finite, ≥ 0) of ``other`` (broadcast),
        as quaternions: ``min(|q1 − q2|, |q1 + q2|) ≤ atol`` (about half the angle [rad])."""
        _same_batch(self, require_so3("other", other))
        atol = v.tolerance("atol", atol)
        return bool(np.all(quat_distance(self._a, self._b, other._a, other._b) <= atol))

    # -- value semantics ------------------------------------------------------------------
    def __eq__(self, other: object) -> Any:
        """Exact equality of the rotations (``q == q'`` or ``q == −q'``): a ``bool`` for two
        single rotations, else a bool array of the broadcast shape."""
        if not isinstance(other, SO3):
            return NotImplemented
        if type(self._a) is complex and type(other._a) is complex:
            return bool(_quat_equal(self._a, self._b, other._a, other._b))
        _same_batch(self, other)
        return _quat_equal(self._a, self._b, other._a, other._b)

    __ne__ = not_equal  # (not ==, elementwise for batches)

    def __hash__(self) -> int:
        """By value (of the quaternion with ``as_quaternion``'s sign), for a single rotation;
        a batch is unhashable (``TypeError``)."""
        if type(self._a) is not complex:
            raise TypeError(f"a batch of SO3 (shape {self.shape}) is unhashable, as a numpy "
                            "array is; hash single rotations")
        return hash(tuple(canonical(self.params).tolist()))

    # -- batch protocol -------------------------------------------------------------------
    def __len__(self) -> int:
        if type(self._a) is complex:
            raise TypeError("len() of a single SO3 (shape ())")
        return len(self._a)

    def __getitem__(self, index: Any) -> SO3:
        if type(self._a) is complex:
            raise TypeError("a single SO3 (shape ()) cannot be indexed")
        return SO3._make(self._a[index], self._b[index])

    def __iter__(self) -> Iterator[SO3]:
        for i in range(len(self)):
            yield self[i]

    def __repr__(self) -> str:
        if type(self._a) is complex:
            w, x, y, z = self.as_quaternion().tolist()
            return f"SO3(wxyz=({w!r}, {x!r}, {y!r}, {z!r}))"
        with np.printoptions(precision=6, threshold=8, edgeitems=2):
            text = np.array2string(self.as_quaternion(), separator=", ")
        return f"SO3(shape={self.shape}, wxyz={text})"


# -- helpers shared with SE3 ----------------------------------------------------------------
def require_so3(name: str, value: Any) -> SO3:
    """``value`` if it is an ``SO3``; ``TypeError`` naming ``name`` otherwise."""
    if not isinstance(value, SO3):
        raise TypeError(f"{name} must be an SO3, got {type(value).__name__}")
    return value


def check_unit_quaternion(name: str, quat: np.ndarray) -> None:
    """``ValueError`` naming ``name`` unless every quaternion of ``quat`` ``(..., 4)`` has
    ``||q| − 1| ≤ UNIT_TOLERANCE``."""
    err = float(np.max(np.abs(np.linalg.norm(quat, axis=-1) - 1.0), initial=0.0))
    if not err <= UNIT_TOLERANCE:
        raise ValueError(f"{name} is not a unit quaternion: ||q| − 1| = {err:.1e} > "
                         f"{UNIT_TOLERANCE:.0e} (normalise it first if that is meant)")


def quat_parts(name: str, value: ArrayLike) -> tuple[Any, Any]:
    """Checked ``(a, b)`` of unit quaternions ``(..., 4)`` ``(w, x, y, z)`` from user data."""
    arr = v.real_array(name, value)
    v.tail_shape(name, arr, (4,))
    check_unit_quaternion(name, arr)
    return _complex_pair(arr)


def _complex_pair(quat: np.ndarray) -> tuple[Any, Any]:
    """``(w + i x, y + i z)`` of ``(..., 4)`` quaternions, frozen (contiguous copies)."""
    z = np.ascontiguousarray(quat).view(np.complex128)
    return freeze(np.array(z[..., 0])), freeze(np.array(z[..., 1]))  # (0-d stays 0-d)


def _params(a: Any, b: Any) -> np.ndarray:
    a, b = np.asarray(a), np.asarray(b)
    out = np.empty((*a.shape, 2), np.complex128)
    out[..., 0], out[..., 1] = a, b
    return out.view(np.float64)


def canonical(quat: np.ndarray) -> np.ndarray:
    """``(..., 4)`` quaternions with the sign rule of ``as_quaternion``."""
    nonzero = quat != 0.0
    first = np.argmax(nonzero, axis=-1)  # index of the first non-zero component
    lead = np.take_along_axis(quat, first[..., None], axis=-1)
    return np.where(lead < 0.0, -quat, quat) + 0.0  # (+ 0.0: no negative zeros)


def quat_distance(a1: Any, b1: Any, a2: Any, b2: Any) -> Any:
    """``min(|q1 − q2|, |q1 + q2|)`` elementwise (the rotations' quaternion distance)."""
    a1, b1, a2, b2 = (np.asarray(z) for z in (a1, b1, a2, b2))
    minus = np.sqrt(q.abs2(a1 - a2) + q.abs2(b1 - b2))
    plus = np.sqrt(q.abs2(a1 + a2) + q.abs2(b1 + b2))
    return np.minimum(minus, plus)


def _quat_equal(a1: Any, b1: Any, a2: Any, b2: Any) -> Any:
    same = np.equal(a1, a2) & np.equal(b1, b2)
    return same | (np.equal(a1, -a2) & np.equal(b1, -b2))


def _same_batch(value: Any, other: Any) -> None:
    shape = other.shape
    if shape and shape != value.shape:
        v.broadcast_shapes(self=value.shape, other=shape)


def _half_cos_sin(angle: Any) -> tuple[Any, Any]:
    """``cos(angle/2), sin(angle/2)`` of a float or array [rad]."""
    if isinstance(angle, np.ndarray):
        return np.cos(0.5 * angle), np.sin(0.5 * angle)
    return math.cos(0.5 * angle), math.sin(0.5 * angle)


def _angles(**named: ArrayLike) -> list[Any]:
    """Checked angles [rad], floats or arrays broadcast to one shape."""
    vals = [v.real_or_array(name, x) for name, x in named.items()]
    shape = v.broadcast_shapes(**{n: np.shape(x) for n, x in zip(named, vals, strict=True)})
    if not shape:
        return vals
    return [np.broadcast_to(x, shape).astype(np.float64) for x in vals]


def _floats(parts: tuple[np.ndarray, ...]) -> Any:
    return tuple(float(p) if np.ndim(p) == 0 else p for p in parts)


def _log_single_into(a: complex, b: complex, out: np.ndarray) -> bool:
    """The rotation vector of a single unit quaternion ``(a, b)`` into ``out`` ``(3,)``
    [rad]: the formulas of ``_quat.log_single``, ``2r`` at once. ``_native.log_into`` gives
    the same bits where it is built (for finite numbers; it leaves the rest to this)."""
    x = a.imag
    y = b.real
    z = b.imag
    s = _sqrt(x * x + y * y + z * z)
    w = a.real
    if s == 0.0:
        r = _copysign(2.0 / abs(w), w)
    elif w > 0.0:  # (the sign of w as copysign(r, w) gives it, without the calls)
        r = 2.0 * _atan2(s, w) / s
    elif w < 0.0:
        r = -2.0 * _atan2(s, -w) / s
    else:  # w = ±0 (θ = π): its sign picks ±k̂, as in the batch
        r = _copysign(2.0 * _atan2(s, 0.0) / s, w)
    _pack3(out, 0, r * x, r * y, r * z)
    return True


def _parts_from_matrix(name: str, M: np.ndarray, atol: float) -> tuple[Any, Any]:
    """Checked ``(a, b)`` of rotation blocks ``(..., 3, 3)`` (see ``SO3.from_matrix``)."""
    err = v.check_rotation_block(name, M, atol)
    if err > PROJECT_ABOVE:
        M = _rot3.nearest_rotation(M)
    return _complex_pair(q.quat_from_matrix(M))


def rotate_points(a: Any, b: Any, points: Any, what: str, shape: tuple[int, ...]) -> np.ndarray:
    """``q p q̄`` for finite points ``(..., 3)`` [m], broadcast against rotations of
    ``shape`` (``what`` names them in a shape error)."""
    p = points if type(points) is np.ndarray and points.dtype == np.float64 else \
        v.real_array("points", points)
    if p.shape == (3,) and type(a) is complex:
        px, py, pz = p.tolist()
        if not (math.isfinite(px) and math.isfinite(py) and math.isfinite(pz)):
            v.real_array("points", p)  # raises, naming the value
        return np.array(q.rotate(a, b, px, py, pz))
    v.tail_shape("points", p, (3,))
    if not np.isfinite(p).all():
        v.real_array("points", p)
    try:
        x, y, z = q.rotate(a, b, p[..., 0], p[..., 1], p[..., 2])
    except ValueError:
        v.broadcast_shapes(**{what: shape, "points": p.shape[:-1]})  # names the shapes
        raise
    out = np.empty((*np.shape(x), 3))
    out[..., 0], out[..., 1], out[..., 2] = x, y, z
    return out


def _native_log() -> Any:
    """The single log: ``_native.log_into`` where it is built, gives the Python formulas'
    bits on fixed hard cases here and ``SE2SIM_PURE_PYTHON`` is off; else
    ``_log_single_into``."""
    native = native_module()
    if native is None:
        return _log_single_into
    def agrees(a: complex, b: complex) -> bool:
        out, want = np.empty(3), np.empty(3)
        if not native.log_into(a, b, out):
            return True  # (left to Python)
        _log_single_into(a, b, want)
        return out.tobytes() == want.tobytes()

    return compiled_or_python(native.log_into, _log_single_into,
                              all(agrees(a, b) for a, b in _LOG_CHECKS), "SO3.log")


# angles 0, 1e-12, 1e-9, ~1, π − 1e-9, π (w = ±0) about tilted axes, and non-unit ones
_LOG_CHECKS = [(complex(math.cos(h), math.sin(h) * 0.48), complex(math.sin(h) * 0.6,
                                                                   math.sin(h) * -0.64))
               for h in (0.0, 5e-13, 5e-10, 0.3, 1.1, 0.5 * math.pi - 5e-10)]
_LOG_CHECKS += [(complex(0.0, 0.6), 0.8j), (complex(-0.0, 0.6), 0.8j), (complex(-0.9, 0.1),
                0.3 + 0.2j), (complex(3.0, -2.0), 1e-3 - 7j), (1 + 0j, 0j), (-1e-300 + 0j, 0j)]
_log_into = _native_log()
NATIVE: bool = _log_into is not _log_single_into  # whether the compiled single log is in use
