"""Benchmark se2sim's SE(2) against spatialmath-python and jaxlie, on the CPU.

One run measures and prints:

1. Single pose, µs per op: compose, inverse, exp, log and act on a point, for se2sim,
   spatialmath-python (``SE2`` objects) and jaxlie three ways: "per-call" (``jaxlie.SE2``
   methods called directly, as a user would; note that jaxlie itself wraps every public
   method in ``jdc.jit``, so this is one cached jitted call per op, not op-by-op
   dispatch), "jit" (each op inside ``jax.jit``, called on device arrays and jaxlie
   objects built beforehand) and "eager" (``jax.disable_jit()``: truly unjitted, every
   jnp primitive dispatched on its own). jax results are waited for with
   ``jax.block_until_ready``.
2. Batched, ns per pose for N = 100 000 poses: compose, exp, log for se2sim, jaxlie
   after ``jax.jit`` (jaxlie's native leading batch axis), spatialmath (a Python list of
   poses: too slow for N = 100 000, so measured with a smaller N, stated in the table) and
   a floor: ``np.copyto`` of one N x 4 float64 array, i.e. the bytes of one batch of poses.
   (A compose reads two batches and writes one, so it moves about three floors' worth.)

Every number is the median over repeats of ``timeit`` (the number of calls per repeat is
chosen so a repeat lasts 20-40 ms), as the machine may be shared and noisy; the repeats
of all libraries are interleaved, so a slow spell slows them alike. jax runs in
float64 (``jax_enable_x64``), so every library computes in float64. Before timing, each
peer's results are checked against se2sim's (matrices, tangents, points within 1e-9).
Then the goals are printed, each with whether it is met.

Run (the peers are in the ``bench`` extra; a missing one is skipped)::

    pip install -e ".[bench]"
    python benchmarks/bench_se2.py            # full: 15 repeats per timing
    python benchmarks/bench_se2.py --quick    # 3 repeats per timing

This is a benchmark, not a test: it always exits 0 once it has run.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import statistics
import sys
import timeit
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata
from typing import Any, NamedTuple

import numpy as np

from se2sim import SE2

N = 10**5  # batch size
N_SPATIALMATH = 10**3  # spatialmath batches are Python lists of 3x3 matrices: slow
TOL = 1e-9  # agreement tolerance
TARGET_S = 0.02  # a repeat lasts at least this long (and at most about twice)
MISSING = "not installed (pip install -e .[bench])"

SINGLE_OPS = ("compose", "inverse", "exp", "log", "act")
BATCH_OPS = ("compose", "exp", "log")
POSE_OPS = {"compose", "inverse", "exp"}  # ops that return poses

# Single-pose inputs: T, U = (x, y, θ); XI = (vx, vy, ω); P a point.
T_XYT = (1.0, 2.0, 0.3)
U_XYT = (-0.7, 0.4, 1.1)
XI = (0.5, -1.2, 0.8)
P = (1.0, 2.0)

Fn = Callable[[], Any]


@dataclass
class Impl:
    """One library's ops (zero-argument callables) and how to read its results."""

    name: str
    ops: dict[str, Fn]
    to_matrix: Callable[[Any], np.ndarray]  # a pose (or batch) -> (..., 3, 3)
    n: int = 1  # poses per call


# -- timing ---------------------------------------------------------------------------------
def calls_per_repeat(timer: timeit.Timer) -> int:
    """Doubling calls until one repeat lasts TARGET_S, so a repeat takes 20-40 ms."""
    number = 1
    while timer.timeit(number) < TARGET_S:
        number *= 2
    return number


def time_all(impls: list[Impl], repeats: int, scale: float) -> dict[str, dict[str, float]]:
    """Median time per pose of every op of every impl, in units of ``1/scale`` seconds.

    The repeats are interleaved (round r times every impl and op once), so that a slow
    spell of the shared machine hits all libraries alike and the ratios stay fair.
    """
    jobs = {}
    for impl in impls:
        for op, fn in impl.ops.items():
            timer = timeit.Timer(fn)
            jobs[impl.name, op] = (timer, calls_per_repeat(timer), impl.n)
    samples: dict[tuple[str, str], list[float]] = {key: [] for key in jobs}
    for _ in range(repeats):
        for key, (timer, number, n) in jobs.items():
            samples[key].append(timer.timeit(number) * scale / (number * n))
    out: dict[str, dict[str, float]] = {impl.name: {} for impl in impls}
    for (name, op), values in samples.items():
        out[name][op] = statistics.median(values)
    return out


