"""Reading se2sim recordings back (rerun's own reader), checking them, re-simulating them.

``load(path)`` returns a ``Recording``: the float64 poses, times and commands of every
episode, bit for bit as they were simulated, with the world config and the recording
properties. ``check(path)`` rebuilds the world from the recorded config, re-runs the recorded
commands and reports the first step whose pose differs. A recording made by a world that
resolves contacts differently (``se2sim.schema.CONTACT_MODEL``) is expected to differ at a
step with contact; the report says so, and only a divergence at a step without contact is
then a failure (``CheckReport.failed``).

A file cut short by a crash (no footer, last message incomplete) is read up to its last
complete message; ``Recording.truncated`` says so.
"""

from __future__ import annotations

import csv
import functools
import math
from dataclasses import dataclass
from decimal import Decimal
from pathlib import Path
from typing import Any

import numpy as np

from se2sim import __version__, rrd_read, schema
from se2sim.lie import SE2
from se2sim.motion import Trajectory
from se2sim.world import World, WorldConfig

__all__ = [
    "SUMMARY_EPISODES",
    "CheckReport",
    "Recording",
    "RecordingError",
    "WorldlessRecording",
    "check",
    "export",
    "export_columns",
    "export_format",
    "load",
    "printable",
    "summary",
]


class RecordingError(ValueError):
    """A file that is not a readable se2sim recording; the message is one line, with
    whatever came from the file escaped (``printable``)."""

    def __init__(self, message: str) -> None:
        super().__init__(printable(message, limit=600))


class WorldlessRecording(RecordingError):
    """A readable ``.rrd`` with no se2sim world in it (frames only, as ``se3_deltas``
    writes, or another program's): nothing to replay, but the viewer can show it."""


def printable(text: str, limit: int = 200) -> str:
    """``text`` safe to print: control and other non-printable characters (terminal
    escape sequences, newlines) written as Python escapes, cut to ``limit`` characters."""
    shown = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text[:limit + 1])
    return shown if len(shown) <= limit else shown[:limit - 1] + "…"


@dataclass(frozen=True, repr=False, eq=False)
class Recording:
    """What a recording holds.

    ``episodes``: one ``Trajectory`` per reset; ``contacts``: per episode, a bool array
    ``(N,)``: whether step k touched anything; ``config``: the world it ran in;
    ``properties``: scenario, se2sim version, command line, ...; ``truncated``: the file
    ended early (a crash) and was read up to its last complete message; ``labels``: per
    episode its label for people (``""``: none); ``obstacle_poses``: per episode the
    movable obstacles' poses ``SE2`` ``(N + 1, k)`` after each row (``k`` may be 0).
    Recordings older than these two fields get ``""`` and the obstacle poses that can be
    known: where the config puts them until the robot first touches something, NaN from
    that step on (``se2sim.schema``).
    """

    path: Path
    episodes: tuple[Trajectory, ...]
    contacts: tuple[np.ndarray, ...]
    config: WorldConfig
    properties: dict[str, str]
    truncated: bool
    labels: tuple[str, ...]
    obstacle_poses: tuple[SE2, ...]

    @property
    def steps(self) -> int:
        """Commands over all episodes."""
        return sum(len(e) for e in self.episodes)

    @property
    def contact_model(self) -> int:
        """The contact model of the world that made it (``schema.CONTACT_MODEL``)."""
        return schema.contact_model(self.properties)

    @property
    def trajectory(self) -> Trajectory:
        """The trajectory of a single-episode recording."""
        if len(self.episodes) != 1:
            raise ValueError(f"{self.path} holds {len(self.episodes)} episodes; use .episodes")
        return self.episodes[0]

    def camera_poses(self, episode: int) -> SE2:
        """``T_world_camera`` ``(N + 1,)`` of an episode: each pose with the config's
        camera mount."""
        return self.episodes[episode].poses @ self.config.camera.mount().T_robot_camera

    def __repr__(self) -> str:
        scenario = printable(self.properties.get("scenario", "?"))
        return (f"Recording({str(self.path)!r}, scenario={scenario!r}, "
                f"episodes={len(self.episodes)}, steps={self.steps}, "
                f"truncated={self.truncated})")

    def __str__(self) -> str:
        return summary(self)


