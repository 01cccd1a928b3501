"""--record: one .rrd per episode, named by cell and episode, each re-simulating bit for bit
(``se2sim replay --check``), and the rows exactly those of the same sweep unrecorded."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pyarrow as pa
import pytest

from se2sim import cli, replay
from se2sim.sweep import (
    RECORDINGS,
    WALL_COLUMNS,
    SweepSpec,
    parse_spec,
    recording_name,
    run_serial,
    run_sweep,
)

ENV: dict[str, Any] = {  # obstacles: contacts happen, movable obstacles get pushed
    "run": {"env": "se2sim/PoseReachObstacles-v0", "episodes": 3, "chunk": 2},
    "grid": {"seeds": [0, 5], "world": {"arena": [[3.4, 3.4], [5.0, 5.0]]}},
}
REACH: dict[str, Any] = {  # the 1.6 m arena makes episodes fail (a wall touched)
    "run": {"scenario": "reach", "episodes": 4, "chunk": 3},
    "world": {"obstacles": []},
    "grid": {"seeds": [0], "frame": ["body", "world"], "world": {"arena": [[1.6, 1.6]]}},
}


def rows(table: pa.Table) -> pa.Table:
    return table.drop_columns(list(WALL_COLUMNS))


def recordings_of(table: pa.Table, out: Path) -> list[Path]:
    """The recording of each row, in the table's order."""
    return [out / recording_name(c, e) for c, e in
            zip(table.column("cell").to_pylist(), table.column("episode").to_pylist(),
                strict=True)]


def assert_recorded(table: pa.Table, out: Path) -> None:
    """One recording per row, no other file, each of the row's episode (its properties,
    its steps) and re-simulating bit for bit."""
    paths = recordings_of(table, out)
    assert sorted(p for p in (out / RECORDINGS).rglob("*") if p.is_file()) == sorted(paths)
    for path, row in zip(paths, table.to_pylist(), strict=True):
        rec = replay.load(path)
        assert rec.properties["sweep_cell"] == str(row["cell"])
        assert rec.properties["sweep_episode"] == str(row["episode"])
        assert rec.properties["sweep_episode_seed"] == str(row["episode_seed"])
        assert len(rec.episodes) == 1
        assert len(rec.episodes[0].commands) == row["steps"]
        report = replay.check(rec)
        assert report.ok, str(report)
        assert report.steps == row["steps"]


@pytest.mark.parametrize("data", [ENV, REACH], ids=["env", "reach"])
def test_recording_keeps_the_rows_and_every_episode_replays(data: dict[str, Any],
                                                            tmp_path: Path) -> None:
    spec = parse_spec(data)
    plain = run_serial(spec)
    recorded = run_serial(spec, record_dir=tmp_path)
    assert rows(recorded).equals(rows(plain))
    assert_recorded(recorded, tmp_path)
    if spec.scenario:  # failed episodes are recorded as well, up to where they stopped
        assert not all(recorded.column("success").to_pylist())
    else:
        assert sum(recorded.column("contacts").to_pylist()) > 0


def test_record_on_ray_and_from_the_cli(ray_local: Any, tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    spec: SweepSpec = parse_spec(ENV)
    result = run_sweep(spec, tmp_path / "api", workers=2, progress=False, record=True)
    assert rows(result.table).equals(rows(run_serial(spec)))
    assert_recorded(result.table, tmp_path / "api")
    # a sweep without --record writes no recording
    bare = run_sweep(spec, tmp_path / "bare", workers=2, progress=False)
    assert not (tmp_path / "bare" / RECORDINGS).exists()
    assert rows(bare.table).equals(rows(result.table))
    # the command: --record, then the printed recording passes se2sim replay --check
    spec_file = tmp_path / "s.toml"
    spec_file.write_text('[run]\nscenario = "reach"\nepisodes = 2\n[world]\nobstacles = []\n'
                         '[grid]\nseeds = [3]\nworld.arena = [[1.6, 1.6], [2.0, 2.0]]\n')
    out = tmp_path / "cli"
    assert cli.main(["sweep", str(spec_file), "--out", str(out), "--record"]) == 0
    printed = capsys.readouterr().out
    first = out / recording_name(0, 0)
    assert f"wrote {first}" in printed
    assert cli.main(["replay", "--check", str(first)]) == 0
    assert "match bit for bit" in capsys.readouterr().out
    assert len(list((out / RECORDINGS).rglob("*.rrd"))) == 4


def test_help_states_the_cost(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        cli.main(["sweep", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--record" in text and "ms" in text and "kB per episode" in text
