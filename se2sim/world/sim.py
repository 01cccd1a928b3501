"""The pymunk world: a robot body driven along the exact path of each delta command.

How a control step works (``World.step``):

1. The command is checked once (a single finite rigid motion within the per-step limits)
   and gives the exact target ``motion.target_pose(T, Δ, frame, target)``. Its path is a
   screw motion; ``drive.path_travel`` is the farthest any point of the robot travels along
   it (the arc of a world-frame turn, not the chord), refused above
   ``config.max_step_travel``. The path is cut into ``n`` substeps so that no point moves
   more than ``config.max_substep_motion`` per substep (thinner than a wall): ``n`` is
   bounded by ``max_step_travel / max_substep_motion``.
2. ``drive.Drive`` runs the path: a kinematic control body follows it exactly and two
   capped joints pull the robot after it, solved by pymunk together with the contacts, in
   C (no Python inside ``Space.step``). Three settle substeps land it on the end pose (or
   against what stops it) and push it out of overlaps. Every simulated step starts and
   ends with the robot at rest, so no velocity carries over.
3. No contact during the step: the pose is snapped to the analytic target, so free-space
   motion equals the group result bit for bit. Contact: the pose is read back from pymunk.
4. A step that provably touches nothing — every movable obstacle at rest, and no shape
   within the reach of its path, or near a wall no other shape within that reach and the
   robot's box swept along the path clear of the walls (``World._clear_of_walls``) — skips
   2 (``config.skip_free_steps``): it would end on the analytic target anyway.
   ``StepResult.substeps`` is then 0; pymunk's robot is placed when next needed.
   (pymunk's own state — the last substep length, the obstacles' floor friction — does
   not advance in a skipped step, so a later contact with a movable obstacle can resolve
   slightly differently than with skipping off; with fixed obstacles only it cannot.)

The pose stays on the group: a rotation that drifted more than ``UNIT_DRIFT`` from unit
(commands are accepted up to 1e-9 off) is projected back, so every recorded pose loads.
An exception inside a pymunk callback (which cffi would print and swallow) is re-raised
once ``Space.step`` has returned; it, or a Ctrl-C during the physics, abandons the step,
and the world refuses to step again until ``reset``.

Time per control step is exactly ``config.dt``, split into ``n + 3`` equal substeps.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import Any, NamedTuple, Protocol, cast

import numpy as np
import pymunk
from pymunk._chipmunk_cffi import ffi, lib  # the arbiter read: raw Chipmunk calls

from se2sim.camera import Observation
from se2sim.lie import SE2
from se2sim.lie.se2 import single_pose
from se2sim.motion import Command, Frame, Target, target_pose
from se2sim.world.config import WorldConfig
from se2sim.world.drive import path_travel
from se2sim.world.scene import RawBegin, Scene

__all__ = [
    "CONTACT_MODEL",
    "SETTLE_SUBSTEPS",
    "SQUEEZE_ITERATIONS",
    "UNIT_DRIFT",
    "EpisodeStart",
    "StepObserver",
    "StepResult",
    "World",
]

SETTLE_SUBSTEPS = 3  # substeps ending each step: land the robot, push out its overlaps
SQUEEZE_ITERATIONS = 40  # the fewest solver iterations of a step that may push an obstacle
_AT_LIMIT = 1.0 + 4 * sys.float_info.epsilon  # a limit, give or take a few roundings
UNIT_DRIFT = 1e-12  # a pose whose |rotation| is farther from 1 is projected back
# The free disc (World._clear_within): measured out this far beyond a step's reach [m],
# and trusted to this much less than measured [m] (a 1-Lipschitz distance, computed by
# Chipmunk within a few ulp of metres).
CLEARANCE_LOOKAHEAD = 0.5
CLEARANCE_MARGIN = 1e-9
_new_tuple = tuple.__new__  # a NamedTuple of trusted fields, without its __new__'s frame
#: How this world resolves contacts, stored in every recording (``se2sim.schema``): bump it
#: with any change to the drive, the scene or the solver settings that moves a contact
#: step's result, so that ``replay.check`` of an older recording expects the difference.
#: 2: se2sim 0.2 (a Python velocity function); 3: se2sim 0.3.0 (the capped-joint drive);
#: 4: se2sim 0.3.1 (contacts kept over a calm step, so pymunk may solve them in another order);
#: 5: se2sim 0.3.2 (steps near a wall proven free by the walls' bound skip the physics, and
#: the next simulated step starts the robot's contacts afresh); 6: se2sim 0.3.3 (so it does
#: after any step proven free, not only by the walls' bound).
CONTACT_MODEL = 6


@dataclass(frozen=True)
class EpisodeStart:
    """What a reset did: the world's ``config`` (static for the world's life), the robot's
    start ``pose`` ``T_world_robot``, the movable obstacles' ``obstacle_poses`` ``(k,)`` and
    the episode's ``label`` for people (e.g. ``"T·Δ, robot frame"``; ``""``: none)."""

    config: WorldConfig
    pose: SE2
    obstacle_poses: SE2
    label: str = ""


