"""se2sim.world.World: free space equals the group result, walls and obstacles stop the robot,
the same commands give the same poses, the camera moves as commanded, bad input is refused.

Geometry is measured here, not asked of pymunk: the robot's footprint is the box
``length × width`` centred on the body origin (``config.robot``); the arena is centred on the
origin with its walls' inner faces at ``±arena/2``. "Penetration" is how far the footprint
reaches past such a face (negative: short of it). Between substeps the robot's pose is read
by wrapping its ``velocity_func`` (pymunk calls it once per substep, after moving the body).
"""

from __future__ import annotations

import itertools
import math
import os
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pymunk
import pytest

from se2sim import SE2
from se2sim.motion import path_poses, rollout, target_pose
from se2sim.world import EpisodeStart, Obstacle, RobotConfig, World, WorldConfig
from se2sim.world.scene import MOVABLE_TYPE, ROBOT_TYPE

PI = math.pi
# The physics runs every step in these (the skip of provably free steps is tested apart).
# nothing to touch; a random walk drifts meters from the origin, where world-frame turns
# travel far: room for them
FREE = WorldConfig(walls=False, obstacles=(), skip_free_steps=False, max_step_travel=50.0)
WALLS_ONLY = WorldConfig(obstacles=(), skip_free_steps=False)  # the default 4 m arena, empty
FRAMES = ("body", "world", "aligned")
TARGETS = ("robot", "camera")


# -- geometry helpers ---------------------------------------------------------------------
def footprint(T: SE2, cfg: WorldConfig) -> np.ndarray:
    """The robot's four footprint corners (4, 2) in the world [m]."""
    hl, hw = 0.5 * cfg.robot.length, 0.5 * cfg.robot.width
    return T @ np.array([[hl, hw], [hl, -hw], [-hl, -hw], [-hl, hw]])


def box_corners(x: float, y: float, theta: float, sx: float, sy: float) -> np.ndarray:
    """A box's four corners (4, 2) in the world [m]: centre (x, y), heading theta, sx × sy."""
    local = 0.5 * np.array([[sx, sy], [sx, -sy], [-sx, -sy], [-sx, sy]])
    return SE2.from_xytheta(x, y, theta) @ local


def wall_penetration(T: SE2, cfg: WorldConfig) -> dict[str, float]:
    """How far the footprint reaches past each wall's inner face [m] (< 0: short of it)."""
    c = footprint(T, cfg)
    hx, hy = 0.5 * cfg.arena[0], 0.5 * cfg.arena[1]
    return {"east": c[:, 0].max() - hx, "west": -c[:, 0].min() - hx,
            "north": c[:, 1].max() - hy, "south": -c[:, 1].min() - hy}


def polygon_overlap(a: np.ndarray, b: np.ndarray) -> float:
    """Penetration depth of two convex polygons (separating axes); ≤ 0 when apart."""
    depth = math.inf
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        for ex, ey in edges:
            n = np.array([-ey, ex]) / math.hypot(ex, ey)
            pa, pb = a @ n, b @ n
            depth = min(depth, min(pa.max() - pb.min(), pb.max() - pa.min()))
    return depth


def circle_overlap(T: SE2, cfg: WorldConfig, centre: Any, radius: float) -> float:
    """Penetration depth of a circle into the robot's footprint; ≤ 0 when apart."""
    p = T.inverse() @ np.asarray(centre, dtype=np.float64)
    hl, hw = 0.5 * cfg.robot.length, 0.5 * cfg.robot.width
    q = np.clip(p, (-hl, -hw), (hl, hw))
    if np.array_equal(q, p):  # centre inside the box
        return radius + min(hl - abs(p[0]), hw - abs(p[1]))
    return radius - float(np.hypot(*(p - q)))


class SubstepSpy:
    """Records the robot's pose at every substep (wraps its velocity_func). Attach after
    ``reset``: a reset builds a fresh pymunk space."""

    def __init__(self, world: World) -> None:
        (self.body,) = [s.body for s in world.space.shapes if s.collision_type == ROBOT_TYPE]
        self.inner: Callable[..., None] = self.body.velocity_func
        self.poses: list[tuple[float, float, float]] = []
        self.body.velocity_func = self

    def __call__(self, body: Any, gravity: Any, damping: float, dt: float) -> None:
        self.poses.append((body.position.x, body.position.y, body.angle))
        self.inner(body, gravity, damping, dt)

    def take(self) -> SE2:
        xyt = np.array(self.poses).reshape(-1, 3)  # empty when the step skipped the physics
        self.poses = []
        return SE2.from_xytheta(xyt[:, 0], xyt[:, 1], xyt[:, 2])


def robot_body(world: World) -> Any:
    """The robot's pymunk body, found through the public ``space``."""
    (body,) = [s.body for s in world.space.shapes if s.collision_type == ROBOT_TYPE]
    return body


def random_delta(rng: np.random.Generator, cfg: WorldConfig) -> SE2:
    """Uniform over the allowed set: |t| ≤ max_delta_translation, |θ| ≤ max_delta_rotation."""
    r = cfg.max_delta_translation * math.sqrt(rng.uniform())
    a = rng.uniform(-PI, PI)
    return SE2.from_xytheta(r * math.cos(a), r * math.sin(a),
                            rng.uniform(-1.0, 1.0) * cfg.max_delta_rotation)


# -- free space ---------------------------------------------------------------------------
N_FREE = 500  # per (frame, target): 1000 commands per frame


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("frame", FRAMES)
def test_free_space_equals_rollout_bit_for_bit(frame: str, target: str) -> None:
    rng = np.random.default_rng([FRAMES.index(frame), TARGETS.index(target)])
    world = World(FREE)
    T0 = SE2.from_xytheta(0.3, -0.2, 0.5)
    world.reset(T0)
    deltas = [random_delta(rng, FREE) for _ in range(N_FREE)]
    poses = [world.pose]
    for k, d in enumerate(deltas):
        res = world.step(d, frame, target)
        assert not res.contact
        assert res.contact_impulse == 0.0
        assert np.array_equal(res.contact_normal, [0.0, 0.0])
        assert res.step == k + 1
        assert res.time == (k + 1) * FREE.dt
        assert res.substeps >= FREE.substeps + 1
        # pymunk itself got there: the snap only removes rounding (a drive that does not
        # move the robot would leave an error of the size of the step)
        assert res.snap_error <= 1e-12
        assert res.pose is world.pose
        poses.append(res.pose)
    want = rollout(T0, deltas, frame, target, world.T_robot_camera, dt=FREE.dt)
    got = SE2.stack(poses).as_xytheta()
    assert np.array_equal(got[-1], want.poses[-1].as_xytheta())
    assert np.array_equal(got, want.poses.as_xytheta())
    assert world.step_count == N_FREE


