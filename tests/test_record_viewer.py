"""What the viewer is given: each episode under its own path with its label, series that
restart per episode, θ unwrapped, one colour per quantity, rewards, a clipped field of view.

Everything is read back from the ``.rrd`` with rerun's own reader (``rr.chunk.RrdReader``)
and compared with what the world itself reported while recording.
"""

from __future__ import annotations

import math
from collections import defaultdict

import numpy as np
import pytest
import rerun as rr

from se2sim import SE2, replay
from se2sim.record import Recorder
from se2sim.record.plots import QUANTITY_COLORS, series_color
from se2sim.world import World, WorldConfig

LABELS = ("T·Δ, robot frame", "Δ·T, reference frame")


def entity_rows(path) -> dict[str, list]:
    """Record batches by entity path."""
    out: dict[str, list] = defaultdict(list)
    for chunk in rr.chunk.RrdReader(path).stream():
        out[chunk.entity_path].append(chunk.to_record_batch())
    return out


def column(batches, name: str) -> list:
    """The values of a column over the batches that have it (a series' static style and
    its values are separate chunks)."""
    return [v for b in batches if name in b.schema.names for v in b.column(name).to_pylist()]


@pytest.fixture(scope="module")
def two_episodes(tmp_path_factory):
    """The body-vs-world lesson: the same 12 turns-and-moves as T·Δ, then as Δ·T (which
    swings the robot about the world origin), from one start; rewards logged per step."""
    path = tmp_path_factory.mktemp("viewer") / "two.rrd"
    delta = SE2.from_xytheta(0.1, 0.0, 0.35)
    truth = []
    with Recorder("viewer", path=path, flush_every=5) as rec:
        world = World(WorldConfig(), recorder=rec)
        for label, frame in zip(LABELS, ("body", "world"), strict=True):
            world.reset(SE2.from_xytheta(0.5, 0.0, 0.0), label=label)
            poses = [world.pose]
            for k in range(12):
                poses.append(world.step(delta, frame, "robot").pose)
                rec.log_reward(-0.5 * k)
            truth.append(SE2.stack(poses))
    return path, truth


def test_labels_survive_load(two_episodes):
    path, _ = two_episodes
    assert replay.load(path).labels == LABELS


def test_each_episode_s_trail_is_under_its_own_path(two_episodes):
    path, truth = two_episodes
    rows = entity_rows(path)
    for e, poses in enumerate(truth):
        batches = rows[f"/world/episode/{e}/trajectory"]
        assert batches, sorted(rows)
        strips = column(batches, "LineStrips2D:strips")
        ends = np.array([strip[0][-1] for strip in strips])  # each segment's end point
        assert len(ends) == len(poses)
        np.testing.assert_allclose(ends, poses.translation, atol=1e-6)  # float32 drawing
        steps = column(batches, "episode_step")
        assert steps == list(range(len(poses)))  # the timeline restarts per episode
    assert not truth[0].allclose(truth[1]), "the two episodes part ways"


def test_each_episode_s_robot_is_labelled_in_its_own_colour(two_episodes):
    path, _ = two_episodes
    rows = entity_rows(path)
    colours = []
    for e, label in enumerate(LABELS):
        footprint = rows[f"/world/episode/{e}/robot/footprint"]
        assert column(footprint, "LineStrips2D:labels") == [[label]]
        colours.append(column(footprint, "LineStrips2D:colors")[0][0])
    assert colours[0] != colours[1]


def test_theta_is_plotted_unwrapped_per_episode(two_episodes):
    """12 turns of 0.35 rad pass π: the plotted θ goes on (k · 0.35) instead of jumping."""
    path, truth = two_episodes
    rows = entity_rows(path)
    for e in range(2):
        theta = np.array([v[2] for v in column(rows[f"/plots/pose/{e}"],
                                               "Scalars:scalars")])  # (x, y, θ)
        assert theta.max() > math.pi
        np.testing.assert_allclose(theta, 0.35 * np.arange(13), atol=1e-9)
        np.testing.assert_allclose(np.angle(np.exp(1j * theta)), truth[e].theta, atol=1e-9)


