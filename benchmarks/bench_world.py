"""Benchmark ``World.step`` against bare pymunk doing the same physical work (issue 8,
acceptance 2).

One run measures and prints, with a ``met`` / ``NOT MET`` line per goal:

(a) **Physics on every step** (``WorldConfig(skip_free_steps=False)``, otherwise the
    default config: 4 m arena, walls, 2 static + 2 movable obstacles) on a **contact-rich**
    stream: a waypoint controller that keeps driving into the walls, the static box and
    circle, and after the two movable obstacles (pushing them about), mixing body / world /
    aligned frames and camera targets. Goal: ``World.step`` ≤ 2× the floor below.
(b) **The default config** (skipping on) on a **realistic mixed** stream: a patrol of a
    1 m circle in free space with, every 30 steps, 10 steps toward a wall or an obstacle.
    Goal: ``World.step`` ≤ 2× a floor that simulates exactly the steps the world simulates.
    For a step the world skips (``substeps == 0``) the floor does nothing and pays nothing
    (not even its timer): everything the world spends on a skipped step (checks, target,
    the proof that nothing is in reach, the result) counts as the world's overhead.
    For information, the same is printed for the contact-rich stream of (a) in the
    default config (no goal).
(c) **A proven-free step**: small moves near the origin (every frame and target) that the
    world skips (checked: ``substeps == 0`` for every step), against gymnasium's
    ``gymnasium.make("Pendulum-v1").unwrapped.step(a)`` with actions sampled before timing.
    Goal: ``World.step`` ≤ 1× ``Pendulum.step``.
(d) **Scaling**: µs per step, skipped fraction, substeps per step and contact fraction in
    a 16 m × 16 m walled arena with 0 / 10 / 100 / 1000 small static obstacles or 10 / 100
    small movable ones (circles r = 6 cm and 12 cm boxes, at least 0.3 m apart, none within
    0.8 m of the origin), the default config otherwise (skipping on), on a waypoint tour
    across the arena that runs into some of them; with the same floor as (b), for
    information (no goal).

Every stream is recorded once, closed loop, by its controller in the world measured, then
replayed open loop (the world is deterministic; each worker checks that its replay ends on
the recorded pose).

**The floor** (one for each stream, from the world's own per-step record). It is what a
pymunk user pays to simulate the same scene through the same contacts at the same
resolution:

- the same scene: ``se2sim.world.scene.Scene(config, pymunk.empty_callback)``, built by the
  same code as the world's, so the same walls, obstacles, floor-friction joints (a capped
  pivot + gear joint per movable obstacle), robot, **and the world's kinematic control body
  with its two capped joints to the robot** (pivot + gear): the floor solves exactly the
  constraints the world solves. The robot keeps pymunk's C default velocity function (so
  does the world's); there is **no Python collision callback** (``empty_callback`` makes
  pymunk install its C no-op for ``begin``).
- the same steps and substeps: for each control step the world simulated, ``substeps``
  calls of ``space.step(h)`` — pymunk's public API, including its Python wrapper (a few
  µs per call that the world avoids by calling ``cpSpaceStep`` itself) — with the world's
  ``h = dt / substeps``.
- the same contacts: before each control step (outside the timed part) the robot and the
  movable obstacles are put where the world had them at that step's start (pose, and the
  obstacles' velocities, as they may be sliding), the robot and the control body get the
  step's mean velocity ((commanded − start) / dt, and the angle's), the drive joints get
  about the caps the world's drive uses while following the path, and the solver the
  iterations the world uses for that step (at least 40 where it may push an obstacle).
  The control body then moves in a straight line at that velocity for the whole step
  (the world's runs the exact screw path in ``n`` substeps and brakes and holds for the
  3 settle ones), and the robot follows it into whatever it meets. The printed contact
  fractions (world vs floor) show they meet about the same contacts; the floor's reads a
  few points lower because it counts contact points seen after a substep, while the world
  also counts a contact held over from the end of the previous step that the robot then
  leaves.

What the floor does **not** do, and the world does (all of it counted as the world's
overhead): checking the command, the exact target, the path and its substep count, the
skip test, the per-substep chord velocity of the control body (one raw
``cpBodySetVelocity`` per substep), taking the dynamic shapes out of the space and back
at each step start (which drops pymunk's cached contacts, so the world rebuilds them
every step while the floor keeps them), the joint caps changed per phase, bringing
every body to rest at the step end (Python loops over the movable bodies), the ``begin``
callback into Python and the one ``each_arbiter`` read per step, the snap to the target
and the ``StepResult``. A second floor, ``floor, raw cpSpaceStep``, steps the same scene
with Chipmunk's ``cpSpaceStep`` directly (what the world itself calls): the C physics
alone, printed for information (no goal uses it).

**Timing.** Each measured thing runs in its own fresh process (``--worker NAME``, which
prints JSON), as a user's script would: run the first 20 steps on a throwaway world (or
scene, or env), so that every side starts warm alike, then time ``--inner`` replays of
the whole stream, each on a fresh world / scene / reset env built untimed, and report
their median (one 10 ms replay is at the mercy of a noisy neighbour). Rounds are
interleaved (round r runs every worker once, in an order rotated per round), times are
medians over the rounds, and a ratio is the median of the per-round ratios, printed with
its range. The floor's timer overhead (two ``perf_counter`` calls per simulated step) is
measured and subtracted. Each world worker then replays the stream once more, timing
every step, to split its time between skipped and simulated steps. ``--profile`` adds a
cProfile of the world on (a) and (c), sorted by own time (cffi calls into Chipmunk show as
built-ins).

Run::

    python benchmarks/bench_world.py            # 9 rounds × 5 replays, 400-step streams
    python benchmarks/bench_world.py --quick    # 3 rounds × 3 replays, 150-step streams
    python benchmarks/bench_world.py --profile  # ... and where World.step spends its time

(c) always uses 1000 steps, as its steps are short.

This is a benchmark, not a test: it exits 0 once it has run, goals met or not.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import math
import os
import pickle
import platform
import pstats
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from importlib import metadata
from typing import Any

import numpy as np
from _machine import cpu_model  # (benchmarks/ is first on sys.path)

from se2sim import SE2
from se2sim.world import World, WorldConfig
from se2sim.world.config import Obstacle
from se2sim.world.sim import SQUEEZE_ITERATIONS

GOAL_PHYSICS = 2.0  # (a) world / floor, physics every step
GOAL_DEFAULT = 2.0  # (b) world / floor, default config
GOAL_FREE = 1.0  # (c) world / Pendulum-v1
WARM_STEPS = 20  # steps run untimed on a throwaway copy before the timed replay

# (x, y, theta, frame, target): rebuilt with SE2.from_xytheta, bit for bit the same delta
Cmd = tuple[float, float, float, str, str]


# -- the command streams ---------------------------------------------------------------------
def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def _rotate(a: float, x: float, y: float) -> tuple[float, float]:
    c, s = math.cos(a), math.sin(a)
    return c * x - s * y, s * x + c * y


KINDS = ("body", "body", "aligned", "body", "world", "body", "camera", "body")


@dataclass(frozen=True)
class Gait:
    """Per-step caps of a controller: translation [m], turn [rad], world-frame turn [rad]."""

    step: float = 0.2
    turn: float = 0.5
    world_turn: float = 0.1


def _command(T: SE2, goal: tuple[float, float], k: int, T_rc: SE2, gait: Gait) -> Cmd:
    """One step toward ``goal``: move straight at it (capped) while turning to face it
    (capped); expressed in a frame and for a target that cycle with ``k`` (body, aligned,
    world frames; robot and camera targets)."""
    kind = KINDS[k % len(KINDS)]
    x, y, th = T.x, T.y, T.theta
    dx, dy = goal[0] - x, goal[1] - y
    # a world-frame turn swings the robot about the world origin: capped so that the
    # delta's translation stays well inside max_delta_translation far from the origin
    cap = gait.turn
    if kind == "world":
        cap = min(gait.world_turn, 0.25 / max(math.hypot(x, y), 1e-9))
    turn = max(-cap, min(cap, _wrap(math.atan2(dy, dx) - th)))
    dist = math.hypot(dx, dy)
    d = min(gait.step, dist) / max(dist, 1e-12)
    mx, my = d * dx, d * dy  # the robot origin's move in the world
    if kind == "aligned":
        return mx, my, turn, "aligned", "robot"
    if kind == "world":  # Δ @ T: translation t' − R(turn) t
        rx, ry = _rotate(turn, x, y)
        return x + mx - rx, y + my - ry, turn, "world", "robot"
    if kind == "body":
        return *_rotate(-th, mx, my), turn, "body", "robot"
    # camera target, body frame: the camera's move, in the camera frame
    ox, oy = T_rc.x, T_rc.y
    c0 = _rotate(th, ox, oy)
    c1 = _rotate(th + turn, ox, oy)
    cmx, cmy = mx + c1[0] - c0[0], my + c1[1] - c0[1]
    return *_rotate(-(th + T_rc.theta), cmx, cmy), turn, "body", "camera"


def _step_args(cmds: list[Cmd]) -> list[tuple[SE2, str, str]]:
    return [(SE2.from_xytheta(x, y, th), f, t) for x, y, th, f, t in cmds]


@dataclass(frozen=True)
class StepRecord:
    """One control step as the world ran it: what the floor needs to redo its physics."""

    robot: tuple[float, float, float]  # start (x, y, pymunk angle)
    velocity: tuple[float, float, float]  # mean (vx, vy, ω) over the step
    travel: float  # the farthest a point of the robot travels along the path [m]
    obstacles: tuple[tuple[float, ...], ...]  # movable: (x, y, angle, vx, vy, ω) at start
    substeps: int
    contact: bool


@dataclass
class Stream:
    name: str
    config: WorldConfig
    cmds: list[Cmd]
    records: list[StepRecord]
    final: tuple[float, float, float]  # the world's pose after the last step

    @property
    def n(self) -> int:
        return len(self.cmds)

    def substeps(self) -> int:
        return sum(r.substeps for r in self.records)

    def skipped(self) -> int:
        return sum(r.substeps == 0 for r in self.records)

    def contact(self) -> int:
        return sum(r.contact for r in self.records)


def record_stream(name: str, config: WorldConfig, n: int, goal_at: Any, gait: Gait) -> Stream:
    """Run a controller (``goal_at(k, world) → (x, y)``) in a world of ``config`` for ``n``
    steps, recording its commands and, per step, what the floor needs."""
    from se2sim.world.drive import path_travel

    world = World(config)
    scene = world._scene  # reach in: the start state of each step, as pymunk holds it
    bodies = [body for body, _ in scene.movable]
    radius = config.robot.radius
    cmds: list[Cmd] = []
    records: list[StepRecord] = []
    for k in range(n):
        T = world.pose
        cmd = _command(T, goal_at(k, world), k, world.T_robot_camera, gait)
        obstacles = tuple((b.position.x, b.position.y, b.angle, b.velocity.x, b.velocity.y,
                           b.angular_velocity) for b in bodies)
        robot = (T.x, T.y, world._angle)
        res = world.step(SE2.from_xytheta(*cmd[:3]), cmd[3], cmd[4])
        c = res.commanded
        turn = _wrap(c.theta - T.theta)
        v = ((c.x - T.x) / config.dt, (c.y - T.y) / config.dt, turn / config.dt)
        travel = path_travel(complex(c.x - T.x, c.y - T.y), turn, radius)
        records.append(StepRecord(robot, v, travel, obstacles, res.substeps, res.contact))
        cmds.append(cmd)
    return Stream(name, config, cmds, records, (world.pose.x, world.pose.y, world.pose.theta))


# (a) contact-rich: goals inside walls and obstacles, each held for CONTACT_HOLD steps.
# An int goal is a movable obstacle's index in the obstacle poses: chased where it is now.
CONTACT_GOALS: list[tuple[float, float] | int] = [
    (2.5, 0.4), (1.25, 1.25), 0, (-0.4, -2.5), (-1.25, 1.2), 1, (-2.5, -0.3), (0.5, 2.5),
]
CONTACT_HOLD = 12


def contact_goal(k: int, world: World) -> tuple[float, float]:
    goal = CONTACT_GOALS[(k // CONTACT_HOLD) % len(CONTACT_GOALS)]
    if isinstance(goal, int):
        p = world.obstacle_poses()[goal]
        return (p.x, p.y)
    return goal


# (b) realistic mixed: a 1 m patrol in free space, every 30 steps 10 steps toward a bump.
PATROL = [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)]
BUMPS = [(2.6, 0.3), (1.25, 1.25), (1.4, -1.2), (-0.2, -2.6), (-2.6, -0.2)]
BUMP_EVERY, BUMP_STEPS = 30, 10


def mixed_goal_fn() -> Any:
    state = {"patrol": 0}

    def goal_at(k: int, world: World) -> tuple[float, float]:
        if k % BUMP_EVERY >= BUMP_EVERY - BUMP_STEPS:
            return BUMPS[(k // BUMP_EVERY) % len(BUMPS)]
        goal = PATROL[state["patrol"]]
        if math.hypot(goal[0] - world.pose.x, goal[1] - world.pose.y) < 0.25:
            state["patrol"] = (state["patrol"] + 1) % len(PATROL)
            goal = PATROL[state["patrol"]]
        return goal

    return goal_at


# (c) free: small moves about a 0.3 m circle around the origin.
FREE_GOALS = [(0.3, 0.0), (0.0, 0.3), (-0.3, 0.0), (0.0, -0.3)]
FREE_GAIT = Gait(step=0.03, turn=0.2, world_turn=0.05)


def free_goal(k: int, world: World) -> tuple[float, float]:
    return FREE_GOALS[(k // 12) % len(FREE_GOALS)]


# (d) scaling: a big arena with many small obstacles, a tour across it.
SCALE_ARENA = 16.0
SCALE_CASES = [  # name, static, movable
    ("static 0", 0, 0), ("static 10", 10, 0), ("static 100", 100, 0),
    ("static 1000", 1000, 0), ("movable 10", 0, 10), ("movable 100", 0, 100),
]
TOUR = [(5.0, 1.0), (5.0, 5.0), (-1.0, 6.0), (-6.0, 2.0), (-5.0, -5.0), (1.0, -6.0),
        (6.0, -3.0), (0.0, 0.0)]
TOUR_HOLD = 40  # at most this many steps per waypoint (a stuck robot moves on)


def tour_goal_fn() -> Any:
    state = {"goal": 0, "since": 0}

    def goal_at(k: int, world: World) -> tuple[float, float]:
        goal = TOUR[state["goal"]]
        state["since"] += 1
        if (state["since"] > TOUR_HOLD
                or math.hypot(goal[0] - world.pose.x, goal[1] - world.pose.y) < 0.25):
            state["goal"] = (state["goal"] + 1) % len(TOUR)
            state["since"] = 0
            goal = TOUR[state["goal"]]
        return goal

    return goal_at


def scale_config(n_static: int, n_movable: int, seed: int = 8) -> WorldConfig:
    rng = np.random.default_rng(seed)
    half = 0.5 * SCALE_ARENA - 0.3
    pts = np.empty((0, 2))
    while len(pts) < n_static + n_movable:
        p = rng.uniform(-half, half, 2)
        if math.hypot(*p) < 0.8 or (len(pts) and np.min(np.hypot(*(pts - p).T)) < 0.3):
            continue
        pts = np.vstack([pts, p])
    obstacles = []
    for i, (x, y) in enumerate(pts.tolist()):
        movable = i >= n_static
        if i % 2:
            obstacles.append(Obstacle("circle", x, y, radius=0.06, movable=movable, mass=0.5))
        else:
            obstacles.append(Obstacle("box", x, y, float(rng.uniform(-math.pi, math.pi)),
                                      size=(0.12, 0.12), movable=movable, mass=0.5))
    return WorldConfig(arena=(SCALE_ARENA, SCALE_ARENA), obstacles=tuple(obstacles))


def free_stream(n: int) -> Stream:
    s = record_stream("free", WorldConfig(), n, free_goal, FREE_GAIT)
    assert s.skipped() == s.n, f"free stream: only {s.skipped()} of {s.n} steps skipped"
    return s


# -- the measured things (each in a worker process) ------------------------------------------
# The wall clock: what a user waits. (The process CPU time was tried as a check: on the
# shared VM it moved with the wall clock, so it filtered none of the noise, and now and
# then it read above the wall clock; it is not used.)
_wall = time.perf_counter


def time_world(stream: Stream, inner: int) -> dict[str, Any]:
    """``inner`` replays of the stream, each in a fresh ``World`` (built untimed), after a
    warm-up on another one; the median replay. Then one more replay timed step by step
    (wall clock), for the split between skipped and simulated steps."""
    steps = _step_args(stream.cmds)
    warm = World(stream.config)
    for args in steps[:WARM_STEPS]:
        warm.step(*args)
    samples, replayed = [], True
    for _ in range(inner):
        world = World(stream.config)
        step = world.step
        t0 = _wall()
        for args in steps:
            step(*args)
        samples.append(_wall() - t0)
        replayed &= (world.pose.x, world.pose.y, world.pose.theta) == stream.final
    world = World(stream.config)
    step = world.step
    split = {"skipped": 0.0, "simulated": 0.0}
    per_step = _timer_overhead()
    for args, rec in zip(steps, stream.records, strict=True):
        t0 = _wall()
        step(*args)
        split["simulated" if rec.substeps else "skipped"] += _wall() - t0 - per_step
    return {"wall": statistics.median(samples), **split, "replayed": replayed}


def _timer_overhead() -> float:
    """What reading the clock around an empty region adds to it [s]."""
    best = math.inf
    for _ in range(5):
        n = 2000
        t0 = _wall()
        for _ in range(n):
            _wall()
            _wall()
        best = min(best, (_wall() - t0) / n)
    return best


class Floor:
    """The floor's scene (see the module docstring) and its per-step setup."""

    def __init__(self, config: WorldConfig) -> None:
        import pymunk

        from se2sim.world.scene import Scene
        from se2sim.world.sim import SETTLE_SUBSTEPS

        self.config = config
        self.settle = SETTLE_SUBSTEPS
        self.scene = Scene(config, pymunk.empty_callback)  # C no-op begin: no Python
        self.space = self.scene.space
        self.robot = self.scene.robot
        assert self.robot._velocity_func is None  # pymunk's C default velocity function
        drive = self.scene.drive
        self.control, self.pivot, self.gear = drive.control, drive.pivot, drive.gear
        self.movable = [body for body, _ in self.scene.movable]

    def place(self, rec: StepRecord) -> float:
        """Set up one control step as the world started it; its substep length ``h``."""
        cfg = self.config
        h = cfg.dt / rec.substeps
        n = rec.substeps - self.settle
        x, y, angle = rec.robot
        vx, vy, w = rec.velocity
        for body in (self.robot, self.control):
            body.position = (x, y)
            body.angle = angle
            body.velocity = (vx, vy)
            body.angular_velocity = w
        self.space.reindex_shapes_for_body(self.robot)
        for body, (ox, oy, oa, ovx, ovy, ow) in zip(self.movable, rec.obstacles, strict=True):
            body.position = (ox, oy)
            body.angle = oa
            body.velocity = (ovx, ovy)
            body.angular_velocity = ow
            self.space.reindex_shapes_for_body(body)
        # about the caps se2sim.world.drive.Drive.run sets while following the path, and
        # the solver iterations the world uses for this step (more where it may push)
        mass, moment, radius = self.robot.mass, self.robot.moment, cfg.robot.radius
        fix = cfg.collision_slop / h
        v_cap = rec.travel / n / h + 2.0 * fix
        w_cap = abs(w * cfg.dt) / n / h + 2.0 * fix / radius
        force = 1.5 * mass * v_cap / h
        self.pivot.max_bias, self.pivot.max_force = v_cap, force
        self.gear.max_bias = w_cap
        self.gear.max_force = max(1.5 * moment * w_cap / h, 2.0 * force * radius)
        squeeze = bool(self.movable) and self.scene.movable_within(
            complex(x, y), rec.travel + radius + cfg.max_substep_motion)
        self.scene.set_iterations(max(2 * cfg.solver_iterations, SQUEEZE_ITERATIONS)
                                  if squeeze else cfg.solver_iterations)
        return h