@dataclass(frozen=True)
class CheckReport:
    """Outcome of ``check``: ``steps`` compared; ``first_divergence`` = ``(episode, step)``
    of the first differing pose (``None`` when all match bit for bit) and ``error`` there
    [m or rad, max over x, y, θ]; ``reason``: why it could not be re-run, when the
    recorded config refuses the recorded start pose or command (``error`` is then inf);
    ``contact``: whether the recording or the re-simulation touched something in that step;
    ``recorded_version`` and ``recorded_contact_model``: the se2sim release and the contact
    model (``schema.CONTACT_MODEL``) the recording was made with."""

    path: Path
    steps: int
    first_divergence: tuple[int, int] | None
    error: float = 0.0
    reason: str = ""
    contact: bool = False
    recorded_version: str = __version__
    recorded_contact_model: int = schema.CONTACT_MODEL

    @property
    def ok(self) -> bool:
        """Whether every step matched bit for bit."""
        return self.first_divergence is None

    @property
    def contact_model_differs(self) -> bool:
        """Whether the recording's world resolved contacts differently from this one."""
        return self.recorded_contact_model != schema.CONTACT_MODEL

    @property
    def expected(self) -> bool:
        """Whether the divergence is the one a changed contact model explains: at a step
        with contact, in a recording made with another contact model."""
        return (not self.ok and not self.reason and self.contact
                and self.contact_model_differs)

    @property
    def failed(self) -> bool:
        """Whether the re-simulation differs where it should not (a divergence that the
        contact model does not explain)."""
        return not self.ok and not self.expected

    def __str__(self) -> str:
        if self.ok:
            head = f"{self.path}: all {self.steps} steps match bit for bit"
        else:
            episode, step = self.first_divergence  # type: ignore[misc]
            what = self.reason or (f"|Δpose| = {self.error:.3g}, "
                                   + ("a step with contact" if self.contact
                                      else "a step without contact"))
            head = (f"{self.path}: diverges at episode {episode}, step {step} ({what}) "
                    f"after {self.steps} matching steps")
        note = self._note()
        return f"{head}\n  {note}" if note else head

    def _note(self) -> str:
        """A sentence on the recording's release, where it explains or excuses nothing."""
        recorded, now = self.recorded_version, __version__
        if self.contact_model_differs:
            note = (f"recorded with se2sim {recorded}, whose world resolves contacts "
                    f"differently from {now}: steps with contact are expected to differ")
            if self.ok or self.reason:
                return note
            if self.expected:
                return note + "; this one did, and the steps after it were not compared"
            return note + ", but this step had none: the difference is real"
        if not self.ok and recorded != now:
            return (f"recorded with se2sim {recorded}, re-simulated with {now} (the same "
                    "contact model): the physics may have changed between the two")
        return ""


