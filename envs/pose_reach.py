"""``PoseReachEnv``: bring the robot (or its camera) to a goal pose with delta commands, in
the pymunk world of ``se2sim.World``.

## Description

A robot in a walled 4 m × 4 m arena (``se2sim.world.WorldConfig``) is moved each step by
one delta command ``Δ``, read in the env's ``frame``: ``T @ Δ`` (body), ``Δ @ T`` (world:
a rotation swings the robot about the world origin, as in the lecture) or the
world-aligned frame at the robot (translate along world axes, turn in place). In free
space the step lands exactly on that group formula; against walls and obstacles pymunk
resolves the contact. The episode ends when the controlled frame (the robot, or the camera
for ``target="camera"``) is within 5 cm and 0.1 rad of the goal.

## Presets (registered by ``import envs``)

| id | frame | target | motion | obstacles | max steps |
| --- | --- | --- | --- | --- | --- |
| ``se2sim/PoseReach-v0`` | body | robot | holonomic | none | 150 |
| ``se2sim/PoseReachWorld-v0`` | world | robot | holonomic | none | 150 |
| ``se2sim/PoseReachAligned-v0`` | aligned | robot | holonomic | none | 150 |
| ``se2sim/CameraReach-v0`` | body (of the camera) | camera | holonomic | none | 150 |
| ``se2sim/PoseReachObstacles-v0`` | body | robot | holonomic | 2 fixed, 2 movable | 200 |
| ``se2sim/Park-v0`` | body | robot | unicycle | none | 200 |

## Action space

``Box(-1, 1, (3,), float32)``: ``a`` scaled by ``action_limits`` (default
``(0.05 m, 0.05 m, 0.1 rad)``) into a twist ``ξ = a ⊙ limits`` for one step, and the
command is ``Δ = Exp(ξ)`` in ``frame`` (for ``a = (0, 0, 1)`` a pure turn by 0.1 rad). For
``motion="unicycle"`` (a differential-drive robot): ``Box(-1, 1, (2,), float32)`` =
``(v, ω)`` scaled by ``action_limits`` (default ``(0.05 m, 0.1 rad)`` per step) and
``Δ = Exp(v, 0, ω)``: an arc, never sideways. Values outside ``[-1, 1]`` are clipped;
a NaN or infinite value, or a wrong shape, is a ``ValueError`` naming the action (and the
episode goes on as if that step had not been asked for).

## Observation space

``Box(float32)`` with finite bounds (``±`` the arena's diagonal plus the camera mount for
positions, ``±1`` for cosines and sines, ``[0, 1]`` for the contact flag):

| index | observation | frame |
| --- | --- | --- |
| 0–3 | goal ``(x, y, cos Δθ, sin Δθ)`` as the actions read it | ``frame`` (*) |
| 4–7 | world: the robot's pose ``(x, y, cos θ, sin θ)`` | world |
| 8–10 | world: ``ξ = Log(G C⁻¹)`` ``(vx, vy, ω)``, the screw that lands ``C`` on ``G`` | world |
| 4–8 | unicycle: ``(ρ, cos α, sin α, cos β, sin β)``, the goal in polar form | robot |
| +0 | obstacles: contact in the last step (0 or 1) | — |
| +1–2 | obstacles: the contact normal (robot → obstacle) | robot |
| +3… | obstacles: each obstacle's centre ``(x, y)``, in config order | robot |

(*) body: ``C⁻¹ G``; aligned: ``(t_G − t_C, r_C⁻¹ r_G)``; world: ``G C⁻¹`` (``C`` the
controlled frame, ``G`` the goal; see ``envs.task``).

Why the world-frame variant needs more: under ``Δ @ T`` the goal offset ``G C⁻¹`` alone
evolves Markov (``E' = E Δ⁻¹``), but the position error ``|t_G − t_C|`` that the reward and
the success test use also depends on where the robot is (a turn swings it about the world
origin by ``|t_C|`` times the angle): without the robot's world pose the same observation
can need different actions. The cost to a learner: a larger observation, and an action
whose translation must be matched to the swing of its own rotation (``|t_C|`` times the
angle, up to 0.28 m a step against a 0.05 m translation limit): the screw that lands the
robot on the goal is far from linear in ``G C⁻¹``. The observation therefore also carries
that screw, ``Log(G C⁻¹)``; with it PPO reaches 95% in about 74 k steps instead of 178 k
(one seed each; ``benchmarks/bench_learn.py`` measures three).

With ``goal_env=True`` the observation is a ``Dict``: ``observation`` (the robot's world
pose ``(x, y, cos θ, sin θ)``, plus the obstacle part), ``achieved_goal`` (the controlled
frame's world pose) and ``desired_goal`` (the goal's), each ``(x, y, cos θ, sin θ)``;
``compute_reward(achieved, desired, info)`` takes batches ``(..., 4)`` as hindsight replay
relabels them.

## Rewards

Dense (default): ``−(d_pos + 0.5 · d_θ)`` per step [m, rad]; sparse: ``−1`` per step, ``0``
on success.

## Starting state

The robot and the goal are drawn from ``self.np_random``: uniform over the arena, heading
uniform, the robot footprint's circle at least 5 cm from every wall and obstacle, the goal
not already reached. ``reset(options={"start": SE2, "goal": SE2})`` sets either instead
(the goal is the controlled frame's goal pose).

## Episode end

``terminated`` on success (``info["is_success"]``); ``truncated`` only by the time limit
(``max_episode_steps`` of the preset).

## Info

``is_success``, ``position_error`` [m], ``heading_error`` [rad], ``contact``,
``substeps`` (0: the world proved the step free and skipped the physics), and the exact
float64 poses ``T_world_robot``, ``T_world_camera``, ``T_world_goal`` (``se2sim.SE2``).

## Rendering

``render_mode="rgb_array"``: an ``(H, W, 3)`` uint8 top view drawn with Pillow (no
display, no window system); ``"human"`` shows the same frames in a matplotlib window.
"""

