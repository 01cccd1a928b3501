"""Benchmark se2sim's SO(3) and SE(3) against spatialmath-python, scipy and jaxlie, on the CPU.

As ``bench_se2.py``: each library is timed in **its own fresh Python process** (the driver
runs ``python benchmarks/bench_se3.py --worker LIB``; a worker imports only its library and
prints one JSON line), in rounds (round r runs every worker once, so a slow spell of the
shared machine slows all alike), and the tables show medians over the rounds with the
per-round range of each ratio.

1. Single element, µs per op: compose, exp, log of SO3 and SE3, for se2sim, spatialmath
   (``SO3``/``SE3`` objects), scipy (``Rotation``, ``RigidTransform``).
2. Batched, ns per element for N = 100 000: compose, exp, log for se2sim, scipy (its
   compiled ``Rotation``/``RigidTransform`` batches) and jaxlie under ``jax.jit`` (jax in
   float64, results waited for). spatialmath has no native batch (a list of matrices): not
   timed batched.

The single-element table has a column ``se2sim-py``: se2sim with ``SE2SIM_PURE_PYTHON=1``,
its Python formulas for the single SE3 compose in place of the compiled one (the C extension
``se2sim.lie._native``), for what the C saves; the goals are judged on ``se2sim``, as
installed, and the header says whether its compose is compiled.

Before any timing one ``--check`` process checks every peer's results against se2sim's
(matrices and tangents within 1e-9). A peer that is not installed is skipped, saying so.
Then the goals are printed, each ``met`` or ``NOT MET``.

Run (peers in the ``bench`` and ``dev`` extras)::

    python benchmarks/bench_se3.py            # 9 rounds
    python benchmarks/bench_se3.py --quick    # 3 rounds

This is a benchmark, not a test: it always exits 0 once it has run.
"""

from __future__ import annotations

import argparse
import datetime
import importlib.util
import json
import os
import platform
import statistics
import subprocess
import sys
import timeit
from collections.abc import Callable
from importlib import metadata
from typing import Any

import numpy as np

N = 10**5
TOL = 1e-9
TARGET_S = 0.02
ROUNDS, ROUNDS_QUICK = 9, 3
OPS = ("compose", "exp", "log")
GROUPS = ("SO3", "SE3")
WORKERS = {"se2sim": ("se2sim",), "se2sim-py": ("se2sim",), "spatialmath": ("spatialmath",),
           "scipy": ("scipy",), "jaxlie": ("jax", "jaxlie")}
# se2sim-py: se2sim with SE2SIM_PURE_PYTHON=1, its Python formulas for the single SE3 compose
# in place of the C one (se2sim.lie._native); single ops only (its batches are se2sim's).
# Shown for what the C saves; no goal is judged on it.
PURE_ENV = {"se2sim-py": {"SE2SIM_PURE_PYTHON": "1"}}
W1, W2 = (0.1, 0.2, 0.3), (0.3, -0.2, 0.5)  # rotation vectors [rad]
X1, X2 = (1.0, 2.0, 3.0, 0.1, 0.2, 0.3), (0.5, -1.0, 2.0, 0.3, -0.2, 0.5)  # (v, ω)

Fn = Callable[[], Any]
# impl -> group -> op -> (callable, canonical result: matrices or tangents (v, ω))
Ops = dict[str, dict[str, tuple[Fn, Callable[[Any], np.ndarray]]]]


def tangents(n: int, dim: int, seed: int) -> np.ndarray:
    """(n, dim) tangents with |ω| < π (so that Log(Exp(ξ)) = ξ); ω last."""
    rng = np.random.default_rng(seed)
    xi = rng.normal(size=(n, dim))
    w = xi[:, -3:]
    w *= (rng.uniform(0, np.pi * (1 - 1e-6), n) / np.linalg.norm(w, axis=1))[:, None]
    return xi


def mat(x: Any) -> np.ndarray:
    return np.asarray(x.as_matrix(), dtype=np.float64)


def arr(x: Any) -> np.ndarray:
    return np.asarray(x, dtype=np.float64)


# -- the libraries ------------------------------------------------------------------------------
def se2sim_ops(batch: bool) -> Ops:
    from se2sim.lie.se3 import SE3
    from se2sim.lie.so3 import SO3

    w1, w2, x1, x2 = ((tangents(N, 3, 0), tangents(N, 3, 1), tangents(N, 6, 2),
                       tangents(N, 6, 3)) if batch else
                      (np.array(W1), np.array(W2), np.array(X1), np.array(X2)))
    R1, R2, T1, T2 = SO3.exp(w1), SO3.exp(w2), SE3.exp(x1), SE3.exp(x2)
    return {
        "SO3": {"compose": (lambda: R1 @ R2, mat), "exp": (lambda: SO3.exp(w1), mat),
                "log": (R1.log, arr)},
        "SE3": {"compose": (lambda: T1 @ T2, mat), "exp": (lambda: SE3.exp(x1), mat),
                "log": (T1.log, arr)},
    }


