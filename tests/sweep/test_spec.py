"""Sweep specs: a malformed one is a one-line error naming the key, before any worker."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import pytest

from se2sim import cli
from se2sim.sweep import SpecError, episode_seed, load_spec, parse_spec, tasks

ROOT = Path(__file__).resolve().parents[2]
GOOD: dict[str, Any] = {
    "run": {"env": "se2sim/PoseReachWorld-v0", "episodes": 5, "chunk": 2},
    "grid": {"seeds": [0, 1], "frame": ["world", "body"],
             "world": {"arena": [[2.0, 2.0], [3, 3]]}},
}


def with_change(path: str, value: Any) -> dict[str, Any]:
    """GOOD with the key at dotted ``path`` set to ``value`` (``...`` deletes it)."""
    data = copy.deepcopy(GOOD)
    *parents, last = path.split(".")
    table = data
    for key in parents:
        table = table.setdefault(key, {})
    if value is ...:
        del table[last]
    else:
        table[last] = value
    return data


def test_good_spec_cells_and_tasks() -> None:
    spec = parse_spec(GOOD)
    cells = spec.cells()
    assert len(cells) == 2 * 2 * 2
    assert [c.index for c in cells] == list(range(8))
    assert cells[0].params == {"world.arena": (2.0, 2.0), "frame": "world", "seed": 0}
    assert cells[-1].params == {"world.arena": (3.0, 3.0), "frame": "body", "seed": 1}
    ts = tasks(spec)
    assert [(t.first, t.count) for t in ts[:3]] == [(0, 2), (2, 2), (4, 1)]
    assert len(ts) == 8 * 3


def test_episode_seeds_come_from_the_cell_only() -> None:
    assert episode_seed(3, 7) == episode_seed(3, 7)
    seeds = {episode_seed(s, e) for s in range(20) for e in range(50)}
    assert len(seeds) == 1000
    assert all(0 <= s < 2**63 for s in seeds)


@pytest.mark.parametrize(("path", "value", "key"), [
    ("run.env", "se2sim/Nope-v0", "run.env"),
    ("run.env", ..., "run.env"),
    ("run.episodes", 0, "run.episodes"),
    ("run.episodes", 2.5, "run.episodes"),
    ("run.chunk", True, "run.chunk"),
    ("run.controller", "ppo", "run.controller"),
    ("run.speed", 3, "run.speed"),
    ("grid.seeds", ..., "grid.seeds"),
    ("grid.seeds", [], "grid.seeds"),
    ("grid.seeds", [0, -3], "grid.seeds[1]"),
    ("grid.seeds", [1, 1], "grid.seeds"),
    ("grid.frame", ["world", "sideways"], "grid.frame[1]"),
    ("grid.world.arena", [[2.0, 2.0], [0.0, 2.0]], "grid.world.arena"),
    ("grid.world.arena", "big", "grid.world.arena"),
    ("grid.world.size", [1, 2], "config: unknown key"),
    ("grid.colour", ["red"], "grid.colour"),
    ("world.dt", -1.0, "config.dt"),
    ("run", "fast", "run"),
    ("grid.world.arena", [[2.0, 2.0], [100.0, 100.0]], "grid.world.arena = [100.0, 100.0]"),
])
def test_bad_spec_is_one_line_naming_the_key(path: str, value: Any, key: str) -> None:
    with pytest.raises(SpecError) as err:
        parse_spec(with_change(path, value))
    message = str(err.value)
    assert key in message
    assert "\n" not in message


def test_env_and_scenario_exclusive() -> None:
    with pytest.raises(SpecError, match=r"exactly one of run\.env"):
        parse_spec(with_change("run.scenario", "reach"))
    with pytest.raises(SpecError, match=r"run.scenario must be one of \['reach'\]"):
        parse_spec(with_change("run.env", ...) | {"run": {"scenario": "walls"}})


def test_example_spec_is_a_telling_one() -> None:
    """The example's success rate rises with the arena: its smallest and largest arena,
    40 episodes each (serially, about a second)."""
    import dataclasses

    from se2sim.sweep import run_serial
    from se2sim.sweep.summary import rates

    spec = load_spec(ROOT / "scenarios" / "sweeps" / "arena_size.toml")
    assert spec.scenario == "reach"
    assert spec.swept == ["world.arena", "frame"]
    assert spec.episodes * len(spec.cells()) == 1400
    (key, arenas), = spec.world_axes
    small = dataclasses.replace(spec, episodes=20, chunk=20, seeds=(0, 1), frames=("body",),
                                world_axes=((key, (arenas[0], arenas[-1])),))
    _, xs, lines = rates(small, run_serial(small))
    (success, contact, _, n), (success_big, contact_big, _, _) = lines["frame body"]
    assert xs == ["1.6 m", "2.5 m"] and n == 40
    assert success_big == 1.0 and success_big - success >= 0.3
    assert contact_big == 0.0 and contact >= 0.3


def test_summary_axis_is_to_scale_for_numbers_only() -> None:
    """Square arenas and numeric values lie at their value on the summary's x axis;
    rectangles, strings and a lone value are spaced evenly (``None``)."""
    import pyarrow as pa

    from se2sim.sweep.summary import _label, _positions

    def positions(name: str, values: list) -> list[float] | None:
        xs = list(dict.fromkeys(_label(name, v) for v in values))
        return _positions(name, xs, pa.table({name: values}))

    assert positions("world.arena", [[1.6, 1.6], [2.5, 2.5], [1.6, 1.6]]) == [1.6, 2.5]
    assert positions("world.dt", [0.1, 0.05, 0.2]) == [0.1, 0.05, 0.2]
    assert positions("world.substeps", [10, 40]) == [10.0, 40.0]
    assert positions("world.arena", [[1.0, 2.0], [2.0, 2.0]]) is None
    assert positions("frame", ["body", "world"]) is None
    assert positions("world.walls", [True, False]) is None
    assert positions("world.dt", [0.1]) is None


def test_cli_bad_spec_exits_2_with_one_line(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    spec = tmp_path / "bad.toml"
    spec.write_text('[run]\nenv = "se2sim/PoseReach-v0"\nepisodes = -1\n[grid]\nseeds = [0]\n')
    assert cli.main(["sweep", str(spec), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "run.episodes" in err and str(spec) in err
    assert not (tmp_path / "out").exists()  # refused before anything ran
    spec.write_text("[run\n")
    assert cli.main(["sweep", str(spec)]) == 2
    assert "is not valid TOML" in capsys.readouterr().err
    assert cli.main(["sweep", str(tmp_path / "missing.toml")]) == 2
    assert "cannot read" in capsys.readouterr().err


def test_a_spec_that_is_not_utf8_is_one_line_naming_the_file(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # (red team: a UnicodeDecodeError traceback, read outside load_spec's try)
    spec = tmp_path / "s.toml"
    spec.write_bytes(b"\xff\xfe bad")
    with pytest.raises(SpecError, match=r"s\.toml is not UTF-8 text \(byte 0: b'\\xff'\)"):
        load_spec(spec)
    assert cli.main(["sweep", str(spec), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"se2sim: error: {spec} is not UTF-8")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("run", [{"env": "se2sim/PoseReachObstacles-v0"},
                                 {"scenario": "reach"}])
def test_a_world_the_physics_refuses_is_refused_before_any_worker(run: dict[str, Any]) -> None:
    """WorldConfig takes a 1.5 m arena with its default obstacles; the physics (World) does
    not: the spec builds every world once, so the error names the cell, not a worker."""
    data = {"run": run, "grid": {"seeds": [0], "world": {"arena": [[4.0, 4.0], [1.5, 1.5]]}}}
    with pytest.raises(SpecError, match=r"^grid.world.arena = \[1.5, 1.5\]: config: obstacle "
                                        r"0 \(box\) at \(-1.25, 1.2\) is outside"):
        parse_spec(data)
    data["grid"]["world"]["arena"] = [[4.0, 4.0], [3.4, 3.4]]
    assert len(parse_spec(data).cells()) == 2
