"""The pymunk world: a robot body driven along the exact path of each delta command.

How a control step works (``World.step``):

1. The command gives the exact target ``motion.target_pose(T, Δ, frame, target)`` and the
   exact path to it, ``motion.path_poses`` at fractions ``s = k/n`` (a world-frame rotation
   swings about the world origin along an arc, not a chord). ``n`` grows past
   ``config.substeps`` when a command is fast, so that no point of the robot moves more
   than ``config.max_substep_motion`` per substep (thinner than a wall: no tunnelling).
   A world-frame rotation far from the origin is a long arc: it gets many substeps.
2. Each substep, the robot's ``velocity_func`` — called by pymunk *inside* ``Space.step``,
   before the contact solver — sets the chord velocity that reaches the next path pose in
   one substep. The solver then removes whatever a wall or obstacle forbids; velocities set
   outside the step would bypass it.
3. Two settle substeps aiming at the final pose let the solver push out the last overlap
   and integrate that push (pymunk moves bodies at the start of a step).
4. No contact during the step: the pose is snapped to the analytic target, so free-space
   motion equals the group result bit for bit. Contact: the pose is read back from pymunk.
5. A step that provably touches nothing — no shape within the reach of its path and every
   movable obstacle at rest — skips 1–3 (``config.skip_free_steps``): it would end on the
   analytic target anyway. ``StepResult.substeps`` is then 0. (pymunk's contact caches do
   not advance in a skipped step, so a later contact with a movable obstacle can resolve
   slightly differently than with skipping off; with fixed obstacles only it cannot.)

Time per control step is exactly ``config.dt``, split into ``n + 2`` equal substeps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import pymunk

from se2sim.camera import Observation
from se2sim.lie import SE2
from se2sim.motion import Command, Frame, Target, path_poses, target_pose
from se2sim.world.config import WorldConfig
from se2sim.world.scene import ROBOT_TYPE, STATIC_TYPE, Scene

SETTLE_SUBSTEPS = 2  # substeps aiming at the final pose that end every control step


@dataclass(frozen=True)
class EpisodeStart:
    """What a reset did: the world's ``config`` (static for the world's life), the robot's
    start ``pose`` ``T_world_robot`` and the movable obstacles' ``obstacle_poses`` ``(k,)``."""

    config: WorldConfig
    pose: SE2
    obstacle_poses: SE2


class StepObserver(Protocol):
    """Something that watches a world, e.g. ``se2sim.record.Recorder``: it is handed data
    (``EpisodeStart``, ``StepResult``), never the world itself."""

    def on_reset(self, start: EpisodeStart) -> None:
        """Called after every successful ``World.reset`` (the constructor's included)."""

    def on_step(self, result: StepResult) -> None:
        """Called after every ``World.step`` with its result."""


@dataclass(frozen=True)
class StepResult:
    """What one control step did.

    ``command``: the command that was stepped (delta, frame, target); ``pose``:
    ``T_world_robot`` after the step; ``commanded``: the exact target pose of the command;
    ``contact``: whether the robot touched anything during the step;
    ``contact_normal``: ``(2,)`` world-frame unit normal of the strongest contact, pointing
    from the robot into what it touched (zeros without contact); ``contact_impulse``: total
    contact impulse on the robot [N·s]; ``obstacle_poses``: ``(k,)`` poses of the movable
    obstacles; ``substeps``: physics substeps used (the two settle substeps included; 0 when
    the step provably touched nothing and skipped the physics); ``snap_error``: for a
    simulated step without contact, how far pymunk's own result was from the analytic
    target before the snap [m or rad, max over x, y, θ] (0 otherwise); ``step``: index of
    this step (1 for the first); ``time``: simulated time after it [s].
    """

    command: Command
    pose: SE2
    commanded: SE2
    contact: bool
    contact_normal: np.ndarray
    contact_impulse: float
    obstacle_poses: SE2
    substeps: int
    snap_error: float
    step: int
    time: float


