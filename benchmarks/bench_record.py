"""How much recording costs next to simulating, and how fast a long recording loads.

1. Recording vs simulation, in the same run: the same commands stepped through a fresh
   ``World`` without a recorder and with a ``Recorder`` (the file written to a temporary
   folder, ``close()`` included). µs per step are medians over repeats; the recording cost is
   the difference. Goal: recording ≤ 0.5 × simulation. A third, instrumented pass splits the
   recorder's own time into its parts (per-step buffering, the column sends of ``flush``,
   ``close``); the rest of the difference is rerun's background threads (encoding, file
   writing) competing for the CPU, which the wall clock and the process CPU time both show.
2. Loading: a recording of 10^5 steps is generated with the real ``World`` in a cheap config
   (no walls, no obstacles, one physics substep, small deltas) — its generation time is
   printed — then read back with ``se2sim.replay.load``. Goal: ≤ 1 s. The load is split into
   reading the file, building rerun's chunk store, the step query and building the
   ``Trajectory`` objects.

A benchmark, not a test: it prints and exits 0 whether the goals are met or not.

    python benchmarks/bench_record.py            # 5 repeats of 1000 steps, 10^5-step load
    python benchmarks/bench_record.py --quick    # 2 repeats; still the 10^5-step load
    python benchmarks/bench_record.py --profile  # also cProfile the recorder and the load
"""

from __future__ import annotations

import argparse
import cProfile
import io
import os
import pstats
import statistics
import sys
import tempfile
import time
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from se2sim import SE2, replay
from se2sim.record import Recorder
from se2sim.world import World, WorldConfig

FRAMES = ("body", "world", "aligned")
TARGETS = ("robot", "camera")
RECORD_GOAL = 0.5  # recording cost / simulation cost
LOAD_GOAL_S = 1.0  # [s] to load 10^5 steps

Command = tuple[SE2, str, str]


