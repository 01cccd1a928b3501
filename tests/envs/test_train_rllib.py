"""RLlib's PPO (``se2sim train --engine rllib``, ``envs.train_rllib``): a short end-to-end run
from the command line and its re-evaluation, a run that learns, Ray's env registry, and the
one-line errors. RLlib is in the extra 'rllib', installed in its own venv (ray[rllib] 2.61
pins gymnasium 1.2.2): the tests that train are skipped where ``ray.rllib`` does not import,
and the error for that case is tested there instead."""

from __future__ import annotations

import csv
import json

import gymnasium as gym
import numpy as np
import pytest

import envs
from envs import train_rllib
from se2sim.cli import main


def _rllib_imports() -> bool:
    try:
        import ray.rllib  # noqa: F401
    except ImportError:
        return False
    return True


RLLIB = _rllib_imports()
needs_rllib = pytest.mark.skipif(
    not RLLIB, reason="ray.rllib does not import: RLlib is in the 'rllib' extra, in its own "
                      "venv (ray[rllib] 2.61 pins gymnasium 1.2.2): python3 -m venv "
                      ".venv-rllib && . .venv-rllib/bin/activate && pip install -e "
                      "'.[dev,rllib]'")
ID = "se2sim/PoseReach-v0"


def _error(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


def _status(argv: list[str]) -> int | str | None:
    """``se2sim argv`` in-process: its exit status, argparse's usage errors included."""
    try:
        return main(argv)
    except SystemExit as exit_:
        return exit_.code


@pytest.mark.parametrize(("argv", "names"), [
    (["--engine", "rllib", "--env-runners", "0"], "--env-runners"),
    (["--engine", "rllib", "--env-runners", "two"], "--env-runners"),
    (["--engine", "rllib", "--algo", "sac"], "--algo"),
    (["--env-runners", "2"], "--env-runners"),
    (["--engine", "ray"], "--engine"),
])
def test_bad_input_is_a_one_line_error_naming_the_argument(argv, names, capsys,
                                                           tmp_path) -> None:
    assert _status(["train", ID, "--out", str(tmp_path / "out"), *argv]) == 2
    assert names in _error(capsys)
    assert not (tmp_path / "out").exists()


def test_an_unknown_id_writes_nothing(tmp_path, capsys) -> None:
    for engine in ("sb3", "rllib"):
        out = tmp_path / engine
        assert main(["train", "se2sim/Nope-v0", "--engine", engine, "--out", str(out)]) == 2
        assert "unknown env id 'se2sim/Nope-v0'" in _error(capsys)
        assert not out.exists()


def test_bad_arguments_in_python_are_named_before_ray_starts(tmp_path) -> None:
    for kwargs, name in (({"env_runners": 0}, "env_runners"), ({"steps": 0}, "steps"),
                         ({"env_runners": True}, "env_runners")):
        with pytest.raises(ValueError, match=name):
            train_rllib.train(ID, out=tmp_path, **kwargs)
    with pytest.raises(ValueError, match="PoseRech-v0"):
        train_rllib.train("se2sim/PoseRech-v0", out=tmp_path)
    assert not list(tmp_path.iterdir())


@pytest.mark.skipif(RLLIB, reason="ray.rllib imports here: the missing-extra error is "
                                  "tested where it does not")
def test_without_the_extra_train_and_eval_name_it(capsys, tmp_path) -> None:
    out = tmp_path / "out"
    assert main(["train", ID, "--engine", "rllib", "--steps", "10", "--out", str(out)]) == 2
    assert "'rllib' extra" in _error(capsys)
    assert not out.exists()  # (refused before anything was written)
    fake = tmp_path / "ckpt"
    (fake / "learner_group" / "learner" / "rl_module" / "default_policy").mkdir(parents=True)
    (fake / "rllib_checkpoint.json").write_text("{}")
    assert main(["eval", str(fake), ID]) == 2  # recognised as RLlib's, by what is on disk
    assert "'rllib' extra" in _error(capsys)


def test_what_is_not_a_checkpoint_is_told_apart(tmp_path, capsys) -> None:
    assert not train_rllib.is_checkpoint(tmp_path)
    assert not train_rllib.is_checkpoint(tmp_path / "none")
    assert main(["eval", str(tmp_path), ID, "--engine", "rllib"]) == 2
    assert "not an RLlib checkpoint" in _error(capsys)
    assert main(["eval", str(tmp_path / "none"), ID, "--engine", "rllib"]) == 2
    assert "no such file" in _error(capsys)


@needs_rllib
def test_every_id_is_in_rays_env_registry() -> None:
    from ray.tune.registry import ENV_CREATOR, _global_registry

    train_rllib.register_envs()
    for env_id in envs.PRESETS:
        assert _global_registry.contains(ENV_CREATOR, env_id)
        env = _global_registry.get(ENV_CREATOR, env_id)({})
        reference = gym.make(env_id)
        assert env.observation_space == reference.observation_space
        assert env.action_space == reference.action_space
        assert env.spec is not None and env.spec.max_episode_steps == \
            reference.spec.max_episode_steps
        env.close()


@needs_rllib
def test_train_and_eval_from_the_command_line(tmp_path, capsys, monkeypatch) -> None:
    """A few thousand steps on one EnvRunner: every file of the stable-baselines3 path, the
    checkpoint folder as the model, and ``se2sim eval`` of it gives the last curve row."""
    out = tmp_path / "run"
    assert main(["train", ID, "--engine", "rllib", "--env-runners", "1", "--steps", "4096",
                 "--eval-every", "2048", "--seed", "3", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "ppo (rllib) on se2sim/PoseReach-v0: success" in captured.out
    assert "step/s" in captured.err  # the progress bar
    stem = out / "PoseReach-v0-ppo-rllib-s3"
    assert train_rllib.is_checkpoint(stem)
    for suffix in (".json", ".csv", ".png", ".rrd"):
        assert stem.with_suffix(suffix).is_file(), suffix
    side = json.loads(stem.with_suffix(".json").read_text())
    assert (side["engine"], side["algo"], side["env_id"], side["env_runners"]) == \
        ("rllib", "ppo", ID, 1)
    with stem.with_suffix(".csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2 and 2048 <= int(rows[0]["env_steps"]) < 4096 <= \
        int(rows[1]["env_steps"])
    assert all(0.0 <= float(r["success_rate"]) <= 1.0 for r in rows)
    from se2sim.replay import check

    assert check(stem.with_suffix(".rrd")).ok
    last = (f"success {float(rows[-1]['success_rate']):.0%} on 100 seeds, "
            f"{float(rows[-1]['mean_episode_steps']):.1f} steps per episode")
    for engine in ([], ["--engine", "rllib"]):  # found by what is on disk, or named
        assert main(["eval", str(stem), ID, *engine]) == 0
        assert last in capsys.readouterr().out  # the same policy as the last evaluation
    monkeypatch.chdir(out)  # a relative path too (RLlib reads it through pyarrow)
    assert main(["eval", stem.name, ID]) == 0
    assert last in capsys.readouterr().out
    assert main(["eval", str(stem), "se2sim/Park-v0"]) == 2
    assert "observes shape (4,)" in _error(capsys)


@needs_rllib
def test_a_short_rllib_ppo_run_learns(tmp_path) -> None:
    """PPO on PoseReach-v0 from nothing to more than half the evaluation seeds (the tuned
    run reaches 95% at about 45 k env steps)."""
    result = train_rllib.train(ID, steps=61_440, seed=0, out=tmp_path, eval_every=12_288,
                               target=0.5, stop_at_target=True, progress=False,
                               record=False, figure=False)
    assert result.curve[0][1] < 0.5 <= result.final_success
    assert result.steps_to_target is not None
    policy = train_rllib.load_policy(result.model_path)
    obs = np.stack([gym.make(ID).reset(seed=s)[0] for s in range(3)])
    assert policy(obs).shape == (3, 3)
    np.testing.assert_allclose(policy.predict(obs[0])[0], policy(obs)[0], atol=1e-6)
