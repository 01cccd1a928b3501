"""Running one task's episodes (in a Ray worker, or serially in the driver: the same code).

An env sweep runs ``envs.controller.run_episode`` on ``gym.make(env_id, world_config=...,
frame=...)``, through a wrapper that tallies the steps with contact and keeps the last
observation and ``info``, with ``ScriptedController`` or a saved model (loaded once per task
by ``envs.train.load_model``: its deterministic action on the observation). A ``reach``
scenario sweep drives ``scenarios.reach.reach`` to three goals drawn by
``random_goals(episode seed)``; an episode fails when a goal is not reached in time or the
robot touches anything.

With a ``record_dir``, each episode is also recorded by an ``se2sim.record.Recorder`` of its
own to ``record_dir / tasks.recording_name(cell, episode)`` (written under a temporary name
and renamed when complete; the cell, episode and seed as recording properties): an env
episode then runs on an env made for it (``recorder=``), a scenario episode on the task's
world with the recorder beside the tally. Either way the episode is the same: the rows do
not change (tests check it bit for bit).
"""

from __future__ import annotations

import contextlib
import json
import os
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from se2sim.sweep.spec import Cell, SweepSpec, jsonable
from se2sim.sweep.tasks import Task, episode_seed, recording_name

__all__ = ["RESULT_COLUMNS", "WALL_COLUMNS", "make_env", "run_task", "world_config"]

#: The result columns after the swept parameters, in order (units: steps are control steps,
#: errors in m and rad, wall time in s).
RESULT_COLUMNS = ("seed", "episode_seed", "success", "steps", "contacts",
                  "final_position_error", "final_heading_error", "wall_episode_s")
#: The columns that measure wall-clock time: they differ between runs, all others are
#: equal bit for bit.
WALL_COLUMNS = ("wall_episode_s",)


def world_config(spec_env: str | None, cell: Cell) -> Any:
    """The ``WorldConfig`` of ``cell``: an env's default world (the preset's obstacles or
    none) with the cell's overrides; for a scenario, ``WorldConfig()`` with them."""
    from se2sim.world import WorldConfig

    base = WorldConfig()
    if spec_env is not None:
        import envs

        if not envs.PRESETS[spec_env][0].get("obstacles"):
            base = WorldConfig(obstacles=())
    return base.replace(**dict(cell.world)) if cell.world else base


def make_env(env_id: str, cell: Cell, recorder: Any = None) -> Any:
    """``gym.make(env_id)`` with the cell's world (and frame, when the grid sweeps it), and
    ``recorder`` (an observer of its world) if given."""
    import gymnasium as gym

    import envs  # noqa: F401  (registers the presets)

    kwargs: dict[str, Any] = {"world_config": world_config(env_id, cell)}
    if recorder is not None:
        kwargs["recorder"] = recorder
    if cell.frame is not None:
        kwargs["frame"] = cell.frame
    return gym.make(env_id, **kwargs)


def run_task(spec: SweepSpec, task: Task, crash_marker: str | None = None,
             record_dir: str | None = None) -> dict[str, list]:
    """The result rows of ``task``'s episodes, as columns: ``cell``, ``chunk``, ``episode``,
    the swept parameters (``Cell.params``), then ``RESULT_COLUMNS``; each episode recorded
    under ``record_dir`` too when given (see the module docstring).

    ``crash_marker`` is a fault-injection hook for tests: the first task to create that file
    kills its own worker process half-way (``os._exit``), as a lost node would.
    """
    run_one = _env_runner(spec, task.cell) if spec.env is not None else _reach_runner(task.cell)
    rows: dict[str, list] = {"cell": [], "chunk": [], "episode": []}
    params = task.cell.params
    for name in params:
        rows[name] = []
    for name in RESULT_COLUMNS:
        rows.setdefault(name, [])
    for k in range(task.count):
        if crash_marker is not None and k == task.count // 2 and _claim(crash_marker):
            os._exit(1)
        episode = task.first + k
        seed = episode_seed(task.cell.seed, episode)
        start = time.perf_counter()
        if record_dir is None:
            success, steps, contacts, d_pos, d_heading = run_one(seed, None)
        else:
            with _recording(spec, task.cell, episode, seed, record_dir) as rec:
                success, steps, contacts, d_pos, d_heading = run_one(seed, rec)
        wall = time.perf_counter() - start
        values = {"cell": task.cell.index, "chunk": task.chunk, "episode": episode, **params,
                  "episode_seed": seed, "success": success, "steps": steps,
                  "contacts": contacts, "final_position_error": d_pos,
                  "final_heading_error": d_heading, "wall_episode_s": wall}
        for name, value in values.items():
            rows[name].append(value)
    return rows