# -- the libraries --------------------------------------------------------------------------
def import_spatialmath() -> Any:
    try:
        from spatialmath import SE2 as SM_SE2
    except ImportError:
        return None
    return SM_SE2


def import_jax() -> Any:
    try:
        import jax
        import jaxlie
    except ImportError:
        return None
    jax.config.update("jax_enable_x64", True)
    return jax, jaxlie


def se2sim_single() -> Impl:
    T, U = SE2.from_xytheta(*T_XYT), SE2.from_xytheta(*U_XYT)
    xi, p = np.array(XI), np.array(P)
    ops = {
        "compose": lambda: T @ U,
        "inverse": T.inverse,
        "exp": lambda: SE2.exp(xi),
        "log": T.log,
        "act": lambda: T @ p,
    }
    return Impl("se2sim", ops, SE2.as_matrix)


def se2sim_batch(xi_a: np.ndarray, xi_b: np.ndarray) -> Impl:
    A, B = SE2.exp(xi_a), SE2.exp(xi_b)
    ops = {"compose": lambda: A @ B, "exp": lambda: SE2.exp(xi_a), "log": A.log}
    return Impl("se2sim", ops, SE2.as_matrix, len(xi_a))


def spatialmath_single(SM_SE2: Any) -> Impl:
    T, U = SM_SE2(*T_XYT), SM_SE2(*U_XYT)
    xi, p = np.array(XI), np.array(P)
    ops = {
        "compose": lambda: T * U,
        "inverse": T.inv,
        "exp": lambda: SM_SE2.Exp(xi),
        "log": lambda: T.log(twist=True),
        "act": lambda: T * p,
    }
    return Impl("spatialmath", ops, lambda X: np.array(X.A))


def spatialmath_batch(SM_SE2: Any, xi_a: np.ndarray, xi_b: np.ndarray) -> Impl:
    xi_a, xi_b = xi_a[:N_SPATIALMATH], xi_b[:N_SPATIALMATH]
    A, B = SM_SE2.Exp(list(xi_a)), SM_SE2.Exp(list(xi_b))
    ops = {
        "compose": lambda: A * B,
        "exp": lambda: SM_SE2.Exp(list(xi_a)),
        "log": lambda: A.log(twist=True),
    }
    return Impl(f"spatialmath (N={len(xi_a)})", ops, lambda X: np.array(X.A), len(xi_a))


def jaxlie_ops(jax: Any, jaxlie: Any, jit: bool) -> dict[str, Callable[..., Any]]:
    """jaxlie's ops as functions of their inputs, jitted or not."""
    ops: dict[str, Callable[..., Any]] = {
        "compose": lambda a, b: a @ b,
        "inverse": lambda a: a.inverse(),
        "exp": jaxlie.SE2.exp,
        "log": lambda a: a.log(),
        "act": lambda a, p: a @ p,
    }
    return {k: jax.jit(f) for k, f in ops.items()} if jit else ops


def blocking(jax: Any, f: Callable[..., Any], *args: Any) -> Fn:
    """``f(*args)``, waiting until every leaf of the result is computed."""
    return lambda: jax.block_until_ready(f(*args))


def eagerly(jax: Any, fn: Fn) -> Fn:
    """``fn`` with jit disabled, jaxlie's own ``jdc.jit`` on its methods included."""

    def run() -> Any:
        with jax.disable_jit():
            return fn()

    return run