def time_floor(stream: Stream, raw: bool, inner: int) -> dict[str, Any]:
    """Seconds inside the substep loops over the steps the world simulated: ``inner``
    replays, each on a fresh scene (built untimed), after a warm-up on another one; the
    median replay. The clocks' own cost (read around every simulated step) is measured
    and subtracted."""
    from pymunk._chipmunk_cffi import lib

    records = [r for r in stream.records if r.substeps]
    cost = _timer_overhead()
    wall = _wall
    samples = []
    for rounds, timed in ((records[:WARM_STEPS], False), *((records, True),) * inner):
        floor = Floor(stream.config)
        space = floor.space
        space_step = space.step
        cp_step, cp_space = lib.cpSpaceStep, space._space
        total = 0.0
        for rec in rounds:
            h = floor.place(rec)
            if raw:
                t0 = wall()
                for _ in range(rec.substeps):
                    cp_step(cp_space, h)
                total += wall() - t0
            else:
                t0 = wall()
                for _ in range(rec.substeps):
                    space_step(h)
                total += wall() - t0
        if timed:
            samples.append(total - cost * len(rounds))
    return {"wall": statistics.median(samples), "replayed": True}


def floor_contact_steps(stream: Stream) -> int:
    """How many of the floor's steps have the robot touching something in some substep
    (untimed; looked at after every substep)."""
    floor = Floor(stream.config)
    touched = 0
    for rec in stream.records:
        if not rec.substeps:
            continue
        h = floor.place(rec)
        hit = [False]

        def visit(arb: Any, hit: list[bool] = hit) -> None:
            hit[0] = hit[0] or bool(arb.contact_point_set.points)

        for _ in range(rec.substeps):
            floor.space.step(h)
            floor.robot.each_arbiter(visit)
        touched += hit[0]
    return touched


