"""Sweeps on the shared local Ray (2 CPUs): equal to the serial run bit for bit, whatever
the workers; a worker killed mid-task loses and duplicates nothing; --resume after a
stopped driver completes the table exactly."""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from se2sim import cli
from se2sim.sweep import (
    WALL_COLUMNS,
    StoreError,
    SweepSpec,
    SweepStopped,
    load_spec,
    parse_spec,
    run_serial,
    run_sweep,
    tasks,
)
from se2sim.sweep.episodes import run_task
from se2sim.sweep.store import ResultStore

SPEC: dict[str, Any] = {
    "run": {"env": "se2sim/PoseReachWorld-v0", "episodes": 6, "chunk": 2},
    "grid": {"seeds": [0, 7], "frame": ["world", "body"],
             "world": {"arena": [[1.5, 1.5], [3.0, 3.0]]}},
}


@pytest.fixture(scope="module")
def spec() -> SweepSpec:
    return parse_spec(SPEC)


@pytest.fixture(scope="module")
def serial(spec: SweepSpec) -> pa.Table:
    return run_serial(spec).drop_columns(list(WALL_COLUMNS))


def assert_complete(table: pa.Table, spec: SweepSpec, serial: pa.Table) -> None:
    """Every (cell, episode) exactly once, and equal to the serial run bit for bit."""
    keys = list(zip(table.column("cell").to_pylist(), table.column("episode").to_pylist(),
                    strict=True))
    assert len(keys) == len(set(keys)) == len(spec.cells()) * spec.episodes
    assert table.drop_columns(list(WALL_COLUMNS)).equals(serial)


def test_serial_run_is_deterministic(spec: SweepSpec, serial: pa.Table) -> None:
    again = run_serial(spec).drop_columns(list(WALL_COLUMNS))
    assert again.equals(serial)
    assert serial.num_rows == 8 * 6
    # the cells differ (the grid reaches the env): not one result copied everywhere
    assert len(set(serial.column("steps").to_pylist())) > 5


@pytest.mark.parametrize("workers", [1, 2])
def test_ray_equals_serial(ray_local: Any, spec: SweepSpec, serial: pa.Table, tmp_path: Path,
                           workers: int) -> None:
    result = run_sweep(spec, tmp_path, workers=workers, progress=False)
    assert (result.ran, result.skipped) == (len(tasks(spec)), 0)
    assert_complete(result.table, spec, serial)
    # what is on disk is the same table: one file per task, no temporary left
    files = sorted((tmp_path / "results").iterdir())
    assert len(files) == len(tasks(spec))
    assert all(f.name.startswith("part-") and f.suffix == ".parquet" for f in files)
    on_disk = pq.read_table(tmp_path / "results").sort_by([("cell", "ascending"),
                                                          ("episode", "ascending")])
    assert_complete(on_disk, spec, serial)
    assert result.summary.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_killed_worker_is_retried_without_loss_or_duplicates(
        ray_local: Any, spec: SweepSpec, serial: pa.Table, tmp_path: Path) -> None:
    marker = tmp_path / "crashed"
    result = run_sweep(spec, tmp_path / "out", workers=2, progress=False,
                       crash_marker=str(marker))
    assert marker.exists()  # a worker process did die (os._exit half-way through a task)
    assert_complete(result.table, spec, serial)


def test_resume_after_a_stopped_driver_completes_the_table(
        ray_local: Any, spec: SweepSpec, serial: pa.Table, tmp_path: Path) -> None:
    with pytest.raises(SweepStopped):
        run_sweep(spec, tmp_path, workers=1, progress=False, stop_after=3)
    store = ResultStore(tmp_path, spec, resume=True)
    assert len(store.done()) == 3  # what was written before the stop survives
    partial = store.table()
    assert partial.num_rows == 3 * spec.chunk
    with pytest.raises(StoreError, match="--resume completes them"):
        run_sweep(spec, tmp_path, progress=False)
    result = run_sweep(spec, tmp_path, workers=2, progress=False, resume=True)
    assert (result.ran, result.skipped) == (len(tasks(spec)) - 3, 3)
    assert_complete(result.table, spec, serial)
    # the rows written before the stop are kept as they were, wall times included (not rerun)
    def key(table: pa.Table) -> list[tuple[int, int]]:
        return list(zip(table.column("cell").to_pylist(), table.column("episode").to_pylist(),
                        strict=True))

    before = set(key(partial))
    rows = [row for row, k in zip(result.table.to_pylist(), key(result.table), strict=True)
            if k in before]
    assert rows == partial.to_pylist()
    # a resume with nothing left to do runs nothing
    again = run_sweep(spec, tmp_path, progress=False, resume=True)
    assert (again.ran, again.skipped) == (0, len(tasks(spec)))