@pytest.mark.parametrize("frame", FRAMES)
def test_skipped_free_steps_equal_simulated_ones_bit_for_bit(frame: str) -> None:
    """Far from everything the world skips the physics; the poses are the same bits."""
    rng = np.random.default_rng(FRAMES.index(frame) + 40)
    skip = World(FREE.replace(skip_free_steps=True))
    sim = World(FREE)
    for world in (skip, sim):
        world.reset(SE2.from_xytheta(0.3, -0.2, 0.5))
    for _ in range(200):
        d = random_delta(rng, FREE)
        target = TARGETS[int(rng.integers(0, 2))]
        a, b = skip.step(d, frame, target), sim.step(d, frame, target)
        assert a.substeps == 0 and b.substeps > 0 and b.snap_error <= 1e-12
        assert np.array_equal(a.pose.params, b.pose.params)
        # and pymunk is left in the same state (its unwrapped angle included), as seen by
        # whoever reaches in through `space`
        ra, rb = (robot_body(world) for world in (skip, sim))
        assert (ra.position, ra.angle, ra.velocity) == (rb.position, rb.angle, rb.velocity)


def test_steps_within_reach_of_a_wall_are_simulated() -> None:
    world = World(WALLS_ONLY.replace(skip_free_steps=True))
    world.reset(SE2.from_xytheta(0.0, 0.0, 0.0))
    substeps = [world.step(SE2.trans_x(0.3)).substeps for _ in range(8)]
    # From x = 1.5 the footprint (0.18 m radius) can reach x ≤ 1.99: still nothing in reach.
    assert substeps[:6] == [0] * 6
    assert all(n > 0 for n in substeps[6:])  # from x = 1.8 the east wall is in reach
    assert world.pose.x + 0.15 <= 2.0 + 2 * WALLS_ONLY.collision_slop


def test_a_sliding_obstacle_keeps_the_physics_on() -> None:
    world = World(WorldConfig())
    (box,) = [s.body for s in world.space.shapes if s.collision_type == MOVABLE_TYPE
              and isinstance(s, pymunk.Poly)]
    box.velocity = (-1.0, 0.0)  # reached in through `space`: sliding
    assert world.step(SE2.trans_x(0.01)).substeps > 0
    x0 = box.position.x
    assert world.step(SE2.trans_x(0.01)).substeps > 0 and box.position.x < x0


def test_free_space_mixed_frames_and_targets() -> None:
    rng = np.random.default_rng(11)
    world = World(FREE)
    n = 150
    deltas = [random_delta(rng, FREE) for _ in range(n)]
    frames = [FRAMES[i] for i in rng.integers(0, 3, n)]
    targets = [TARGETS[i] for i in rng.integers(0, 2, n)]
    poses = [world.pose]
    for d, f, t in zip(deltas, frames, targets, strict=True):
        res = world.step(d, f, t)
        assert not res.contact
        assert np.array_equal(res.commanded.as_xytheta(),
                              target_pose(poses[-1], d, f, t, world.T_robot_camera).as_xytheta())
        poses.append(res.pose)
    want = rollout(SE2.identity(), deltas, frames, targets, world.T_robot_camera)
    assert np.array_equal(SE2.stack(poses).as_xytheta(), want.poses.as_xytheta())


def test_free_space_in_the_default_world() -> None:
    """Walls and obstacles present but out of reach: still the group result, bit for bit."""
    world = World()
    rng = np.random.default_rng(5)
    T = world.pose
    for k in range(60):
        # wander within ~0.6 m of the origin: away and back
        d = SE2.from_xytheta(*rng.uniform(-0.3, 0.3, 2), rng.uniform(-1.5, 1.5))
        if k % 2:
            d = SE2.from_xytheta(-T.x, -T.y, rng.uniform(-1.5, 1.5))
            frame = "aligned"
        else:
            frame = FRAMES[k % 3]
        want = target_pose(T, d, frame)
        res = world.step(d, frame)
        assert not res.contact
        assert np.array_equal(res.pose.as_xytheta(), want.as_xytheta())
        T = res.pose


@pytest.mark.parametrize("frame", FRAMES)
def test_no_point_moves_more_than_max_substep_motion(frame: str) -> None:
    """The anti-tunnelling rule: fast commands get more substeps."""
    world = World(WALLS_ONLY)
    cfg = WALLS_ONLY
    world.reset(SE2.from_xytheta(-1.0, -1.2, 0.3))
    spy = SubstepSpy(world)
    d = SE2.from_xytheta(cfg.max_delta_translation, 0.0, cfg.max_delta_rotation)
    res = world.step(d, frame)
    assert not res.contact
    path = spy.take()
    assert len(path) == res.substeps
    corners = np.stack([footprint(T, cfg) for T in path])  # (n, 4, 2)
    moves = np.linalg.norm(np.diff(corners, axis=0), axis=-1)
    assert moves.max() <= cfg.max_substep_motion * (1 + 1e-6)
    assert res.substeps > cfg.max_delta_translation / cfg.max_substep_motion


# -- walls ----------------------------------------------------------------------------------
def check_never_passes(path: SE2, cfg: WorldConfig) -> None:
    """At every substep: the footprint stays short of the walls' outer faces and the robot
    origin inside the arena."""
    for T in path:
        pen = wall_penetration(T, cfg)
        assert max(pen.values()) < cfg.wall_thickness, f"through a wall at {T}: {pen}"
        assert abs(T.x) < 0.5 * cfg.arena[0] and abs(T.y) < 0.5 * cfg.arena[1], (
            f"robot origin left the arena: {T}")


@pytest.mark.parametrize(("heading", "wall", "normal"),
                         [(0.0, "east", (1, 0)), (PI / 2, "north", (0, 1)),
                          (PI, "west", (-1, 0)), (-PI / 2, "south", (0, -1))])
