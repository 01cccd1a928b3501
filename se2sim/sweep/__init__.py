"""Sweeps of many episodes on Ray: a TOML spec (``spec``), its tasks and seeds
(``tasks``), one task's episodes (``episodes``), the Parquet results (``store``), the Ray
driver (``driver``) and the summary figure (``summary``). ``se2sim sweep SPEC.toml`` runs
one; Ray comes with the extra ``scale`` (``pip install 'se2sim[scale]'``)."""

from __future__ import annotations

from se2sim.sweep.driver import SweepError, SweepResult, SweepStopped, run_serial, run_sweep
from se2sim.sweep.episodes import RESULT_COLUMNS, WALL_COLUMNS, run_task
from se2sim.sweep.spec import Cell, SpecError, SweepSpec, load_spec, parse_spec
from se2sim.sweep.store import ResultStore, StoreError
from se2sim.sweep.tasks import RECORDINGS, Task, episode_seed, recording_name, tasks

__all__ = [
    "RECORDINGS", "RESULT_COLUMNS", "WALL_COLUMNS", "Cell", "ResultStore", "SpecError",
    "StoreError", "SweepError", "SweepResult", "SweepSpec", "SweepStopped", "Task",
    "episode_seed", "load_spec", "parse_spec", "recording_name", "run_serial", "run_sweep",
    "run_task", "tasks",
]
