"""What a recording draws for the viewer: the static scene, the layout, the moving parts.

``SceneDrawer`` is made from the world's config (static for the world's life) when the
recording opens. It logs the arena, fixed obstacles and landmarks once (static), and gives
the default blueprint. Each episode is drawn under its own path ``/world/episode/<i>``:
its robot (outline labelled with the episode's label, in the episode's colour), its trail,
its camera's field of view (in world coordinates, its rays cut at the arena's walls), the
landmarks
its camera sees and its movable obstacles. So on the timeline ``episode_step`` the
episodes of a scenario move side by side, each at its own step k. Per flush a block of
rows is drawn in columns. Nothing here is read back by ``se2sim.replay``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
import pyarrow as pa
import rerun as rr
import rerun.blueprint as rrb

from se2sim.lie import SE2
from se2sim.outlines import box_outline, fov_wedge, fov_wedges_in_box, obstacle_outline
from se2sim.record.plots import episode_name
from se2sim.record.rows import EPISODE_STEP_TIMELINE

if TYPE_CHECKING:
    from se2sim.record.rows import Block
    from se2sim.world import WorldConfig

__all__ = [
    "AXIS_LENGTH",
    "EPISODE_COLORS",
    "FOV_LENGTH",
    "FOV_RAYS",
    "LAYOUT_EPISODES",
    "LEGEND_CORNER",
    "SceneDrawer",
    "episode_color",
]

RED, GREEN, BLUE = (220, 40, 40), (40, 170, 60), (60, 110, 230)
GREY, LIGHT, WHITE, GOLD = (130, 130, 130), (170, 170, 170), (235, 235, 235), (240, 180, 20)
EPISODE_COLORS = ((240, 180, 20), (230, 70, 200), (40, 200, 220), (250, 120, 40),
                  (150, 110, 250), (120, 220, 60))  # trail and outline, cycling by episode
AXIS_LENGTH = 0.15  # [m] length of the drawn frame axes
FOV_LENGTH = 0.5  # [m] how far the drawn field of view reaches
FOV_RAYS = 12  # rays of the drawn field of view (each row stores them: fewer is smaller)
# the plots' legends top left: an episode's first steps, near where it starts, lie low
# there (the default, bottom left, covered them in body_vs_world)
LEGEND_CORNER = rrb.components.Corner2D.LeftTop
LAYOUT_EPISODES = 32  # episodes whose trails the layout shows whole (re-sent per episode)


def episode_color(episode: int) -> tuple[int, int, int]:
    """The map colour of an episode (trail, outline, label)."""
    return EPISODE_COLORS[episode % len(EPISODE_COLORS)]


class SceneDrawer:
    """Draws one world's scene into ``stream``."""

    def __init__(self, stream: rr.RecordingStream, config: WorldConfig) -> None:
        self.stream = stream
        self.config = config
        self.mount = config.camera.mount()
        self.landmarks = np.array(config.landmarks, dtype=np.float64).reshape(-1, 2)
        w, h = config.arena
        # the camera sees the arena inside the walls; without walls, nothing stops it
        self._fov_box = (0.5 * w, 0.5 * h) if config.walls else None
        self._fov_local = fov_wedge(self.mount.fov, FOV_LENGTH, n=FOV_RAYS)
        self._last_xy: dict[int, np.ndarray] = {}  # per episode, where its trail stopped
        self._episodes = 0  # episodes drawn so far
        self._episode_static = self._shared_episode_static()

    def blueprint(self, episodes: int = 1) -> rrb.Blueprint:
        """The default layout: the map (y up; each episode's trail up to the time cursor,
        for the first ``LAYOUT_EPISODES``) beside the pose, command, and contact and reward
        plots; on the ``episode_step`` timeline, playing once through."""
        w, h = self.config.arena
        t = self.config.wall_thickness if self.config.walls else 0.0
        margin = t + 0.1
        trail = rrb.VisibleTimeRanges(
            timeline=EPISODE_STEP_TIMELINE,
            start=rrb.TimeRangeBoundary.infinite(),
            end=rrb.TimeRangeBoundary.cursor_relative(),
        )
        trails = {f"world/episode/{e}/trajectory": trail
                  for e in range(min(episodes, LAYOUT_EPISODES))}
        return rrb.Blueprint(
            rrb.Horizontal(
                rrb.Spatial2DView(
                    name="map (y up)",
                    origin="/",
                    contents=["/world/**"],
                    overrides=trails,  # type: ignore[arg-type]
                    visual_bounds=rrb.VisualBounds2D(
                        x_range=[-0.5 * w - margin, 0.5 * w + margin],
                        y_range=[-0.5 * h - margin, 0.5 * h + margin],
                    ),
                ),
                rrb.Vertical(
                    rrb.TimeSeriesView(name="pose x, y [m], θ [rad] (unwrapped)",
                                       origin="/plots/pose", plot_legend=LEGEND_CORNER),
                    rrb.TimeSeriesView(name="command Δ x, y [m], θ [rad]",
                                       origin="/plots/command", plot_legend=LEGEND_CORNER),
                    rrb.TimeSeriesView(name="contact, reward", origin="/plots",
                                       contents=["/plots/contact/**", "/plots/reward/**"],
                                       plot_legend=LEGEND_CORNER),
                ),  # (other scalars, /plots/scalar/**: no panel, most recordings have none)
                column_shares=[3, 2],
            ),
            rrb.TimePanel(timeline=EPISODE_STEP_TIMELINE, play_state="playing",
                          loop_mode="off", state="collapsed"),  # (plays once, then rests)
            collapse_panels=True,
        )

    def log_static(self) -> None:
        """Everything that does not move: ``/world`` (scale y up), arena, fixed obstacles'
        outlines, landmarks."""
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
        if len(self.landmarks):
            log("world/landmarks", rr.Points2D(self.landmarks, radii=0.04, colors=GREY),
                static=True)

    def _shared_episode_static(self) -> list[tuple[str, Any]]:
        """``(path under /world/episode/<i>, archetype)`` of what every episode logs alike
        (made once: building a rerun archetype costs ~50–250 µs): the robot's axes, camera
        mount, the styles of the per-row field of view and seen landmarks, and the movable
        obstacles' outlines."""
        movable = (o for o in self.config.obstacles if o.movable)
        return [
            ("robot/axes", _axes(AXIS_LENGTH, radius=0.01)),
            ("robot/camera", _transform(self.mount.T_robot_camera)),
            ("robot/camera/axes", _axes(0.7 * AXIS_LENGTH, radius=0.007)),
            # the styles of what is sent per row, once (every row's data takes them)
            ("fov", rr.LineStrips2D.from_fields(colors=[BLUE], radii=[0.005])),
            ("seen", rr.Points2D.from_fields(colors=[GREEN], radii=[0.05])),
            *((f"obstacles/{i}/shape", rr.LineStrips2D([obstacle_outline(o, SE2.identity())],
                                                       colors=BLUE, radii=0.008))
              for i, o in enumerate(movable)),
        ]

    def _log_episode_static(self, e: int, label: str) -> None:
        """An episode's parts that do not move in its frames: the robot's outline (with
        the episode's label, in its colour), and those of ``_shared_episode_static``; and
        a new layout whose trails include it."""
        log, rc = self.stream.log, self.config.robot
        base = f"world/episode/{e}"
        log(f"{base}/robot/footprint",
            rr.LineStrips2D([box_outline(SE2.identity(), (rc.length, rc.width))],
                            colors=episode_color(e), radii=0.01,
                            labels=[episode_name(e, label)], show_labels=True), static=True)
        for path, archetype in self._episode_static:
            log(f"{base}/{path}", archetype, static=True)
        if 0 < e < LAYOUT_EPISODES:
            self.stream.send_blueprint(self.blueprint(e + 1))

    def draw(self, block: Block) -> None:
        """The moving parts of a block of rows, per episode, in columns on the block's
        timelines."""
        for e, rows in block.episodes():
            while self._episodes <= e:
                self._log_episode_static(self._episodes, block.labels[self._episodes])
                self._episodes += 1
            self._draw_episode(block, e, rows)

    def _draw_episode(self, block: Block, e: int, rows: np.ndarray) -> None:
        send = self.stream.send_columns
        base = f"world/episode/{e}"
        idx = block.index_of(rows)
        params, theta = block.params[rows], block.theta[rows]
        xy = params[:, 2:]
        send(f"{base}/robot", idx, _transform_columns(xy[:, 0], xy[:, 1], theta))
        # one trail segment per row from the row before; an episode's first is a point
        previous = np.concatenate([[self._last_xy.get(e, xy[0])], xy[:-1]])
        self._last_xy[e] = xy[-1]
        n = len(xy)  # (colours and radii as arrays: rerun converts lists value by value)
        send(f"{base}/trajectory", idx, rr.LineStrips2D.columns(
            strips=_strips(np.stack([previous, xy], axis=1)),
            colors=np.tile(np.asarray(episode_color(e), dtype=np.uint8), (n, 1)),
            radii=np.full(n, 0.01, dtype=np.float32)))
        poses = block.poses[rows]
        cameras = poses @ self.mount.T_robot_camera
        wedges = (fov_wedges_in_box(cameras, self.mount.fov, FOV_LENGTH, self._fov_box,
                                    n=FOV_RAYS)
                  if self._fov_box is not None else
                  _wedges_unclipped(cameras, self._fov_local))
        send(f"{base}/fov", idx, rr.LineStrips2D.columns(strips=_strips(wedges)))  # (style: static)
        if len(self.landmarks):
            visible = self.mount.visible(poses, self.landmarks)  # (n, M)
            seen = np.broadcast_to(self.landmarks, (*visible.shape, 2))[visible]
            send(f"{base}/seen", idx, rr.Points2D.columns(positions=seen).partition(
                visible.sum(axis=1)))  # (colour and size: static)
        obstacles = block.obstacles[rows]  # (n, k)
        for i in range(obstacles.shape[1] if obstacles.shape[1:] else 0):
            ob = obstacles[:, i]
            send(f"{base}/obstacles/{i}", idx, _transform_columns(ob.x, ob.y, ob.theta))

    def log_goal(self, T_world_goal: SE2, episode: int) -> None:
        """An episode's goal pose and its axes, from the stream's current time on."""
        base = f"world/episode/{episode}/goal"
        self.stream.log(base, _transform(T_world_goal))
        self.stream.log(f"{base}/axes", _axes(AXIS_LENGTH * 1.3, radius=0.012,
                                              colors=[episode_color(episode)] * 2),
                        static=True)


