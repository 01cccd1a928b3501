"""World description: arena, obstacles, robot, camera, landmarks and the control timing.

Frozen dataclasses, validated on construction, loadable from TOML (unknown keys and bad
values are errors that name the key) and written back to TOML for recordings. Units: meters,
radians, seconds, kilograms. The arena is centred on the world origin.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tomli_w

from se2sim.camera import CameraMount
from se2sim.lie import SE2


def _check(cond: bool, message: str) -> None:
    if not cond:
        raise ValueError(message)


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _coerce_fields(obj: Any, where: str) -> None:
    """Check (and normalise) every field typed float, int, bool, str or a float pair."""
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        bad = f"{where}.{f.name} must be"
        if f.type == "float":
            _check(_is_number(v) and math.isfinite(v), f"{bad} a finite number, got {v!r}")
            object.__setattr__(obj, f.name, float(v))
        elif f.type == "int":
            _check(isinstance(v, int) and not isinstance(v, bool), f"{bad} an integer, got {v!r}")
        elif f.type == "bool":
            _check(isinstance(v, bool), f"{bad} true or false, got {v!r}")
        elif f.type == "str":
            _check(isinstance(v, str), f"{bad} a string, got {v!r}")
        elif f.type == "tuple[float, float]":
            _check(isinstance(v, (list, tuple)) and len(v) == 2
                   and all(_is_number(e) and math.isfinite(e) for e in v),
                   f"{bad} two finite numbers, got {v!r}")
            object.__setattr__(obj, f.name, (float(v[0]), float(v[1])))


def _finite(*values: float) -> bool:
    return all(isinstance(v, (int, float)) and math.isfinite(v) for v in values)


@dataclass(frozen=True)
class Obstacle:
    """A box or circle, fixed (static) or movable (a dynamic body pushed by the robot).

    ``x, y`` centre [m]; ``theta`` heading [rad]; ``size`` box width × height [m];
    ``radius`` circle radius [m]; ``mass`` [kg] and ``friction`` (contact coefficient) for
    movable ones; ``ground_friction`` Coulomb coefficient against the floor (μ·g braking).
    """

    shape: str = "box"
    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0
    size: tuple[float, float] = (0.3, 0.3)
    radius: float = 0.15
    movable: bool = False
    mass: float = 1.0
    friction: float = 0.5
    ground_friction: float = 0.5

    def __post_init__(self) -> None:
        _coerce_fields(self, "obstacle")
        _check(self.shape in ("box", "circle"),
               f"obstacle shape must be 'box' or 'circle', got {self.shape!r}")
        _check(all(s > 0 for s in self.size),
               f"obstacle size must be two positive widths [m], got {self.size}")
        _check(_finite(self.radius) and self.radius > 0,
               f"obstacle radius must be positive [m], got {self.radius}")
        _check(_finite(self.mass) and self.mass > 0,
               f"obstacle mass must be positive [kg], got {self.mass}")
        _check(_finite(self.friction) and self.friction >= 0,
               f"obstacle friction must be ≥ 0, got {self.friction}")
        _check(_finite(self.ground_friction) and self.ground_friction >= 0,
               f"obstacle ground_friction must be ≥ 0, got {self.ground_friction}")


@dataclass(frozen=True)
class RobotConfig:
    """The robot: a box footprint ``length`` (along body x) × ``width`` [m] centred on the
    body origin, ``mass`` [kg], contact ``friction``."""

    length: float = 0.3
    width: float = 0.2
    mass: float = 5.0
    friction: float = 0.2

    def __post_init__(self) -> None:
        _coerce_fields(self, "robot")
        _check(_finite(self.length, self.width) and self.length > 0 and self.width > 0,
               f"robot length and width must be positive [m], got {self.length}, {self.width}")
        _check(_finite(self.mass) and self.mass > 0,
               f"robot mass must be positive [kg], got {self.mass}")
        _check(_finite(self.friction) and self.friction >= 0,
               f"robot friction must be ≥ 0, got {self.friction}")

    @property
    def radius(self) -> float:
        """Half-diagonal of the footprint [m]: no point of the robot is farther from its origin."""
        return 0.5 * math.hypot(self.length, self.width)


@dataclass(frozen=True)
class CameraConfig:
    """Camera mount ``T_robot_camera = (x, y, theta)`` [m, m, rad], full field of view
    ``fov`` [rad] and ``max_range`` [m]. The default is the lecture's ``trans(0.1, 0)``."""

    x: float = 0.1
    y: float = 0.0
    theta: float = 0.0
    fov: float = math.pi / 2
    max_range: float = 2.0

    def mount(self) -> CameraMount:
        """The ``CameraMount`` this describes."""
        return CameraMount(SE2.from_xytheta(self.x, self.y, self.theta), self.fov, self.max_range)

    def __post_init__(self) -> None:
        _coerce_fields(self, "camera")
        self.mount()  # validates fov and max_range