# -- reading --------------------------------------------------------------------------------
def _read(path: Path) -> tuple[dict[str, str], dict[str, Any], bool]:
    """The recording properties, the ``/exact/step`` columns in ``step`` order (the
    obstacle columns ``(n, k)``, the others ``(n,)``, strings as ``(codes, categories)``)
    and whether the file was cut short;
    read in rerun's reader process (``se2sim.rrd_read``)."""
    try:
        read = rrd_read.read_entities(path, (schema.PROPERTIES_ENTITY, schema.STEP_ENTITY))
    except rrd_read.RrdReadError as err:
        raise RecordingError(f"{path}: {err}") from None
    props: dict[str, str] = {}
    found = read.entities[schema.PROPERTIES_ENTITY]
    if found is not None:
        for name, values in found.columns.items():
            if isinstance(values, tuple):  # strings: (codes, categories)
                codes, categories = values
                if len(codes) and not name.startswith("rerun."):
                    props[name] = str(categories[int(codes[0])])
    steps = read.entities[schema.STEP_ENTITY]
    if steps is None:
        return props, {}, read.truncated
    if schema.STEP_TIMELINE not in steps.index:
        raise schema.SchemaError(f"{schema.STEP_ENTITY} has rows off the "
                                 f"{schema.STEP_TIMELINE} timeline")
    order = np.argsort(steps.index[schema.STEP_TIMELINE], kind="stable")
    columns: dict[str, Any] = {}
    for name in (*schema.STEP_COLUMNS, schema.LABEL_COLUMN, *schema.OBSTACLE_COLUMNS):
        if name not in steps.columns:
            continue
        k, many = steps.per_row[name], name in schema.OBSTACLE_COLUMNS
        if k < 0 or (not many and k != 1):
            rule = "as many values in each row" if many else "one value a row"
            raise schema.SchemaError(f"{schema.STEP_ENTITY}: column {name} must hold {rule}")
        values = steps.columns[name]
        if isinstance(values, tuple):  # strings: (codes, categories)
            columns[name] = (values[0][order], values[1])
        else:
            columns[name] = (values.reshape(steps.rows, k) if many else values)[order]
    return props, columns, read.truncated


def load(path: str | Path) -> Recording:
    """Read a recording written by ``se2sim.record.Recorder``."""
    path = Path(path)
    if not path.exists():
        raise RecordingError(f"{path}: no such file")
    if path.is_dir():
        raise RecordingError(f"{path} is a folder, not a recording (.rrd) file")
    if path.stat().st_size == 0:
        raise RecordingError(f"{path}: the file is empty")
    try:
        props, columns, truncated = _read(path)
    except schema.SchemaError as err:
        raise RecordingError(f"{path}: {err}") from None
    if "config_toml" not in props:
        if truncated:
            raise RecordingError(f"{path}: cut before its world config was written (a crash "
                                 "at the very start?)")
        raise WorldlessRecording(f"{path}: not a recording of an se2sim world (no world "
                                 "config property), so nothing to replay or check; a "
                                 "recording of frames only, such as se3_deltas.rrd, opens in "
                                 f"the viewer: se2sim replay {path} --web, or rerun {path}")
    try:
        config = WorldConfig.from_toml(props["config_toml"])
    except (ValueError, TypeError, OverflowError, RecursionError) as err:
        raise RecordingError(f"{path}: its world config is not valid for se2sim "
                             f"{__version__} (recorded with se2sim "
                             f"{props.get('se2sim_version', '?')}): {err}") from None
    if not columns:
        why = "it was cut before its first step" if truncated else "it holds no steps"
        raise RecordingError(f"{path}: no steps to read ({why})")
    try:
        schema.contact_model(props)
        steps = schema.decode_steps(columns, _configured_obstacles(config))
    except schema.SchemaError as err:
        raise RecordingError(f"{path}: {err}") from None
    return Recording(path, steps.trajectories, steps.contacts, config, props, truncated,
                     steps.labels, steps.obstacle_poses)


def _configured_obstacles(config: WorldConfig) -> SE2:
    """The movable obstacles' poses ``(k,)`` where ``config`` puts them."""
    movable = [o for o in config.obstacles if o.movable]
    if not movable:
        return SE2.identity(shape=(0,))
    return SE2.from_xytheta(*np.array([(o.x, o.y, o.theta) for o in movable]).T)


# -- checking -------------------------------------------------------------------------------
def check(source: str | Path | Recording, *, progress: bool = False) -> CheckReport:
    """Re-simulate a recording in a world rebuilt from its config; compare every pose
    bit for bit. ``progress`` shows a progress bar (on stderr) over the steps."""
    from tqdm import tqdm

    rec = source if isinstance(source, Recording) else load(source)
    bar = tqdm(total=rec.steps, desc="re-simulating", unit="step", disable=not progress,
               leave=False)
    try:
        return _check(rec, bar)
    finally:
        bar.close()