def _claim(path: str) -> bool:
    """Create ``path`` if it is not there; whether this call created it."""
    try:
        os.close(os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
    except FileExistsError:
        return False
    return True


@contextlib.contextmanager
def _recording(spec: SweepSpec, cell: Cell, episode: int, seed: int,
               record_dir: str) -> Iterator[Any]:
    """A ``Recorder`` of one episode, to a temporary file renamed to its place once closed
    (a worker killed mid-episode leaves no file under the final name; its retry rewrites)."""
    from se2sim.record import Recorder

    path = Path(record_dir) / recording_name(cell.index, episode)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    name = (spec.env or spec.scenario or "sweep").split("/")[-1]
    properties = {"sweep_cell": str(cell.index), "sweep_episode": str(episode),
                  "sweep_episode_seed": str(seed),
                  "sweep_params": json.dumps(cell.params, default=jsonable),
                  "sweep_controller": spec.controller}
    try:
        with Recorder(name, path=tmp, properties=properties) as rec:
            yield rec
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


Episode = tuple[bool, int, int, float, float]


def _env_runner(spec: SweepSpec, cell: Cell) -> Any:
    """``(seed, recorder or None) → (success, steps, contact steps, final position [m] and
    heading [rad] errors)``: without a recorder on one env made for ``cell`` (reused by the
    task's episodes), with one on an env made for the episode."""
    import gymnasium as gym

    from envs.controller import ScriptedController, run_episode

    class Tally(gym.Wrapper):  # type: ignore[type-arg]
        """Counts the steps with contact and keeps the last observation and info."""

        contacts = 0
        obs: Any = None
        info: dict[str, Any] = {}  # noqa: RUF012

        def reset(self, **kwargs: Any) -> Any:
            self.contacts = 0
            self.obs, self.info = self.env.reset(**kwargs)
            return self.obs, self.info

        def step(self, action: Any) -> Any:
            self.obs, reward, terminated, truncated, self.info = self.env.step(action)
            self.contacts += bool(self.info["contact"])
            return self.obs, reward, terminated, truncated, self.info

    assert spec.env is not None
    env_id = spec.env
    model = None
    if spec.model is not None:
        from envs import train

        model = train.load_model(spec.model, spec.algo)[0]  # once per task (one torch thread)

    def driven(recorder: Any) -> tuple[Any, Any]:
        """An env for ``cell`` (with ``recorder``) and its controller ``info → action``."""
        env = Tally(make_env(env_id, cell, recorder))
        if model is None:
            return env, ScriptedController(env)
        return env, lambda _info: model.predict(env.obs, deterministic=True)[0]

    shared = driven(None)

    def run(seed: int, recorder: Any) -> Episode:
        env, controller = shared if recorder is None else driven(recorder)
        success, steps = run_episode(env, controller, seed)
        info = env.info
        if recorder is not None:
            env.close()
        return (success, steps, env.contacts, float(info["position_error"]),
                float(info["heading_error"]))

    return run


def _reach_runner(cell: Cell) -> Any:
    """As ``_env_runner``, for the ``reach`` scenario (errors to the last goal)."""
    from scenarios import reach
    from se2sim.motion import Frame
    from se2sim.world import World

    config = world_config(None, cell)
    frame = Frame(cell.frame or "body")

    class Tally:
        steps = 0
        contacts = 0

        def on_reset(self, start: Any) -> None:
            self.steps = self.contacts = 0

        def on_step(self, result: Any) -> None:
            self.steps += 1
            self.contacts += bool(result.contact)

    class Both:
        """The tally and a recorder, watching the same world."""

        def __init__(self, recorder: Any) -> None:
            self.recorder = recorder

        def on_reset(self, start: Any) -> None:
            tally.on_reset(start)
            self.recorder.on_reset(start)

        def on_step(self, result: Any) -> None:
            tally.on_step(result)
            self.recorder.on_step(result)

    tally = Tally()
    world = World(config, recorder=tally)

    def run(seed: int, recorder: Any) -> Episode:
        goals = reach.random_goals(seed, config)
        world.recorder = tally if recorder is None else Both(recorder)
        try:
            reach.reach(world, goals, frame, recorder)
            success = True
        except RuntimeError:
            success = False
        finally:
            world.recorder = tally
        d_pos, d_heading = reach.errors(world.pose, goals[-1])
        return success, tally.steps, tally.contacts, d_pos, d_heading

    return run