from __future__ import annotations

import cmath
import math
from typing import Any, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from envs import task
from envs.sampling import free_distance, sample_pose
from se2sim.lie import SE2
from se2sim.motion import Frame, Target
from se2sim.world import StepResult, World, WorldConfig

__all__ = ["HOLONOMIC_LIMITS", "MOTIONS", "UNICYCLE_LIMITS", "PoseReachEnv", "PoseReachGoalEnv"]

MOTIONS = ("holonomic", "unicycle")
HOLONOMIC_LIMITS = (0.05, 0.05, 0.1)  # [m, m, rad] per step
UNICYCLE_LIMITS = (0.05, 0.1)  # [m, rad] per step


class PoseReachEnv(gym.Env[Any, np.ndarray]):
    """Reach a goal pose with delta commands (see the module docstring for the spaces,
    rewards and presets).

    ``frame``: ``"body"``, ``"world"`` or ``"aligned"``; ``target``: ``"robot"`` or
    ``"camera"``; ``obstacles``: use ``WorldConfig()``'s obstacles (default: none);
    ``motion``: ``"holonomic"`` or ``"unicycle"`` (body frame, robot target only);
    ``reward_type``: ``"dense"`` or ``"sparse"``; ``goal_env``: dict observations for
    hindsight replay; ``world_config``: the arena instead (walls required: the observation
    bounds come from it); ``action_limits``: the per-step scale of each action component;
    ``recorder``: an observer of the world (e.g. ``se2sim.record.Recorder``; the goal is
    drawn too).
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}  # noqa: RUF012

    def __new__(cls, *args: Any, **kwargs: Any) -> PoseReachEnv:
        # gymnasium and stable-baselines3 take an env with ``compute_reward`` for a goal env:
        # only the dict-observation form has it
        if kwargs.get("goal_env") and cls is PoseReachEnv:
            cls = PoseReachGoalEnv
        return super().__new__(cls)

    def __init__(self, *, frame: str = "body", target: str = "robot", obstacles: bool = False,
                 motion: str = "holonomic", reward_type: str = "dense",
                 goal_env: bool = False, render_mode: str | None = None,
                 world_config: WorldConfig | None = None,
                 action_limits: tuple[float, ...] | None = None,
                 recorder: Any = None) -> None:
        self.frame = Frame.parse(frame, "frame")
        self.target = Target.parse(target, "target")
        if motion not in MOTIONS:
            raise ValueError(f"motion must be one of {MOTIONS}, got {motion!r}")
        if motion == "unicycle" and (self.frame is not Frame.BODY
                                     or self.target is not Target.ROBOT):
            raise ValueError("motion='unicycle' drives the robot in its body frame: frame "
                             f"must be 'body' and target 'robot', got {frame!r}, {target!r}")
        if reward_type not in task.REWARD_TYPES:
            raise ValueError(f"reward_type must be one of {task.REWARD_TYPES}, "
                             f"got {reward_type!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of "
                             f"{self.metadata['render_modes']}, got {render_mode!r}")
        if world_config is None:
            world_config = WorldConfig() if obstacles else WorldConfig(obstacles=())
        elif not isinstance(world_config, WorldConfig):
            raise ValueError(f"world_config must be a WorldConfig, got "
                             f"{type(world_config).__name__}")
        elif obstacles and not world_config.obstacles:
            raise ValueError("obstacles=True with a world_config that has none: put the "
                             "obstacles in world_config (obstacles=True only picks "
                             "WorldConfig()'s)")
        if not world_config.walls:
            raise ValueError("world_config must have walls: the observation bounds are "
                             "the arena's")
        self.motion = motion
        self.reward_type = reward_type
        self.goal_env = bool(goal_env) or isinstance(self, PoseReachGoalEnv)
        self.render_mode = render_mode
        self.world_config = world_config
        self.action_limits = _checked_limits(action_limits, motion, world_config, self.frame,
                                             self.target is Target.CAMERA)
        self.recorder = recorder
        self._frame_name = self.frame.value
        self._camera = self.target is Target.CAMERA
        self._unicycle = motion == "unicycle"
        self._with_obstacles = bool(world_config.obstacles)
        self._world: World | None = None
        self.T_robot_camera = world_config.camera.mount().T_robot_camera
        self._build_spaces()
        self._goal = SE2.identity()
        self._goal_parts = (1.0 + 0j, 0j)
        self._renderer: Any = None
        self._trail: list[tuple[float, float]] = []
        self._last: StepResult | None = None  # the last step's result

    def __getstate__(self) -> dict[str, Any]:
        """Pickling (and ``copy.deepcopy``) works before the first ``reset`` only: the
        physics world holds Chipmunk's memory, which does not pickle."""
        if self._world is not None:
            raise TypeError("a PoseReachEnv cannot be pickled or deep-copied after reset() "
                            "(its pymunk world does not pickle): copy it before, or make "
                            "a new env with the same kwargs and replay the seed and actions")
        return self.__dict__.copy()

    # -- spaces ---------------------------------------------------------------------------
    def _build_spaces(self) -> None:
        w, h = self.world_config.arena
        # no position in the world, nor any difference of two, is farther than this [m]
        reach = math.hypot(w, h) + 2.0 * abs(complex(self.T_robot_camera._trans))
        pose_low = [-reach, -reach, -1.0, -1.0]
        extra_low: list[float] = []
        if self._with_obstacles:
            extra_low = [0.0, -1.0, -1.0] + [-reach] * (2 * len(self.world_config.obstacles))
        n_act = 2 if self._unicycle else 3
        self.action_space = spaces.Box(-1.0, 1.0, (n_act,), np.float32)
        self._action_shape = (n_act,)
        if self.goal_env:
            obs_low = np.array(pose_low + extra_low, np.float32)
            goal_box = spaces.Box(np.array(pose_low, np.float32), -np.array(pose_low,
                                                                            np.float32))
            obs_high = -obs_low
            if self._with_obstacles:
                obs_high[4] = 1.0  # the contact flag's range is [0, 1]
            self.observation_space: spaces.Space[Any] = spaces.Dict({
                "observation": spaces.Box(obs_low, obs_high, dtype=np.float32),
                "achieved_goal": goal_box,
                "desired_goal": goal_box,
            })
            return
        # in the order ``_observe`` writes them: the goal, the variant's part, the obstacles'
        low, high = list(pose_low), [-v for v in pose_low]
        if self.frame is Frame.WORLD:  # the robot's pose, then the screw (|v| ≤ π/2 |t|)
            twist = [0.5 * math.pi * reach, 0.5 * math.pi * reach, math.pi]
            low += pose_low + [-v for v in twist]
            high += [-v for v in pose_low] + twist
        elif self._unicycle:  # (ρ, cos α, sin α, cos β, sin β)
            low += [0.0, -1.0, -1.0, -1.0, -1.0]
            high += [reach, 1.0, 1.0, 1.0, 1.0]
        if self._with_obstacles:  # contact flag in [0, 1], normal, centres
            low += extra_low
            high += [1.0] + [-v for v in extra_low[1:]]
        low_arr, high_arr = np.array(low, np.float32), np.array(high, np.float32)
        self.observation_space = spaces.Box(low_arr, high_arr, dtype=np.float32)
        self._obs_low, self._obs_high = low_arr, high_arr

    # -- episode --------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        options = options or {}
        unknown = set(options) - {"start", "goal"}
        if unknown:
            raise ValueError(f"options: unknown keys {sorted(unknown)} (allowed: 'start', "
                             "'goal')")
        config, rng = self.world_config, self.np_random
        start = options.get("start")
        if start is None:
            start = sample_pose(config, rng)
        elif not isinstance(start, SE2) or start.shape != ():
            raise ValueError("options['start'] must be a single SE2 pose (T_world_robot)")
        goal = options.get("goal")
        if goal is not None:
            self._check_goal(goal)
        if self._world is None:
            self._world = World(config, recorder=self.recorder, start=start)
        else:
            self._world.reset(start)
        while goal is None:
            T_goal_robot = sample_pose(config, rng)
            goal = T_goal_robot @ self.T_robot_camera if self._camera else T_goal_robot
            d_pos, d_heading = task.errors(*self._controlled_parts(), goal._rot, goal._trans)
            if task.is_success(d_pos, d_heading):
                goal = None  # already there: draw again
        self._goal = goal
        self._goal_parts = (goal._rot, goal._trans)  # (a single pose's: Python complex)
        if self.recorder is not None:
            self.recorder.log_goal(goal)
        self._last = None
        self._trail = [(start.x, start.y)]
        obs, info = self._observe(self._world.pose, False, 0)
        if self.render_mode == "human":
            self.render()
        return obs, info

    def _check_goal(self, goal: Any) -> None:
        """``ValueError`` naming ``options['goal']`` unless it is one finite pose at which
        the robot's origin (for a camera goal: the robot's under it) lies in the free arena
        (not in a wall or an obstacle at its configured pose)."""
        if not isinstance(goal, SE2) or goal.shape != ():
            raise ValueError("options['goal'] must be a single SE2 pose (the controlled "
                             "frame's goal in the world)")
        if not (cmath.isfinite(complex(goal._rot)) and cmath.isfinite(complex(goal._trans))):
            raise ValueError(f"options['goal'] must be finite, got {goal}")
        robot_goal = goal @ self.T_robot_camera.inverse() if self._camera else goal
        if not free_distance(self.world_config, robot_goal.x, robot_goal.y) >= 0.0:
            raise ValueError(f"options['goal'] = {goal} puts the robot's origin in a wall or "
                             "an obstacle, or outside the arena: it cannot be reached")

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        world = self._world
        if world is None:
            raise RuntimeError("call reset() before step()")
        result = world.step(SE2.exp(self._twist(action)), self.frame, self.target)
        self._last = result
        if self.render_mode is not None:  # the trail is only drawn
            t: complex = result.pose._trans  # type: ignore[assignment]
            self._trail.append((t.real, t.imag))
        obs, info = self._observe(result.pose, result.contact, result.substeps)
        reward = task.reward(self.reward_type, info["position_error"], info["heading_error"])
        if self.recorder is not None:  # the viewer's "contact, reward" panel
            self.recorder.log_reward(reward)
        if self.render_mode == "human":
            self.render()
        return obs, reward, info["is_success"], False, info

    def _twist(self, action: Any) -> tuple[float, float, float]:
        """The step's twist ``ξ`` [m, m, rad] for ``action``, clipped to the box;
        ``ValueError`` naming the action for a wrong shape or a non-finite value."""
        shape = self._action_shape
        if type(action) is np.ndarray and action.shape == shape and action.dtype.kind == "f":
            values = action.tolist()
        else:
            if isinstance(action, str) or np.iscomplexobj(action):
                raise ValueError(f"action must be a real numeric array of shape {shape}, "
                                 f"got {action!r}")
            try:
                a = np.asarray(action, dtype=np.float64)
            except (TypeError, ValueError, OverflowError):
                raise ValueError(f"action must be a numeric array of shape {shape}, "
                                 f"got {action!r}") from None
            if a.shape != shape:
                raise ValueError(f"action must have shape {shape}, got {a.shape}")
            values = a.tolist()
        if not (-1.0 <= values[0] <= 1.0 and -1.0 <= values[1] <= 1.0
                and (len(values) == 2 or -1.0 <= values[2] <= 1.0)):  # (false for NaN)
            if not all(map(math.isfinite, values)):
                raise ValueError(f"action must be finite, got {values}")
            values = [-1.0 if v < -1.0 else 1.0 if v > 1.0 else v for v in values]
        if self._unicycle:
            v_limit, w_limit = self.action_limits
            return (values[0] * v_limit, 0.0, values[1] * w_limit)
        x_limit, y_limit, w_limit = self.action_limits
        return (values[0] * x_limit, values[1] * y_limit, values[2] * w_limit)

    # -- what the agent sees --------------------------------------------------------------
    def _controlled_parts(self) -> tuple[complex, complex]:
        assert self._world is not None
        T = self._world.camera_pose if self._camera else self._world.pose
        return cast(complex, T._rot), cast(complex, T._trans)

    def _observe(self, T_world_robot: SE2, contact: bool,
                 substeps: int) -> tuple[Any, dict[str, Any]]:
        """The observation and the info for the robot at ``T_world_robot`` (one pass)."""
        # a single pose's parts are Python complex numbers (no typing.cast: a hot path)
        r_robot: complex = T_world_robot._rot  # type: ignore[assignment]
        t_robot: complex = T_world_robot._trans  # type: ignore[assignment]
        T_world_camera = T_world_robot @ self.T_robot_camera
        if self._camera:
            r, t = T_world_camera._rot, T_world_camera._trans  # type: ignore[assignment]
        else:
            r, t = r_robot, t_robot
        gr, gt = self._goal_parts
        d_pos, d_heading = task.errors(r, t, gr, gt)
        info = {
            "is_success": bool(task.is_success(d_pos, d_heading)),
            "position_error": d_pos,
            "heading_error": d_heading,
            "contact": contact,
            "substeps": substeps,
            "T_world_robot": T_world_robot,
            "T_world_camera": T_world_camera,
            "T_world_goal": self._goal,
        }
        extra = self._obstacle_part(r_robot, t_robot) if self._with_obstacles else []
        if self.goal_env:
            return {
                "observation": np.array([t_robot.real, t_robot.imag, r_robot.real,
                                         r_robot.imag, *extra], np.float32),
                "achieved_goal": np.array([t.real, t.imag, r.real, r.imag], np.float32),
                "desired_goal": np.array([gt.real, gt.imag, gr.real, gr.imag], np.float32),
            }, info
        er, et = task.goal_in_frame(self._frame_name, r, t, gr, gt)
        values = [et.real, et.imag, er.real, er.imag]
        if self.frame is Frame.WORLD:
            values += [t_robot.real, t_robot.imag, r_robot.real, r_robot.imag]
            values += SE2._make(er, et).log().tolist()
        elif self._unicycle:
            rho, bearing, beta = task.polar(er, et)
            values += [rho, bearing.real, bearing.imag, beta.real, beta.imag]
        if extra:
            return np.clip(np.array(values + extra, np.float32), self._obs_low,
                           self._obs_high), info
        return np.array(values, np.float32), info

    def _obstacle_part(self, r_robot: complex, t_robot: complex) -> list[float]:
        """Contact flag, contact normal and the obstacles' centres, in the robot frame."""
        assert self._world is not None
        r_inv = r_robot.conjugate()
        last = self._last
        if last is not None and last.contact:
            n = r_inv * complex(*last.contact_normal.tolist())
            out = [1.0, n.real, n.imag]
        else:
            out = [0.0, 0.0, 0.0]
        movable = iter(self._world.obstacle_poses().translation.tolist())
        for ob in self.world_config.obstacles:
            x, y = next(movable) if ob.movable else (ob.x, ob.y)
            p = r_inv * (complex(x, y) - t_robot)
            out += [p.real, p.imag]
        return out

    # -- rendering ------------------------------------------------------------------------
    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode: pass "
                            "render_mode='rgb_array' or 'human' to gym.make")
            return None
        if self._world is None:
            raise RuntimeError("call reset() before render()")
        from envs.render import Renderer  # Pillow, only when drawn

        if self._renderer is None:
            self._renderer = Renderer(self.world_config)
        frame = self._renderer.draw(self._world.pose, self._world.camera_pose, self._goal,
                                    self._trail, self._world.obstacle_poses(),
                                    bool(self._last is not None and self._last.contact))
        if self.render_mode == "human":
            self._renderer.show(frame, self.metadata["render_fps"])
            return None
        return frame

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class PoseReachGoalEnv(PoseReachEnv):
    """``PoseReachEnv(goal_env=True)``: dict observations and ``compute_reward`` for
    hindsight experience replay (what ``PoseReachEnv(..., goal_env=True)`` returns)."""

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """As ``PoseReachEnv.step``, with the reward and the success that
        ``compute_reward`` sees in the observation's float32 goal vectors (hindsight replay
        relabels with them): they differ from the float64 ones by float32 rounding
        (< 1e-6), which decides only a step within that of the thresholds."""
        obs, _, _, truncated, info = super().step(action)
        r, t = task.pose_parts(obs["achieved_goal"])
        r_goal, t_goal = task.pose_parts(obs["desired_goal"])
        d_pos, d_heading = task.errors(r, t, r_goal, t_goal)
        success = bool(task.is_success(d_pos, d_heading))
        info["is_success"] = success
        return obs, float(task.reward(self.reward_type, d_pos, d_heading)), success, \
            truncated, info

    def compute_reward(self, achieved_goal: Any, desired_goal: Any, info: Any) -> Any:
        """The reward for achieved and desired goals ``(..., 4)`` = ``(x, y, cos θ, sin θ)``
        (batches as hindsight replay relabels them; ``info`` is not used): float64 of
        shape ``(...)``."""
        r, t = task.pose_parts(achieved_goal)
        r_goal, t_goal = task.pose_parts(desired_goal)
        d_pos, d_heading = task.errors(r, t, r_goal, t_goal)
        return task.reward(self.reward_type, d_pos, d_heading)


