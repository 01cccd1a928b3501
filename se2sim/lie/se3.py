"""SE(3): rigid motions in space, batched, stored as a quaternion and a translation.

An element ``T_a_b = (R, t)`` maps coordinates in frame b to frame a: ``p_a = R p_b + t``.
Parameters ``(..., 7)`` are ``(qw, qx, qy, qz, x, y, z)``. Internally the rotation is
``SO3``'s complex pair ``(a, b)`` (see ``so3`` for why, with the numbers) and the
translation three floats (a tuple) for a single pose or a ``(..., 3)`` array for a batch, so
``(R1, t1)(R2, t2) = (R1 R2, t1 + R1 t2)`` is one quaternion product (four complex
products) and one rotation of a vector (``_quat.rotate``: 30 real steps).

Single compose is compiled: ``_native.compose`` (C, built by ``pip install``) gives
``_compose_single``'s bits, the Python formulas, in one call: ≈ 0.2 µs against ≈ 0.8 µs for
the Python formulas and ≈ 2.9 µs for spatialmath's ``SE3 * SE3`` (``bench_se3.py``). The
Python formulas are at CPython 3.11's floor: 33 float steps, four complex products, four
``.real``/``.imag`` reads, the result object and the call; no formula with fewer Python
steps was found (complex arithmetic for the rotation, 17 steps, is slower, as CPython 3.11
specialises float arithmetic and not complex; a rotation matrix, 9 floats, is no faster).
Without a C compiler the install goes on and the Python formulas run (``NATIVE`` is
``False``; ``SE2SIM_PURE_PYTHON=1`` chooses them too); so they do, with a warning, where the
build's floating point differs from Python's (checked at import on 32 pairs).

Tangent vectors are ``ξ = (v, ω) = (vx, vy, vz, ωx, ωy, ωz)`` [m, m, m, rad, rad, rad];
``Exp(ξ) = (Exp(ω), V(ω) v)`` with the left Jacobian ``V`` written without cancellation
(``_se3_kernels``).
"""

from __future__ import annotations

import math
import struct
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from se2sim.lie import _quat as q
from se2sim.lie import _se3_kernels as k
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
from se2sim.lie.checks import FROM_MATRIX_ATOL_MAX
from se2sim.lie.frame import Frame
from se2sim.lie.so3 import (
    SO3,
    _parts_from_matrix,
    _quat_equal,
    canonical,
    quat_distance,
    quat_parts,
    require_so3,
    rotate_points,
)

__all__ = ["SE3", "require_se3"]

_new = object.__new__
_empty = np.empty
_pack6: Any = struct.Struct("6d").pack_into  # as so3's _pack3


