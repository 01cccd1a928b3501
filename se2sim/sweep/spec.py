"""The sweep spec: what runs, over which grid, how many episodes per cell (read from TOML).

A spec file::

    [run]
    env = "se2sim/PoseReachWorld-v0"   # a gymnasium id of envs.PRESETS, or scenario = "reach"
    controller = "scripted"            # envs.controller.ScriptedController, or
                                       # "model:PATH" (a saved model, env runs; below)
    episodes = 20                      # per cell, ≥ 1
    chunk = 10                         # episodes per Ray task, ≥ 1 (default: all of a cell)

    [world]                            # WorldConfig keys set in every cell (optional)
    obstacles = []

    [grid]                             # the cells: every combination of these lists
    seeds = [0, 1, 2]                  # required: non-negative integers
    frame = ["world", "body"]          # optional: the delta frame
    world.arena = [[2.0, 2.0], [3.0, 3.0]]   # optional: a list of values per WorldConfig key

``controller = "model:PATH"`` runs a stable-baselines3 ``.zip`` written by ``se2sim train``
(extra ``rl``), its deterministic action on the env's observation: ``PATH`` is read relative
to the current folder (kept absolute, with the file's SHA-256 in ``sweep.json``, so that
``--resume`` refuses another model's results), the algorithm comes from
``run.algo = "ppo"|"sac"`` if given, else from the side file that ``se2sim train`` writes
beside the model: PATH with ``.json`` in place of its suffix (``m.json`` for ``m.zip``).
The driver loads the model once to check it (it loads, and its observation and action
shapes are those of every cell's env: the box bounds may differ, as they follow the
arena); each Ray task loads it once for its episodes, one torch thread. On
a cluster, PATH must be readable on every node (a shared folder).

Everything is checked by ``parse_spec`` before any worker starts: a mistake is a
``SpecError`` (a ``ValueError``) of one line that names the key, e.g.
``grid.seeds[1] must be an integer ≥ 0, got -3`` or
``grid.world.arena = [0.0, 2.0]: config.arena[0] must be in [0.001, 10000] m, got 0.0``
or ``run.controller = 'model:m.zip': model m.zip: no such file``; every distinct world of the
grid is built (its env made and reset once), so that a world the physics refuses (an
obstacle outside a small arena) is refused here, not in a worker.
"""

from __future__ import annotations

import itertools
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = [
    "FRAMES", "MODEL_PREFIX", "SCENARIOS", "Cell", "SpecError", "SweepSpec", "jsonable",
    "load_spec", "parse_spec",
]

#: The delta frames a grid may sweep.
FRAMES = ("body", "world", "aligned")
#: The scenarios a sweep may run (those whose episodes take a seed and can fail).
SCENARIOS = ("reach",)
_RUN_KEYS = ("env", "scenario", "controller", "algo", "episodes", "chunk")
MODEL_PREFIX = "model:"  # controller = "model:PATH"
_TOP_KEYS = ("run", "world", "grid")
_GRID_KEYS = ("seeds", "frame", "world")
_MAX_CELLS = 1_000_000
_MAX_EPISODES = 10**9


class SpecError(ValueError):
    """A malformed sweep spec: one line naming the key."""


