"""Train PPO with RLlib (Ray 2.61, new API stack) on the pose-reaching envs, evaluated
exactly like the stable-baselines3 path of ``envs.train`` (extra ``rllib``, in its own
environment: ``ray[rllib]`` 2.61 pins ``gymnasium==1.2.2``; see the README).

``train`` registers se2sim's ids with Ray's env registry, starts a local Ray (or uses the
one already initialised, e.g. a cluster by ``ray.init(address=...)``), samples with
``env_runners`` EnvRunner actors of ``ENVS_PER_RUNNER`` envs each and learns on one local
Learner (one torch thread). Every ``eval_every`` env steps the deterministic policy (the
mean action) runs on ``envs.train.EVAL_SEEDS`` through ``envs.train.evaluate_policy``, a row
goes to the curve CSV and the Algorithm's checkpoint (a folder) is rewritten; at the end
the curve's PNG and one recorded evaluation episode (``.rrd``) land beside them, as with
``envs.train.train``. ``evaluate`` re-runs a checkpoint's RLModule on the same seeds; it
needs no Ray cluster.

Files under ``out`` for ``se2sim/PoseReach-v0``, seed 0: ``PoseReach-v0-ppo-rllib-s0/``
(the checkpoint), ``.json`` (engine, env id, seed, hyperparameters), ``.csv``, ``.png``,
``.rrd``.
"""

from __future__ import annotations

import json
import logging
import os
from collections.abc import Sequence
from functools import partial
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import envs
from envs import train as sb3_train
from envs.train import EVAL_SEEDS, Evaluation, TrainResult

__all__ = [
    "ENVS_PER_RUNNER",
    "HYPERPARAMETERS",
    "MODEL",
    "evaluate",
    "is_checkpoint",
    "load_policy",
    "ppo_config",
    "register_envs",
    "train",
]

#: PPO's training settings (``PPOConfig.training``), tuned on PoseReach-v0. One iteration
#: samples ``train_batch_size_per_learner`` env steps (2048, as stable-baselines3's 8 envs ×
#: 256 steps), then ``num_epochs`` passes over it in minibatches of ``minibatch_size``;
#: ``lr`` Adam's step; ``gamma`` and ``lambda_`` the discount and GAE's λ; ``clip_param``
#: the ratio clip; no KL penalty (``use_kl_loss``), PPO's clip alone, as stable-baselines3;
#: ``vf_loss_coeff`` the value loss's weight; ``vf_clip_param`` clips the value loss per
#: sample: RLlib's default 10 starves the critic here (returns run to −100; with it and a
#: network-output log std PPO stayed below 5 % for 100 k steps), 1e6 never bites;
#: ``grad_clip`` the global gradient norm; ``entropy_coeff`` 0.
HYPERPARAMETERS: dict[str, Any] = {
    "lr": 1e-3,
    "gamma": 0.98,
    "lambda_": 0.95,
    "train_batch_size_per_learner": 2048,
    "minibatch_size": 256,
    "num_epochs": 10,
    "clip_param": 0.2,
    "use_kl_loss": False,
    "vf_loss_coeff": 0.5,
    "vf_clip_param": 1e6,
    "grad_clip": 0.5,
    "entropy_coeff": 0.0,
}
#: The RLModule (``DefaultModelConfig``): separate 64-64 tanh MLPs for the policy (the mean
#: of a diagonal Gaussian) and the value function; the log std a free parameter, not a
#: network output (``free_log_std``), as stable-baselines3's.
MODEL: dict[str, Any] = {"fcnet_hiddens": [64, 64], "fcnet_activation": "tanh",
                         "vf_share_layers": False, "free_log_std": True}
ENVS_PER_RUNNER = 8  # envs per EnvRunner actor, stepped as one gymnasium SyncVectorEnv
ENGINE = "rllib"


def _rllib() -> Any:
    """``ray`` with RLlib imported, or a ``RuntimeError`` naming the extra."""
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    try:
        import ray
        import ray.rllib
        import torch
    except ImportError as err:
        raise RuntimeError(f"--engine rllib needs the 'rllib' extra ({err.name} is missing), "
                           "in its own venv: pip install -e '.[rllib]' (see the README)"
                           ) from None
    torch.set_num_threads(1)  # a 64-64 MLP: threads cost more than they give
    # RLlib's notes on the new API stack and its own deprecations: errors only
    for name in ("ray.rllib", "ray._common.deprecation"):
        logging.getLogger(name).setLevel(logging.ERROR)
    return ray


def _make_env(env_id: str, env_config: Any = None) -> gym.Env[Any, Any]:
    """Ray's env creator for ``env_id`` (the EnvRunner's ``EnvContext`` is not used: the
    env is the registered preset, as ``evaluate_policy`` makes it)."""
    import envs  # noqa: F401  (an EnvRunner process registers the ids here)

    return gym.make(env_id)


