"""Benchmark se2sim's SE(2) against spatialmath-python and jaxlie, on the CPU.

Each library is timed in **its own fresh Python process**, as a user's script runs it: the
driver starts ``python benchmarks/bench_se2.py --worker LIB`` for LIB in se2sim,
spatialmath, jaxlie and the copy floor; a worker imports only its library, times its ops and
prints one JSON line. (A process that has run other libraries first has another heap
history, and that changes how fast large arrays are allocated and touched.) The repeats are
rounds: round r runs every library's worker once, so a slow spell of the shared machine
slows all libraries alike; the tables show the medians over the rounds.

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
   poses: too slow for N = 100 000, so measured with a smaller N, stated in the table), the
   minor page faults per call, and the cores each kept busy (process CPU time / wall time:
   jax's XLA runs a large batch on several threads, se2sim and numpy on one), with the
   ratios per core that follow. The **copy floor**: ``np.copyto`` of one N x 4 float64
   array into another, i.e. reading and writing the bytes of one batch of poses (3.2 MB
   each way), in its own worker too. A compose reads two batches and writes one.

In a worker every timing is one ``timeit`` repeat whose number of calls was chosen (by
doubling) so that it lasts 20-40 ms; the calls that chose it also warm the op up. jax runs
in float64 (``jax_enable_x64``), so every library computes in float64. Before any timing a
``--check`` process checks each peer's results against se2sim's (matrices, tangents,
points within 1e-9). Then the goals are printed, each with whether it is met.

Run (the peers are in the ``bench`` extra; a missing one is skipped)::

    pip install -e ".[bench]"
    python benchmarks/bench_se2.py            # full: 15 rounds
    python benchmarks/bench_se2.py --quick    # 3 rounds

This is a benchmark, not a test: it always exits 0 once it has run.
"""

from __future__ import annotations

import argparse
import datetime
import importlib.util
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
import timeit
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata
from typing import Any, NamedTuple

import numpy as np

N = 10**5  # batch size
N_SPATIALMATH = 10**3  # spatialmath batches are Python lists of 3x3 matrices: slow
TOL = 1e-9  # agreement tolerance
TARGET_S = 0.02  # a timed repeat lasts at least this long (and at most about twice)
MISSING = "not installed (pip install -e .[bench])"
ROUNDS, ROUNDS_QUICK = 15, 3

SINGLE_OPS = ("compose", "inverse", "exp", "log", "act")
BATCH_OPS = ("compose", "exp", "log")
POSE_OPS = {"compose", "inverse", "exp"}  # ops that return poses
# The workers: library -> the modules it needs (a worker is skipped if one is missing).
WORKERS = {"se2sim": ("se2sim",), "spatialmath": ("spatialmath",),
           "jaxlie": ("jax", "jaxlie"), "floor": ()}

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


# -- timing (in a worker) -------------------------------------------------------------------
def minor_faults() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt


def time_op(fn: Fn, n: int) -> tuple[float, float, float]:
    """(seconds per pose, minor page faults per call, CPU time / wall time) of one timed
    repeat of ``fn``; the CPU time is the process's, all its threads together.

    The calls per repeat are doubled until a repeat lasts TARGET_S (so the repeat takes
    20-40 ms); those calls also warm ``fn`` up, as a script's first calls do."""
    timer = timeit.Timer(fn)
    number = 1
    while timer.timeit(number) < TARGET_S:
        number *= 2
    faults, cpu = minor_faults(), time.process_time()
    seconds = timer.timeit(number)
    cpu = time.process_time() - cpu
    return seconds / (number * n), (minor_faults() - faults) / number, cpu / seconds


def time_impl(impl: Impl, scale: float) -> dict[str, Any]:
    """Every op of ``impl``: time per pose in units of ``1/scale`` s, faults per call and
    the cores it kept busy (CPU time / wall time)."""
    out: dict[str, Any] = {}
    for op, fn in impl.ops.items():
        t, faults, cores = time_op(fn, impl.n)
        out[op] = {"t": t * scale, "faults": faults, "cores": cores}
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
    from se2sim import SE2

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
    from se2sim import SE2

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
    """np.copyto of one (n, 4) float64 array into another: one batch of poses read and
    written once, into memory allocated (and touched) beforehand."""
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


