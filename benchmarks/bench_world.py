"""Benchmark ``World.step`` against the bare pymunk physics of the same scene.

One run measures and prints, for the default ``WorldConfig`` (4 m arena, walls, two static and
two movable obstacles):

1. **world**: µs per ``World.step`` over a realistic command stream, and control steps per
   second; once as configured by default (steps that provably touch nothing skip the
   physics: ``WorldConfig.skip_free_steps``) and once with the physics run every step. The
   stream comes from a small waypoint controller (recorded once, then replayed open loop;
   the world is deterministic, so every replay is the same run): it patrols a 1 m circle
   about the origin in free space, mixing body / aligned / world frames and camera targets,
   and every so often aims at a wall, the static circle or the movable box, so that some
   steps have contact. The fraction of contact steps and the mean substeps per step are
   printed.
2. **floor**: the physics alone. A fresh scene of the same config, stepped by calling
   ``world.space.step(h)`` directly, with the same ``h`` and the same number of substeps as
   the world needs for each control step when it simulates it (also for the steps the
   default world skips: the floor is what simulating this motion at this resolution costs).
   Before each control step (outside the timed part), the robot and the movable obstacles
   are put where the world had them at that step's start, and the robot is given the step's
   mean velocity (commanded − start) / dt, so the floor meets the same walls and obstacles
   and has about the same contacts to solve.

   What is "physics only": the robot's ``velocity_func`` is pymunk's own C default
   (``pymunk.Body.update_velocity``; with zero gravity and no damping it keeps the velocity),
   so no Python runs inside ``Space.step``, and the world's contact logger (a Python
   post-solve callback) is removed. Everything left is Chipmunk in C: broad phase, narrow
   phase, the contact and floor-friction constraints, integration, plus pymunk's thin Python
   ``Space.step`` wrapper, which any pymunk program pays once per substep. A second floor,
   **floor + noop callback**, gives the robot a Python no-op ``velocity_func``: the price of
   driving the robot from inside ``Space.step`` at all (cffi callback dispatch), which the
   world's design needs; it is shown to split the overhead, not used for the goal.

The **ratio** world / floor is the goal's measure: the world's own Python (targets, paths,
the drive callback, contact logging, results) should cost at most as much as the physics,
i.e. ratio ≤ 2.

Every time is the median over repeats, and the repeats are interleaved (each round runs the
world, the floor and the noop floor once), as the machine may be shared and noisy; the ratio
is the median of the per-round ratios. ``--profile`` adds a cProfile of one world replay,
sorted by own time.

Run::

    python benchmarks/bench_world.py            # 7 repeats of a 400-step stream
    python benchmarks/bench_world.py --quick    # 3 repeats of 150 steps
    python benchmarks/bench_world.py --profile  # ... and where World.step spends its time

This is a benchmark, not a test: it always exits 0 once it has run.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import math
import platform
import pstats
import statistics
import time
from dataclasses import dataclass
from importlib import metadata
from typing import Any

import numpy as np
import pymunk

from se2sim import SE2
from se2sim.world import World, WorldConfig
from se2sim.world.sim import ROBOT_TYPE

Command = tuple[SE2, str, str]

PATROL = [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)]  # free space
BUMPS = [(2.6, 0.3), (1.25, 1.25), (1.4, -1.2), (-0.2, -2.6), (-2.6, -0.2)]  # contact
BUMP_EVERY, BUMP_STEPS = 30, 10  # every 30 steps, 10 steps toward a bump target
STEP, TURN, WORLD_TURN = 0.2, 0.5, 0.1  # per-step caps [m, rad, rad]
GOAL_RATIO = 2.0


# -- the command stream ----------------------------------------------------------------------
def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def _rotate(a: float, x: float, y: float) -> tuple[float, float]:
    c, s = math.cos(a), math.sin(a)
    return c * x - s * y, s * x + c * y


def _command(T: SE2, goal: tuple[float, float], k: int, T_rc: SE2) -> Command:
    """One step toward ``goal``: move straight at it (capped) while turning to face it
    (capped); expressed in a frame and for a target that cycle with ``k``.

    The deltas are built from numbers with ``SE2.from_xytheta`` (not as ``T⁻¹ @ T_next``),
    so they are unit rotations however far the world's pose has drifted from one."""
    kind = ("body", "body", "aligned", "body", "world", "body", "camera", "body")[k % 8]
    x, y, th = T.x, T.y, T.theta
    dx, dy = goal[0] - x, goal[1] - y
    cap = WORLD_TURN if kind == "world" else TURN
    turn = max(-cap, min(cap, _wrap(math.atan2(dy, dx) - th)))
    dist = math.hypot(dx, dy)
    d = min(STEP, dist) / max(dist, 1e-12)
    mx, my = d * dx, d * dy  # the robot origin's move in the world
    if kind == "aligned":
        return SE2.from_xytheta(mx, my, turn), "aligned", "robot"
    if kind == "world":  # Δ @ T: translation t' − R(turn) t
        rx, ry = _rotate(turn, x, y)
        return SE2.from_xytheta(x + mx - rx, y + my - ry, turn), "world", "robot"
    if kind == "body":
        return SE2.from_xytheta(*_rotate(-th, mx, my), turn), "body", "robot"
    # camera target, body frame: the camera's move, in the camera frame
    ox, oy = T_rc.x, T_rc.y
    c0 = _rotate(th, ox, oy)
    c1 = _rotate(th + turn, ox, oy)
    cmx, cmy = mx + c1[0] - c0[0], my + c1[1] - c0[1]
    return SE2.from_xytheta(*_rotate(-(th + T_rc.theta), cmx, cmy), turn), "body", "camera"


