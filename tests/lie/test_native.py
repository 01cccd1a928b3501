"""The compiled single-element kernels (``se2sim.lie._native``) against their Python formulas:
the SE3 compose (``se3._compose_single``) and the SO3 log (``so3._log_single_into``).

``_native.compose`` must give ``_compose_single``'s bits on every input, legal or not (unit
and non-unit quaternions, magnitudes from 1e-300 to 1e300, signed zeros, inf, nan), hand
batches back to the Python path, keep reference counts and memory steady, and fail cleanly
on misuse. The oracle for the values themselves is the 4×4 matrix product (test_se3.py);
here the oracle is the Python formula, operation for operation.
"""

from __future__ import annotations

import gc
import math
import os
import struct
import subprocess
import sys
import tracemalloc

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import se2sim.lie.se3 as se3_module
import se2sim.lie.so3 as so3_module
from se2sim.lie.se3 import SE3, _compose_single
from se2sim.lie.so3 import SO3, _log_single_into

try:
    from se2sim.lie import _native as native
except ImportError:  # test_the_extension_is_built_and_in_use fails and says so
    native = None
else:
    native.bind(SE3)  # as se3 does at import (skipped there under SE2SIM_PURE_PYTHON)

PURE = os.environ.get("SE2SIM_PURE_PYTHON", "") not in ("", "0")
needs_native = pytest.mark.skipif(native is None, reason="se2sim.lie._native is not built")


def raw_pose(a: complex, b: complex, t: tuple[float, float, float]) -> SE3:
    """A single pose with these exact parts, unchecked (as the group's own results are)."""
    T = object.__new__(SE3)
    T._a, T._b, T._t = a, b, t
    return T


def bits(T: SE3) -> bytes:
    """The pose's seven numbers, bit for bit; every nan reads as one pattern (the payload
    of a nan is not a result)."""
    values = [T._a.real, T._a.imag, T._b.real, T._b.imag, *T._t]
    return struct.pack("7d", *(math.nan if math.isnan(x) else x for x in values))


def test_the_extension_is_built_and_in_use() -> None:
    """A checkout installed with ``pip install -e .`` builds it (gcc); where it is missing,
    SE3 @ SE3 and SO3.log fall back to Python, 2.5–4× slower, and this test says so."""
    assert native is not None, "se2sim.lie._native is not built: reinstall, pip install -e ."
    if PURE:
        pytest.skip("SE2SIM_PURE_PYTHON is set")
    assert se3_module.NATIVE, "se2sim.lie._native did not load: reinstall with pip install -e ."
    assert se3_module._compose is native.compose
    assert so3_module.NATIVE and so3_module._log_into is native.log_into


def random_parts(rng: np.random.Generator) -> tuple[complex, complex, tuple[float, ...]]:
    """One draw from the whole input space: mostly unit quaternions and metre-scale
    translations, then non-unit quaternions, extreme magnitudes, signed zeros, inf, nan."""
    kind = rng.integers(6)
    if kind <= 2:
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        t = rng.normal(scale=10.0 ** rng.integers(-3, 4), size=3)
    elif kind == 3:  # anything finite, any scale
        q = rng.normal(size=4) * 10.0 ** rng.integers(-300, 300, size=4)
        t = rng.normal(size=3) * 10.0 ** rng.integers(-300, 300, size=3)
    else:  # specials mixed into ordinary numbers
        specials = np.array([0.0, -0.0, math.inf, -math.inf, math.nan, 1e308, 5e-324, 1.0])
        q = np.where(rng.random(4) < 0.5, rng.choice(specials, 4), rng.normal(size=4))
        t = np.where(rng.random(3) < 0.5, rng.choice(specials, 3), rng.normal(size=3))
    w, x, y, z = (float(c) for c in q)
    return complex(w, x), complex(y, z), tuple(float(c) for c in t)