def jaxlie_single(jax: Any, jaxlie: Any, mode: str) -> Impl:
    """``mode``: "per-call" (methods called directly: jaxlie jits each one itself),
    "jit" (each op inside ``jax.jit``) or "eager" (``jax.disable_jit``: op by op)."""
    jnp = jax.numpy
    T, U = jaxlie.SE2.from_xy_theta(*T_XYT), jaxlie.SE2.from_xy_theta(*U_XYT)
    xi, p = jnp.asarray(XI, dtype=jnp.float64), jnp.asarray(P, dtype=jnp.float64)
    f = jaxlie_ops(jax, jaxlie, jit=mode == "jit")
    args = {"compose": (T, U), "inverse": (T,), "exp": (xi,), "log": (T,), "act": (T, p)}
    ops = {op: blocking(jax, f[op], *args[op]) for op in SINGLE_OPS}
    if mode == "eager":
        ops = {op: eagerly(jax, fn) for op, fn in ops.items()}
    for op in ops.values():  # compile (jit) / warm up
        op()
    return Impl(f"jaxlie {mode}", ops, lambda X: np.asarray(X.as_matrix()))


def jaxlie_batch(jax: Any, jaxlie: Any, xi_a: np.ndarray, xi_b: np.ndarray) -> Impl:
    jnp = jax.numpy
    xa, xb = jnp.asarray(xi_a), jnp.asarray(xi_b)
    A, B = jax.block_until_ready((jaxlie.SE2.exp(xa), jaxlie.SE2.exp(xb)))
    f = jaxlie_ops(jax, jaxlie, jit=True)
    args = {"compose": (A, B), "exp": (xa,), "log": (A,)}
    ops = {op: blocking(jax, f[op], *args[op]) for op in BATCH_OPS}
    for op in ops.values():
        op()
    return Impl("jaxlie jit", ops, lambda X: np.asarray(X.as_matrix()), len(xi_a))


def copy_floor(n: int) -> Impl:
    """np.copyto of one (n, 4) float64 array: the bytes of one batch of poses."""
    src = np.random.default_rng(1).random((n, 4))
    dst = np.empty_like(src)
    return Impl("copy floor", {"copy": lambda: np.copyto(dst, src)}, np.asarray, n)


