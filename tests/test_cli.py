"""The `se2sim` command: demo, list, run (replay has its own file)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import pytest

import scenarios
from se2sim import replay
from se2sim.cli import DEMO_SCENARIOS, main, scenario_options
from se2sim.world import Obstacle, WorldConfig


def test_list_names_every_scenario_with_its_description(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for name in scenarios.available():
        line = next(line for line in out.splitlines() if line.split()[0] == name)
        assert scenarios.describe(name) in line
    assert {"body_vs_world", "camera", "walls", "order_matters", "reach"} <= set(
        scenarios.available())


def test_run_an_unknown_scenario_lists_the_known_ones(capsys):
    assert main(["run", "no_such_scenario"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown scenario 'no_such_scenario'" in err
    for name in scenarios.available():
        assert name in err


def test_run_writes_into_out_and_says_how_to_open_it(capsys, tmp_path):
    assert main(["run", "order_matters", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    png = tmp_path / "order_matters.png"
    assert f"wrote {png}" in out and png.stat().st_size > 10_000


def test_run_no_record_writes_no_recording(tmp_path):
    assert main(["run", "body_vs_world", "--out", str(tmp_path), "--no-record"]) == 0
    assert not list(tmp_path.glob("*.rrd"))
    assert (tmp_path / "body_vs_world.png").exists()


def test_demo_writes_the_three_lecture_scenarios_and_they_replay(capsys, tmp_path):
    assert main(["demo", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "open a recording with:  rerun " in out
    for name in DEMO_SCENARIOS:
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000
        report = replay.check(tmp_path / f"{name}.rrd")
        assert report.ok and report.steps > 0, str(report)


def test_a_missing_subcommand_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as info:
        main([])
    assert info.value.code == 2


def test_the_console_script_runs_from_another_directory(tmp_path):
    """The installed entry point, as a user runs it (no repository on sys.path)."""
    done = subprocess.run([sys.executable, "-c", "from se2sim.cli import main; "
                           "raise SystemExit(main(['list']))"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    assert "body_vs_world" in done.stdout
    assert not any(Path(tmp_path).iterdir())


def test_demo_into_a_file_is_a_one_line_error(capsys, tmp_path):
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("x")
    assert main(["demo", "--out", str(blocker)]) == 2
    err = capsys.readouterr().err
    assert err == f"se2sim: error: --out {blocker} is not a folder\n"


def test_a_negative_seed_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as info:
        main(["run", "reach", "--seed", "-5"])
    assert info.value.code == 2
    assert "must be an integer ≥ 0, got -5" in capsys.readouterr().err


def test_a_seed_that_is_not_a_number_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as info:
        main(["run", "reach", "--seed", "abc"])
    assert info.value.code == 2
    assert "must be an integer ≥ 0, got 'abc'" in capsys.readouterr().err


# -- one-line errors and help ---------------------------------------------------------------
def one_line_error(capsys, argv: list[str]) -> str:
    """Run ``se2sim argv`` in-process, expecting the one-line exit-2 error; its text."""
    try:
        code = main(argv)
    except SystemExit as exit_:  # argparse's usage errors
        code = exit_.code
    out, err = capsys.readouterr()
    assert code == 2, (out, err)
    assert "Traceback" not in err and err.endswith("\n") and err.count("\n") == 1, err
    return err.rstrip("\n")


@pytest.fixture
def unwritable(tmp_path):
    """A folder this process cannot create files in: a read-only folder, or (as root, whom
    permissions do not stop) a read-only place of the system's."""
    folder = tmp_path / "read-only"
    folder.mkdir()
    folder.chmod(0o555)
    candidates = [folder, Path("/sys/kernel"), Path("/proc/sys")]
    try:
        for place in candidates:
            try:
                (place / "probe").write_bytes(b"")
            except OSError:
                yield place
                return
            (place / "probe").unlink()
        pytest.skip("no folder here refuses this process's writes")
    finally:
        folder.chmod(0o755)