@needs_native
def test_native_equals_python_bit_for_bit_on_random_input() -> None:
    """20 000 seeded pairs over the whole input space, legal and not."""
    rng = np.random.default_rng(20261215)
    for _ in range(20_000):
        T1 = raw_pose(*random_parts(rng))
        T2 = raw_pose(*random_parts(rng))
        expected = _compose_single(T1, T2)
        got = native.compose(T1, T2)
        assert type(got) is SE3
        assert bits(got) == bits(expected), (T1, T2)


finite = st.floats(allow_nan=False, allow_infinity=False, width=64)


@needs_native
@given(st.lists(finite, min_size=14, max_size=14))
def test_native_equals_python_property(xs: list[float]) -> None:
    T1 = raw_pose(complex(xs[0], xs[1]), complex(xs[2], xs[3]), (xs[4], xs[5], xs[6]))
    T2 = raw_pose(complex(xs[7], xs[8]), complex(xs[9], xs[10]), (xs[11], xs[12], xs[13]))
    assert bits(native.compose(T1, T2)) == bits(_compose_single(T1, T2))


@needs_native
def test_result_is_a_whole_pose() -> None:
    """The C-built object is an ordinary SE3: its matrix is the product's, it hashes, it
    equals the Python result, and the GC tracks it (its slots hold objects)."""
    T1 = SE3.exp([0.1, -0.2, 0.3, 0.4, -0.5, 0.6])
    T2 = SE3.exp([-0.7, 0.2, 0.05, 1.0, 0.3, -2.0])
    T = T1 @ T2
    assert type(T) is SE3
    assert type(T._a) is complex and type(T._b) is complex
    assert type(T._t) is tuple and all(type(c) is float for c in T._t)
    np.testing.assert_allclose(T.as_matrix(), T1.as_matrix() @ T2.as_matrix(), atol=1e-15)
    python = _compose_single(T1, T2)
    assert python == T and hash(python) == hash(T)
    assert gc.is_tracked(T)
    with pytest.raises(AttributeError):
        T.x = 1.0  # type: ignore[misc]