def test_head_on_into_a_wall_at_top_speed(heading: float, wall: str,
                                          normal: tuple[int, int]) -> None:
    cfg = WALLS_ONLY
    slop = cfg.collision_slop
    world = World(cfg)
    world.reset(SE2.from_xytheta(0.0, 0.0, heading))
    spy = SubstepSpy(world)
    touched = 0
    for _ in range(8):  # 4 m of commands; the wall is 1.85 m away
        res = world.step(SE2.trans_x(cfg.max_delta_translation))
        check_never_passes(spy.take(), cfg)
        pen = wall_penetration(res.pose, cfg)
        assert pen[wall] <= 2 * slop, pen
        if res.contact:
            touched += 1
            np.testing.assert_allclose(res.contact_normal, normal, atol=1e-3)
            assert res.contact_impulse > 0.0
            assert pen[wall] >= -2 * slop, "stopped short of the wall"
    assert touched >= 4
    assert abs(math.remainder(world.pose.theta - heading, 2 * PI)) < 1e-3  # no spin


OBLIQUE = {
    # aligned frame: 30° off the wall, at top speed
    "aligned": (SE2.from_xytheta(0.0, -1.8, 0.0),
                SE2.from_xytheta(0.5 * math.cos(PI / 6), 0.5 * math.sin(PI / 6), 0.0)),
    # body frame: both components, heading along +x
    "body": (SE2.from_xytheta(0.0, -1.5, 0.0), SE2.from_xytheta(0.4, 0.3, 0.0)),
}


@pytest.mark.parametrize("frame", sorted(OBLIQUE))
def test_oblique_into_a_wall_slides_along_it(frame: str) -> None:
    cfg = WALLS_ONLY
    slop = cfg.collision_slop
    T0, d = OBLIQUE[frame]
    assert math.hypot(d.x, d.y) == pytest.approx(cfg.max_delta_translation)
    world = World(cfg)
    world.reset(T0)
    spy = SubstepSpy(world)
    ys = []
    for _ in range(12):
        res = world.step(d, frame)
        check_never_passes(spy.take(), cfg)
        pen = wall_penetration(res.pose, cfg)
        assert pen["east"] <= 2 * slop
        if res.contact:
            assert abs(pen["east"]) <= 2 * slop  # at the wall, not off it
            ys.append(res.pose.y)
    assert len(ys) >= 5, "never slid"
    assert all(b > a + 0.05 for a, b in itertools.pairwise(ys)), ys  # keeps sliding


@pytest.mark.parametrize(("start", "wall"),
                         [((1.55, 1.55, PI / 4), "north"), ((1.55, -1.55, -PI / 4), "east")])
def test_world_frame_swing_into_a_wall(start: tuple[float, float, float], wall: str) -> None:
    """A world-frame rotation swings the robot about the origin at radius 2.19 m, beyond the
    walls (2 m): the wall must stop it, every substep and at the end of every step."""
    cfg = WALLS_ONLY
    slop = cfg.collision_slop
    world = World(cfg)
    T0 = SE2.from_xytheta(*start)
    world.reset(T0)
    spy = SubstepSpy(world)
    assert max(wall_penetration(T0, cfg).values()) < 0
    # the free path would pass 0.19 m beyond the wall's face
    s = np.linspace(0, 1, 201)
    free = path_poses(T0, SE2.rot(cfg.max_delta_rotation), s, "world")
    assert max(wall_penetration(T, cfg)[wall] for T in free) > 0.1
    first = world.step(SE2.rot(cfg.max_delta_rotation), "world")
    assert first.contact
    check_never_passes(spy.take(), cfg)
    assert max(wall_penetration(first.pose, cfg).values()) <= 2 * slop
    for _ in range(3):  # round the arena: every wall in turn
        res = world.step(SE2.rot(cfg.max_delta_rotation), "world")
        check_never_passes(spy.take(), cfg)
        assert max(wall_penetration(res.pose, cfg).values()) <= 2 * slop


# -- obstacles -----------------------------------------------------------------------------
def test_movable_box_is_pushed() -> None:
    cfg = WorldConfig()  # obstacle 2 is the movable 0.3 m box at (1.4, -1.2)
    ob = cfg.obstacles[2]
    assert ob.movable and ob.shape == "box"
    world = World(cfg)
    world.reset(SE2.from_xytheta(0.6, -1.2, 0.0))
    before = world.obstacle_poses().as_xytheta()
    np.testing.assert_array_equal(before[0], (1.4, -1.2, 0.0))
    res = world.step(SE2.trans_x(0.3))
    assert not res.contact  # front at 1.05, box face at 1.25
    res = world.step(SE2.trans_x(0.3))
    assert res.contact
    np.testing.assert_allclose(res.contact_normal, (1.0, 0.0), atol=1e-6)
    after = res.obstacle_poses.as_xytheta()
    assert after.shape == (2, 3)
    moved = after[0] - before[0]
    assert moved[0] > 0.05  # pushed along +x ...
    assert abs(moved[1]) < 0.01 * moved[0]  # ... and nowhere else
    np.testing.assert_array_equal(after[1], before[1])  # the other movable is untouched
    box = box_corners(*after[0], *ob.size)
    depth = polygon_overlap(footprint(res.pose, cfg), box)
    assert depth <= 2 * cfg.collision_slop, f"robot {depth:.4g} m into the box"


def test_movable_circle_is_pushed() -> None:
    cfg = WorldConfig()  # obstacle 3: movable circle r 0.15 at (-1.3, -1.35)
    world = World(cfg)
    world.reset(SE2.from_xytheta(-0.6, -1.35, PI))  # facing it
    before = world.obstacle_poses().as_xytheta()[1]
    for _ in range(3):
        res = world.step(SE2.trans_x(0.25))
    after = res.obstacle_poses.as_xytheta()[1]
    assert after[0] < before[0] - 0.1  # pushed along -x
    assert abs(after[1] - before[1]) < 0.05
    depth = circle_overlap(res.pose, cfg, after[:2], 0.15)
    assert depth <= 2 * cfg.collision_slop, f"robot {depth:.4g} m into the circle"


def test_pushed_box_stops_at_the_wall_and_so_does_the_robot() -> None:
    cfg = WorldConfig(obstacles=(Obstacle("box", 1.0, 0.0, movable=True),))
    world = World(cfg)
    world.reset()
    for _ in range(7):
        res = world.step(SE2.trans_x(cfg.max_delta_translation))
        bx, by, bth = res.obstacle_poses.as_xytheta()[0]
        box = box_corners(bx, by, bth, 0.3, 0.3)
        into_wall = box[:, 0].max() - 2.0
        assert into_wall <= 2 * cfg.collision_slop, f"box {into_wall:.4g} m into the wall"
        depth = polygon_overlap(footprint(res.pose, cfg), box)
        assert depth <= 2 * cfg.collision_slop, f"robot {depth:.4g} m into the box"
    assert res.contact
    assert box[:, 0].max() == pytest.approx(2.0, abs=2 * cfg.collision_slop)  # squeezed to it