def _checked_limits(limits: tuple[float, ...] | None, motion: str, config: WorldConfig,
                    frame: Frame, camera: bool) -> tuple[float, ...]:
    """The per-step action scale, checked against the world's delta limits."""
    default = UNICYCLE_LIMITS if motion == "unicycle" else HOLONOMIC_LIMITS
    if limits is None:
        limits = default
    units = "(v [m], ω [rad]) per step" if motion == "unicycle" else \
        "(x [m], y [m], θ [rad]) per step"
    try:
        values = tuple(float(v) for v in limits)
    except (TypeError, ValueError):
        values = ()
    if len(values) != len(default) or not all(math.isfinite(v) and v > 0 for v in values):
        raise ValueError(f"action_limits must be {len(default)} positive finite numbers "
                         f"{units}, got {limits!r}")
    translation = math.hypot(*values[:-1]) if motion == "holonomic" else values[0]
    if translation > config.max_delta_translation or values[-1] > config.max_delta_rotation:
        raise ValueError(f"action_limits {values} exceed the world's per-step limits "
                         f"(max_delta_translation {config.max_delta_translation} m, "
                         f"max_delta_rotation {config.max_delta_rotation} rad)")
    # The farthest a point of the robot can travel in one step (``World.step`` refuses more
    # than max_step_travel): the arc of the translation, plus the turn's sweep of every
    # point out to the robot's radius, the camera mount and, in the world frame, the
    # farthest the robot can be from the world origin (a turn swings it about it).
    turn = values[-1]
    a = 0.5 * turn
    mount = abs(complex(config.camera.mount().T_robot_camera._trans))
    lever = config.robot.radius + (mount if camera else 0.0)
    if frame is Frame.WORLD:
        lever += 0.5 * math.hypot(*config.arena) + mount
    travel = translation * (a / math.sin(a)) + turn * lever
    if travel > config.max_step_travel:
        raise ValueError(f"action_limits {values}: a step at the limits may move a point of "
                         f"the robot {travel:.3g} m, more than the world's max_step_travel "
                         f"{config.max_step_travel} m")
    return values
