"""Recording se2sim runs to rerun ``.rrd`` files (the only module that writes with rerun).

A ``Recorder`` watches a ``World`` (``World(config, recorder=rec)``) and buffers every step;
it sends the buffer to the file in columns (``send_columns``) every ``flush_every`` steps
or ``flush_seconds`` of wall-clock time, whichever comes first,
and on close, so that recording costs less than simulating. A run that raises still closes
the file through the context manager; a killed process leaves what was flushed.

Entity paths (everything drawn lives under ``/world``, which carries a static
``scale = (1, -1, 1)`` so that the 2D view, which draws +y down, shows y up)::

    /world/arena                 static   wall outlines
    /world/obstacles/static      static   fixed obstacle outlines
    /world/obstacles/movable/<i> per step Transform3D of movable obstacle i; /shape static
    /world/landmarks             static positions; colours per step (seen by the camera or not)
    /world/robot                 per step Transform3D = T_world_robot
    /world/robot/footprint       static   robot outline
    /world/robot/axes            static   x (red) and y (green) axes
    /world/robot/camera          static   Transform3D = T_robot_camera; /axes, /fov children
    /world/trajectory            per step one segment (previous → current position); the
                                 saved layout shows all segments up to the time cursor
    /world/goal                  Transform3D and axes of the goal pose, when one is set
    /plots/pose/{x,y,theta}      per step Scalars [m, m, rad]
    /plots/command/{x,y,theta}   per command Scalars: the commanded delta
    /plots/contact               per command 1 when the robot touched something
    /plots/reward, /plots/<name> scalars logged with ``log_scalar`` (envs)
    /exact/step                  per step the exact float64 values (``se2sim.schema``)

Timelines: ``step`` (sequence, counts rows over the whole recording, episodes included) and
``sim_time`` (duration; simulated seconds summed over episodes). The float64 values under
``/exact`` read back bit for bit (``se2sim.replay``); their format, and the recording
properties', is ``se2sim.schema``'s.
"""

from __future__ import annotations

import atexit
import datetime as dt
import math
import re
import shlex
import sys
import time
import uuid
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from se2sim import schema
from se2sim.lie import SE2
from se2sim.outlines import box_outline, fov_wedge, obstacle_outline

if TYPE_CHECKING:
    from se2sim.camera import CameraMount
    from se2sim.world import EpisodeStart, StepResult, WorldConfig

APPLICATION_ID = "se2sim"
RED, GREEN, BLUE = (220, 40, 40), (40, 170, 60), (60, 110, 230)
GREY, LIGHT, WHITE, GOLD = (130, 130, 130), (170, 170, 170), (235, 235, 235), (240, 180, 20)
AXIS_LENGTH = 0.15  # [m] length of the drawn frame axes


def default_path(name: str, log_dir: str | Path = "logs") -> Path:
    """``<log_dir>/<name>-<YYYYmmdd-HHMMSS>.rrd`` with a unique suffix if that exists."""
    safe = re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("._") or "run"
    stamp = dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    path = Path(log_dir) / f"{safe}-{stamp}.rrd"
    k = 1
    while path.exists():
        k += 1
        path = Path(log_dir) / f"{safe}-{stamp}-{k}.rrd"
    return path


