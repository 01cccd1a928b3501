"""The rows of a recording: ``/exact/step`` (format in ``se2sim.schema``) and the scalars.

``RowWriter`` turns episode starts and ``StepResult``s into rows — an episode's start row
waits for its first step, so a reset followed by another reset leaves no episode — and keeps
references only; everything derived (parameters, θ, the drawing) is computed per flush, in
batches. It says when a flush is due (``flush_every`` rows, or ``flush_seconds`` since the
last flush, whichever comes first) and, on ``flush``, sends the exact rows as one entity (a
file cut by a crash holds whole rows only), the pose, command and contact plots and the
``log_scalar`` series, and hands back the block of rows for the scene drawer.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pyarrow as pa
import rerun as rr

from se2sim import schema
from se2sim.lie import SE2
from se2sim.record.plots import PlotWriter

if TYPE_CHECKING:
    from se2sim.world import EpisodeStart, StepResult

__all__ = ["EPISODE_STEP_TIMELINE", "Block", "RowWriter", "time_columns"]

EPISODE_STEP_TIMELINE = "episode_step"  # sequence: the step within its episode (viewer)
_FIELDS = ("row", "sim_ns", "ep_step", "pose", "time", "episode", "obstacles", "delta",
           "frame", "target", "contact", "label")


@dataclass(frozen=True)
class Block:
    """The rows of one flush, stacked (``n`` rows): ``row``, ``sim_ns``, ``ep_step`` (the
    ``step``, ``sim_time`` and ``episode_step`` timelines), ``poses`` ``(n,)``
    ``T_world_robot`` with their ``params`` ``(n, 4)`` and ``theta``, ``episode``,
    ``is_cmd`` (not a start row), ``delta_xytheta`` ``(n, 3)`` (NaN on start rows),
    ``contact``, the movable obstacles' poses ``obstacles`` ``(n, k)``; ``labels``: every
    episode's label so far, by episode."""

    row: np.ndarray
    sim_ns: np.ndarray
    ep_step: np.ndarray
    poses: SE2
    params: np.ndarray
    theta: np.ndarray
    episode: np.ndarray
    is_cmd: np.ndarray
    delta_xytheta: np.ndarray
    contact: np.ndarray
    obstacles: SE2
    labels: list[str]

    def episodes(self) -> list[tuple[int, np.ndarray]]:
        """``(episode, its row indices in the block)`` for each episode in the block."""
        starts = np.flatnonzero(np.diff(self.episode)) + 1
        return [(int(self.episode[rows[0]]), rows)
                for rows in np.split(np.arange(len(self.episode)), starts)]

    def index_of(self, rows: np.ndarray) -> list[rr.TimeColumn]:
        """The three timelines of some of the block's rows (indices), for the viewer."""
        return time_columns(self.row[rows], self.sim_ns[rows], self.ep_step[rows])


def time_columns(rows: Any, sim_ns: Any, ep_step: Any = None) -> list[rr.TimeColumn]:
    """The timelines of rows numbered ``rows`` at simulated times ``sim_ns`` [ns] (and
    episode steps ``ep_step``, for what the viewer shows; ``/exact/step`` has two)."""
    columns = [rr.TimeColumn(schema.STEP_TIMELINE, sequence=np.asarray(rows, dtype=np.int64)),
               rr.TimeColumn(schema.SIM_TIMELINE,
                             duration=np.asarray(sim_ns, dtype="timedelta64[ns]"))]
    if ep_step is not None:
        columns.append(rr.TimeColumn(EPISODE_STEP_TIMELINE,
                                     sequence=np.asarray(ep_step, dtype=np.int64)))
    return columns


class RowWriter:
    """Buffers rows and scalars for ``stream`` and sends them in columns on ``flush``."""

    def __init__(self, stream: rr.RecordingStream, flush_every: int,
                 flush_seconds: float) -> None:
        self.stream = stream
        self.plots = PlotWriter(stream)
        self.labels: list[str] = []  # every episode's label, by episode
        self.flush_every = flush_every
        self.flush_seconds = flush_seconds
        self._flushed_at = time.monotonic()
        self.row = -1  # index on the `step` timeline of the last row
        self.sim_ns = 0  # its `sim_time` [ns]
        self._episode = -1
        self._time_offset = 0.0  # [s] sim_time of the current episode's start
        self._last_time = 0.0  # [s] episode time of the last row
        self._ep_step = 0  # the last row's step within its episode
        self._pending: EpisodeStart | None = None
        self._clear()

    @property
    def episode(self) -> int:
        """The current episode's index (-1 before the first row)."""
        return self._episode

    @property
    def episode_step(self) -> int:
        """The last row's step within its episode."""
        return self._ep_step

    # -- rows -------------------------------------------------------------------------------
    def reset(self, start: EpisodeStart) -> None:
        """A new episode; its start row is written with its first step (or ``begin``)."""
        self._pending = start

    def begin(self) -> None:
        """Write the pending episode's start row now, if there is one."""
        start = self._pending
        if start is None:
            return
        self._pending = None
        if self.row >= 0:
            self._time_offset += self._last_time
        self._episode += 1
        self.labels.append(start.label)
        self._add_row(start.pose, 0.0, 0, start.obstacle_poses, None, "", "", False,
                      start.label)

    def step(self, result: StepResult) -> None:
        """One control step: its pose, time, obstacles and the command that led there."""
        if self._pending is not None:
            self.begin()
        cmd = result.command
        self._add_row(result.pose, result.time, result.step, result.obstacle_poses,
                      cmd.delta, cmd.frame.value, cmd.target.value, result.contact)

    def finish(self) -> None:
        """Before the last flush: a recording of a reset only still holds its start pose."""
        if self.row < 0:
            self.begin()

    def scalar(self, name: str, value: float) -> None:
        """A value of ``name``'s series of the current episode (``PlotWriter.scalars``) at
        the last row."""
        self.begin()
        rows, sim_ns, ep_step, values = self._scalars.setdefault(
            (name, self._episode), ([], [], [], []))
        rows.append(self.row)
        sim_ns.append(self.sim_ns)
        ep_step.append(self._ep_step)
        values.append(float(value))

    def _add_row(self, pose: SE2, episode_time: float, ep_step: int, obstacles: SE2,
                 delta: SE2 | None, frame: str, target: str, contact: bool,
                 label: str = "") -> None:
        """Buffer one row of references (``ValueError``, nothing buffered, when its
        ``sim_time`` does not fit the timeline)."""
        seconds = self._time_offset + episode_time
        if not 0.0 <= seconds <= schema.MAX_TIME:
            raise ValueError(f"a row at sim_time {seconds!r} s does not fit rerun's timeline "
                             f"(0 to {schema.MAX_TIME:.4g} s): the recording ends before it")
        sim_ns = round(seconds * 1e9)
        self._rows.append((self.row + 1, sim_ns, ep_step, pose, episode_time, self._episode,
                           obstacles, delta, frame, target, contact, label))  # as _FIELDS
        self.row += 1
        self.sim_ns = sim_ns
        self._ep_step = ep_step
        self._last_time = episode_time

    # -- flushing ---------------------------------------------------------------------------
    def due(self) -> bool:
        """Whether the buffer is full or the last flush is ``flush_seconds`` old."""
        return (len(self._rows) >= self.flush_every
                or time.monotonic() - self._flushed_at >= self.flush_seconds)

    def flush(self) -> Block | None:
        """Send the buffered rows and scalars; the block of rows sent (``None``: none)."""
        if not self._rows:
            return None
        block = self._send_rows()
        self._send_scalars()
        self._clear()
        self._flushed_at = time.monotonic()
        return block

    def _clear(self) -> None:
        self._rows: list[tuple[Any, ...]] = []  # one tuple a row, fields as _FIELDS
        self._scalars: dict[tuple[str, int],
                            tuple[list[int], list[int], list[int], list[float]]] = {}

    def _send_rows(self) -> Block:
        r = dict(zip(_FIELDS, (list(column) for column in zip(*self._rows, strict=True)),
                     strict=True))
        send = self.stream.send_columns
        idx = time_columns(r["row"], r["sim_ns"])
        poses = SE2.stack(r["pose"])
        params = poses.params  # (n, 4) cos, sin, x, y
        delta = np.full((len(params), 4), np.nan)  # NaN on start rows
        is_cmd = np.array([d is not None for d in r["delta"]])
        deltas = SE2.stack([d for d in r["delta"] if d is not None]) if is_cmd.any() else None
        if deltas is not None:
            delta[is_cmd] = deltas.params
        episode = np.asarray(r["episode"], dtype=np.int64)
        obstacles = SE2.stack(r["obstacles"])  # (n, k)
        columns = schema.encode_steps(params, np.asarray(r["time"]), episode, delta,
                                      np.asarray(r["frame"]), np.asarray(r["target"]),
                                      np.asarray(r["contact"]), np.asarray(r["label"]),
                                      obstacles.params)
        send(schema.STEP_ENTITY, idx, _exact_columns(columns))
        delta_xytheta = np.full((len(params), 3), np.nan)
        if deltas is not None:
            delta_xytheta[is_cmd] = deltas.as_xytheta()
        block = Block(np.asarray(r["row"], dtype=np.int64), np.asarray(r["sim_ns"], np.int64),
                      np.asarray(r["ep_step"], dtype=np.int64), poses, params, poses.theta,
                      episode, is_cmd, delta_xytheta, columns["contact"] > 0.5, obstacles,
                      self.labels)
        self.plots.draw(block)
        return block

    def _send_scalars(self) -> None:
        for (name, episode), (rows, sim_ns, ep_step, values) in self._scalars.items():
            self.plots.scalars(name, time_columns(rows, sim_ns, ep_step), episode,
                               self.labels[episode], values)


def _exact_columns(columns: dict[str, np.ndarray]) -> list[Any]:
    """The ``/exact/step`` columns for one ``send_columns``: one value a row, the obstacle
    columns ``(n, k)`` as ``k`` values a row (left out when ``k = 0``: rerun drops empty
    columns), so that a row is whole in one chunk."""
    # (as pyarrow arrays: the very arrays rerun would make of the numpy ones, pa.array's,
    # without its per-value conversion path, ~50× slower)
    one = {k: pa.array(v) for k, v in columns.items() if k not in schema.OBSTACLE_COLUMNS}
    out = list(rr.AnyValues.columns(**one))  # type: ignore[arg-type]
    n, k = columns[schema.OBSTACLE_COLUMNS[0]].shape
    if k:
        many = {name: pa.array(columns[name].reshape(-1)) for name in schema.OBSTACLE_COLUMNS}
        out += list(rr.AnyValues.columns(**many).partition(  # type: ignore[arg-type]
            np.full(n, k)))
    return out