def build(lib: str) -> tuple[list[Impl], list[Impl]]:
    """The single-pose and batched implementations of ``lib`` (installed, else empty)."""
    xi_a, xi_b = batch_tangents(N)
    if lib == "se2sim":
        return [se2sim_single()], [se2sim_batch(xi_a, xi_b)]
    if lib == "spatialmath":
        sm = import_spatialmath()
        return ([], []) if sm is None else \
            ([spatialmath_single(sm)], [spatialmath_batch(sm, xi_a, xi_b)])
    if lib == "jaxlie":
        jx = import_jax()
        if jx is None:
            return [], []
        jax, jaxlie = jx
        single = [jaxlie_single(jax, jaxlie, mode) for mode in ("per-call", "jit", "eager")]
        return single, [jaxlie_batch(jax, jaxlie, xi_a, xi_b)]
    if lib == "floor":
        return [], [copy_floor(N)]
    raise ValueError(f"no worker {lib!r}; workers: {', '.join(WORKERS)}")


def worker(lib: str) -> dict[str, Any]:
    """One library's timings, in this (fresh) process: {impl name: {op: {t, faults}}} for
    "single" (µs per op) and "batch" (ns per pose)."""
    single, batch = build(lib)
    return {"single": {impl.name: time_impl(impl, 1e6) for impl in single},
            "batch": {impl.name: time_impl(impl, 1e9) for impl in batch}}


# -- agreement (one --check process, before any timing) ------------------------------------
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


def check(libs: list[str]) -> None:
    """Every installed peer's results against se2sim's, printed; exits on a disagreement."""
    single, batch = build("se2sim")
    for lib in libs:
        if lib not in ("se2sim", "floor"):
            s, b = build(lib)
            single += s
            batch += b
    notes = check_agreement(single[0], single[1:], SINGLE_OPS, "single", {})
    notes += check_agreement(batch[0], batch[1:], BATCH_OPS, "batch",
                             {"log": batch_tangents(N)[0]})
    if len(single) == 1:
        print("  no peer installed: nothing to compare")
    else:
        print("  results agree: every peer computes the same poses, tangents and points"
              + (" (within 1e-9 except as noted: there se2sim is exact, the peer is not)"
                 if notes else f" within {TOL:.0e}"))


# -- the driver -----------------------------------------------------------------------------
def installed(lib: str) -> bool:
    return all(importlib.util.find_spec(m) is not None for m in WORKERS[lib])


def run_self(*args: str) -> subprocess.CompletedProcess[str]:
    """This script in a fresh interpreter, with ``args``."""
    return subprocess.run([sys.executable, os.path.abspath(__file__), *args],
                          capture_output=True, text=True, check=False)


Samples = dict[str, dict[str, dict[str, list[float]]]]  # part -> impl -> op -> per round