def spatialmath_ops(batch: bool) -> Ops:
    if batch:
        return {}
    import spatialmath as sm

    w1, w2, x1, x2 = np.array(W1), np.array(W2), np.array(X1), np.array(X2)
    R1, R2, T1, T2 = sm.SO3.Exp(w1), sm.SO3.Exp(w2), sm.SE3.Exp(x1), sm.SE3.Exp(x2)
    A = lambda x: np.asarray(x.A, dtype=np.float64)  # noqa: E731
    return {
        "SO3": {"compose": (lambda: R1 * R2, A), "exp": (lambda: sm.SO3.Exp(w1), A),
                "log": (lambda: R1.log(twist=True), arr)},
        "SE3": {"compose": (lambda: T1 * T2, A), "exp": (lambda: sm.SE3.Exp(x1), A),
                "log": (lambda: T1.log(twist=True), arr)},
    }


def scipy_ops(batch: bool) -> Ops:
    from scipy.spatial.transform import RigidTransform, Rotation

    w1, w2, x1, x2 = ((tangents(N, 3, 0), tangents(N, 3, 1), tangents(N, 6, 2),
                       tangents(N, 6, 3)) if batch else
                      (np.array(W1), np.array(W2), np.array(X1), np.array(X2)))
    e1, e2 = (np.concatenate([x[..., 3:], x[..., :3]], axis=-1) for x in (x1, x2))  # (ω, v)
    R1, R2 = Rotation.from_rotvec(w1), Rotation.from_rotvec(w2)
    T1, T2 = RigidTransform.from_exp_coords(e1), RigidTransform.from_exp_coords(e2)

    def v_w(e: np.ndarray) -> np.ndarray:
        return np.concatenate([e[..., 3:], e[..., :3]], axis=-1)

    return {
        "SO3": {"compose": (lambda: R1 * R2, mat), "exp": (lambda: Rotation.from_rotvec(w1), mat),
                "log": (R1.as_rotvec, arr)},
        "SE3": {"compose": (lambda: T1 * T2, mat),
                "exp": (lambda: RigidTransform.from_exp_coords(e1), mat),
                "log": (lambda: T1.as_exp_coords(), lambda e: v_w(arr(e)))},
    }


def jaxlie_ops(batch: bool) -> Ops:
    if not batch:
        return {}
    import jax

    jax.config.update("jax_enable_x64", True)
    import jaxlie

    out: Ops = {}
    for name, G, d in (("SO3", jaxlie.SO3, 3), ("SE3", jaxlie.SE3, 6)):
        xa = jax.numpy.asarray(tangents(N, d, 0 if d == 3 else 2))
        xb = jax.numpy.asarray(tangents(N, d, 1 if d == 3 else 3))
        A, B = jax.block_until_ready((G.exp(xa), G.exp(xb)))
        compose, exp, log = jax.jit(lambda a, b: a @ b), jax.jit(G.exp), jax.jit(lambda a: a.log())
        fns = {"compose": lambda c=compose, a=A, b=B: jax.block_until_ready(c(a, b)),
               "exp": lambda e=exp, x=xa: jax.block_until_ready(e(x)),
               "log": lambda g=log, a=A: jax.block_until_ready(g(a))}
        for f in fns.values():
            f()  # compile
        out[name] = {"compose": (fns["compose"], mat), "exp": (fns["exp"], mat),
                     "log": (fns["log"], arr)}
    return out


BUILDERS = {"se2sim": se2sim_ops, "se2sim-py": se2sim_ops, "spatialmath": spatialmath_ops,
            "scipy": scipy_ops,
            "jaxlie": jaxlie_ops}


# -- a worker ---------------------------------------------------------------------------------
def time_op(fn: Fn) -> float:
    """Seconds per call of one timed repeat lasting 20-40 ms (its calls chosen by doubling,
    which also warms the op up)."""
    timer = timeit.Timer(fn)
    number = 1
    while timer.timeit(number) < TARGET_S:
        number *= 2
    return timer.timeit(number) / number


