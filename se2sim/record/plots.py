"""The time series a recording shows beside the map, one series per episode.

Each episode gets its own series (``/plots/pose/<episode>``: x, y, θ, ...) on the timeline
``episode_step`` (the step within the episode, 0 at its start), so a scenario's episodes lie
over one another from 0 instead of end to end, and nothing draws a line across a reset.
(One timeline per episode was the alternative; but the viewer shows one timeline at a time,
so the episodes could not be compared in one plot.) A quantity has one colour in every
panel — x red, y green, θ blue, contact grey, reward gold — and an episode its shade of it
and its label in the series' name. θ is plotted unwrapped within an episode (it goes on
past ±π instead of jumping by 2π).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import rerun as rr

if TYPE_CHECKING:
    from se2sim.record.rows import Block

__all__ = ["QUANTITY_COLORS", "PlotWriter", "episode_name", "series_color"]

QUANTITY_COLORS: dict[str, tuple[int, int, int]] = {
    "x": (220, 40, 40), "y": (40, 170, 60), "theta": (60, 110, 230),
    "contact": (150, 150, 150), "reward": (240, 180, 20),
}
OTHER_COLOR = (170, 90, 200)  # series logged with log_scalar under other names
_XYT = ("x", "y", "theta")  # the pose and command panels' series, in this order
_SHADES = (0.0, 0.45, 0.25, 0.6)  # an episode's mix toward white, cycling


def episode_name(episode: int, label: str) -> str:
    """How an episode is named for people: its label, else ``episode <i>``."""
    return label or f"episode {episode}"


def series_color(quantity: str, episode: int) -> list[int]:
    """The colour of ``quantity``'s series in ``episode``: the quantity's colour, shaded
    toward white by episode."""
    base = np.array(QUANTITY_COLORS.get(quantity, OTHER_COLOR), dtype=np.float64)
    mix = _SHADES[episode % len(_SHADES)]
    return [round(float(v)) for v in base + mix * (255.0 - base)]


class PlotWriter:
    """Sends a block's pose, command and contact series, and scalar series, per episode."""

    def __init__(self, stream: rr.RecordingStream) -> None:
        self.stream = stream
        self._styled: set[str] = set()  # series paths whose style was logged
        self._last_theta: dict[int, float] = {}  # per episode, the last unwrapped θ

    def draw(self, block: Block) -> None:
        """Per episode: ``/plots/pose/<e>`` (x, y, θ unwrapped), ``/plots/command/<e>``
        (the command's Δ x, y, θ) and ``/plots/contact/<e>``: one entity per panel and
        episode, its quantities as the instances of its scalars (one send each)."""
        send = self.stream.send_columns
        for e, rows in block.episodes():
            idx = block.index_of(rows)
            label = block.labels[e]
            params = block.params[rows]
            pose = np.stack([params[:, 2], params[:, 3],
                             self._unwrapped(e, block.theta[rows])], axis=1)
            path = self._styled_path(f"plots/pose/{e}", _XYT, e, label)
            send(path, idx, rr.Scalars.columns(scalars=pose))
            cmd = rows[block.is_cmd[rows]]
            if not len(cmd):
                continue
            cmd_idx = block.index_of(cmd)
            path = self._styled_path(f"plots/command/{e}", _XYT, e, label)
            send(path, cmd_idx, rr.Scalars.columns(scalars=block.delta_xytheta[cmd]))
            path = self._styled_path(f"plots/contact/{e}", ("contact",), e, label)
            send(path, cmd_idx, rr.Scalars.columns(scalars=block.contact[cmd].astype(float)))

    def scalars(self, name: str, index: list[Any], episode: int, label: str,
                values: Sequence[float]) -> None:
        """A series ``/plots/reward/<episode>`` (``name == "reward"``) or
        ``/plots/scalar/<name>/<episode>`` at the rows of ``index``."""
        where = f"plots/reward/{episode}" if name == "reward" else (
            f"plots/scalar/{name}/{episode}")
        path = self._styled_path(where, (name,), episode, label)
        self.stream.send_columns(path, index, rr.Scalars.columns(
            scalars=np.asarray(values, dtype=np.float64)))

    def _styled_path(self, path: str, quantities: tuple[str, ...], episode: int,
                     label: str) -> str:
        """``path``, the colours and names of its series (one per quantity, in order)
        logged (static) the first time."""
        if path not in self._styled:
            self._styled.add(path)
            name = episode_name(episode, label)
            self.stream.log(path, rr.SeriesLines(
                colors=[series_color(q, episode) for q in quantities],
                widths=[1.5] * len(quantities),
                names=[f"{'θ' if q == 'theta' else q} · {name}" for q in quantities]),
                static=True)
        return path

    def _unwrapped(self, episode: int, theta: np.ndarray) -> np.ndarray:
        """θ of an episode's rows, continuing from its last unwrapped value."""
        last = self._last_theta.get(episode)
        # np.unwrap keeps the first value: `last` first, so that the block continues it
        out = np.unwrap(theta) if last is None else np.unwrap(np.r_[last, theta])[1:]
        if len(out):
            self._last_theta[episode] = float(out[-1])
        return out