def _wedges_unclipped(T_world_camera: SE2, wedge: np.ndarray) -> np.ndarray:
    """``wedge`` (camera frame) seen from each camera pose: ``(n, m, 2)``."""
    c, s, x, y = np.moveaxis(T_world_camera.params[:, None, :], -1, 0)  # (n, 1) each
    px, py = wedge[:, 0], wedge[:, 1]
    return np.stack([c * px - s * py + x, s * px + c * py + y], axis=-1)


# rerun's arrow type of a batch of 2D line strips (list of fixed-size lists of 2 float32)
_STRIPS_TYPE = rr.components.LineStrip2DBatch([[[0.0, 0.0], [1.0, 0.0]]]).as_arrow_array().type


def _strips(points: np.ndarray) -> pa.Array:
    """Polylines ``(n, m, 2)`` [m] as rerun's line-strip array: what ``LineStrips2D`` makes
    of them (float32 points), without its Python loop over the strips."""
    n, m, _ = points.shape
    flat = pa.array(np.ascontiguousarray(points, dtype=np.float32).reshape(-1))
    values = pa.FixedSizeListArray.from_arrays(flat, type=_STRIPS_TYPE.value_type)
    offsets = pa.array(np.arange(0, n * m + 1, m, dtype=np.int32))
    return pa.ListArray.from_arrays(offsets, values, type=_STRIPS_TYPE)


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