def register_envs() -> None:
    """Register every se2sim id (``envs.PRESETS``) with Ray's env registry
    (``ray.tune.registry.register_env``), under the same name as in gymnasium's."""
    from ray.tune.registry import register_env

    for env_id in envs.PRESETS:
        register_env(env_id, partial(_make_env, env_id))


def ppo_config(env_id: str, env_runners: int = 1, seed: int = 0) -> Any:
    """The ``PPOConfig`` that ``train`` builds (new API stack): ``HYPERPARAMETERS``,
    ``MODEL``, ``env_runners`` EnvRunner actors of ``ENVS_PER_RUNNER`` envs, one local
    Learner on the CPU, ``seed`` for the envs and the torch initialisation."""
    _rllib()
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    return (PPOConfig()
            .environment(env_id)
            .framework("torch")
            .env_runners(num_env_runners=env_runners, num_envs_per_env_runner=ENVS_PER_RUNNER,
                         num_cpus_per_env_runner=1, rollout_fragment_length="auto")
            .learners(num_learners=0, num_gpus_per_learner=0)
            .training(**HYPERPARAMETERS)
            .rl_module(model_config=DefaultModelConfig(**MODEL))
            # a dead EnvRunner ends the run (the last evaluated checkpoint stays); restarts
            # would need the actors' arguments kept in the object store (Ray warns so)
            .fault_tolerance(restart_failed_env_runners=False)
            .reporting(metrics_num_episodes_for_smoothing=20)
            .debugging(seed=seed, log_level="ERROR"))


def _check_env_runners(env_runners: int) -> None:
    if not isinstance(env_runners, int) or isinstance(env_runners, bool) or env_runners < 1:
        raise ValueError(f"env_runners must be an integer ≥ 1, got {env_runners!r}")


def _start_ray(ray: Any, env_runners: int) -> bool:
    """A local Ray with a CPU per EnvRunner and one for the driver's Learner, unless Ray is
    initialised already; True when this call started it."""
    if ray.is_initialized():
        return False
    ray.init(num_cpus=env_runners + 1, include_dashboard=False, log_to_driver=False,
             logging_level=logging.ERROR, configure_logging=True)
    return True


class _Policy:
    """An RLModule's deterministic policy: the mean action, mapped into the env's action
    box as RLlib's EnvRunner maps its actions (``normalize_actions``: unsquashed, clipped).
    ``predict(obs)`` takes one observation or a batch, like stable-baselines3's."""

    def __init__(self, module: Any, action_space: gym.spaces.Space[Any]) -> None:
        self.module = module
        self.action_space = action_space

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        import torch
        from ray.rllib.core.columns import Columns
        from ray.rllib.utils.spaces.space_utils import unsquash_action

        with torch.no_grad():
            out = self.module.forward_inference({Columns.OBS: torch.as_tensor(
                np.asarray(obs, np.float32))})
            dist = self.module.get_inference_action_dist_cls().from_logits(
                out[Columns.ACTION_DIST_INPUTS])
            actions = dist.to_deterministic().sample().numpy()
        return np.asarray(unsquash_action(actions, self.action_space), np.float32)

    def predict(self, obs: np.ndarray, deterministic: bool = True) -> tuple[np.ndarray, None]:
        obs = np.asarray(obs)
        if obs.ndim == 1:
            return self(obs[None])[0], None
        return self(obs), None


def _module_dir(checkpoint: Path) -> Path:
    from ray.rllib.core import (
        COMPONENT_LEARNER,
        COMPONENT_LEARNER_GROUP,
        COMPONENT_RL_MODULE,
        DEFAULT_MODULE_ID,
    )

    return (checkpoint / COMPONENT_LEARNER_GROUP / COMPONENT_LEARNER / COMPONENT_RL_MODULE
            / DEFAULT_MODULE_ID)


def is_checkpoint(path: str | Path) -> bool:
    """Whether ``path`` looks like a checkpoint written by ``train`` (an RLlib Algorithm
    checkpoint folder: its ``rllib_checkpoint.json`` and the learner's RLModule), without
    importing Ray."""
    path = Path(path)
    module = path / "learner_group" / "learner" / "rl_module" / "default_policy"
    return path.is_dir() and (path / "rllib_checkpoint.json").is_file() and module.is_dir()


