"""Reading se2sim recordings back (rerun's own reader), checking them, re-simulating them.

``load(path)`` returns a ``Recording``: the float64 poses, times and commands of every
episode, bit for bit as they were simulated, with the world config and the recording
properties. ``check(path)`` rebuilds the world from the recorded config, re-runs the recorded
commands and reports the first step whose pose differs.

A file cut short by a crash (no footer, last message incomplete) is read up to its last
complete message; ``Recording.truncated`` says so.
"""

from __future__ import annotations

import re
import shutil
import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from se2sim.lie import SE2
from se2sim.motion import Command, Trajectory
from se2sim.record import PROPERTIES
from se2sim.world import World, WorldConfig

FRAME_HEADER_BYTES = 16  # an rrd message frame: kind (u64) + payload length (u64)


class RecordingError(ValueError):
    """A file that is not a readable se2sim recording; the message is one line."""


@dataclass(frozen=True)
class Recording:
    """What a recording holds.

    ``episodes``: one ``Trajectory`` per reset; ``contacts``: per episode, a bool array
    ``(N,)``: whether step k touched anything; ``config``: the world it ran in;
    ``properties``: scenario, se2sim version, command line, ...; ``truncated``: the file
    ended early (a crash) and was read up to its last complete message.
    """

    path: Path
    episodes: tuple[Trajectory, ...]
    contacts: tuple[np.ndarray, ...]
    config: WorldConfig
    properties: dict[str, str]
    truncated: bool

    @property
    def steps(self) -> int:
        """Commands over all episodes."""
        return sum(len(e) for e in self.episodes)

    @property
    def trajectory(self) -> Trajectory:
        """The trajectory of a single-episode recording."""
        if len(self.episodes) != 1:
            raise ValueError(f"{self.path} holds {len(self.episodes)} episodes; use .episodes")
        return self.episodes[0]


@dataclass(frozen=True)
class CheckReport:
    """Outcome of ``check``: ``steps`` compared; ``first_divergence`` = ``(episode, step)``
    of the first differing pose (``None`` when all match bit for bit) and ``error`` there
    [m or rad, max over x, y, θ]."""

    path: Path
    steps: int
    first_divergence: tuple[int, int] | None
    error: float = 0.0

    @property
    def ok(self) -> bool:
        return self.first_divergence is None

    def __str__(self) -> str:
        if self.ok:
            return f"{self.path}: all {self.steps} steps match bit for bit"
        episode, step = self.first_divergence  # type: ignore[misc]
        return (f"{self.path}: diverges at episode {episode}, step {step} "
                f"(|Δpose| = {self.error:.3g}) after {self.steps} matching steps")


# -- reading --------------------------------------------------------------------------------
def _chunks(path: Path) -> tuple[list[Any], bool]:
    """All chunks of the file's recording, and whether it had to be cut at a broken tail."""
    import rerun as rr

    def read(p: Path) -> list[Any]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "no footer": expected after a crash
            return list(rr.chunk.RrdReader(p).stream())

    try:
        return read(path), False
    except (RuntimeError, ValueError, OSError) as err:
        message = str(err).splitlines()[0] if str(err) else type(err).__name__
        broken = re.search(r"Message payload \(start (\d+), length \d+\) exceeds file size",
                           message)
        if broken is None:
            raise RecordingError(f"{path}: not a readable rerun recording ({message})") from None
        cut = int(broken.group(1)) - FRAME_HEADER_BYTES
    with tempfile.TemporaryDirectory() as tmp:
        head = Path(tmp) / "head.rrd"
        with path.open("rb") as src, head.open("wb") as dst:
            shutil.copyfileobj(src, dst, length=cut) if cut > 0 else None
            dst.truncate(max(cut, 0))
        try:
            return read(head), True
        except (RuntimeError, ValueError, OSError) as err:
            raise RecordingError(
                f"{path}: truncated and unreadable ({str(err).splitlines()[0]})") from None


def _column(table: Any, name: str) -> np.ndarray | None:
    """First element of each row of a list column, as numpy (nulls → NaN / None)."""
    import pyarrow.compute as pc

    if name not in table.column_names:
        return None
    values = pc.list_element(table.column(name), 0)
    return values.to_numpy(zero_copy_only=False)


def load(path: str | Path) -> Recording:
    """Read a recording written by ``se2sim.record.Recorder``."""
    import rerun as rr

    path = Path(path)
    if not path.exists():
        raise RecordingError(f"{path}: no such file")
    if path.stat().st_size == 0:
        raise RecordingError(f"{path}: the file is empty")
    chunks, truncated = _chunks(path)
    store = rr.chunk.ChunkStore.from_chunks(chunks)
    props = _properties(store)
    if "config_toml" not in props:
        raise RecordingError(f"{path}: not an se2sim recording (no world config property)")
    config = WorldConfig.from_toml(props["config_toml"])
    table = store.reader(index="step", contents=["/exact/**", "/plots/contact"]).to_arrow_table()
    if "/exact/pose:x" not in table.column_names:
        raise RecordingError(f"{path}: the recording holds no steps")
    step = table.column("step").to_numpy()
    order = np.argsort(step, kind="stable")
    col = {name: _column(table, f"/exact/{name}") for name in (
        "pose:cos", "pose:sin", "pose:x", "pose:y", "pose:time", "pose:episode",
        "command:cos", "command:sin", "command:x", "command:y", "command:frame",
        "command:target")}
    col["contact"] = _column(table, "/plots/contact:Scalars:scalars")
    col = {k: (v[order] if v is not None else None) for k, v in col.items()}
    return Recording(path, *_episodes(col), config, props, truncated)


