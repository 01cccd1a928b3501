"""Shared helpers for the planar groups: scalar-or-array math (input checks: ``checks``).

The planar groups keep their parameters as complex numbers: a rotation by θ is
``cos θ + i sin θ`` and a translation ``(x, y)`` is ``x + i y``. A single element holds
Python ``complex`` values (fast: no numpy call per operation); a batch holds read-only
``complex128`` arrays of one common shape. The formulas of the groups are written once
and work on both, because ``*``, ``+``, ``.conjugate()``, ``.real`` and ``.imag`` mean the
same for a Python complex and for a numpy array. Only transcendental functions need a
dispatch, done here.

The batched exponential and logarithm (``exp_batch``, ``log_batch``) run in chunks of
``CHUNK`` elements through scratch rows reused per thread, so that a large batch allocates
nothing but its results (see "batched kernels" below).
"""

from __future__ import annotations

import math
import os
import threading
import warnings
from typing import Any

import numpy as np

__all__ = [
    "CHUNK",
    "PI",
    "FloatOrArray",
    "Scalar",
    "angle_of",
    "compiled_or_python",
    "complex_to_points",
    "compose_batch",
    "exp_batch",
    "freeze",
    "log_batch",
    "native_module",
    "not_equal",
    "shape_of",
    "stack_parts",
    "unit_from_angle",
    "unit_from_matrix",
]

PI = math.pi
Scalar = complex | np.ndarray  # a single element's part, or a batch of them
FloatOrArray = Any  # a float for a single element, a float64 array of its shape for a batch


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


def not_equal(self: Any, other: object) -> Any:
    """``not (self == other)``, elementwise for batches: the groups' ``__ne__``."""
    equal = self.__eq__(other)
    if equal is NotImplemented:
        return NotImplemented
    return not equal if type(equal) is bool else ~equal


def shape_of(z: Scalar) -> tuple[int, ...]:
    return z.shape if isinstance(z, np.ndarray) else ()


def stack_parts(parts: list[Any], axis: int, dtype: Any = np.complex128) -> np.ndarray:
    """``np.stack(parts, axis)`` for parts of one shape (Python scalars, tuples or arrays):
    along the first axis as one ``np.array`` of the list, which reads Python scalars and
    small arrays ~3–25× faster than ``np.stack`` (a recording stacks 1000 poses a flush)."""
    ndim = np.ndim(parts[0]) + 1
    if axis % ndim == 0:
        return np.array(parts, dtype=dtype)
    return np.stack([np.asarray(p, dtype=dtype) for p in parts], axis=axis)


def native_module() -> Any:
    """``se2sim.lie._native`` (the compiled single-element kernels), or ``None`` where it is
    not built or ``SE2SIM_PURE_PYTHON`` is set (to anything but "", 0, false, no, off)."""
    if os.environ.get("SE2SIM_PURE_PYTHON", "").strip().lower() not in ("", "0", "false",
                                                                          "no", "off"):
        return None
    try:
        from se2sim.lie import _native
    except ImportError:
        return None
    if float("5e-324") * 1.0 == 0.0:  # (at run time: a constant would be folded)
        # a build with -funsafe-math-optimizations links crtfastmath, which makes the whole
        # process flush subnormal numbers to zero when the extension loads (red team)
        warnings.warn("se2sim.lie._native was built with unsafe math: loading it made this "
                      "process flush subnormal numbers to zero; se2sim uses its Python "
                      "formulas (rebuild without -ffast-math / -funsafe-math-optimizations)",
                      RuntimeWarning, stacklevel=3)
        return None
    return _native


def compiled_or_python(compiled: Any, python: Any, agrees: bool, what: str) -> Any:
    """``compiled`` where it gave the Python formulas' bits on its import-time cases, else
    ``python``, warning that ``what`` uses its Python formulas."""
    if agrees:
        return compiled
    warnings.warn("se2sim.lie._native was built with other floating-point rules than "
                  f"Python's (fused multiply-add?): {what} uses its Python formulas",
                  RuntimeWarning, stacklevel=3)
    return python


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


# -- batched kernels --------------------------------------------------------------------------
#
# Written as whole-array expressions, a batch of N poses allocates an N-element temporary
# per step; at N = 10⁵ those are 0.8–1.6 MB each and land on fresh pages whose faults (~4 µs
# each on a VM) make the speed depend on what the allocator did before (0 to 2,300 faults a
# call). ``exp_batch`` and ``log_batch`` instead take CHUNK elements at a time through the
# scratch rows of ``_Scratch``, made once per thread and small enough to stay in the L2
# cache, so a call allocates nothing but its results. Every step is one numpy call with an
# ``out=``, the same call on the same kind of operands as in the whole-array formula that the
# docstring states, so the results are those formulas' bit for bit, whatever the chunking
# (tests/lie/test_batched.py compares them). No step writes over its own input: numpy's
# in-place ufuncs are twice as slow on one-element arrays, and no faster on others. No
# compiled kernel: numpy's own loops are SIMD; what remains is tan (exp), atan2 (log).

CHUNK = 8192  # elements per chunk: 64 KiB per float row, ~0.8 MiB of scratch in all