def test_static_circle_stops_the_robot() -> None:
    cfg = WorldConfig()  # obstacle 1: static circle r 0.2 at (1.25, 1.25)
    world = World(cfg)
    world.reset(SE2.from_xytheta(0.3, 1.25, 0.0))
    movables = world.obstacle_poses().as_xytheta()
    for _ in range(5):
        res = world.step(SE2.trans_x(0.3))
        depth = circle_overlap(res.pose, cfg, (1.25, 1.25), 0.2)
        assert depth <= 2 * cfg.collision_slop, f"step {res.step}: {depth:.4g} m inside"
    assert res.contact
    # stopped with its front face at the circle: x = 1.25 - 0.2 - 0.15
    assert res.pose.x == pytest.approx(0.9, abs=2 * cfg.collision_slop)
    assert res.pose.y == pytest.approx(1.25, abs=1e-6)
    np.testing.assert_array_equal(res.obstacle_poses.as_xytheta(), movables)


def test_static_rotated_box_stops_the_robot() -> None:
    cfg = WorldConfig()  # obstacle 0: static 0.4 x 0.3 box at (-1.25, 1.2), θ 0.3
    ob = cfg.obstacles[0]
    box = box_corners(ob.x, ob.y, ob.theta, *ob.size)
    world = World(cfg)
    world.reset(SE2.from_xytheta(-0.3, 1.2, PI))
    spy = SubstepSpy(world)
    touched = False
    for _ in range(6):
        res = world.step(SE2.trans_x(0.3))
        touched |= res.contact
        depth = polygon_overlap(footprint(res.pose, cfg), box)
        assert depth <= 2 * cfg.collision_slop, (
            f"step {res.step} ends {depth:.4g} m inside the static box (contact {res.contact})")
        # never through it: the robot origin stays on the near (+x) side of the box
        for T in spy.take():
            local = SE2.from_xytheta(ob.x, ob.y, ob.theta).inverse() @ T.translation
            assert local[0] > 0.5 * ob.size[0]
    assert touched


# -- determinism ---------------------------------------------------------------------------
def determinism_run() -> list[str]:
    """A fixed command sequence with contacts (walls, a pushed box, a static circle, a
    swing); every pose and obstacle pose after every step, as float.hex strings, and the
    number of contact steps last."""
    world = World()
    world.reset(SE2.from_xytheta(0.6, -1.2, 0.0))
    cmds: list[tuple[SE2, str, str]] = []
    cmds += [(SE2.trans_x(0.3), "body", "robot")] * 6  # push the box into the east wall
    cmds += [(SE2.from_xytheta(0.1, 0.45, 0.3), "aligned", "robot")] * 6  # slide up the wall
    cmds += [(SE2.rot(0.5), "world", "camera")] * 3
    cmds += [(SE2.from_xytheta(0.49, 0.05, 0.2), "body", "robot")] * 6
    cmds += [(SE2.from_xytheta(0.3, -0.1, -0.4), "body", "camera")] * 6
    cmds += [(SE2.rot(-PI / 2), "world", "robot")] * 3
    out, contacts = [], 0
    for d, f, t in cmds:
        res = world.step(d, f, t)
        contacts += res.contact
        values = [*res.pose.as_xytheta(), *res.obstacle_poses.as_xytheta().ravel(),
                  res.contact_impulse, *res.contact_normal]
        out.append(" ".join(float(v).hex() for v in values))
    out.append(str(contacts))
    return out


def test_same_commands_same_poses_in_two_worlds() -> None:
    a, b = determinism_run(), determinism_run()
    assert int(a[-1]) >= 10  # contacts really happened, so this is not only the snap
    assert a == b


def test_same_commands_same_poses_in_another_process() -> None:
    here = determinism_run()
    code = (f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); "
            "import test_world; print('\\n'.join(test_world.determinism_run()))")
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=env, cwd=Path(__file__).parents[2], timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    there = proc.stdout.splitlines()
    assert len(there) == len(here)
    assert there == here


def test_reset_replays_like_a_fresh_world() -> None:
    world = World()
    world.reset(SE2.from_xytheta(0.6, -1.2, 0.0))
    for _ in range(5):
        world.step(SE2.trans_x(0.3))  # push the box
    world.reset(SE2.from_xytheta(0.6, -1.2, 0.0))
    np.testing.assert_array_equal(world.obstacle_poses().as_xytheta(),
                                  [(1.4, -1.2, 0.0), (-1.3, -1.35, 0.0)])
    assert world.step_count == 0 and world.time == 0.0
    fresh = World()
    fresh.reset(SE2.from_xytheta(0.6, -1.2, 0.0))
    for _ in range(5):
        a, b = world.step(SE2.trans_x(0.3)), fresh.step(SE2.trans_x(0.3))
        assert np.array_equal(a.pose.as_xytheta(), b.pose.as_xytheta())
        assert np.array_equal(a.obstacle_poses.as_xytheta(), b.obstacle_poses.as_xytheta())


# -- camera --------------------------------------------------------------------------------
def test_world_camera_is_the_lectures() -> None:
    cfg = WorldConfig(walls=False, obstacles=(), landmarks=((1.0, 3.0), (1.0, 1.0)))
    world = World(cfg)
    world.reset(SE2.from_xytheta(1.0, 2.0, PI / 2))
    np.testing.assert_allclose(world.camera_pose.as_xytheta(), (1.0, 2.1, PI / 2), atol=1e-15)
    assert np.array_equal(world.camera_pose.as_xytheta(),
                          (world.pose @ world.T_robot_camera).as_xytheta())
    obs = world.observe()
    np.testing.assert_allclose(obs.points_camera, [[0.9, 0.0], [-1.1, 0.0]], atol=1e-15)
    np.testing.assert_array_equal(obs.visible, [True, False])