def worker(lib: str) -> dict[str, Any]:
    """{"single": {group: {op: µs}}, "batch": {group: {op: ns per element}}}."""
    out: dict[str, Any] = {}
    for part, batch, scale in (("single", False, 1e6), ("batch", True, 1e9 / N)):
        if batch and lib in PURE_ENV:
            continue
        ops = BUILDERS[lib](batch)
        out[part] = {g: {op: time_op(fn) * scale for op, (fn, _) in table.items()}
                     for g, table in ops.items()}
    return out


def check(libs: list[str]) -> None:
    """Every peer's results against se2sim's; exits on a disagreement."""
    notes: list[str] = []
    agreed: set[tuple[str, str, bool]] = set()  # (group, op, batch) where scipy agreed
    order = sorted(libs, key=lambda lib: lib != "scipy")  # scipy first: the arbiter
    for batch in (False, True):
        ref = se2sim_ops(batch)
        for lib in order:
            if lib in ("se2sim", *PURE_ENV):  # se2sim-py's bits are se2sim's (tests)
                continue
            for g, table in BUILDERS[lib](batch).items():
                worst = 0.0
                within: list[str] = []
                for op, (fn, canon) in table.items():
                    want = ref[g][op][1](ref[g][op][0]())
                    got = canon(fn()).reshape(want.shape)
                    err = float(np.max(np.abs(got - want)))
                    if not err <= TOL:
                        notes.append(explain(lib, g, op, batch, got, want, agreed))
                        continue
                    worst = max(worst, err)
                    within.append(op)
                    if lib == "scipy":
                        agreed.add((g, op, batch))
                head = f"  {'batch ' if batch else 'single'} {g} {lib:12s}"
                print(f"{head} within {TOL:.0e} on {', '.join(within)} (max |diff| "
                      f"{worst:.1e})" + ("" if len(within) == len(table) else
                                          "; the others: see the notes") if within else
                      f"{head} beyond {TOL:.0e} somewhere on every op: see the notes")
    for note in notes:
        print(f"  note: {note}")


def explain(lib: str, g: str, op: str, batch: bool, got: np.ndarray, want: np.ndarray,
            agreed: set[tuple[str, str, bool]]) -> str:
    """Why ``lib`` differs from se2sim: allowed only where scipy, an independent
    implementation, agreed with se2sim on the same op (then the peer is the inexact one)."""
    err = np.abs(got - want).reshape(len(want), -1).max(axis=1) if batch else \
        np.abs(got - want).ravel()
    if (g, op, batch) not in agreed:
        sys.stdout.flush()
        sys.exit(f"{lib} {g} {op} disagrees with se2sim by {err.max():.1e} > {TOL:.0e}, and "
                 "no independent peer settles which is right")
    i = int(np.argmax(err))
    why = (" (jaxlie switches to a truncated Taylor series at small angles)"
           if lib == "jaxlie" else "")
    return (f"{lib} {g} {op} ({'batch' if batch else 'single'}) differs on "
            f"{int((err > TOL).sum())} of {len(err)} elements, by up to {err[i]:.1e} (element "
            f"{i}); scipy agrees with se2sim there: {lib} loses precision{why}; the work timed "
            "is the same")


# -- the driver -------------------------------------------------------------------------------
def installed(lib: str) -> bool:
    return all(importlib.util.find_spec(m) is not None for m in WORKERS[lib])


def run_self(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, os.path.abspath(__file__), *args],
                          capture_output=True, text=True, check=False,
                          env={**os.environ, **(env or {})})


def run_rounds(libs: list[str], rounds: int) -> dict[str, Any]:
    """part -> lib -> group -> op -> [one value per round]."""
    found: dict[str, Any] = {"single": {}, "batch": {}}
    for r in range(rounds):
        for lib in libs[r % len(libs):] + libs[: r % len(libs)]:
            done = run_self("--worker", lib, env=PURE_ENV.get(lib))
            if done.returncode != 0:
                sys.exit(f"worker {lib} failed:\n{done.stderr}")
            result = json.loads(done.stdout.strip().splitlines()[-1])
            for part, groups in result.items():
                for g, ops in groups.items():
                    for op, t in ops.items():
                        found[part].setdefault(lib, {}).setdefault(g, {}).setdefault(
                            op, []).append(t)
        print(f"  round {r + 1}/{rounds} done", file=sys.stderr)
    return found


def fmt(x: float) -> str:
    return f"{x:.0f}" if x >= 100 else (f"{x:.1f}" if x >= 10 else f"{x:.2f}")


