"""The world under what users (and RL agents) really send: random legal commands by the
thousand, commands whose path is too long, rotations a hair off unit, failing callbacks and
Ctrl-C.

Oracles: the arena's geometry (the robot origin stays inside the walls' inner faces; the
robot overlaps nothing fixed by more than 2 × ``collision_slop``, measured by pymunk's own
shape query against every fixed shape); closed-form arc lengths for the travel bound; the
loader's own validation for recordings.
"""

from __future__ import annotations

import math
import signal
from typing import Any

import numpy as np
import pymunk
import pytest

from se2sim import SE2
from se2sim import replay as replay_mod
from se2sim.record import Recorder
from se2sim.world import Obstacle, RobotConfig, World, WorldConfig
from se2sim.world.drive import first_chord, path_travel
from se2sim.world.scene import MOVABLE_TYPE

FRAMES = ("body", "world", "aligned")
TARGETS = ("robot", "camera")
N_FUZZ = 10_000


def fixed_overlap(world: World) -> float:
    """The deepest overlap [m] of the robot with a wall or fixed obstacle now (0 if none)."""
    space = world.space
    robot_shape = world._scene.robot_shape
    deepest = 0.0
    for info in space.shape_query(robot_shape):
        if info.shape.body.body_type != info.shape.body.STATIC:
            continue
        for points in (robot_shape.shapes_collide(info.shape),
                       info.shape.shapes_collide(robot_shape)):
            deepest = max(deepest, *(-p.distance for p in points.points))
    return deepest


def limit_command(rng: np.random.Generator, cfg: WorldConfig) -> SE2:
    """A legal delta, a third of them exactly at a limit (translation, rotation or both)."""
    kind = rng.integers(4)
    r = cfg.max_delta_translation * (1.0 if kind in (1, 3) else math.sqrt(rng.uniform()))
    a = rng.uniform(-math.pi, math.pi)
    turn = cfg.max_delta_rotation * (rng.choice([-1.0, 1.0]) if kind in (2, 3)
                                     else rng.uniform(-1.0, 1.0))
    return SE2.from_xytheta(r * math.cos(a), r * math.sin(a), turn)


def test_random_legal_commands_never_escape_nor_sink_into_walls() -> None:
    """Acceptance 1: 10⁴ seeded random legal commands, every frame and target, many at the
    limits, in the default arena with its movable obstacles."""
    cfg = WorldConfig()
    world = World(cfg)
    rng = np.random.default_rng(2026)
    half_w, half_h = 0.5 * cfg.arena[0], 0.5 * cfg.arena[1]
    worst, contacts, refused = 0.0, 0, 0
    for k in range(N_FUZZ):
        delta = limit_command(rng, cfg)
        frame, target = FRAMES[rng.integers(3)], TARGETS[rng.integers(2)]
        try:
            res = world.step(delta, frame, target)
        except ValueError as err:  # only the path-travel bound may refuse a legal delta
            assert "max_step_travel" in str(err)
            refused += 1
            continue
        T = res.pose
        assert abs(T.x) < half_w and abs(T.y) < half_h, f"escaped at step {k}: {T}"
        assert np.isfinite(res.obstacle_poses.params).all()
        overlap = fixed_overlap(world)
        assert overlap <= 2 * cfg.collision_slop, (
            f"step {k} ({frame}, {target}, {delta}) ends {overlap * 1e3:.2f} mm inside")
        worst = max(worst, overlap)
        contacts += res.contact
    for ob in world.obstacle_poses():  # the pushed obstacles stay inside too
        assert abs(ob.x) < half_w and abs(ob.y) < half_h
    assert contacts > N_FUZZ // 10  # the stream really pressed against things
    assert refused < N_FUZZ // 20


def test_the_issue_reproducer_stays_inside() -> None:
    """A contact step used to leave 18-58 m/s behind; the next step threw the robot
    through the north wall (to y = 2.276)."""
    world = World(WorldConfig(obstacles=()), start=SE2.from_xytheta(-1.32, 1.6, 2.01))
    world.step(SE2.from_xytheta(0.36, 0, -1.12), frame="world")
    res = world.step(SE2.rot(0.3))
    assert abs(res.pose.x) < 2.0 and abs(res.pose.y) < 2.0
    assert fixed_overlap(world) <= 2 * world.config.collision_slop
    # it turned in place against the wall: the position moved by no more than the push-out
    assert math.hypot(res.pose.x - 1.2239, res.pose.y - 1.8213) < 0.05