@pytest.mark.parametrize("frame", FRAMES)
def test_camera_target_moves_the_camera_as_commanded(frame: str) -> None:
    rng = np.random.default_rng(FRAMES.index(frame) + 20)
    world = World(FREE)
    for _ in range(60):
        d = random_delta(rng, FREE)
        C0 = world.camera_pose
        res = world.step(d, frame, "camera")
        assert not res.contact
        C1 = world.camera_pose
        if frame == "body":
            want = C0 @ d
        elif frame == "world":
            want = d @ C0
        else:  # turn about the camera origin, translate along world axes
            want = SE2.from_xytheta(C0.x + d.x, C0.y + d.y, C0.theta + d.theta)
        np.testing.assert_allclose(C1.as_xytheta()[:2], want.as_xytheta()[:2], atol=1e-12)
        assert abs(math.remainder(C1.theta - want.theta, 2 * PI)) <= 1e-12
        # the robot follows rigidly
        assert C1.allclose(res.pose @ world.T_robot_camera, atol=1e-15)


# -- bad input -----------------------------------------------------------------------------
def assert_still_usable(world: World, pose: SE2, steps: int) -> None:
    """The failed call changed nothing, and a normal step works and lands where it should."""
    assert np.array_equal(world.pose.as_xytheta(), pose.as_xytheta())
    assert world.step_count == steps
    d = SE2.from_xytheta(0.1, 0.05, 0.2)
    res = world.step(d)
    assert not res.contact
    assert np.array_equal(res.pose.as_xytheta(), (pose @ d).as_xytheta())
    assert res.step == steps + 1


_inf = SE2.trans(1e308, 0.0) @ SE2.trans(1e308, 0.0)
BAD_DELTAS = {
    "inf": (_inf, r"delta must be finite"),
    "nan": (_inf @ _inf.inverse(), r"delta must be finite"),
    "too far": (SE2.trans(0.6, 0.0), r"delta translation 0\.6 m exceeds max_delta_translat"
                                     r"ion 0\.5 m"),
    "too far diagonally": (SE2.trans(0.4, 0.4), "exceeds max_delta_translation"),
    "too far backwards": (SE2.trans_y(-0.51), "exceeds max_delta_translation"),
    "too much turn": (SE2.rot(1.6), r"delta rotation 1\.6 rad exceeds max_delta_rotation "
                                    r"1\.5707963267948966 rad"),
    "too much turn, negative": (SE2.rot(-2.0), "exceeds max_delta_rotation"),
    "a batch": (SE2.identity(shape=(2,)), "delta must be a single SE2 pose"),
    "a tuple": ((0.1, 0.0, 0.0), "delta must be an SE2, got tuple"),  # (a TypeError)
}


@pytest.mark.parametrize("name", list(BAD_DELTAS))
def test_bad_deltas_are_refused(name: str) -> None:
    delta, message = BAD_DELTAS[name]
    assert not (isinstance(delta, SE2) and delta.shape == () and math.isfinite(delta.x)
                and math.hypot(delta.x, delta.y) <= 0.5 and abs(delta.theta) <= PI / 2)
    world = World(FREE)
    world.step(SE2.trans_x(0.2))
    pose = world.pose
    error = TypeError if not isinstance(delta, SE2) else ValueError
    for frame in FRAMES:
        with pytest.raises(error, match=message):
            world.step(delta, frame)
        with pytest.raises(error, match=message):
            world.step(delta, frame, "camera")
    assert_still_usable(world, pose, 1)


def test_limits_are_inclusive() -> None:
    cfg = FREE
    world = World(cfg)
    world.step(SE2.trans(0.3, 0.4))  # |t| = 0.5 exactly
    world.step(SE2.rot(cfg.max_delta_rotation))
    world.step(SE2.rot(-cfg.max_delta_rotation))
    assert world.step_count == 3
    # built at the limit as (L cos a, L sin a): |t| can round just past L, still accepted
    world = World(FREE.replace(max_delta_translation=0.3))
    for a in np.linspace(-PI, PI, 201):
        world.step(SE2.trans(0.3 * math.cos(a), 0.3 * math.sin(a)))
    with pytest.raises(ValueError, match="exceeds max_delta_translation"):
        world.step(SE2.trans_x(0.3 * (1 + 1e-12)))


def test_limits_are_configurable() -> None:
    cfg = FREE.replace(max_delta_translation=0.1, max_delta_rotation=0.2)
    world = World(cfg)
    world.step(SE2.from_xytheta(0.1, 0.0, 0.2))  # at the limits: fine
    pose = world.pose
    with pytest.raises(ValueError, match=r"delta translation 0\.15 m exceeds "
                                         r"max_delta_translation 0\.1 m"):
        world.step(SE2.trans_x(0.15))
    with pytest.raises(ValueError, match=r"delta rotation 0\.25 rad exceeds "
                                         r"max_delta_rotation 0\.2 rad"):
        world.step(SE2.rot(0.25))
    assert np.array_equal(world.pose.as_xytheta(), pose.as_xytheta())
    # the default limits would accept both
    World(FREE).step(SE2.trans_x(0.15))
    World(FREE).step(SE2.rot(0.25))


@pytest.mark.parametrize(("kwargs", "message"),
                         [({"frame": "local"}, r"frame must be one of .*got 'local'"),
                          ({"frame": "Body"}, r"frame must be one of .*got 'Body'"),
                          ({"target": "arm"}, r"target must be one of .*got 'arm'"),
                          ({"target": None}, r"target must be one of .*got None")])
def test_unknown_frame_or_target(kwargs: dict[str, Any], message: str) -> None:
    world = World(FREE)
    world.step(SE2.trans_x(0.2))
    pose = world.pose
    with pytest.raises(ValueError, match=message):
        world.step(SE2.trans_x(0.1), **kwargs)
    assert_still_usable(world, pose, 1)


@pytest.mark.parametrize(("start", "what"),
                         [((2.0, 0.0, 0.0), "east wall"),
                          ((0.0, -1.95, 0.0), "south wall"),
                          ((-1.95, 1.95, 0.3), "(west|north) wall"),
                          ((2.05, 0.0, PI / 2), "east wall"),  # entirely inside it
                          ((1.25, 1.25, 0.0), r"obstacle 1 \(circle\)"),
                          ((1.25, 1.05, 0.0), r"obstacle 1 \(circle\)"),
                          ((-1.25, 1.2, 0.3), r"obstacle 0 \(box\)"),
                          ((1.4, -1.2, 0.0), r"obstacle 2 \(movable box\)"),
                          ((-1.3, -1.2, 0.0), r"obstacle 3 \(movable circle\)")])