@dataclass(frozen=True)
class Cell:
    """One point of the grid: ``index`` (its place in the grid's order, the ``cell`` column),
    ``seed`` (the grid seed its episode seeds derive from), ``frame`` (``None``: the env's
    own), ``fixed`` (the ``[world]`` WorldConfig overrides) and ``axes`` (this cell's values
    of the swept WorldConfig keys), values as normalised by ``WorldConfig``."""

    index: int
    seed: int
    frame: str | None
    fixed: tuple[tuple[str, Any], ...]
    axes: tuple[tuple[str, Any], ...]

    @property
    def world(self) -> tuple[tuple[str, Any], ...]:
        """Every WorldConfig override of this cell: the fixed ones, then the swept ones."""
        return self.fixed + self.axes

    @property
    def params(self) -> dict[str, Any]:
        """The swept parameters of this cell, by column name (``world.arena``, ``frame``,
        ``seed``)."""
        out: dict[str, Any] = {f"world.{key}": value for key, value in self.axes}
        if self.frame is not None:
            out["frame"] = self.frame
        out["seed"] = self.seed
        return out


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep (see the module docstring): ``env`` or ``scenario`` (one is
    ``None``), ``controller``, ``episodes`` per cell, ``chunk`` episodes per task,
    ``world`` (fixed WorldConfig overrides), the grid axes ``seeds``, ``frames``
    (empty: not swept) and ``world_axes`` (key → the values, in the file's order); for
    ``controller = "model:PATH"``: ``model`` (the absolute path), ``algo`` (``None``: the
    side file's) and ``model_sha256``."""

    env: str | None
    scenario: str | None
    controller: str
    episodes: int
    chunk: int
    world: tuple[tuple[str, Any], ...]
    seeds: tuple[int, ...]
    frames: tuple[str, ...]
    world_axes: tuple[tuple[str, tuple[Any, ...]], ...]
    source: str = "spec"
    model: str | None = None
    algo: str | None = None
    model_sha256: str | None = None

    @property
    def swept(self) -> list[str]:
        """The swept parameter columns besides ``seed``: ``world.KEY`` ..., then ``frame``."""
        return [f"world.{key}" for key, _ in self.world_axes] + (["frame"] if self.frames
                                                                 else [])

    def cells(self) -> list[Cell]:
        """Every cell, in the grid's order: world axes (file order), then frame, then seed
        varying fastest."""
        frames: tuple[str | None, ...] = self.frames or (None,)
        values = [vals for _, vals in self.world_axes]
        keys = [key for key, _ in self.world_axes]
        out: list[Cell] = []
        for combo in itertools.product(*values, frames, self.seeds):
            *world_values, frame, seed = combo
            axes = tuple(zip(keys, world_values, strict=True))
            out.append(Cell(len(out), seed, frame, self.world, axes))
        return out

    def to_json(self) -> str:
        """A canonical text of the spec (what ``--resume`` compares with the one in --out)."""
        data: dict[str, Any] = {
            "env": self.env, "scenario": self.scenario, "controller": self.controller,
            "episodes": self.episodes, "chunk": self.chunk, "world": self.world,
            "seeds": self.seeds, "frames": self.frames, "world_axes": self.world_axes,
        }
        if self.model is not None:  # (absent for the scripted controller, as before)
            data |= {"model": self.model, "algo": self.algo, "model_sha256": self.model_sha256}
        return json.dumps(data, sort_keys=True, default=jsonable)


def load_spec(path: str | Path) -> SweepSpec:
    """The spec in TOML file ``path``; ``SpecError`` starting with the path for a bad one,
    ``OSError`` if it cannot be read."""
    path = Path(path)
    raw = path.read_bytes()
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as err:
        raise SpecError(f"{path} is not UTF-8 text (byte {err.start}: "
                        f"{raw[err.start:err.start + 1]!r})") from None
    except tomllib.TOMLDecodeError as err:
        raise SpecError(f"{path} is not valid TOML: {err}") from None
    try:
        return parse_spec(data, source=str(path))
    except SpecError as err:
        raise SpecError(f"{path}: {err}") from None


def parse_spec(data: dict[str, Any], source: str = "spec") -> SweepSpec:
    """``data`` (as read from TOML) checked and normalised; ``SpecError`` naming the key."""
    _known(data, _TOP_KEYS, "")
    run = _table(data, "run", required=True)
    _known(run, _RUN_KEYS, "run.")
    env, scenario = run.get("env"), run.get("scenario")
    if (env is None) == (scenario is None):
        raise SpecError("run: give exactly one of run.env (an env id) and run.scenario")
    if env is not None:
        env = _env_id(env)
    else:
        if scenario not in SCENARIOS:
            raise SpecError(f"run.scenario must be one of {list(SCENARIOS)}, got {scenario!r}")
    controller = run.get("controller", "scripted")
    if not isinstance(controller, str) or not (
            controller == "scripted" or (controller.startswith(MODEL_PREFIX)
                                         and len(controller) > len(MODEL_PREFIX))):
        raise SpecError(f"run.controller must be 'scripted' (envs.controller."
                        f"ScriptedController) or 'model:PATH' (a .zip written by se2sim "
                        f"train), got {controller!r}")
    model, loaded = _model_ref(run, controller, env)
    episodes = _integer(run.get("episodes", 1), "run.episodes", 1, _MAX_EPISODES)
    chunk = _integer(run.get("chunk", episodes), "run.chunk", 1, _MAX_EPISODES)
    world = _table(data, "world", required=False)
    grid = _table(data, "grid", required=True)
    _known(grid, _GRID_KEYS, "grid.")
    if "seeds" not in grid:
        raise SpecError("grid.seeds is missing: a list of non-negative integers")
    seeds = tuple(_integer(s, f"grid.seeds[{i}]", 0, 2**63 - 1)
                  for i, s in enumerate(_list(grid["seeds"], "grid.seeds")))
    if len(set(seeds)) != len(seeds):
        raise SpecError(f"grid.seeds must not repeat a seed, got {list(seeds)}")
    frames = tuple(_list(grid["frame"], "grid.frame")) if "frame" in grid else ()
    for i, f in enumerate(frames):
        if f not in FRAMES:
            raise SpecError(f"grid.frame[{i}] must be one of {list(FRAMES)}, got {f!r}")
    if len(set(frames)) != len(frames):
        raise SpecError(f"grid.frame must not repeat a frame, got {list(frames)}")
    if scenario is not None and frames and "aligned" in frames:
        raise SpecError("grid.frame: the reach scenario drives 'body' or 'world' deltas, "
                        "not 'aligned'")
    axes_table = grid.get("world", {})
    if not isinstance(axes_table, dict):
        raise SpecError(f"grid.world must be a table of lists (world.KEY = [...]), got "
                        f"{axes_table!r}")
    for key in axes_table:
        if key in world:
            raise SpecError(f"grid.world.{key} is also set in [world]: give it in one place")
    world_axes = [(key, tuple(_list(vals, f"grid.world.{key}")))
                  for key, vals in axes_table.items()]
    n_cells = len(seeds) * max(1, len(frames)) * math.prod(len(v) for _, v in world_axes)
    if n_cells > _MAX_CELLS:
        raise SpecError(f"grid: {n_cells} cells, more than {_MAX_CELLS}")
    fixed, normalised_axes = _check_worlds(dict(world), world_axes)
    spec = SweepSpec(env, scenario, controller, episodes, chunk, fixed, seeds, frames,
                     normalised_axes, source, *model)
    _check_envs(spec, loaded)
    return spec


# -- checks ----------------------------------------------------------------------------------
def _known(table: dict[str, Any], keys: tuple[str, ...], where: str) -> None:
    unknown = sorted(set(table) - set(keys))
    if unknown:
        raise SpecError(f"{where}{unknown[0]} is not a key here (known: {', '.join(keys)})")


def _table(data: dict[str, Any], key: str, required: bool) -> dict[str, Any]:
    if key not in data:
        if required:
            raise SpecError(f"[{key}] is missing")
        return {}
    value = data[key]
    if not isinstance(value, dict):
        raise SpecError(f"{key} must be a table ([{key}]), got {value!r}")
    return value


def _list(value: Any, key: str) -> list[Any]:
    if not isinstance(value, list) or not value:
        raise SpecError(f"{key} must be a non-empty list, got {value!r}")
    return value


def _integer(value: Any, key: str, low: int, high: int) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or not low <= value <= high:
        raise SpecError(f"{key} must be an integer in [{low}, {high}], got {value!r}")
    return value


def _env_id(env: Any) -> str:
    import envs

    if not isinstance(env, str) or env not in envs.PRESETS:
        raise SpecError(f"run.env must be one of {', '.join(envs.PRESETS)}, got {env!r}")
    return env


def _check_worlds(world: dict[str, Any], axes: list[tuple[str, tuple[Any, ...]]]
                  ) -> tuple[tuple[tuple[str, Any], ...],
                             tuple[tuple[str, tuple[Any, ...]], ...]]:
    """Every world of the grid built once (``WorldConfig`` checks each value); the values
    back as it normalises them (floats, tuples)."""
    from se2sim.world import WorldConfig

    try:
        base = WorldConfig.from_dict(world)
    except ValueError as err:
        raise SpecError(f"world: {err}") from None
    fixed = tuple((key, getattr(base, key)) for key in world)
    normalised: list[tuple[str, tuple[Any, ...]]] = [
        (key, tuple(_one_world(world, key, v) for v in vals)) for key, vals in axes]
    for combo in itertools.product(*(vals for _, vals in normalised)):
        overrides = dict(world) | {k: v for (k, _), v in zip(normalised, combo, strict=True)}
        try:
            WorldConfig.from_dict(_plain(overrides))
        except ValueError as err:
            where = ", ".join(f"grid.world.{k} = {_show(v)}"
                              for (k, _), v in zip(normalised, combo, strict=True))
            raise SpecError(f"{where}: {err}") from None
    return fixed, tuple(normalised)


def _one_world(world: dict[str, Any], key: str, value: Any) -> Any:
    """``value`` of WorldConfig key ``key`` checked alone (with ``world``) and normalised."""
    from se2sim.world import WorldConfig

    try:
        config = WorldConfig.from_dict(dict(world) | {key: value})
    except ValueError as err:
        raise SpecError(f"grid.world.{key} = {_show(value)}: {err}") from None
    return getattr(config, key)


def _plain(overrides: dict[str, Any]) -> dict[str, Any]:
    """Overrides as ``WorldConfig.from_dict`` reads them (normalised dataclass values, e.g.
    obstacles, back to dicts)."""
    import dataclasses

    def plain(v: Any) -> Any:
        if dataclasses.is_dataclass(v) and not isinstance(v, type):
            return dataclasses.asdict(v)
        if isinstance(v, (list, tuple)):
            return [plain(e) for e in v]
        return v

    return {k: plain(v) for k, v in overrides.items()}


def jsonable(value: Any) -> Any:
    """``json.dumps``'s ``default`` for spec values: a dataclass (an ``Obstacle``) as its
    dict, anything else iterable as a list."""
    import dataclasses

    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return dataclasses.asdict(value)
    return list(value)


def _show(value: Any) -> str:
    text = json.dumps(value, default=jsonable)
    return text if len(text) <= 60 else text[:57] + "..."


def _model_ref(run: dict[str, Any], controller: str, env: str | None
               ) -> tuple[tuple[str | None, str | None, str | None], Any]:
    """``((model path, algo, sha256), (the model, the env id it was trained on))`` of
    ``controller = "model:PATH"``, loaded here once to check it (``None`` for the scripted
    controller)."""
    algo = run.get("algo")
    if not controller.startswith(MODEL_PREFIX):
        if algo is not None:
            raise SpecError("run.algo is only for controller = 'model:PATH'")
        return (None, None, None), None
    if env is None:
        raise SpecError(f"run.controller = {controller!r}: a model drives an env "
                        "(run.env), not a scenario")
    if algo is not None and algo not in ("ppo", "sac"):
        raise SpecError(f"run.algo must be 'ppo' or 'sac', got {algo!r}")
    path = Path(controller.removeprefix(MODEL_PREFIX)).expanduser().absolute()
    loaded = _load_model(controller, str(path), algo)
    import hashlib

    try:
        digest = hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError as err:
        raise SpecError(f"run.controller = {controller!r}: cannot read {path}: "
                        f"{err.strerror or err}") from None
    return (str(path), algo, digest), loaded


def _load_model(controller: str, path: str, algo: str | None) -> tuple[Any, str | None]:
    """``envs.train.load_model(path, algo)``; ``SpecError`` naming run.controller."""
    try:
        import stable_baselines3  # noqa: F401
        import torch  # noqa: F401
    except ImportError as err:
        raise SpecError(f"run.controller = {controller!r} needs the 'rl' extra ({err.name} "
                        "is missing): pip install -e '.[rl]'") from None
    from envs import train

    side = Path(path).with_suffix(".json")  # (where train.load_model reads the algorithm)
    if algo is None and side.is_file():
        try:
            side_algo = json.loads(side.read_text(encoding="utf-8")).get("algo", "ppo")
        except (OSError, ValueError, AttributeError):
            side_algo = "ppo"  # (not a side file: train.load_model says so)
        if side_algo not in ("ppo", "sac"):
            raise SpecError(f"run.controller = {controller!r}: side file {side}: algo must "
                            f"be 'ppo' or 'sac', got {side_algo!r}")
    try:
        return train.load_model(path, algo, algo_hint="run.algo = 'ppo' or 'sac'")
    except (ValueError, RuntimeError) as err:
        raise SpecError(f"run.controller = {controller!r}: {err}") from None


def _check_envs(spec: SweepSpec, loaded: tuple[Any, str | None] | None = None) -> None:
    """Each distinct (world, frame) of the grid builds its world before any worker starts:
    an env sweep makes its env (the env's own checks, e.g. action limits against the arena)
    and resets it once (the physics' checks, e.g. obstacles inside the arena), and a model's
    observation and action shapes must be the env's; a scenario builds its ``World``."""
    from se2sim.sweep.episodes import make_env, world_config
    from se2sim.world import World

    seen: set[tuple[Any, ...]] = set()
    for cell in spec.cells():
        key = (json.dumps(cell.world, default=jsonable), cell.frame)
        if key in seen:
            continue
        seen.add(key)
        where = ", ".join([f"grid.world.{k} = {_show(v)}" for k, v in cell.world]
                          + ([f"grid.frame = {cell.frame!r}"] if cell.frame else []))
        try:
            if spec.env is None:
                World(world_config(None, cell))
                continue
            env = make_env(spec.env, cell)
            try:
                env.reset(seed=0)
                if loaded is not None:
                    _check_model_spaces(spec, loaded[0], env, where, loaded[1])
            finally:
                env.close()
        except SpecError:
            raise
        except (ValueError, TypeError) as err:
            raise SpecError(f"{where or ('run.env' if spec.env else 'run.scenario')}: "
                            f"{err}") from None


def _check_model_spaces(spec: SweepSpec, model: Any, env: Any, where: str,
                        trained_on: str | None = None) -> None:
    """``SpecError`` naming run.controller unless ``model``'s observation and action spaces
    have ``env``'s kind and shape (``trained_on``: said in the message, if known)."""
    for what, ours, theirs in (("observes", model.observation_space, env.observation_space),
                               ("acts in", model.action_space, env.action_space)):
        if type(ours) is not type(theirs) or ours.shape != theirs.shape:
            raise SpecError(
                f"run.controller = {spec.controller!r}: the model {what} "
                f"{type(ours).__name__}{ours.shape}, {spec.env} "
                f"{'in ' + where + ' ' if where else ''}gives "
                f"{type(theirs).__name__}{theirs.shape}"
                + (f" (the model was trained on {trained_on})" if trained_on else ""))