def test_one_colour_per_quantity_in_every_panel(two_episodes):
    path, _ = two_episodes
    rows = entity_rows(path)
    for e in range(2):
        for panel in ("pose", "command"):  # one entity, its series x, y, θ in order
            (style,) = column(rows[f"/plots/{panel}/{e}"], "SeriesLines:colors")
            assert style == [rr_color(series_color(q, e)) for q in ("x", "y", "theta")]
    for q in ("x", "y", "theta"):
        assert series_color(q, 0) == list(QUANTITY_COLORS[q])
    assert len({tuple(QUANTITY_COLORS[q]) for q in ("x", "y", "theta")}) == 3


def rr_color(rgb) -> int:
    """rerun's packed RGBA u32 of an opaque colour."""
    r, g, b = rgb
    return (r << 24) | (g << 16) | (b << 8) | 0xFF


def test_rewards_are_a_series_per_episode_in_the_contact_reward_panel(two_episodes):
    path, _ = two_episodes
    rows = entity_rows(path)
    for e in range(2):
        batches = rows[f"/plots/reward/{e}"]
        values = [v[0] for v in column(batches, "Scalars:scalars") if v is not None]
        assert values == [-0.5 * k for k in range(12)]
        assert column(batches, "episode_step")[-12:] == list(range(1, 13))
    (blueprint,) = rr.chunk.RrdReader(path).blueprints()[-1:]
    texts = " ".join(chunk.format() for chunk in
                     rr.chunk.RrdReader(path).stream(store=blueprint))
    assert "contact, reward" in texts and "/plots/reward/**" in texts


def test_the_field_of_view_stops_at_the_walls(tmp_path):
    """Facing the east wall from 0.3 m, the 0.5 m wedge would reach past it."""
    config = WorldConfig()
    half = 0.5 * config.arena[0]
    with Recorder(path=tmp_path / "fov.rrd") as rec:
        world = World(config, recorder=rec, start=SE2.from_xytheta(half - 0.3, 0.0, 0.0))
        world.step(SE2.trans_x(0.05))
    strips = column(entity_rows(tmp_path / "fov.rrd")["/world/episode/0/fov"],
                    "LineStrips2D:strips")
    points = np.array([p for strip in strips for p in strip[0]])
    assert points[:, 0].max() == pytest.approx(half, abs=1e-6)  # reaches the wall, no further
    camera = world.pose @ config.camera.mount().T_robot_camera
    assert camera.x + 0.5 * math.cos(0.5 * config.camera.mount().fov) > half


def test_log_reward_refuses_what_is_not_a_number(tmp_path):
    with Recorder(path=tmp_path / "r.rrd") as rec:
        World(WorldConfig(), recorder=rec).step(SE2.trans_x(0.05))
        for bad in ("1.0", True, None, [1.0]):
            with pytest.raises(TypeError, match="value must be a real number"):
                rec.log_reward(bad)  # type: ignore[arg-type]


@pytest.mark.parametrize("seed", range(20))
def test_strips_are_what_rerun_makes_of_them(seed):
    """The field of view and trail go to rerun as a prebuilt arrow array (``_strips``):
    equal to rerun's own conversion of the same polylines, for any count, length and
    magnitude (float32 rounding included)."""
    from se2sim.record.scene import _strips

    rng = np.random.default_rng(seed)
    shape = (int(rng.integers(0, 300)), int(rng.integers(1, 20)), 2)
    points = rng.normal(size=shape) * 10.0 ** rng.integers(-30, 30, size=shape)  # (float32)
    expected = rr.components.LineStrip2DBatch(points).as_arrow_array()
    assert _strips(points).equals(expected)