def time_pendulum(n: int, inner: int) -> dict[str, Any]:
    """``n`` steps of gymnasium's unwrapped Pendulum-v1, actions sampled before timing:
    ``inner`` runs, each after ``reset`` (untimed), after a warm-up; the median run."""
    import gymnasium

    env = gymnasium.make("Pendulum-v1").unwrapped
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(n)]
    for a in actions[:WARM_STEPS]:
        env.step(a)
    step = env.step
    samples = []
    for _ in range(inner):
        env.reset(seed=0)
        t0 = _wall()
        for a in actions:
            step(a)
        samples.append(_wall() - t0)
    return {"wall": statistics.median(samples), "replayed": True}


def run_worker(name: str, data_path: str, inner: int) -> None:
    with open(data_path, "rb") as f:
        streams: dict[str, Stream] = pickle.load(f)
    kind, _, key = name.partition(":")
    if kind == "world":
        out = time_world(streams[key], inner)
    elif kind == "floor":
        out = time_floor(streams[key], raw=False, inner=inner)
    elif kind == "raw":
        out = time_floor(streams[key], raw=True, inner=inner)
    elif kind == "pendulum":
        out = time_pendulum(streams[key].n, inner)
    else:
        raise SystemExit(f"unknown worker {name!r}")
    print(json.dumps(out))