def test_resume_refuses_another_sweeps_results(ray_local: Any, spec: SweepSpec,
                                               tmp_path: Path) -> None:
    small = parse_spec(SPEC | {"run": {"env": "se2sim/PoseReachWorld-v0", "episodes": 2}})
    run_sweep(small, tmp_path, progress=False)
    with pytest.raises(StoreError, match="another sweep"):
        run_sweep(spec, tmp_path, progress=False, resume=True)


def test_cli_sweep(ray_local: Any, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec_file = tmp_path / "s.toml"
    spec_file.write_text('[run]\nscenario = "reach"\nepisodes = 2\n'
                         '[grid]\nseeds = [0, 1]\nframe = ["body", "world"]\n')
    out = tmp_path / "out"
    assert cli.main(["sweep", str(spec_file), "--out", str(out), "--workers", "2"]) == 0
    printed = capsys.readouterr().out
    assert "8 episodes in 4 cells (4 tasks run, 0 already done)" in printed
    assert (out / "summary.png").exists()
    table = pq.read_table(out / "results")
    assert table.num_rows == 8
    assert set(table.column("frame").to_pylist()) == {"body", "world"}
    assert cli.main(["sweep", str(spec_file), "--out", str(out)]) == 2
    assert "--resume" in capsys.readouterr().err


def test_results_without_their_sweep_json_are_refused(spec: SweepSpec, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]
                                                      ) -> None:
    # (red team: rm OUT/sweep.json, then --resume with another spec: exit 0, a mixed table)
    first = tasks(spec)[0]
    ResultStore(tmp_path, spec).write(first, run_task(spec, first))
    (tmp_path / "sweep.json").unlink()
    for resume in (True, False):
        with pytest.raises(StoreError, match=r"holds task results but no sweep\.json"):
            ResultStore(tmp_path, spec, resume=resume)
    spec_file = tmp_path / "s.toml"
    spec_file.write_text('[run]\nscenario = "reach"\nepisodes = 2\n[grid]\nseeds = [0]\n')
    assert cli.main(["sweep", str(spec_file), "--out", str(tmp_path), "--resume"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no sweep.json" in err
    assert not (tmp_path / "sweep.json").exists()  # nothing written over
    assert [p.name for p in (tmp_path / "results").iterdir()] == [
        "part-c0000000-k000000.parquet"]


def test_resume_runs_a_damaged_task_file_again(ray_local: Any, spec: SweepSpec,
                                               serial: pa.Table, tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    # (red team: a truncated file, then --resume: ArrowInvalid traceback, "Parquet magic
    # bytes not found in footer", as done() went by the file names alone)
    run_sweep(spec, tmp_path, workers=2, progress=False)
    files = sorted((tmp_path / "results").iterdir())
    truncated, foreign = files[1], files[4]
    truncated.write_bytes(truncated.read_bytes()[:100])  # head -c 100
    foreign.write_bytes(files[0].read_bytes())  # readable, but another task's rows
    notices: list[str] = []
    result = run_sweep(spec, tmp_path, workers=2, progress=False, resume=True,
                       notice=notices.append)
    assert (result.ran, result.skipped) == (2, len(tasks(spec)) - 2)
    assert_complete(result.table, spec, serial)
    assert notices == [f"{f} is damaged (not its task's rows): moved to "
                       f"{tmp_path / 'damaged' / f.name}, its task runs again"
                       for f in (truncated, foreign)]
    assert sorted(p.name for p in (tmp_path / "damaged").iterdir()) == sorted(
        [truncated.name, foreign.name])


def _lines(stderr: str) -> list[str]:
    """stderr's lines, the progress bar's (tqdm's ``sweep: ...`` updates) left out."""
    return [line for line in re.split(r"[\r\n]", stderr)
            if line.strip() and not line.startswith("sweep:")]


def test_cli_resume_names_each_damaged_file_in_one_line(
        ray_local: Any, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec_file = tmp_path / "s.toml"
    spec_file.write_text('[run]\nscenario = "reach"\nepisodes = 2\n[grid]\nseeds = [0, 1]\n')
    out = tmp_path / "out"
    assert cli.main(["sweep", str(spec_file), "--out", str(out), "--workers", "2"]) == 0
    whole = pq.read_table(out / "results").drop_columns(list(WALL_COLUMNS))
    damaged = sorted((out / "results").iterdir())[1]
    damaged.write_bytes(damaged.read_bytes()[:100])
    capsys.readouterr()
    assert cli.main(["sweep", str(spec_file), "--out", str(out), "--resume"]) == 0
    captured = capsys.readouterr()
    assert _lines(captured.err) == [
        f"se2sim: {damaged} is damaged (not its task's rows): moved to "
        f"{out / 'damaged' / damaged.name}, its task runs again"]
    assert "(1 tasks run, 1 already done)" in captured.out
    again = pq.read_table(out / "results").drop_columns(list(WALL_COLUMNS))
    assert again.sort_by("cell").equals(whole.sort_by("cell"))


INTERRUPTED = '''[run]
scenario = "reach"
episodes = 40
chunk = 1
[world]
obstacles = []
[grid]
seeds = [0, 1, 2, 3]
frame = ["body", "world"]
'''


def _interrupt_after_new_files(args: list[str], results: Path, new: int
                               ) -> subprocess.CompletedProcess[str]:
    """``se2sim ARGS`` in a child, sent SIGINT once ``results`` holds ``new`` more files."""
    before = len(list(results.iterdir())) if results.is_dir() else 0
    child = subprocess.Popen([sys.executable, "-m", "se2sim", *args], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while not results.is_dir() or len(list(results.iterdir())) < before + new:
            assert child.poll() is None, child.communicate()
            assert time.monotonic() < deadline, "no task file written in 120 s"
            time.sleep(0.02)
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=120)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    return subprocess.CompletedProcess(args, child.returncode, out, err)


def test_ctrl_c_is_one_line_and_resume_completes_the_table(ray_local: Any, tmp_path: Path
                                                           ) -> None:
    # (red team: Ctrl-C mid-sweep ended the driver by a failed RAY_CHECK, "Tried to complete
    # task that was not pending", exit 1 and ~22 lines of C++ stack trace: cancelling the
    # task in flight raced its completion. It did so about one Ctrl-C in five: three here)
    spec_file = tmp_path / "s.toml"
    spec_file.write_text(INTERRUPTED)
    spec = load_spec(spec_file)
    out = tmp_path / "out"
    results = out / "results"
    args = ["sweep", str(spec_file), "--out", str(out), "--workers", "1"]
    kept: dict[str, bytes] = {}
    for resume in ([], ["--resume"], ["--resume"]):
        done = _interrupt_after_new_files(args + resume, results, 3)
        # the one line of main() for Ctrl-C, and its exit status (that of every command)
        assert (done.returncode, _lines(done.stderr)) == (2, ["se2sim: error: interrupted"]), (
            done.stderr[-3000:])
        assert done.stdout == ""
        files = {p.name: p.read_bytes() for p in results.iterdir()}
        assert all(files[name] == data for name, data in kept.items())  # kept as written
        assert all(_is_part(name) for name in files)  # no temporary left in results/
        assert len(kept) < len(files) < len(tasks(spec))
        kept = files
    result = run_sweep(spec, out, workers=2, progress=False, resume=True)
    assert (result.ran, result.skipped) == (len(tasks(spec)) - len(kept), len(kept))
    assert_complete(result.table, spec, run_serial(spec).drop_columns(list(WALL_COLUMNS)))


def _is_part(name: str) -> bool:
    return re.fullmatch(r"part-c\d{7}-k\d{6}\.parquet", name) is not None
