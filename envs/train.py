"""Train and evaluate agents on the pose-reaching envs with stable-baselines3 (extra ``rl``:
``pip install -e ".[rl]"``).

``train`` runs PPO or SAC with the hyperparameters below, evaluates the deterministic
policy every ``eval_every`` env steps on the ``EVAL_SEEDS`` (100 fixed episodes, never used
in training), keeps the model and the learning curve on disk as it goes (a crash loses at
most one evaluation interval), and at the end draws the curve and records one evaluation
episode to rerun. ``evaluate`` re-runs a saved model on the same seeds.
"""

from __future__ import annotations

import csv
import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import envs  # (registers the ids)

__all__ = [
    "ALGOS",
    "EVAL_SEEDS",
    "HYPERPARAMETERS",
    "PPO_ENVS",
    "Evaluation",
    "TrainResult",
    "evaluate",
    "evaluate_policy",
    "finish",
    "learning_loop",
    "load_model",
    "record_episode",
    "train",
]

ALGOS = ("ppo", "sac")
EVAL_SEEDS = tuple(range(10_000, 10_100))
#: The hyperparameters, per algorithm (tuned on PoseReach-v0; 64-64 MLPs, one torch thread).
HYPERPARAMETERS: dict[str, dict[str, Any]] = {
    "ppo": {"n_steps": 256, "batch_size": 256, "n_epochs": 10, "learning_rate": 1e-3,
            "gamma": 0.98, "gae_lambda": 0.95, "policy_kwargs": {"net_arch": [64, 64]}},
    "sac": {"learning_rate": 1e-3, "buffer_size": 100_000, "learning_starts": 1000,
            "batch_size": 256, "gamma": 0.98, "tau": 0.02, "train_freq": 1,
            "gradient_steps": 1, "policy_kwargs": {"net_arch": [64, 64]}},
}
PPO_ENVS = 8  # PPO collects from this many envs at once (SAC from one)


def _sb3() -> Any:
    try:
        import stable_baselines3
        import torch
    except ImportError as err:
        raise RuntimeError(f"se2sim train and eval need the 'rl' extra ({err.name} is "
                           "missing): pip install -e '.[rl]'") from None
    torch.set_num_threads(1)  # a 64-64 MLP: threads cost more than they give
    return stable_baselines3


def _algo_class(algo: str) -> Any:
    if algo not in ALGOS:
        raise ValueError(f"algo must be one of {ALGOS}, got {algo!r}")
    return getattr(_sb3(), algo.upper())


def _check_env_id(env_id: str) -> str:
    """``env_id`` without gymnasium's module prefix (``envs:``); ``ValueError`` unless it
    is one of se2sim's ids."""
    name = env_id.removeprefix("envs:")
    if name not in envs.PRESETS:
        known = ", ".join(envs.PRESETS)
        raise ValueError(f"unknown env id {env_id!r}: se2sim trains on its own ids ({known})")
    return name


@dataclass(frozen=True)
class Evaluation:
    """The deterministic policy on ``seeds``: ``successes`` and ``steps`` per episode."""

    seeds: tuple[int, ...]
    successes: np.ndarray
    steps: np.ndarray

    @property
    def success_rate(self) -> float:
        return float(np.mean(self.successes))

    def __str__(self) -> str:
        return (f"success {self.success_rate:.0%} on {len(self.seeds)} seeds, "
                f"{float(np.mean(self.steps)):.1f} steps per episode")


def evaluate_policy(predict: Callable[[np.ndarray], np.ndarray], env_id: str,
                    seeds: Sequence[int] = EVAL_SEEDS) -> Evaluation:
    """Run ``predict`` (a batch of observations → a batch of actions) once from
    ``reset(seed=s)`` for each seed, all episodes side by side in one vector env."""
    env_id = _check_env_id(env_id)
    n = len(seeds)
    vec = gym.vector.SyncVectorEnv([lambda: gym.make(env_id) for _ in range(n)],
                                   autoreset_mode=gym.vector.AutoresetMode.SAME_STEP)
    obs, _ = vec.reset(seed=list(seeds))
    done = np.zeros(n, bool)
    successes = np.zeros(n, bool)
    steps = np.zeros(n, np.int64)
    while not done.all():
        obs, _, terminated, truncated, _ = vec.step(predict(obs))
        steps += ~done
        successes |= terminated & ~done
        done |= terminated | truncated
    vec.close()
    return Evaluation(tuple(seeds), successes, steps)


