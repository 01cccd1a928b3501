"""The pymunk world: a robot body driven along the exact path of each delta command.

How a control step works (``World.step``):

1. The command gives the exact target ``motion.target_pose(T, Δ, frame, target)`` and the
   exact path to it, ``motion.path_poses`` at fractions ``s = k/n`` (a world-frame rotation
   swings about the world origin along an arc, not a chord). ``n`` grows past
   ``config.substeps`` when a command is fast, so that no point of the robot moves more
   than ``config.max_substep_motion`` per substep (thinner than a wall: no tunnelling).
2. Each substep, the robot's ``velocity_func`` — called by pymunk *inside* ``Space.step``,
   before the contact solver — sets the chord velocity that reaches the next path pose in
   one substep. The solver then removes whatever a wall or obstacle forbids; velocities set
   outside the step would bypass it.
3. One idle substep (aiming at the final pose) lets the solver push out the last overlap.
4. No contact during the step: the pose is snapped to the analytic target, so free-space
   motion equals the group result bit for bit. Contact: the pose is read back from pymunk.

Time per control step is exactly ``config.dt``, split into ``n + 1`` equal substeps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import pymunk

from se2sim.camera import Observation
from se2sim.lie import SE2
from se2sim.motion import Frame, Target, path_poses, target_pose
from se2sim.world.config import Obstacle, WorldConfig

ROBOT_TYPE = 1
STATIC_TYPE = 2
MOVABLE_TYPE = 3
GRAVITY = 9.81  # [m/s²], only for the obstacles' Coulomb friction against the floor


class StepObserver(Protocol):
    """Something that watches a world, e.g. ``se2sim.record.Recorder``."""

    def on_reset(self, world: World) -> None: ...

    def on_step(self, world: World, result: StepResult) -> None: ...


@dataclass(frozen=True)
class StepResult:
    """What one control step did.

    ``pose``: ``T_world_robot`` after the step; ``commanded``: the exact target pose of the
    command; ``contact``: whether the robot touched anything during the step;
    ``contact_normal``: ``(2,)`` world-frame unit normal of the strongest contact, pointing
    from the robot into what it touched (zeros without contact); ``contact_impulse``: total
    contact impulse on the robot [N·s]; ``obstacle_poses``: ``(k,)`` poses of the movable
    obstacles; ``substeps``: physics substeps used (idle one included); ``step``: index of
    this step (1 for the first); ``time``: simulated time after it [s].
    """

    pose: SE2
    commanded: SE2
    contact: bool
    contact_normal: np.ndarray
    contact_impulse: float
    obstacle_poses: SE2
    substeps: int
    step: int
    time: float


class World:
    """A walled arena with obstacles and a robot carrying a camera, simulated by pymunk.

    ``world.space`` is the pymunk ``Space`` for those who want to reach in; everything the
    world reports (``pose``, ``camera_pose``, ``observe()``) is in world coordinates [m, rad].
    """

    def __init__(self, config: WorldConfig | None = None,
                 observer: StepObserver | None = None) -> None:
        self.config = config if config is not None else WorldConfig()
        self.mount = self.config.camera.mount()
        self.landmarks = np.array(self.config.landmarks, dtype=np.float64).reshape(-1, 2)
        self.observer = observer
        self.space = self._make_space()
        self._labels: dict[pymunk.Shape, str] = {}
        self._build_walls()
        self._movable: list[tuple[pymunk.Body, Obstacle]] = []
        self._build_obstacles()
        self._robot, self._robot_shape = self._build_robot()
        self._goal = (0.0, 0.0, 0.0)
        self._speed_cap = (math.inf, math.inf)
        self._contact = _ContactLog()
        self.space.on_collision(ROBOT_TYPE, None, post_solve=self._contact.on_post_solve)
        self._pose = SE2.identity()
        self.step_count = 0
        self.time = 0.0
        self.reset()

    # -- building -------------------------------------------------------------------------
    def _make_space(self) -> pymunk.Space:
        space = pymunk.Space()
        space.gravity = (0.0, 0.0)
        space.iterations = self.config.solver_iterations
        space.collision_slop = self.config.collision_slop
        # Push overlaps out fully within one substep (pymunk's game-tuned default fixes 10%
        # per 1/60 s), so that the idle substep ends each control step out of the wall.
        space.collision_bias = 0.0
        return space

    def _add_static(self, shape: pymunk.Shape, label: str, friction: float) -> None:
        shape.friction = friction
        shape.elasticity = 0.0
        shape.collision_type = STATIC_TYPE
        self._labels[shape] = label
        self.space.add(shape)

    def _build_walls(self) -> None:
        if not self.config.walls:
            return
        w, h = self.config.arena
        t = self.config.wall_thickness
        walls = {
            "north wall": (0.0, 0.5 * (h + t), w + 2 * t, t),
            "south wall": (0.0, -0.5 * (h + t), w + 2 * t, t),
            "east wall": (0.5 * (w + t), 0.0, t, h),
            "west wall": (-0.5 * (w + t), 0.0, t, h),
        }
        for label, (x, y, sx, sy) in walls.items():
            corners = _box_corners(SE2.from_xytheta(x, y, 0.0), sx, sy)
            self._add_static(pymunk.Poly(self.space.static_body, corners), label, 0.5)

    def _build_obstacles(self) -> None:
        for i, ob in enumerate(self.config.obstacles):
            label = f"obstacle {i} ({'movable ' if ob.movable else ''}{ob.shape})"
            pose = SE2.from_xytheta(ob.x, ob.y, ob.theta)
            if not ob.movable:
                if ob.shape == "box":
                    shape: pymunk.Shape = pymunk.Poly(self.space.static_body,
                                                      _box_corners(pose, *ob.size))
                else:
                    shape = pymunk.Circle(self.space.static_body, ob.radius, (ob.x, ob.y))
                self._add_static(shape, label, ob.friction)
                continue
            if ob.shape == "box":
                moment = pymunk.moment_for_box(ob.mass, ob.size)
            else:
                moment = pymunk.moment_for_circle(ob.mass, 0.0, ob.radius)
            body = pymunk.Body(ob.mass, moment)
            body.velocity_func = _floor_friction(ob.ground_friction)
            if ob.shape == "box":
                shape = pymunk.Poly.create_box(body, ob.size)
            else:
                shape = pymunk.Circle(body, ob.radius)
            shape.friction = ob.friction
            shape.elasticity = 0.0
            shape.collision_type = MOVABLE_TYPE
            self._labels[shape] = label
            self.space.add(body, shape)
            self._movable.append((body, ob))

    def _build_robot(self) -> tuple[pymunk.Body, pymunk.Shape]:
        rc = self.config.robot
        body = pymunk.Body(rc.mass, pymunk.moment_for_box(rc.mass, (rc.length, rc.width)))
        body.velocity_func = self._drive
        shape = pymunk.Poly.create_box(body, (rc.length, rc.width))
        shape.friction = rc.friction
        shape.elasticity = 0.0
        shape.collision_type = ROBOT_TYPE
        self.space.add(body, shape)
        return body, shape

    # -- state ----------------------------------------------------------------------------
    @property
    def pose(self) -> SE2:
        """``T_world_robot`` [m, rad]."""
        return self._pose

    @property
    def camera_pose(self) -> SE2:
        """``T_world_camera = T_world_robot @ T_robot_camera``."""
        return self.mount.camera_pose(self._pose)

    @property
    def T_robot_camera(self) -> SE2:
        return self.mount.T_robot_camera

    def observe(self) -> Observation:
        """The landmarks as seen from the camera now."""
        return self.mount.observe(self._pose, self.landmarks)

    def obstacle_poses(self) -> SE2:
        """Poses ``(k,)`` of the movable obstacles, in config order."""
        if not self._movable:
            return SE2.identity(shape=(0,))
        xyt = np.array([(b.position.x, b.position.y, b.angle) for b, _ in self._movable])
        return SE2.from_xytheta(xyt[:, 0], xyt[:, 1], xyt[:, 2])

    def reset(self, T_world_robot: SE2 | None = None) -> SE2:
        """Put the robot at ``T_world_robot`` (default: the origin), the movable obstacles at
        their configured poses, time at 0. ``ValueError`` if the robot would overlap
        something (the world is then left as it was)."""
        T = SE2.identity() if T_world_robot is None else T_world_robot
        if not isinstance(T, SE2) or T.shape != ():
            raise ValueError("T_world_robot must be a single SE2 pose")
        bodies = [self._robot] + [body for body, _ in self._movable]
        saved = [(b.position, b.angle, b.velocity, b.angular_velocity) for b in bodies]
        self._place(self._robot, T.x, T.y, T.theta)
        for body, ob in self._movable:
            self._place(body, ob.x, ob.y, ob.theta)
        overlap = self._deepest_overlap()
        if overlap is not None:
            for body, (p, a, v, w) in zip(bodies, saved, strict=True):
                self._place(body, p.x, p.y, a)
                body.velocity, body.angular_velocity = v, w
            label, depth = overlap
            raise ValueError(
                f"T_world_robot = {T} overlaps the {label} by {depth:.3g} m"
            )
        self._pose = T
        self.step_count = 0
        self.time = 0.0
        if self.observer is not None:
            self.observer.on_reset(self)
        return T

    def _place(self, body: pymunk.Body, x: float, y: float, angle: float) -> None:
        body.position = (x, y)
        body.angle = angle
        body.velocity = (0.0, 0.0)
        body.angular_velocity = 0.0
        self.space.reindex_shapes_for_body(body)

    def _deepest_overlap(self) -> tuple[str, float] | None:
        worst: tuple[str, float] | None = None
        centre = self._robot.position
        for info in self.space.shape_query(self._robot_shape):
            depth = -min((p.distance for p in info.contact_point_set.points), default=0.0)
            # pymunk reports depth 0 for a degenerate overlap (centres coincide): measure how
            # deep the robot origin lies inside the other shape as well.
            depth = max(depth, -info.shape.point_query(centre).distance)
            if depth > self.config.collision_slop and (worst is None or depth > worst[1]):
                worst = (self._labels.get(info.shape, "shape"), depth)
        return worst

    # -- stepping -------------------------------------------------------------------------
    def check_delta(self, delta: SE2) -> None:
        """``ValueError`` unless ``delta`` is one finite pose within the per-step limits."""
        if not isinstance(delta, SE2) or delta.shape != ():
            raise ValueError(f"delta must be a single SE2 pose, got {delta!r}")
        dist = math.hypot(delta.x, delta.y)
        if not (math.isfinite(dist) and math.isfinite(delta.theta)):
            raise ValueError(f"delta must be finite, got {delta}")
        if dist > self.config.max_delta_translation:
            raise ValueError(
                f"delta translation {dist:.4g} m exceeds max_delta_translation "
                f"{self.config.max_delta_translation:.4g} m"
            )
        if abs(delta.theta) > self.config.max_delta_rotation:
            raise ValueError(
                f"delta rotation {abs(delta.theta):.4g} rad exceeds max_delta_rotation "
                f"{self.config.max_delta_rotation:.4g} rad"
            )

    def step(self, delta: SE2, frame: Frame | str = Frame.BODY,
             target: Target | str = Target.ROBOT) -> StepResult:
        """Drive the robot (or its camera) by ``delta`` read in ``frame`` over one ``dt``."""
        self.check_delta(delta)
        frame = Frame.parse(frame)
        target = Target.parse(target)
        T_start = self._pose
        commanded = target_pose(T_start, delta, frame, target, self.T_robot_camera)
        goals = self._substep_goals(T_start, delta, frame, target, commanded)
        n = len(goals)
        h = self.config.dt / (n + 1)
        self._contact.clear()
        self._robot.activate()
        for k in range(n + 1):
            self._goal = goals[min(k, n - 1)]
            self.space.step(h)
        if self._contact.touched:
            pos = self._robot.position
            self._pose = SE2.from_xytheta(pos.x, pos.y, self._robot.angle)
        else:
            angle = self._robot.angle
            self._place(self._robot, commanded.x, commanded.y,
                        angle + _wrap(commanded.theta - angle))
            self._pose = commanded
        self.step_count += 1
        self.time = self.step_count * self.config.dt
        result = StepResult(
            pose=self._pose,
            commanded=commanded,
            contact=self._contact.touched,
            contact_normal=self._contact.normal.copy(),
            contact_impulse=self._contact.impulse,
            obstacle_poses=self.obstacle_poses(),
            substeps=n + 1,
            step=self.step_count,
            time=self.time,
        )
        if self.observer is not None:
            self.observer.on_step(self, result)
        return result

    def _substep_goals(self, T_start: SE2, delta: SE2, frame: Frame, target: Target,
                       commanded: SE2) -> list[tuple[float, float, float]]:
        """Path poses ``(x, y, unwrapped angle)`` for substeps 1..n; the last is the exact
        target. Also sets the drive's speed caps (twice the fastest chord)."""
        cfg = self.config
        n = cfg.substeps
        for _ in range(2):
            s = np.arange(1, n + 1, dtype=np.float64) / n
            xyt = path_poses(T_start, delta, s, frame, target, self.T_robot_camera).as_xytheta()
            xyt[-1] = (commanded.x, commanded.y, commanded.theta)
            start = np.array([[T_start.x, T_start.y, T_start.theta]])
            steps = np.diff(np.concatenate([start, xyt]), axis=0)
            steps[:, 2] = (steps[:, 2] + math.pi) % (2 * math.pi) - math.pi
            chord = np.hypot(steps[:, 0], steps[:, 1])
            motion = float(np.max(chord + np.abs(steps[:, 2]) * cfg.robot.radius))
            if motion <= cfg.max_substep_motion:
                break
            n = math.ceil(n * motion / cfg.max_substep_motion * 1.05)
        h = cfg.dt / (n + 1)
        self._speed_cap = (2.0 * float(np.max(chord)) / h + 1e-9,
                           2.0 * float(np.max(np.abs(steps[:, 2]))) / h + 1e-9)
        angles = self._robot.angle + np.cumsum(steps[:, 2])
        return list(zip(xyt[:, 0].tolist(), xyt[:, 1].tolist(), angles.tolist(), strict=True))

    def _drive(self, body: pymunk.Body, gravity: Any, damping: float, dt: float) -> None:
        """Velocity update of the robot: the chord velocity to the current goal, capped."""
        gx, gy, ga = self._goal
        pos = body.position
        vx, vy = (gx - pos.x) / dt, (gy - pos.y) / dt
        w = (ga - body.angle) / dt
        v_cap, w_cap = self._speed_cap
        speed = math.hypot(vx, vy)
        if speed > v_cap:
            vx, vy = vx * v_cap / speed, vy * v_cap / speed
        body.velocity = (vx, vy)
        body.angular_velocity = max(-w_cap, min(w_cap, w))