# -- the driver ------------------------------------------------------------------------------
Sample = dict[str, float]


def spawn(name: str, data_path: str, inner: int) -> Sample:
    proc = subprocess.run([sys.executable, os.path.abspath(__file__), "--worker", name,
                           "--data", data_path, "--inner", str(inner)],
                          capture_output=True, text=True)
    if proc.returncode:
        raise RuntimeError(f"worker {name} failed:\n{proc.stderr}")
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    if not out.pop("replayed"):
        raise RuntimeError(f"worker {name}: the replay did not end on the recorded pose")
    return out


def interleaved(names: list[str], data_path: str, rounds: int,
                inner: int) -> dict[str, list[Sample]]:
    """Round r runs every worker once, in an order rotated by r."""
    times: dict[str, list[Sample]] = {name: [] for name in names}
    for r in range(rounds):
        shift = r % len(names)
        for name in names[shift:] + names[:shift]:
            times[name].append(spawn(name, data_path, inner))
        print(f"  round {r + 1}/{rounds} done", file=sys.stderr, flush=True)
    return times


def ratio(times: dict[str, list[Sample]], a: str, b: str,
          field: str = "wall") -> tuple[float, float, float]:
    """Median, min and max over the rounds of ``a / b``; NaN when ``b`` did nothing."""
    pairs = [(x[field], y[field]) for x, y in zip(times[a], times[b], strict=True)]
    if not all(y > 0 for _, y in pairs):
        return math.nan, math.nan, math.nan  # nothing simulated: no floor to compare with
    rs = [x / y for x, y in pairs]
    return statistics.median(rs), min(rs), max(rs)


