"""SE(2): planar rigid motions, batched, stored as (rotation, translation) complex numbers.

An element ``T_a_b = (R, t)`` maps coordinates in frame b to frame a:
``p_a = R p_b + t``. Its parameters are ``(cos θ, sin θ, x, y)``; internally the rotation
is the unit complex ``cos θ + i sin θ`` and the translation ``x + i y``, so composition is
two complex products and a sum: ``(R1, t1)(R2, t2) = (R1 R2, t1 + R1 t2)``.

Tangent vectors are ``ξ = (vx, vy, ω)`` [m, m, rad]. The exponential is closed form with
half angles, exact to machine precision for every ω (no thresholds, no series):
``Exp(ξ) = (e^{iω}, v · sinc(ω/2) · e^{iω/2})``, ``v = vx + i vy``, ``sinc(a) = sin(a)/a``.
"""

from __future__ import annotations

import cmath
import math
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from se2sim.lie import _common as c
from se2sim.lie import checks as v
from se2sim.lie._common import FloatOrArray
from se2sim.lie.checks import FROM_MATRIX_ATOL_MAX
from se2sim.lie.frame import Frame
from se2sim.lie.so2 import SO2, require_so2

__all__ = ["SE2", "require_se2", "single_pose"]


class SE2:
    """A planar pose (rigid motion), or a batch of them with a numpy-style ``shape``.

    Immutable; operations return new objects and broadcast like numpy. A single pose has
    ``shape == ()``; ``x``, ``y``, ``theta`` are then floats, else arrays of ``shape``.

    ``==`` compares the stored values exactly (``allclose`` takes a tolerance): for two
    single poses it is a ``bool``, and such poses hash by value; where either side is a
    batch it is elementwise, like numpy's, a bool array of the broadcast shape (use
    ``(T == U).all()``), and a batch is unhashable, as a numpy array is.
    """

    __array_ufunc__ = None  # numpy defers to our operators: ``array @ T`` is __rmatmul__
    __slots__ = ("_rot", "_trans")
    _rot: c.Scalar
    _trans: c.Scalar

    def __init__(self, params: ArrayLike) -> None:
        """From parameters ``(..., 4)`` = ``(cos θ, sin θ, x, y)``; ``|(cos, sin)| = 1`` ± 1e-9."""
        p = v.real_array("params", params)
        v.tail_shape("params", p, (4,))
        rot = c.freeze(p[..., 0] + 1j * p[..., 1])
        v.check_unit("params[..., :2]", rot)
        self._rot = rot
        self._trans = c.freeze(p[..., 2] + 1j * p[..., 3])

    @classmethod
    def _make(cls, rot: Any, trans: Any) -> SE2:
        """Trusted constructor: ``rot`` unit complex, ``trans`` complex, equal shapes."""
        out = object.__new__(cls)
        out._rot = c.freeze(rot)
        out._trans = c.freeze(trans)
        return out

    # -- constructors ---------------------------------------------------------------------
    @classmethod
    def identity(cls, shape: tuple[int, ...] = ()) -> SE2:
        """The identity pose; ``shape`` (a tuple of ints ≥ 0) makes a batch of them."""
        if type(shape) is tuple and not shape:
            return cls._make(1.0 + 0j, 0j)
        shape = v.batch_shape("shape", shape)
        return cls._make(np.ones(shape, np.complex128), np.zeros(shape, np.complex128))

    @classmethod
    def from_xytheta(cls, x: ArrayLike, y: ArrayLike, theta: ArrayLike) -> SE2:
        """Pose at ``(x, y)`` [m] with heading ``theta`` [rad]; arrays broadcast to a batch."""
        if (type(x) is float and type(y) is float and type(theta) is float
                and math.isfinite(x) and math.isfinite(y) and math.isfinite(theta)):
            out = object.__new__(cls)  # three finite floats (the world's read-backs)
            out._rot = complex(math.cos(theta), math.sin(theta))
            out._trans = complex(x, y)
            return out
        x = v.real_or_array("x", x)
        y = v.real_or_array("y", y)
        theta = v.real_or_array("theta", theta)
        if isinstance(x, float) and isinstance(y, float) and isinstance(theta, float):
            return cls._make(c.unit_from_angle(theta), complex(x, y))
        shape = v.broadcast_shapes(x=np.shape(x), y=np.shape(y), theta=np.shape(theta))
        x, y, theta = (np.broadcast_to(a, shape) for a in (x, y, theta))
        return cls._make(c.unit_from_angle(theta), x + 1j * y)

    @classmethod
    def from_rotation_translation(cls, rotation: SO2, translation: ArrayLike) -> SE2:
        """From an ``SO2`` and translations ``(..., 2)`` [m], broadcast together."""
        require_so2("rotation", rotation)
        t = v.real_array("translation", translation)
        v.tail_shape("translation", t, (2,))
        shape = v.broadcast_shapes(rotation=rotation.shape, translation=t.shape[:-1])
        rot = np.broadcast_to(np.asarray(rotation._z), shape)
        trans = np.broadcast_to(t[..., 0] + 1j * t[..., 1], shape)
        return cls._make(rot, trans)

    @classmethod
    def from_matrix(cls, M: ArrayLike, atol: float = 1e-9) -> SE2:
        """From homogeneous matrices ``(..., 3, 3)``.

        Checks the shape, finiteness, the last row ``(0, 0, 1)``, ``det R = +1`` and
        ``|RᵀR − I| ≤ atol``, ``atol`` in [0, ``FROM_MATRIX_ATOL_MAX``]; the rotation is then
        projected exactly onto SO(2).
        """
        atol = v.tolerance("atol", atol, FROM_MATRIX_ATOL_MAX)
        A = v.real_array("M", M)
        v.tail_shape("M", A, (3, 3))
        row_err = float(np.max(np.abs(A[..., 2, :] - (0.0, 0.0, 1.0)), initial=0.0))
        if row_err > atol:
            raise ValueError(f"M's last row is not (0, 0, 1): off by {row_err:.1e} > {atol:.0e}")
        R = A[..., :2, :2]
        v.check_rotation_block("M[..., :2, :2]", R, atol)
        return cls._make(c.unit_from_matrix(R), A[..., 0, 2] + 1j * A[..., 1, 2])

    @classmethod
    def trans(cls, x: ArrayLike, y: ArrayLike) -> SE2:
        """Pure translation by ``(x, y)`` [m] (the lecture's T_t)."""
        return cls.from_xytheta(x, y, 0.0)

    @classmethod
    def trans_x(cls, d: ArrayLike) -> SE2:
        """Translation by ``d`` [m] along x (the lecture's T_x(d))."""
        return cls.from_xytheta(v.real_or_array("d", d), 0.0, 0.0)

    @classmethod
    def trans_y(cls, d: ArrayLike) -> SE2:
        """Translation by ``d`` [m] along y (the lecture's T_y(d))."""
        return cls.from_xytheta(0.0, v.real_or_array("d", d), 0.0)

    @classmethod
    def rot(cls, theta: ArrayLike) -> SE2:
        """Rotation by ``theta`` [rad] about the origin (the lecture's T_θ(θ))."""
        return cls.from_xytheta(0.0, 0.0, theta)

    @classmethod
    def exp(cls, xi: ArrayLike) -> SE2:
        """Exponential map of tangent vectors ``xi = (vx, vy, ω)`` ``(..., 3)`` [m, m, rad]."""
        if (type(xi) is tuple and len(xi) == 3 and type(xi[0]) is float
                and type(xi[1]) is float and type(xi[2]) is float):
            vx, vy, w = xi  # a tuple of three floats: no array at all
        else:
            arr = xi if type(xi) is np.ndarray and xi.dtype == np.float64 else \
                v.real_array("xi", xi)
            if arr.shape != (3,):
                arr = np.ascontiguousarray(v.real_array("xi", arr))  # (a complex view)
                v.tail_shape("xi", arr, (3,))
                return cls._make(*c.exp_batch(arr))
            vx, vy, w = arr.tolist()
        if not (math.isfinite(vx) and math.isfinite(vy) and math.isfinite(w)):
            raise ValueError(f"xi must be finite, got {xi!r}")
        # Inline single-pose path: libm's sin and cos of the half angle (the world's
        # poses, and so its recordings, are these bits; c.exp_batch's tangent form of
        # the same formula agrees within 3 ulp).
        a = 0.5 * w
        sin_a = math.sin(a)
        half = complex(math.cos(a), sin_a)
        out = object.__new__(cls)
        out._rot = half * half
        out._trans = complex(vx, vy) * half * (sin_a / a if a != 0.0 else 1.0)
        return out

    @classmethod
    def stack(cls, poses: Sequence[SE2], axis: int = 0) -> SE2:
        """Stack poses of one shape into a batch along a new ``axis`` (e.g. a trajectory).

        ``poses``: a non-empty sequence of ``SE2`` (``SE2.identity(shape=(0,))`` is the
        empty batch)."""
        return v.stacked("poses", poses, axis, SE2, lambda items: cls._make(
            c.stack_parts([T._rot for T in items], axis),
            c.stack_parts([T._trans for T in items], axis)))

    @staticmethod
    def interpolate(T0: SE2, T1: SE2, t: ArrayLike) -> SE2:
        """Geodesic ``T0 @ Exp(t · Log(T0⁻¹ T1))`` for ``t`` in [0, 1] (array ``t`` batches)."""
        require_se2("T0", T0)
        require_se2("T1", T1)
        tt = v.unit_interval("t", t)
        v.broadcast_shapes(T0=T0.shape, T1=T1.shape, t=np.shape(tt))
        xi = T1.rminus(T0)
        return T0 @ SE2.exp(xi * np.asarray(tt)[..., None])

    # -- accessors ------------------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, ...]:
        """Batch shape, like a numpy array's (``()`` for a single pose)."""
        return c.shape_of(self._rot)

    @property
    def x(self) -> FloatOrArray:
        """x of the translation [m]."""
        return self._trans.real

    @property
    def y(self) -> FloatOrArray:
        """y of the translation [m]."""
        return self._trans.imag

    @property
    def theta(self) -> FloatOrArray:
        """Heading in (-π, π] [rad]."""
        return c.angle_of(self._rot)

    @property
    def translation(self) -> np.ndarray:
        """Translations ``(..., 2)`` [m]."""
        return c.complex_to_points(self._trans)

    @property
    def rotation(self) -> SO2:
        """The rotation part ``R`` as an ``SO2`` of the same shape."""
        return SO2._make(self._rot)

    @property
    def params(self) -> np.ndarray:
        """``(..., 4)`` float64 array ``(cos θ, sin θ, x, y)``."""
        return np.concatenate([c.complex_to_points(self._rot), self.translation], axis=-1)

    def as_xytheta(self) -> np.ndarray:
        """``(..., 3)`` array ``(x, y, θ)`` [m, m, rad], θ in (-π, π]."""
        if not isinstance(self._rot, np.ndarray):
            return np.array([self._trans.real, self._trans.imag, self.theta])
        return np.stack([self._trans.real, self._trans.imag, self.theta], axis=-1)

    def as_matrix(self) -> np.ndarray:
        """Homogeneous matrices ``(..., 3, 3)``."""
        r, t = np.asarray(self._rot), np.asarray(self._trans)
        M = np.zeros((*r.shape, 3, 3))
        M[..., 0, 0] = M[..., 1, 1] = r.real
        M[..., 1, 0] = r.imag
        M[..., 0, 1] = -r.imag
        M[..., 0, 2] = t.real
        M[..., 1, 2] = t.imag
        M[..., 2, 2] = 1.0
        return M

    # -- group operations -----------------------------------------------------------------
    def __matmul__(self, other: Any) -> Any:
        """``T @ U`` composes poses; ``T @ p`` maps points ``p`` ``(..., 2)`` [m]."""
        if type(other) is SE2 and type(self._rot) is complex and type(other._rot) is complex:
            out = object.__new__(SE2)  # single poses: skip _make's checks
            out._rot = self._rot * other._rot
            out._trans = self._trans + self._rot * other._trans
            return out
        if isinstance(other, SE2):
            try:
                parts = c.compose_batch(self._rot, self._trans, other._rot, other._trans)
            except ValueError:
                v.broadcast_shapes(left=self.shape, right=other.shape)  # names the shapes
                raise
            return SE2._make(*parts)
        if isinstance(other, SO2):
            raise TypeError("SE2 @ SO2 is not defined: compose with the pure rotation "
                            "SE2.from_rotation_translation(R, (0, 0)), or use T.rotation @ R")
        p = other if type(other) is np.ndarray and other.dtype == np.float64 else \
            v.real_array("points", other)
        if p.shape == (2,) and not isinstance(self._rot, np.ndarray):
            px, py = p.tolist()
            if not (math.isfinite(px) and math.isfinite(py)):
                v.real_array("points", p)  # raises, naming the value
            q = self._rot * complex(px, py) + self._trans
            return np.array([q.real, q.imag])
        z = _points("points", p)
        try:
            return c.complex_to_points(self._rot * z + self._trans)
        except ValueError:
            v.broadcast_shapes(pose=self.shape, points=z.shape)  # names the shapes
            raise

    def __rmatmul__(self, other: Any) -> Any:
        """``x @ SE2`` for an ``x`` that is not a group element: a ``TypeError`` that says
        which way round (points go on the right: ``T @ points``)."""
        raise TypeError(f"{type(other).__name__} @ SE2 is not defined: points go on the right, "
                        "T @ points with points (..., 2)")

    def inverse(self) -> SE2:
        """``T⁻¹ = (Rᵀ, −Rᵀ t)``; the rotation as ``conj(r) / |r|²``, so that rounding drift
        of ``|r|`` cancels in ``T @ T⁻¹`` instead of compounding."""
        r = self._rot
        r_inv = r.conjugate() / (r.real * r.real + r.imag * r.imag)
        if type(r) is complex:  # single pose: skip _make's checks
            out = object.__new__(SE2)
            out._rot = r_inv
            out._trans = -(r_inv * self._trans)
            return out
        return SE2._make(r_inv, -(r_inv * self._trans))

    def log(self) -> np.ndarray:
        """Logarithm ``(..., 3)`` = ``(vx, vy, ω)``, ω in (-π, π]; well defined at ω = π.

        ``v = t · (α − i ω/2)`` with ``α = (ω/2) cot(ω/2)`` taken from the rotation's
        complex without sin or cos (formulas in ``_common.log_batch``)."""
        r = self._rot
        if type(r) is complex:  # single pose, inline: the formulas of c.log_batch
            cr, sr = r.real, r.imag
            w = math.atan2(sr, cr)
            mag = math.sqrt(cr * cr + sr * sr)
            if cr >= 0.0:  # (X, Y) = (P, A); ω has the sign of s; at cr = ±0, P = A = 1
                a = sr / mag
                alpha = w / a * (cr / mag + 1.0) * 0.5 if a != 0.0 else 1.0
            else:  # (X, Y) = (A, P), P = 1 − c/m; only here can atan2 give −π
                w = math.pi if w == -math.pi else w
                alpha = abs(w) / (1.0 - cr / mag) * abs(sr / mag) * 0.5
            v = self._trans * complex(alpha, w * -0.5)
            return np.array([v.real, v.imag, w])
        return c.log_batch(np.asarray(r), np.asarray(self._trans))

    def adjoint(self) -> np.ndarray:
        """Adjoint ``(..., 3, 3)``: ``Ad(T) ξ = Log(T Exp(ξ) T⁻¹)`` for ξ = (vx, vy, ω)."""
        r, t = np.asarray(self._rot), np.asarray(self._trans)
        A = np.zeros((*r.shape, 3, 3))
        A[..., 0, 0] = A[..., 1, 1] = r.real
        A[..., 1, 0] = r.imag
        A[..., 0, 1] = -r.imag
        A[..., 0, 2] = t.imag
        A[..., 1, 2] = -t.real
        A[..., 2, 2] = 1.0
        return A

    def rplus(self, xi: ArrayLike) -> SE2:
        """Body-frame increment ``T ⊕ ξ = T @ Exp(ξ)``."""
        return self @ SE2.exp(xi)

    def lplus(self, xi: ArrayLike) -> SE2:
        """World-frame increment ``ξ ⊕ T = Exp(ξ) @ T``."""
        return SE2.exp(xi) @ self

    def rminus(self, other: SE2) -> np.ndarray:
        """Body-frame difference ``T ⊖ U = Log(U⁻¹ T)``, so ``U.rplus(T.rminus(U))`` is
        ``T`` to rounding (``allclose``; ``==`` is exact)."""
        _same_batch(self, require_se2("other", other))
        return (other.inverse() @ self).log()

    def lminus(self, other: SE2) -> np.ndarray:
        """World-frame difference ``Log(T U⁻¹)``, so ``U.lplus(T.lminus(U))`` is ``T`` to
        rounding (``allclose``)."""
        _same_batch(self, require_se2("other", other))
        return (self @ other.inverse()).log()

    def apply(self, delta: SE2, frame: Frame | str = Frame.BODY) -> SE2:
        """Move this pose by ``delta``, read in ``frame`` (a ``Frame`` or its string).

        - ``"body"``: ``T @ delta``, the delta is expressed in the body frame;
        - ``"world"``: ``delta @ T``, expressed in the world frame (a rotation turns the
          body about the world origin);
        - ``"aligned"``: world axes placed at the body origin: translate along world x/y,
          turn about the body origin: ``(R_Δ R, t + t_Δ)``.
        """
        if type(delta) is not SE2:
            require_se2("delta", delta)
        f = frame if type(frame) is Frame else Frame.parse(frame, "frame")
        try:
            if f is Frame.BODY:
                return self @ delta
            if f is Frame.WORLD:
                return delta @ self
            return SE2._make(delta._rot * self._rot, self._trans + delta._trans)
        except ValueError:
            v.broadcast_shapes(pose=self.shape, delta=delta.shape)  # names the shapes
            raise

    def normalized(self) -> SE2:
        """Rotation projected back onto the unit circle (removes rounding drift)."""
        r = self._rot
        return SE2._make(r / (np.abs(r) if isinstance(r, np.ndarray) else abs(r)), self._trans)

    def allclose(self, other: SE2, atol: float = 1e-9) -> bool:
        """Whether every pose is within ``atol`` (finite, ≥ 0) of ``other`` (broadcast) in
        rotation (unit complex distance) and in translation [m]."""
        _same_batch(self, require_se2("other", other))
        atol = v.tolerance("atol", atol)
        return _close(self._rot, other._rot, atol) and _close(self._trans, other._trans, atol)

    # -- value semantics ------------------------------------------------------------------
    def __eq__(self, other: object) -> Any:
        """Exact equality of the stored values: a ``bool`` for two single poses, else a
        bool array of the broadcast shape (see the class docstring)."""
        if not isinstance(other, SE2):
            return NotImplemented
        r1, r2 = self._rot, other._rot
        if type(r1) is complex and type(r2) is complex:
            return r1 == r2 and self._trans == other._trans
        _same_batch(self, other)
        return np.equal(r1, r2) & np.equal(self._trans, other._trans)

    __ne__ = c.not_equal  # (not ==, elementwise for batches)

    def __hash__(self) -> int:
        """By value, for a single pose; a batch is unhashable (``TypeError``)."""
        if type(self._rot) is not complex:
            raise TypeError(f"a batch of SE2 (shape {self.shape}) is unhashable, as a numpy "
                            "array is; hash single poses")
        return hash((self._rot, self._trans))

    # -- batch protocol -------------------------------------------------------------------
    def __len__(self) -> int:
        if not isinstance(self._rot, np.ndarray):
            raise TypeError("len() of a single SE2 (shape ())")
        return len(self._rot)

    def __getitem__(self, index: Any) -> SE2:
        rot, trans = self._rot, self._trans
        if not (isinstance(rot, np.ndarray) and isinstance(trans, np.ndarray)):
            raise TypeError("a single SE2 (shape ()) cannot be indexed")
        return SE2._make(rot[index], trans[index])

    def __iter__(self) -> Iterator[SE2]:
        for i in range(len(self)):
            yield self[i]

    def __repr__(self) -> str:
        if not isinstance(self._rot, np.ndarray):
            return f"SE2(x={self.x!r}, y={self.y!r}, theta={self.theta!r})"
        with np.printoptions(precision=6, threshold=8, edgeitems=2):
            xyt = np.array2string(self.as_xytheta(), separator=", ")
        return f"SE2(shape={self.shape}, xytheta={xyt})"


