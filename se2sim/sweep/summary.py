"""The summary figure of a sweep: success rate, contact rate and mean steps against the
swept parameter, one line per value of the other swept parameters (seeds pooled)."""

from __future__ import annotations

import json
from collections import defaultdict
from itertools import pairwise
from pathlib import Path
from typing import Any

import pyarrow as pa

from se2sim import plot
from se2sim.sweep.spec import SweepSpec

__all__ = ["rates", "summary_figure"]


def _label(name: str, value: Any) -> str:
    if isinstance(value, list) and len(value) == 2 and name == "world.arena":
        if value[0] == value[1]:  # a square: its side (the axis label says so)
            return f"{value[0]:g} m"
        return f"{value[0]:g}×{value[1]:g} m"
    if isinstance(value, float):
        return f"{value:g}"
    return value if isinstance(value, str) else json.dumps(value)


def _number(name: str, value: Any) -> float | None:
    """Where ``value`` lies on a to-scale axis: a number, or a square arena's side; else
    ``None`` (the axis then spaces the values evenly)."""
    if isinstance(value, bool):
        return None
    if isinstance(value, int | float):
        return float(value)
    if name == "world.arena" and isinstance(value, list) and len(value) == 2 \
            and value[0] == value[1]:
        return float(value[0])
    return None


def _positions(x_name: str, xs: list[str], table: pa.Table) -> list[float] | None:
    """The x positions of the labels ``xs`` to scale when every swept value is a number
    (or a square arena's side); ``None`` otherwise."""
    by_label: dict[str, float | None] = {}
    for value in table.column(x_name).to_pylist():
        by_label.setdefault(_label(x_name, value), _number(x_name, value))
    numbers = [by_label.get(x) for x in xs]
    if len(xs) < 2 or any(n is None for n in numbers):
        return None
    return [float(n) for n in numbers if n is not None]


Rates = tuple[float, float, float, int]


def rates(spec: SweepSpec, table: pa.Table) -> tuple[str, list[str], dict[str, list[Rates]]]:
    """``(x name, x labels, {line label: [(success rate, contact rate, mean steps,
    episodes)] per x})``: the share of episodes that succeeded and that touched anything
    (``contacts > 0``), and their mean length [control steps], by the first swept
    parameter (``seed`` when only seeds are swept) and the others'."""
    swept = spec.swept or ["seed"]
    x_name, others = swept[0], swept[1:]
    cols = table.to_pydict()
    xs: list[str] = []
    groups: dict[str, dict[str, list[int]]] = defaultdict(lambda: defaultdict(lambda: [0, 0, 0, 0]))
    for i in range(table.num_rows):
        x = _label(x_name, cols[x_name][i])
        if x not in xs:
            xs.append(x)
        line = ", ".join(f"{o.removeprefix('world.')} {_label(o, cols[o][i])}"
                         for o in others) or "all"
        tally = groups[line][x]
        tally[0] += bool(cols["success"][i])
        tally[1] += cols["contacts"][i] > 0
        tally[2] += cols["steps"][i]
        tally[3] += 1
    nan = float("nan")
    out = {line: [(t[0] / t[3], t[1] / t[3], t[2] / t[3], t[3]) if (t := by_x.get(x)) else
                  (nan, nan, nan, 0) for x in xs]
           for line, by_x in groups.items()}
    return x_name, xs, out


def summary_figure(spec: SweepSpec, table: pa.Table, path: str | Path) -> Path:
    """Write the summary PNG (PDF, SVG by suffix) of ``table`` to ``path``; the path."""
    x_name, xs, lines = rates(spec, table)
    fig, (ax_s, ax_c, ax_n) = plot.new_figure(3, panel_size=(4.6, 3.8))
    what = spec.env or f"scenario {spec.scenario}"
    to_scale = _positions(x_name, xs, table)
    positions = to_scale or [float(k) for k in range(len(xs))]
    ticks = [f"{p:g}" for p in positions] if to_scale else xs
    for n, (line, values) in enumerate(lines.items()):
        # lines that coincide stay visible: each its own dash and marker size
        style: dict[str, Any] = {"marker": "osD^v"[n % 5], "markersize": 7 - 1.5 * (n % 3),
                                 "linestyle": ("-", "--", ":", "-.")[n % 4], "label": line}
        ax_s.plot(positions, [100 * v[0] for v in values], **style)
        ax_c.plot(positions, [100 * v[1] for v in values], **style)
        ax_n.plot(positions, [v[2] for v in values], **style)
    episodes = table.num_rows // max(1, len(xs) * max(1, len(lines)))
    squares = x_name == "world.arena" and all("×" not in x for x in xs)
    # the labels would touch (~0.09 in a character, on a ~4 in wide axis): slant them
    span = (max(positions) - min(positions) if positions else 0.0) or 1.0
    gap = min((b - a for a, b in pairwise(sorted(positions))), default=span)
    crowded = 4.0 * gap / span < 0.09 * (max(map(len, ticks), default=0) + 1)
    for ax, name in ((ax_s, "success [%]"), (ax_c, "episodes with contact [%]"),
                     (ax_n, "mean episode length [steps]")):
        ax.set_xticks(positions, ticks, rotation=30 if crowded else 0,
                      ha="right" if crowded else "center")
        ax.set_xlabel("arena side [m] (square)" if squares else x_name)
        ax.set_ylabel(name)
        if ax is not ax_n:
            ax.set_ylim(-3, 103)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    fig.suptitle(f"{what}: {episodes} episodes per point "
                 f"({len(spec.seeds)} seeds × {spec.episodes})", fontsize=10)
    return plot.save(fig, path)