def batch_tangents(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Two (n, 3) tangents, ω in (-π, π) so that Log(Exp(ξ)) = ξ."""
    rng = np.random.default_rng(0)

    def draw() -> np.ndarray:
        xi = rng.normal(size=(n, 3))
        xi[:, 2] = rng.uniform(-np.pi, np.pi, n) * (1.0 - 1e-9)
        return xi

    return draw(), draw()


# -- agreement ------------------------------------------------------------------------------
def canonical(impl: Impl, op: str) -> np.ndarray:
    """``op``'s result as float64: poses as (..., 3, 3) matrices, else flat arrays."""
    out = impl.ops[op]()
    return impl.to_matrix(out) if op in POSE_OPS else np.asarray(out, dtype=np.float64)


def per_pose_error(got: np.ndarray, want: np.ndarray) -> np.ndarray:
    """max |got − want| of each pose of a batch."""
    return np.abs(got - want).reshape(len(want), -1).max(axis=1)


def explain(peer: Impl, op: str, want: np.ndarray, got: np.ndarray, exact: np.ndarray) -> str:
    """Why ``peer`` differs from se2sim on ``op``, judged against the ``exact`` result.

    Exits when se2sim is not the accurate one: then the two would not be comparable.
    """
    e_ref = per_pose_error(want, exact)
    e_peer = per_pose_error(got, exact)
    if e_ref.max() > TOL:
        sys.stdout.flush()
        sys.exit(f"{peer.name} {op}: se2sim is off the exact result by {e_ref.max():.1e}")
    i = int(np.argmax(e_peer))
    return (
        f"{op}: {peer.name} differs on {int((e_peer > TOL).sum())} of {len(exact)} poses "
        f"by up to {e_peer[i]:.1e} (worst at ω = {exact[i, 2]:.1e} rad); against the exact "
        f"tangent (log of Exp(ξ) is ξ) se2sim errs by {e_ref.max():.1e}: {peer.name} loses "
        "precision there (it is the same computation, so the timings stay comparable)"
    )


def check_agreement(ref: Impl, peers: list[Impl], ops: tuple[str, ...], what: str,
                    exact: dict[str, np.ndarray]) -> int:
    """Print whether each peer's results match se2sim's within TOL; return the notes' count.

    A peer's batch may be a prefix of se2sim's. A mismatch is allowed only where an exact
    result (``exact[op]``) shows se2sim right and the peer inexact; otherwise exit.
    """
    n_notes = 0
    for peer in peers:
        agree, notes, worst = [], [], 0.0
        for op in ops:
            want = canonical(ref, op)[: peer.n] if ref.n > 1 else canonical(ref, op)
            got = canonical(peer, op).reshape(want.shape)
            err = float(np.max(np.abs(got - want)))
            if err <= TOL:
                agree.append(op)
                worst = max(worst, err)
            elif op in exact:
                notes.append(explain(peer, op, want, got, exact[op][: peer.n]))
            else:
                sys.stdout.flush()
                sys.exit(f"{peer.name} {op} disagrees with se2sim by {err:.1e} > {TOL:.0e}")
        print(f"  {what:6s} {peer.name:24s} agrees with se2sim on {', '.join(agree)}: "
              f"max |diff| = {worst:.1e} <= {TOL:.0e}")
        for note in notes:
            print(f"  {'':6s} {'':24s} {note}")
        n_notes += len(notes)
    return n_notes


# -- printing -------------------------------------------------------------------------------
def fmt(x: float | None) -> str:
    if x is None:
        return "-"
    if x >= 100:
        return f"{x:.0f}"
    return f"{x:.1f}" if x >= 10 else f"{x:.2f}"


def print_table(title: str, header: list[str], rows: list[list[str]]) -> None:
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    print(f"\n{title}")
    for r in [header, *rows]:
        print("  " + "  ".join(c.ljust(w) if i == 0 else c.rjust(w)
                               for i, (c, w) in enumerate(zip(r, widths, strict=True))))


def print_results(title: str, unit: str, ops: tuple[str, ...],
                  times: dict[str, dict[str, float]]) -> None:
    """A table of times and one of ratios ``peer / se2sim``."""
    names = list(times)
    print_table(f"{title} [{unit}, median]", ["op", *names],
                [[op, *(fmt(times[n].get(op)) for n in names)] for op in ops])
    peers = names[1:]
    if peers:
        ref = times["se2sim"]
        print_table(f"{title}: ratios (> 1: se2sim is faster)",
                    ["op", *(f"{n} / se2sim" for n in peers)],
                    [[op, *(fmt(times[n][op] / ref[op]) + "×" for n in peers)] for op in ops])


def print_machine(repeats: int) -> None:
    try:
        affinity = len(os.sched_getaffinity(0))
    except AttributeError:
        affinity = os.cpu_count()
    print(f"se2sim SE(2) benchmark, {datetime.datetime.now():%Y-%m-%d %H:%M}")
    print(f"  python {platform.python_version()}, numpy {np.__version__}, "
          f"{platform.machine()}, cpu_count {os.cpu_count()} (usable {affinity})")
    for pkg in ("spatialmath-python", "jax", "jaxlie"):
        try:
            print(f"  {pkg} {metadata.version(pkg)}")
        except metadata.PackageNotFoundError:
            print(f"  {pkg}: {MISSING}")
    if os.environ.get("OPENBLAS_CORETYPE"):
        print(f"  OPENBLAS_CORETYPE={os.environ['OPENBLAS_CORETYPE']}")
    print(f"  {repeats} repeats per timing, each >= {TARGET_S * 1e3:.0f} ms; "
          f"batch N = {N}, spatialmath batch N = {N_SPATIALMATH}")


# -- goals ----------------------------------------------------------------------------------
class Goal(NamedTuple):
    text: str
    ok: bool | None  # None: the peer it needs is not installed
    measured: str


def goals(single: dict[str, dict[str, float]], batch: dict[str, dict[str, float]],
          floor: float) -> list[Goal]:
    """The performance goals, judged on the medians."""
    s, b = single["se2sim"], batch["se2sim"]
    out = [
        Goal("single compose <= 1 µs", s["compose"] <= 1.0, f"{s['compose']:.2f} µs"),
        Goal("single exp <= 2 µs", s["exp"] <= 2.0, f"{s['exp']:.2f} µs"),
        Goal("single log <= 2 µs", s["log"] <= 2.0, f"{s['log']:.2f} µs"),
    ]
    for peer in ("spatialmath", "jaxlie per-call"):
        for op in ("compose", "exp", "log"):
            ratio = single[peer][op] / s[op] if peer in single else None
            out.append(Goal(f"single {op} >= 5× faster than {peer}",
                            None if ratio is None else ratio >= 5.0,
                            "-" if ratio is None else f"{ratio:.1f}×"))
    out.append(Goal("batched compose <= 4× copy floor", b["compose"] <= 4 * floor,
                    f"{b['compose'] / floor:.1f}× ({fmt(b['compose'])} vs {fmt(floor)} ns)"))
    for op in ("exp", "log"):
        jit = batch.get("jaxlie jit", {}).get(op)
        out.append(Goal(f"batched {op} faster than jaxlie jit",
                        None if jit is None else b[op] < jit,
                        "-" if jit is None else f"{fmt(b[op])} vs {fmt(jit)} ns "
                        f"(jaxlie jit / se2sim = {jit / b[op]:.2f}×)"))
    return out


def print_goals(results: list[Goal]) -> None:
    print("\nGoals")
    width = max(len(t) for t, _, _ in results)
    for text, ok, measured in results:
        verdict = "skipped (peer not installed)" if ok is None else ("met" if ok else "NOT MET")
        print(f"  {text:{width}s}  {verdict:8s}  {measured}")
    met = sum(ok is True for _, ok, _ in results)
    print(f"  {met}/{sum(ok is not None for _, ok, _ in results)} goals met")


# -- main -----------------------------------------------------------------------------------
def build(xi_a: np.ndarray, xi_b: np.ndarray) -> tuple[list[Impl], list[Impl]]:
    """The single-pose and batched implementations of every installed library."""
    single, batch = [se2sim_single()], [se2sim_batch(xi_a, xi_b)]
    sm = import_spatialmath()
    if sm is None:
        print(f"  spatialmath-python: {MISSING}; skipped")
    else:
        single.append(spatialmath_single(sm))
    jx = import_jax()
    if jx is None:
        print(f"  jax / jaxlie: {MISSING}; skipped")
    else:
        single += [jaxlie_single(*jx, mode) for mode in ("per-call", "jit", "eager")]
        batch.append(jaxlie_batch(*jx, xi_a, xi_b))
    if sm is not None:
        batch.append(spatialmath_batch(sm, xi_a, xi_b))
    return single, batch


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="3 repeats instead of 15")
    repeats = 3 if parser.parse_args().quick else 15

    print_machine(repeats)
    xi_a, xi_b = batch_tangents(N)
    single, batch = build(xi_a, xi_b)

    print("\nAgreement with se2sim (checked before timing)")
    notes = check_agreement(single[0], single[1:], SINGLE_OPS, "single", {})
    notes += check_agreement(batch[0], batch[1:], BATCH_OPS, "batch", {"log": xi_a})
    if len(single) == 1:
        print("  no peer installed: nothing to compare")
    else:
        print("  results agree: every peer computes the same poses, tangents and points"
              + (" (within 1e-9 except as noted: there se2sim is exact, the peer is not)"
                 if notes else f" within {TOL:.0e}"))

    t_single = time_all(single, repeats, 1e6)
    print_results("Single pose", "µs per op", SINGLE_OPS, t_single)

    t_batch = time_all([*batch, copy_floor(N)], repeats, 1e9)
    floor = t_batch.pop("copy floor")["copy"]
    print_results(f"Batched, N = {N} unless stated", "ns per pose", BATCH_OPS, t_batch)
    print(f"\n  copy floor: np.copyto of one N x 4 float64 array (one batch of poses): "
          f"{fmt(floor)} ns per pose")
    print(f"  batched compose / copy floor = {t_batch['se2sim']['compose'] / floor:.1f}× "
          "(compose reads two batches and writes one: ~3 floors of traffic)")

    print_goals(goals(t_single, t_batch, floor))


if __name__ == "__main__":
    main()