class SE3:
    """A pose in space (rigid motion), or a batch of them with a numpy-style ``shape``.

    Immutable; operations return new objects and broadcast like numpy. ``==`` compares
    exactly (the rotation up to the quaternion's sign, the translation bit for bit): a
    ``bool`` for two single poses, which hash by value, else a bool array of the broadcast
    shape (a batch is unhashable). ``allclose`` takes a tolerance.
    """

    __array_ufunc__ = None  # numpy defers to our operators: ``array @ T`` is __rmatmul__
    __slots__ = ("_a", "_b", "_t")
    _a: Any
    _b: Any
    _t: Any  # translation: a tuple of three floats, or a read-only (..., 3) float64 array

    def __init__(self, params: ArrayLike) -> None:
        """From parameters ``(..., 7)`` = ``(qw, qx, qy, qz, x, y, z)``, ``|q| = 1`` ± 1e-9."""
        p = v.real_array("params", params)
        v.tail_shape("params", p, (7,))
        self._a, self._b = quat_parts("params[..., :4]", p[..., :4])
        self._t = _trans(p[..., 4:])

    @classmethod
    def _make(cls, a: Any, b: Any, t: Any) -> SE3:
        """Trusted constructor: unit quaternion ``(a, b)`` and translation ``t`` (``(..., 3)``
        or a tuple of three floats), of one batch shape."""
        out = object.__new__(cls)
        out._a, out._b = freeze(a), freeze(b)
        out._t = _trans(t)
        return out

    # -- constructors ---------------------------------------------------------------------
    @classmethod
    def identity(cls, shape: tuple[int, ...] = ()) -> SE3:
        """The identity pose; ``shape`` (a tuple of ints ≥ 0) makes a batch of them."""
        if type(shape) is tuple and not shape:
            return cls._make(1.0 + 0j, 0j, (0.0, 0.0, 0.0))
        shape = v.batch_shape("shape", shape)
        return cls._make(np.ones(shape, np.complex128), np.zeros(shape, np.complex128),
                         np.zeros((*shape, 3)))

    @classmethod
    def from_rotation_translation(cls, rotation: SO3, translation: ArrayLike) -> SE3:
        """From an ``SO3`` and translations ``(..., 3)`` [m], broadcast together."""
        require_so3("rotation", rotation)
        t = v.real_array("translation", translation)
        v.tail_shape("translation", t, (3,))
        shape = v.broadcast_shapes(rotation=rotation.shape, translation=t.shape[:-1])
        if not shape:
            return cls._make(rotation._a, rotation._b, t)
        t = np.array(np.broadcast_to(t, (*shape, 3)))  # a copy: the caller keeps ``t``
        a, b = (np.broadcast_to(np.asarray(z), shape) for z in (rotation._a, rotation._b))
        return cls._make(a, b, t)

    @classmethod
    def from_matrix(cls, M: ArrayLike, atol: float = 1e-9) -> SE3:
        """From homogeneous matrices ``(..., 4, 4)``.

        Checks the shape, finiteness, the last row ``(0, 0, 0, 1)`` and the rotation block
        as ``SO3.from_matrix`` does (reflections refused by name; ``|RᵀR − I| ≤ atol``,
        ``atol`` in [0, ``FROM_MATRIX_ATOL_MAX``])."""
        atol = v.tolerance("atol", atol, FROM_MATRIX_ATOL_MAX)
        A = v.real_array("M", M)
        v.tail_shape("M", A, (4, 4))
        row_err = float(np.max(np.abs(A[..., 3, :] - (0.0, 0.0, 0.0, 1.0)), initial=0.0))
        if row_err > atol:
            raise ValueError(f"M's last row is not (0, 0, 0, 1): off by {row_err:.1e} > "
                             f"{atol:.0e}")
        a, b = _parts_from_matrix("M[..., :3, :3]", A[..., :3, :3], atol)
        return cls._make(a, b, A[..., :3, 3])

    @classmethod
    def trans(cls, x: ArrayLike, y: ArrayLike, z: ArrayLike) -> SE3:
        """Pure translation by ``(x, y, z)`` [m]; arrays broadcast to a batch."""
        x, y, z = (v.real_or_array(n, a) for n, a in (("x", x), ("y", y), ("z", z)))
        if type(x) is float and type(y) is float and type(z) is float:
            return cls._make(1.0 + 0j, 0j, (x, y, z))
        shape = v.broadcast_shapes(x=np.shape(x), y=np.shape(y), z=np.shape(z))
        t = np.empty((*shape, 3))
        t[..., 0], t[..., 1], t[..., 2] = x, y, z
        return cls.from_rotation_translation(SO3.identity(shape), t)

    @classmethod
    def trans_x(cls, d: ArrayLike) -> SE3:
        """Translation by ``d`` [m] along x (the lecture's T_x(d))."""
        return cls.trans(v.real_or_array("d", d), 0.0, 0.0)

    @classmethod
    def trans_y(cls, d: ArrayLike) -> SE3:
        """Translation by ``d`` [m] along y (the lecture's T_y(d))."""
        return cls.trans(0.0, v.real_or_array("d", d), 0.0)

    @classmethod
    def trans_z(cls, d: ArrayLike) -> SE3:
        """Translation by ``d`` [m] along z (the lecture's T_z(d))."""
        return cls.trans(0.0, 0.0, v.real_or_array("d", d))

    @classmethod
    def rot_x(cls, angle: ArrayLike) -> SE3:
        """Rotation by ``angle`` [rad] about the x axis through the origin (R_x)."""
        return cls._pure(SO3.rot_x(angle))

    @classmethod
    def rot_y(cls, angle: ArrayLike) -> SE3:
        """Rotation by ``angle`` [rad] about the y axis through the origin (R_y)."""
        return cls._pure(SO3.rot_y(angle))

    @classmethod
    def rot_z(cls, angle: ArrayLike) -> SE3:
        """Rotation by ``angle`` [rad] about the z axis through the origin (R_z)."""
        return cls._pure(SO3.rot_z(angle))

    @classmethod
    def _pure(cls, R: SO3) -> SE3:
        if not R.shape:
            return cls._make(R._a, R._b, (0.0, 0.0, 0.0))
        return cls._make(R._a, R._b, np.zeros((*R.shape, 3)))

    @classmethod
    def exp(cls, xi: ArrayLike) -> SE3:
        """Exponential map of twists ``xi = (vx, vy, vz, ωx, ωy, ωz)`` ``(..., 6)``."""
        arr = xi if type(xi) is np.ndarray and xi.dtype == np.float64 else \
            v.real_array("xi", xi)
        if arr.shape != (6,):
            v.tail_shape("xi", arr, (6,))
            a, b, t = k.exp_se3_batch(arr, "xi")  # (it checks finiteness)
            t.flags.writeable = False  # (a view of the fresh result block: _make would copy)
            out = object.__new__(cls)
            out._a, out._b, out._t = freeze(a), freeze(b), t
            return out
        vals = arr.tolist()
        if not all(math.isfinite(x) for x in vals):
            v.real_array("xi", arr)  # raises, naming the value
        out = object.__new__(cls)
        out._a, out._b, out._t = k.exp_se3_single(*vals)
        return out

    @classmethod
    def stack(cls, poses: Sequence[SE3], axis: int = 0) -> SE3:
        """Stack poses of one shape into a batch along a new ``axis``; ``poses``: a non-empty
        sequence of ``SE3``."""
        def build(items: list[SE3]) -> SE3:
            a = stack_parts([T._a for T in items], axis)
            b = stack_parts([T._b for T in items], axis)
            # A new axis counted from the end of the batch shape, not of (..., 3).
            t = stack_parts([T._t for T in items], axis if axis >= 0 else axis - 1, np.float64)
            return cls._make(a, b, t)

        return v.stacked("poses", poses, axis, SE3, build)

    @staticmethod
    def interpolate(T0: SE3, T1: SE3, t: ArrayLike) -> SE3:
        """Geodesic ``T0 @ Exp(t · Log(T0⁻¹ T1))`` for ``t`` in [0, 1] (array ``t`` batches)."""
        require_se3("T0", T0)
        require_se3("T1", T1)
        tt = v.unit_interval("t", t)
        v.broadcast_shapes(T0=T0.shape, T1=T1.shape, t=np.shape(tt))
        return T0 @ SE3.exp(T1.rminus(T0) * np.asarray(tt)[..., None])

    # -- accessors ------------------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, ...]:
        """Batch shape, like a numpy array's (``()`` for a single pose)."""
        return shape_of(self._a)

    @property
    def x(self) -> FloatOrArray:
        """x of the translation [m]."""
        t = self._t
        return t[0] if type(t) is tuple else t[..., 0]

    @property
    def y(self) -> FloatOrArray:
        """y of the translation [m]."""
        t = self._t
        return t[1] if type(t) is tuple else t[..., 1]

    @property
    def z(self) -> FloatOrArray:
        """z of the translation [m]."""
        t = self._t
        return t[2] if type(t) is tuple else t[..., 2]

    @property
    def translation(self) -> np.ndarray:
        """Translations ``(..., 3)`` [m] (read-only for a batch)."""
        t = self._t
        return np.array(t) if type(t) is tuple else t

    @property
    def rotation(self) -> SO3:
        """The rotation part ``R`` as an ``SO3`` of the same shape."""
        return SO3._make(self._a, self._b)

    @property
    def params(self) -> np.ndarray:
        """``(..., 7)`` float64 ``(qw, qx, qy, qz, x, y, z)`` (the stored quaternion sign)."""
        return np.concatenate([self.rotation.params, self.translation], axis=-1)

    def as_matrix(self) -> np.ndarray:
        """Homogeneous matrices ``(..., 4, 4)``."""
        R = q.matrix_from_quat(self._a, self._b)
        M = np.zeros((*R.shape[:-2], 4, 4))
        M[..., :3, :3] = R
        M[..., :3, 3] = self.translation
        M[..., 3, 3] = 1.0
        return M

    # -- group operations -----------------------------------------------------------------
    def __matmul__(self, other: Any) -> Any:
        """``T @ U`` composes poses; ``T @ p`` maps points ``p`` ``(..., 3)`` [m]."""
        if type(other) is SE3:
            out = _compose(self, other)  # single poses; None for a batch
            if out is not None:
                return out
        if isinstance(other, SE3):
            try:
                a, b = q.qmul(self._a, self._b, other._a, other._b)
                t2 = np.asarray(other._t)
                x, y, z = q.rotate(self._a, self._b, t2[..., 0], t2[..., 1], t2[..., 2])
                t = np.empty((*np.shape(a), 3))
                t1 = np.asarray(self._t)
                np.add(t1[..., 0], x, out=t[..., 0])
                np.add(t1[..., 1], y, out=t[..., 1])
                np.add(t1[..., 2], z, out=t[..., 2])
            except ValueError:
                v.broadcast_shapes(left=self.shape, right=other.shape)  # names the shapes
                raise
            return SE3._make(a, b, t)
        if isinstance(other, SO3):
            raise TypeError("SE3 @ SO3 is not defined: compose with the pure rotation "
                            "SE3.from_rotation_translation(R, (0, 0, 0)), or T.rotation @ R")
        p = rotate_points(self._a, self._b, other, "pose", self.shape)
        return p + self.translation

    def __rmatmul__(self, other: Any) -> Any:
        """``x @ SE3`` for a non-group ``x``: a ``TypeError`` (points go on the right)."""
        raise TypeError(f"{type(other).__name__} @ SE3 is not defined: points go on the right, "
                        "T @ points with points (..., 3)")

    def inverse(self) -> SE3:
        """``T⁻¹ = (Rᵀ, −Rᵀ t)``; ``Rᵀ`` as the conjugate quaternion over ``|q|²``."""
        a, b = self._a, self._b
        n = q.abs2(a) + q.abs2(b)
        ai, bi = a.conjugate() / n, -b / n
        t = self._t
        if type(t) is tuple:
            x, y, z = q.rotate(ai, bi, *t)
            return SE3._make(ai, bi, (-x, -y, -z))
        x, y, z = q.rotate(ai, bi, t[..., 0], t[..., 1], t[..., 2])
        return SE3._make(ai, bi, -np.stack([x, y, z], axis=-1))

    def log(self) -> np.ndarray:
        """Logarithm ``(..., 6)`` = ``(v, ω)``, ``|ω|`` in [0, π]; well defined at π."""
        if type(self._a) is complex:
            out = _empty(6)
            _pack6(out, 0, *k.log_se3_single(self._a, self._b, self._t))
            return out
        return k.log_se3_batch(self._a, self._b, self._t)

    def adjoint(self) -> np.ndarray:
        """Adjoint ``(..., 6, 6)`` ``[[R, [t]× R], [0, R]]`` for the ordering ``(v, ω)``:
        ``Ad(T) ξ = Log(T Exp(ξ) T⁻¹)``."""
        R = q.matrix_from_quat(self._a, self._b)
        t = self.translation
        hat = np.zeros((*t.shape[:-1], 3, 3))
        hat[..., 0, 1], hat[..., 0, 2] = -t[..., 2], t[..., 1]
        hat[..., 1, 0], hat[..., 1, 2] = t[..., 2], -t[..., 0]
        hat[..., 2, 0], hat[..., 2, 1] = -t[..., 1], t[..., 0]
        A = np.zeros((*t.shape[:-1], 6, 6))
        A[..., :3, :3] = A[..., 3:, 3:] = R
        A[..., :3, 3:] = hat @ R
        return A

    def rplus(self, xi: ArrayLike) -> SE3:
        """Body-frame increment ``T ⊕ ξ = T @ Exp(ξ)``."""
        return self @ SE3.exp(xi)

    def lplus(self, xi: ArrayLike) -> SE3:
        """World-frame increment ``ξ ⊕ T = Exp(ξ) @ T``."""
        return SE3.exp(xi) @ self

    def rminus(self, other: SE3) -> np.ndarray:
        """Body-frame difference ``Log(U⁻¹ T)``: ``U.rplus(T.rminus(U))`` is T to rounding."""
        _same_batch(self, require_se3("other", other))
        return (other.inverse() @ self).log()

    def lminus(self, other: SE3) -> np.ndarray:
        """World-frame difference ``Log(T U⁻¹)``: ``U.lplus(T.lminus(U))`` is T to rounding."""
        _same_batch(self, require_se3("other", other))
        return (self @ other.inverse()).log()

    def apply(self, delta: SE3, frame: Frame | str = Frame.BODY) -> SE3:
        """Move this pose by ``delta``, read in ``frame`` (a ``Frame`` or its string).

        - ``"body"``: ``T @ delta``, the delta expressed in the body frame;
        - ``"world"``: ``delta @ T``, in the world frame (a rotation turns the body about
          the world origin);
        - ``"aligned"``: world axes at the body origin: ``(R_Δ R, t + t_Δ)``.
        """
        require_se3("delta", delta)
        f = frame if type(frame) is Frame else Frame.parse(frame, "frame")
        if f is Frame.BODY:
            return self @ delta
        if f is Frame.WORLD:
            return delta @ self
        try:
            a, b = q.qmul(delta._a, delta._b, self._a, self._b)
            return SE3._make(a, b, np.add(self._t, delta._t))
        except ValueError:
            v.broadcast_shapes(pose=self.shape, delta=delta.shape)  # names the shapes
            raise

    def normalized(self) -> SE3:
        """Rotation projected back onto the unit sphere (removes rounding drift)."""
        R = self.rotation.normalized()
        return SE3._make(R._a, R._b, self._t)

    def allclose(self, other: SE3, atol: float = 1e-9) -> bool:
        """Whether every pose is within ``atol`` (finite, ≥ 0) of ``other`` (broadcast): the
        rotations as ``SO3.allclose`` has it, each translation coordinate [m]."""
        _same_batch(self, require_se3("other", other))
        atol = v.tolerance("atol", atol)
        if not np.all(quat_distance(self._a, self._b, other._a, other._b) <= atol):
            return False
        return bool(np.all(np.abs(self.translation - other.translation) <= atol))

    # -- value semantics ------------------------------------------------------------------
    def __eq__(self, other: object) -> Any:
        """Exact equality: a ``bool`` for two single poses, else a bool array of the
        broadcast shape."""
        if not isinstance(other, SE3):
            return NotImplemented
        if type(self._a) is not complex or type(other._a) is not complex:
            _same_batch(self, other)
        equal = (_quat_equal(self._a, self._b, other._a, other._b)
                 & np.all(np.equal(self._t, other._t), axis=-1))
        return bool(equal) if np.ndim(equal) == 0 else equal

    __ne__ = not_equal  # (not ==, elementwise for batches)

    def __hash__(self) -> int:
        """By value, for a single pose; a batch is unhashable (``TypeError``)."""
        if type(self._a) is not complex:
            raise TypeError(f"a batch of SE3 (shape {self.shape}) is unhashable, as a numpy "
                            "array is; hash single poses")
        return hash((*canonical(self.rotation.params).tolist(), *self._t))

    # -- batch protocol -------------------------------------------------------------------
    def __len__(self) -> int:
        if type(self._a) is complex:
            raise TypeError("len() of a single SE3 (shape ())")
        return len(self._a)

    def __getitem__(self, index: Any) -> SE3:
        if type(self._a) is complex:
            raise TypeError("a single SE3 (shape ()) cannot be indexed")
        t = self._t[_index_batch(index)]
        return SE3._make(self._a[index], self._b[index], t)

    def __iter__(self) -> Iterator[SE3]:
        for i in range(len(self)):
            yield self[i]

    def __repr__(self) -> str:
        if type(self._a) is complex:
            x, y, z = self.translation.tolist()
            w, qx, qy, qz = self.rotation.as_quaternion().tolist()
            return f"SE3(xyz=({x!r}, {y!r}, {z!r}), wxyz=({w!r}, {qx!r}, {qy!r}, {qz!r}))"
        with np.printoptions(precision=6, threshold=8, edgeitems=2):
            xyz = np.array2string(self.translation, separator=", ")
            wxyz = np.array2string(self.rotation.as_quaternion(), separator=", ")
        return f"SE3(shape={self.shape}, xyz={xyz}, wxyz={wxyz})"


