"""The units of work of a sweep: each cell's episodes cut into chunks (one Ray task each),
and the episode seeds, derived from the cell alone.

A task is named by ``(cell, chunk)``; its episodes are ``chunk · spec.chunk`` onwards within
the cell, and episode ``e`` of a cell with grid seed ``s`` runs ``reset(seed=episode_seed(s,
e))``: the same numbers whatever the number of workers, the order tasks finish in, retries
or resumes. With ``--record``, episode ``e`` of cell ``c`` is recorded to
``recording_name(c, e)`` under ``--out``: ``recordings/c<cell:07d>/e<episode:06d>.rrd``
(the row's ``cell`` and ``episode`` columns name its file).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from se2sim.sweep.spec import Cell, SweepSpec

__all__ = ["RECORDINGS", "Task", "episode_seed", "recording_name", "tasks"]

RECORDINGS = "recordings"  # the folder of the recordings under --out


@dataclass(frozen=True)
class Task:
    """Episodes ``first .. first + count - 1`` of ``cell``: chunk number ``chunk`` of it."""

    cell: Cell
    chunk: int
    first: int
    count: int

    @property
    def key(self) -> tuple[int, int]:
        """``(cell index, chunk)``: the task's name in the results (one file each)."""
        return (self.cell.index, self.chunk)


def episode_seed(seed: int, episode: int) -> int:
    """The env seed of episode ``episode`` (0-based within its cell) of a cell with grid
    seed ``seed``: 63 bits of ``numpy.random.SeedSequence([seed, episode])`` (independent
    streams for distinct pairs)."""
    state = np.random.SeedSequence([seed, episode]).generate_state(1, dtype=np.uint64)
    return int(state[0]) >> 1


def recording_name(cell: int, episode: int) -> str:
    """The recording of episode ``episode`` of cell ``cell``, relative to ``--out``."""
    return f"{RECORDINGS}/c{cell:07d}/e{episode:06d}.rrd"


def tasks(spec: SweepSpec) -> list[Task]:
    """Every task of ``spec``, cell by cell in the grid's order, chunks in order."""
    out = []
    for cell in spec.cells():
        for chunk, first in enumerate(range(0, spec.episodes, spec.chunk)):
            out.append(Task(cell, chunk, first, min(spec.chunk, spec.episodes - first)))
    return out