def test_turning_pressed_against_a_wall() -> None:
    """Full-speed turns while pushed into a wall end outside it, every time."""
    cfg = WorldConfig(obstacles=())
    world = World(cfg, start=SE2.from_xytheta(0.0, 1.8, 0.0))
    for k in range(60):
        turn = cfg.max_delta_rotation * (1 if k % 3 else -1)
        res = world.step(SE2.from_xytheta(0.0, 0.2, turn), "aligned")  # +y: into the wall
        assert fixed_overlap(world) <= 2 * cfg.collision_slop
        assert res.pose.y < 2.0


# -- the travel bound ------------------------------------------------------------------------
@pytest.mark.parametrize("turn", [1e-300, 1e-9, 0.3, 1.5, math.pi])
def test_path_travel_is_the_arc_length(turn: float) -> None:
    """Closed form: a screw turning by ω that moves the origin by D (a chord of a circle of
    radius ρ = |D| / (2 sin(ω/2))) moves a point at radius ρ + r by ω (ρ + r)."""
    D = complex(0.3, -0.4)
    rho = abs(D) / (2 * math.sin(turn / 2))
    assert path_travel(D, turn, 0.2) == pytest.approx(turn * (rho + 0.2), rel=1e-12)
    assert path_travel(D, -turn, 0.2) == path_travel(D, turn, 0.2)
    assert path_travel(D, 0.0, 0.2) == abs(D)