def require_se3(name: str, value: Any) -> SE3:
    """``value`` if it is an ``SE3``; ``TypeError`` naming ``name`` otherwise."""
    if not isinstance(value, SE3):
        raise TypeError(f"{name} must be an SE3, got {type(value).__name__}")
    return value


def _compose_single(T1: SE3, T2: SE3) -> SE3 | None:
    """``T1 @ T2`` for two single poses, else ``None``: the formulas of ``_quat.qmul`` and
    ``_quat.rotate`` inline, with no tuple packing and ``c = 2 u × p`` as a sum (exact, as
    ``2.0 *`` is); 33 float steps, 6 complex, 2 conjugates. ``_native.compose`` gives the
    same bits in one C call; this runs where it is not built (or ``SE2SIM_PURE_PYTHON=1``)."""
    t2 = T2._t
    t1 = T1._t
    if type(t2) is not tuple or type(t1) is not tuple:
        return None
    a1 = T1._a
    b1 = T1._b
    px, py, pz = t2
    w = a1.real
    ux = a1.imag
    uy = b1.real
    uz = b1.imag
    cx = uy * pz - uz * py
    cy = uz * px - ux * pz
    cz = ux * py - uy * px
    cx += cx
    cy += cy
    cz += cz
    x1, y1, z1 = t1
    a2 = T2._a
    b2 = T2._b
    out = _new(SE3)
    out._a = a1 * a2 - b1 * b2.conjugate()
    out._b = a1 * b2 + b1 * a2.conjugate()
    out._t = (x1 + (px + w * cx + (uy * cz - uz * cy)),
              y1 + (py + w * cy + (uz * cx - ux * cz)),
              z1 + (pz + w * cz + (ux * cy - uy * cx)))
    return out


