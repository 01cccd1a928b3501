"""se2sim: a planar SE(2) robot motion simulator (Lie groups, pymunk physics, rerun logs).

The common names in one import::

    from se2sim import SE2, World, WorldConfig, Recorder, load

The groups (numpy only) load with the package; the rest loads on first use (PEP 562), so
that ``import se2sim`` does not import pymunk, rerun or matplotlib.
"""

from __future__ import annotations

import importlib
import types
from typing import TYPE_CHECKING, Any

from se2sim.lie import SE2, SE3, SO2, SO3, Frame

if TYPE_CHECKING:
    from se2sim.camera import CameraMount, Observation
    from se2sim.motion import Command, Target, Trajectory, rollout, target_pose
    from se2sim.record import Recorder
    from se2sim.replay import Recording, check, export, load, summary
    from se2sim.world import CameraConfig, Obstacle, RobotConfig, StepResult, World, WorldConfig

__version__ = "0.3.4"

_LAZY = {  # name → the module that defines it
    "CameraMount": "se2sim.camera",
    "Observation": "se2sim.camera",
    "Command": "se2sim.motion",
    "Target": "se2sim.motion",
    "Trajectory": "se2sim.motion",
    "rollout": "se2sim.motion",
    "target_pose": "se2sim.motion",
    "CameraConfig": "se2sim.world",
    "Obstacle": "se2sim.world",
    "RobotConfig": "se2sim.world",
    "StepResult": "se2sim.world",
    "World": "se2sim.world",
    "WorldConfig": "se2sim.world",
    "Recorder": "se2sim.record",
    "Recording": "se2sim.replay",
    "check": "se2sim.replay",
    "export": "se2sim.replay",
    "load": "se2sim.replay",
    "summary": "se2sim.replay",
}

__all__ = [
    "SE2",
    "SE3",
    "SO2",
    "SO3",
    "CameraConfig",
    "CameraMount",
    "Command",
    "Frame",
    "Observation",
    "Obstacle",
    "Recorder",
    "Recording",
    "RobotConfig",
    "StepResult",
    "Target",
    "Trajectory",
    "World",
    "WorldConfig",
    "__version__",
    "check",
    "export",
    "load",
    "rollout",
    "summary",
    "target_pose",
]


def __getattr__(name: str) -> Any:
    """Import a lazily exported name's module on first use and keep the name here."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'se2sim' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """The public names and the subpackages loaded so far (not this module's own imports:
    ``Any``, ``importlib``, ...)."""
    loaded = {name for name, value in globals().items()
              if isinstance(value, types.ModuleType) and value.__name__.startswith("se2sim.")}
    return sorted({*__all__, *loaded})