def _properties(store: Any) -> dict[str, str]:
    table = store.reader(index=None, contents="/__properties/**").to_arrow_table()
    prefix = f"property:{PROPERTIES}:"
    props = {}
    for name in table.column_names:
        if name.startswith(prefix) and table.num_rows:
            value = _column(table, name)
            if value is not None and value[0] is not None:
                props[name[len(prefix):]] = str(value[0])
    return props


def _episodes(col: dict[str, Any]) -> tuple[tuple[Trajectory, ...], tuple[np.ndarray, ...]]:
    """Split the rows (one per recorded pose, sorted by step) into episodes."""
    f64 = {k: np.asarray(v, dtype=np.float64) for k, v in col.items()
           if v is not None and k not in ("command:frame", "command:target")}
    pose = np.stack([f64[f"pose:{k}"] for k in ("cos", "sin", "x", "y")], axis=-1)
    if np.isnan(pose).any():
        raise RecordingError("the recording has steps without a pose")
    n = len(pose)
    is_cmd = ~np.isnan(f64["command:x"]) if "command:x" in f64 else np.zeros(n, dtype=bool)
    cmd_params = np.stack([f64[f"command:{k}"] for k in ("cos", "sin", "x", "y")], axis=-1) \
        if is_cmd.any() else np.zeros((n, 4))
    contact = f64["contact"] > 0.5 if "contact" in f64 else np.zeros(n, dtype=bool)
    episode = f64["pose:episode"].astype(np.int64)
    episodes, contacts = [], []
    for e in np.unique(episode):
        rows = np.flatnonzero(episode == e)
        if is_cmd[rows[0]] or not is_cmd[rows[1:]].all():
            raise RecordingError(f"episode {e}: expected a reset row followed by command rows")
        commands = tuple(
            Command(SE2(cmd_params[r]), str(col["command:frame"][r]),
                    str(col["command:target"][r]))
            for r in rows[1:]
        )
        episodes.append(Trajectory(SE2(pose[rows]), f64["pose:time"][rows], commands))
        contacts.append(contact[rows[1:]])
    return tuple(episodes), tuple(contacts)


# -- checking -------------------------------------------------------------------------------
def check(source: str | Path | Recording) -> CheckReport:
    """Re-simulate a recording in a world rebuilt from its config; compare every pose."""
    rec = source if isinstance(source, Recording) else load(source)
    world = World(rec.config)
    matched = 0
    for e, traj in enumerate(rec.episodes):
        start = traj.poses[0]
        try:
            world.reset(start)
        except ValueError:
            return CheckReport(rec.path, matched, (e, 0), float("inf"))
        for k, cmd in enumerate(traj.commands, start=1):
            pose = world.step(cmd.delta, cmd.frame, cmd.target).pose
            want = traj.poses[k]
            if not np.array_equal(pose.params, want.params):
                error = float(np.max(np.abs(pose.rminus(want))))
                return CheckReport(rec.path, matched, (e, k), error)
            matched += 1
    return CheckReport(rec.path, matched, None)


# -- summaries and export -------------------------------------------------------------------
def summary(rec: Recording) -> str:
    """A few lines for people: steps, duration, path length, final pose, contact steps."""
    lines = [f"{rec.path}", f"  scenario: {rec.properties.get('scenario', '?')}, "
             f"se2sim {rec.properties.get('se2sim_version', '?')}"
             + (" (truncated: read up to the last complete message)" if rec.truncated else "")]
    for e, (traj, contact) in enumerate(zip(rec.episodes, rec.contacts, strict=True)):
        T = traj.poses[-1]
        hits = np.flatnonzero(contact) + 1
        shown = ", ".join(map(str, hits[:8])) + (" ..." if len(hits) > 8 else "")
        lines.append(
            f"  episode {e}: {len(traj)} steps, {traj.times[-1] - traj.times[0]:.3f} s, "
            f"path {traj.path_length:.3f} m, final pose x={T.x:.4f} m y={T.y:.4f} m "
            f"θ={T.theta:.4f} rad, contact steps: {len(hits)}" + (f" [{shown}]" if len(hits)
                                                                   else ""))
    return "\n".join(lines)


def export(rec: Recording, out: str | Path) -> Path:
    """Write the poses and commands as ``.csv`` or ``.npz`` (chosen by the suffix)."""
    out = Path(out)
    rows = []
    for e, (traj, contact) in enumerate(zip(rec.episodes, rec.contacts, strict=True)):
        xyt = traj.poses.as_xytheta()
        for k in range(len(traj.poses)):
            cmd = traj.commands[k - 1] if k else None
            d = cmd.delta.as_xytheta() if cmd else (np.nan, np.nan, np.nan)
            rows.append((e, k, traj.times[k], *xyt[k], *d,
                         cmd.frame.value if cmd else "", cmd.target.value if cmd else "",
                         bool(contact[k - 1]) if cmd else False))
    names = ("episode", "step", "time", "x", "y", "theta", "dx", "dy", "dtheta", "frame",
             "target", "contact")
    if out.suffix == ".npz":
        cols = list(zip(*rows, strict=True)) if rows else [[] for _ in names]
        np.savez(out, **{n: np.asarray(c) for n, c in zip(names, cols, strict=True)})
    elif out.suffix == ".csv":
        with out.open("w", encoding="utf-8") as f:
            f.write(",".join(names) + "\n")
            for r in rows:
                f.write(",".join(repr(v) if isinstance(v, float) else str(v) for v in r) + "\n")
    else:
        raise ValueError(f"export file must end in .csv or .npz, got {out.name!r}")
    return out