def _default_obstacles() -> tuple[Obstacle, ...]:
    return (
        Obstacle("box", -1.25, 1.2, 0.3, size=(0.4, 0.3)),
        Obstacle("circle", 1.25, 1.25, radius=0.2),
        Obstacle("box", 1.4, -1.2, 0.0, size=(0.3, 0.3), movable=True, mass=1.0),
        Obstacle("circle", -1.3, -1.35, radius=0.15, movable=True, mass=0.5),
    )


def _default_landmarks() -> tuple[tuple[float, float], ...]:
    return ((1.8, 0.6), (0.6, 1.8), (-1.0, 0.2), (0.9, -1.7), (-1.7, -0.6), (0.3, 0.9))


@dataclass(frozen=True)
class WorldConfig:
    """Everything that defines a world.

    ``arena``: width × height [m] inside the walls, centred on the origin; ``walls``: build
    them; ``wall_thickness`` [m]; ``dt``: control period [s]; ``substeps``: physics steps per
    control step (at least; more are used when a command moves fast, so that no point of the
    robot moves more than ``max_substep_motion`` [m] per substep); ``collision_slop``: allowed
    overlap [m]; ``max_delta_translation`` [m] and ``max_delta_rotation`` [rad]: the largest
    delta one step accepts; ``skip_free_steps``: a step that provably touches nothing (no
    shape within its reach, every movable obstacle at rest) skips the physics and lands on
    the analytic target, which is where the simulated step ends too (pymunk's contact
    caches do not advance, so a later contact with a movable obstacle may resolve slightly
    differently than with skipping off; results stay deterministic).
    """

    arena: tuple[float, float] = (4.0, 4.0)
    walls: bool = True
    wall_thickness: float = 0.1
    obstacles: tuple[Obstacle, ...] = field(default_factory=_default_obstacles)
    robot: RobotConfig = field(default_factory=RobotConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    landmarks: tuple[tuple[float, float], ...] = field(default_factory=_default_landmarks)
    dt: float = 0.1
    substeps: int = 10
    max_substep_motion: float = 0.01
    collision_slop: float = 1e-3
    max_delta_translation: float = 0.5
    max_delta_rotation: float = math.pi / 2
    solver_iterations: int = 20
    skip_free_steps: bool = True

    def __post_init__(self) -> None:
        _coerce_fields(self, "config")
        _check(min(self.arena) > 0, f"arena must be two positive sizes [m], got {self.arena}")
        for name in ("obstacles", "landmarks"):
            _check(isinstance(getattr(self, name), (list, tuple)),
                   f"config.{name} must be a list, got {getattr(self, name)!r}")
        _check(_finite(self.wall_thickness) and self.wall_thickness > 0,
               f"wall_thickness must be positive [m], got {self.wall_thickness}")
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        _check(all(isinstance(o, Obstacle) for o in self.obstacles),
               "obstacles must be Obstacle values")
        _check(all(isinstance(p, (list, tuple)) and len(p) == 2
                   and all(_is_number(v) and math.isfinite(v) for v in p)
                   for p in self.landmarks),
               f"config.landmarks must be finite (x, y) pairs [m], got {self.landmarks!r}")
        landmarks = tuple((float(p[0]), float(p[1])) for p in self.landmarks)
        object.__setattr__(self, "landmarks", landmarks)
        _check(_finite(self.dt) and self.dt > 0, f"dt must be positive [s], got {self.dt}")
        _check(isinstance(self.substeps, int) and self.substeps >= 1,
               f"substeps must be an integer ≥ 1, got {self.substeps!r}")
        _check(isinstance(self.solver_iterations, int) and 1 <= self.solver_iterations <= 10_000,
               f"solver_iterations must be an integer in [1, 10000], got "
               f"{self.solver_iterations!r}")
        for name in ("max_substep_motion", "collision_slop", "max_delta_translation",
                     "max_delta_rotation"):
            value = getattr(self, name)
            _check(_finite(value) and value > 0, f"{name} must be positive, got {value}")
        _check(self.max_delta_rotation <= math.pi,
               f"max_delta_rotation must be ≤ π rad, got {self.max_delta_rotation}")
        _check(self.collision_slop < self.wall_thickness,
               f"collision_slop ({self.collision_slop} m) must be below wall_thickness "
               f"({self.wall_thickness} m)")
        _check(self.max_substep_motion >= 1e-4,
               f"max_substep_motion must be ≥ 1e-4 m (finer makes a step take millions of "
               f"substeps), got {self.max_substep_motion}")
        _check(self.max_substep_motion < self.wall_thickness,
               f"max_substep_motion ({self.max_substep_motion} m) must be below "
               f"wall_thickness ({self.wall_thickness} m), or the robot could tunnel")

    # -- TOML -----------------------------------------------------------------------------
    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> WorldConfig:
        """From a nested dict as read from TOML; unknown keys raise ``ValueError``."""
        values = _known_keys(cls, data, "config")
        if "robot" in values:
            values["robot"] = RobotConfig(**_known_keys(RobotConfig, values["robot"], "robot"))
        if "camera" in values:
            values["camera"] = CameraConfig(**_known_keys(CameraConfig, values["camera"],
                                                          "camera"))
        if isinstance(values.get("obstacles"), list):
            values["obstacles"] = tuple(
                Obstacle(**_known_keys(Obstacle, o, f"obstacles[{i}]"))
                for i, o in enumerate(values["obstacles"])
            )
        return cls(**values)

    @classmethod
    def from_toml(cls, text: str) -> WorldConfig:
        """From TOML text (as written by ``to_toml``)."""
        if not isinstance(text, str):
            raise TypeError(f"text must be TOML text (a str), got {type(text).__name__}")
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as err:
            raise ValueError(f"config is not valid TOML: {err}") from None
        return cls.from_dict(data)

    @classmethod
    def from_file(cls, path: str | Path) -> WorldConfig:
        """From a TOML file."""
        return cls.from_toml(Path(path).read_text(encoding="utf-8"))

    def to_dict(self) -> dict[str, Any]:
        """Nested plain dict (what ``from_dict`` reads)."""
        return dataclasses.asdict(self)

    def to_toml(self) -> str:
        """TOML text (what ``from_toml`` reads; stored in every recording)."""
        return tomli_w.dumps(_lists(self.to_dict()))

    def replace(self, **changes: Any) -> WorldConfig:
        """A copy with some fields changed (validated like a new config)."""
        return dataclasses.replace(self, **changes)


def _known_keys(cls: type, data: Any, where: str) -> dict[str, Any]:
    if not isinstance(data, dict):
        raise ValueError(f"{where} must be a table, got {type(data).__name__}")
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - names)
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {unknown}; known keys: {sorted(names)}")
    return dict(data)


def _lists(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _lists(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_lists(v) for v in value]
    return value