def load_policy(checkpoint: str | Path) -> _Policy:
    """The deterministic policy of the RLModule in an Algorithm checkpoint (no Ray
    cluster needed); ``ValueError`` for a path that is not one."""
    path = Path(checkpoint)
    if not path.exists():
        raise ValueError(f"model {path}: no such file or folder")
    if not is_checkpoint(path):
        raise ValueError(f"model {path}: not an RLlib checkpoint written by se2sim train "
                         "--engine rllib (no rllib_checkpoint.json and "
                         "learner_group/learner/rl_module/default_policy in it)")
    _rllib()
    from ray.rllib.core.rl_module.rl_module import RLModule

    try:
        # (absolute: RLlib reads it through pyarrow, to which a relative path is a URI
        # with an empty scheme)
        module: Any = RLModule.from_checkpoint(_module_dir(path.resolve()))
    except Exception as err:  # a damaged checkpoint fails in many ways inside RLlib
        raise ValueError(f"model {path} does not load as an RLlib RLModule: "
                         f"{type(err).__name__}: {err}") from None
    module.eval()
    return _Policy(module, module.action_space)


def evaluate(checkpoint: str | Path, env_id: str,
             seeds: Sequence[int] = EVAL_SEEDS) -> Evaluation:
    """Load a checkpoint written by ``train`` and evaluate its deterministic policy on
    ``seeds`` (``envs.train.evaluate_policy``)."""
    env_id = sb3_train._check_env_id(env_id)
    policy = load_policy(checkpoint)
    space = gym.make(env_id).observation_space
    observes = policy.module.observation_space
    if observes is not None and observes != space:
        side = Path(checkpoint).with_suffix(".json")
        trained_on = None
        if side.is_file():
            try:
                trained_on = json.loads(side.read_text()).get("env_id")
            except (ValueError, AttributeError):
                trained_on = None
        what = (f"shape {observes.shape}, {env_id} gives {space.shape}"
                if observes.shape != space.shape else f"other bounds than {env_id}'s")
        raise ValueError(f"model {checkpoint} observes {what}" + (
            f": it was trained on {trained_on}" if trained_on else ""))
    return sb3_train.evaluate_policy(policy, env_id, seeds)


def train(env_id: str, steps: int = 100_000, seed: int = 0, out: str | Path = "logs",
          eval_every: int = 4096, target: float = 0.95, stop_at_target: bool = False,
          progress: bool = True, record: bool = True, figure: bool = True,
          env_runners: int = 1) -> TrainResult:
    """Train RLlib's PPO on ``env_id`` for ``steps`` env steps (whole iterations of
    ``train_batch_size_per_learner``; or until ``target`` with ``stop_at_target``) with
    ``env_runners`` EnvRunner actors; see the module docstring for what lands in ``out``."""
    env_id = sb3_train._check_env_id(env_id)
    sb3_train._check_train_args(steps, seed, eval_every, target)
    _check_env_runners(env_runners)
    ray = _rllib()
    from ray.rllib.utils.metrics import ENV_RUNNER_RESULTS, NUM_ENV_STEPS_SAMPLED_LIFETIME

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    name = f"{env_id.split('/')[-1]}-ppo-{ENGINE}-s{seed}"
    result = TrainResult(env_id, "ppo", seed, out / name, out / f"{name}.csv")
    result.model_path.with_suffix(".json").write_text(json.dumps(
        {"engine": ENGINE, "algo": "ppo", "env_id": env_id, "seed": seed,
         "env_runners": env_runners, "envs_per_runner": ENVS_PER_RUNNER,
         "hyperparameters": HYPERPARAMETERS, "model": MODEL}, indent=1))
    started = _start_ray(ray, env_runners)
    try:
        register_envs()
        algo = ppo_config(env_id, env_runners, seed).build_algo()
        try:
            from ray.rllib.core import DEFAULT_MODULE_ID

            policy = _Policy(algo.get_module(), gym.make(env_id).action_space)
            sampled = 0

            def learn(n: int) -> int:
                nonlocal sampled
                goal = sampled + n
                while sampled < goal:
                    metrics = algo.train()
                    sampled = int(metrics[ENV_RUNNER_RESULTS][NUM_ENV_STEPS_SAMPLED_LIFETIME])
                # the learner's weights, as the EnvRunners got them after this update
                policy.module.set_state(algo.learner_group.get_weights()[DEFAULT_MODULE_ID])
                return sampled

            def save() -> None:
                algo.save_to_path(result.model_path.resolve())

            bar = sb3_train._progress_bar(steps, f"ppo ({ENGINE}) on {env_id}", progress)
            try:
                sb3_train.learning_loop(result, learn, policy, save, bar, steps=steps,
                                        eval_every=eval_every, target=target,
                                        stop_at_target=stop_at_target)
            finally:
                bar.close()
        finally:
            algo.stop()
    finally:
        if started:
            ray.shutdown()
    sb3_train.finish(result, policy, f"RLlib PPO seed {seed}", target=target, figure=figure,
                     record=record)
    return result