def test_run_into_an_unwritable_folder_is_a_one_line_error(capsys, unwritable):
    err = one_line_error(capsys, ["run", "walls", "--out", str(unwritable)])
    assert err.startswith(f"se2sim: error: cannot write into the folder {unwritable}: ")


def test_run_into_a_file_or_below_one_says_it_is_not_a_folder(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert one_line_error(capsys, ["run", "walls", "--out", str(blocker)]) == \
        f"se2sim: error: --out {blocker} is not a folder"
    below = blocker / "sub" / "dir"
    assert one_line_error(capsys, ["run", "walls", "--out", str(below)]) == \
        f"se2sim: error: --out {below}: {blocker} is not a folder"
    assert blocker.read_text() == "x"


def test_a_recording_that_cannot_be_created_is_a_one_line_error_naming_it(capsys, tmp_path):
    (tmp_path / "body_vs_world.rrd").mkdir()  # a folder where the .rrd goes
    err = one_line_error(capsys, ["run", "body_vs_world", "--out", str(tmp_path)])
    assert err == f"se2sim: error: cannot write {tmp_path / 'body_vs_world.rrd'}: Is a directory"


def test_rerun_failing_to_write_is_a_one_line_error_naming_the_file(capsys, monkeypatch,
                                                                    tmp_path, unwritable):
    """rerun's file sink raises RuntimeError, not OSError."""
    import rerun as rr

    def run(out_dir, *, record=True, seed=None, fmt="png"):
        rr.RecordingStream("se2sim-test").save(unwritable / "saved.rrd")
        return []

    monkeypatch.setattr(scenarios, "available", lambda: {"saves": fake_scenario("S.", run)})
    err = one_line_error(capsys, ["run", "saves", "--out", str(tmp_path)])
    assert err.startswith("se2sim: error: cannot write the recording: ")
    assert str(unwritable / "saved.rrd") in err


def test_a_figure_that_cannot_be_written_is_a_one_line_error_naming_it(capsys, tmp_path):
    (tmp_path / "order_matters.png").mkdir()
    err = one_line_error(capsys, ["run", "order_matters", "--out", str(tmp_path), "--no-record"])
    assert err.startswith(f"se2sim: error: cannot write {tmp_path / 'order_matters.png'}: ")


@pytest.mark.parametrize("argv", [["run"], ["run", "walls", "--colour"], ["replay"],
                                  ["nonsense"], ["run", "walls", "--format", "jpg"],
                                  ["run", "walls", "--seed", "x"]])
def test_usage_errors_are_one_line(capsys, argv):
    err = one_line_error(capsys, argv)
    assert re.match(r"^se2sim( run| replay)?: error: .+ \(see 'se2sim( run| replay)? --help'\)$",
                    err), err


def test_an_unknown_figure_format_names_the_known_ones(capsys):
    err = one_line_error(capsys, ["run", "walls", "--format", "jpg"])
    assert "argument --format: must be png, pdf or svg, got 'jpg'" in err


def help_text(capsys, argv: list[str]) -> str:
    with pytest.raises(SystemExit) as info:
        main([*argv, "--help"])
    assert info.value.code == 0
    return capsys.readouterr().out


@pytest.mark.parametrize("argv", [[], ["demo"], ["list"], ["run"], ["replay"], ["train"],
                                  ["eval"], ["bench"]])
def test_help_texts_have_no_markup(capsys, argv):
    text = help_text(capsys, argv)
    assert "usage: se2sim" in text
    for markup in ("``", ":func:", ":class:", ":meth:", "**"):
        assert markup not in text, (argv, markup)


def test_top_level_help_names_every_command_and_examples(capsys):
    text = help_text(capsys, [])
    for command in ("demo", "list", "run", "replay", "train", "eval", "bench"):
        assert re.search(rf"^    {command} +\S", text, re.MULTILINE), command
    assert "se2sim replay logs/walls.rrd --web" in text


def scenario_lines(text: str) -> dict[str, str]:
    """The lines of ``run --help`` below its scenario heading: name → the options shown."""
    rows = text.split("each one uses ('se2sim list' describes them):\n", 1)[1].splitlines()
    return {row.split()[0]: row.split(None, 1)[1] for row in rows if row.strip()}


def test_run_help_lists_every_scenario_on_one_line(capsys):
    shown = scenario_lines(help_text(capsys, ["run"]))
    assert set(shown) == set(scenarios.available())


def fake_scenario(doc: str, run) -> ModuleType:
    module = ModuleType("fake")
    module.__doc__ = doc
    module.run = run  # type: ignore[attr-defined]
    return module


@pytest.fixture
def fakes(monkeypatch, tmp_path):
    """Three scenarios, each with the options its run takes; ``calls`` records each call."""
    calls: list[dict] = []

    def fixed(out_dir, *, record=True, fmt="png"):
        calls.append({"name": "fixed", "record": record, "fmt": fmt})
        return [Path(out_dir) / "fixed.txt"]

    def seeded(out_dir, *, record=True, seed=None, fmt="png"):
        calls.append({"name": "seeded", "seed": seed})
        return []

    def worldly(out_dir, *, record=True, seed=None, fmt="png", config=None):
        calls.append({"name": "worldly", "seed": seed, "config": config})
        if config is not None and config.dt > 0.5:
            raise RuntimeError("worldly: the robot never reached the goal")
        return []

    found = {"fixed": fake_scenario("Fixed.", fixed),
             "seeded": fake_scenario("Seeded.", seeded),
             "worldly": fake_scenario("Worldly.", worldly)}
    monkeypatch.setattr(scenarios, "available", lambda: found)
    return calls


def test_run_help_says_which_scenario_uses_which_option(capsys, fakes):
    assert scenario_lines(help_text(capsys, ["run"])) == {
        "fixed": "(neither)", "seeded": "--seed", "worldly": "--seed, --config"}


def test_run_passes_the_options_a_scenario_uses(capsys, fakes, tmp_path):
    assert main(["run", "fixed", "--out", str(tmp_path), "--format", "svg", "--no-record"]) == 0
    assert main(["run", "seeded", "--out", str(tmp_path), "--seed", "7"]) == 0
    assert fakes == [{"name": "fixed", "record": False, "fmt": "svg"},
                     {"name": "seeded", "seed": 7}]


@pytest.mark.parametrize(("name", "option", "able"), [
    ("fixed", ["--seed", "3"], "seeded, worldly"),
    ("seeded", ["--config", "world.toml"], "worldly"),
])
def test_an_option_the_scenario_does_not_use_is_a_one_line_error(capsys, fakes, tmp_path,
                                                                  name, option, able):
    err = one_line_error(capsys, ["run", name, "--out", str(tmp_path), *option])
    assert err == (f"se2sim: error: scenario {name!r} does not use {option[0]}; the scenarios "
                   f"that do: {able}")
    assert fakes == []


def test_run_with_config_runs_the_scenario_in_that_world(capsys, fakes, tmp_path):
    world = WorldConfig(arena=(3.0, 2.0), obstacles=(Obstacle("circle", 0.5, 0.5),), dt=0.05)
    path = world.to_file(tmp_path / "world.toml")
    assert main(["run", "worldly", "--out", str(tmp_path), "--config", str(path)]) == 0
    assert fakes == [{"name": "worldly", "seed": None, "config": world}]


def test_a_world_the_scenario_refuses_is_a_one_line_error(capsys, fakes, tmp_path):
    path = WorldConfig(dt=1.0).to_file(tmp_path / "slow.toml")
    err = one_line_error(capsys, ["run", "worldly", "--out", str(tmp_path), "--config", str(path)])
    assert err == (f"se2sim: error: worldly in the world of {path}: worldly: the robot never "
                   "reached the goal")


@pytest.mark.parametrize(("text", "message"), [
    ("dt = 0.1\n[robot]\nmass = = 3\n", "{path} is not valid TOML: Invalid value (at line 3, "
                                        "column 8)"),
    ('[[obstacles]]\nshape = "box"\n[[obstacles]]\nshape = "circle"\nradius = -1.0\n',
     "{path}: config.obstacles[1] (circle): radius must be in [0.001, 1000] m, got -1.0"),
    ("dt = 100.0\n", "{path}: config.dt must be in [0.0001, 10] s, got 100.0"),
])
def test_a_bad_config_file_is_a_one_line_error_naming_it(capsys, fakes, tmp_path, text,
                                                         message):
    path = tmp_path / "world.toml"
    path.write_text(text, encoding="utf-8")
    err = one_line_error(capsys, ["run", "worldly", "--out", str(tmp_path), "--config", str(path)])
    assert err == "se2sim: error: " + message.format(path=path)
    assert fakes == []


def test_a_missing_config_file_is_a_one_line_error(capsys, fakes, tmp_path):
    path = tmp_path / "nowhere.toml"
    err = one_line_error(capsys, ["run", "worldly", "--out", str(tmp_path), "--config", str(path)])
    assert err == f"se2sim: error: cannot read --config {path}: No such file or directory"


def test_every_scenario_runs_in_a_given_world_or_refuses_it_in_one_line(capsys, tmp_path):
    path = WorldConfig().to_file(tmp_path / "world.toml")
    for name, module in scenarios.available().items():
        argv = ["run", name, "--out", str(tmp_path / name), "--config", str(path), "--no-record"]
        if "--config" in scenario_options(module):
            assert main(argv) == 0, capsys.readouterr().err
            assert list((tmp_path / name).glob(f"{name}.png"))
        else:
            err = one_line_error(capsys, argv)
            assert err.startswith(f"se2sim: error: scenario {name!r} does not use --config")


@pytest.mark.parametrize(("fmt", "magic"), [("pdf", b"%PDF-"), ("svg", b"<?xml"),
                                            ("png", b"\x89PNG")])
def test_run_writes_the_figure_in_the_format_asked(capsys, tmp_path, fmt, magic):
    assert main(["run", "order_matters", "--out", str(tmp_path), "--no-record",
                 "--format", fmt]) == 0
    figure = tmp_path / f"order_matters.{fmt}"
    assert f"wrote {figure}" in capsys.readouterr().out
    assert figure.read_bytes().startswith(magic)
    assert [p.name for p in tmp_path.iterdir()] == [figure.name]


def test_output_into_a_closed_pipe_ends_quietly(tmp_path):
    """``se2sim list | head -1``: the reader leaves early; no traceback, exit 1."""
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        done = subprocess.run([sys.executable, "-c", "from se2sim.cli import main; "
                               "raise SystemExit(main(['list']))"],
                              stdout=write_end, stderr=subprocess.PIPE, text=True, timeout=120,
                              check=False, cwd=tmp_path)
    finally:
        os.close(write_end)
    assert done.returncode == 1
    assert done.stderr == ""


def test_a_recording_another_recorder_holds_is_a_one_line_error(capsys, tmp_path):
    """Two runs into one folder at once: the second is refused, the first's file kept."""
    from se2sim.record import Recorder

    with Recorder("body_vs_world", path=tmp_path / "body_vs_world.rrd"):
        err = one_line_error(capsys, ["run", "body_vs_world", "--out", str(tmp_path)])
    assert err.startswith(f"se2sim: error: path {tmp_path / 'body_vs_world.rrd'} is being "
                          "written by another Recorder")


def test_demo_passes_the_format_to_each_lecture_scenario(capsys, monkeypatch, tmp_path):
    asked: list[tuple[str, str, bool]] = []

    def fake(name: str) -> ModuleType:
        def run(out_dir, *, record=True, seed=None, fmt="png"):
            asked.append((name, fmt, record))
            return []
        return fake_scenario(f"{name}.", run)

    monkeypatch.setattr(scenarios, "available", lambda: {n: fake(n) for n in DEMO_SCENARIOS})
    assert main(["demo", "--out", str(tmp_path), "--format", "pdf"]) == 0
    assert asked == [(name, "pdf", True) for name in DEMO_SCENARIOS]


def test_train_into_a_file_says_it_is_not_a_folder_before_training(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert one_line_error(capsys, ["train", "se2sim/PoseReach-v0", "--out", str(blocker)]) == \
        f"se2sim: error: --out {blocker} is not a folder"


def test_run_config_is_the_world_the_scenario_runs_and_records(capsys, tmp_path):
    world = WorldConfig(arena=(6.0, 5.0), dt=0.05, obstacles=(
        Obstacle("box", 2.0, -1.5, 0.3, size=(0.4, 0.3)),))
    path = world.to_file(tmp_path / "world.toml")
    for name in ("body_vs_world", "camera", "walls", "reach"):
        out = tmp_path / name
        code = main(["run", name, "--out", str(out), "--config", str(path)])
        if name == "walls":  # it pushes the movable box, and this world has none
            assert code == 2
            (line,) = capsys.readouterr().err.strip().splitlines()  # one line
            assert line.endswith(
                "walls: its world has no movable obstacle for the robot to push")
        else:  # recorded in that world
            assert code == 0 and replay.load(out / f"{name}.rrd").config == world, name
    assert scenario_options(scenarios.available()["order_matters"]) == []


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full (a full disk)")
def test_a_full_disk_under_run_is_one_line_without_reruns_own_log(tmp_path):
    (tmp_path / "body_vs_world.rrd").symlink_to("/dev/full")
    env = {k: v for k, v in os.environ.items() if k != "RUST_LOG"}
    done = subprocess.run([sys.executable, "-m", "se2sim", "run", "body_vs_world", "--out",
                           str(tmp_path)], capture_output=True, text=True, env=env,
                          timeout=120)
    assert done.returncode == 2
    (line,) = done.stderr.strip().splitlines()  # (rerun's WARN line once followed it)
    assert line.startswith("se2sim: error: cannot write the recording") and "\x1b" not in line


def test_run_offers_replay_check_only_for_a_recording_of_a_world(capsys, tmp_path):
    assert main(["run", "se3_deltas", "--out", str(tmp_path / "a")]) == 0
    out = capsys.readouterr().out
    assert "rerun " in out and "replay --check" not in out  # 3D frames: the viewer only
    assert main(["run", "body_vs_world", "--out", str(tmp_path / "b")]) == 0
    assert "se2sim replay --check" in capsys.readouterr().out


def test_the_command_ignores_ctrl_c_once_its_work_is_done():
    # (red team: a Ctrl-C landing while the interpreter shut down, closing recordings,
    # ended the command by SIGINT, rc -2, after it had printed its results)
    code = ("import signal; from se2sim.cli import entry; status = entry(['list']); "
            "print(status, signal.getsignal(signal.SIGINT) is signal.SIG_IGN)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)
    assert done.stdout.strip().splitlines()[-1] == "0 True", done.stderr


def test_bench_skips_what_needs_a_missing_extra_and_names_every_failure(
        capsys, tmp_path, monkeypatch):
    """(Newcomer: with only the extra 'bench', `se2sim bench` stopped at bench_learn's
    traceback and never ran the rest.) A benchmark whose extra is missing is skipped with
    the install line; a failing one does not stop the others; the failures are named."""
    import se2sim.cli as cli

    for name, code in (("bench_alpha", 0), ("bench_beta", 3), ("bench_gamma", 0),
                       ("bench_needs", 0)):
        (tmp_path / f"{name}.py").write_text(f"print('ran {name}')\nraise SystemExit({code})\n")
    monkeypatch.setattr(cli, "BENCH_DIR", tmp_path)
    monkeypatch.setattr(cli, "BENCH_EXTRAS", {"bench_needs": ("rl", ("no_such_module_xyz",))})
    assert main(["bench"]) == 2
    out, err = capsys.readouterr()
    assert "== bench_needs.py: skipped, it needs the extra 'rl' (no_such_module_xyz " \
           "missing): pip install -e '.[rl]'" in out
    assert err.strip() == "se2sim: error: failed: bench_beta.py (exit code 3)"
    assert main(["bench", "alpha", "gamma"]) == 0
    assert main(["bench", "nope"]) == 2
    assert "no benchmark bench_nope; there are: alpha, beta, gamma, needs" in \
        capsys.readouterr().err