def load_model(model_path: str | Path, algo: str | None = None,
               algo_hint: str = "--algo ppo|sac, algo= in Python") -> tuple[Any, str | None]:
    """A model saved by ``train``, loaded on the CPU (one torch thread), and the env id it
    was trained on (``None`` without a side file): its algorithm from the side file
    ``.json``, or ``algo``. ``ValueError`` for a missing or foreign file (``algo_hint``
    says where to pass the algorithm), ``RuntimeError`` without the extra ``rl``."""
    path = Path(model_path)
    if not path.is_file():
        raise ValueError(f"model {path}: " + ("a folder, not a model file" if path.is_dir()
                                              else "no such file"))
    meta = path.with_suffix(".json")
    trained_on = None
    from_side = False
    if meta.is_file():
        try:
            side = json.loads(meta.read_text())
            trained_on = side.get("env_id")
            from_side = algo is None
            algo = algo or side["algo"]
        except (ValueError, KeyError, TypeError, AttributeError) as err:
            if algo is None:
                raise ValueError(f"{meta}: not a side file written by se2sim train "
                                 f"({err!r}); pass the algorithm ({algo_hint})") from None
    if algo is None:
        raise ValueError(f"model {path}: no {meta.name} beside it, pass the algorithm "
                         f"({algo_hint})")
    if from_side and algo not in ALGOS:
        raise ValueError(f"side file {meta}: algo must be one of {ALGOS}, got {algo!r}")
    algo_class = _algo_class(algo)
    try:
        model = algo_class.load(path, device="cpu")
    except Exception as err:  # stable-baselines3 raises many kinds for a wrong file
        raise ValueError(f"model {path} does not load as {algo.upper()}: "
                         f"{type(err).__name__}: {str(err).removeprefix('Error: ')}") from None
    return model, trained_on


def evaluate(model_path: str | Path, env_id: str, algo: str | None = None,
             seeds: Sequence[int] = EVAL_SEEDS) -> Evaluation:
    """Load a model saved by ``train`` (``load_model``) and evaluate it on ``seeds``."""
    env_id = _check_env_id(env_id)
    path = Path(model_path)
    model, trained_on = load_model(path, algo)
    env_space = gym.make(env_id).observation_space
    if model.observation_space != env_space:
        what = (f"shape {model.observation_space.shape}, {env_id} gives "
                f"{env_space.shape}" if model.observation_space.shape != env_space.shape
                else f"other bounds than {env_id}'s")
        raise ValueError(f"model {path} observes {what}" + (
            f": it was trained on {trained_on}" if trained_on else ""))
    return evaluate_policy(lambda obs: model.predict(obs, deterministic=True)[0], env_id, seeds)


@dataclass
class TrainResult:
    """What ``train`` wrote and measured: the curve is ``(env steps, success rate)`` at
    each evaluation, ``learn_seconds`` the wall seconds spent learning up to each one (the
    evaluations excluded), ``wall_seconds`` the whole run's."""

    env_id: str
    algo: str
    seed: int
    model_path: Path
    curve_path: Path
    figure_path: Path | None = None
    recording_path: Path | None = None
    curve: list[tuple[int, float]] = field(default_factory=list)
    learn_seconds: list[float] = field(default_factory=list)
    wall_seconds: float = 0.0
    steps_to_target: int | None = None  # the first evaluation at or above the target

    @property
    def final_success(self) -> float:
        return self.curve[-1][1] if self.curve else math.nan


def train(env_id: str, algo: str = "ppo", steps: int = 60_000, seed: int = 0,
          out: str | Path = "logs", eval_every: int = 4096, target: float = 0.95,
          stop_at_target: bool = False, progress: bool = True, record: bool = True,
          figure: bool = True) -> TrainResult:
    """Train ``algo`` on ``env_id`` for ``steps`` env steps (or until the success rate on
    the evaluation seeds reaches ``target``, with ``stop_at_target``); see the module
    docstring for what is written under ``out``."""
    env_id = _check_env_id(env_id)
    algo_class = _algo_class(algo)
    _check_train_args(steps, seed, eval_every, target)
    from stable_baselines3.common.env_util import make_vec_env

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    name = f"{env_id.split('/')[-1]}-{algo}-s{seed}"
    result = TrainResult(env_id, algo, seed, out / f"{name}.zip", out / f"{name}.csv")
    n_envs = PPO_ENVS if algo == "ppo" else 1
    venv = make_vec_env(env_id, n_envs=n_envs, seed=seed)
    model = algo_class("MlpPolicy", venv, seed=seed, device="cpu", verbose=0,
                       **HYPERPARAMETERS[algo])
    result.model_path.with_suffix(".json").write_text(json.dumps(
        {"algo": algo, "env_id": env_id, "seed": seed, "hyperparameters": HYPERPARAMETERS[algo]},
        indent=1))

    def learn(n: int) -> int:
        model.learn(n, reset_num_timesteps=False)
        return int(model.num_timesteps)

    bar = _progress_bar(steps, f"{algo} on {env_id}", progress)
    try:
        learning_loop(result, learn, lambda obs: model.predict(obs, deterministic=True)[0],
                      lambda: model.save(result.model_path), bar, steps=steps,
                      eval_every=eval_every, target=target, stop_at_target=stop_at_target)
    finally:
        bar.close()
        venv.close()
    finish(result, model, f"{algo.upper()} seed {seed}", target=target, figure=figure,
           record=record)
    return result


