"""Start and goal poses with clearance from the walls and the obstacles of a world config."""

from __future__ import annotations

import math

import numpy as np

from se2sim.lie import SE2
from se2sim.world import WorldConfig

CLEARANCE = 0.05  # [m] the least gap between the robot's footprint circle and anything
MAX_TRIES = 10_000


def free_distance(config: WorldConfig, x: float, y: float) -> float:
    """How far the point ``(x, y)`` [m] is from the nearest wall or obstacle (at its
    configured pose) [m]; negative inside one."""
    w, h = config.arena
    nearest = min(0.5 * w - abs(x), 0.5 * h - abs(y)) if config.walls else math.inf
    for ob in config.obstacles:
        dx, dy = x - ob.x, y - ob.y
        if ob.shape == "circle":
            gap = math.hypot(dx, dy) - ob.radius
        else:  # the point in the box's frame, against its half sizes
            c, s = math.cos(ob.theta), math.sin(ob.theta)
            u, v = abs(c * dx + s * dy) - 0.5 * ob.size[0], abs(c * dy - s * dx) - 0.5 * ob.size[1]
            gap = math.hypot(max(u, 0.0), max(v, 0.0)) + min(max(u, v), 0.0)
        nearest = min(nearest, gap)
    return nearest


def sample_pose(config: WorldConfig, rng: np.random.Generator,
                clearance: float = CLEARANCE) -> SE2:
    """A pose uniform over the arena (heading uniform in [−π, π)) whose robot footprint
    circle keeps ``clearance`` [m] from every wall and obstacle; ``RuntimeError`` if
    ``MAX_TRIES`` draws find none (an arena too full for the robot)."""
    w, h = config.arena
    need = config.robot.radius + clearance
    for _ in range(MAX_TRIES):
        x, y, theta = rng.uniform((-0.5 * w, -0.5 * h, -math.pi), (0.5 * w, 0.5 * h, math.pi))
        if free_distance(config, float(x), float(y)) >= need:
            return SE2.from_xytheta(float(x), float(y), float(theta))
    raise RuntimeError(f"no pose with {clearance} m clearance for the robot (footprint radius "
                       f"{config.robot.radius:.3g} m) in {MAX_TRIES} draws: the arena "
                       f"{w:g} m × {h:g} m is too full")