def _check(rec: Recording, bar: Any) -> CheckReport:
    matched = 0
    world: World | None = None
    report = functools.partial(CheckReport, rec.path,
                               recorded_version=rec.properties.get("se2sim_version", "?"),
                               recorded_contact_model=rec.contact_model)
    for e, (traj, contacts) in enumerate(zip(rec.episodes, rec.contacts, strict=True)):
        start = traj.poses[0]
        try:
            if world is None:
                world = World(rec.config, start=start)
            else:
                world.reset(start)
        except ValueError as err:  # e.g. the start pose overlaps something in this config
            return report(matched, (e, 0), math.inf, f"refused: {err}")
        for k, cmd in enumerate(traj.commands, start=1):
            try:
                result = world.step(cmd.delta, cmd.frame, cmd.target)
            except ValueError as err:  # e.g. the command exceeds this config's limits
                return report(matched, (e, k), math.inf, f"refused: {err}",
                              bool(contacts[k - 1]))
            want = traj.poses[k]
            if not np.array_equal(result.pose.params, want.params):
                error = float(np.max(np.abs(result.pose.rminus(want))))
                contact = bool(contacts[k - 1]) or result.contact
                return report(matched, (e, k), error, "", contact)
            matched += 1
            bar.update()
    return report(matched, None)


# -- summaries and export -------------------------------------------------------------------
SUMMARY_EPISODES = 10  # episodes listed one a line by summary(); the rest are counted


def summary(source: str | Path | Recording) -> str:
    """A few lines for people (a path is loaded first): scenario, version, then per episode
    its label, steps, duration, path length, final pose and contact steps (the first
    ``SUMMARY_EPISODES``, the last, and how many between). Strings from the file are
    escaped (``printable``)."""
    rec = source if isinstance(source, Recording) else load(source)
    props = rec.properties
    lines = [printable(str(rec.path), 400),
             f"  scenario: {printable(props.get('scenario', '?'))}, "
             f"se2sim {printable(props.get('se2sim_version', '?'), 40)}, "
             f"{len(rec.episodes)} episode(s), {rec.steps} steps"
             + (" (truncated: read up to the last complete message)" if rec.truncated else "")]
    shown = list(range(len(rec.episodes)))
    if len(shown) > SUMMARY_EPISODES + 1:
        shown = [*shown[:SUMMARY_EPISODES], -1, shown[-1]]
    for e in shown:
        if e < 0:
            lines.append(f"  ... {len(rec.episodes) - SUMMARY_EPISODES - 1} more episodes")
            continue
        traj, contact = rec.episodes[e], rec.contacts[e]
        T = traj.poses[-1]
        hits = np.flatnonzero(contact) + 1
        listed = ", ".join(map(str, hits[:8])) + (" ..." if len(hits) > 8 else "")
        label = f" '{printable(rec.labels[e], 80)}'" if rec.labels[e] else ""  # (escaped once)
        lines.append(
            f"  episode {e}{label}: {len(traj)} steps, "
            f"{traj.times[-1] - traj.times[0]:.3f} s, path {traj.path_length:.3f} m, final "
            f"pose x={T.x:z.4f} m y={T.y:z.4f} m θ={T.theta:z.4f} rad, contact steps: "
            f"{len(hits)}" + (f" [{listed}]" if len(hits) else ""))
    return "\n".join(lines)