class World:
    """A walled arena with obstacles and a robot carrying a camera, simulated by pymunk.

    ``world.space`` is the pymunk ``Space`` for those who want to reach in; everything the
    world reports (``pose``, ``camera_pose``, ``observe()``) is in world coordinates [m, rad].
    """

    def __init__(self, config: WorldConfig | None = None,
                 recorder: StepObserver | None = None, start: SE2 | None = None) -> None:
        """``start``: the first pose (default: the origin), as with ``reset(start)``."""
        if config is not None and not isinstance(config, WorldConfig):
            raise TypeError(f"config must be a WorldConfig, got {type(config).__name__}")
        self.config = config if config is not None else WorldConfig()
        self.mount = self.config.camera.mount()
        self.landmarks = np.array(self.config.landmarks, dtype=np.float64).reshape(-1, 2)
        self.recorder = recorder
        self._goal = (0.0, 0.0, 0.0)
        self._pressed: list[tuple[float, float]] = []  # fixed contact normals, last substep
        self._speed_cap = (math.inf, math.inf)
        self._contact = _ContactLog()
        self._scene = self._new_scene()
        self._scene.check_obstacles()
        self._pose = SE2.identity()
        self.step_count = 0
        self.time = 0.0
        self.reset(start)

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
        """The camera mount: camera pose in the robot frame."""
        return self.mount.T_robot_camera

    def observe(self) -> Observation:
        """The landmarks as seen from the camera now."""
        return self.mount.observe(self._pose, self.landmarks)

    def _new_scene(self) -> Scene:
        return Scene(self.config, self._drive, self._contact.on_post_solve)

    @property
    def space(self) -> pymunk.Space:
        """The pymunk space of the current episode (``reset`` builds a new one)."""
        return self._scene.space

    def obstacle_poses(self) -> SE2:
        """Poses ``(k,)`` of the movable obstacles, in config order."""
        return self._scene.obstacle_poses()

    def reset(self, T_world_robot: SE2 | None = None) -> SE2:
        """Start an episode: a fresh physics scene, the robot at ``T_world_robot`` (default:
        the origin), the movable obstacles at their configured poses, time at 0.
        ``ValueError`` if the robot would overlap something (the world is then left as it
        was)."""
        T = SE2.identity() if T_world_robot is None else T_world_robot
        if not isinstance(T, SE2) or T.shape != ():
            raise ValueError("T_world_robot must be a single SE2 pose")
        c, s, x, y = T.params.tolist()
        if not all(map(math.isfinite, (c, s, x, y))):
            raise ValueError(f"T_world_robot must be finite, got {T}")
        if abs(math.hypot(c, s) - 1.0) > 1e-9:
            raise ValueError("T_world_robot's rotation is not unit (use .normalized())")
        scene = self._new_scene()
        scene.place(scene.robot, T.x, T.y, T.theta)
        overlap = scene.deepest_overlap()
        if overlap is not None:
            label, depth = overlap
            raise ValueError(f"T_world_robot = {T} overlaps the {label} by {depth:.3g} m")
        w, h = self.config.arena
        if self.config.walls and (abs(T.x) > 0.5 * w or abs(T.y) > 0.5 * h):
            raise ValueError(f"T_world_robot = {T} is outside the {w:g} m × {h:g} m arena "
                             "(centred on the origin)")
        self._scene = scene
        self._pose = T
        self.step_count = 0
        self.time = 0.0
        if self.recorder is not None:
            self.recorder.on_reset(EpisodeStart(self.config, T, self.obstacle_poses()))
        return T

    # -- stepping -------------------------------------------------------------------------
    def check_delta(self, delta: SE2) -> None:
        """``ValueError`` unless ``delta`` is one finite rigid motion within the per-step
        limits."""
        if not isinstance(delta, SE2) or delta.shape != ():
            what = f"an SE2 of shape {delta.shape}" if isinstance(delta, SE2) else \
                type(delta).__name__
            raise ValueError(f"delta must be a single SE2 pose, got {what}")
        c, s, x, y = delta.params.tolist()
        if not all(map(math.isfinite, (c, s, x, y))):
            raise ValueError(f"delta must be finite, got {delta}")
        norm_error = abs(math.hypot(c, s) - 1.0)
        if norm_error > 1e-9:
            raise ValueError(f"delta's rotation is not unit: ||R| − 1| = {norm_error:.1e} > 1e-9"
                             " (use delta.normalized())")
        cfg = self.config
        dist = math.hypot(x, y)
        if dist > cfg.max_delta_translation:
            raise ValueError(f"delta translation {dist:.9g} m exceeds max_delta_translation "
                             f"{cfg.max_delta_translation:.9g} m")
        turn = abs(math.atan2(s, c))
        if turn > cfg.max_delta_rotation:
            raise ValueError(f"delta rotation {turn:.9g} rad exceeds max_delta_rotation "
                             f"{cfg.max_delta_rotation:.9g} rad")

    def step(self, delta: SE2, frame: Frame | str = Frame.BODY,
             target: Target | str = Target.ROBOT) -> StepResult:
        """Drive the robot (or its camera) by ``delta`` read in ``frame`` over one ``dt``."""
        self.check_delta(delta)
        frame = Frame.parse(frame)
        target = Target.parse(target)
        T_start = self._pose
        commanded = target_pose(T_start, delta, frame, target, self.T_robot_camera)
        xi = delta.log()
        reach = self._reach(T_start, xi, frame, target)
        self._contact.clear()
        self._stop_creeping_obstacles()
        robot = self._scene.robot
        angle0 = robot.angle  # unwrapped, as pymunk keeps it
        snap_error = 0.0
        if self.config.skip_free_steps and self._nothing_in_reach(T_start, reach):
            substeps = 0  # proven contact-free: the physics would end on `commanded` too
        else:
            substeps = self._simulate(T_start, delta, xi, frame, target, commanded, reach)
        if self._contact.touched:
            pos = robot.position
            self._pose = SE2.from_xytheta(pos.x, pos.y, robot.angle)
        else:
            pos, angle = robot.position, robot.angle
            # The snapped angle depends on the start angle only, so a skipped and a
            # simulated free step leave the robot body in the same state.
            snapped = angle0 + _wrap(commanded.theta - angle0)
            if substeps:
                snap_error = max(abs(pos.x - commanded.x), abs(pos.y - commanded.y),
                                 abs(angle - snapped))
            self._scene.place(robot, commanded.x, commanded.y, snapped)
            self._pose = commanded
        self.step_count += 1
        self.time = self.step_count * self.config.dt
        result = StepResult(
            command=Command._trusted(delta, frame, target),
            pose=self._pose,
            commanded=commanded,
            contact=self._contact.touched,
            contact_normal=self._contact.normal.copy(),
            contact_impulse=self._contact.impulse,
            obstacle_poses=self.obstacle_poses(),
            substeps=substeps,
            snap_error=snap_error,
            step=self.step_count,
            time=self.time,
        )
        if self.recorder is not None:
            self.recorder.on_step(result)
        return result

    def _reach(self, T_start: SE2, xi: np.ndarray, frame: Frame, target: Target) -> float:
        """An upper bound [m] of how far any point of the robot moves along the command's
        path ``Exp(sξ)``, s in [0, 1]: ``|v| + |ω| (r_robot + r_pivot)``, where ``r_pivot``
        is how far the robot origin is from the centre the motion turns about (the world
        origin for world-frame commands, the camera for camera targets)."""
        vx, vy, w = xi.tolist()
        pivot = math.hypot(T_start.x, T_start.y) if frame == Frame.WORLD else 0.0
        if target == Target.CAMERA:
            pivot += math.hypot(self.T_robot_camera.x, self.T_robot_camera.y)
        return math.hypot(vx, vy) + abs(w) * (self.config.robot.radius + pivot)

    def _nothing_in_reach(self, T_start: SE2, reach: float) -> bool:
        """Whether the step cannot touch anything: no shape within ``reach`` (+ the footprint
        and a margin) of the robot, and every movable obstacle at rest."""
        scene = self._scene
        for body, _ in scene.movable:
            if body.velocity.x or body.velocity.y or body.angular_velocity:
                return False
        d = reach + self.config.robot.radius + self.config.max_substep_motion
        box = pymunk.BB(T_start.x - d, T_start.y - d, T_start.x + d, T_start.y + d)
        return all(hit is scene.robot_shape
                   for hit in scene.space.bb_query(box, pymunk.ShapeFilter()))

    def _stop_creeping_obstacles(self) -> None:
        """Movable obstacles slower than 1e-9 m/s and rad/s are set at rest: floor friction
        holds them (it leaves rounding-level velocities that would never reach zero)."""
        for body, _ in self._scene.movable:
            v, w = body.velocity, body.angular_velocity
            if (v.x or v.y or w) and v.length <= 1e-9 and abs(w) <= 1e-9:
                body.velocity = (0.0, 0.0)
                body.angular_velocity = 0.0

    def _simulate(self, T_start: SE2, delta: SE2, xi: np.ndarray, frame: Frame,
                  target: Target, commanded: SE2, reach: float) -> int:
        """Drive the robot through pymunk along the command's path; the substeps used."""
        cfg = self.config
        n = max(cfg.substeps, math.ceil(reach / cfg.max_substep_motion))
        s = np.arange(1, n + 1, dtype=np.float64) / n
        xyt = path_poses(T_start, delta, s, frame, target, self.T_robot_camera).as_xytheta()
        xyt[-1] = (commanded.x, commanded.y, commanded.theta)
        w = float(xi[2])
        h = cfg.dt / (n + SETTLE_SUBSTEPS)
        robot = self._scene.robot
        angles = robot.angle + w * s  # θ(s) = θ0 + sω exactly, unwrapped
        goals = list(zip(xyt[:, 0].tolist(), xyt[:, 1].tolist(), angles.tolist(), strict=True))
        # Speed caps: twice the fastest chord (reach / n bounds every point's motion per
        # substep); turning at least fast enough to take back a spin a contact gave.
        turn = max(2.0 * abs(w) / n, cfg.max_substep_motion / cfg.robot.radius)
        self._speed_cap = (2.0 * reach / n / h, turn / h)
        robot.activate()
        space = self._scene.space
        contact = self._contact
        for goal in goals + [goals[-1]] * SETTLE_SUBSTEPS:
            # Settle: two more substeps aiming at the final pose. pymunk moves bodies at the
            # *start* of a step with the velocities the previous step solved, so the first
            # one sees the overlap the last chord made and the second one integrates the
            # push-out.
            self._goal = goal
            self._pressed = contact.fixed_normals
            contact.fixed_normals = []
            space.step(h)
        return n + SETTLE_SUBSTEPS

    def _drive(self, body: pymunk.Body, gravity: Any, damping: float, dt: float) -> None:
        """Velocity update of the robot: the chord velocity to the current goal, capped."""
        gx, gy, ga = self._goal
        v_cap, w_cap = self._speed_cap
        w = (ga - body.angle) / dt
        body.angular_velocity = max(-w_cap, min(w_cap, w))
        pos = body.position
        vx, vy = (gx - pos.x) / dt, (gy - pos.y) / dt
        for nx, ny in self._pressed:
            # Don't drive into a wall or fixed obstacle it touched last substep: the solver
            # would stop it anyway, but a hard push into a two-point contact makes its
            # sequential impulses spin the robot. Pushing movable obstacles is unaffected.
            into = vx * nx + vy * ny
            if into > 0.0:
                vx, vy = vx - into * nx, vy - into * ny
        speed = math.hypot(vx, vy)
        if speed > v_cap:
            vx, vy = vx * v_cap / speed, vy * v_cap / speed
        body.velocity = (vx, vy)


class _ContactLog:
    """Collects the robot's contacts (a pymunk post-solve callback): over one control step
    for the result, and per substep the normals of fixed things the robot presses on."""

    def __init__(self) -> None:
        self.clear()

    def clear(self) -> None:
        self.touched = False
        self.impulse = 0.0
        self.normal = np.zeros(2)
        self._strongest = -1.0
        self.fixed_normals: list[tuple[float, float]] = []

    def on_post_solve(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: Any) -> None:
        self.touched = True
        j = arbiter.total_impulse.length
        self.impulse += j
        first, second = arbiter.shapes  # (each access builds new wrappers: read once)
        robot_first = first.collision_type == ROBOT_TYPE
        other = second if robot_first else first
        n = arbiter.normal
        sign = 1.0 if robot_first else -1.0
        if other.collision_type == STATIC_TYPE:
            self.fixed_normals.append((sign * n.x, sign * n.y))
        if j > self._strongest:
            self._strongest = j
            self.normal = np.array([sign * n.x, sign * n.y])


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi
