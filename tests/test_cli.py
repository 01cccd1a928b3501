"""The `se2sim` command: demo, list, run (replay has its own file)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import scenarios
from se2sim import replay
from se2sim.cli import DEMO_SCENARIOS, main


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
    assert err.startswith("se2sim: error: cannot write to") and err.count("\n") == 1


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
