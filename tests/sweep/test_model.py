"""controller = "model:PATH": a saved stable-baselines3 model drives the env's episodes,
exactly as envs.train evaluates it, loaded once per task; a bad model is a one-line error
naming run.controller before any worker starts."""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path
from typing import Any

import pyarrow as pa
import pytest

pytest.importorskip("stable_baselines3",
                    reason="stable_baselines3 is not installed (pip install -e '.[rl]')")

from se2sim import cli
from se2sim.sweep import (
    WALL_COLUMNS,
    SpecError,
    parse_spec,
    run_serial,
    run_sweep,
    tasks,
)

ENV_ID = "se2sim/PoseReach-v0"


@pytest.fixture(scope="module")
def model_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A PPO model of a few hundred steps on PoseReach-v0 (no side file: run.algo says
    PPO), and a copy beside its side file as se2sim train writes one."""
    import gymnasium as gym
    from stable_baselines3 import PPO

    import envs  # noqa: F401

    folder = tmp_path_factory.mktemp("model")
    model = PPO("MlpPolicy", gym.make(ENV_ID), n_steps=128, batch_size=64, n_epochs=2,
                seed=0, device="cpu", policy_kwargs={"net_arch": [16, 16]})
    model.learn(256)
    model.save(folder / "bare.zip")
    shutil.copy(folder / "bare.zip", folder / "sided.zip")
    (folder / "sided.json").write_text(json.dumps({"algo": "ppo", "env_id": ENV_ID}))
    return folder / "bare.zip"


def spec_data(model: Path | str, **run: Any) -> dict[str, Any]:
    return {"run": {"env": ENV_ID, "controller": f"model:{model}", "algo": "ppo",
                    "episodes": 4, "chunk": 2} | run,
            "grid": {"seeds": [0, 3]}}


def rows(table: pa.Table) -> pa.Table:
    return table.drop_columns(list(WALL_COLUMNS))


def test_model_sweep_is_the_models_evaluation(model_file: Path) -> None:
    from envs import train

    spec = parse_spec(spec_data(model_file))
    assert spec.model == str(model_file) and spec.algo == "ppo"
    table = run_serial(spec)
    model, _ = train.load_model(model_file, "ppo")
    seeds = table.column("episode_seed").to_pylist()
    ev = train.evaluate_policy(lambda obs: model.predict(obs, deterministic=True)[0], ENV_ID,
                               seeds)
    assert table.column("steps").to_pylist() == ev.steps.tolist()
    assert table.column("success").to_pylist() == ev.successes.tolist()
    # not the scripted controller's episodes
    scripted = run_serial(parse_spec({"run": {"env": ENV_ID, "episodes": 4, "chunk": 2},
                                      "grid": {"seeds": [0, 3]}}))
    assert table.column("steps").to_pylist() != scripted.column("steps").to_pylist()


def test_model_loads_once_per_task_with_one_torch_thread(
        model_file: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import torch

    from envs import train

    spec = parse_spec(spec_data(model_file))
    calls: list[str] = []
    real = train.load_model

    def counting(*args: Any, **kwargs: Any) -> Any:
        calls.append(str(args[0]))
        return real(*args, **kwargs)

    monkeypatch.setattr(train, "load_model", counting)
    torch.set_num_threads(2)
    run_serial(spec)
    assert calls == [str(model_file)] * len(tasks(spec)) == [str(model_file)] * 4
    assert torch.get_num_threads() == 1


def test_model_sweep_on_ray_equals_serial(ray_local: Any, model_file: Path,
                                          tmp_path: Path) -> None:
    spec = parse_spec(spec_data(model_file.with_name("sided.zip"), algo=None))
    assert spec.algo is None  # from the side file
    result = run_sweep(spec, tmp_path, workers=2, progress=False)
    assert rows(result.table).equals(rows(run_serial(spec)))
    # the model's identity is part of the sweep: another model's results are refused
    other = parse_spec(spec_data(model_file))
    assert json.loads(other.to_json())["model_sha256"] == json.loads(spec.to_json())[
        "model_sha256"]
    assert other.to_json() != spec.to_json()  # (another path)


def test_arena_sweep_takes_the_model(model_file: Path) -> None:
    """The observation bounds follow the arena: only the shapes must match."""
    data = spec_data(model_file)
    data["grid"]["world"] = {"arena": [[2.0, 2.0], [3.0, 3.0]]}
    assert len(parse_spec(data).cells()) == 4


@pytest.mark.parametrize(("change", "expected"), [
    ({"controller": "model:nowhere/m.zip"}, "no such file"),
    ({"controller": "model:"}, "must be 'scripted'"),
    ({"env": "se2sim/PoseReachWorld-v0"}, "the model observes Box(4,)"),
    ({"env": "se2sim/Park-v0"}, "observes Box(4,), se2sim/Park-v0 gives Box(9,)"),
    ({"algo": "dqn"}, "run.algo must be 'ppo' or 'sac'"),
    ({"algo": "sac"}, "does not load as SAC"),
    ({"algo": None}, "pass the algorithm (run.algo = 'ppo' or 'sac')"),
])
def test_bad_model_is_one_line_naming_the_key(model_file: Path, change: dict[str, Any],
                                              expected: str) -> None:
    data = spec_data(model_file)
    data["run"] |= change
    if data["run"]["algo"] is None:
        del data["run"]["algo"]
    with pytest.raises(SpecError) as err:
        parse_spec(data)
    message = str(err.value)
    assert message.startswith("run.")
    assert expected in message
    assert "\n" not in message


def test_a_side_file_naming_another_algorithm_is_named(model_file: Path) -> None:
    # (red team: "algo must be one of ('ppo', 'sac'), got 'dqn'", no file named)
    model = model_file.with_name("dqn.zip")
    shutil.copy(model_file, model)
    side = model.with_suffix(".json")  # dqn.json, not dqn.zip.json
    side.write_text(json.dumps({"algo": "dqn", "env_id": ENV_ID}))
    data = spec_data(model)
    del data["run"]["algo"]
    with pytest.raises(SpecError) as err:
        parse_spec(data)
    assert str(err.value) == (f"run.controller = 'model:{model}': side file {side}: algo "
                              "must be 'ppo' or 'sac', got 'dqn'")
    assert parse_spec(spec_data(model)).algo == "ppo"  # run.algo wins over the side file


def test_model_acting_in_another_space(model_file: Path) -> None:
    from types import SimpleNamespace

    from gymnasium import spaces

    from se2sim.sweep import episodes
    from se2sim.sweep import spec as spec_module

    spec = parse_spec(spec_data(model_file))
    env = episodes.make_env(ENV_ID, spec.cells()[0])
    other = SimpleNamespace(observation_space=env.observation_space,
                            action_space=spaces.Box(-1.0, 1.0, (2,)))
    spec_module._check_model_spaces(spec, env.unwrapped, env, "")  # its own spaces: fine
    with pytest.raises(SpecError, match=r"the model acts in Box\(2,\), .* gives Box\(3,\)"):
        spec_module._check_model_spaces(spec, other, env, "")


def test_model_errors_naming_the_cell_and_the_scenario(model_file: Path) -> None:
    data = spec_data(model_file)
    data["grid"]["frame"] = ["body", "world"]
    with pytest.raises(SpecError, match=r"run.controller = .*grid.frame = 'world' gives"):
        parse_spec(data)
    sided = spec_data(model_file.with_name("sided.zip"), env="se2sim/PoseReachWorld-v0")
    with pytest.raises(SpecError, match=r"gives Box\(11,\) \(the model was trained on "
                                        r"se2sim/PoseReach-v0\)$"):
        parse_spec(sided)
    with pytest.raises(SpecError, match="a model drives an env"):
        parse_spec({"run": {"scenario": "reach", "controller": f"model:{model_file}"},
                    "grid": {"seeds": [0]}})
    with pytest.raises(SpecError, match=r"run\.algo is only for"):
        parse_spec({"run": {"env": ENV_ID, "algo": "ppo"}, "grid": {"seeds": [0]}})


def test_model_without_the_rl_extra(model_file: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # import raises ImportError
    with pytest.raises(SpecError, match=r"^run.controller = .* needs the 'rl' extra "
                                        r"\(stable_baselines3 is missing\)"):
        parse_spec(spec_data(model_file))


def test_cli_missing_model_exits_2_before_anything_runs(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = tmp_path / "m.toml"
    spec.write_text(f'[run]\nenv = "{ENV_ID}"\ncontroller = "model:{tmp_path}/gone.zip"\n'
                    '[grid]\nseeds = [0]\n')
    assert cli.main(["sweep", str(spec), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "run.controller" in err and "no such file" in err
    assert not (tmp_path / "out").exists()


def test_the_example_policy_spec_runs_with_a_model_in_its_place(model_file: Path,
                                                                monkeypatch) -> None:
    """scenarios/sweeps/trained_policy.toml, with its model where `se2sim train` puts it
    (run from a folder holding logs/PoseReach-v0-ppo-s0.zip and its side file): 6 cells of
    10 episodes, every episode run."""
    import tomllib

    from se2sim.sweep import load_spec

    example = Path(__file__).parents[2] / "scenarios" / "sweeps" / "trained_policy.toml"
    controller = tomllib.loads(example.read_text())["run"]["controller"]
    model = model_file.parent / controller.removeprefix("model:")
    model.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy(model_file.with_name("sided.zip"), model)
    shutil.copy(model_file.with_name("sided.json"), model.with_suffix(".json"))
    monkeypatch.chdir(model_file.parent)
    spec = load_spec(example)
    assert len(spec.cells()) == 6 and spec.episodes == 10
    table = run_serial(spec)
    assert table.num_rows == 60