@pytest.mark.parametrize("turn", [0.0, 1e-12, 0.7, -2.0, math.pi])
@pytest.mark.parametrize("n", [1, 7, 400])
def test_the_chords_sum_to_the_displacement_on_the_arc(turn: float, n: int) -> None:
    D = complex(-0.25, 0.6)
    chord, z = first_chord(D, turn, n)
    chords = chord * z ** np.arange(n)
    assert abs(chords.sum() - D) < 1e-14 * max(n, 1)
    assert np.allclose(np.abs(chords), abs(chords[0]))  # equal chords: uniform speed
    if turn:
        # all path points lie on one circle about c = p0 + D / (1 − e^{iω})
        points = np.concatenate([[0], np.cumsum(chords)])
        centre = D / (1 - complex(math.cos(turn), math.sin(turn)))
        radii = np.abs(points - centre)
        assert np.allclose(radii, radii[0], rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("turn", [0.0, 1e-9, 1e-4, 0.3, -1.5, math.pi])
def test_the_drive_tracks_arcs_flat_and_tight(turn: float) -> None:
    """On an arc the control body turns about its centre; one too flat for float64 (1e-9
    rad over 0.4 m: centre 4e8 m away) runs chords instead. Both land where the group math
    says, up to rounding, before the snap."""
    world = World(WorldConfig(walls=False, obstacles=(), skip_free_steps=False,
                              max_delta_rotation=math.pi),
                  start=SE2.from_xytheta(0.3, -0.2, 0.4))
    for frame in FRAMES:
        res = world.step(SE2.from_xytheta(0.4, -0.1, turn), frame)
        assert not res.contact and res.snap_error <= 1e-12


def test_a_long_world_frame_arc_is_refused_and_changes_nothing() -> None:
    """A π/2 world-frame turn at (10⁴, 10⁴) is an arc of ~22 km: refused at once (it once
    took 2.2 M substeps and 43 s)."""
    world = World(WorldConfig(walls=False, obstacles=()),
                  start=SE2.from_xytheta(1e4, 1e4, 0.0))
    before = world.pose
    with pytest.raises(ValueError, match=r"max_step_travel 5 m") as err:
        world.step(SE2.rot(math.pi / 2), "world")
    assert "along the arc" in str(err.value) and "'world'" in str(err.value)
    assert world.pose is before and world.step_count == 0
    # the same turn in the body frame is short: accepted, exact
    assert world.step(SE2.rot(math.pi / 2), "body").pose.allclose(before @ SE2.rot(math.pi / 2))


def test_travel_at_the_limit_is_accepted_and_just_beyond_refused() -> None:
    cfg = WorldConfig(walls=False, obstacles=(), max_step_travel=2.0)
    r = cfg.robot.radius
    turn = 1.0
    # a world-frame turn about the origin from distance d: travel = turn · (d + r)
    d_ok = 2.0 / turn - r
    world = World(cfg, start=SE2.from_xytheta(d_ok * (1 - 1e-9), 0.0, 0.0))
    res = world.step(SE2.rot(turn), "world")
    assert res.substeps <= math.ceil(2.0 / cfg.max_substep_motion) + 2
    world.reset(SE2.from_xytheta(d_ok * (1 + 1e-6), 0.0, 0.0))
    with pytest.raises(ValueError, match="max_step_travel"):
        world.step(SE2.rot(turn), "world")


def test_substeps_are_bounded_by_the_config() -> None:
    """No legal command makes a step take more than max_step_travel / max_substep_motion
    path substeps."""
    cfg = WorldConfig(obstacles=(), skip_free_steps=False)
    bound = math.ceil(cfg.max_step_travel / cfg.max_substep_motion) + 2
    world = World(cfg, start=SE2.from_xytheta(1.7, 1.7, 0.0))
    rng = np.random.default_rng(3)
    for _ in range(200):
        try:
            res = world.step(limit_command(rng, cfg), FRAMES[rng.integers(3)])
        except ValueError:
            continue
        assert res.substeps <= bound


# -- staying on the group ------------------------------------------------------------------
def off_unit(rng: np.random.Generator, cfg: WorldConfig, err: float) -> SE2:
    """A legal delta whose rotation is ``1 + err`` long (accepted: within 1e-9 of unit)."""
    d = limit_command(rng, cfg).params * 0.5
    d[:2] *= (1 + err) / math.hypot(d[0], d[1])
    return SE2(d)


def test_slightly_non_unit_commands_keep_the_pose_on_the_group() -> None:
    cfg = WorldConfig(walls=False, obstacles=(), max_step_travel=100.0)
    world = World(cfg)
    rng = np.random.default_rng(8)
    for _ in range(2000):
        res = world.step(off_unit(rng, cfg, 9e-10), FRAMES[rng.integers(3)])
        assert abs(abs(complex(*res.pose.params[:2])) - 1.0) <= 1e-12


def test_a_recording_of_1e5_slightly_non_unit_commands_loads(tmp_path: Any) -> None:
    """Acceptance 3: 10⁵ commands 9e-10 off unit; without the projection the pose's error
    compounds past the loader's 1e-9 within a few steps."""
    cfg = WorldConfig(obstacles=())
    rng = np.random.default_rng(9)
    path = tmp_path / "drift.rrd"
    n = 100_000
    deltas = [off_unit(rng, cfg, rng.choice([-9e-10, 9e-10])) for _ in range(512)]
    back = [d.inverse() for d in deltas]  # stay near the origin: the steps are free
    with Recorder("drift", path=path) as rec:
        world = World(cfg, recorder=rec)
        for k in range(n // 2):
            world.step(deltas[k % 512], "body")
            world.step(back[k % 512], "body")
    recording = replay_mod.load(path)
    assert recording.steps == n
    norms = np.hypot(*recording.trajectory.poses.params[:, :2].T)
    assert np.abs(norms - 1.0).max() <= 1e-12


# -- callbacks and interruptions ---------------------------------------------------------------
class Boom(Exception):
    pass


class _FailingLib:
    """Chipmunk's ``lib`` with one function that raises (inside a callback from C)."""

    def __init__(self, real: Any, name: str) -> None:
        self._real, self._name = real, name

    def __getattr__(self, name: str) -> Any:
        if name == self._name:
            def fail(*_: Any) -> Any:
                raise Boom(f"raised inside Space.step, in {name}")
            return fail
        return getattr(self._real, name)


@pytest.mark.parametrize("where", ["cpArbiterGetNormal", "cpArbiterTotalImpulse"])
def test_an_error_inside_a_chipmunk_callback_surfaces(monkeypatch: pytest.MonkeyPatch,
                                                       where: str) -> None:
    """cffi prints and swallows what a callback from C raises (the contact's ``begin``, the
    held contacts' visitor); the world re-raises it after the substep, refuses to go on
    from a half-done step, and a reset makes it usable again."""
    from se2sim.world import sim

    world = World(WorldConfig(obstacles=()), start=SE2.from_xytheta(1.7, 0.0, 0.0))
    monkeypatch.setattr(sim, "lib", _FailingLib(sim.lib, where))
    with pytest.raises(Boom, match=rf"raised inside Space\.step, in {where}"):
        world.step(SE2.trans_x(0.3))  # into the east wall: the contact's begin runs
    assert world.step_count == 0
    monkeypatch.undo()
    with pytest.raises(RuntimeError, match=r"abandoned \(Boom during step 1\)"):
        world.step(SE2.trans_x(0.01))
    world.reset(SE2.identity())
    assert world.step(SE2.trans_x(0.1)).pose.x == 0.1


@pytest.mark.parametrize("where", ["obstacle_poses", "robot_state", "place_robot"])
def test_an_interrupt_after_the_physics_leaves_the_world_clearly_broken(
        monkeypatch: pytest.MonkeyPatch, where: str) -> None:
    """Ctrl-C can land in the bookkeeping after ``Space.step`` too: the world must not go
    on from a half-written state."""
    world = World(WorldConfig(skip_free_steps=False))
    scene_type = type(world._scene)

    def interrupted(*args: Any, **kwargs: Any) -> Any:
        raise KeyboardInterrupt

    monkeypatch.setattr(scene_type, where, interrupted)
    with pytest.raises(KeyboardInterrupt):
        world.step(SE2.trans_x(0.1))
    monkeypatch.undo()
    with pytest.raises(RuntimeError, match=r"abandoned \(KeyboardInterrupt during step 1\)"):
        world.step(SE2.trans_x(0.1))
    world.reset()
    assert world.step(SE2.trans_x(0.1)).pose.x == 0.1


def test_ctrl_c_interrupts_a_long_step_and_reset_recovers() -> None:
    """SIGALRM raising KeyboardInterrupt, as Ctrl-C does, in the middle of a step of
    ~10⁵ substeps: the step stops (within Python's next bytecode), the world says so."""
    cfg = WorldConfig(walls=False, obstacles=(), max_step_travel=10.0,
                      max_substep_motion=1e-4, skip_free_steps=False)
    world = World(cfg)

    def interrupt(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGALRM, interrupt)
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.02)
        with pytest.raises(KeyboardInterrupt):
            for _ in range(200):  # each ~5000 substeps (0.5 m + a π/2 turn at 0.1 mm)
                world.step(SE2.from_xytheta(0.5, 0.0, math.pi / 2))
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    with pytest.raises(RuntimeError, match="KeyboardInterrupt during step"):
        world.step(SE2.trans_x(0.1))
    start = SE2.from_xytheta(0.2, 0.3, 0.1)
    world.reset(start)
    pose = world.step(SE2.trans_x(0.1)).pose
    assert np.array_equal(pose.params, (start @ SE2.trans_x(0.1)).params)


# -- round two of the red team ------------------------------------------------------------------
@pytest.mark.parametrize("turn", [5e-324, 1e-323, 1e-300, 1e-12])
def test_a_subnormal_turn_still_drives_into_the_wall(turn: float) -> None:
    """sin(a / n) / sin(a) underflowed to 0 (or divided by 0): the drive stood still, saw
    no contact, and the snap put the robot through the east wall."""
    world = World(start=SE2.from_xytheta(1.6, 0.0, 0.0))
    res = world.step(SE2.from_xytheta(0.3, 0.0, turn))
    assert res.contact and res.pose.x < 2.0 - 0.15 + 2 * world.config.collision_slop
    assert fixed_overlap(world) <= 2 * world.config.collision_slop


def test_no_snap_where_pymunk_did_not_get_there(monkeypatch: pytest.MonkeyPatch) -> None:
    """If the physics ends far from the target without any contact (a drive that failed),
    the world keeps pymunk's pose: a snap could jump a wall."""
    import se2sim.world.drive as drive

    monkeypatch.setattr(drive, "first_chord", lambda d, turn, n: (0j, 1.0 + 0j))  # stands still
    world = World(WorldConfig(obstacles=(), skip_free_steps=False),
                  start=SE2.from_xytheta(1.6, 0.0, 0.0))
    res = world.step(SE2.trans_x(0.3))
    assert not res.contact and res.snap_error > world.config.collision_slop
    assert res.pose.x < 1.85 and res.commanded.x == pytest.approx(1.9)


def test_obstacles_go_no_faster_than_the_fastest_command() -> None:
    world = World(WorldConfig(skip_free_steps=False))
    (box,) = [s.body for s in world.space.shapes if s.collision_type == MOVABLE_TYPE
              and isinstance(s, pymunk.Poly)]
    box.velocity = (-900.0, 0.0)  # a solver artefact would look like this
    world.step(SE2.trans_x(0.01))
    top = world.config.max_step_travel / world.config.dt
    assert box.velocity.length + abs(box.angular_velocity) * 0.22 <= top * (1 + 1e-9)
    assert all(abs(ob.x) < 2 and abs(ob.y) < 2 for ob in world.obstacle_poses())


@pytest.mark.parametrize("turn", [-1.5, -0.5, 0.0, 1.0])
def test_a_light_thin_box_flush_with_a_wall_stays_in(turn: float) -> None:
    """The red team's escape: a thin movable box flush with the east wall, pushed with
    turns; 83× lighter than the robot it went through, 20× (the config's limit) holds."""
    cfg = WorldConfig(obstacles=(Obstacle("box", 1.9495, 0.0, size=(0.1, 0.5), movable=True,
                                          mass=5.0 / 20),))
    world = World(cfg, start=SE2.from_xytheta(1.74, 0.0, 0.0))
    for _ in range(6):
        res = world.step(SE2.from_xytheta(0.5, 0.0, turn), "aligned")
        ob = res.obstacle_poses[0]
        assert abs(ob.x) < 2.0 and abs(ob.y) < 2.0


def test_an_observer_that_fails_leaves_the_world_clearly_broken() -> None:
    class Failing:
        def on_reset(self, start: Any) -> None:
            pass

        def on_step(self, result: Any) -> None:
            raise KeyboardInterrupt  # e.g. Ctrl-C while the recorder writes

    world = World(WorldConfig(obstacles=()), recorder=Failing())
    with pytest.raises(KeyboardInterrupt):
        world.step(SE2.trans_x(0.1))
    with pytest.raises(RuntimeError, match=r"KeyboardInterrupt during step 1"):
        world.step(SE2.trans_x(0.1))


def test_a_reset_cut_short_leaves_the_world_clearly_broken() -> None:
    class FailingReset:
        calls = 0

        def on_reset(self, start: Any) -> None:
            FailingReset.calls += 1
            if FailingReset.calls == 2:
                raise KeyboardInterrupt

        def on_step(self, result: Any) -> None:
            pass

    world = World(WorldConfig(obstacles=()), recorder=FailingReset())
    with pytest.raises(KeyboardInterrupt):
        world.reset(SE2.trans_x(0.5))
    with pytest.raises(RuntimeError, match=r"KeyboardInterrupt during a reset"):
        world.step(SE2.trans_x(0.1))
    world.reset()
    assert world.step(SE2.trans_x(0.1)).pose.x == 0.1


def test_an_interrupt_inside_the_overlap_query_is_not_swallowed(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """cffi swallowed a Ctrl-C in pymunk's shape-query callback: the query came back
    empty and reset accepted a start inside the fixed box."""
    import pymunk.query_info

    world = World()
    pose = world.pose

    def interrupted(*args: Any, **kwargs: Any) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(pymunk.query_info.ShapeQueryInfo, "__new__", interrupted)
    with pytest.raises(KeyboardInterrupt):
        world.reset(SE2.from_xytheta(-1.25, 1.2, 0.0))
    monkeypatch.undo()
    assert world.pose is pose  # refused before anything changed
    with pytest.raises(ValueError, match="overlaps the obstacle 0"):
        world.reset(SE2.from_xytheta(-1.25, 1.2, 0.0))


def obstacle_depth_past_walls(world: World) -> float:
    """How far [m] any movable obstacle reaches past a wall's inner face (< 0: inside)."""
    half_w, half_h = 0.5 * world.config.arena[0], 0.5 * world.config.arena[1]
    deepest = -math.inf
    for shape in world.space.shapes:
        if shape.collision_type != MOVABLE_TYPE:
            continue
        body = shape.body
        if isinstance(shape, pymunk.Poly):
            points = [body.local_to_world(v) for v in shape.get_vertices()]
            deepest = max(deepest, *(max(abs(p.x) - half_w, abs(p.y) - half_h) for p in points))
        else:
            c = body.position
            deepest = max(deepest, abs(c.x) + shape.radius - half_w,
                          abs(c.y) + shape.radius - half_h)
    return deepest


def test_a_box_pushed_into_a_corner_does_not_rock_into_the_wall() -> None:
    """Red team: pushing out whole overlaps every substep made a box on two corner
    contacts rock from one to the other, 18.5 mm into the north wall; a stack of two light
    obstacles went 88 mm in."""
    box = Obstacle("box", -1.8506073222373578, 1.8496685329045168, -122.52451079911826,
                   movable=True, mass=1.0)
    world = World(WorldConfig(obstacles=(box,)), start=SE2(np.array(
        [0.5859923352937862, -0.8103165942870323, -1.8313539971298156, 1.1438248388884211])))
    world.step(SE2(np.array([0.9953915545806312, -0.09589396784758754, -0.12179431906587662,
                             0.48493880422536767])), "aligned")
    assert obstacle_depth_past_walls(world) <= 2 * world.config.collision_slop
    stack = (Obstacle("box", 1.9018, -1.9018, size=(0.1924, 0.1924), movable=True, mass=0.5),
             Obstacle("circle", 1.9018, -1.6076, radius=0.06, movable=True, mass=0.5))
    world = World(WorldConfig(obstacles=stack), start=SE2.from_xytheta(1.3923, -1.3981, 1.5839))
    for d in ([0.23208746603036354, -0.9726949203689741, 0.38821843374645587,
               -0.31430351206986007],
              [6.123233995736766e-17, -1.0, 0.2780340871096177, -0.41496662083247315]):
        world.step(SE2(np.array(d)), "aligned")
    assert obstacle_depth_past_walls(world) <= 2 * world.config.collision_slop


def test_pushing_obstacles_into_walls_and_corners() -> None:
    """An agent that keeps shoving the movable obstacles toward walls and corners (the red
    team's pusher): no obstacle leaves, none ends a step deep in a wall, nor does the
    robot."""
    cfg = WorldConfig()
    world = World(cfg)
    rng = np.random.default_rng(4)
    slop = cfg.collision_slop
    contacts = 0
    for _ in range(2000):
        obstacles, T = world.obstacle_poses(), world.pose
        ob = obstacles[int(rng.integers(len(obstacles)))]
        corner = complex(rng.choice([-2.0, 2.0]), rng.choice([-2.0, 2.0]))
        target = complex(ob.x, ob.y)
        aim = target + 0.3 * (corner - target) / abs(corner - target)
        v = aim - complex(T.x, T.y)
        v *= min(abs(v), cfg.max_delta_translation) * 0.999999 / max(abs(v), 1e-12)
        turn = cfg.max_delta_rotation * float(rng.choice([-1.0, 0.0, 1.0, rng.uniform(-1, 1)]))
        contacts += world.step(SE2.from_xytheta(v.real, v.imag, turn), "aligned").contact
        assert fixed_overlap(world) <= 2 * slop
        assert obstacle_depth_past_walls(world) <= 2 * slop
    assert contacts > 500  # it really pushed


# -- known gaps (strict xfail: a fix shows up as XPASS, then drop the marker) ---------------------
@pytest.mark.xfail(strict=True, reason="a robot wedged between a fixed box and a wall at full "
                   "drive sinks 8 × slop into them (red team round 3); more solver iterations "
                   "or a gentler follow phase fix this case but cost elsewhere")
def test_a_robot_wedged_between_a_fixed_box_and_a_wall() -> None:
    box = Obstacle("box", -1.1545595308757213, 0.30591951648819116, -1.6733050135403031,
                   size=(0.4125581273685253, 0.25611875809769813), friction=0.0)
    cfg = WorldConfig(arena=(3.2747012248695806, 3.235968752785442), obstacles=(box,),
                      robot=RobotConfig(length=0.3801534626093174, mass=2.0010728110544878),
                      max_substep_motion=0.019261267618631207,
                      collision_slop=0.0010137509272963793,
                      max_delta_translation=0.9899919833417463,
                      max_delta_rotation=1.1397478058728412)
    world = World(cfg, start=SE2(np.array([0.5538568026391133, -0.8326119397236496,
                                           -1.2672534387676446, 1.0840505732775851])))
    world.step(SE2(np.array([0.417823642707492, 0.9085281523401694, 0.850821048064276,
                             -0.5061498505894587])), "body")
    assert fixed_overlap(world) <= 2 * cfg.collision_slop