class StepObserver(Protocol):
    """Something that watches a world, e.g. ``se2sim.record.Recorder``: it is handed data
    (``EpisodeStart``, ``StepResult``), never the world itself."""

    def on_reset(self, start: EpisodeStart) -> None:
        """Called after every successful ``World.reset`` (the constructor's included)."""

    def on_step(self, result: StepResult) -> None:
        """Called after every ``World.step`` with its result."""


class StepResult(NamedTuple):
    """What one control step did (an immutable record: read it by field name).

    ``command``: the command that was stepped (delta, frame, target); ``pose``:
    ``T_world_robot`` after the step; ``commanded``: the exact target pose of the command;
    ``contact``: whether the robot touched anything during the step;
    ``contact_normal``: ``(2,)`` world-frame unit normal of the strongest contact, pointing
    from the robot into what it touched (the strongest held as the drive stops, else
    the last one that began; zeros without contact); ``contact_impulse``: contact impulse
    on the robot in the step's last substep with the drive on [N·s] (0 when the contact
    ended before);
    ``obstacle_poses``: ``(k,)`` poses of the movable obstacles; ``substeps``: physics
    substeps used (the three settle substeps included; 0 when the step provably touched
    nothing and skipped the physics); ``snap_error``: for a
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
        self._radius = self.config.robot.radius
        self._half_box = (0.5 * self.config.robot.length, 0.5 * self.config.robot.width)
        w, h = self.config.arena
        # the walls' inner faces at x = ±w/2, y = ±h/2, less the proofs' margin [m]
        self._wall_bounds = ((0.5 * w - self.config.max_substep_motion,
                              0.5 * h - self.config.max_substep_motion)
                             if self.config.walls else None)
        # The most substeps a step needs: max_step_travel bounds every point's path.
        self._max_substeps = max(self.config.substeps, math.ceil(
            self.config.max_step_travel / self.config.max_substep_motion))
        self._contact = _ContactLog()
        with _RaiseSwallowedErrors():  # pymunk's queries run Python callbacks
            self._scene = self._new_scene()
            self._scene.check_obstacles()
        # The last episode's scene, renewed by the next reset (cheaper than a new one); it
        # stands by so that a failed reset leaves the current scene untouched.
        self._spare: Scene | None = None
        self._pose = SE2.identity()
        self._angle = 0.0  # pymunk's unwrapped robot angle [rad]
        self._robot_placed = True  # whether pymunk's robot is at the pose (skips defer it)
        self._obstacles_at_rest: bool | None = True  # None: not known, read pymunk
        # A disc free of every shape but the robot's: its centre and its radius less
        # CLEARANCE_MARGIN [m] (radius −inf: none known). Fixed shapes never move, so it
        # holds until a reset, a step in a scene with movable obstacles, or a hand in the
        # space; a step from inside it by less than its radius less the step's reach
        # needs no query to be proven far from everything.
        self._clear_at = 0j
        self._clearance = -math.inf
        # The last simulated step was calm (or none ran in this scene): the robot touched
        # nothing and no obstacle moved, so pymunk caches no contact of the robot's, only
        # those of obstacles at rest, whose impulses balance their floor friction's; pymunk
        # warm-starts both by the same substep ratio, so they stay balanced, and the next
        # step need not forget them (see Drive.run).
        self._calm = True
        self._obstacle_poses = self._scene.obstacle_poses()
        self._broken: str | None = None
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
        return Scene(self.config, RawBegin(_begin, ffi.new_handle(self._contact)))

    @property
    def space(self) -> pymunk.Space:
        """The pymunk space of the current episode (``reset`` builds a new one). Reading it
        changes nothing; whoever reaches in may change it: the world then re-reads the
        obstacles' motion, and puts the robot back where its pose says at the next step. ``step``
        calls Chipmunk's own step function, so pymunk's post-step callbacks and deferred
        adds and removes run only when you call ``space.step`` yourself."""
        if not self._robot_placed:  # where the world says, without touching pymunk's index:
            # a read must not change the physics, so the next step reindexes it as it
            # would have (a recording made meanwhile still replays bit for bit)
            t = cast(complex, self._pose._trans)
            self._scene.place_robot(t.real, t.imag, self._angle, reindex=False)
        self._obstacles_at_rest = None
        self._clearance = -math.inf
        self._scene.reusable = False  # a reset builds a new one
        return self._scene.space

    def obstacle_poses(self) -> SE2:
        """Poses ``(k,)`` of the movable obstacles, in config order."""
        return self._obstacle_poses

    def reset(self, T_world_robot: SE2 | None = None, *, label: str = "") -> SE2:
        """Start an episode: a fresh physics scene (the last one renewed: ``Scene.renew``),
        the robot at ``T_world_robot`` (default: the origin), the movable obstacles at
        their configured poses, time at 0. ``label`` names the episode for its observers
        (a recording shows it). ``ValueError`` if the robot would overlap something or lie
        outside the arena (the world is then left as it was)."""
        if not isinstance(label, str):
            raise TypeError(f"label must be a str, got {type(label).__name__}")
        T = SE2.identity() if T_world_robot is None else T_world_robot
        single_pose("T_world_robot", T)
        T = _on_group(T)
        t: complex = T._trans  # type: ignore[assignment]  # (a single pose's part)
        theta = cast(float, T.theta)  # pymunk's robot angle, unwrapped from here on
        scene, self._spare = self._spare, None
        with _RaiseSwallowedErrors():  # pymunk's queries run Python callbacks
            if scene is None:
                scene = self._new_scene()
            else:
                scene.renew()
            scene.place_robot(t.real, t.imag, theta)
            # (the robot lies within its radius of its origin: with nothing that near it
            # overlaps nothing, and pymunk's shape query is not needed)
            overlap = None if scene.nothing_within(t, self._radius) else \
                scene.deepest_overlap()
        if overlap is not None:
            self._spare = scene  # (renewed again next time)
            label, depth = overlap
            raise ValueError(f"T_world_robot = {T} overlaps the {label} by {depth:.3g} m")
        w, h = self.config.arena
        if self.config.walls and (abs(t.real) > 0.5 * w or abs(t.imag) > 0.5 * h):
            self._spare = scene
            raise ValueError(f"T_world_robot = {T} is outside the {w:g} m × {h:g} m arena "
                             "(centred on the origin)")
        old, was_broken = self._scene, self._broken is not None
        try:  # from here on the world changes: a reset cut short leaves it broken
            self._broken = "a reset was interrupted"
            self._scene = scene
            if old is not scene and old.reusable and not was_broken:
                self._spare = old
            self._pose = T
            self._angle = theta
            self._robot_placed = True
            self._obstacles_at_rest = True
            self._clearance = -math.inf
            self._calm = True
            self._obstacle_poses = scene.obstacle_poses()
            self.step_count = 0
            self.time = 0.0
            if self.recorder is not None:
                self.recorder.on_reset(EpisodeStart(self.config, T, self._obstacle_poses,
                                                  label))
            self._broken = None
        except BaseException as err:
            self._broken = f"{type(err).__name__} during a reset"
            raise
        return T

    # -- stepping -------------------------------------------------------------------------
    def check_delta(self, delta: SE2) -> None:
        """``TypeError`` unless ``delta`` is an ``SE2``; ``ValueError`` unless it is one
        finite rigid motion within the per-step limits of translation and rotation (the
        path's travel depends on the pose too: it is checked by ``step``)."""
        self._checked_turn(delta)

    def _checked_turn(self, delta: SE2) -> float:
        """``check_delta``, returning the delta's angle [rad] in (−π, π]."""
        r, t = single_pose("delta", delta)
        cfg = self.config
        dist = abs(t)
        # a delta built at a limit, (L cos a, L sin a), may land a rounding over it
        if dist > cfg.max_delta_translation * _AT_LIMIT:
            raise ValueError(f"delta translation {dist!r} m exceeds max_delta_translation "
                             f"{cfg.max_delta_translation!r} m")
        turn = math.atan2(r.imag, r.real)
        if abs(turn) > cfg.max_delta_rotation * _AT_LIMIT:
            raise ValueError(f"delta rotation {abs(turn)!r} rad exceeds max_delta_rotation "
                             f"{cfg.max_delta_rotation!r} rad")
        return turn

    def step(self, delta: SE2, frame: Frame | str = Frame.BODY,
             target: Target | str = Target.ROBOT) -> StepResult:
        """Drive the robot (or its camera) by ``delta`` read in ``frame`` over one ``dt``.

        ``TypeError`` (and nothing changes) for a delta that is not an ``SE2`` (worded as
        ``SE2.apply`` words it: ``se2sim.lie.se2.single_pose``); ``ValueError`` for one that
        is not a single finite rigid motion, exceeds ``max_delta_translation`` /
        ``max_delta_rotation``, or whose path would move a point of the robot farther than
        ``max_step_travel``."""
        if self._broken is not None:
            raise RuntimeError(f"the world's last step was abandoned ({self._broken}); "
                               "call reset() to start a new episode")
        frame = frame if type(frame) is Frame else Frame.parse(frame, "frame")
        target = target if type(target) is Target else Target.parse(target, "target")
        turn = self._checked_turn(delta)  # the robot's heading turns by the delta's angle
        cfg = self.config
        T_start = self._pose
        if target is Target.ROBOT and frame is not Frame.ALIGNED:  # (the common cases, direct)
            commanded = T_start @ delta if frame is Frame.BODY else delta @ T_start
        else:
            commanded = target_pose(T_start, delta, frame, target, self.T_robot_camera)
        commanded = _on_group(commanded)
        # a single pose's parts are Python complex numbers
        start: complex = T_start._trans  # type: ignore[assignment]
        end: complex = commanded._trans  # type: ignore[assignment]
        displacement = end - start
        travel = path_travel(displacement, turn, self._radius)
        if travel > cfg.max_step_travel:
            raise ValueError(
                f"delta's path moves a point of the robot {travel:.6g} m (along the arc, in "
                f"frame {frame.value!r} from x={T_start.x:.6g}, y={T_start.y:.6g}), more "
                f"than max_step_travel {cfg.max_step_travel:.6g} m")
        if self._obstacles_at_rest is None:
            self._obstacles_at_rest = self._scene.stop_creeping_obstacles()
        angle0 = self._angle
        number = self.step_count + 1
        try:  # from here on the world changes: a step cut short leaves it broken
            # Provably free: nothing within reach, or only the walls and they are clear.
            # A skipped step leaves pymunk's caches of the robot's pairs (its leaf in the
            # broad phase, against the walls and the fixed obstacles) as the last simulated
            # step left them, where a simulated one refreshes them, and their order is the
            # solver's order. So after any step proven free the next simulated step starts
            # the robot's contacts afresh, skipping or not: runs with and without skipping
            # stay bit-identical with fixed shapes only.
            reach = travel + self._radius + cfg.max_substep_motion
            far = self._obstacles_at_rest and (
                abs(start - self._clear_at) + reach < self._clearance
                or self._clear_within(start, reach))
            by_walls = not far and self._obstacles_at_rest and self._clear_of_walls(
                start, end, turn, T_start._rot, commanded._rot, reach)
            if cfg.skip_free_steps and (far or by_walls):
                # Proven contact-free: the physics would end on `commanded` too. The
                # snapped angle depends on the start angle only, so a skipped and a
                # simulated free step leave the robot body in the same state (placed when
                # next needed).
                r: complex = commanded._rot  # type: ignore[assignment]
                self._angle = angle0 + _wrap(math.atan2(r.imag, r.real) - angle0)
                self._robot_placed = False
                self._calm = self._calm and not (by_walls or far)
                self._pose = commanded
                self.step_count += 1
                self.time = self.step_count * cfg.dt
                # (the tuples built directly: a skipped step is the env's hot path)
                result = _new_tuple(StepResult, (
                    _new_tuple(Command, (delta, frame, target)), commanded, commanded, False,
                    _NO_NORMAL, 0.0, self._obstacle_poses, 0, 0.0, self.step_count,
                    self.time))
            else:
                substeps = self._simulate(start, displacement, turn, travel)
                self._calm = self._calm and not (by_walls or far)
                snap_error = self._land(commanded, end, angle0)
                self.step_count += 1
                self.time = self.step_count * cfg.dt
                contact = self._contact
                result = StepResult(Command._trusted(delta, frame, target), self._pose,
                                    commanded, contact.touched, contact.normal_array(),
                                    contact.impulse, self._obstacle_poses, substeps,
                                    snap_error, self.step_count, self.time)
            if self.recorder is not None:  # (a step its observer missed is no step)
                self.recorder.on_step(result)
        except BaseException as err:  # Ctrl-C, or an error raised inside a pymunk callback
            self._broken = f"{type(err).__name__} during step {number}"
            raise
        return result

    def _clear_within(self, start: complex, reach: float) -> bool:
        """``Scene.nothing_within(start, reach)``, keeping the clearance it measured (out
        to ``reach + CLEARANCE_LOOKAHEAD``) as the world's free disc."""
        clearance = self._scene.clearance(start, reach + CLEARANCE_LOOKAHEAD)
        self._clear_at, self._clearance = start, clearance - CLEARANCE_MARGIN
        return clearance >= reach

    def _clear_of_walls(self, start: complex, end: complex, turn: float, rot_start: Any,
                        rot_end: Any, reach: float) -> bool:
        """Whether a step whose reach (``travel + radius + margin`` [m] from ``start``)
        meets a wall provably touches nothing: no other shape within ``reach``, and the
        robot's box stays more than ``max_substep_motion`` inside the walls' faces all along
        its path from ``start`` to ``end`` (the origin, [m]) turning by ``turn`` [rad]
        (|turn| ≤ π) from heading ``rot_start`` to ``rot_end`` (unit complex).

        The bound, per axis: the origin's arc strays from its chord by at most the sagitta
        ``|chord|/2 · tan(|turn|/4)``, so ``|x|`` stays below ``max(|x0|, |x1|)`` plus that;
        the box reaches ``f(θ) = hx |cos θ| + hy |sin θ|`` beyond its origin, the largest of
        its corners' ``r cos(θ + φ_k)``, each of which rises above its larger end value by
        at most ``r (1 − cos(|turn|/2))`` over the turn (``r`` the half-diagonal)."""
        bounds = self._wall_bounds
        if bounds is None or not self._scene.nothing_but_walls_within(start, reach):
            return False
        hx, hy = self._half_box
        quarter = 0.25 * abs(turn)
        sagitta = 0.5 * abs(end - start) * math.tan(quarter)
        bend = 2.0 * self._radius * math.sin(quarter) ** 2  # r (1 − cos(|turn|/2))
        c0, s0 = abs(rot_start.real), abs(rot_start.imag)
        c1, s1 = abs(rot_end.real), abs(rot_end.imag)
        reach_x = max(hx * c0 + hy * s0, hx * c1 + hy * s1)
        reach_y = max(hx * s0 + hy * c0, hx * s1 + hy * c1)
        slack = sagitta + bend
        return (max(abs(start.real), abs(end.real)) + reach_x + slack < bounds[0]
                and max(abs(start.imag), abs(end.imag)) + reach_y + slack < bounds[1])

    def _land(self, commanded: SE2, end: complex, angle0: float) -> float:
        """After a simulated step: the pose read back from pymunk if anything was touched,
        else snapped to ``commanded``; the snap's size [m or rad] (0 after contact)."""
        scene = self._scene
        x, y, angle = scene.robot_state()
        if self._contact.touched:
            self._pose = SE2.from_xytheta(x, y, angle)
            self._angle = angle
            return 0.0
        r = cast(complex, commanded._rot)
        snapped = angle0 + _wrap(math.atan2(r.imag, r.real) - angle0)
        snap_error = max(abs(x - end.real), abs(y - end.imag), abs(_wrap(angle - snapped)))
        if not snap_error <= self.config.collision_slop:
            # pymunk did not get there though nothing stopped it: trust where it is (a
            # snap could jump a wall) rather than the group math
            self._pose = SE2.from_xytheta(x, y, angle)
            self._angle = angle
            return snap_error
        scene.place_robot(end.real, end.imag, snapped)
        self._pose = commanded
        self._angle = snapped
        return snap_error

    def _place_robot(self) -> None:
        """Put pymunk's robot where the world's pose is, if skipped steps moved it."""
        if not self._robot_placed:
            t = cast(complex, self._pose._trans)
            self._scene.place_robot(t.real, t.imag, self._angle)
            self._robot_placed = True

    def _simulate(self, start: complex, displacement: complex, turn: float,
                  travel: float) -> int:
        """Drive the robot from ``start`` (its position) through pymunk along the command's
        path; the substeps used."""
        cfg = self.config
        scene = self._scene
        self._place_robot()
        n = max(cfg.substeps, math.ceil(travel / cfg.max_substep_motion))
        at_rest = self._obstacles_at_rest
        if not at_rest:  # a sliding obstacle moves no more per substep
            n = max(n, math.ceil(scene.obstacle_speed() * cfg.dt / cfg.max_substep_motion))
        n = min(n, self._max_substeps)
        h = cfg.dt / (n + SETTLE_SUBSTEPS)
        # A light obstacle squeezed between the robot (or another obstacle) and a wall is
        # where sequential impulses converge slowest: twice the iterations, and at least
        # SQUEEZE_ITERATIONS, when the robot may touch one or one is moving.
        squeeze = bool(scene.movable) and (not at_rest or scene.movable_within(
            start, travel + self._radius + cfg.max_substep_motion))
        scene.set_iterations(max(2 * cfg.solver_iterations, SQUEEZE_ITERATIONS) if squeeze
                             else cfg.solver_iterations)
        contact = self._contact
        contact.clear(scene.robot)
        with _RaiseSwallowedErrors():
            scene.drive.run(start.real, start.imag, self._angle, displacement, turn, n,
                            SETTLE_SUBSTEPS, h, cfg.collision_slop, contact.read_held,
                            squeeze, forget=not self._calm)
        if scene.movable:
            self._clearance = -math.inf  # (the obstacles may have moved)
            # nothing moves faster than the fastest legal command drives the robot
            self._obstacles_at_rest = scene.settle_obstacles(cfg.max_step_travel / cfg.dt)
            self._obstacle_poses = scene.obstacle_poses()
        self._calm = bool(at_rest and self._obstacles_at_rest) and not contact.touched
        return n + SETTLE_SUBSTEPS


class _ContactLog:
    """The robot's contacts over one control step, read without pymunk's Python in the
    substeps: a raw Chipmunk ``begin`` callback (``_begin``) marks each contact as it
    begins (the drive starts every step's contacts afresh, so one held over from the last
    step begins again); the contacts held in the last substep with the drive on are read
    once, for the strongest normal and the impulse the robot was pushing with.

    Both see the robot first in each arbiter (Chipmunk hands a wildcard handler for the
    robot's collision type, and ``cpBodyEachArbiter`` of the robot, arbiters so ordered):
    the normal points from the robot into what it touches."""

    def __init__(self) -> None:
        self._robot: pymunk.Body | None = None
        self.clear()

    def clear(self, robot: pymunk.Body | None = None) -> None:
        """Nothing touched yet; ``robot``: the body whose contacts ``read_held`` reads."""
        self.touched = False
        self.impulse = 0.0
        self.normal = (0.0, 0.0)
        self._robot = robot

    def normal_array(self) -> np.ndarray:
        if self.normal == (0.0, 0.0):
            return _NO_NORMAL
        return np.array(self.normal)

    def read_held(self) -> None:
        """Read the contacts the robot holds now (there are none unless one began): the
        sum of their impulses' lengths, and the normal of the strongest. Chipmunk walks
        the robot's arbiters into ``_visit_held`` with raw pointers (pymunk's
        ``each_arbiter`` builds an ``Arbiter`` and two ``Vec2d`` per contact: ~8 µs of a
        ~55 µs contact step); the same values, computed as pymunk computes them."""
        if not self.touched or self._robot is None:
            return
        _HELD[:] = [self.impulse, -1.0, self.normal]
        lib.cpBodyEachArbiter(self._robot._body, _visit_held, ffi.NULL)
        self.impulse, _, self.normal = _HELD


_HELD: list[Any] = [0.0, -1.0, (0.0, 0.0)]  # _visit_held's: impulse sum, strongest, normal


@ffi.callback("cpCollisionBeginFunc")
def _begin(arbiter: Any, _space: Any, data: Any) -> None:
    """A contact of the robot begins: mark it in the world's ``_ContactLog`` (``data``, its
    handle), with the contact's normal (pymunk's ``Arbiter.normal``, read raw: ~4 µs less
    per contact than pymunk's callback, which builds an ``Arbiter`` and a ``Vec2d``)."""
    log = ffi.from_handle(data)
    log.touched = True
    n = lib.cpArbiterGetNormal(arbiter)
    log.normal = (n.x, n.y)


@ffi.callback("cpBodyArbiterIteratorFunc")
def _visit_held(_body: Any, arbiter: Any, _data: Any) -> None:
    v = lib.cpArbiterTotalImpulse(arbiter)
    j = math.sqrt(v.x**2 + v.y**2)  # (Vec2d.length's formula: the same bits)
    _HELD[0] += j
    if j > _HELD[1]:
        _HELD[1] = j
        n = lib.cpArbiterGetNormal(arbiter)
        _HELD[2] = (n.x, n.y)


_NO_NORMAL = np.zeros(2)
_NO_NORMAL.flags.writeable = False


class _RaiseSwallowedErrors:
    """Raise, once the block is done, the first exception that a Python callback called
    from C raised inside it: cffi prints such exceptions (pymunk's trampolines' and
    ours, a Ctrl-C among them) as unraisable and swallows them. (A class: a generator
    context manager costs a few µs per simulated step.)"""

    __slots__ = ("_caught", "_hook")

    def __enter__(self) -> None:
        self._caught: list[BaseException | None] = []
        self._hook = sys.unraisablehook
        sys.unraisablehook = self._catch

    def _catch(self, unraisable: Any) -> None:
        self._caught.append(unraisable.exc_value)

    def __exit__(self, exc_type: object, *_: object) -> None:
        sys.unraisablehook = self._hook
        if exc_type is None and self._caught and self._caught[0] is not None:
            raise self._caught[0]


def _on_group(T: SE2) -> SE2:
    """``T`` with its rotation projected back onto the unit circle when it drifted more
    than ``UNIT_DRIFT``; ``T`` itself otherwise (exact results stay bit for bit)."""
    r: complex = T._rot  # type: ignore[assignment]  # (no typing.cast call: every step)
    norm = abs(r)
    if abs(norm - 1.0) <= UNIT_DRIFT:
        return T
    return SE2._make(r / norm, T._trans)


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi
