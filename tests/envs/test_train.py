"""Training and evaluation: ``se2sim train`` / ``se2sim eval`` end to end with a short PPO
run (skipped without the ``rl`` extra), and the evaluation loop with a known policy."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from envs import train
from se2sim.cli import main
from se2sim.lie import SE2


def _goal_seeking(obs: np.ndarray) -> np.ndarray:
    """A policy from PoseReach-v0's observation alone: Log of the body-frame goal offset,
    scaled down to the action box (the scripted controller, on float32 inputs)."""
    limits = np.array([0.05, 0.05, 0.1])
    actions = []
    for x, y, c, s in obs.astype(np.float64):
        xi = SE2._make(complex(c, s) / abs(complex(c, s)), complex(x, y)).log()
        actions.append(xi / (limits * max(1.0, float(np.max(np.abs(xi) / limits)))))
    return np.array(actions, np.float32)


def test_evaluation_runs_each_seed_once_side_by_side() -> None:
    ev = train.evaluate_policy(_goal_seeking, "se2sim/PoseReach-v0", seeds=range(20))
    assert ev.success_rate == 1.0 and len(ev.steps) == 20
    assert ev.steps.min() >= 1 and ev.steps.max() <= 150
    still = train.evaluate_policy(lambda obs: np.zeros((len(obs), 3), np.float32),
                                  "se2sim/PoseReach-v0", seeds=range(5))
    assert still.success_rate == 0.0 and (still.steps == 150).all()  # truncated by the limit


def test_an_unknown_env_id_is_named() -> None:
    with pytest.raises(ValueError, match="PoseRech-v0"):
        train.evaluate_policy(_goal_seeking, "se2sim/PoseRech-v0", seeds=range(2))
    assert main(["train", "se2sim/PoseRech-v0", "--steps", "10"]) == 2


def test_train_and_eval_from_the_command_line(tmp_path, capsys) -> None:
    pytest.importorskip("stable_baselines3",
                        reason="stable-baselines3 is in the 'rl' extra: pip install -e '.[rl]'")
    out = tmp_path / "run"
    assert main(["train", "se2sim/PoseReach-v0", "--steps", "4096", "--eval-every", "2048",
                 "--seed", "3", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "success" in printed and "PoseReach-v0-ppo-s3.zip" in printed
    stem = out / "PoseReach-v0-ppo-s3"
    for suffix in (".zip", ".json", ".csv", ".png", ".rrd"):
        assert stem.with_suffix(suffix).is_file(), suffix
    assert json.loads(stem.with_suffix(".json").read_text())["algo"] == "ppo"
    with stem.with_suffix(".csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [int(r["env_steps"]) for r in rows] == [2048, 4096]
    assert all(0.0 <= float(r["success_rate"]) <= 1.0 for r in rows)
    from se2sim.replay import check

    assert check(stem.with_suffix(".rrd")).ok
    assert main(["eval", str(stem.with_suffix(".zip")), "se2sim/PoseReach-v0"]) == 0
    last = float(rows[-1]["success_rate"])
    assert f"success {last:.0%} on 100 seeds" in capsys.readouterr().out  # the same policy
    assert main(["eval", str(tmp_path / "none.zip"), "se2sim/PoseReach-v0"]) == 2


def test_a_short_ppo_run_learns_something(tmp_path) -> None:
    """A few thousand steps of PPO end to end: the success rate rises from nothing."""
    pytest.importorskip("stable_baselines3",
                        reason="stable-baselines3 is in the 'rl' extra: pip install -e '.[rl]'")
    result = train.train("se2sim/PoseReach-v0", "ppo", steps=40_960, seed=0, out=tmp_path,
                         eval_every=8192, target=0.5, stop_at_target=True, progress=False,
                         record=False, figure=False)
    assert result.curve[0][1] < 0.5 <= result.final_success
    assert result.steps_to_target is not None and result.steps_to_target <= 40_960


def test_eval_errors_are_one_line_messages(tmp_path, capsys) -> None:
    assert main(["eval", str(tmp_path / "none.zip"), "CartPole-v1"]) == 2
    assert "se2sim trains on its own ids" in capsys.readouterr().err
    model = tmp_path / "m.zip"
    model.write_bytes(b"not a model")
    (tmp_path / "m.json").write_text("{}")
    assert main(["eval", str(model), "se2sim/PoseReach-v0"]) == 2
    assert "not a side file" in capsys.readouterr().err
    (tmp_path / "m.json").write_text('{"algo": "dqn"}')
    assert main(["eval", str(model), "se2sim/PoseReach-v0"]) == 2
    assert f"side file {tmp_path / 'm.json'}: algo must be one of ('ppo', 'sac'), got 'dqn'" \
        in capsys.readouterr().err
    pytest.importorskip("stable_baselines3",
                        reason="stable-baselines3 is in the 'rl' extra: pip install -e '.[rl]'")
    assert main(["eval", str(model), "se2sim/PoseReach-v0", "--algo", "ppo"]) == 2
    assert "does not load as PPO" in capsys.readouterr().err


def test_eval_of_a_model_on_an_env_it_does_not_fit_says_what_it_was_trained_on(
        tmp_path, capsys) -> None:
    pytest.importorskip("stable_baselines3",
                        reason="stable-baselines3 is in the 'rl' extra: pip install -e '.[rl]'")
    result = train.train("se2sim/PoseReach-v0", "ppo", steps=2048, seed=0, out=tmp_path,
                         eval_every=2048, progress=False, record=False, figure=False)
    assert main(["eval", str(result.model_path), "se2sim/Park-v0"]) == 2
    err = capsys.readouterr().err
    assert "shape (4,), se2sim/Park-v0 gives (9,)" in err and "se2sim/PoseReach-v0" in err
    assert main(["eval", str(result.model_path), "se2sim/PoseReach-v0", "--algo", "sac"]) == 2
    assert "does not load as SAC" in capsys.readouterr().err
    assert main(["eval", str(tmp_path), "se2sim/PoseReach-v0"]) == 2
    assert "a folder" in capsys.readouterr().err