@needs_native
def test_batches_and_other_types_go_back_to_python() -> None:
    """None for anything but two single poses of the bound class; @ then takes its batched
    path (numpy's, rounded in its own order), which agrees with the single compose."""
    single = SE3.exp([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    batch = SE3.stack([single, single.inverse()])
    assert native.compose(single, batch) is None
    assert native.compose(batch, single) is None
    assert native.compose(single, SO3.rot_x(0.1)) is None
    assert native.compose(single, 3.0) is None
    assert native.compose(None, single) is None
    out = single @ batch
    assert out.shape == (2,)
    assert out[0].allclose(single @ single, atol=1e-15)
    assert out[1].allclose(single @ single.inverse(), atol=1e-15)

    class Sub(SE3):
        __slots__ = ()

    sub = object.__new__(Sub)
    sub._a, sub._b, sub._t = single._a, single._b, single._t
    assert native.compose(sub, single) is None  # exactly the bound class, no subclass


@needs_native
def test_half_built_pose_is_not_read() -> None:
    """An object whose slots are unset (object.__new__(SE3)) is not dereferenced: compose
    hands it back (None) and @ raises Python's AttributeError."""
    empty = object.__new__(SE3)
    single = SE3.identity()
    assert native.compose(empty, single) is None
    assert native.compose(single, empty) is None
    with pytest.raises(AttributeError):
        _ = single @ empty


@needs_native
def test_reference_counts_and_memory_stay_steady() -> None:
    """The inputs' parts keep their reference counts, and 100 000 composes whose results
    are dropped leave no memory behind."""
    T1 = SE3.exp([0.1, -0.2, 0.3, 0.4, -0.5, 0.6])
    T2 = SE3.exp([-0.7, 0.2, 0.05, 1.0, 0.3, -2.0])
    parts = (T1._a, T1._b, T1._t, T2._a, T2._b, T2._t)
    before = [sys.getrefcount(p) for p in parts]
    for _ in range(1000):
        native.compose(T1, T2)
    assert [sys.getrefcount(p) for p in parts] == before
    gc.collect()
    tracemalloc.start()
    try:
        for _ in range(1000):
            native.compose(T1, T2)
        start, _peak = tracemalloc.get_traced_memory()
        for _ in range(100_000):
            native.compose(T1, T2)
        end, _peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert end - start < 10_000, f"{end - start} bytes kept by 100 000 composes"


@needs_native
def test_misuse_is_a_clear_error() -> None:
    with pytest.raises(TypeError, match="2 arguments"):
        native.compose(SE3.identity())
    with pytest.raises(TypeError, match="expected a class"):
        native.bind(3)

    class NoSlots:
        _a = 1

    class OtherSlots:
        __slots__ = ("_a", "_b")

    class Big:
        __slots__ = (*(f"p{i}" for i in range(200)), "_a", "_b", "_t")

    class Borrowed:  # slots of an unrelated class: offsets into Big's layout (red team:
        __slots__ = ()  # a read and write past the object's end, a segfault)
        _a = Big._a
        _b = Big._b
        _t = Big._t

    try:
        for cls, error, match in ((NoSlots, TypeError, "not a __slots__ slot"),
                                  (OtherSlots, AttributeError, "_t"),
                                  (Borrowed, TypeError, "not a __slots__ slot")):
            with pytest.raises(error, match=match):
                native.bind(cls)
            # a failed bind keeps the class bound before it
            T = SE3.exp([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
            assert bits(native.compose(T, T)) == bits(_compose_single(T, T))
    finally:
        native.bind(SE3)


@needs_native
def test_pure_python_switch() -> None:
    """SE2SIM_PURE_PYTHON=1 runs the Python formulas, with the same bits."""
    code = (
        "import struct, se2sim.lie.se3 as m\n"
        "T = m.SE3.exp([0.1, -0.2, 0.3, 0.4, -0.5, 0.6])\n"
        "U = T @ m.SE3.exp([-0.7, 0.2, 0.05, 1.0, 0.3, -2.0]) @ T\n"
        "print(m.NATIVE, struct.pack('7d', U._a.real, U._a.imag, U._b.real, U._b.imag,"
        " *U._t).hex())\n"
    )
    runs = {}
    for value in ("1", "0"):
        env = {**os.environ, "SE2SIM_PURE_PYTHON": value}
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                             text=True, check=True).stdout.split()
        runs[value] = out
    assert runs["1"][0] == "False"
    assert runs["0"][0] == "True"
    assert runs["1"][1] == runs["0"][1]


@needs_native
@pytest.mark.parametrize("extra_allocation", [False, True])
def test_a_bind_inside_compose_does_not_mix_layouts(extra_allocation: bool) -> None:
    """A finalizer run by the cyclic GC while compose makes its result (CPython 3.11) binds
    another class: the result is still a whole SE3 with the right bits (red team: it was
    written at the other class's offsets, or came back as the other class)."""

    class Wide:
        __slots__ = (*(f"_{i:03d}" for i in range(300)), "_a", "_b", "_t")

    class Rebinder:
        def __del__(self) -> None:
            native.bind(Wide)

    T1 = SE3.exp([0.1, -0.2, 0.3, 0.4, -0.5, 0.6])
    T2 = SE3.exp([-0.7, 0.2, 0.05, 1.0, 0.3, -2.0])
    thresholds = gc.get_threshold()
    try:
        gc.collect()
        gc.set_threshold(1)
        cycle = Rebinder()
        cycle.me = cycle  # type: ignore[attr-defined]
        del cycle
        if extra_allocation:
            _ = [0]
        out = native.compose(T1, T2)
    finally:
        gc.set_threshold(*thresholds)
        native.bind(SE3)
    assert type(out) is SE3
    assert bits(out) == bits(_compose_single(T1, T2))


def test_a_build_that_disagrees_is_not_used(monkeypatch: pytest.MonkeyPatch) -> None:
    """At import, se3 checks the compiled compose on 32 fixed pairs: one flipped low bit (as
    a fused multiply-add gives) is enough to fall back to the Python formulas, warning."""

    def off_by_one_ulp(T1: SE3, T2: SE3) -> SE3:
        out = _compose_single(T1, T2)
        assert out is not None
        x, y, z = out._t
        out._t = (math.nextafter(x, math.inf), y, z)
        return out

    assert se3_module._agrees(_compose_single)
    assert not se3_module._agrees(off_by_one_ulp)
    if native is not None:
        assert se3_module._agrees(native.compose)
        monkeypatch.setattr(se3_module, "_agrees", lambda compose: False)
        monkeypatch.delenv("SE2SIM_PURE_PYTHON", raising=False)
        try:
            with pytest.warns(RuntimeWarning, match="Python formulas"):
                assert se3_module._native_compose() is _compose_single
        finally:
            native.bind(SE3)


@pytest.mark.parametrize(("value", "pure"), [("", False), ("0", False), ("false", False),
                                             ("Off", False), ("no", False), ("1", True),
                                             ("yes", True), ("true", True)])
def test_pure_python_switch_values(monkeypatch: pytest.MonkeyPatch, value: str,
                                   pure: bool) -> None:
    monkeypatch.setenv("SE2SIM_PURE_PYTHON", value)
    chosen = se3_module._native_compose()
    if native is not None:
        native.bind(SE3)
        assert (chosen is _compose_single) == pure
    else:
        assert chosen is _compose_single



# -- the SO3 log ----------------------------------------------------------------------------
def log_bits(compose_into: object, a: complex, b: complex) -> tuple[bool, bytes]:
    out = np.full(3, 7.0)
    written = compose_into(a, b, out)  # type: ignore[operator]
    return bool(written), struct.pack("3d", *(math.nan if math.isnan(x) else x for x in out))


def random_quaternion_parts(rng: np.random.Generator) -> tuple[complex, complex]:
    """Unit quaternions near 0, near π (w ≈ ±0), anywhere; non-unit ones of any scale;
    signed zeros, subnormals, inf and nan mixed in."""
    kind = rng.integers(6)
    if kind <= 1:
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
    elif kind == 2:  # angle near 0 or near π
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        half = rng.choice([0.0, 1e-300, 5e-13, 5e-10, np.pi / 2 - 5e-10, np.pi / 2])
        q = np.r_[np.cos(half) * rng.choice([1.0, -1.0]), np.sin(half) * axis]
    elif kind == 3:
        q = rng.normal(size=4) * 10.0 ** rng.integers(-300, 300, size=4)
    else:
        specials = np.array([0.0, -0.0, math.inf, -math.inf, math.nan, 1e308, 5e-324, 1.0])
        q = np.where(rng.random(4) < 0.5, rng.choice(specials, 4), rng.normal(size=4))
    w, x, y, z = (float(c) for c in q)
    return complex(w, x), complex(y, z)


@needs_native
def test_native_log_equals_python_bit_for_bit_on_random_input() -> None:
    """20 000 seeded quaternions: where the C writes (finite parts), its bits are the
    Python formulas'; where it does not, it says so and leaves ``out`` alone."""
    rng = np.random.default_rng(15122026)
    written = 0
    for _ in range(20_000):
        a, b = random_quaternion_parts(rng)
        done, got = log_bits(native.log_into, a, b)
        finite = all(math.isfinite(v) for v in (a.real, a.imag, b.real, b.imag))
        if done:
            written += 1
            assert bits_of_python_log(a, b) == got, (a, b)
        else:
            assert got == struct.pack("3d", 7.0, 7.0, 7.0)
            u2 = a.imag * a.imag + b.real * b.real + b.imag * b.imag
            assert not finite or not math.isfinite(u2) or (u2 == 0.0 and a.real == 0.0)
    assert written > 12_000


def bits_of_python_log(a: complex, b: complex) -> bytes:
    return log_bits(_log_single_into, a, b)[1]


@needs_native
@given(st.lists(finite, min_size=4, max_size=4))
def test_native_log_equals_python_property(xs: list[float]) -> None:
    a, b = complex(xs[0], xs[1]), complex(xs[2], xs[3])
    done, got = log_bits(native.log_into, a, b)
    if done:
        assert got == bits_of_python_log(a, b)
    elif not any(xs):  # q = 0: left to Python, which raises as it always did
        with pytest.raises(ZeroDivisionError):
            bits_of_python_log(a, b)


@needs_native
def test_so3_log_of_real_rotations_is_the_python_formulas() -> None:
    """What users call: SO3.log() of rotations made by the API (exp at hard angles about
    many axes, from_matrix, compositions), in use compiled, bit for bit the formulas."""
    assert so3_module.NATIVE or PURE
    rng = np.random.default_rng(4)
    for _ in range(2000):
        axis = rng.normal(size=3)
        angle = rng.choice([0.0, 1e-12, 1e-9, 0.5, np.pi - 1e-9, np.pi, rng.uniform(0, np.pi)])
        R = SO3.exp(axis / np.linalg.norm(axis) * angle) @ SO3.exp(rng.normal(size=3) * 1e-3)
        want = np.empty(3)
        _log_single_into(R._a, R._b, want)
        assert R.log().tobytes() == want.tobytes()


@needs_native
def test_log_into_misuse_is_a_clear_error() -> None:
    with pytest.raises(TypeError, match="3 arguments"):
        native.log_into(1j, 1j)
    with pytest.raises(TypeError, match="float64 array of 3"):
        native.log_into(1 + 0j, 0j, np.empty(4))
    with pytest.raises(TypeError, match="float64 array of 3"):
        native.log_into(1 + 0j, 0j, np.empty(3, dtype=np.float32))
    with pytest.raises((TypeError, BufferError, ValueError)):
        native.log_into(1 + 0j, 0j, np.empty(6)[::2])  # not contiguous
    frozen = np.empty(3)
    frozen.flags.writeable = False
    with pytest.raises((TypeError, BufferError, ValueError)):
        native.log_into(1 + 0j, 0j, frozen)
    assert native.log_into(1.0, 0j, np.empty(3)) is False  # not an exact complex


def test_a_log_build_that_disagrees_is_not_used(monkeypatch: pytest.MonkeyPatch) -> None:
    """so3 checks the compiled log on fixed hard cases at import; one ulp off (as a fused
    multiply-add gives) and it warns and keeps the Python formulas."""

    class OffByOneUlp:
        @staticmethod
        def log_into(a: complex, b: complex, out: np.ndarray) -> bool:
            _log_single_into(a, b, out)
            out[0] = np.nextafter(out[0], np.inf)
            return True

    monkeypatch.setattr(so3_module, "native_module", lambda: OffByOneUlp)
    with pytest.warns(RuntimeWarning, match="SO3.log uses its Python formulas"):
        assert so3_module._native_log() is _log_single_into
    monkeypatch.setattr(so3_module, "native_module", lambda: None)
    assert so3_module._native_log() is _log_single_into


def test_a_build_that_flushes_subnormals_is_not_used(monkeypatch: pytest.MonkeyPatch) -> None:
    """(Red team: a -funsafe-math-optimizations build links crtfastmath, and loading it sets
    the process to flush subnormals to zero; so3's check cannot see that, as Python flushes
    alike.) native_module() tests a subnormal product after the import and declines."""
    import builtins

    from se2sim.lie import _common

    real_float = builtins.float

    def flushing_float(x: object = 0.0) -> float:
        value = real_float(x)  # type: ignore[arg-type]
        return 0.0 if x == "5e-324" else value

    monkeypatch.delenv("SE2SIM_PURE_PYTHON", raising=False)
    monkeypatch.setattr(_common, "float", flushing_float, raising=False)
    with pytest.warns(RuntimeWarning, match="flush subnormal numbers to zero"):
        assert _common.native_module() is None
    monkeypatch.undo()
    if native is not None and not PURE:
        assert _common.native_module() is native
