"""The recording format that writer (``se2sim.record``) and reader (``se2sim.replay``) share.

Names, dtypes and the conversions between step values and column arrays; no rerun here.
What a replay reads back is two things, and only these (the drawing under ``/world`` and the
scalars under ``/plots`` are for the viewer)::

    /__properties/se2sim   recording properties (strings): scenario, config_toml (the
                           WorldConfig as TOML), se2sim_version, command_line, contact_model
                           (since 0.3.0), and whatever a Recorder was given besides
    /exact/step            one row per episode start and per step, on the timelines ``step``
                           (a sequence counting rows over the whole recording) and
                           ``sim_time`` (a duration: simulated seconds summed over episodes)

``/exact/step`` columns (``STEP_COLUMNS``; float64 unless said): ``cos, sin, x, y``: the
pose ``T_world_robot`` after the row; ``time``: seconds since the episode's start;
``episode`` (int64); the command that led there: ``d_cos, d_sin, d_x, d_y`` (the delta),
``frame``, ``target`` (str, ``Frame`` / ``Target`` values), ``contact`` (1.0 when the step
touched anything, else 0.0). An episode's start row has NaN deltas, empty frame and target
and no contact. Poses and deltas are stored as their exact float64 parameters, so a recording
reads back bit for bit.

``CONTACT_MODEL`` (``se2sim.world``) numbers the way the world resolves contacts; it
changes when a release makes a step with contact end elsewhere (free-space steps are exact
group results and never change). A recording stores the model it was made with; one
without the property is model ``UNMARKED_CONTACT_MODEL`` (se2sim 0.2.x, before the
property existed).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from se2sim import __version__
from se2sim.lie import SE2
from se2sim.motion import Command, Frame, Target, Trajectory
from se2sim.world import CONTACT_MODEL

PROPERTIES = "se2sim"  # the recording-property entity's name
PROPERTIES_ENTITY = f"/__properties/{PROPERTIES}"
STEP_ENTITY = "/exact/step"
STEP_TIMELINE = "step"  # sequence: row number over the whole recording
SIM_TIMELINE = "sim_time"  # duration: simulated time summed over episodes
STEP_COLUMNS: dict[str, type] = {
    "cos": np.float64, "sin": np.float64, "x": np.float64, "y": np.float64,
    "time": np.float64, "episode": np.int64,
    "d_cos": np.float64, "d_sin": np.float64, "d_x": np.float64, "d_y": np.float64,
    "frame": np.str_, "target": np.str_, "contact": np.float64,
}
POSE_COLUMNS = ("cos", "sin", "x", "y")
DELTA_COLUMNS = ("d_cos", "d_sin", "d_x", "d_y")

UNMARKED_CONTACT_MODEL = 2  # the model of a recording without a contact_model property


class SchemaError(ValueError):
    """Columns or properties that do not follow this format; the message is one line."""


def recording_properties(scenario: str, config_toml: str, command_line: str,
                         extra: Mapping[str, str] | None = None) -> dict[str, str]:
    """The properties a new recording stores (``extra`` added last)."""
    return {
        "scenario": scenario,
        "config_toml": config_toml,
        "se2sim_version": __version__,
        "command_line": command_line,
        "contact_model": str(CONTACT_MODEL),
        **(extra or {}),
    }


def contact_model(properties: Mapping[str, str]) -> int:
    """The contact model a recording was made with (see ``CONTACT_MODEL``)."""
    value = properties.get("contact_model")
    if value is None:
        return UNMARKED_CONTACT_MODEL
    try:
        return int(value)
    except ValueError:
        raise SchemaError(f"property contact_model must be an integer, got {value!r}") from None


def encode_steps(pose: np.ndarray, time: np.ndarray, episode: np.ndarray, delta: np.ndarray,
                 frame: np.ndarray, target: np.ndarray, contact: np.ndarray
                 ) -> dict[str, np.ndarray]:
    """The ``/exact/step`` columns of ``n`` rows: ``pose`` and ``delta`` ``(n, 4)``
    parameters (``delta`` NaN on start rows), the rest ``(n,)`` (``frame``/``target`` ``""``
    and ``contact`` false on start rows)."""
    columns = {name: pose[:, i] for i, name in enumerate(POSE_COLUMNS)}
    columns.update(time=time, episode=episode)
    columns.update({name: delta[:, i] for i, name in enumerate(DELTA_COLUMNS)})
    columns.update(frame=frame, target=target, contact=contact)
    return {name: np.asarray(columns[name], dtype=dtype) for name, dtype in STEP_COLUMNS.items()}


def decode_steps(columns: Mapping[str, np.ndarray]
                 ) -> tuple[tuple[Trajectory, ...], tuple[np.ndarray, ...]]:
    """Episodes from ``/exact/step`` columns (rows in ``step`` order): one ``Trajectory``
    per start row and the command rows after it, and per episode the contact flags
    ``(N,)`` bool of its steps. ``SchemaError`` when columns are missing or the rows do not
    form episodes."""
    missing = [name for name in STEP_COLUMNS if name not in columns]
    if missing:
        raise SchemaError(f"{STEP_ENTITY} lacks the column(s) {', '.join(missing)}")
    col: dict[str, np.ndarray] = {name: np.asarray(columns[name]).astype(dtype, copy=False)
           for name, dtype in STEP_COLUMNS.items()}
    try:
        pose = SE2(np.stack([col[k] for k in POSE_COLUMNS], axis=-1))
    except ValueError as err:
        raise SchemaError(f"{STEP_ENTITY} poses: {err}") from None
    delta = np.stack([col[k] for k in DELTA_COLUMNS], axis=-1)
    is_cmd = ~np.isnan(delta[:, 0])
    contact = col["contact"] > 0.5
    episode = col["episode"]
    frames = _parse_each(col["frame"], Frame, "frame")
    targets = _parse_each(col["target"], Target, "target")
    rows_of = np.split(np.arange(len(episode)), np.flatnonzero(np.diff(episode)) + 1)
    episodes, contacts = [], []
    for rows in rows_of:
        if not len(rows):
            continue
        if is_cmd[rows[0]] or not is_cmd[rows[1:]].all():
            raise SchemaError(f"episode {episode[rows[0]]}: expected a start row followed "
                              "by command rows")
        cmd_rows = rows[1:]
        try:
            deltas = SE2(delta[cmd_rows]) if len(cmd_rows) else None
        except ValueError as err:
            raise SchemaError(f"episode {episode[rows[0]]} deltas: {err}") from None
        commands = tuple(
            Command._trusted(deltas[i], frames[r], targets[r])  # type: ignore[index, arg-type]
            for i, r in enumerate(cmd_rows)
        )
        episodes.append(Trajectory(pose[rows], col["time"][rows], commands))
        contacts.append(contact[cmd_rows])
    return tuple(episodes), tuple(contacts)


def _parse_each(values: np.ndarray, kind: type[Frame] | type[Target], name: str
                ) -> list[Frame | Target | None]:
    """Each string as a ``kind`` member (``None`` for ``""``), parsing each distinct value
    once."""
    texts = values.tolist()
    try:
        member = {v: kind.parse(v, name) if v else None for v in set(texts)}
    except ValueError as err:
        raise SchemaError(f"{STEP_ENTITY}: {err}") from None
    return [member[v] for v in texts]