def _met(value: float, goal: float) -> str:
    return "met" if value <= goal else "NOT MET"


def profile(stream: Stream, top: int) -> str:
    """cProfile of one replay in a fresh world: the ``top`` functions by own time, in µs
    per control step (cProfile's own cost inflates Python calls; read it for shares)."""
    steps = _step_args(stream.cmds)
    world = World(stream.config)
    prof = cProfile.Profile()
    prof.enable()
    for args in steps:
        world.step(*args)
    prof.disable()
    stats = pstats.Stats(prof, stream=io.StringIO()).strip_dirs()
    entries = sorted(stats.stats.items(), key=lambda kv: -kv[1][2])  # type: ignore[attr-defined]
    total = sum(v[2] for _, v in entries)
    n = stream.n
    lines = [f"  total {total / n * 1e6:.1f} µs/step under the profiler",
             f"  {'own µs/step':>12s} {'share':>6s} {'cum µs/step':>12s} {'calls/step':>11s}"
             "  function"]
    for (file, line, func), (_, calls, own, cum, _) in entries[:top]:
        where = func if file == "~" else f"{file}:{line}({func})"
        lines.append(f"  {own / n * 1e6:12.2f} {own / total:6.1%} {cum / n * 1e6:12.2f} "
                     f"{calls / n:11.2f}  {where}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="3 rounds × 3 replays of 150-step streams")
    ap.add_argument("--steps", type=int, default=None, help="control steps per stream")
    ap.add_argument("--rounds", type=int, default=None, help="interleaved rounds")
    ap.add_argument("--inner", type=int, default=None,
                    help="timed replays per worker process (their median counts)")
    ap.add_argument("--profile", action="store_true", help="cProfile the world on (a), (c)")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("--data", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        run_worker(args.worker, args.data, args.inner or 1)
        return
    n = args.steps or (150 if args.quick else 400)
    rounds = args.rounds or (3 if args.quick else 9)
    inner = args.inner or (3 if args.quick else 5)
    t_start = time.perf_counter()

    default = WorldConfig()
    physics = default.replace(skip_free_steps=False)
    streams = {
        "a": record_stream("a", physics, n, contact_goal, Gait()),
        "b": record_stream("b", default, n, mixed_goal_fn(), Gait()),
        "b2": record_stream("b2", default, n, contact_goal, Gait()),
        "c": free_stream(max(n, 1000)),
    }
    for name, n_static, n_movable in SCALE_CASES:
        streams[name] = record_stream(name, scale_config(n_static, n_movable), n,
                                      tour_goal_fn(), Gait())
    floor_contact = {key: floor_contact_steps(s) for key, s in streams.items() if key != "c"}

    versions = (f"{platform.python_implementation()} {platform.python_version()}, "
                f"pymunk {metadata.version('pymunk')}, numpy {np.__version__}, "
                f"gymnasium {metadata.version('gymnasium')}")
    print(f"bench_world: se2sim World.step vs bare pymunk ({versions})")
    print(f"machine: {cpu_model()}, {os.cpu_count()} cores, {platform.system()} "
          f"{platform.machine()}; {time.strftime('%Y-%m-%d %H:%M %Z')}")
    print(f"{n}-step streams (c: {streams['c'].n}); {rounds} interleaved rounds, each "
          f"measurement in a fresh process timing {inner} replays (their median counts); "
          "medians over rounds; ratio = median of per-round ratios [range]\n")

    names = [f"{kind}:{key}" for key in ("a", "b", "b2") for kind in ("world", "floor", "raw")]
    names += ["world:c", "pendulum:c"]
    names += [f"{kind}:{case}" for case, _, _ in SCALE_CASES for kind in ("world", "floor")]
    with tempfile.TemporaryDirectory() as tmp:
        data_path = os.path.join(tmp, "streams.pickle")
        with open(data_path, "wb") as f:
            pickle.dump(streams, f)
        times = interleaved(names, data_path, rounds, inner)

    def us(name: str, field: str = "wall", per: int | None = None) -> float:
        """Median over the rounds of ``field``, in µs per step (or per ``per``)."""
        key = name.partition(":")[2]
        return statistics.median(t[field] for t in times[name]) / (per or streams[key].n) * 1e6

    def ratios(a: str, b: str, digits: int = 2) -> str:
        med, lo, hi = ratio(times, a, b)
        return f"{med:.{digits}f} [{lo:.{digits}f}-{hi:.{digits}f}]"

    goals: list[str] = []

    def goal_line(key: str, what: str, a: str, b: str, goal: float, digits: int = 2) -> None:
        med = ratio(times, a, b)[0]
        line = f"({key}) {what} ≤ {goal:g}×: {ratios(a, b, digits)} → {_met(med, goal)}"
        print(f"  goal {line}")
        goals.append(line)

    def stream_table(key: str, title: str, goal: float | None) -> None:
        s = streams[key]
        sim = s.n - s.skipped()
        print(title)
        print(f"  stream: {s.n} steps, {s.skipped()} skipped ({s.skipped() / s.n:.0%}), "
              f"{s.contact() / s.n:.0%} with contact (floor: {floor_contact[key] / s.n:.0%}), "
              f"{s.substeps() / max(sim, 1):.1f} substeps per simulated step")
        print(f"  {'':32s} {'µs/step':>9s} {'µs/substep':>11s} {'steps/s':>9s}")
        for kind, label in (("world", "World.step"), ("floor", "floor: space.step"),
                            ("raw", "floor: raw cpSpaceStep (info)")):
            v = us(f"{kind}:{key}")
            print(f"  {label:32s} {v:9.1f} {v * s.n / max(s.substeps(), 1):11.2f} "
                  f"{1e6 / v:9.0f}")
        if s.skipped():
            print(f"  World.step per skipped step {us(f'world:{key}', 'skipped', s.skipped()):.1f}"
                  f" µs, per simulated step {us(f'world:{key}', 'simulated', sim):.1f} µs "
                  f"(floor per simulated step {us(f'floor:{key}', per=sim):.1f} µs, for a "
                  "skipped one 0)")
        print(f"  World.step / raw floor: {ratios(f'world:{key}', f'raw:{key}')}; "
              f"space.step / raw: {ratios(f'floor:{key}', f'raw:{key}')}")
        if goal is None:
            print(f"  World.step / floor: {ratios(f'world:{key}', f'floor:{key}')}")
        else:
            goal_line(key, "World.step / floor", f"world:{key}", f"floor:{key}", goal)
        print()

    stream_table("a", "(a) physics on every step (skip_free_steps=False), contact-rich stream",
                 GOAL_PHYSICS)
    stream_table("b", "(b) default config (skipping on), realistic mixed stream", GOAL_DEFAULT)
    stream_table("b2", "(b, info) default config, the contact-rich stream of (a)", None)

    print("(c) proven-free steps (default config; every step skipped: substeps == 0)")
    print(f"  World.step {us('world:c'):.1f} µs/step; "
          f"Pendulum-v1 unwrapped step {us('pendulum:c'):.1f} µs/step")
    goal_line("c", "World.step / Pendulum-v1.step", "world:c", "pendulum:c", GOAL_FREE, 3)
    print()

    print(f"(d) scaling: {SCALE_ARENA:g} m arena, small obstacles, waypoint tour, default "
          "config (info, no goal)")
    print(f"  {'obstacles':12s} {'µs/step':>8s} {'floor µs':>9s} {'ratio':>6s} "
          f"{'skipped µs':>11s} {'sim. µs':>8s} {'skipped':>8s} {'substeps/step':>14s} "
          f"{'contact':>8s} {'floor':>6s}")
    for case, _, _ in SCALE_CASES:
        s = streams[case]
        med = ratio(times, f"world:{case}", f"floor:{case}")[0]
        sim = s.n - s.skipped()
        skipped_us = us(f"world:{case}", "skipped", s.skipped()) if s.skipped() else math.nan
        sim_us = us(f"world:{case}", "simulated", sim) if sim else math.nan
        print(f"  {case:12s} {us('world:' + case):8.1f} {us('floor:' + case):9.1f} "
              f"{'—' if math.isnan(med) else f'{med:.2f}':>6s} {skipped_us:11.1f} "
              f"{sim_us:8.1f} {s.skipped() / s.n:8.0%} {s.substeps() / s.n:14.1f} "
              f"{s.contact() / s.n:8.0%} {floor_contact[case] / s.n:6.0%}")
    print("  µs/step and floor µs over all steps; skipped µs / sim. µs: World.step per skipped"
          " / simulated step;\n  substeps/step over all steps (skipped ones count 0); "
          "contact: world's steps with contact, floor: the floor's\n")

    print("goals (ratio: median of the per-round ratios [their range]):")
    for line in goals:
        print(f"  {line}")
    print(f"\ntotal {time.perf_counter() - t_start:.0f} s")
    if args.profile:
        for key, title in (("a", "(a) physics every step, contact-rich"),
                           ("c", "(c) proven-free steps")):
            print(f"\ncProfile of World.step, {title}, by own time:")
            print(profile(streams[key], 18))


if __name__ == "__main__":
    main()