class _ContactLog:
    """Collects the robot's contacts over one control step (a pymunk post-solve callback)."""

    def __init__(self) -> None:
        self.clear()

    def clear(self) -> None:
        self.touched = False
        self.impulse = 0.0
        self.normal = np.zeros(2)
        self._strongest = -1.0

    def on_post_solve(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: Any) -> None:
        self.touched = True
        j = arbiter.total_impulse.length
        self.impulse += j
        if j > self._strongest:
            self._strongest = j
            n = arbiter.normal
            sign = 1.0 if arbiter.shapes[0].collision_type == ROBOT_TYPE else -1.0
            self.normal = np.array([sign * n.x, sign * n.y])


def _floor_friction(mu: float):  # type: ignore[no-untyped-def]
    """A velocity function braking a body by Coulomb friction μ·g against the floor."""

    def update(body: pymunk.Body, gravity: Any, damping: float, dt: float) -> None:
        pymunk.Body.update_velocity(body, gravity, damping, dt)
        dv = mu * GRAVITY * dt
        v = body.velocity
        speed = v.length
        body.velocity = v * (1.0 - dv / speed) if speed > dv else (0.0, 0.0)
        w = body.angular_velocity
        dw = dv / max(math.sqrt(body.moment / body.mass), 1e-6)
        body.angular_velocity = math.copysign(abs(w) - dw, w) if abs(w) > dw else 0.0

    return update


def _box_corners(pose: SE2, size_x: float, size_y: float) -> list[tuple[float, float]]:
    hx, hy = 0.5 * size_x, 0.5 * size_y
    corners = pose @ np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    return [tuple(c) for c in corners.tolist()]


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi
