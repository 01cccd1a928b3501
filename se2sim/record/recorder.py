"""``Recorder``: a world observer that writes its run to a rerun ``.rrd`` file.

It owns the file (the ``RecordingStream``), the recording properties and the life cycle:
opened on the first ``on_reset`` from ``EpisodeStart.config`` (the static part: blueprint,
properties, the scene drawn once), fed ``StepResult``s, flushed by the row writer's policy
and on close. The rows are ``se2sim.record.rows``'s, the drawing ``se2sim.record.scene``'s.
"""

from __future__ import annotations

import atexit
import datetime as dt
import fcntl
import itertools
import os
import re
import shlex
import sys
import uuid
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import rerun as rr

from se2sim import schema
from se2sim.lie import SE2
from se2sim.record.rows import EPISODE_STEP_TIMELINE, RowWriter
from se2sim.record.scene import SceneDrawer

if TYPE_CHECKING:
    from se2sim.world import EpisodeStart, StepResult, WorldConfig

__all__ = ["APPLICATION_ID", "PathInUseError", "Recorder", "default_path"]

APPLICATION_ID = "se2sim"


def default_path(name: str, log_dir: str | Path = "logs") -> Path:
    """``<log_dir>/<name>-<YYYYmmdd-HHMMSS>.rrd`` with a unique suffix if that exists
    (a ``Recorder`` creates its default file at once, so two never get the same one)."""
    return next(p for p in _default_paths(name, log_dir) if not p.exists())


def _default_paths(name: str, log_dir: str | Path) -> Iterator[Path]:
    safe = re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("._") or "run"
    stamp = dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    yield Path(log_dir) / f"{safe}-{stamp}.rrd"
    yield from (Path(log_dir) / f"{safe}-{stamp}-{k}.rrd" for k in itertools.count(2))


def _check_timeline(dt_s: float) -> None:
    """``ValueError`` unless a step of ``dt_s`` seconds fits the ``sim_time`` timeline."""
    if not (isinstance(dt_s, float | int) and 0.0 < dt_s <= schema.MAX_TIME):
        raise ValueError(f"config.dt must be a number of seconds > 0 that rerun's sim_time "
                         f"timeline can hold (≤ {schema.MAX_TIME:.4g} s), got {dt_s!r}")


class PathInUseError(ValueError):
    """Another ``Recorder`` (in this process or another) is writing to that path."""


def _hold(path: Path, *, new: bool) -> int:
    """Create ``path`` (``new``: only if it does not exist, else ``FileExistsError``) or
    open it as it is, and lock it (``flock``: released when the descriptor closes, also
    when the process dies); ``PathInUseError`` when another recorder holds the lock."""
    flags = os.O_WRONLY | os.O_CREAT | (os.O_EXCL if new else 0)
    fd = os.open(path, flags, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise PathInUseError(f"path {path} is being written by another Recorder (in this "
                             "process or another): give each recorder its own path") from None
    return fd


class Recorder:
    """Writes a world's run to an ``.rrd`` file, buffered and sent in columns.

    ``name``: scenario name (file name and recording property); ``path``: output file
    (default ``default_path(name, log_dir)``); ``flush_every``: steps buffered before they
    are sent (a flush costs 1.5–5 ms whatever its size, plus ~4 µs a row);
    ``flush_seconds``: a step also flushes the buffer when this much wall-clock time passed
    since the last flush (so a crash mid-run loses at most about that much of a busy run;
    the buffer is checked when a step arrives); ``properties``: extra string properties to
    store.

    The file is created (or, for a given ``path``, opened) and locked at construction and
    held until ``close``: a second recorder on the same path, in this process or another,
    is a ``PathInUseError`` (a ``ValueError``). A recorder closed without a world leaves
    no file it created.
    """

    def __init__(self, name: str = "run", path: str | Path | None = None, *,
                 log_dir: str | Path = "logs", flush_every: int = 4000,
                 flush_seconds: float = 1.0,
                 properties: dict[str, str] | None = None) -> None:
        if not isinstance(flush_every, int) or flush_every < 1:
            raise ValueError(f"flush_every must be an integer ≥ 1, got {flush_every!r}")
        if not flush_seconds > 0:
            raise ValueError(f"flush_seconds must be > 0 s, got {flush_seconds!r}")
        self._extra_properties = schema.check_extra_properties(properties)  # (before a file)
        self.name = name
        self._created = path is None or not Path(path).exists()
        if path is None:
            Path(log_dir).mkdir(parents=True, exist_ok=True)
            self.path, self._lock_fd = self._create_default(name, log_dir)
        else:
            self.path = Path(path)
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._lock_fd = _hold(self.path, new=False)
        recording_id = f"{re.sub(r'[^A-Za-z0-9_-]+', '_', name)}-{uuid.uuid4().hex[:12]}"
        self.stream = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id)
        self.rows = RowWriter(self.stream, flush_every, float(flush_seconds))
        self.scene: SceneDrawer | None = None  # made when the recording opens
        self._closed = False
        self._warned_closed = False
        self._next_step = 1  # the step index the next StepResult must carry
        atexit.register(self.close)

    @staticmethod
    def _create_default(name: str, log_dir: str | Path) -> tuple[Path, int]:
        """The first default path that this recorder can create anew, and its lock."""
        for candidate in _default_paths(name, log_dir):
            try:
                return candidate, _hold(candidate, new=True)
            except FileExistsError:
                continue
        raise AssertionError("unreachable: the candidates never end")

    @property
    def flush_every(self) -> int:
        """Rows buffered before they are sent."""
        return self.rows.flush_every

    @property
    def flush_seconds(self) -> float:
        """[s] wall-clock time after which a step flushes the buffer."""
        return self.rows.flush_seconds

    # -- context manager --------------------------------------------------------------------
    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- world observer -------------------------------------------------------------------
    def on_reset(self, start: EpisodeStart) -> None:
        """A new episode: open the recording on the first one; the start pose becomes a row
        with the episode's first step."""
        if self._closed_warning():
            return
        if self.scene is None:
            _check_timeline(start.config.dt)
            self._open(start.config)
        elif start.config != self.scene.config:
            raise ValueError("a Recorder records one world; make a new Recorder for another")
        self.rows.reset(start)
        self._next_step = 1

    def on_step(self, result: StepResult) -> None:
        """One control step: buffer it; flush when the row writer says it is time."""
        if self._closed and self._closed_warning():
            return
        if result.step != self._next_step:  # two worlds (say, sub-envs) on one Recorder
            raise ValueError(f"a Recorder records one world: its step {self._next_step} was "
                             f"due, step {result.step} came (give each world, each "
                             "sub-env, its own Recorder)")
        self._next_step += 1
        rows = self.rows
        rows.step(result)
        if rows.due():
            self.flush()

    # -- extras -----------------------------------------------------------------------------
    def log_goal(self, T_world_goal: SE2) -> None:
        """Draw a goal pose from the current step on."""
        scene = self._require_open()
        self.rows.begin()
        self.flush()
        self.stream.set_time(schema.STEP_TIMELINE, sequence=max(self.rows.row, 0))
        self.stream.set_time(schema.SIM_TIMELINE, duration=self.rows.sim_ns * 1e-9)
        self.stream.set_time(EPISODE_STEP_TIMELINE, sequence=self.rows.episode_step)
        scene.log_goal(T_world_goal, self.rows.episode)

    def log_reward(self, reward: float) -> None:
        """The reward of the current step: the episode's series ``/plots/reward/<i>``,
        shown in the "contact, reward" panel (an env calls it after each step)."""
        self.log_scalar("reward", reward)

    def log_scalar(self, name: str, value: float) -> None:
        """A value of the current episode's series ``name`` at the current step:
        ``/plots/reward/<i>`` for ``"reward"``, else ``/plots/scalar/<name>/<i>``."""
        self._require_open()
        if not re.fullmatch(r"[A-Za-z0-9_]+", name):
            raise ValueError(f"name must be letters, digits or _, got {name!r}")
        if isinstance(value, bool) or not isinstance(value, int | float | np.floating
                                                     | np.integer):
            raise TypeError(f"value must be a real number, got {type(value).__name__}")
        self.rows.scalar(name, float(value))

    # -- writing ----------------------------------------------------------------------------
    def _open(self, config: WorldConfig) -> None:
        # (the drawer is the recorder's only once the file holds the config and the scene:
        # opening cut short, by a Ctrl-C say, leaves a recorder that never opened, and its
        # close removes the file it created instead of leaving it empty or half-written)
        scene = SceneDrawer(self.stream, config)
        self.stream.save(self.path, default_blueprint=scene.blueprint())
        props = schema.recording_properties(self.name, config.to_toml(), shlex.join(sys.argv),
                                            self._extra_properties)
        self.stream.send_property(schema.PROPERTIES,
                                  rr.AnyValues(**props))  # type: ignore[arg-type]
        scene.log_static()
        self.stream.flush()  # the config and the scene reach the file before any step
        self.scene = scene

    def flush(self) -> None:
        """Send the buffered steps to the file now (returns when they are in it)."""
        if self.scene is None:
            return
        block = self.rows.flush()
        if block is None:
            return
        self.scene.draw(block)
        # (waits, so that a kill just after a flush leaves its rows in the file: without
        # waiting, rerun's writer thread was still behind; test_sigkilled_process_...)
        self.stream.flush()

    def _require_open(self) -> SceneDrawer:
        if self.scene is None:
            raise RuntimeError("the recorder has no world yet: pass it as World(recorder=...)")
        return self.scene

    def close(self) -> None:
        """Flush what is buffered and finish the file (idempotent)."""
        if self._closed:
            return
        self._closed = True
        atexit.unregister(self.close)
        try:
            if self.scene is not None:
                self.rows.finish()
                self.flush()
            self.stream.disconnect()
        finally:
            if self.scene is None and self._created:
                self.path.unlink(missing_ok=True)  # never opened: leave no empty file
            os.close(self._lock_fd)

    def _closed_warning(self) -> bool:
        """Whether the recorder is closed (warns once: later steps are not recorded)."""
        if self._closed and not self._warned_closed:
            self._warned_closed = True
            warnings.warn(f"the recorder of {self.path} is closed: later steps are not "
                          "recorded", RuntimeWarning, stacklevel=3)
        return self._closed