def make_stream(config: WorldConfig, n: int) -> list[Command]:
    """Run the controller once in a world and record its commands."""
    world = World(config)
    cmds: list[Command] = []
    patrol = 0
    for k in range(n):
        phase = k % BUMP_EVERY
        if phase >= BUMP_EVERY - BUMP_STEPS:
            goal = BUMPS[(k // BUMP_EVERY) % len(BUMPS)]
        else:
            goal = PATROL[patrol]
            if math.hypot(goal[0] - world.pose.x, goal[1] - world.pose.y) < 0.25:
                patrol = (patrol + 1) % len(PATROL)
                goal = PATROL[patrol]
        cmd = _command(world.pose, goal, k, world.T_robot_camera)
        world.step(*cmd)
        cmds.append(cmd)
    return cmds


@dataclass
class StepRecord:
    """What the bare loop needs to redo one control step's physics."""

    robot: tuple[float, float, float]  # start pose
    velocity: tuple[float, float, float]  # mean (vx, vy, ω) over the step
    obstacles: list[tuple[float, float, float]]  # movable obstacles at the start
    substeps: int
    contact: bool


def record(config: WorldConfig, cmds: list[Command]) -> list[StepRecord]:
    world = World(config)
    out = []
    for cmd in cmds:
        T = world.pose
        obstacles = [tuple(p) for p in world.obstacle_poses().as_xytheta().tolist()]
        res = world.step(*cmd)
        c = res.commanded
        v = ((c.x - T.x) / config.dt, (c.y - T.y) / config.dt,
             _wrap(c.theta - T.theta) / config.dt)
        out.append(StepRecord((T.x, T.y, T.theta), v, obstacles, res.substeps, res.contact))
    return out


def count_skipped(config: WorldConfig, cmds: list[Command]) -> int:
    world = World(config)
    return sum(world.step(*cmd).substeps == 0 for cmd in cmds)


# -- timing ----------------------------------------------------------------------------------
def time_world(config: WorldConfig, cmds: list[Command]) -> float:
    """Seconds for one replay of the stream (a fresh episode: ``reset`` is not timed)."""
    world = World(config)
    world.reset()
    step = world.step
    t0 = time.perf_counter()
    for cmd in cmds:
        step(*cmd)
    return time.perf_counter() - t0


def _movable_bodies(space: pymunk.Space, robot: pymunk.Body) -> list[pymunk.Body]:
    """Dynamic bodies other than the robot, in the order they were added (config order)."""
    return [b for b in space.bodies if b is not robot and b.body_type == pymunk.Body.DYNAMIC]


def bare_scene(config: WorldConfig, robot_func: Any) -> tuple[pymunk.Space, pymunk.Body]:
    world = World(config)
    space = world.space
    (robot,) = [s.body for s in space.shapes if s.collision_type == ROBOT_TYPE]
    robot.velocity_func = robot_func
    space.on_collision(ROBOT_TYPE, None, post_solve=pymunk.empty_callback)
    return space, robot


def _put(space: pymunk.Space, body: pymunk.Body, pose: tuple[float, float, float],
         velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> None:
    body.position = pose[:2]
    body.angle = pose[2]
    body.velocity = velocity[:2]
    body.angular_velocity = velocity[2]
    space.reindex_shapes_for_body(body)


def time_floor(config: WorldConfig, records: list[StepRecord], robot_func: Any) -> float:
    """Seconds inside ``space.step`` for the same substeps, same scene (placing not timed)."""
    space, robot = bare_scene(config, robot_func)
    movable = _movable_bodies(space, robot)
    total = 0.0
    space_step = space.step
    for rec in records:
        _put(space, robot, rec.robot, rec.velocity)
        for body, pose in zip(movable, rec.obstacles, strict=True):
            _put(space, body, pose)
        h = config.dt / rec.substeps
        t0 = time.perf_counter()
        for _ in range(rec.substeps):
            space_step(h)
        total += time.perf_counter() - t0
    return total


def _noop(body: pymunk.Body, gravity: Any, damping: float, dt: float) -> None:
    pass


def interleaved(fns: dict[str, Any], repeats: int) -> dict[str, list[float]]:
    """Seconds per call of each function, ``repeats`` rounds, each round calling every
    function once (so a slow spell of a shared machine slows all of them alike)."""
    for fn in fns.values():
        fn()  # warm up
    times: dict[str, list[float]] = {name: [] for name in fns}
    for _ in range(repeats):
        for name, fn in fns.items():
            times[name].append(fn())
    return times


def profile(config: WorldConfig, cmds: list[Command], top: int = 18) -> str:
    world = World(config)
    prof = cProfile.Profile()
    prof.enable()
    for cmd in cmds:
        world.step(*cmd)
    prof.disable()
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).strip_dirs().sort_stats("tottime").print_stats(top)
    return buf.getvalue()


# -- main ----------------------------------------------------------------------------------
def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="3 repeats of a 150-step stream")
    ap.add_argument("--steps", type=int, default=None, help="control steps per stream")
    ap.add_argument("--repeats", type=int, default=None)
    ap.add_argument("--profile", action="store_true", help="cProfile one world replay")
    args = ap.parse_args(argv)
    n = args.steps or (150 if args.quick else 400)
    repeats = args.repeats or (3 if args.quick else 7)

    config = WorldConfig()  # skip_free_steps on, as by default
    physics = config.replace(skip_free_steps=False)  # the physics runs every step
    cmds = make_stream(config, n)
    records = record(physics, cmds)  # the substeps each step needs when simulated
    substeps = sum(r.substeps for r in records)
    contact = sum(r.contact for r in records)

    print(f"bench_world: se2sim world step vs bare pymunk ({platform.python_implementation()} "
          f"{platform.python_version()}, pymunk {metadata.version('pymunk')}, "
          f"numpy {np.__version__}, {platform.machine()})")
    print(f"stream: {n} control steps, default WorldConfig (dt {config.dt} s), "
          f"{contact / n:.0%} with contact, {substeps / n:.1f} substeps per step "
          f"(two settle substeps included); median of {repeats} repeats\n")

    times = interleaved({
        "world": lambda: time_world(config, cmds),
        "world_physics": lambda: time_world(physics, cmds),
        "floor": lambda: time_floor(config, records, pymunk.Body.update_velocity),
        "noop": lambda: time_floor(config, records, _noop),
    }, repeats)
    world_us, physics_us, floor_us, noop_us = (
        statistics.median(times[k]) / n * 1e6 for k in ("world", "world_physics", "floor",
                                                        "noop"))
    per_sub = n / substeps

    skipped = count_skipped(config, cmds)
    rows = [
        ("world (World.step)", world_us),
        ("world, no skipping", physics_us),
        ("floor (bare space.step)", floor_us),
        ("floor + noop callback", noop_us),
    ]
    print(f"{'':26s} {'µs/step':>10s} {'µs/substep':>11s} {'steps/s':>10s}")
    for name, us in rows:
        print(f"{name:26s} {us:10.1f} {us * per_sub:11.2f} {1e6 / us:10.0f}")
    ratios = [a / b for a, b in zip(times["world"], times["floor"], strict=True)]
    ratio = statistics.median(ratios)
    physics_ratio = statistics.median(
        a / b for a, b in zip(times["world_physics"], times["floor"], strict=True))
    print()
    print(f"the world skipped the physics of {skipped} of {n} steps (nothing within reach)")
    print(f"ratio world / floor: {ratio:.2f} (median of per-round ratios, "
          f"range {min(ratios):.2f}-{max(ratios):.2f})")
    print(f"ratio world without skipping / floor: {physics_ratio:.2f} (Python overhead "
          f"{physics_us - floor_us:.1f} µs/step = {physics_ratio - 1:.2f}× the physics; of "
          f"it, callback dispatch alone {noop_us - floor_us:.1f} µs/step)")
    met = "met" if ratio <= GOAL_RATIO else "NOT met"
    print(f"goal: overhead ≤ 1× physics, i.e. ratio ≤ {GOAL_RATIO:g}: {met}")
    print(f"control steps per second: {1e6 / world_us:.0f} "
          f"({1e6 / world_us * config.dt:.0f}× real time at dt = {config.dt} s)")
    if args.profile:
        print("\ncProfile of one world replay (own time first):")
        print(profile(config, cmds))


if __name__ == "__main__":
    main()
