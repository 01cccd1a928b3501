"""Writes the se2sim 0.2.0 fixture recordings that ``tests/test_replay.py`` loads.

It must run under the code of commit 279c327 (the last commit of se2sim 0.2.0), not the
checkout it lives in::

    git worktree add /tmp/se2sim-v020 279c327
    PYTHONPATH=/tmp/se2sim-v020 python tests/data/make_fixtures_v020.py

and refuses to run otherwise (0.2.0 observers are called ``on_step(world, result)`` and its
``StepResult`` has no ``command``). For each recording ``se2sim-0.2.0-<name>.rrd`` it writes
``se2sim-0.2.0-<name>.npz``: what the 0.2.0 ``World`` itself returned, step by step (start
pose and ``StepResult.pose``, ``.time``, ``.contact``, ``.obstacle_poses``; the commands as
given), so that the tests compare a load with values no reader produced. One row per
recorded row: an episode's start row (NaN delta, empty frame and target, no contact), then
one per command.

- ``free``: two contact-free episodes in the default world (every frame, both targets).
- ``contacts``: the default world; episode 0 starts west of the movable box, takes two
  free camera-target steps, then pushes the box into the east wall and stays pressed
  against it; episode 1 drives from the origin north-east with mixed frames and targets
  until it meets the east wall.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

import se2sim
from se2sim import SE2
from se2sim.record import Recorder
from se2sim.world import World, WorldConfig
from se2sim.world.sim import StepResult

COMMIT = "279c327"
OUT = Path(__file__).resolve().parent


def plans() -> dict[str, list[tuple[SE2 | None, list[tuple[SE2, str, str]]]]]:
    """Per recording, the episodes: (start pose, commands (delta, frame, target))."""
    d = SE2.from_xytheta
    free_a = [(d(0.05, 0.01 * (k % 3 - 1), 0.08 * (-1) ** k),
               ("body", "world", "aligned")[k % 3], ("robot", "camera")[(k // 3) % 2])
              for k in range(14)]
    free_b = [(d(0.03, -0.02, 0.1), "aligned", "camera"), (d(0.04, 0.0, -0.05), "body", "robot"),
              (d(-0.02, 0.03, 0.01), "world", "robot"), (d(0.05, 0.01, 0.2), "body", "camera")]
    push = ([(d(0.0, 0.02, 0.05), "aligned", "camera"), (d(0.02, -0.02, -0.05), "body", "camera")]
            + [(d(0.1, 0.0, 0.0), "body", "robot")] * 10
            + [(d(0.08, 0.0, 0.02 * (-1) ** k), ("body", "aligned", "world")[k % 3],
                ("robot", "camera")[k % 2]) for k in range(20)])
    north = [(d(0.1, 0.01 * (k % 3 - 1), 0.03 * (-1) ** k), ("body", "aligned", "world")[k % 3],
              ("robot", "camera")[(k // 2) % 2]) for k in range(28)]
    return {
        "free": [(SE2.from_xytheta(-0.3, 0.2, 0.4), free_a), (None, free_b)],
        "contacts": [(SE2.from_xytheta(0.7, -1.2, 0.0), push),
                     (SE2.from_xytheta(0.0, 0.0, 1.5), north)],
    }


def run(name: str, episodes: list[tuple[SE2 | None, list[tuple[SE2, str, str]]]],
        flush_every: int) -> None:
    rrd, npz = OUT / f"se2sim-0.2.0-{name}.rrd", OUT / f"se2sim-0.2.0-{name}.npz"
    rows: dict[str, list] = {k: [] for k in (
        "episode", "pose", "time", "delta", "frame", "target", "contact", "obstacles")}

    def add(e: int, pose: SE2, time: float, obstacles: SE2, delta: SE2 | None, frame: str,
            target: str, contact: bool) -> None:
        for key, value in (("episode", e), ("pose", pose.params), ("time", time),
                           ("delta", delta.params if delta is not None else np.full(4, np.nan)),
                           ("frame", frame), ("target", target), ("contact", contact),
                           ("obstacles", obstacles.params)):
            rows[key].append(value)

    with Recorder(f"fixture {name}", path=rrd, flush_every=flush_every,
                  properties={"fixture": f"make_fixtures_v020.py at {COMMIT}"}) as rec:
        world = World(WorldConfig(), recorder=rec)
        for e, (start, cmds) in enumerate(episodes):
            world.reset(start)
            add(e, world.pose, world.time, world.obstacle_poses(), None, "", "", False)
            if e == 0:
                rec.log_goal(SE2.from_xytheta(1.5, 1.5, 0.5))
            for delta, frame, target in cmds:
                result = world.step(delta, frame, target)
                add(e, result.pose, result.time, result.obstacle_poses, delta, frame, target,
                    result.contact)
                if name == "free":  # a /plots/reward series, as the envs log (one file only:
                    # each flushed entity costs ~1.5 kB)
                    rec.log_scalar("reward", -float(np.hypot(result.pose.x, result.pose.y)))
        config_toml = world.config.to_toml()
    np.savez_compressed(npz, episode=np.asarray(rows["episode"], dtype=np.int64),
             pose=np.asarray(rows["pose"], dtype=np.float64),
             time=np.asarray(rows["time"], dtype=np.float64),
             delta=np.asarray(rows["delta"], dtype=np.float64),
             frame=np.asarray(rows["frame"], dtype=str),
             target=np.asarray(rows["target"], dtype=str),
             contact=np.asarray(rows["contact"], dtype=bool),
             obstacles=np.asarray(rows["obstacles"], dtype=np.float64),
             config_toml=np.asarray(config_toml), version=np.asarray(se2sim.__version__),
             commit=np.asarray(COMMIT))
    contacts = int(np.sum(rows["contact"]))
    print(f"wrote {rrd.name} ({rrd.stat().st_size / 1e3:.0f} kB, {len(rows['episode'])} rows, "
          f"{contacts} contact steps) and {npz.name}")


def main() -> int:
    old = (se2sim.__version__ == "0.2.0"
           and "command" not in {f.name for f in dataclasses.fields(StepResult)})
    print(f"se2sim {se2sim.__version__} from {se2sim.__file__}")
    if not old:
        print(f"not the code of {COMMIT}: run with PYTHONPATH=<a worktree of {COMMIT}>",
              file=sys.stderr)
        return 1
    # Few flushes keep the files small (a flush is one chunk per entity); the contact run
    # still has two, so that a load sorts rows from several chunks.
    flush_every = {"free": 1000, "contacts": 40}
    for name, episodes in plans().items():
        run(name, episodes, flush_every[name])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
