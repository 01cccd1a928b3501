"""The physics world (pymunk): configuration and simulation. The only pymunk importer."""

from se2sim.world.config import CameraConfig, Obstacle, RobotConfig, WorldConfig
from se2sim.world.sim import CONTACT_MODEL, EpisodeStart, StepObserver, StepResult, World

__all__ = [
    "CONTACT_MODEL",
    "CameraConfig",
    "EpisodeStart",
    "Obstacle",
    "RobotConfig",
    "StepObserver",
    "StepResult",
    "World",
    "WorldConfig",
]
