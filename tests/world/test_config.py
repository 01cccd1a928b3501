"""se2sim.world.config: validation with messages that name the key, and the TOML round trip."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from se2sim.world import CameraConfig, Obstacle, RobotConfig, WorldConfig


def custom_config() -> WorldConfig:
    """Every field off its default, including empty and nested values."""
    return WorldConfig(
        arena=(6.0, 3.5),
        walls=False,
        wall_thickness=0.2,
        obstacles=(
            Obstacle("circle", 0.5, -0.25, radius=0.3, movable=True, mass=2.5, friction=0.1,
                     ground_friction=0.05),
            Obstacle("box", -1.0, 1.0, -0.4, size=(0.5, 0.25)),
        ),
        robot=RobotConfig(length=0.4, width=0.25, mass=7.5, friction=0.3),
        camera=CameraConfig(x=0.15, y=-0.02, theta=0.1, fov=1.2, max_range=3.5),
        landmarks=((1.0, 2.0), (-0.5, 0.25)),
        dt=0.05,
        substeps=4,
        max_substep_motion=0.02,
        collision_slop=5e-4,
        max_delta_translation=0.3,
        max_delta_rotation=1.0,
        solver_iterations=30,
    )


# -- TOML round trip ------------------------------------------------------------------------
@pytest.mark.parametrize("cfg", [WorldConfig(), custom_config(),
                                 WorldConfig(obstacles=(), landmarks=())],
                         ids=["default", "custom", "empty"])
def test_toml_round_trip(cfg: WorldConfig, tmp_path: Path) -> None:
    text = cfg.to_toml()
    back = WorldConfig.from_toml(text)
    assert back == cfg
    assert back.to_toml() == text
    path = tmp_path / "world.toml"
    path.write_text(text, encoding="utf-8")
    assert WorldConfig.from_file(path) == cfg
    assert WorldConfig.from_file(str(path)) == cfg


def test_round_trip_keeps_floats_exact() -> None:
    cfg = WorldConfig(max_delta_rotation=math.pi / 3, dt=0.1 + 1e-17 + 2**-40,
                      landmarks=((0.1 + 0.2, 1 / 3),))
    back = WorldConfig.from_toml(cfg.to_toml())
    assert back.max_delta_rotation == math.pi / 3
    assert back.dt.hex() == cfg.dt.hex()
    assert back.landmarks == ((0.1 + 0.2, 1 / 3),)


def test_from_toml_partial_tables_take_defaults() -> None:
    cfg = WorldConfig.from_toml(
        """
        dt = 0.2
        arena = [3.0, 2.0]
        [robot]
        mass = 2.0
        [[obstacles]]
        shape = "circle"
        x = 1.0
        radius = 0.1
        """
    )
    assert cfg.dt == 0.2
    assert cfg.arena == (3.0, 2.0)
    assert cfg.robot == RobotConfig(mass=2.0)
    assert cfg.camera == CameraConfig()
    assert cfg.obstacles == (Obstacle("circle", 1.0, radius=0.1),)
    assert cfg.landmarks == WorldConfig().landmarks


def test_sequences_become_tuples() -> None:
    cfg = WorldConfig(arena=[3, 2], landmarks=[[1, 2]],  # type: ignore[arg-type]
                      obstacles=[Obstacle(size=[0.2, 0.1])])  # type: ignore[list-item]
    assert cfg.arena == (3.0, 2.0)
    assert cfg.landmarks == ((1.0, 2.0),)
    assert isinstance(cfg.obstacles, tuple)
    assert cfg.obstacles[0].size == (0.2, 0.1)
    hash(cfg)  # frozen and made of tuples


def test_replace() -> None:
    cfg = WorldConfig().replace(dt=0.05)
    assert cfg.dt == 0.05
    assert cfg.replace(dt=0.1) == WorldConfig()
    with pytest.raises(ValueError, match="dt must be positive"):
        WorldConfig().replace(dt=-1.0)


# -- unknown keys ---------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "where", "key"),
    [
        ("colour = 1", "config", "colour"),
        ("[robot]\ncolour = 1", "robot", "colour"),
        ("[camera]\nfocal = 1.0", "camera", "focal"),
        ('[[obstacles]]\nshape = "box"\n[[obstacles]]\nshpae = "box"', r"obstacles\[1\]",
         "shpae"),
        ("[[obstacles]]\nradius = 0.1\nmoveable = true", r"obstacles\[0\]", "moveable"),
    ],
)
def test_unknown_keys_are_named(text: str, where: str, key: str) -> None:
    with pytest.raises(ValueError, match=rf"^{where}: unknown key\(s\) \['{key}'\]; known keys"):
        WorldConfig.from_toml(text)


def test_unknown_keys_list_the_known_ones() -> None:
    with pytest.raises(ValueError, match=r"known keys: \['friction', 'length', 'mass', 'width'\]"):
        WorldConfig.from_toml("[robot]\nlenght = 0.3")


def test_a_table_must_be_a_table() -> None:
    with pytest.raises(ValueError, match="robot must be a table, got int"):
        WorldConfig.from_toml("robot = 5")
    with pytest.raises(ValueError, match=r"obstacles\[0\] must be a table, got int"):
        WorldConfig.from_toml("obstacles = [1]")


def test_invalid_toml() -> None:
    with pytest.raises(ValueError, match="config is not valid TOML"):
        WorldConfig.from_toml("arena = [")


# -- bad values ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("arena = [-4.0, 4.0]", r"arena must be two positive sizes \[m\], got \(-4.0, 4.0\)"),
        ("arena = [4.0, 4.0, 1.0]",
         r"config.arena must be two finite numbers, got \[4.0, 4.0, 1.0\]"),
        ("wall_thickness = 0.0", "wall_thickness must be positive"),
        ("dt = -0.1", r"dt must be positive \[s\], got -0.1"),
        ("dt = nan", "config.dt must be a finite number, got nan"),
        ("substeps = 0", "substeps must be an integer ≥ 1, got 0"),
        ("substeps = 2.5", "config.substeps must be an integer, got 2.5"),
        ("solver_iterations = 0", r"solver_iterations must be an integer in \[1, 10000\]"),
        ("solver_iterations = 3000000000", r"solver_iterations must be an integer in"),
        ("collision_slop = -1e-3", "collision_slop must be positive, got -0.001"),
        ("max_delta_translation = 0.0", "max_delta_translation must be positive"),
        ("max_delta_rotation = inf", "config.max_delta_rotation must be a finite number"),
        ("max_delta_rotation = 3.5", "max_delta_rotation must be ≤ π rad, got 3.5"),
        ("max_substep_motion = 0.1", r"max_substep_motion \(0.1 m\) must be below wall_thick"),
        ("landmarks = [[1.0, 2.0, 3.0]]", r"landmarks must be finite \(x, y\) pairs"),
        ("landmarks = [[1.0, inf]]", r"landmarks must be finite \(x, y\) pairs"),
        ("[robot]\nlength = -0.3", "robot length and width must be positive"),
        ("[robot]\nwidth = 0.0", "robot length and width must be positive"),
        ("[robot]\nmass = -5.0", r"robot mass must be positive \[kg\], got -5.0"),
        ("[robot]\nmass = 0", "robot mass must be positive"),
        ("[robot]\nfriction = -0.1", "robot friction must be ≥ 0"),
        ("[camera]\nfov = 0.0", r"fov must be in \(0, 2π\]"),
        ("[camera]\nmax_range = -1.0", "max_range must be a positive"),
        ("[camera]\nx = nan", "camera.x must be a finite number, got nan"),
        ('[[obstacles]]\nshape = "triangle"', "obstacle shape must be 'box' or 'circle', got "
                                              "'triangle'"),
        ("[[obstacles]]\nsize = [-0.3, 0.3]", r"obstacle size must be two positive widths"),
        ("[[obstacles]]\nsize = [0.3, 0.0]", r"obstacle size must be two positive widths"),
        ("[[obstacles]]\nsize = [0.3]", r"obstacle.size must be two finite numbers"),
        ("[[obstacles]]\nradius = -0.1", r"obstacle radius must be positive \[m\]"),
        ("[[obstacles]]\nmass = -1.0", r"obstacle mass must be positive \[kg\], got -1.0"),
        ("[[obstacles]]\nmass = 0.0", "obstacle mass must be positive"),
        ("[[obstacles]]\nfriction = -0.5", "obstacle friction must be ≥ 0"),
        ("[[obstacles]]\nground_friction = -0.5", "obstacle ground_friction must be ≥ 0"),
        ("[[obstacles]]\nx = nan", "obstacle.x must be a finite number, got nan"),
    ],
)
def test_bad_values_are_named(text: str, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        WorldConfig.from_toml(text)


def test_constructors_validate_too() -> None:
    with pytest.raises(ValueError, match="robot mass must be positive"):
        RobotConfig(mass=-1.0)
    with pytest.raises(ValueError, match="obstacle size must be two positive widths"):
        Obstacle(size=(-0.1, 0.2))
    with pytest.raises(ValueError, match="obstacles must be Obstacle values"):
        WorldConfig(obstacles=({"shape": "box"},))  # type: ignore[arg-type]


def test_robot_radius_is_the_half_diagonal() -> None:
    assert RobotConfig(length=0.3, width=0.4).radius == pytest.approx(0.25, abs=1e-15)


# -- wrong types --------------------------------------------------------------------------
@pytest.mark.parametrize("text", ["arena = 4", "obstacles = 5", "landmarks = [1, 2]",
                                  "[[obstacles]]\nsize = 0.3"])
def test_scalar_for_a_list_is_a_value_error(text: str) -> None:
    with pytest.raises(ValueError):
        WorldConfig.from_toml(text)


@pytest.mark.parametrize("text", ['walls = "yes"', "substeps = true", "[robot]\nmass = true",
                                  '[[obstacles]]\nmovable = "no"'])
def test_wrong_types_are_rejected(text: str) -> None:
    with pytest.raises(ValueError):
        WorldConfig.from_toml(text)


@pytest.mark.parametrize(("text", "message"), [
    ("collision_slop = 0.2", r"collision_slop \(0.2 m\) must be below wall_thickness"),
    ("max_substep_motion = 1e-9", r"max_substep_motion must be ≥ 1e-4 m"),
])
def test_resolution_bounds(text: str, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        WorldConfig.from_toml(text)
