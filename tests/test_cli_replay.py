"""``se2sim replay FILE``: summary, ``--check``, ``--export``, and one-line errors.

Called in-process through ``se2sim.cli.main([...])`` (stdout/stderr via capsys), and a
couple of times through the installed console script in a subprocess. No display, no
network; every file lives under ``tmp_path``.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import urllib.request
from decimal import Decimal
from pathlib import Path

import numpy as np
import pytest
import rerun as rr

from se2sim import SE2, __version__, replay
from se2sim.cli import main
from se2sim.record import Recorder
from se2sim.world import Obstacle, World, WorldConfig

FRAMES = ("body", "world", "aligned")
TARGETS = ("robot", "camera")


def commands(n: int, seed: int, *, wall: bool = False) -> list[tuple[SE2, str, str]]:
    """Small forward-biased deltas through every frame and target; ``wall``: first drive
    30 steps of 0.1 m from the origin into the east wall."""
    rng = np.random.default_rng(seed)
    cmds = [(SE2.from_xytheta(0.1, 0.0, 0.0), "body", "robot")] * (30 if wall else 0)
    for k in range(n - len(cmds)):
        frame, target = FRAMES[k % 3], TARGETS[(k // 3) % 2]
        dtheta = rng.uniform(-0.03, 0.03) if frame == "world" else rng.uniform(-0.2, 0.2)
        cmds.append((SE2.from_xytheta(rng.uniform(0.0, 0.06), rng.uniform(-0.02, 0.02),
                                      dtheta), frame, target))
    return cmds


class Episode:
    def __init__(self, world: World, cmds) -> None:
        self.cmds = cmds
        self.poses, self.times, self.contacts = [world.pose], [world.time], []
        for delta, frame, target in cmds:
            result = world.step(delta, frame, target)
            self.poses.append(result.pose)
            self.times.append(result.time)
            self.contacts.append(result.contact)


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    """Two episodes: 40 free steps from a start pose, then 45 steps into the east wall."""
    path = tmp_path_factory.mktemp("cli") / "good.rrd"
    with Recorder("cli test", path=path, flush_every=10) as rec:
        world = World(WorldConfig(), recorder=rec)
        world.reset(SE2.from_xytheta(-0.5, 0.2, 0.4))
        first = Episode(world, commands(40, seed=1))
        world.reset()
        second = Episode(world, commands(45, seed=2, wall=True))
    assert not any(first.contacts) and any(second.contacts)
    return path, [first, second]


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(["replay", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code: int, err: str) -> None:
    assert code != 0
    assert "Traceback" not in err
    assert err.startswith("se2sim: error: ")
    assert err.endswith("\n") and err.count("\n") == 1, err


# -- summary, check -------------------------------------------------------------------------
def test_summary_gives_steps_and_final_pose_of_each_episode(capsys, good):
    path, episodes = good
    code, out, err = run(capsys, str(path))
    assert code == 0 and err == ""
    assert "scenario: cli test" in out
    assert "truncated" not in out
    for e, ep in enumerate(episodes):
        T = ep.poses[-1]
        line = next(x for x in out.splitlines() if x.strip().startswith(f"episode {e}:"))
        assert f"{len(ep.cmds)} steps" in line
        # (a negative value that rounds to zero prints as 0.0000, not -0.0000: newcomer)
        assert f"final pose x={T.x:z.4f} m y={T.y:z.4f} m θ={T.theta:z.4f} rad" in line
        assert "-0.0000" not in line
        assert f"contact steps: {sum(ep.contacts)}" in line


def test_check_exits_0_on_a_good_recording(capsys, good):
    path, _ = good
    code, out, _ = run(capsys, str(path), "--check")
    assert code == 0
    assert "all 85 steps match bit for bit" in out


def rewrite_config(path: Path, out: Path, change) -> Path:
    """A copy of the recording ``path`` whose stored world config is ``change(config)``."""
    reader = rr.chunk.RrdReader(path)
    (entry,) = reader.recordings()
    chunks = []
    for chunk in reader.stream():
        if chunk.entity_path == "/__properties/se2sim":
            batch = chunk.to_record_batch()
            props = {n: batch.column(n)[0].as_py()[0] for n in batch.schema.names
                     if not n.startswith("rerun")}
            props["config_toml"] = change(WorldConfig.from_toml(props["config_toml"])).to_toml()
            chunk = rr.chunk.Chunk.from_property("se2sim", rr.AnyValues(**props))
        chunks.append(chunk)
    rr.chunk.LazyChunkStream.from_iter(chunks).write_rrd(
        out, application_id=entry.application_id, recording_id=entry.recording_id)
    return out


def test_check_exits_1_when_the_recorded_world_was_changed(capsys, good, tmp_path):
    """Rewrite the file with an extra obstacle on the first episode's path (see
    test_replay.py for the exact-step version of this)."""
    path, episodes = good
    where = episodes[0].poses[30]
    changed = rewrite_config(path, tmp_path / "changed.rrd", lambda config: config.replace(
        obstacles=(*config.obstacles, Obstacle("circle", where.x, where.y, radius=0.1))))
    code, out, err = run(capsys, str(changed), "--check")
    assert code == 1, out + err
    assert "diverges at episode 0, step " in out
    step = int(out.split("diverges at episode 0, step ")[1].split()[0])
    assert 1 <= step <= 30


def test_check_of_a_command_the_changed_world_refuses_is_a_divergence(capsys, good, tmp_path):
    path, _ = good
    changed = rewrite_config(path, tmp_path / "strict.rrd",
                             lambda config: config.replace(max_delta_translation=1e-3))
    code, out, err = run(capsys, str(changed), "--check")
    assert code == 1 and "Traceback" not in err
    assert "diverges at episode 0, step 1 (refused: delta translation" in out


OLD_CONTACTS = Path(__file__).parent / "data" / "se2sim-0.2.0-contacts.rrd"  # see test_replay
CONTACT_NOTE = ("recorded with se2sim 0.2.0, whose world resolves contacts differently from "
                f"{__version__}: steps with contact are expected to differ")


def test_check_of_a_0_2_0_recording_says_its_contacts_resolve_differently(capsys):
    code, out, err = run(capsys, str(OLD_CONTACTS), "--check")
    assert code == 0, out + err
    # the sentence, whether this world reproduced the contacts or diverged at one
    assert any(line.startswith(f"  {CONTACT_NOTE}") for line in out.splitlines())


def test_check_of_a_0_2_0_recording_exits_0_on_a_contact_step_divergence(capsys, tmp_path):
    def heavier_box(config: WorldConfig) -> WorldConfig:
        obstacles = [dataclasses.replace(o, mass=3.0 * o.mass) if o.movable else o
                     for o in config.obstacles]
        return config.replace(obstacles=tuple(obstacles))

    heavy = rewrite_config(OLD_CONTACTS, tmp_path / "heavy.rrd", heavier_box)
    code, out, err = run(capsys, str(heavy), "--check")
    assert code == 0, out + err
    assert "diverges at episode 0, step " in out and "a step with contact" in out
    assert f"{CONTACT_NOTE}; this one did, and the steps after it were not compared" in out


def test_check_of_a_0_2_0_recording_exits_1_on_a_free_step_divergence(capsys, tmp_path):
    moved = rewrite_config(OLD_CONTACTS, tmp_path / "camera.rrd", lambda config: config.replace(
        camera=dataclasses.replace(config.camera, x=config.camera.x + 0.02)))
    code, out, err = run(capsys, str(moved), "--check")
    assert code == 1, out + err
    assert "diverges at episode 0, step 1 (" in out and "a step without contact" in out
    assert f"{CONTACT_NOTE}, but this step had none: the difference is real" in out


# -- export ---------------------------------------------------------------------------------
def expected_columns(episodes) -> dict[str, list]:
    cols: dict[str, list] = {k: [] for k in (
        "episode", "step", "time", "x", "y", "theta", "dx", "dy", "dtheta", "frame", "target",
        "contact")}
    for e, ep in enumerate(episodes):
        # θ of a batch (np.arctan2) can differ from a single pose's θ (math.atan2) by an ulp;
        # the export, like any user of Recording.episodes, reads the batch
        thetas = SE2.stack(ep.poses).theta
        assert np.allclose(thetas, [T.theta for T in ep.poses], rtol=0.0, atol=1e-15)
        for k, (T, theta) in enumerate(zip(ep.poses, thetas.tolist(), strict=True)):
            cmd = ep.cmds[k - 1] if k else None
            d = cmd[0].as_xytheta().tolist() if cmd else [math.nan] * 3
            row = (e, k, ep.times[k], T.x, T.y, theta, *d, cmd[1] if cmd else "",
                   cmd[2] if cmd else "", bool(ep.contacts[k - 1]) if cmd else False)
            for name, value in zip(cols, row, strict=True):
                cols[name].append(value)
    return cols


def test_export_csv_matches_the_recording(capsys, good, tmp_path):
    path, episodes = good
    out_csv = tmp_path / "out.csv"
    code, out, _ = run(capsys, str(path), "--export", str(out_csv))
    assert code == 0 and f"exported {out_csv}" in out
    with out_csv.open(encoding="utf-8", newline="") as f:
        rows = list(csv.DictReader(f))
    want = expected_columns(episodes)
    assert len(rows) == len(want["step"]) == 40 + 1 + 45 + 1
    for name, values in want.items():
        got = [r[name] for r in rows]
        if name in ("episode", "step"):
            assert [int(v) for v in got] == values
        elif name in ("frame", "target"):
            assert got == values
        elif name == "contact":
            assert got == [str(v) for v in values]
        elif name == "time":  # step × dt (0.1 s) as an exact decimal; the world's sum drifts
            assert [Decimal(v) for v in got] == [Decimal(int(r["step"])) / 10 for r in rows]
            assert np.allclose(np.asarray(got, dtype=np.float64), values, rtol=0.0, atol=1e-12)
        else:  # floats written with repr: they read back exactly
            assert np.array_equal(np.asarray(got, dtype=np.float64), np.asarray(values),
                                  equal_nan=True), name


def test_export_npz_matches_the_recording(capsys, good, tmp_path):
    path, episodes = good
    out_npz = tmp_path / "out.npz"
    code, _, _ = run(capsys, str(path), "--export", str(out_npz))
    assert code == 0
    want = expected_columns(episodes)
    with np.load(out_npz) as data:
        assert set(want) <= set(data.files)  # also labels, camera and obstacle poses
        for name, values in want.items():
            got = data[name]
            if name in ("frame", "target"):
                assert got.tolist() == values
            elif name == "time":  # the float64 nearest step × 0.1 s
                assert got.tolist() == [int(k) / 10 for k in data["step"]]
            else:
                assert np.array_equal(got, np.asarray(values), equal_nan=name not in (
                    "episode", "step", "contact")), name
        assert data["contact"].dtype == bool and data["contact"].sum() == sum(
            episodes[1].contacts)


def test_export_with_an_unknown_suffix_is_a_one_line_error(capsys, good, tmp_path):
    path, _ = good
    code, _, err = run(capsys, str(path), "--export", str(tmp_path / "out.txt"))
    assert_one_line_error(code, err)
    assert ".csv or .npz" in err
    assert not (tmp_path / "out.txt").exists()


# -- broken files ---------------------------------------------------------------------------
def test_plot_draws_the_recorded_trajectory(capsys, good, tmp_path):
    out = tmp_path / "trajectory.png"
    code, stdout, _ = run(capsys, str(good[0]), "--plot", str(out))
    assert code == 0 and f"plotted {out}" in stdout
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000


@pytest.mark.parametrize("name", ["no/such/folder/out.png", "out.jpg", "noext"])
def test_plot_to_a_bad_path_is_a_one_line_error(capsys, good, tmp_path, name):
    code, _, err = run(capsys, str(good[0]), "--plot", str(tmp_path / name))
    assert_one_line_error(code, err)
    assert not list(tmp_path.glob("**/*.png"))


def test_a_stored_config_that_is_no_longer_valid_is_a_one_line_error(capsys, good, tmp_path):
    def invalid(config: WorldConfig) -> WorldConfig:
        object.__setattr__(config, "collision_slop", 0.5)  # what an older release allowed
        return config

    old = rewrite_config(good[0], tmp_path / "old.rrd", invalid)
    code, _, err = run(capsys, str(old))
    assert_one_line_error(code, err)
    assert "world config is not valid for se2sim" in err and "collision_slop" in err


def test_view_without_a_display_says_how_to_view(capsys, good, monkeypatch):
    for name in ("DISPLAY", "WAYLAND_DISPLAY"):
        monkeypatch.delenv(name, raising=False)
    code, stdout, err = run(capsys, str(good[0]), "--view")
    # the summary is printed, then the view fails (exit 1) saying what to do instead
    assert code == 1 and "episode 0" in stdout
    assert len(err.strip().splitlines()) == 1
    assert f"rerun {good[0]}" in err and "no display" in err and "--web" in err


def test_a_bad_output_suffix_is_reported_before_the_recording_is_read(capsys, good, tmp_path):
    for option, name in (("--plot", "out.txt"), ("--export", "out.json")):
        code, stdout, err = run(capsys, str(good[0]), option, str(tmp_path / name))
        assert_one_line_error(code, err)
        assert stdout == ""  # no summary first: the mistake in the command comes first


def test_export_into_a_missing_folder_is_a_one_line_error(capsys, good, tmp_path):
    code, _, err = run(capsys, str(good[0]), "--export", str(tmp_path / "no" / "such.csv"))
    assert_one_line_error(code, err)
    assert "cannot write" in err


def frames(data: bytes) -> list[tuple[int, int, int]]:
    """``(start, end, kind)`` of each rrd message after the 12-byte file header, up to the
    end-of-stream marker (kind 0) that precedes the footer."""
    assert data[:4] == b"RRF2"
    out, off = [], 12
    while off + 16 <= len(data):
        kind, length = struct.unpack_from("<QQ", data, off)
        out.append((off, off + 16 + length, kind))
        off += 16 + length
        if kind == 0:
            break
    assert out[-1][2] == 0
    return out


def broken_file(kind: str, good_path: Path, tmp_path: Path) -> Path:
    path = tmp_path / f"{kind}.rrd"
    data = good_path.read_bytes()
    msgs = frames(data)
    if kind == "empty":
        path.write_bytes(b"")
    elif kind == "text":
        path.write_text("episode,step\n0,0\n", encoding="utf-8")
    elif kind == "random":
        path.write_bytes(np.random.default_rng(0).bytes(5000))
    elif kind == "cut in the file header":
        path.write_bytes(data[:7])
    elif kind == "cut in the blueprint":  # the blueprint store comes first, then the steps
        start, end, _ = msgs[3]
        path.write_bytes(data[:(start + end) // 2])
    elif kind != "missing":
        raise AssertionError(kind)
    return path


@pytest.mark.parametrize("kind", ["missing", "empty", "text", "random",
                                  "cut in the file header", "cut in the blueprint"])
def test_unreadable_files_give_a_one_line_error(capsys, good, tmp_path, kind):
    path = broken_file(kind, good[0], tmp_path)
    code, out, err = run(capsys, str(path))
    assert_one_line_error(code, err)
    assert str(path) in err
    assert out == ""


@pytest.mark.parametrize("where", ["footer", "last chunk"])
def test_truncated_files_with_whole_steps_load_them(capsys, good, tmp_path, where):
    path, episodes = good
    data = path.read_bytes()
    msgs = frames(data)
    start, end, _ = msgs[-1] if where == "footer" else msgs[-2]
    cut = tmp_path / "cut.rrd"
    cut.write_bytes(data[: (start + end) // 2])  # in the middle of a message
    code, out, err = run(capsys, str(cut), "--check")
    assert code == 0, err
    assert "(truncated: read up to the last complete message)" in out
    assert "episode 1: 45 steps" in out
    assert "all 85 steps match bit for bit" in out
    rec = replay.load(cut)
    assert rec.truncated and rec.steps == 85
    assert np.array_equal(rec.episodes[1].poses.params, SE2.stack(episodes[1].poses).params)


# -- the installed console script -----------------------------------------------------------
def console_script() -> list[str]:
    script = Path(sys.executable).with_name("se2sim")
    if script.exists():
        return [str(script)]
    return [sys.executable, "-c", "import sys; from se2sim.cli import main; "
            "sys.argv[0] = 'se2sim'; raise SystemExit(main())"]


def run_script(*argv: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    return subprocess.run([*console_script(), "replay", *argv], capture_output=True,
                          text=True, timeout=120, cwd=cwd, env=env, check=False)


def test_console_script_error_and_check(good, tmp_path):
    path, _ = good
    bad = broken_file("text", path, tmp_path)
    done = run_script(str(bad), cwd=tmp_path)
    assert_one_line_error(done.returncode, done.stderr)
    assert done.stdout == ""
    done = run_script(str(path), "--check", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "all 85 steps match bit for bit" in done.stdout
    assert "Traceback" not in done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["text.rrd"]  # wrote nothing


# -- figure formats, the web viewer ----------------------------------------------------------
@pytest.mark.parametrize(("suffix", "magic"), [(".pdf", b"%PDF-"), (".svg", b"<?xml"),
                                               (".PNG", b"\x89PNG")])
def test_plot_writes_the_format_its_suffix_names(capsys, good, tmp_path, suffix, magic):
    out = tmp_path / f"trajectory{suffix}"
    code, stdout, _ = run(capsys, str(good[0]), "--plot", str(out))
    assert code == 0 and f"plotted {out}" in stdout
    assert out.read_bytes().startswith(magic)


def test_plot_with_an_unknown_suffix_names_it(capsys, good, tmp_path):
    code, _, err = run(capsys, str(good[0]), "--plot", str(tmp_path / "out.jpg"))
    assert_one_line_error(code, err)
    assert "'.jpg'" in err and ".png, .pdf or .svg" in err


def test_port_without_web_is_a_one_line_error(capsys, good):
    code, _, err = run(capsys, str(good[0]), "--port", "9999")
    assert_one_line_error(code, err)
    assert "--port is the web viewer's: use it with --web" in err


def test_web_and_view_together_are_a_usage_error(capsys, good):
    with pytest.raises(SystemExit) as info:
        main(["replay", str(good[0]), "--web", "--view"])
    err = capsys.readouterr().err
    assert info.value.code == 2 and err.count("\n") == 1 and "not allowed with" in err


def test_web_on_a_port_in_use_is_a_one_line_error(capsys, good):
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as taken:
        taken.bind(("", 0))
        taken.listen()
        port = taken.getsockname()[1]
        code, _, err = run(capsys, str(good[0]), "--web", "--port", str(port))
    assert_one_line_error(code, err)
    assert f"port {port} is in use" in err


def listening(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.settimeout(1.0)
        return s.connect_ex(("127.0.0.1", port)) == 0


def test_web_serves_the_recording_until_ctrl_c(good):
    """The viewer's page over HTTP, the recording's gRPC server beside it; Ctrl-C stops both
    and exits 0 without a traceback."""
    from se2sim.web_viewer import free_port

    port = free_port()
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    child = subprocess.Popen(
        [sys.executable, "-c", "from se2sim.cli import main; raise SystemExit(main())",
         "replay", str(good[0]), "--web", "--port", str(port)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        assert child.stdout is not None
        lines = []
        while not any(line.startswith("press Ctrl-C") for line in lines):
            line = child.stdout.readline()
            assert line, f"the server stopped early: {child.stderr.read() if child.stderr else ''}"
            lines.append(line)
        served = next(line for line in lines if line.startswith("serving"))
        url = served.split("open ", 1)[1].strip()
        assert url.startswith(f"http://127.0.0.1:{port}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A")
        grpc_port = int(re.search(r"127\.0\.0\.1%3A(\d+)%2Fproxy", url).group(1))
        with urllib.request.urlopen(url, timeout=10) as page:
            assert page.status == 200
            assert "rerun" in page.read().decode("utf-8", "replace").lower()
        assert listening(grpc_port)
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert child.returncode == 0, err
    assert "stopped serving" in out and "Traceback" not in err
    assert not listening(port) and not listening(grpc_port)


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full (a full disk)")
@pytest.mark.parametrize("option, name", [("--export", "x.csv"), ("--plot", "x.png"),
                                           ("--plot", "x.pdf")])
def test_a_full_disk_is_a_one_line_error_naming_the_file(capsys, good, tmp_path, option, name):
    out = tmp_path / name
    out.symlink_to("/dev/full")  # every write: ENOSPC (a PDF's fails inside zlib)
    code, _, err = run(capsys, str(good[0]), option, str(out))
    assert_one_line_error(code, err)
    assert f"cannot write {out}: " in err
    assert ("No space left" in err) if name != "x.pdf" else ("a full disk?" in err)


def test_a_folder_given_as_the_recording_is_a_one_line_error(capsys, tmp_path):
    code, _, err = run(capsys, str(tmp_path))
    assert_one_line_error(code, err)
    assert err.strip().endswith(f"{tmp_path} is a folder, not a recording (.rrd) file")


def test_control_characters_in_a_typed_path_never_reach_the_terminal(capsys, tmp_path):
    missing = tmp_path / "nowhere" / "\x1b[31mred.rrd"
    code, _, err = run(capsys, str(missing))
    assert_one_line_error(code, err)
    assert "\x1b" not in err and "\\x1b[31mred.rrd" in err


def test_a_recording_without_a_world_is_served_but_not_replayed(capsys, tmp_path, monkeypatch):
    """(Newcomer: `replay logs/se3_deltas.rrd --web` was refused, so a frames-only recording
    could not be watched from a server.) --web and --view show it, with a notice; --check,
    --export, --plot and a plain replay refuse it in one line that says how to view it."""
    import se2sim.cli as cli

    frames = tmp_path / "frames.rrd"
    stream = rr.RecordingStream("someone-else", recording_id="frames")
    stream.save(frames)
    stream.log("frame", rr.Transform3D(translation=[1.0, 2.0, 3.0]))
    stream.disconnect()
    served = []
    monkeypatch.setattr(cli, "_serve_web", lambda path, port, status: served.append(
        (path, port, status)) or status)
    code, _, err = run(capsys, str(frames), "--web", "--port", "9391")
    assert code == 0 and served == [(frames, 9391, 0)]
    assert err.strip() == f"se2sim: {frames}: no se2sim world in it (frames only): shown as it is"
    for extra in ([], ["--check"], ["--export", str(tmp_path / "x.csv")], ["--web", "--check"]):
        code, _, err = run(capsys, str(frames), *extra)
        assert_one_line_error(code, err)
        assert "not a recording of an se2sim world" in err
        assert f"se2sim replay {frames} --web" in err
    assert len(served) == 1
