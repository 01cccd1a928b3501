"""The pymunk scene of a world: space, walls, obstacles and the robot body, built from a
``WorldConfig`` in one place. Every episode starts from a fresh scene's state, so that its
physics depends only on the config, the start pose and the commands — never on earlier
episodes (pymunk caches contacts and warm-starts its solver from them): a reset renews the
last episode's scene (``Scene.renew``: the same state as a new one, a third of the cost)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
import pymunk
from pymunk._chipmunk_cffi import ffi, lib  # raw Chipmunk calls on the per-step path

from se2sim.lie import SE2
from se2sim.outlines import box_outline
from se2sim.world.config import Obstacle, WorldConfig
from se2sim.world.drive import Drive

__all__ = [
    "FIXED_CATEGORIES",
    "GRAVITY",
    "MOVABLE_CATEGORY",
    "MOVABLE_TYPE",
    "ROBOT_CATEGORY",
    "ROBOT_TYPE",
    "STATIC_TYPE",
    "WALL_CATEGORY",
    "RawBegin",
    "Scene",
]

ROBOT_TYPE = 1
STATIC_TYPE = 2
MOVABLE_TYPE = 3
GRAVITY = 9.81  # [m/s²], only for the obstacles' Coulomb friction against the floor

CollisionCallback = Callable[[pymunk.Arbiter, pymunk.Space, Any], None]


class RawBegin(NamedTuple):
    """A Chipmunk ``begin`` function (a cffi callback of type ``cpCollisionBeginFunc``,
    Python called with raw pointers: no pymunk ``Arbiter`` built per contact) and the
    ``userData`` it is handed (e.g. a ``ffi.new_handle``); the scene keeps both alive."""

    function: Any
    data: Any

# Shape-filter categories (for queries only; everything collides with everything): the
# robot, the movable obstacles, the arena walls, and the fixed obstacles with all the other
# bits.
ROBOT_CATEGORY = 0b001
MOVABLE_CATEGORY = 0b010
WALL_CATEGORY = 0b100
FIXED_CATEGORIES = pymunk.ShapeFilter.ALL_CATEGORIES() & ~(
    ROBOT_CATEGORY | MOVABLE_CATEGORY | WALL_CATEGORY)
_ALL = pymunk.ShapeFilter.ALL_MASKS()
_NOT_ROBOT = ffi.new("cpShapeFilter *", (0, _ALL, _ALL & ~ROBOT_CATEGORY))[0]
_NOT_ROBOT_OR_WALL = ffi.new("cpShapeFilter *",
                             (0, _ALL, _ALL & ~(ROBOT_CATEGORY | WALL_CATEGORY)))[0]
_MOVABLE = ffi.new("cpShapeFilter *", (0, _ALL, MOVABLE_CATEGORY))[0]
_NEAREST = ffi.new("cpPointQueryInfo *")  # ``clearance``'s answer (read at once)


_NO_POSES = SE2.identity(shape=(0,))  # (immutable: shared by every scene without movables)


class Scene:
    """A pymunk ``Space`` holding the arena walls, the obstacles and the robot.

    ``drive`` moves the robot; ``on_robot_contact`` is called when a contact of the robot
    begins (pymunk's ``begin``: once per new contact, not per substep): a pymunk callback,
    or a ``RawBegin`` that Chipmunk calls directly. ``renew`` brings a
    used scene back to the state of a freshly built one, cheaper than building it.
    """

    def __init__(self, config: WorldConfig,
                 on_robot_contact: CollisionCallback | RawBegin) -> None:
        self.config = config
        self.space = self._make_space()
        self._space = self.space._space
        self.labels: dict[pymunk.Shape, str] = {}
        #: False once someone else may have changed the space (``World.space``): then only
        #: a new scene is a fresh one
        self.reusable = True
        self._build_walls()
        self._build_fixed_obstacles()
        self.robot, self.robot_shape = self._build_robot()
        self.drive = Drive(self.space, self.robot, config.robot.radius)
        self._build_dynamic()
        if isinstance(on_robot_contact, RawBegin):
            handler = lib.cpSpaceAddWildcardHandler(self._space, ROBOT_TYPE)
            handler.beginFunc, handler.userData = on_robot_contact
            self._raw_begin = on_robot_contact
        else:
            self.space.on_collision(ROBOT_TYPE, None, begin=on_robot_contact)
        self.space.step(0.0)  # runs pymunk's one-time body checks; a zero step moves nothing

    def _build_dynamic(self) -> None:
        """The movable obstacles (config order), the robot and the drive, added to the space
        in the order a fresh scene adds them (the order of pymunk's arrays and of its
        dynamic tree decides the order in which contacts and joints are solved)."""
        self.movable: list[tuple[pymunk.Body, Obstacle]] = []
        self._movable_parts: list[Any] = []
        self._build_movable_obstacles()
        self.space.add(self.robot, self.robot_shape)
        self.drive.attach([body for body, _ in self.movable])
        self._robot = self.robot._body
        self._movable = [(body._body, _reach_of(ob)) for body, ob in self.movable]
        self._last_poses: tuple[list[tuple[float, float, float, float]], SE2] | None = None

    def renew(self) -> None:
        """Back to a freshly built scene's state: the robot, the movable obstacles (at their
        configured poses) and the drive rebuilt, the fixed shapes and the space kept.

        Nothing the space solved survives: taking the dynamic shapes out drops every cached
        contact (static shapes never touch each other), the new joints start with no
        accumulated impulse, and the dynamic tree and pymunk's body, shape and joint arrays
        are refilled from empty in a fresh scene's order. The robot's body and shape and
        the drive are kept, put back as new ones start (at rest at the origin; a completed
        step leaves no push-out, ``Drive._come_to_rest``, and no joint impulse).
        (``tests/world/test_renew.py`` checks that episodes after a renewal match those in
        new scenes bit for bit.)"""
        if not self.reusable:
            raise RuntimeError("this scene's space may have been changed from outside: "
                               "build a new Scene")
        if not self._movable_parts:
            # Only the robot moves: its shape taken out and back drops its contacts and
            # its pairs in the dynamic tree, the only things a step leaves behind; the
            # joints and the bodies' order stay as a new scene has them.
            self.drive.forget_contacts()
            self.drive.rest_control()
            self._rest_robot_at_origin()
            return
        self.drive.detach()
        self.space.remove(self.robot_shape, self.robot, *self._movable_parts)
        for shape in [part for part in self._movable_parts if isinstance(part, pymunk.Shape)]:
            del self.labels[shape]
        self._rest_robot_at_origin()
        self._build_dynamic()
        self.space.step(0.0)

    def _rest_robot_at_origin(self) -> None:
        robot = self._robot
        lib.cpBodySetPosition(robot, (0.0, 0.0))
        lib.cpBodySetAngle(robot, 0.0)
        lib.cpBodySetVelocity(robot, (0.0, 0.0))
        lib.cpBodySetAngularVelocity(robot, 0.0)

    def _make_space(self) -> pymunk.Space:
        space = pymunk.Space()
        space.gravity = (0.0, 0.0)
        space.iterations = self.config.solver_iterations
        space.collision_slop = self.config.collision_slop
        # Push overlaps out fully within one substep (pymunk's game-tuned default fixes 10%
        # per 1/60 s); the drive sets how much per step (see drive.Drive.run).
        space.collision_bias = 0.0
        return space

    def _add_static(self, shape: pymunk.Shape, label: str, friction: float,
                    categories: int = FIXED_CATEGORIES) -> None:
        shape.friction = friction
        shape.elasticity = 0.0
        shape.collision_type = STATIC_TYPE
        shape.filter = pymunk.ShapeFilter(categories=categories)
        self.labels[shape] = label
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
            corners = _corners(SE2.from_xytheta(x, y, 0.0), (sx, sy))
            self._add_static(pymunk.Poly(self.space.static_body, corners), label, 0.5,
                             WALL_CATEGORY)

    def _build_fixed_obstacles(self) -> None:
        for i, ob in enumerate(self.config.obstacles):
            if ob.movable:
                continue
            label = f"obstacle {i} ({ob.shape})"
            if ob.shape == "box":
                pose = SE2.from_xytheta(ob.x, ob.y, ob.theta)
                shape: pymunk.Shape = pymunk.Poly(self.space.static_body,
                                                  _corners(pose, ob.size))
            else:
                shape = pymunk.Circle(self.space.static_body, ob.radius, (ob.x, ob.y))
            self._add_static(shape, label, ob.friction)

    def _build_movable_obstacles(self) -> None:
        for i, ob in enumerate(self.config.obstacles):
            if not ob.movable:
                continue
            label = f"obstacle {i} (movable {ob.shape})"
            if ob.shape == "box":
                moment = pymunk.moment_for_box(ob.mass, ob.size)
            else:
                moment = pymunk.moment_for_circle(ob.mass, 0.0, ob.radius)
            body = pymunk.Body(ob.mass, moment)
            body.position = (ob.x, ob.y)
            body.angle = ob.theta
            if ob.shape == "box":
                shape: pymunk.Shape = pymunk.Poly.create_box(body, ob.size)
            else:
                shape = pymunk.Circle(body, ob.radius)
            shape.friction = ob.friction
            shape.elasticity = 0.0
            shape.collision_type = MOVABLE_TYPE
            shape.filter = pymunk.ShapeFilter(categories=MOVABLE_CATEGORY)
            self.labels[shape] = label
            parts: list[Any] = [body, shape, *self._floor_friction(body, ob.ground_friction)]
            self.space.add(*parts)
            self._movable_parts += parts
            self.movable.append((body, ob))

    def _floor_friction(self, body: pymunk.Body, mu: float) -> list[pymunk.Constraint]:
        """Coulomb friction μ·m·g against the floor of a top-down world, as two velocity
        constraints to the static body whose force is capped (solved by pymunk, in C)."""
        force = mu * body.mass * GRAVITY
        slide = pymunk.PivotJoint(self.space.static_body, body, (0.0, 0.0), (0.0, 0.0))
        spin = pymunk.GearJoint(self.space.static_body, body, 0.0, 1.0)
        slide.max_force = force
        spin.max_force = force * math.sqrt(body.moment / body.mass)
        for joint in (slide, spin):
            joint.max_bias = 0.0  # brake motion only; never pull the body back
        return [slide, spin]

    def _build_robot(self) -> tuple[pymunk.Body, pymunk.Shape]:
        rc = self.config.robot
        body = pymunk.Body(rc.mass, pymunk.moment_for_box(rc.mass, (rc.length, rc.width)))
        shape = pymunk.Poly.create_box(body, (rc.length, rc.width))
        shape.filter = pymunk.ShapeFilter(categories=ROBOT_CATEGORY)
        shape.friction = rc.friction
        shape.elasticity = 0.0
        shape.collision_type = ROBOT_TYPE
        return body, shape

    # -- state ----------------------------------------------------------------------------
    def obstacle_poses(self) -> SE2:
        """Poses ``(k,)`` of the movable obstacles, in config order."""
        if not self.movable:
            return _NO_POSES
        state: list[tuple[float, float, float, float]] = []
        for body, _ in self._movable:
            # pymunk keeps (cos, sin) of each body: taken as they are, no trigonometry
            r, p = lib.cpBodyGetRotation(body), lib.cpBodyGetPosition(body)
            state.append((r.x, r.y, p.x, p.y))
        if self._last_poses is not None and self._last_poses[0] == state:
            return self._last_poses[1]  # (an SE2 is immutable: nothing moved, share it)
        poses = SE2._make(np.array([complex(c, s) for c, s, _, _ in state]),
                          np.array([complex(x, y) for _, _, x, y in state]))
        self._last_poses = (state, poses)
        return poses

    def place_robot(self, x: float, y: float, angle: float, reindex: bool = True) -> None:
        """Put the robot at rest at ``(x, y)`` [m] with pymunk angle ``angle`` [rad];
        ``reindex``: move its shape in pymunk's spatial index too (queries and contacts
        see it there; without, only its body is moved)."""
        robot = self._robot
        lib.cpBodySetPosition(robot, (x, y))
        lib.cpBodySetAngle(robot, angle)
        lib.cpBodySetVelocity(robot, (0.0, 0.0))
        lib.cpBodySetAngularVelocity(robot, 0.0)
        if reindex:
            lib.cpSpaceReindexShapesForBody(self._space, robot)

    def set_iterations(self, iterations: int) -> None:
        """The solver's iterations per substep from now on."""
        lib.cpSpaceSetIterations(self._space, iterations)

    def robot_state(self) -> tuple[float, float, float]:
        """The robot's ``(x, y, angle)`` [m, m, rad] as pymunk has it (angle unwrapped)."""
        p = lib.cpBodyGetPosition(self._robot)
        return p.x, p.y, lib.cpBodyGetAngle(self._robot)

    def nothing_within(self, point: complex, distance: float) -> bool:
        """Whether no shape but the robot's comes within ``distance`` [m] of ``point``."""
        return lib.cpSpacePointQueryNearest(self._space, (point.real, point.imag), distance,
                                            _NOT_ROBOT, ffi.NULL) == ffi.NULL

    def clearance(self, point: complex, bound: float) -> float:
        """The distance [m] from ``point`` to the nearest shape but the robot's, or
        ``bound`` if none is nearer than that: ``nothing_within(point, d)`` holds exactly
        when ``clearance(point, bound) >= d`` for ``d <= bound`` (one query, the same
        distances)."""
        if lib.cpSpacePointQueryNearest(self._space, (point.real, point.imag), bound,
                                        _NOT_ROBOT, _NEAREST) == ffi.NULL:
            return bound
        return _NEAREST.distance

    def nothing_but_walls_within(self, point: complex, distance: float) -> bool:
        """Whether no shape but the robot's and the arena walls comes within ``distance``
        [m] of ``point``."""
        return lib.cpSpacePointQueryNearest(self._space, (point.real, point.imag), distance,
                                            _NOT_ROBOT_OR_WALL, ffi.NULL) == ffi.NULL

    def movable_within(self, point: complex, distance: float) -> bool:
        """Whether a movable obstacle comes within ``distance`` [m] of ``point``."""
        return lib.cpSpacePointQueryNearest(self._space, (point.real, point.imag), distance,
                                            _MOVABLE, ffi.NULL) != ffi.NULL

    def obstacle_speed(self) -> float:
        """The fastest any point of a movable obstacle moves now [m/s]."""
        fastest = 0.0
        for body, reach in self._movable:
            v = lib.cpBodyGetVelocity(body)
            speed = math.hypot(v.x, v.y) + abs(lib.cpBodyGetAngularVelocity(body)) * reach
            fastest = max(fastest, speed)
        return fastest

    def stop_creeping_obstacles(self) -> bool:
        """Set movable obstacles slower than 1e-9 m/s and rad/s at rest (floor friction
        holds them; it leaves rounding-level velocities that would never reach zero);
        whether all of them are now at rest."""
        return self.settle_obstacles(math.inf)

    def settle_obstacles(self, top_speed: float) -> bool:
        """``stop_creeping_obstacles``, and slow any movable obstacle whose points move
        faster than ``top_speed`` [m/s] down to it: faster than anything in the world
        could have pushed it, that speed is an artefact of the solver (a light body
        squeezed into a corner), and left alone it would carry the obstacle through a
        wall. Whether all of them are at rest."""
        at_rest = True
        for body, reach in self._movable:
            v = lib.cpBodyGetVelocity(body)
            w = lib.cpBodyGetAngularVelocity(body)
            if not (v.x or v.y or w):
                continue
            speed = math.hypot(v.x, v.y)
            if speed <= 1e-9 and abs(w) <= 1e-9:
                lib.cpBodySetVelocity(body, (0.0, 0.0))
                lib.cpBodySetAngularVelocity(body, 0.0)
                continue
            at_rest = False
            fastest = speed + abs(w) * reach
            if fastest > top_speed:
                k = top_speed / fastest
                lib.cpBodySetVelocity(body, (v.x * k, v.y * k))
                lib.cpBodySetAngularVelocity(body, w * k)
        return at_rest

    def deepest_overlap(self, shape: pymunk.Shape | None = None) -> tuple[str, float] | None:
        """The label of what ``shape`` (default: the robot) overlaps most deeply, and by how
        much [m]; ``None`` when no overlap exceeds ``collision_slop``."""
        shape = self.robot_shape if shape is None else shape
        worst: tuple[str, float] | None = None
        assert shape.body is not None
        centre = shape.body.local_to_world(shape.center_of_gravity)
        for info in self.space.shape_query(shape):
            if info.shape is self.robot_shape:
                continue  # (the robot's own overlaps are the ones asked about by default)
            # pymunk's sign of a poly-circle query depends on the argument order, and a
            # degenerate overlap (centres coincide) reads 0: take the deepest of both orders
            # and of the shape's centre inside the other shape.
            depth = max(
                _depth(shape.shapes_collide(info.shape)),
                _depth(info.shape.shapes_collide(shape)),
                -info.shape.point_query(centre).distance,
            )
            if depth > self.config.collision_slop and (worst is None or depth > worst[1]):
                worst = (self.labels.get(info.shape, "shape"), depth)
        return worst

    def check_obstacles(self) -> None:
        """``ValueError`` if an obstacle lies outside the arena, or a movable one overlaps a
        wall or another obstacle (pymunk would push them apart on the first step; fixed
        obstacles may overlap each other and the walls, e.g. to build an L shape)."""
        w, h = self.config.arena
        obstacle_shapes = [shape for shape, label in self.labels.items()
                           if label.startswith("obstacle")]
        for shape in obstacle_shapes:
            label = self.labels[shape]
            assert shape.body is not None
            centre = shape.body.local_to_world(shape.center_of_gravity)
            if self.config.walls and (abs(centre.x) > 0.5 * w or abs(centre.y) > 0.5 * h):
                raise ValueError(f"config: {label} at ({centre.x:g}, {centre.y:g}) is outside "
                                 f"the {w:g} m × {h:g} m arena")
            if shape.body.body_type == pymunk.Body.STATIC:
                continue
            overlap = self.deepest_overlap(shape)
            if overlap is not None:
                raise ValueError(f"config: {label} overlaps the {overlap[0]} by "
                                 f"{overlap[1]:.3g} m")


def _reach_of(ob: Obstacle) -> float:
    """How far a point of the obstacle can be from its centre [m]."""
    return 0.5 * math.hypot(*ob.size) if ob.shape == "box" else ob.radius


def _depth(points: pymunk.ContactPointSet) -> float:
    return max((-p.distance for p in points.points), default=0.0)


def _corners(pose: SE2, size: tuple[float, float]) -> list[tuple[float, float]]:
    """The 4 corners of a box, as pymunk wants its polygon vertices."""
    return [(x, y) for x, y in box_outline(pose, size)[:4].tolist()]