def _check_train_args(steps: int, seed: int, eval_every: int, target: float) -> None:
    """``ValueError`` naming the first of ``train``'s numeric arguments that is off."""
    for name, value, low in (("steps", steps, 1), ("seed", seed, 0),
                             ("eval_every", eval_every, 1)):
        if not isinstance(value, int) or isinstance(value, bool) or value < low:
            raise ValueError(f"{name} must be an integer ≥ {low}, got {value!r}")
    if not 0.0 < target <= 1.0:
        raise ValueError(f"target must be a success rate in (0, 1], got {target!r}")


def learning_loop(result: TrainResult, learn: Callable[[int], int],
                  predict: Callable[[np.ndarray], np.ndarray], save: Callable[[], object],
                  bar: Any, *, steps: int, eval_every: int, target: float,
                  stop_at_target: bool) -> None:
    """The loop every engine shares: ``learn(n)`` trains for at least ``n`` more env steps
    and returns the env steps done so far; after each call, ``predict`` (deterministic, on
    a batch) is evaluated on the ``EVAL_SEEDS``, a row goes to ``result.curve_path`` and
    ``save()`` writes the model (a crash keeps the last evaluated one). Fills ``result``'s
    curve, learn seconds, steps to ``target`` and wall seconds."""
    start = time.perf_counter()
    with result.curve_path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["env_steps", "success_rate", "mean_episode_steps", "learn_seconds",
                         "wall_seconds"])
        learning = 0.0
        done = 0
        while done < steps:
            tic = time.perf_counter()
            now = learn(min(eval_every, steps - done))
            learning += time.perf_counter() - tic
            bar.update(now - done)
            done = now
            ev = evaluate_policy(predict, result.env_id)
            wall = time.perf_counter() - start
            result.curve.append((done, ev.success_rate))
            result.learn_seconds.append(learning)
            writer.writerow([done, ev.success_rate, float(np.mean(ev.steps)),
                             round(learning, 3), round(wall, 3)])
            f.flush()
            save()
            bar.set_postfix(success=f"{ev.success_rate:.0%}")
            if result.steps_to_target is None and ev.success_rate >= target:
                result.steps_to_target = done
                if stop_at_target:
                    break
    result.wall_seconds = time.perf_counter() - start


def finish(result: TrainResult, model: Any, label: str, *, target: float, figure: bool,
           record: bool) -> None:
    """After training: the learning curve's figure (``label`` names its line) beside the
    CSV, and one evaluation episode of ``model`` (``predict(obs, deterministic=True)``
    like stable-baselines3's) recorded beside it (see ``record_episode``)."""
    if figure:
        from se2sim import plot

        result.figure_path = plot.learning_curve(
            {label: result.curve}, result.curve_path.with_suffix(".png"),
            title=f"{result.env_id}: success on {len(EVAL_SEEDS)} evaluation seeds",
            target=target)
    if record:
        result.recording_path = record_episode(model, result.env_id,
                                                  result.curve_path.with_suffix(".rrd"))


def record_episode(model: Any, env_id: str, path: Path, seed: int = EVAL_SEEDS[0]) -> Path:
    """One deterministic episode of ``model`` from ``reset(seed=seed)``, recorded to
    ``path`` (an ``.rrd`` with the goal; ``se2sim replay --check`` re-runs it)."""
    from se2sim.record import Recorder

    with Recorder(env_id.split("/")[-1], path=path) as rec:
        env = gym.make(env_id, recorder=rec)
        obs, _ = env.reset(seed=seed)
        while True:
            action = model.predict(obs, deterministic=True)[0]
            obs, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                break
        env.close()
    return path


def _progress_bar(total: int, desc: str, enabled: bool) -> Any:
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="step", disable=not enabled, dynamic_ncols=True)