def _same_batch(pose: SE3, other: SE3) -> None:
    shape = other.shape
    if shape and shape != pose.shape:
        v.broadcast_shapes(pose=pose.shape, other=shape)


def _trans(t: Any) -> Any:
    """A translation as stored: a tuple of three floats for a single pose (``(3,)`` or a
    tuple), else a read-only contiguous ``(..., 3)`` float64 array. Trusted: an array that
    owns its data is frozen in place (constructors pass user arrays as copies)."""
    if type(t) is tuple:
        return tuple(float(x) for x in t)
    arr = np.asarray(t, dtype=np.float64)
    if arr.ndim == 1:
        x, y, z = arr.tolist()
        return (x, y, z)
    if not (arr.flags.owndata and arr.flags.c_contiguous):
        arr = np.array(arr)  # views are copied; a fresh array is frozen in place
    arr.flags.writeable = False
    return arr


def _index_batch(index: Any) -> Any:
    """``index`` (into a batch) as an index into its ``(..., 3)`` array."""
    parts = index if type(index) is tuple else (index,)
    if any(p is Ellipsis for p in parts):
        return (*parts, slice(None))
    return parts


def _agrees(compose: Any) -> bool:
    """Whether ``compose`` gives ``_compose_single``'s bits on 32 fixed pairs of poses (any
    fused multiply-add in the build changes most of them)."""
    def pose(i: int) -> SE3:
        c = [math.sin(1.3 * i + j) * 10.0 ** (j - 3) for j in range(7)]
        T = _new(SE3)
        T._a, T._b, T._t = complex(c[0], c[1]), complex(c[2], c[3]), (c[4], c[5], c[6])
        return T

    def parts(T: SE3) -> tuple[float, ...]:
        return (T._a.real, T._a.imag, T._b.real, T._b.imag, *T._t)

    for i in range(32):
        A, B = pose(i), pose(i + 32)
        got, want = compose(A, B), _compose_single(A, B)
        if got is None or want is None or parts(got) != parts(want):
            return False
    return True


def _native_compose() -> Any:
    """The single-pose compose: ``_native.compose`` where the C extension is built, gives
    the Python formulas' bits here and ``SE2SIM_PURE_PYTHON`` is unset (or 0, false, no,
    off), else ``_compose_single``."""
    _native = native_module()
    if _native is None:
        return _compose_single
    _native.bind(SE3)
    return compiled_or_python(_native.compose, _compose_single, _agrees(_native.compose),
                              "SE3 @ SE3")


_compose = _native_compose()
NATIVE: bool = _compose is not _compose_single  # whether the compiled compose is in use