def run_rounds(libs: list[str], rounds: int) -> dict[str, Samples]:
    """``rounds`` rounds, each running every library's worker once (the order rotates).

    Returns {"t": times, "faults": page faults per call, "cores": CPU / wall time}, every
    round's value kept."""
    found: dict[str, Samples] = {key: {"single": {}, "batch": {}}
                                 for key in ("t", "faults", "cores")}
    for r in range(rounds):
        t0 = time.perf_counter()
        for lib in libs[r % len(libs):] + libs[: r % len(libs)]:
            done = run_self("--worker", lib)
            if done.returncode != 0:
                sys.exit(f"worker {lib} failed:\n{done.stderr}")
            result = json.loads(done.stdout.strip().splitlines()[-1])
            for part, impls in result.items():
                for name, ops in impls.items():
                    for op, m in ops.items():
                        for key, samples in found.items():
                            samples[part].setdefault(name, {}).setdefault(op, []).append(
                                m[key])
        print(f"  round {r + 1}/{rounds}: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return found


def medians(samples: dict[str, dict[str, list[float]]]) -> dict[str, dict[str, float]]:
    return {name: {op: statistics.median(v) for op, v in ops.items()}
            for name, ops in samples.items()}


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


def print_per_op(title: str, values: dict[str, dict[str, float]], spec: str) -> None:
    names = list(values)
    ops = list(dict.fromkeys(op for n in names for op in values[n]))
    print_table(title, ["op", *names],
                [[op, *("-" if op not in values[n] else format(values[n][op], spec)
                        for n in names)] for op in ops])


def print_machine(rounds: int, libs: list[str]) -> None:
    affinity: int | None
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
    print(f"  one fresh process per library and round ({', '.join(libs)}); {rounds} rounds; "
          f"each timing one repeat of >= {TARGET_S * 1e3:.0f} ms; batch N = {N}, "
          f"spatialmath batch N = {N_SPATIALMATH}")


# -- goals ----------------------------------------------------------------------------------
class Goal(NamedTuple):
    text: str
    ok: bool | None  # None: the peer it needs is not installed
    measured: str


def spread(num: list[float], den: list[float]) -> str:
    """The per-round range of the ratio num / den (both from the same round's workers)."""
    ratios = [a / b for a, b in zip(num, den, strict=True)]
    return f"per round {min(ratios):.2f}–{max(ratios):.2f}×"


def goals(single: dict[str, dict[str, float]], batch: dict[str, dict[str, float]],
          floor: float, samples: Samples) -> list[Goal]:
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
    ratio = b["compose"] / floor
    out.append(Goal("batched compose <= 2.5× copy floor", ratio <= 2.5,
                    f"{ratio:.2f}× ({fmt(b['compose'])} vs {fmt(floor)} ns; " + spread(
                        samples["batch"]["se2sim"]["compose"],
                        samples["batch"]["copy floor"]["copy"]) + ")"))
    for op in ("exp", "log"):
        jit = batch.get("jaxlie jit", {}).get(op)
        out.append(Goal(f"batched {op} >= 2× faster than jaxlie jit",
                        None if jit is None else jit / b[op] >= 2.0,
                        "-" if jit is None else f"{jit / b[op]:.2f}× ({fmt(b[op])} vs "
                        f"{fmt(jit)} ns; " + spread(samples["batch"]["jaxlie jit"][op],
                                                    samples["batch"]["se2sim"][op]) + ")"))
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
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help=f"{ROUNDS_QUICK} rounds instead of {ROUNDS}")
    parser.add_argument("--rounds", type=int, help="this many rounds")
    parser.add_argument("--worker", choices=list(WORKERS),
                        help="(internal) time one library in this process, print JSON")
    parser.add_argument("--check", nargs="*", metavar="LIB",
                        help="(internal) check the peers' results against se2sim's")
    args = parser.parse_args()
    if args.worker:
        print(json.dumps(worker(args.worker)))
        return
    if args.check is not None:
        check(args.check)
        return

    rounds = args.rounds or (ROUNDS_QUICK if args.quick else ROUNDS)
    libs = [lib for lib in WORKERS if installed(lib)]
    print_machine(rounds, libs)
    for lib in WORKERS:
        if lib not in libs:
            print(f"  {lib}: {MISSING}; skipped")

    print("\nAgreement with se2sim (checked before timing, in one process)")
    done = run_self("--check", *libs)
    print(done.stdout, end="")
    if done.returncode != 0:
        sys.exit(done.stderr)

    found = run_rounds(libs, rounds)
    times = found["t"]
    t_single, t_batch = medians(times["single"]), medians(times["batch"])
    print_results("Single pose", "µs per op", SINGLE_OPS, t_single)
    floor = t_batch.pop("copy floor")["copy"]
    print_results(f"Batched, N = {N} unless stated", "ns per pose", BATCH_OPS, t_batch)
    print_per_op("Minor page faults per call (batched; median)",
                 medians(found["faults"]["batch"]), ".0f")
    cores = medians(found["cores"]["batch"])
    print_per_op("Cores kept busy: CPU time / wall time (batched; median)", cores, ".2f")
    print_table("Batched, per core: CPU time per pose, peer / se2sim (median)",
                ["op", *(f"{n} / se2sim" for n in t_batch if n != "se2sim")],
                [[op, *(fmt(t_batch[n][op] * cores[n][op]
                            / (t_batch["se2sim"][op] * cores["se2sim"][op])) + "×"
                        for n in t_batch if n != "se2sim")] for op in BATCH_OPS])
    print(f"\n  copy floor: np.copyto of one N x 4 float64 array into another (one batch of "
          f"poses read and written once): {fmt(floor)} ns per pose")
    print(f"  batched compose / copy floor = {t_batch['se2sim']['compose'] / floor:.2f}× "
          "(compose reads two batches and writes one: 1.5 floors of traffic at the least)")

    print_goals(goals(t_single, t_batch, floor, times))


if __name__ == "__main__":
    main()