class _Scratch(threading.local):
    """One thread's scratch rows for the batched kernels, made on its first call."""

    def __init__(self) -> None:
        self.f = np.empty((6, CHUNK))  # float rows
        self.z = np.empty((3, CHUNK), np.complex128)  # complex rows
        self.m = np.empty(CHUNK, np.bool_)


_SCRATCH = _Scratch()


def _pair(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Two contiguous complex results of ``n`` elements, in one allocation.

    One block rather than two: glibc malloc raises its mmap and trim thresholds to the
    largest block freed, and with two blocks of half the size a loop that frees its
    results can be served fresh (page-faulting) memory on every call."""
    rot, trans = np.empty((2, n), np.complex128)
    return rot, trans


def compose_batch(r1: Any, t1: Any, r2: Any, t2: Any) -> tuple[Any, Any]:
    """``(r1 * r2, t1 + r1 * t2)``: the parts of ``(R1, t1)(R2, t2)``, broadcast.

    A batch of more than CHUNK poses is composed into one allocation for both parts, with
    ``out=``: operands of one shape in chunks, so that ``r1 * t2`` is still in the cache
    when ``t1`` is added (each operand read once, each result written once), others in one
    go. Smaller batches take the expression itself. Either way the same two products and
    sum, bit for bit."""
    big1 = type(r1) is np.ndarray and r1.size > CHUNK
    if not (big1 or (type(r2) is np.ndarray and r2.size > CHUNK)):
        return r1 * r2, t1 + r1 * t2
    if big1 and r1.shape == np.shape(t1) == np.shape(r2) == np.shape(t2):
        shape = r1.shape
        rot, trans = _pair(r1.size)
        r1, t1, r2, t2 = (z.reshape(-1) for z in (r1, t1, r2, t2))
        for i in range(0, rot.size, CHUNK):
            j = i + CHUNK
            np.multiply(r1[i:j], r2[i:j], rot[i:j])
            t = np.multiply(r1[i:j], t2[i:j], trans[i:j])
            np.add(t1[i:j], t, t)
        return rot.reshape(shape), trans.reshape(shape)
    shape = np.broadcast_shapes(np.shape(r1), np.shape(r2))
    rot, trans = (z.reshape(shape) for z in _pair(math.prod(shape)))
    np.multiply(r1, r2, rot)
    np.multiply(r1, t2, trans)
    np.add(t1, trans, trans)
    return rot, trans


def exp_batch(xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(rot, trans)`` of ``Exp(ξ)`` for a C-contiguous float64 batch ``xi`` ``(..., 3)``.

    The left Jacobian written with half angles, ``V(ω) v = v · sinc(a) · e^{ia}`` with
    ``a = ω/2``, ``v = vx + i vy``, ``sinc(a) = sin(a)/a``, and ``e^{ia}`` from the tangent
    of its half angle, ``e^{ia} = (1 + i t)² / (1 + t²)``, ``t = tan(a/2)``: numpy's float64
    ``tan`` is SIMD (~1.4 ns, within 1 ulp of libm's here, whatever the angle) where its
    ``sin`` and ``cos`` are scalar libm calls (3–20 ns each, growing with the angle). No
    cancellation anywhere, no dropped Taylor terms::

        t = tan(a / 2);  z = 1 + 1j * t;  d = t * t + 1
        half = (z * z).real / d + 1j * ((z * z).imag / d)
        rot = half * half;  sinc = half.imag / a  (1.0 where |a| < 2⁻²⁷: 1 − a²/6 rounds so)
        trans = v * (half.real * sinc + 1j * (half.imag * sinc))

    Within 3 ulp of the exact values (``tests/lie/test_batched.py`` holds it against sin
    and cos in long double); the single-pose ``SE2.exp`` keeps libm's sin and cos, whose
    poses the world's recordings replay bit for bit.
    """
    shape = xi.shape[:-1]
    flat = xi.reshape(-1, 3)
    n = flat.shape[0]
    rot, trans = _pair(n)
    w = flat[:, 2]
    v = flat[:, :2].view(np.complex128)[:, 0]
    f, zs, m = _SCRATCH.f, _SCRATCH.z, _SCRATCH.m
    for i in range(0, n, CHUNK):
        j = min(i + CHUNK, n)
        k = j - i
        a = np.multiply(w[i:j], 0.5, f[0, :k])
        # (tan into a contiguous row: into z.imag, a strided view, numpy would take its
        # scalar loop, slower and not the same bits)
        t = np.tan(np.multiply(a, 0.5, f[1, :k]), f[4, :k])
        z = zs[0, :k]
        z.real = 1.0
        z.imag = t  # z = 1 + i t
        zz = np.multiply(z, z, zs[1, :k])  # (1 − t²) + 2t i
        d = np.add(np.multiply(t, t, f[1, :k]), 1.0, f[2, :k])  # 1 + t²
        half = zs[2, :k]  # e^{ia}, by parts (as half · sinc below)
        np.divide(zz.real, d, half.real)
        np.divide(zz.imag, d, half.imag)
        np.multiply(half, half, rot[i:j])
        with np.errstate(invalid="ignore"):  # 0 / 0 at a = 0, replaced below
            sinc = np.divide(half.imag, a, f[3, :k])
        tiny = np.less(np.abs(a, f[1, :k]), SINC_IS_ONE, m[:k])
        if np.count_nonzero(tiny):
            sinc[tiny] = 1.0
        # (half · sinc by parts: a float → complex cast of sinc would let numpy pick
        # another multiply loop with the array's size)
        np.multiply(half.real, sinc, z.real)
        np.multiply(half.imag, sinc, z.imag)
        np.multiply(v[i:j], z, trans[i:j])
    return rot.reshape(shape), trans.reshape(shape)


SINC_IS_ONE = 2.0**-27  # |a| below this: sin(a)/a = 1 − a²/6 + … rounds to 1.0 exactly


def log_batch(rot: np.ndarray, trans: np.ndarray) -> np.ndarray:
    """``Log`` ``(..., 3)`` = ``(vx, vy, ω)`` of the poses ``(rot, trans)`` (complex, one shape).

    The half angle without sin or cos. For ``r = c + i s`` with ``m = |r|``: ``ω = atan2(s,
    c)`` in (-π, π], ``a = ω/2``, and ``Log = (t · (α − i a), ω)`` with ``α = a cot a``
    (since ``V(ω)⁻¹ t = t e^{−ia} a / sin a``). The half-angle unit complex ``e^{ia}`` is
    ``(1 + r/m) / |1 + r/m|``, so ``tan a = (s/m) / (1 + c/m) = (1 − c/m) / (s/m)``; taking
    for each ``c`` the form without cancellation::

        m = sqrt(c * c + s * s);  P = |c| / m + 1;  A = |s| / m
        X, Y = (P, A) if c ≥ 0 else (A, P)
        α = |ω| / Y * X * 0.5   (1 where Y == 0, i.e. at ω = 0)

    ``X, Y`` are picked without a branch as ``max(±copysign(P, c), A)``: ``P ≥ 1 ≥ A``
    (at ``c = ±0`` both are 1). Exact for every angle, π included (``α = 0``), and for an
    ``r`` off the unit circle by rounding drift: it is read as ``r / m``, as ``atan2`` reads
    it (down to subnormal angles, where ``A`` rounds as ``ω`` does).
    """
    shape = rot.shape
    r = rot.reshape(-1)
    t = trans.reshape(-1)
    n = r.shape[0]
    out = np.empty((n, 3))
    out_v = out[:, :2].view(np.complex128)[:, 0]
    out_w = out[:, 2]
    f, z, m = _SCRATCH.f, _SCRATCH.z, _SCRATCH.m
    for i in range(0, n, CHUNK):
        j = min(i + CHUNK, n)
        k = j - i
        f0, f1, f2, f3, f4, f5 = f[0, :k], f[1, :k], f[2, :k], f[3, :k], f[4, :k], f[5, :k]
        mk = m[:k]
        c, s = f0, f1
        c[...] = r[i:j].real  # contiguous copies: atan2 is 3× faster on them
        s[...] = r[i:j].imag
        w = np.arctan2(s, c, f2)
        if np.count_nonzero(np.equal(w, -PI, mk)):
            w[mk] = PI
        mag = np.sqrt(np.add(np.multiply(c, c, f3), np.multiply(s, s, f4), f5), f3)
        p = np.add(np.divide(np.abs(c, f4), mag, f5), 1.0, f4)
        x = np.copysign(p, c, f5)  # ±P
        a = np.divide(np.abs(s, f0), mag, f4)  # (c, s, p and m are not needed any more)
        y = np.maximum(np.negative(x, f1), a, out=f3)
        x = np.maximum(x, a, out=f0)
        at_zero = np.count_nonzero(np.equal(y, 0.0, mk))  # Y = 0 where ω = 0: α is 1 there
        if at_zero:
            with np.errstate(invalid="ignore"):  # 0 / 0, replaced below
                ratio = np.divide(np.abs(w, f1), y, f4)
        else:
            ratio = np.divide(np.abs(w, f1), y, f4)
        alpha = np.multiply(ratio, x, f5)
        coef = z[0, :k]
        np.multiply(alpha, 0.5, coef.real)
        np.multiply(w, -0.5, coef.imag)
        if at_zero:
            coef.real[mk] = 1.0
        np.multiply(t[i:j], coef, out_v[i:j])
        out_w[i:j] = w
    return out.reshape(*shape, 3)


def complex_to_points(z: Any) -> np.ndarray:
    """Complex ``x + iy`` back to float64 points ``(..., 2)``."""
    z = np.asarray(z, dtype=np.complex128)
    if z.ndim == 0:
        return np.array([z.real, z.imag])
    return np.ascontiguousarray(z)[..., None].view(np.float64)


def unit_from_matrix(R: np.ndarray) -> Scalar:
    """The nearest unit complex to the rotation block ``R`` (..., 2, 2)."""
    c = 0.5 * (R[..., 0, 0] + R[..., 1, 1])
    s = 0.5 * (R[..., 1, 0] - R[..., 0, 1])
    z = c + 1j * s
    return z / np.abs(z)
