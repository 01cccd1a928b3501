"""What a recording draws for the viewer: the static scene, the layout, the moving parts.

``SceneDrawer`` is made from the world's config (static for the world's life) when the
recording opens. It logs the arena, obstacles, landmarks, robot outline and camera once
(static), gives the default blueprint, and per flush draws a block of rows in columns: the
robot's transform, one trail segment per row, which landmarks the camera sees, the movable
obstacles' transforms. Nothing here is read back by ``se2sim.replay``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from se2sim import schema
from se2sim.lie import SE2
from se2sim.outlines import box_outline, fov_wedge, obstacle_outline

if TYPE_CHECKING:
    from se2sim.record.rows import Block
    from se2sim.world import WorldConfig

RED, GREEN, BLUE = (220, 40, 40), (40, 170, 60), (60, 110, 230)
GREY, LIGHT, WHITE, GOLD = (130, 130, 130), (170, 170, 170), (235, 235, 235), (240, 180, 20)
AXIS_LENGTH = 0.15  # [m] length of the drawn frame axes


class SceneDrawer:
    """Draws one world's scene into ``stream``."""

    def __init__(self, stream: rr.RecordingStream, config: WorldConfig) -> None:
        self.stream = stream
        self.config = config
        self.mount = config.camera.mount()
        self.landmarks = np.array(config.landmarks, dtype=np.float64).reshape(-1, 2)
        self._last_xy: tuple[float, float] | None = None  # where the trail stopped
        self._last_episode = -1

    def blueprint(self) -> rrb.Blueprint:
        """The default layout: the map (y up, the trail up to the time cursor) beside the
        pose, command and contact plots."""
        w, h = self.config.arena
        t = self.config.wall_thickness if self.config.walls else 0.0
        trail = rrb.VisibleTimeRanges(
            timeline=schema.STEP_TIMELINE,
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
            rrb.TimePanel(timeline=schema.STEP_TIMELINE, play_state="playing", state="collapsed"),
            collapse_panels=True,
        )

    def log_static(self) -> None:
        """Everything that does not move: ``/world`` (scale y up), arena, obstacles' outlines,
        landmarks, the robot's footprint and axes, the camera mount and field of view."""
        log = self.stream.log
        cfg = self.config
        log("world", rr.Transform3D(scale=[1.0, -1.0, 1.0]), static=True)
        if cfg.walls:
            w, h = cfg.arena
            t = cfg.wall_thickness
            inner = box_outline(SE2.identity(), (w, h))
            outer = box_outline(SE2.identity(), (w + 2 * t, h + 2 * t))
            log("world/arena", rr.LineStrips2D([inner, outer], colors=LIGHT, radii=0.01),
                static=True)
        fixed = [obstacle_outline(o) for o in cfg.obstacles if not o.movable]
        if fixed:
            log("world/obstacles/static", rr.LineStrips2D(fixed, colors=LIGHT, radii=0.008),
                static=True)
        for i, o in enumerate(o for o in cfg.obstacles if o.movable):
            log(f"world/obstacles/movable/{i}/shape",
                rr.LineStrips2D([obstacle_outline(o, SE2.identity())], colors=BLUE,
                                radii=0.008), static=True)
        if len(self.landmarks):
            log("world/landmarks", rr.Points2D(self.landmarks, radii=0.04, colors=GREY),
                static=True)
        rc = cfg.robot
        log("world/robot/footprint",
            rr.LineStrips2D([box_outline(SE2.identity(), (rc.length, rc.width))], colors=WHITE,
                            radii=0.01), static=True)
        log("world/robot/axes", _axes(AXIS_LENGTH, radius=0.01), static=True)
        log("world/robot/camera", _transform(self.mount.T_robot_camera), static=True)
        log("world/robot/camera/axes", _axes(0.7 * AXIS_LENGTH, radius=0.007), static=True)
        log("world/robot/camera/fov", rr.LineStrips2D([fov_wedge(self.mount.fov, 0.5)],
                                                      colors=BLUE, radii=0.005), static=True)

    def draw(self, block: Block) -> None:
        """The moving parts of a block of rows, in columns on the block's timelines."""
        send = self.stream.send_columns
        idx = block.index
        x, y = block.params[:, 2], block.params[:, 3]
        send("world/robot", idx, _transform_columns(x, y, block.theta))
        xy = block.params[:, 2:]
        previous = np.concatenate([[self._last_xy if self._last_xy is not None else xy[0]],
                                   xy[:-1]])
        starts = block.episode != np.concatenate([[self._last_episode], block.episode[:-1]])
        previous[starts] = xy[starts]  # an episode's first segment is a point
        self._last_xy, self._last_episode = tuple(xy[-1]), int(block.episode[-1])
        send("world/trajectory", idx, rr.LineStrips2D.columns(
            strips=np.stack([previous, xy], axis=1), colors=[GOLD] * len(xy),
            radii=[0.01] * len(xy)))
        if len(self.landmarks):
            visible = self.mount.visible(block.poses, self.landmarks)  # (n, M)
            colors = np.where(visible.reshape(-1, 1), np.array(GREEN), np.array(GREY))
            send("world/landmarks", idx, rr.Points2D.columns(
                colors=colors.astype(np.uint8)).partition([visible.shape[1]] * len(visible)))
        obstacles = block.obstacles  # (n, k)
        for i in range(obstacles.shape[1] if obstacles.shape[1:] else 0):
            ob = obstacles[:, i]
            send(f"world/obstacles/movable/{i}", idx, _transform_columns(ob.x, ob.y, ob.theta))

    def log_goal(self, T_world_goal: SE2) -> None:
        """The goal pose and its axes, from the stream's current time on."""
        self.stream.log("world/goal", _transform(T_world_goal))
        self.stream.log("world/goal/axes", _axes(AXIS_LENGTH * 1.3, radius=0.012,
                                                  colors=[GOLD, GOLD]), static=True)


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
