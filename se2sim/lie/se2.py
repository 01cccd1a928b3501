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

import math
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from se2sim.lie import _common as c
from se2sim.lie._common import FloatOrArray
from se2sim.lie.frame import Frame
from se2sim.lie.so2 import SO2


class SE2:
    """A planar pose (rigid motion), or a batch of them with a numpy-style ``shape``.

    Immutable; operations return new objects and broadcast like numpy. A single pose has
    ``shape == ()``; ``x``, ``y``, ``theta`` are then floats, else arrays of ``shape``.
    """

    __slots__ = ("_rot", "_trans")
    _rot: c.Scalar
    _trans: c.Scalar

    def __init__(self, params: ArrayLike) -> None:
        """From parameters ``(..., 4)`` = ``(cos θ, sin θ, x, y)``; ``|(cos, sin)| = 1`` ± 1e-9."""
        p = c.as_float_array("params", params)
        c.check_shape("params", p, (4,))
        rot = c.freeze(p[..., 0] + 1j * p[..., 1])
        c.check_unit("params[..., :2]", rot)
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
        """The identity pose; ``shape`` makes a batch of them."""
        if shape == ():
            return cls._make(1.0 + 0j, 0j)
        return cls._make(np.ones(shape, np.complex128), np.zeros(shape, np.complex128))

    @classmethod
    def from_xytheta(cls, x: ArrayLike, y: ArrayLike, theta: ArrayLike) -> SE2:
        """Pose at ``(x, y)`` [m] with heading ``theta`` [rad]; arrays broadcast to a batch."""
        x = c.float_or_array("x", x)
        y = c.float_or_array("y", y)
        theta = c.float_or_array("theta", theta)
        if isinstance(x, float) and isinstance(y, float) and isinstance(theta, float):
            return cls._make(c.unit_from_angle(theta), complex(x, y))
        try:
            x, y, theta = np.broadcast_arrays(x, y, theta)
        except ValueError:
            shapes = ", ".join(f"{n} {np.shape(v)}" for n, v in (("x", x), ("y", y),
                                                                  ("theta", theta)))
            raise ValueError(f"x, y and theta do not broadcast together: {shapes}") from None
        return cls._make(c.unit_from_angle(theta), x + 1j * y)

    @classmethod
    def from_rotation_translation(cls, rotation: SO2, translation: ArrayLike) -> SE2:
        """From an ``SO2`` and translations ``(..., 2)`` [m], broadcast together."""
        if not isinstance(rotation, SO2):
            raise TypeError(f"rotation must be an SO2, got {type(rotation).__name__}")
        t = c.as_float_array("translation", translation)
        c.check_shape("translation", t, (2,))
        rot, trans = np.broadcast_arrays(np.asarray(rotation._z), t[..., 0] + 1j * t[..., 1])
        return cls._make(rot, trans)

    @classmethod
    def from_matrix(cls, M: ArrayLike, atol: float = 1e-9) -> SE2:
        """From homogeneous matrices ``(..., 3, 3)``.

        Checks the shape, finiteness, the last row ``(0, 0, 1)``, ``det R = +1`` and
        ``|RᵀR − I| ≤ atol``; the rotation is then projected exactly onto SO(2).
        """
        atol = c.check_tolerance(atol)
        A = c.as_float_array("M", M)
        c.check_shape("M", A, (3, 3))
        row_err = float(np.max(np.abs(A[..., 2, :] - (0.0, 0.0, 1.0)), initial=0.0))
        if row_err > atol:
            raise ValueError(f"M's last row is not (0, 0, 1): off by {row_err:.1e} > {atol:.0e}")
        R = A[..., :2, :2]
        c.check_rotation_block("M[..., :2, :2]", R, atol)
        return cls._make(c.unit_from_matrix(R), A[..., 0, 2] + 1j * A[..., 1, 2])

    @classmethod
    def trans(cls, x: ArrayLike, y: ArrayLike) -> SE2:
        """Pure translation by ``(x, y)`` [m] (the lecture's T_t)."""
        return cls.from_xytheta(x, y, 0.0)

    @classmethod
    def trans_x(cls, d: ArrayLike) -> SE2:
        """Translation by ``d`` [m] along x (the lecture's T_x(d))."""
        return cls.from_xytheta(d, 0.0, 0.0)

    @classmethod
    def trans_y(cls, d: ArrayLike) -> SE2:
        """Translation by ``d`` [m] along y (the lecture's T_y(d))."""
        return cls.from_xytheta(0.0, d, 0.0)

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
                c.as_float_array("xi", xi)
            if arr.shape != (3,):
                arr = np.ascontiguousarray(c.as_float_array("xi", arr))  # (a complex view)
                c.check_shape("xi", arr, (3,))
                return cls._make(*c.exp_batch(arr))
            vx, vy, w = arr.tolist()
        if not (math.isfinite(vx) and math.isfinite(vy) and math.isfinite(w)):
            raise ValueError(f"xi must be finite, got {xi!r}")
        # Inline single-pose path (the formulas of c.exp_batch, no calls).
        a = 0.5 * w
        sin_a = math.sin(a)
        half = complex(math.cos(a), sin_a)
        out = object.__new__(cls)
        out._rot = half * half
        out._trans = complex(vx, vy) * half * (sin_a / a if a != 0.0 else 1.0)
        return out

    @classmethod
    def stack(cls, poses: Sequence[SE2], axis: int = 0) -> SE2:
        """Stack poses of one shape into a batch along a new ``axis`` (e.g. a trajectory)."""
        if len(poses) == 0:
            raise ValueError("poses must not be empty")
        rot = np.stack([np.asarray(T._rot) for T in poses], axis=axis)
        trans = np.stack([np.asarray(T._trans) for T in poses], axis=axis)
        return cls._make(rot, trans)

    @staticmethod
    def interpolate(T0: SE2, T1: SE2, t: ArrayLike) -> SE2:
        """Geodesic ``T0 @ Exp(t · Log(T0⁻¹ T1))`` for ``t`` in [0, 1] (array ``t`` batches)."""
        _se2("T0", T0)
        _se2("T1", T1)
        tt = c.float_or_array("t", t)
        if np.any(np.asarray(tt) < 0.0) or np.any(np.asarray(tt) > 1.0):
            raise ValueError(f"t must lie in [0, 1], got {tt}")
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
            return SE2._make(*c.compose_batch(self._rot, self._trans, other._rot, other._trans))
        if isinstance(other, SO2):
            raise TypeError("SE2 @ SO2 is ambiguous; use SE2.from_rotation_translation")
        p = np.asarray(other, dtype=np.float64)
        if p.shape == (2,) and not isinstance(self._rot, np.ndarray):
            px, py = p.tolist()
            q = self._rot * complex(px, py) + self._trans
            return np.array([q.real, q.imag])
        z = c.points_to_complex("points", p)
        return c.complex_to_points(self._rot * z + self._trans)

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
        return (_se2("other", other).inverse() @ self).log()

    def lminus(self, other: SE2) -> np.ndarray:
        """World-frame difference ``Log(T U⁻¹)``, so ``U.lplus(T.lminus(U))`` is ``T`` to
        rounding (``allclose``)."""
        return (self @ _se2("other", other).inverse()).log()

    def apply(self, delta: SE2, frame: Frame | str = Frame.BODY) -> SE2:
        """Move this pose by ``delta``, read in ``frame`` (a ``Frame`` or its string).

        - ``"body"``: ``T @ delta``, the delta is expressed in the body frame;
        - ``"world"``: ``delta @ T``, expressed in the world frame (a rotation turns the
          body about the world origin);
        - ``"aligned"``: world axes placed at the body origin: translate along world x/y,
          turn about the body origin: ``(R_Δ R, t + t_Δ)``.
        """
        if type(delta) is not SE2:
            _se2("delta", delta)
        f = frame if type(frame) is Frame else Frame.parse(frame, "frame")
        if f is Frame.BODY:
            return self @ delta
        if f is Frame.WORLD:
            return delta @ self
        return SE2._make(delta._rot * self._rot, self._trans + delta._trans)

    def normalized(self) -> SE2:
        """Rotation projected back onto the unit circle (removes rounding drift)."""
        r = self._rot
        return SE2._make(r / (np.abs(r) if isinstance(r, np.ndarray) else abs(r)), self._trans)

    def allclose(self, other: SE2, atol: float = 1e-9) -> bool:
        """Whether every pose is within ``atol`` of ``other`` in rotation (unit complex
        distance) and in translation [m]."""
        _se2("other", other)
        return c.allclose(self._rot, other._rot, atol) and c.allclose(
            self._trans, other._trans, atol
        )

    # -- value semantics ------------------------------------------------------------------
    def __eq__(self, other: object) -> bool:
        """Exact equality: the same shape and bit-equal parts (``allclose`` for a
        tolerance). A batch compares as a whole (one bool)."""
        if not isinstance(other, SE2):
            return NotImplemented
        return c.parts_equal(self._rot, other._rot) and c.parts_equal(self._trans,
                                                                      other._trans)

    def __hash__(self) -> int:
        return hash((c.parts_key(self._rot), c.parts_key(self._trans)))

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


def _se2(name: str, value: Any) -> SE2:
    """``value`` if it is an ``SE2``; ``TypeError`` naming the argument otherwise."""
    if not isinstance(value, SE2):
        raise TypeError(f"{name} must be an SE2, got {type(value).__name__}")
    return value