def export(source: str | Path | Recording, out: str | Path) -> Path:
    """Write every row (an episode's start and each step) as ``.csv`` or ``.npz``, chosen
    by the suffix (a path is loaded first); returns ``out``.

    Columns: ``episode``, ``label``, ``step`` (0 at the start row), ``time`` [s] = step ×
    dt exactly (the decimal product of the step and the config's dt as written, e.g.
    ``0.3`` for step 3 at dt = 0.1; in ``.npz`` the float64 nearest it); the pose ``x, y,
    theta`` [m, rad] (``T_world_robot``); the command that led there ``dx, dy, dtheta``
    (NaN on start rows), ``frame``, ``target``, ``contact``; the camera's pose
    ``camera_x, camera_y, camera_theta`` (``T_world_camera``); per movable obstacle ``i``
    ``obstacle<i>_x, obstacle<i>_y, obstacle<i>_theta`` (NaN where an older recording
    does not know them)."""
    out = Path(out)
    export_format(out)
    rec = source if isinstance(source, Recording) else load(source)
    columns = export_columns(rec)
    if out.suffix == ".npz":
        arrays = {name: values.astype(np.str_) if values.dtype == object else values
                  for name, values in columns.items()}
        arrays["time"] = np.array([float(t) for t in columns["time"]], dtype=np.float64)
        np.savez(out, **arrays)  # type: ignore[arg-type]
        return out
    with out.open("w", encoding="utf-8", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(columns)
        texts = [_csv_texts(values) for values in columns.values()]
        writer.writerows(zip(*texts, strict=True))
    return out


def export_format(out: Path) -> str:
    """``"csv"`` or ``"npz"``, by ``out``'s suffix; ``ValueError`` naming it otherwise."""
    if out.suffix not in (".csv", ".npz"):
        raise ValueError(f"export file must end in .csv or .npz, got {out.name!r}")
    return out.suffix[1:]


def export_columns(rec: Recording) -> dict[str, np.ndarray]:
    """The columns that ``export`` writes, one entry a row (``time`` as ``Decimal``)."""
    dt = Decimal(repr(float(rec.config.dt)))
    parts: dict[str, list[np.ndarray]] = {}

    def add(name: str, values: Any) -> None:
        parts.setdefault(name, []).append(np.asarray(values))

    k = 0
    for e, traj in enumerate(rec.episodes):
        n = len(traj.poses)
        step = np.arange(n)
        add("episode", np.full(n, e))
        add("label", np.full(n, rec.labels[e], dtype=object))
        add("step", step)
        add("time", np.array([dt * int(i) for i in step], dtype=object))
        for name, values in zip(("x", "y", "theta"), traj.poses.as_xytheta().T, strict=True):
            add(name, values)
        delta = np.full((n, 3), np.nan)
        frame, target = np.full(n, "", dtype=object), np.full(n, "", dtype=object)
        if len(traj):
            delta[1:] = traj.deltas.as_xytheta()
            frame[1:] = [c.frame.value for c in traj.commands]
            target[1:] = [c.target.value for c in traj.commands]
        for name, values in zip(("dx", "dy", "dtheta"), delta.T, strict=True):
            add(name, values)
        add("frame", frame)
        add("target", target)
        add("contact", np.concatenate([[False], rec.contacts[e]]))
        camera = rec.camera_poses(e).as_xytheta()
        for name, values in zip(("camera_x", "camera_y", "camera_theta"), camera.T,
                                strict=True):
            add(name, values)
        obstacles = rec.obstacle_poses[e]
        k = obstacles.shape[1]
        xyt = _xytheta(obstacles.params)  # (n, k, 3)
        for i in range(k):
            for j, q in enumerate(("x", "y", "theta")):
                add(f"obstacle{i}_{q}", xyt[:, i, j])
    return {name: np.concatenate(values) for name, values in parts.items()}


def _xytheta(params: np.ndarray) -> np.ndarray:
    """``(..., 4)`` pose parameters as ``(..., 3)`` x, y, θ (NaN stays NaN)."""
    theta = np.arctan2(params[..., 1], params[..., 0])
    return np.stack([params[..., 2], params[..., 3], theta], axis=-1)


def _csv_texts(values: np.ndarray) -> list[str]:
    """A column as CSV cells: floats as their shortest exact ``repr``, decimals and the
    rest with ``str``."""
    if values.dtype.kind == "f":
        return [repr(v) for v in values.tolist()]
    return [str(v) for v in values.tolist()]