def print_part(title: str, unit: str, samples: dict[str, Any]) -> None:
    libs = list(samples)
    rows = [(f"{g} {op}", [samples[lib].get(g, {}).get(op) for lib in libs])
            for g in GROUPS for op in OPS]
    print(f"\n{title} [{unit}, median over rounds]")
    print("  " + "op".ljust(12) + "".join(lib.rjust(14) for lib in libs))
    for name, vals in rows:
        print("  " + name.ljust(12) + "".join(
            ("-" if v is None else fmt(statistics.median(v))).rjust(14) for v in vals))
    peers = [lib for lib in libs if lib != "se2sim"]
    if peers:
        print("  ratios peer / se2sim (> 1: se2sim faster), median [per-round range]:")
        for g in GROUPS:
            for op in OPS:
                mine = samples["se2sim"][g][op]
                cells = []
                for lib in peers:
                    theirs = samples[lib].get(g, {}).get(op)
                    if theirs is None:
                        continue
                    r = [a / b for a, b in zip(theirs, mine, strict=True)]
                    cells.append(f"{lib} {statistics.median(r):.2f}× "
                                 f"[{min(r):.2f}–{max(r):.2f}]")
                print(f"    {g} {op:8s} " + ";  ".join(cells))


def goals(found: dict[str, Any]) -> None:
    print("\nGoals (judged on the median of the per-round ratios)")
    lines: list[tuple[str, float | None, float]] = []
    single, batch = found["single"], found["batch"]

    def ratio(part: dict[str, Any], lib: str, g: str, op: str) -> float | None:
        if lib not in part or g not in part[lib]:
            return None
        return statistics.median(a / b for a, b in zip(part[lib][g][op], part["se2sim"][g][op],
                                                       strict=True))

    for g in GROUPS:
        for op in OPS:
            lines.append((f"single {g} {op} >= 5× faster than spatialmath",
                          ratio(single, "spatialmath", g, op), 5.0))
            lines.append((f"single {g} {op} >= 3× faster than scipy",
                          ratio(single, "scipy", g, op), 3.0))
    for g in GROUPS:
        for op in OPS:
            lines.append((f"batched {g} {op} faster than jaxlie jit",
                          ratio(batch, "jaxlie", g, op), 1.0))
        lines.append((f"batched {g} compose within 1.5× of scipy",
                      ratio(batch, "scipy", g, "compose"), 1 / 1.5))
    width = max(len(t) for t, _, _ in lines)
    met = 0
    for text, r, floor in lines:
        if r is None:
            print(f"  {text:{width}s}  skipped (peer not installed)")
            continue
        ok = r >= floor if floor != 1.0 else r > 1.0
        met += ok
        print(f"  {text:{width}s}  {'met' if ok else 'NOT MET':8s}  {r:.2f}×")
    print(f"  {met}/{sum(r is not None for _, r, _ in lines)} goals met")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help=f"{ROUNDS_QUICK} rounds")
    parser.add_argument("--rounds", type=int)
    parser.add_argument("--worker", choices=list(WORKERS))
    parser.add_argument("--check", nargs="*", metavar="LIB")
    args = parser.parse_args()
    if args.worker:
        print(json.dumps(worker(args.worker)))
        return
    if args.check is not None:
        check(args.check)
        return
    rounds = args.rounds or (ROUNDS_QUICK if args.quick else ROUNDS)
    libs = [lib for lib in WORKERS if installed(lib)]
    print(f"se2sim SO(3)/SE(3) benchmark, {datetime.datetime.now():%Y-%m-%d %H:%M}")
    print(f"  python {platform.python_version()}, numpy {np.__version__}, "
          f"cpu_count {os.cpu_count()}; {rounds} rounds, one fresh process per library and "
          f"round; batch N = {N}")
    from se2sim.lie import se3

    print("  se2sim single SE3 compose: " + ("compiled (se2sim.lie._native)" if se3.NATIVE else
          "its Python formulas (se2sim.lie._native not built: pip install -e .)"))
    for pkg in ("spatialmath-python", "scipy", "jax", "jaxlie"):
        try:
            print(f"  {pkg} {metadata.version(pkg)}")
        except metadata.PackageNotFoundError:
            print(f"  {pkg}: not installed; skipped")
    print("\nAgreement with se2sim (before timing, one process)")
    done = run_self("--check", *libs)
    print(done.stdout, end="")
    if done.returncode != 0:
        sys.exit(done.stderr)
    found = run_rounds(libs, rounds)
    print_part("Single element", "µs per op", found["single"])
    print_part(f"Batched, N = {N}", "ns per element", found["batch"])
    goals(found)


if __name__ == "__main__":
    main()