def test_reset_into_something_is_refused(start: tuple[float, float, float], what: str) -> None:
    world = World()
    world.reset(SE2.from_xytheta(0.3, -0.6, 0.2))
    world.step(SE2.trans_x(0.1))
    pose, obstacles = world.pose, world.obstacle_poses().as_xytheta()
    with pytest.raises(ValueError, match=rf"^T_world_robot = .* overlaps the {what}.* by "
                                         r"[0-9.e-]+ m$"):
        world.reset(SE2.from_xytheta(*start))
    np.testing.assert_array_equal(world.obstacle_poses().as_xytheta(), obstacles)
    assert world.time == pytest.approx(world.config.dt)
    assert_still_usable(world, pose, 1)


@pytest.mark.parametrize("start", [(5.0, 5.0, 0.0), (0.0, -3.0, 1.0)])
def test_reset_outside_the_arena_is_refused(start: tuple[float, float, float]) -> None:
    world = World()
    with pytest.raises(ValueError, match=r"is outside the 4 m × 4 m arena"):
        world.reset(SE2.from_xytheta(*start))
    assert_still_usable(world, SE2.identity(), 0)


def test_failed_reset_leaves_pushed_obstacles_where_they_were() -> None:
    world = World()
    world.reset(SE2.from_xytheta(0.6, -1.2, 0.0))
    for _ in range(3):
        world.step(SE2.trans_x(0.3))
    pushed = world.obstacle_poses().as_xytheta()
    assert pushed[0, 0] > 1.5
    pose = world.pose
    with pytest.raises(ValueError, match="overlaps the north wall"):
        world.reset(SE2.from_xytheta(0.0, 1.95, 0.0))
    np.testing.assert_array_equal(world.obstacle_poses().as_xytheta(), pushed)
    np.testing.assert_array_equal(world.pose.as_xytheta(), pose.as_xytheta())
    # and a good reset still puts everything back
    world.reset()
    np.testing.assert_array_equal(world.obstacle_poses().as_xytheta(),
                                  [(1.4, -1.2, 0.0), (-1.3, -1.35, 0.0)])


def test_reset_rejects_a_batch_and_accepts_touching() -> None:
    world = World(WALLS_ONLY)
    with pytest.raises(ValueError, match="T_world_robot must be a single SE2 pose"):
        world.reset(SE2.identity(shape=(1,)))
    # touching the east wall within the slop is not an overlap
    T = SE2.from_xytheta(2.0 - 0.15 - 0.5 * WALLS_ONLY.collision_slop, 0.0, 0.0)
    assert world.reset(T) is T


def test_world_with_an_overlapping_default_start_is_refused() -> None:
    with pytest.raises(ValueError, match=r"overlaps the obstacle 0 \(circle\)"):
        World(WorldConfig(obstacles=(Obstacle("circle", 0.1, 0.0, radius=0.2),)))


def test_recorder_sees_resets_and_steps() -> None:
    class Log:
        def __init__(self) -> None:
            self.events: list[tuple[str, Any]] = []

        def on_reset(self, start: EpisodeStart) -> None:
            self.events.append(("reset", start.pose))

        def on_step(self, result: Any) -> None:
            self.events.append(("step", result))

    log = Log()
    world = World(FREE, log)
    assert [e[0] for e in log.events] == ["reset"]  # the constructor resets
    res = world.step(SE2.trans_x(0.1))
    world.reset(SE2.trans_y(1.0))
    with pytest.raises(ValueError):
        world.step(SE2.trans_x(9.0))  # refused: not reported
    assert [e[0] for e in log.events] == ["reset", "step", "reset"]
    assert log.events[1][1] is res
    assert res.command.delta is not None and res.command.frame == "body"
    np.testing.assert_array_equal(log.events[2][1].as_xytheta(), (0.0, 1.0, 0.0))


# -- known gaps (reported; strict xfail so a fix shows up as XPASS → remove the marker) -------
def _drifted(n: int = 40) -> SE2:
    """A pose whose rotation is no longer unit, made with public operations only:
    ``T @ (T⁻¹ @ G)`` is G in the group, but each round doubles the norm error."""
    T = SE2.from_xytheta(0.0, 0.0, 0.4) @ SE2.rot(0.1)  # 1 ulp off the unit circle
    G = SE2.from_xytheta(0.05, 0.02, 0.1)
    for _ in range(n):
        T = T @ (T.inverse() @ G)
    return T


def test_a_closed_loop_no_longer_drifts_off_the_group() -> None:
    d = _drifted(60)
    assert abs(np.linalg.det(d.as_matrix()[:2, :2]) - 1.0) < 1e-12


def test_a_non_rigid_delta_is_refused() -> None:
    d = SE2._make(complex(1.01, 0.0), 0j)  # |R| = 1.01: what unchecked drift would give
    assert math.hypot(d.x, d.y) < 0.5 and abs(d.theta) < 1.0  # yet within the limits
    world = World(FREE)
    with pytest.raises(ValueError, match=r"delta's rotation is off the unit circle: "
                                         r"\|\|R\| − 1\| = 1\.0e-02"):
        world.step(d)
    assert world.step(SE2.trans_x(0.1)).pose.allclose(SE2.trans_x(0.1), atol=1e-15)


def test_closed_loop_commands_keep_the_pose_rigid() -> None:
    """A controller that commands Δ = T⁻¹ @ T_goal (the textbook body-frame error)."""
    world = World(FREE)
    world.reset(SE2.from_xytheta(1.0, 0.0, PI / 2))
    for k in range(80):  # round a unit circle, 0.1 rad per step
        a = 0.1 * (k + 1)
        goal = SE2.from_xytheta(math.cos(a), math.sin(a), a + PI / 2)
        res = world.step(world.pose.inverse() @ goal)
        assert not res.contact
    R = world.pose.as_matrix()[:2, :2]
    assert abs(np.linalg.det(R) - 1.0) < 1e-9, f"det R = {np.linalg.det(R):.3g}"


