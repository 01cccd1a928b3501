"""Gymnasium environments built on se2sim (world + motion); se2sim never imports them.

``import envs`` registers the pose-reaching presets (idempotent), so that both
``gym.make("se2sim/PoseReach-v0")`` after ``import envs`` and
``gym.make("envs:se2sim/PoseReach-v0")`` work; ``gym.make_vec(id, num_envs=N)`` gives the
natively batched, physics-free ``envs.vector.PoseReachVectorEnv``. See
``envs.pose_reach`` for the spaces, rewards and the table of presets.
"""

from __future__ import annotations

from typing import Any

from gymnasium.envs.registration import register, registry

from envs.pose_reach import PoseReachEnv

__all__ = ["PRESETS", "PoseReachEnv"]

#: id → (constructor kwargs, max_episode_steps)
PRESETS: dict[str, tuple[dict[str, Any], int]] = {
    "se2sim/PoseReach-v0": ({"frame": "body"}, 150),
    "se2sim/PoseReachWorld-v0": ({"frame": "world"}, 150),
    "se2sim/PoseReachAligned-v0": ({"frame": "aligned"}, 150),
    "se2sim/CameraReach-v0": ({"frame": "body", "target": "camera"}, 150),
    "se2sim/PoseReachObstacles-v0": ({"frame": "body", "obstacles": True}, 200),
    "se2sim/Park-v0": ({"frame": "body", "motion": "unicycle"}, 200),
}


def _register() -> None:
    for env_id, (kwargs, steps) in PRESETS.items():
        if env_id in registry:
            continue
        register(id=env_id, entry_point="envs.pose_reach:PoseReachEnv",
                 vector_entry_point="envs.vector:PoseReachVectorEnv",
                 max_episode_steps=steps, kwargs=dict(kwargs))


_register()
