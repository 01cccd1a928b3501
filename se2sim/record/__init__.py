"""Recording se2sim runs to rerun ``.rrd`` files (the only package that writes with rerun).

A ``Recorder`` watches a ``World`` (``World(config, recorder=rec)``) and buffers every step;
it sends the buffer to the file in columns (``send_columns``) every ``flush_every`` steps
or ``flush_seconds`` of wall-clock time, whichever comes first, and on close, so that
recording costs less than simulating. A run that raises still closes the file through the
context manager; a killed process leaves what was flushed.

    recorder.py   Recorder: the file (created and locked at construction), its properties,
                  the life cycle (open, flush, close)
    rows.py       RowWriter: buffered rows, the flush policy, /exact/step
    plots.py      PlotWriter: the time series, one per episode
    scene.py      SceneDrawer: the static scene, the blueprint, the moving parts per flush

Entity paths (everything drawn lives under ``/world``, which carries a static
``scale = (1, -1, 1)`` so that the 2D view, which draws +y down, shows y up; ``<i>`` is the
episode, from 0)::

    /world/arena                         static  wall outlines
    /world/obstacles/static              static  fixed obstacle outlines
    /world/landmarks                     static  positions (grey)
    /world/episode/<i>/robot             per row Transform3D = T_world_robot
    /world/episode/<i>/robot/footprint   static  outline in the episode's colour, labelled
                                                 with the episode's label
    /world/episode/<i>/robot/axes        static  x (red) and y (green) axes
    /world/episode/<i>/robot/camera      static  Transform3D = T_robot_camera; /axes
    /world/episode/<i>/fov               per row the field of view, world coordinates,
                                                 cut at the arena's walls
    /world/episode/<i>/seen              per row the landmarks the camera sees (green)
    /world/episode/<i>/trajectory        per row one segment (previous → current); the
                                                 layout shows all up to the time cursor
    /world/episode/<i>/obstacles/<j>     per row Transform3D of movable obstacle j; /shape
    /world/episode/<i>/goal              Transform3D and axes of the goal (log_goal)
    /plots/pose/<i>                      per row Scalars (x, y, θ) [m, m, rad], θ unwrapped
    /plots/command/<i>                   per command: the commanded delta (x, y, θ)
    /plots/contact/<i>                   per command 1 when the robot touched something
    /plots/reward/<i>                    log_reward (envs)
    /plots/scalar/<name>/<i>             log_scalar
    /exact/step                          per row the exact float64 values (se2sim.schema)

Timelines: ``step`` (sequence, counts rows over the whole recording, episodes included),
``sim_time`` (duration; simulated seconds summed over episodes) and, for what is drawn,
``episode_step`` (the step within the episode: the layout's timeline, so that episodes
play side by side). The float64 values under ``/exact`` read back bit for bit
(``se2sim.replay``); their format, and the recording properties', is ``se2sim.schema``'s.
"""

from se2sim.record.recorder import APPLICATION_ID, PathInUseError, Recorder, default_path

__all__ = ["APPLICATION_ID", "PathInUseError", "Recorder", "default_path"]