def mixed_commands(n: int, seed: int = 0) -> list[Command]:
    """30 steps into the east wall, then a random walk through every frame and target:
    free motion and contacts, as a scenario would do."""
    rng = np.random.default_rng(seed)
    cmds = [(SE2.from_xytheta(0.1, 0.0, 0.0), "body", "robot")] * min(n, 30)
    for k in range(n - len(cmds)):
        frame, target = FRAMES[k % 3], TARGETS[(k // 3) % 2]
        dtheta = rng.uniform(-0.05, 0.05) if frame == "world" else rng.uniform(-0.3, 0.3)
        cmds.append((SE2.from_xytheta(rng.uniform(-0.08, 0.12), rng.uniform(-0.05, 0.05),
                                      dtheta), frame, target))
    return cmds


def cheap_commands(n: int) -> list[Command]:
    deltas = [SE2.from_xytheta(0.001, 0.0, 0.001), SE2.from_xytheta(0.0, 0.001, -0.001)]
    return [(deltas[k % 2], FRAMES[k % 3], TARGETS[k % 2]) for k in range(n)]


CHEAP = WorldConfig(walls=False, obstacles=(), substeps=1)


# -- 1. recording vs simulation -------------------------------------------------------------
class TimedRecorder(Recorder):
    """A Recorder that adds up the time spent in its own methods and those of its row
    writer and scene drawer (ns), keyed ``on_step``, ``rows._add_row``, ``scene.draw``, ..."""

    PARTS = ("on_step", "flush", "close")
    ROW_PARTS = ("_add_row", "_send_rows", "_send_scalars")
    SCENE_PARTS = ("draw",)

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.spent: dict[str, int] = defaultdict(int)
        self._active: list[str] = []  # the timed calls in progress, outermost first
        super().__init__(*args, **kwargs)
        self._time_parts(self, "", self.PARTS)
        self._time_parts(self.rows, "rows.", self.ROW_PARTS)

    def _open(self, config: WorldConfig) -> None:
        super()._open(config)  # the scene drawer is made here
        self._time_parts(self.scene, "scene.", self.SCENE_PARTS)

    def _time_parts(self, obj: Any, prefix: str, names: tuple[str, ...]) -> None:
        for name in names:
            setattr(obj, name, self._timed(prefix + name, getattr(obj, name)))

    def _timed(self, name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        spent = self.spent

        def timed(*args: Any, **kwargs: Any) -> Any:
            caller = self._active[-1] if self._active else ""
            self._active.append(name)
            t0 = time.perf_counter_ns()
            try:
                return fn(*args, **kwargs)
            finally:
                ns = time.perf_counter_ns() - t0
                self._active.pop()
                spent[name] += ns
                if caller:  # e.g. "flush in on_step": a flush that a step triggered
                    spent[f"{name} in {caller}"] += ns

        return timed


def run_steps(config: WorldConfig, cmds: list[Command], recorder: Recorder | None
              ) -> tuple[float, float]:
    """Wall and process-CPU seconds to step ``cmds`` (and close the recorder)."""
    world = World(config, recorder=recorder)
    wall0, cpu0 = time.perf_counter(), time.process_time()
    for delta, frame, target in cmds:
        world.step(delta, frame, target)
    if recorder is not None:
        recorder.close()
    return time.perf_counter() - wall0, time.process_time() - cpu0


def bench_recording(name: str, config: WorldConfig, cmds: list[Command], repeats: int,
                    tmp: Path) -> bool:
    n = len(cmds)
    sim_wall, sim_cpu, rec_wall, rec_cpu = [], [], [], []
    for r in range(repeats):
        order = (False, True) if r % 2 == 0 else (True, False)
        for with_recorder in order:
            if with_recorder:
                rec = Recorder(name, path=tmp / f"{name}-{r}.rrd")
                wall, cpu = run_steps(config, cmds, rec)
                rec_wall.append(wall)
                rec_cpu.append(cpu)
                (tmp / f"{name}-{r}.rrd").unlink()
            else:
                wall, cpu = run_steps(config, cmds, None)
                sim_wall.append(wall)
                sim_cpu.append(cpu)
    timed = TimedRecorder(name, path=tmp / f"{name}-timed.rrd")
    run_steps(config, cmds, timed)
    size = (tmp / f"{name}-timed.rrd").stat().st_size

    def us(values: list[float]) -> float:
        return statistics.median(values) / n * 1e6

    sim, total = us(sim_wall), us(rec_wall)
    cost = total - sim
    cpu_sim, cpu_total = us(sim_cpu), us(rec_cpu)
    ratio = cost / sim
    print(f"\n[{name}] {n} steps, median of {repeats} repeats, µs per step")
    print(f"  simulate (World.step, no recorder)   {sim:8.1f}")
    print(f"  simulate + record (Recorder, close)  {total:8.1f}")
    print(f"  recording cost (difference)          {cost:8.1f}   = {ratio:.2f} × simulation"
          f"   goal ≤ {RECORD_GOAL} × : {'met' if ratio <= RECORD_GOAL else 'MISSED'}")
    print(f"  process CPU time: simulate {cpu_sim:.1f}, simulate + record {cpu_total:.1f} "
          f"(rerun's threads included) → recording {cpu_total - cpu_sim:.1f} "
          f"= {(cpu_total - cpu_sim) / cpu_sim:.2f} × simulation")
    sp = timed.spent
    own = (sp["on_step"] + sp["close"]) / n / 1e3  # flush runs inside on_step or close
    print(f"  recorder's own Python time (instrumented run): {own:.1f} µs/step, of which")
    buffering = sp["on_step"] - sp["flush in on_step"]
    for label, ns in [
        ("on_step buffering (everything but flush)", buffering),
        ("  rows._add_row (one row of references)", sp["rows._add_row"]),
        ("flush (send_columns + stream.flush)", sp["flush"]),
        ("  rows._send_rows (exact, pose/command/contact plots)", sp["rows._send_rows"]),
        ("  rows._send_scalars (log_scalar series)", sp["rows._send_scalars"]),
        ("  scene.draw (robot, trail, landmarks, obstacles)", sp["scene.draw"]),
        ("close (last flush, finish the file)", sp["close"]),
    ]:
        print(f"    {label:<64} {ns / n / 1e3:7.1f}")
    print(f"  file: {size / n:.0f} bytes per step")
    return ratio <= RECORD_GOAL


# -- 2. loading -----------------------------------------------------------------------------
def bench_load(steps: int, repeats: int, tmp: Path) -> bool:
    path = tmp / "long.rrd"
    cmds = cheap_commands(steps)
    print(f"\n[load] generating {steps} steps with World(walls=False, obstacles=(), "
          f"substeps=1), deltas of 1 mm / 1 mrad, recorded with Recorder() defaults ...")
    t0 = time.perf_counter()
    with Recorder("bench load", path=path) as rec:
        world = World(CHEAP, recorder=rec)
        for delta, frame, target in cmds:
            world.step(delta, frame, target)
        final = world.pose
    gen = time.perf_counter() - t0
    print(f"  generation: {gen:.1f} s ({gen / steps * 1e6:.0f} µs per simulated + recorded "
          f"step); file {path.stat().st_size / 1e6:.1f} MB")

    t0 = time.perf_counter()
    rec = replay.load(path)
    first = time.perf_counter() - t0
    assert rec.steps == steps, rec.steps
    assert np.array_equal(rec.trajectory.poses[-1].params, final.params)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        replay.load(path)
        times.append(time.perf_counter() - t0)
    warm = statistics.median(times)
    print(f"  replay.load, first in this process (imports included): {first:.2f} s")
    print(f"  replay.load, median of {repeats}: {warm:.2f} s   goal ≤ {LOAD_GOAL_S} s : "
          f"{'met' if warm <= LOAD_GOAL_S else 'MISSED'} ({warm / LOAD_GOAL_S:.1f} × goal)")
    load_parts(path)
    return warm <= LOAD_GOAL_S


def load_parts(path: Path) -> None:
    """Time the two stages of replay.load: rerun's reader, then se2sim's decoding."""
    t0 = time.perf_counter()
    chunks, _ = replay._chunks(path)
    t1 = time.perf_counter()
    replay.load(path)
    t2 = time.perf_counter()
    print(f"  stages: read {len(chunks)} chunks {t1 - t0:.2f} s | decode columns + build "
          f"Trajectory / Command objects {(t2 - t1) - (t1 - t0):.2f} s")


def profile(label: str, fn: Callable[[], Any], lines: int = 18) -> None:
    prof = cProfile.Profile()
    prof.enable()
    fn()
    prof.disable()
    out = io.StringIO()
    pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(lines)
    print(f"\n[profile: {label}] top functions by own time")
    print("\n".join(out.getvalue().splitlines()[4:]))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2 repeats instead of 5")
    parser.add_argument("--steps", type=int, default=1000, help="steps per timing run")
    parser.add_argument("--load-steps", type=int, default=100_000)
    parser.add_argument("--profile", action="store_true", help="cProfile recorder and load")
    args = parser.parse_args(argv)
    repeats = 2 if args.quick else 5
    print(f"bench_record: python {sys.version.split()[0]}, numpy {np.__version__}, "
          f"{os.cpu_count()} CPUs")
    with tempfile.TemporaryDirectory(prefix="bench_record-") as name:
        tmp = Path(name)
        goals = {
            "record, default world": bench_recording(
                "default world", WorldConfig(), mixed_commands(args.steps), repeats, tmp),
            "record, cheap world": bench_recording(
                "cheap world", CHEAP, cheap_commands(args.steps), repeats, tmp),
            f"load {args.load_steps} steps": bench_load(args.load_steps, 1 if args.quick else 3,
                                                        tmp),
        }
        if args.profile:
            cmds = mixed_commands(args.steps)
            profile("default world, simulate + record",
                    lambda: run_steps(WorldConfig(), cmds, Recorder(path=tmp / "p.rrd")))
            profile(f"replay.load of {args.load_steps} steps",
                    lambda: replay.load(tmp / "long.rrd"))
    print("\ngoals: " + ", ".join(f"{k}: {'met' if v else 'MISSED'}" for k, v in goals.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