class Recorder:
    """Writes a world's run to an ``.rrd`` file, buffered and sent in columns.

    ``name``: scenario name (file name and recording property); ``path``: output file
    (default ``default_path(name, log_dir)``); ``flush_every``: steps buffered before they
    are sent; ``flush_seconds``: a step also flushes the buffer when this much wall-clock
    time passed since the last flush (so a crash mid-run loses at most about that much of
    a busy run; the buffer is checked when a step arrives); ``properties``: extra string
    properties to store.
    """

    def __init__(self, name: str = "run", path: str | Path | None = None, *,
                 log_dir: str | Path = "logs", flush_every: int = 1000,
                 flush_seconds: float = 1.0,
                 properties: dict[str, str] | None = None) -> None:
        if not isinstance(flush_every, int) or flush_every < 1:
            raise ValueError(f"flush_every must be an integer ≥ 1, got {flush_every!r}")
        if not flush_seconds > 0:
            raise ValueError(f"flush_seconds must be > 0 s, got {flush_seconds!r}")
        self.flush_seconds = float(flush_seconds)
        self._flushed_at = time.monotonic()
        self.name = name
        self.path = Path(path) if path is not None else default_path(name, log_dir)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.flush_every = flush_every
        self._extra_properties = dict(properties or {})
        recording_id = f"{re.sub(r'[^A-Za-z0-9_-]+', '_', name)}-{uuid.uuid4().hex[:12]}"
        self.stream = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id)
        self._closed = False
        self._warned_closed = False
        self._row = -1  # index on the `step` timeline of the last row
        self._episode = -1
        self._time_offset = 0.0  # [s] sim_time of the current episode's start
        self._last_time = 0.0  # [s] episode time of the last row
        self._last_sim_ns = 0
        self._last_xy: tuple[float, float] | None = None
        self._config: WorldConfig | None = None
        self._mount: CameraMount | None = None
        self._landmarks = np.zeros((0, 2))
        self._pending_reset: tuple[SE2, SE2] | None = None
        self._last_episode = -1
        self._clear_buffers()
        atexit.register(self.close)

    # -- context manager --------------------------------------------------------------------
    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- world observer -------------------------------------------------------------------
    def on_reset(self, start: EpisodeStart) -> None:
        """A new episode: log the scene once, then the start pose as a row."""
        if self._closed_warning():
            return
        if self._config is None:
            self._open(start.config)
        elif start.config != self._config:
            raise ValueError("a Recorder records one world; make a new Recorder for another")
        # The start row waits for the episode's first step: a reset that is followed by
        # another reset (World's constructor resets, then the user does) leaves no episode.
        self._pending_reset = (start.pose, start.obstacle_poses)

    def _start_episode(self) -> None:
        assert self._pending_reset is not None
        pose, obstacles = self._pending_reset
        self._pending_reset = None
        if self._row >= 0:
            self._time_offset += self._last_time
        self._episode += 1
        self._add_row(pose, 0.0, obstacles, None, "", "", False)

    def on_step(self, result: StepResult) -> None:
        """One control step: buffer its pose, command, contact and drawing."""
        if self._closed_warning():
            return
        if self._pending_reset is not None:
            self._start_episode()
        cmd = result.command
        self._add_row(result.pose, result.time, result.obstacle_poses,
                      cmd.delta, cmd.frame.value, cmd.target.value, result.contact)
        if (len(self._rows["row"]) >= self.flush_every
                or time.monotonic() - self._flushed_at >= self.flush_seconds):
            self.flush()

    # -- extras -----------------------------------------------------------------------------
    def log_goal(self, T_world_goal: SE2) -> None:
        """Draw a goal pose from the current step on."""
        self._require_open()
        if self._pending_reset is not None:
            self._start_episode()
        self.flush()
        self.stream.set_time("step", sequence=max(self._row, 0))
        self.stream.set_time("sim_time", duration=self._last_sim_ns * 1e-9)
        self.stream.log("world/goal", _transform(T_world_goal))
        self.stream.log("world/goal/axes", _axes(AXIS_LENGTH * 1.3, radius=0.012,
                                                  colors=[GOLD, GOLD]), static=True)

    def log_scalar(self, name: str, value: float) -> None:
        """A scalar time series ``/plots/<name>`` (e.g. ``reward``) at the current step."""
        self._require_open()
        if not re.fullmatch(r"[A-Za-z0-9_]+", name):
            raise ValueError(f"name must be letters, digits or _, got {name!r}")
        if self._pending_reset is not None:
            self._start_episode()
        rows, sim_ns, values = self._scalars.setdefault(name, ([], [], []))
        rows.append(self._row)
        sim_ns.append(self._last_sim_ns)
        values.append(float(value))

    # -- writing ----------------------------------------------------------------------------
    def _open(self, config: WorldConfig) -> None:
        self._config = config
        self._mount = config.camera.mount()
        self._landmarks = np.array(config.landmarks, dtype=np.float64).reshape(-1, 2)
        self.stream.save(self.path, default_blueprint=self._blueprint(config))
        props = schema.recording_properties(self.name, config.to_toml(), shlex.join(sys.argv),
                                            self._extra_properties)
        self.stream.send_property(schema.PROPERTIES,
                                  rr.AnyValues(**props))  # type: ignore[arg-type]
        self._log_scene(config)
        self.stream.flush()  # the config and the scene reach the file before any step

    def _blueprint(self, config: WorldConfig) -> rrb.Blueprint:
        w, h = config.arena
        t = config.wall_thickness if config.walls else 0.0
        trail = rrb.VisibleTimeRanges(
            timeline="step",
            start=rrb.TimeRangeBoundary.infinite(),
            end=rrb.TimeRangeBoundary.cursor_relative(),
        )
        return rrb.Blueprint(
            rrb.Horizontal(
                rrb.Spatial2DView(
                    name="map (y up)",
                    origin="/",
                    contents=["/world/**"],
                    overrides={"world/trajectory": trail},
                    visual_bounds=rrb.VisualBounds2D(
                        x_range=[-0.5 * w - t - 0.1, 0.5 * w + t + 0.1],
                        y_range=[-0.5 * h - t - 0.1, 0.5 * h + t + 0.1],
                    ),
                ),
                rrb.Vertical(
                    rrb.TimeSeriesView(name="pose x, y [m], θ [rad]", origin="/plots/pose"),
                    rrb.TimeSeriesView(name="command Δ", origin="/plots/command"),
                    rrb.TimeSeriesView(name="contact, reward", origin="/plots",
                                       contents=["/plots/contact", "/plots/reward"]),
                ),
                column_shares=[3, 2],
            ),
            rrb.TimePanel(timeline="step", play_state="playing", state="collapsed"),
            collapse_panels=True,
        )

    def _log_scene(self, cfg: WorldConfig) -> None:
        log = self.stream.log
        log("world", rr.Transform3D(scale=[1.0, -1.0, 1.0]), static=True)
        if cfg.walls:
            w, h = cfg.arena
            t = cfg.wall_thickness
            inner = box_outline(SE2.identity(), (w, h))
            outer = box_outline(SE2.identity(), (w + 2 * t, h + 2 * t))
            log("world/arena", rr.LineStrips2D([inner, outer], colors=LIGHT, radii=0.01),
                static=True)
        fixed = [obstacle_outline(o)
                 for o in cfg.obstacles if not o.movable]
        if fixed:
            log("world/obstacles/static", rr.LineStrips2D(fixed, colors=LIGHT, radii=0.008),
                static=True)
        for i, o in enumerate(o for o in cfg.obstacles if o.movable):
            log(f"world/obstacles/movable/{i}/shape",
                rr.LineStrips2D([obstacle_outline(o, SE2.identity())], colors=BLUE,
                                radii=0.008), static=True)
        if len(self._landmarks):
            log("world/landmarks", rr.Points2D(self._landmarks, radii=0.04, colors=GREY),
                static=True)
        rc = cfg.robot
        log("world/robot/footprint",
            rr.LineStrips2D([box_outline(SE2.identity(), (rc.length, rc.width))], colors=WHITE,
                            radii=0.01), static=True)
        log("world/robot/axes", _axes(AXIS_LENGTH, radius=0.01), static=True)
        assert self._mount is not None
        log("world/robot/camera", _transform(self._mount.T_robot_camera), static=True)
        log("world/robot/camera/axes", _axes(0.7 * AXIS_LENGTH, radius=0.007), static=True)
        log("world/robot/camera/fov", rr.LineStrips2D([fov_wedge(self._mount.fov, 0.5)],
                                                      colors=BLUE, radii=0.005), static=True)

    def _clear_buffers(self) -> None:
        self._rows: dict[str, list[Any]] = {k: [] for k in (
            "row", "sim_ns", "pose", "time", "episode", "obstacles", "delta", "frame",
            "target", "contact")}
        self._scalars: dict[str, tuple[list[int], list[int], list[float]]] = {}

    def _add_row(self, pose: SE2, episode_time: float, obstacles: SE2, delta: SE2 | None,
                 frame: str, target: str, contact: bool) -> None:
        """Buffer one row; everything derived (θ, drawing, visibility) is computed per flush."""
        sim_ns = round((self._time_offset + episode_time) * 1e9)
        values = (
            ("row", self._row + 1), ("sim_ns", sim_ns), ("pose", pose),
            ("time", episode_time), ("episode", self._episode), ("obstacles", obstacles),
            ("delta", delta), ("frame", frame), ("target", target), ("contact", contact),
        )
        for key, value in values:  # appended together: the buffers stay aligned
            self._rows[key].append(value)
        self._row += 1
        self._last_sim_ns = sim_ns
        self._last_time = episode_time

    def flush(self) -> None:
        """Send the buffered steps to the file now."""
        if self._config is None or not self._rows["row"]:
            return
        self._send_rows()
        self._send_scalars()
        self._clear_buffers()
        self.stream.flush()
        self._flushed_at = time.monotonic()

    @staticmethod
    def _indexes(rows: Any, sim_ns: Any) -> list[rr.TimeColumn]:
        return [rr.TimeColumn("step", sequence=np.asarray(rows, dtype=np.int64)),
                rr.TimeColumn("sim_time", duration=np.asarray(sim_ns, dtype="timedelta64[ns]"))]

    def _send_rows(self) -> None:
        r = self._rows
        send = self.stream.send_columns
        idx = self._indexes(r["row"], r["sim_ns"])
        poses = SE2.stack(r["pose"])
        params = poses.params  # (n, 4) cos, sin, x, y
        delta = np.full((len(params), 4), np.nan)  # NaN on reset rows
        is_cmd = np.array([d is not None for d in r["delta"]])
        deltas = SE2.stack([d for d in r["delta"] if d is not None]) if is_cmd.any() else None
        if deltas is not None:
            delta[is_cmd] = deltas.params
        columns = schema.encode_steps(params, np.asarray(r["time"]), np.asarray(r["episode"]),
                                      delta, np.asarray(r["frame"]), np.asarray(r["target"]),
                                      np.asarray(r["contact"]))
        contact = columns["contact"]
        # One entity for all exact values: a file cut by a crash holds whole rows only.
        send(schema.STEP_ENTITY, idx, rr.AnyValues.columns(**columns))  # type: ignore[arg-type]
        theta = poses.theta
        x, y = params[:, 2], params[:, 3]
        for k, values in (("x", x), ("y", y), ("theta", theta)):
            send(f"plots/pose/{k}", idx, rr.Scalars.columns(scalars=values))
        send("world/robot", idx, _transform_columns(x, y, theta))
        xy = params[:, 2:]
        previous = np.concatenate([[self._last_xy if self._last_xy is not None else xy[0]],
                                   xy[:-1]])
        starts = np.asarray(r["episode"]) != np.concatenate(
            [[self._last_episode], np.asarray(r["episode"])[:-1]])
        previous[starts] = xy[starts]  # an episode's first segment is a point
        self._last_xy, self._last_episode = tuple(xy[-1]), r["episode"][-1]
        send("world/trajectory", idx, rr.LineStrips2D.columns(
            strips=np.stack([previous, xy], axis=1), colors=[GOLD] * len(xy),
            radii=[0.01] * len(xy)))
        if len(self._landmarks):
            assert self._mount is not None
            visible = self._mount.visible(poses, self._landmarks)  # (n, M)
            colors = np.where(visible.reshape(-1, 1), np.array(GREEN), np.array(GREY))
            send("world/landmarks", idx, rr.Points2D.columns(
                colors=colors.astype(np.uint8)).partition([visible.shape[1]] * len(visible)))
        obstacles = SE2.stack(r["obstacles"])  # (n, k)
        for i in range(obstacles.shape[1] if obstacles.shape[1:] else 0):
            ob = obstacles[:, i]
            send(f"world/obstacles/movable/{i}", idx, _transform_columns(ob.x, ob.y, ob.theta))
        if deltas is not None:
            cmd_idx = self._indexes(np.asarray(r["row"])[is_cmd],
                                    np.asarray(r["sim_ns"])[is_cmd])
            for k, values in (("x", deltas.x), ("y", deltas.y), ("theta", deltas.theta)):
                send(f"plots/command/{k}", cmd_idx, rr.Scalars.columns(scalars=values))
            send("plots/contact", cmd_idx, rr.Scalars.columns(scalars=contact[is_cmd]))

    def _send_scalars(self) -> None:
        for name, (rows, sim_ns, values) in self._scalars.items():
            self.stream.send_columns(
                f"plots/{name}", self._indexes(rows, sim_ns),
                rr.Scalars.columns(scalars=np.asarray(values, dtype=np.float64)))

    def _require_open(self) -> None:
        if self._config is None:
            raise RuntimeError("the recorder has no world yet: pass it as World(recorder=...)")

    def close(self) -> None:
        """Flush what is buffered and finish the file (idempotent)."""
        if self._closed:
            return
        self._closed = True
        atexit.unregister(self.close)
        if self._pending_reset is not None and self._row < 0:
            self._start_episode()  # a recording of a reset only still holds its start pose
        if self._config is not None:
            self.flush()
        self.stream.disconnect()

    def _closed_warning(self) -> bool:
        """Whether the recorder is closed (warns once: later steps are not recorded)."""
        if self._closed and not self._warned_closed:
            self._warned_closed = True
            warnings.warn(f"the recorder of {self.path} is closed: later steps are not "
                          "recorded", RuntimeWarning, stacklevel=3)
        return self._closed


# -- drawing helpers ----------------------------------------------------------------------
def _transform(T: SE2) -> rr.Transform3D:
    half = 0.5 * T.theta
    return rr.Transform3D(translation=[T.x, T.y, 0.0],
                          quaternion=rr.Quaternion(xyzw=[0.0, 0.0, math.sin(half),
                                                         math.cos(half)]))


def _transform_columns(x: np.ndarray, y: np.ndarray, theta: np.ndarray) -> Any:
    n = len(x)
    translation = np.stack([x, y, np.zeros(n)], axis=1)
    quaternion = np.stack([np.zeros(n), np.zeros(n), np.sin(0.5 * theta), np.cos(0.5 * theta)],
                          axis=1)
    return rr.Transform3D.columns(translation=translation, quaternion=quaternion)


def _axes(length: float, radius: float, colors: Any = (RED, GREEN)) -> rr.Arrows2D:
    return rr.Arrows2D(vectors=[[length, 0.0], [0.0, length]], colors=list(colors), radii=radius)