@pytest.mark.parametrize(("obstacles", "message"), [
    ((Obstacle("box", 1.95, 0.0, movable=True),),
     r"obstacle 0 \(movable box\) overlaps the east wall by 0\.1 m"),
    ((Obstacle("circle", 0.0, 0.0, radius=0.3), Obstacle("box", 0.3, 0.0, movable=True)),
     r"obstacle 1 \(movable box\) overlaps the obstacle 0 \(circle\) by 0\.15 m"),
    ((Obstacle("box", 3.0, 0.0),), r"obstacle 0 \(box\) at \(3, 0\) is outside the 4 m × 4 m"),
])
def test_misplaced_obstacles_are_refused(obstacles: tuple[Obstacle, ...], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        World(WorldConfig(obstacles=obstacles))


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_a_non_finite_start_pose_is_refused(bad: float) -> None:
    world = World(WorldConfig(walls=False, obstacles=()))
    drifted = SE2._make(complex(bad, 0.0), 0j)  # what unchecked arithmetic could produce
    with pytest.raises(ValueError, match="T_world_robot must be finite"):
        world.reset(drifted)
    assert_still_usable(world, SE2.identity(), 0)


def test_skipping_changes_nothing_among_static_obstacles() -> None:
    """A random walk through the default arena with its static obstacles only (walls, a box,
    a circle) gives the same bits with and without skipping the free steps. (With movable
    obstacles it need not: pymunk's contact caches do not advance in a skipped step.)"""
    static = WorldConfig().replace(
        obstacles=tuple(o for o in WorldConfig().obstacles if not o.movable))
    rng = np.random.default_rng(3)
    cmds = [(SE2.from_xytheta(rng.uniform(-0.1, 0.3), rng.uniform(-0.1, 0.1),
                              rng.uniform(-0.4, 0.4)), FRAMES[i % 3], TARGETS[i % 2])
            for i in range(400)]
    runs = {}
    for skip in (True, False):
        world = World(static.replace(skip_free_steps=skip))
        results = [world.step(*cmd) for cmd in cmds]
        runs[skip] = results
    skipped = sum(r.substeps == 0 for r in runs[True])
    touched = sum(r.contact for r in runs[True])
    assert skipped >= 20 and touched >= 50  # both paths really are exercised
    for a, b in zip(runs[True], runs[False], strict=True):
        assert np.array_equal(a.pose.params, b.pose.params)
        assert np.array_equal(a.obstacle_poses.params, b.obstacle_poses.params)


def test_fixed_obstacles_may_overlap_each_other_and_the_walls() -> None:
    """An L shape from two boxes, one of them built into the wall: fixed, so nothing moves."""
    World(WorldConfig(obstacles=(Obstacle("box", 1.9, 0.0, size=(0.4, 0.2)),
                                 Obstacle("box", 1.8, 0.2, size=(0.2, 0.4)))))


def test_reset_label_reaches_observers_and_is_type_checked():
    starts = []

    class Watcher:
        def on_reset(self, start):
            starts.append(start)

        def on_step(self, result):
            pass

    world = World(WorldConfig(obstacles=()), recorder=Watcher())
    world.reset(SE2.trans(0.1, 0.0), label="T·Δ, robot frame")
    assert [s.label for s in starts] == ["", "T·Δ, robot frame"]
    with pytest.raises(TypeError, match="label must be a str"):
        world.reset(label=3)


def _in_lockstep(one: World, other: World, rng: np.random.Generator,
                 delta: Callable[[int], SE2], steps: int,
                 before: Callable[[], None] = lambda: None,
                 ) -> Iterator[tuple[int, Any, Any]]:
    """Command ``delta(k)`` in a random frame and target, step after step, in two worlds
    (``before`` runs before each step); yield each step's ``(k, one's result, other's)``,
    their poses checked equal bit for bit (a command whose path exceeds
    ``max_step_travel`` is refused by both, and left out)."""
    for k in range(steps):
        d = delta(k)
        frame, target = FRAMES[int(rng.integers(0, 3))], TARGETS[int(rng.integers(0, 2))]
        before()
        try:
            a = one.step(d, frame, target)
        except ValueError:  # (a world-frame turn far out can exceed max_step_travel)
            with pytest.raises(ValueError):
                other.step(d, frame, target)
            continue
        b = other.step(d, frame, target)
        assert np.array_equal(a.pose.params, b.pose.params), k
        yield k, a, b


def _skipping_and_simulating(cfg: WorldConfig, rng: np.random.Generator,
                             delta: Callable[[int], SE2], steps: int = 2500,
                             ) -> Iterator[tuple[int, Any, Any]]:
    """``_in_lockstep`` of a world that skips the steps it proves free and one that
    simulates every step."""
    yield from _in_lockstep(World(cfg), World(cfg.replace(skip_free_steps=False)), rng,
                            delta, steps)


@pytest.mark.parametrize("seed", range(4))
def test_skipping_near_walls_changes_nothing_bit_for_bit(seed: int) -> None:
    """Walls only, random footprints and arenas, random legal commands at and under the
    limits in every frame and target, a walk that keeps meeting the walls: the world that
    skips the steps it proves free (``_clear_of_walls`` near a wall) gives the very poses
    of the one that simulates every step, and skips no step the physics saw a contact in."""
    rng = np.random.default_rng(seed + 300)
    robot = RobotConfig(length=float(rng.uniform(0.05, 0.6)), width=float(rng.uniform(0.05, 0.6)))
    side = float(rng.uniform(1.0, 3.0))
    cfg = WorldConfig(obstacles=(), robot=robot, arena=(side, float(rng.uniform(1.0, 3.0))),
                      max_delta_translation=float(rng.uniform(0.02, 0.3)),
                      max_delta_rotation=float(rng.uniform(0.05, 0.8)))
    skipped_near_walls = 0

    def delta(k: int) -> SE2:
        return random_delta(rng, cfg) if k % 3 else SE2.from_xytheta(  # at the limits
            cfg.max_delta_translation * float(rng.choice([-1.0, 1.0])), 0.0,
            cfg.max_delta_rotation * float(rng.choice([-1.0, 1.0])))

    for k, a, b in _skipping_and_simulating(cfg, rng, delta):
        if a.substeps == 0:
            assert not b.contact, k
            w, h = cfg.arena
            T = b.pose
            skipped_near_walls += max(abs(T.x) - 0.5 * w, abs(T.y) - 0.5 * h) > -robot.radius - 0.1
    assert skipped_near_walls > 50  # the wall proof did take part


# -- the free disc: a step proven far from everything without a query -----------------------
def _random_obstacles(rng: np.random.Generator, n: int,
                      movable: bool = True) -> tuple[Obstacle, ...]:
    out = []
    for _ in range(n):
        x, y = (float(v) for v in rng.uniform(-1.6, 1.6, 2))
        if rng.integers(2):
            out.append(Obstacle("box", x, y, theta=float(rng.uniform(-PI, PI)),
                                size=tuple(float(s) for s in rng.uniform(0.05, 0.5, 2)),
                                movable=movable and bool(rng.integers(2))))
        else:
            out.append(Obstacle("circle", x, y, radius=float(rng.uniform(0.03, 0.3)),
                                movable=movable and bool(rng.integers(2))))
    return tuple(out)


@pytest.mark.parametrize("seed", range(3))
def test_clearance_certifies_nothing_within(seed: int) -> None:
    """Chipmunk's own distances, around random boxes, circles and walls: the clearance at a
    point answers ``nothing_within`` there exactly (for distances up to its bound), and a
    disc it certifies (less ``CLEARANCE_MARGIN``) holds nothing within reach of any point
    inside it: what ``World.step`` trusts instead of a query."""
    from se2sim.world.sim import CLEARANCE_MARGIN

    rng = np.random.default_rng(seed + 900)
    for _ in range(20):
        try:
            world = World(WorldConfig(obstacles=_random_obstacles(rng, int(rng.integers(0, 6)))),
                          start=SE2.from_xytheta(0.0, 0.0, 0.0))
        except ValueError:  # an obstacle over the start
            continue
        scene = world._scene
        for _ in range(200):
            centre = complex(*rng.uniform(-2.2, 2.2, 2))
            bound = float(rng.uniform(0.0, 1.5))
            clearance = scene.clearance(centre, bound)
            d = float(rng.uniform(0.0, bound))
            assert (clearance >= d) == scene.nothing_within(centre, d)
            for _ in range(5):  # points inside the disc, reaches that fit
                q = centre + complex(*rng.normal(0.0, 0.3, 2))
                reach = float(rng.uniform(0.0, 0.6))
                if abs(q - centre) + reach < clearance - CLEARANCE_MARGIN:
                    assert scene.nothing_within(q, reach)


@pytest.mark.parametrize(("seed", "movable"), [(0, True), (1, True), (2, False), (3, False)])
def test_the_free_disc_changes_nothing_bit_for_bit(seed: int, movable: bool) -> None:
    """A random walk among random fixed (and movable) obstacles, in every frame and target:
    a world that trusts its free disc and one made to query before every step give the same
    results bit for bit (poses, contacts, substeps, the obstacles')."""
    rng = np.random.default_rng(seed + 950)
    while True:
        try:
            cfg = WorldConfig(obstacles=_random_obstacles(rng, 3, movable))
            trusting, querying = World(cfg), World(cfg)
            break
        except ValueError:
            continue
    queries = {"trusting": 0}
    measure = trusting._scene.clearance

    def counted(point: complex, bound: float) -> float:
        queries["trusting"] += 1
        return measure(point, bound)

    trusting._scene.clearance = counted  # type: ignore[method-assign]
    steps = 0

    def no_disc() -> None:  # a query at every step
        querying._clearance = -math.inf

    for k, a, b in _in_lockstep(trusting, querying, rng, lambda _: random_delta(rng, cfg),
                                3000, no_disc):
        steps += 1
        assert (a.contact, a.substeps) == (b.contact, b.substeps), k
        assert np.array_equal(a.obstacle_poses.params, b.obstacle_poses.params), k
    assert steps > 2000
    assert queries["trusting"] < steps  # (the disc took part)


def test_the_free_disc_spares_a_random_agents_queries() -> None:
    """PoseReach's case: walls only, body-frame steps of up to 5 cm and 0.1 rad at random
    (a random agent's): the free disc proves most steps far without a query."""
    rng = np.random.default_rng(7)
    world = World(WorldConfig(obstacles=()))
    measure, queries = world._scene.clearance, []
    world._scene.clearance = lambda p, b: queries.append(p) or measure(p, b)  # type: ignore[method-assign]
    for _ in range(3000):
        xi = rng.uniform(-1.0, 1.0, 3) * (0.035, 0.035, 0.1)
        world.step(SE2.exp(xi), "body")
    assert len(queries) < 0.3 * 3000


@pytest.mark.parametrize("seed", [0, 6])
def test_skipping_next_to_a_fixed_box_and_circle_changes_nothing(seed: int) -> None:
    """The red team's case: a 2 m arena with a fixed box and a fixed circle, commands of up
    to 0.2 m and 0.5 rad in every frame. Runs with and without skipping parted on a contact
    step (by 3e-8 m at step 1041 for seed 0, at step 1780 for seed 6) when only the walls'
    proof, not a proof that nothing is near, started the robot's contacts afresh."""
    import random

    cfg = WorldConfig(arena=(2.0, 2.0), obstacles=(
        Obstacle("box", 0.5, 0.0, 0.3, size=(0.3, 0.3)), Obstacle("circle", -0.5, 0.4,
                                                                 radius=0.2)))
    rng = random.Random(seed)
    skip, sim = World(cfg), World(cfg.replace(skip_free_steps=False))
    skipped = 0
    for k in range(2000):
        d = SE2.from_xytheta(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2),
                             rng.uniform(-0.5, 0.5))
        frame = rng.choice(FRAMES)
        a, b = skip.step(d, frame), sim.step(d, frame)
        assert np.array_equal(a.pose.params, b.pose.params), k
        skipped += a.substeps == 0
    assert skipped > 100


@pytest.mark.parametrize("seed", range(4))
def test_skipping_among_random_fixed_obstacles_changes_nothing_bit_for_bit(seed: int) -> None:
    """Random fixed boxes and circles in random arenas, random legal commands in every frame
    and target: skipping the steps proven free gives the very results of simulating every
    step."""
    rng = np.random.default_rng(seed + 1200)
    while True:
        side = float(rng.uniform(1.5, 4.0))
        try:
            cfg = WorldConfig(arena=(side, float(rng.uniform(1.5, 4.0))),
                              obstacles=_random_obstacles(rng, int(rng.integers(1, 4)),
                                                          movable=False),
                              max_delta_translation=float(rng.uniform(0.05, 0.3)),
                              max_delta_rotation=float(rng.uniform(0.1, 0.8)))
            World(cfg)
            break
        except ValueError:  # an obstacle over the start, or outside the arena
            continue
    skipped = touched = 0
    for k, a, b in _skipping_and_simulating(cfg, rng, lambda _: random_delta(rng, cfg)):
        assert a.contact == b.contact and np.array_equal(a.contact_normal, b.contact_normal), k
        skipped += a.substeps == 0
        touched += a.contact
    assert skipped > 200 and touched > 50  # both paths were exercised
