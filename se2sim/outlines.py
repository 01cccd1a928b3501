"""Outlines of what is drawn or built: boxes, circles, the camera's field of view.

Closed polylines as ``(n, 2)`` point arrays [m] in the frame of ``pose`` (world coordinates
when ``pose`` is ``T_world_<thing>``); the first point is repeated at the end.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from se2sim.lie import SE2


def box_outline(pose: SE2, size: tuple[float, float]) -> np.ndarray:
    """A ``size = (width along x, height along y)`` box centred on ``pose``: ``(5, 2)``."""
    hx, hy = 0.5 * size[0], 0.5 * size[1]
    return pose @ np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy], [-hx, -hy]])


def circle_outline(pose: SE2, radius: float, n: int = 64) -> np.ndarray:
    """A circle of ``radius`` centred on ``pose``, as ``n`` chords: ``(n + 1, 2)``."""
    a = np.linspace(0.0, 2.0 * math.pi, n + 1)
    return pose @ (radius * np.stack([np.cos(a), np.sin(a)], axis=1))


def obstacle_outline(obstacle: Any, pose: SE2 | None = None) -> np.ndarray:
    """The outline of a ``WorldConfig`` obstacle at ``pose`` (default: where the config
    puts it)."""
    if pose is None:
        pose = SE2.from_xytheta(obstacle.x, obstacle.y, obstacle.theta)
    if obstacle.shape == "box":
        return box_outline(pose, obstacle.size)
    return circle_outline(pose, obstacle.radius)


def fov_wedge(fov: float, length: float, pose: SE2 | None = None, n: int = 24) -> np.ndarray:
    """A camera's field of view: the wedge of full angle ``fov`` [rad] and radius
    ``length`` [m] about the +x axis of ``pose`` (default: the camera frame itself)."""
    a = np.linspace(-0.5 * fov, 0.5 * fov, n)
    arc = np.stack([length * np.cos(a), length * np.sin(a)], axis=1)
    wedge = np.concatenate([[[0.0, 0.0]], arc, [[0.0, 0.0]]])
    return wedge if pose is None else pose @ wedge
