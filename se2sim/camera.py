"""A camera frame mounted on the robot, and landmarks seen from it (pure math).

The camera looks along its own +x axis. ``T_robot_camera`` places it on the robot; the
lecture's mount is ``trans(0.1, 0)``: 10 cm ahead of the robot origin, same heading.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from se2sim.lie import SE2


@dataclass(frozen=True)
class Observation:
    """Landmarks in the camera frame.

    ``points_camera``: ``(M, 2)`` [m], ``p_camera = T_world_camera⁻¹ @ p_world``;
    ``visible``: ``(M,)`` bool, inside the field of view and within range;
    ``bearing``: ``(M,)`` [rad] angle from the camera's +x axis; ``distance``: ``(M,)`` [m].
    """

    points_camera: np.ndarray
    visible: np.ndarray
    bearing: np.ndarray
    distance: np.ndarray


@dataclass(frozen=True)
class CameraMount:
    """A camera rigidly mounted on the robot.

    ``T_robot_camera``: camera pose in the robot frame; ``fov``: full horizontal field of
    view [rad], in (0, 2π]; ``max_range``: how far it sees [m], > 0.
    """

    T_robot_camera: SE2 = field(default_factory=lambda: SE2.trans(0.1, 0.0))
    fov: float = math.radians(90.0)
    max_range: float = 2.0

    def __post_init__(self) -> None:
        if not isinstance(self.T_robot_camera, SE2) or self.T_robot_camera.shape != ():
            raise ValueError("T_robot_camera must be a single SE2 pose")
        if not (0.0 < self.fov <= 2.0 * math.pi):
            raise ValueError(f"fov must be in (0, 2π] rad, got {self.fov}")
        if not (self.max_range > 0.0 and math.isfinite(self.max_range)):
            raise ValueError(
                f"max_range must be a positive finite distance [m], got {self.max_range}"
            )

    def camera_pose(self, T_world_robot: SE2) -> SE2:
        """``T_world_camera = T_world_robot @ T_robot_camera``."""
        return T_world_robot @ self.T_robot_camera

    def observe(self, T_world_robot: SE2, landmarks_world: Any) -> Observation:
        """Landmarks ``(M, 2)`` [m] in the world, as seen from the camera of a robot at
        ``T_world_robot``."""
        p_world = _landmarks(landmarks_world)
        p_camera = self.camera_pose(T_world_robot).inverse() @ p_world
        distance = np.hypot(p_camera[:, 0], p_camera[:, 1])
        bearing = np.arctan2(p_camera[:, 1], p_camera[:, 0])
        visible = (np.abs(bearing) <= 0.5 * self.fov) & (distance <= self.max_range)
        return Observation(p_camera, visible, bearing, distance)

    def visible(self, T_world_robot: SE2, landmarks_world: Any) -> np.ndarray:
        """Visibility of landmarks ``(M, 2)`` from robots ``T_world_robot`` of any shape:
        a bool array ``(*T_world_robot.shape, M)`` (broadcasts like ``observe``)."""
        p_world = _landmarks(landmarks_world)
        T_camera_world = self.camera_pose(T_world_robot).inverse()
        if T_camera_world.shape:
            T_camera_world = T_camera_world[..., None]  # broadcast against the M landmarks
        p_camera = T_camera_world @ p_world
        distance = np.hypot(p_camera[..., 0], p_camera[..., 1])
        bearing = np.arctan2(p_camera[..., 1], p_camera[..., 0])
        return (np.abs(bearing) <= 0.5 * self.fov) & (distance <= self.max_range)

    def to_world(self, T_world_robot: SE2, points_camera: Any) -> np.ndarray:
        """Points ``(..., 2)`` given in the camera frame, in world coordinates:
        ``v_world = T_world_camera @ v_camera``."""
        return self.camera_pose(T_world_robot) @ np.asarray(points_camera, dtype=np.float64)


def _landmarks(landmarks_world: Any) -> np.ndarray:
    """Landmarks as a finite ``(M, 2)`` array; ``ValueError`` naming the rule otherwise."""
    p = np.asarray(landmarks_world, dtype=np.float64)
    if p.ndim == 1 and p.shape == (2,):
        p = p[None]
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"landmarks_world must have shape (M, 2), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("landmarks_world must be finite")
    return p