def require_se2(name: str, value: Any) -> SE2:
    """``value`` if it is an ``SE2``; ``TypeError`` naming ``name`` otherwise."""
    if not isinstance(value, SE2):
        raise TypeError(f"{name} must be an SE2, got {type(value).__name__}")
    return value


def single_pose(name: str, value: Any) -> tuple[complex, complex]:
    """The rotation and translation (Python complex numbers) of one finite, rigid ``SE2``.

    ``TypeError`` naming ``name`` if ``value`` is not an ``SE2``; ``ValueError`` for a
    batch, a non-finite pose, or a rotation off the unit circle by more than
    ``UNIT_TOLERANCE`` (which only unchecked arithmetic makes). The world's check of its
    commands and poses: the wording of each message is this one."""
    if type(value) is not SE2:
        require_se2(name, value)
    r, t = value._rot, value._trans
    if type(r) is not complex or type(t) is not complex:
        raise ValueError(f"{name} must be a single SE2 pose, got an SE2 of shape "
                         f"{value.shape}")
    if not (cmath.isfinite(r) and cmath.isfinite(t)):
        raise ValueError(f"{name} must be finite, got {value}")
    if not abs(abs(r) - 1.0) <= v.UNIT_TOLERANCE:
        v.check_unit(f"{name}'s rotation", r)
    return r, t


def _same_batch(pose: SE2, other: SE2) -> None:
    """``ValueError`` naming both shapes unless the batches of ``pose`` and ``other``
    broadcast (the common case, equal shapes, is one comparison)."""
    shape = other.shape
    if shape and shape != pose.shape:
        v.broadcast_shapes(pose=pose.shape, other=shape)


def _close(a: c.Scalar, b: c.Scalar, atol: float) -> bool:
    return bool(np.all(np.abs(np.asarray(a) - np.asarray(b)) <= atol))


def _points(name: str, p: np.ndarray) -> np.ndarray:
    """Finite float64 points ``(..., 2)`` [m] as complex ``x + iy`` of shape ``(...)``."""
    v.tail_shape(name, p, (2,))
    if not np.isfinite(p).all():
        v.real_array(name, p)  # raises, naming the first non-finite value
    return np.ascontiguousarray(p).view(np.complex128)[..., 0]
