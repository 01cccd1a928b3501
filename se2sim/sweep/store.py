"""The results on disk: a Parquet dataset under ``--out``, one file per finished task.

``OUT/sweep.json`` holds the spec the results belong to; ``OUT/results/`` holds
``part-c<cell>-k<chunk>.parquet``, one per task, each written to a temporary name and
renamed into place (atomic on POSIX): a driver that dies loses no file it finished, leaves
no half file, and a retried or repeated task rewrites its own file instead of adding rows.
``pyarrow.parquet.read_table(OUT/results)`` reads the whole table. A resume reads every
task file back first: one that is not its task's rows (truncated by a copy, a full disk) is
moved to ``OUT/damaged/`` and its task run again.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from se2sim.sweep.episodes import RESULT_COLUMNS
from se2sim.sweep.spec import SweepSpec, jsonable
from se2sim.sweep.tasks import Task, tasks

__all__ = ["ResultStore", "StoreError", "rows_table", "schema"]

_PART = re.compile(r"part-c(\d+)-k(\d+)\.parquet")
_TYPES: dict[str, pa.DataType] = {
    "cell": pa.int64(), "chunk": pa.int64(), "episode": pa.int64(), "seed": pa.int64(),
    "episode_seed": pa.int64(), "success": pa.bool_(), "steps": pa.int64(),
    "contacts": pa.int64(), "final_position_error": pa.float64(),
    "final_heading_error": pa.float64(), "wall_episode_s": pa.float64(), "frame": pa.string(),
}


class StoreError(ValueError):
    """``--out`` cannot hold this sweep (another sweep's results, results without their
    ``sweep.json``, or not a folder)."""


def _param_type(values: tuple[Any, ...]) -> pa.DataType | None:
    """The Arrow type of a swept world key's values; ``None``: stored as JSON text."""
    if all(isinstance(v, bool) for v in values):
        return pa.bool_()
    if all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        return pa.int64()
    if all(isinstance(v, float) for v in values):
        return pa.float64()
    if all(isinstance(v, str) for v in values):
        return pa.string()
    if all(isinstance(v, tuple) and all(isinstance(e, float) for e in v) for v in values):
        return pa.list_(pa.float64())
    return None


def schema(spec: SweepSpec) -> pa.Schema:
    """The table's columns: ``cell``, ``chunk``, ``episode``, the swept parameters, then
    ``RESULT_COLUMNS`` (``cell`` and ``episode`` together are the key of a row)."""
    fields = [pa.field(n, _TYPES[n]) for n in ("cell", "chunk", "episode")]
    for key, values in spec.world_axes:
        fields.append(pa.field(f"world.{key}", _param_type(values) or pa.string()))
    if spec.frames:
        fields.append(pa.field("frame", pa.string()))
    fields += [pa.field(n, _TYPES[n]) for n in RESULT_COLUMNS]
    return pa.schema(fields)


def _json_columns(spec: SweepSpec) -> set[str]:
    return {f"world.{key}" for key, values in spec.world_axes if _param_type(values) is None}


def rows_table(spec: SweepSpec, rows: dict[str, list]) -> pa.Table:
    """Rows as ``episodes.run_task`` returns them (columns of Python values), as a table
    of ``schema(spec)`` (a swept value with no Arrow type of its own as JSON text)."""
    columns = {}
    as_json = _json_columns(spec)
    for f in schema(spec):
        values = rows[f.name]
        if f.name in as_json:
            values = [json.dumps(v, default=jsonable) for v in values]
        columns[f.name] = pa.array(values, type=f.type)
    return pa.Table.from_pydict(columns, schema=schema(spec))


class ResultStore:
    """The results of ``spec`` under folder ``out`` (created). ``StoreError`` if ``out``
    is a file, holds another sweep's results or results without a ``sweep.json``, or
    (unless ``resume``) holds any results. With ``resume``, damaged task files are moved
    aside first (``set_aside``)."""

    def __init__(self, out: str | Path, spec: SweepSpec, *, resume: bool = False) -> None:
        self.out = Path(out)
        self.spec = spec
        self.schema = schema(spec)
        self.parts = self.out / "results"
        for place in (self.out, *self.out.parents):
            if place.exists():
                if not place.is_dir():
                    raise StoreError(f"--out {self.out}: {place} is not a folder")
                break
        self.parts.mkdir(parents=True, exist_ok=True)
        meta = self.out / "sweep.json"
        text = spec.to_json()
        if self.done() and not meta.exists():
            raise StoreError(f"--out {self.out} holds task results but no sweep.json: "
                             "which sweep they belong to is unknown, use another --out")
        if meta.exists() and meta.read_bytes() != text.encode("utf-8") and self.done():
            raise StoreError(f"--out {self.out} holds the results of another sweep (its "
                             "sweep.json differs from this spec): use another --out")
        #: ``(damaged file, where it was moved)`` of each task file that ``resume`` found
        #: unreadable, or not that task's rows (a truncated copy, a full disk): run again
        self.set_aside: list[tuple[Path, Path]] = []
        if resume:
            self._set_aside_damaged()
        if self.done() and not resume:
            raise StoreError(f"--out {self.out} already holds {len(self.done())} task "
                             "results of this sweep: --resume completes them, or use "
                             "another --out")
        _atomic_write(meta, text.encode("utf-8"))

    def _set_aside_damaged(self) -> None:
        """Move each task file that does not read back as its task's rows to
        ``OUT/damaged/`` (so that the task counts as not done, and runs again)."""
        counts = {t.key: t.count for t in tasks(self.spec)}
        for path in sorted(self.parts.iterdir()):
            m = _PART.fullmatch(path.name)
            if not m:
                continue
            cell, chunk = int(m.group(1)), int(m.group(2))
            try:
                table = pq.read_table(path, schema=self.schema)
                good = (table.num_rows == counts.get((cell, chunk))
                        and set(table.column("cell").to_pylist()) == {cell}
                        and set(table.column("chunk").to_pylist()) == {chunk})
            except (pa.ArrowException, OSError, ValueError):
                good = False
            if not good:
                aside = self.out / "damaged" / path.name
                aside.parent.mkdir(exist_ok=True)
                os.replace(path, aside)
                self.set_aside.append((path, aside))

    def done(self) -> set[tuple[int, int]]:
        """The ``(cell, chunk)`` of every task whose file is written."""
        found = set()
        for path in self.parts.iterdir():
            m = _PART.fullmatch(path.name)
            if m:
                found.add((int(m.group(1)), int(m.group(2))))
        return found

    def write(self, task: Task, rows: dict[str, list]) -> Path:
        """Write ``task``'s rows (columns as ``episodes.run_task`` returns them) as its one
        file, atomically; the path."""
        table = rows_table(self.spec, rows)
        cell, chunk = task.key
        path = self.parts / f"part-c{cell:07d}-k{chunk:06d}.parquet"
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        try:
            pq.write_table(table, tmp)
            os.replace(tmp, path)
        except BaseException:  # (Ctrl-C mid-write too: no half file left behind)
            tmp.unlink(missing_ok=True)
            raise
        return path

    def table(self) -> pa.Table:
        """Every row written, sorted by ``(cell, episode)``."""
        files = sorted(p for p in self.parts.iterdir() if _PART.fullmatch(p.name))
        if not files:
            return self.schema.empty_table()
        table = pa.concat_tables([pq.read_table(p, schema=self.schema) for p in files])
        return table.sort_by([("cell", "ascending"), ("episode", "ascending")])


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)
