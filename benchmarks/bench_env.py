"""Benchmark se2sim's gymnasium envs against gymnasium's own classic-control envs (issue
acceptance 4).

One run measures and prints, with a ``met`` / ``NOT MET`` line per goal:

1. **Single env through** ``gym.make``: steps/s of ``se2sim/PoseReach-v0`` (the physics
   on: the pymunk ``World``, which skips the steps it proves free), gymnasium's
   ``Pendulum-v1`` and ``CartPole-v1``, each with the full wrapper stack ``gym.make`` adds
   (``TimeLimit``, ``OrderEnforcing``, ``PassiveEnvChecker``; the stack is printed). The same
   number of steps for each (20 000; ``--quick`` 5 000), with actions drawn from
   ``env.action_space`` (seeded) into a list before timing: for PoseReach uniform in the
   box, a random agent as at the start of training. The timed loop is
   ``step(a)`` and, when an episode ends (``terminated or truncated``), ``reset()``: **the
   resets are counted in the time**, as a user's loop pays them. So each env pays its own
   episode lengths: PoseReach ends at its 150-step limit (a random agent rarely succeeds),
   Pendulum at 200, CartPole when the pole falls (~22 steps for a random agent); the number
   of resets is printed. The scripted controller of ``envs/controller.py`` is not in the
   loop (it reads ``info``; an agent's policy is not what is measured). A census before the
   rounds (untimed, the same actions and seed) prints what fraction of PoseReach's steps
   skipped the physics (``info["substeps"] == 0``) and touched a wall.
   PoseReach runs twice: with the random agent, and with a **goal-directed agent**: the
   scripted controller's actions, recorded closed loop from the same seed before timing and
   replayed open loop (the world is deterministic: the same episodes, each ending on
   success after ~40 steps, so it pays ~4× the resets), what a trained policy sends.
   Goal: PoseReach steps/s ≥ Pendulum's, judged for each agent.
2. **The native vector env**: ``gym.make_vec("se2sim/PoseReach-v0", num_envs=N)``
   (``envs.vector.PoseReachVectorEnv``: batched on ``se2sim.SE2``, physics-free, walls a
   clamp) at N = 1024 and 4096, against gymnasium's native numpy vector env of CartPole,
   ``gym.make_vec("CartPole-v1", num_envs=N, vectorization_mode="vector_entry_point")``
   (``CartPoleVectorEnv``; both types are checked before timing). 64 action batches are
   drawn from ``vec.action_space`` before timing and cycled through. Rate = N × vector
   steps / s (**env-steps/s**); both use gymnasium's ``NEXT_STEP`` autoreset, whose reset
   steps count as steps. Each repeat starts from ``reset(seed=0)`` (untimed) and times
   whole cycles of PoseReach's episode: 151 vector steps (150 to the time limit, at which a
   random agent's sub-envs all end together, and the step that resets them all), 4 cycles
   at N = 4096 and as many env-steps at N = 1024 (``--quick``: a quarter); CartPole runs
   the same number of steps. Goals at N = 4096: ≥ 10 M env-steps/s and ≥ 0.5× CartPole's
   (the ratio at N = 1024 is printed for information).
3. **rgb_array frames/s**: ``gym.make("se2sim/PoseReach-v0", render_mode="rgb_array")``
   (400 × 400 px, ``envs.render``), random actions; after every step ``env.render()`` is
   timed alone, over 600 frames (``--quick`` 200); a frame costs more as the episode's trail
   grows (up to 151 points), and the frames/s are printed with their range over rounds. For
   information, the step + render loop's rate, and what a **200-step episode through**
   ``gymnasium.wrappers.RecordVideo`` costs: RecordVideo renders once after the reset and
   once after each step, keeps the frames in a list and hands them to moviepy at the
   episode's end. That capture is timed as RecordVideo does it (``max_episode_steps=200``,
   reset + render, 200 × (step + render), frames appended to a list); with moviepy
   installed, the real wrapper (encoding to mp4 included, ``close()``) is timed too. Without
   moviepy the encoding is not measured: the line says the total is an estimate that
   leaves it out. No goal.

**Timing.** Each measured thing runs in its own fresh process (``--worker NAME``, which
prints JSON), as a user's script would: it builds its env, draws its actions, warms up
(200 steps, or 50 vector steps, or 20 frames), then times ``--inner`` repeats (3;
``--quick`` 1) of the whole loop, each from ``reset(seed=0)`` (untimed, so every repeat is
the same trajectory), and reports their median. Rounds are interleaved (round r runs every
worker once, in an order rotated per round; 9 rounds, ``--quick`` 3), rates are medians
over the rounds, and a ratio is the median of the per-round ratios, printed with its range.

Run::

    python benchmarks/bench_env.py            # 9 rounds × 3 repeats (~1½ min on 2 cores)
    python benchmarks/bench_env.py --quick    # 3 rounds × 1 repeat, shorter loops (~15 s)

This is a benchmark, not a test: it exits 0 once it has run, goals met or not.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from importlib import metadata
from typing import Any

from _machine import cpu_model  # (benchmarks/ is first on sys.path)

POSE_ID = "se2sim/PoseReach-v0"
SINGLE = {"posereach": POSE_ID, "posereach-agent": POSE_ID, "pendulum": "Pendulum-v1",
          "cartpole": "CartPole-v1"}
VEC_NS = (1024, 4096)
VEC_GOAL_N = 4096
GOAL_SINGLE = 1.0  # PoseReach steps/s ≥ 1 × Pendulum-v1's
GOAL_VEC_RATE = 10e6  # env-steps/s at N = 4096
GOAL_VEC_CARTPOLE = 0.5  # × CartPole's vector env at N = 4096
WARM_STEPS = 200  # single env
WARM_VEC_STEPS = 50
WARM_FRAMES = 20
N_BATCHES = 64  # pre-drawn action batches, cycled
VIDEO_STEPS = 200
SEED = 0


def _gym() -> Any:
    import gymnasium

    import envs  # noqa: F401  (registers the se2sim ids)

    return gymnasium


def _vec_env(gym: Any, kind: str, n: int) -> Any:
    if kind == "posereach":
        return gym.make_vec(POSE_ID, num_envs=n)
    return gym.make_vec("CartPole-v1", num_envs=n, vectorization_mode="vector_entry_point")


def _type_name(obj: Any) -> str:
    return f"{type(obj).__module__}.{type(obj).__qualname__}"


def vec_cycle() -> int:
    """Vector steps per cycle of PoseReach's episode: its time limit + the autoreset step."""
    return int(_gym().spec(POSE_ID).max_episode_steps) + 1


def vec_steps(n: int, cycles: int) -> int:
    """Vector steps timed at ``n`` sub-envs: ``cycles`` cycles at N = 4096, the same
    env-steps at smaller N (whole cycles)."""
    return max(1, cycles * VEC_GOAL_N // n) * vec_cycle()


# -- the workers (each in its own process) ---------------------------------------------------
def _agent_actions(env: Any, steps: int) -> list[Any]:
    """The scripted controller's actions over ``steps`` steps from ``reset(seed=SEED)``
    (resets when an episode ends): replayed open loop they retrace the same episodes."""
    from envs.controller import ScriptedController

    controller = ScriptedController(env)
    _, info = env.reset(seed=SEED)
    actions = []
    for _ in range(steps):
        actions.append(controller(info))
        _, _, terminated, truncated, info = env.step(actions[-1])
        if terminated or truncated:
            _, info = env.reset()
    return actions


def time_single(env_id: str, steps: int, inner: int, agent: bool = False) -> dict[str, Any]:
    """``steps`` steps through ``gym.make(env_id)`` with pre-drawn actions (random, or the
    scripted controller's with ``agent``), resets counted: the median of ``inner``
    repeats, each from ``reset(seed=0)``."""
    gym = _gym()
    env = gym.make(env_id)
    env.reset(seed=SEED)
    env.action_space.seed(SEED)
    if agent:
        actions = _agent_actions(env, steps)
    else:
        actions = [env.action_space.sample() for _ in range(steps)]
    step, reset = env.step, env.reset
    for a in actions[:WARM_STEPS]:
        _, _, terminated, truncated, _ = step(a)
        if terminated or truncated:
            reset()
    samples, resets = [], 0
    for _ in range(inner):
        reset(seed=SEED)
        resets = 0
        t0 = time.perf_counter()
        for a in actions:
            _, _, terminated, truncated, _ = step(a)
            if terminated or truncated:
                reset()
                resets += 1
        samples.append(time.perf_counter() - t0)
    return {"wall": statistics.median(samples), "resets": resets}


def time_vector(kind: str, n: int, steps: int, inner: int) -> dict[str, Any]:
    """``steps`` vector steps of ``n`` sub-envs with ``N_BATCHES`` pre-drawn action batches,
    cycled: the median of ``inner`` repeats, each from ``reset(seed=0)``."""
    gym = _gym()
    vec = _vec_env(gym, kind, n)
    vec.action_space.seed(SEED)
    batches = [vec.action_space.sample() for _ in range(N_BATCHES)]
    order = [batches[k % N_BATCHES] for k in range(steps)]
    step = vec.step
    vec.reset(seed=SEED)
    for a in order[:WARM_VEC_STEPS]:
        step(a)
    samples = []
    for _ in range(inner):
        vec.reset(seed=SEED)
        t0 = time.perf_counter()
        for a in order:
            step(a)
        samples.append(time.perf_counter() - t0)
    vec.close()
    return {"wall": statistics.median(samples), "type": _type_name(vec)}


def time_render(frames: int, inner: int) -> dict[str, Any]:
    """``env.render()`` in rgb_array mode after every step and reset, timed alone, over
    ``frames`` frames (random actions); and the whole step + render loop."""
    gym = _gym()
    env = gym.make(POSE_ID, render_mode="rgb_array")
    env.reset(seed=SEED)
    env.action_space.seed(SEED)
    actions = [env.action_space.sample() for _ in range(frames)]
    step, reset, render = env.step, env.reset, env.render
    frame = render()
    for a in actions[:WARM_FRAMES]:
        step(a)
        frame = render()
    shape, dtype = list(frame.shape), str(frame.dtype)
    renders, loops = [], []
    wall = time.perf_counter
    for _ in range(inner):
        reset(seed=SEED)
        spent = 0.0
        t_loop = wall()
        for a in actions:
            _, _, terminated, truncated, _ = step(a)
            if terminated or truncated:
                reset()  # its frame is drawn after the next step
            t0 = wall()
            render()
            spent += wall() - t0
        loops.append(wall() - t_loop)
        renders.append(spent)
    return {"render": statistics.median(renders), "loop": statistics.median(loops),
            "shape": shape, "dtype": dtype}


def time_video(inner: int) -> dict[str, Any]:
    """A ``VIDEO_STEPS``-step episode captured as ``RecordVideo`` captures it (render after
    the reset and after each step, frames kept in a list); and, with moviepy installed, the
    real wrapper, encoding included."""
    gym = _gym()
    env = gym.make(POSE_ID, render_mode="rgb_array", max_episode_steps=VIDEO_STEPS)
    env.reset(seed=SEED)
    env.action_space.seed(SEED)
    actions = [env.action_space.sample() for _ in range(VIDEO_STEPS)]

    def capture() -> list[Any]:
        env.reset(seed=SEED)
        kept = [env.render()]
        for a in actions:
            _, _, terminated, truncated, _ = env.step(a)
            kept.append(env.render())
            if terminated or truncated:
                break
        return kept

    capture()  # warm-up
    samples, kept = [], []
    for _ in range(inner):
        t0 = time.perf_counter()
        kept = capture()
        samples.append(time.perf_counter() - t0)
    out: dict[str, Any] = {"capture": statistics.median(samples), "frames": len(kept),
                           "mb": sum(f.nbytes for f in kept) / 1e6, "recorded": None}
    env.close()
    if importlib.util.find_spec("moviepy") is None:
        return out
    from gymnasium.wrappers import RecordVideo

    recorded = []
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for r in range(inner):
                base = gym.make(POSE_ID, render_mode="rgb_array", max_episode_steps=VIDEO_STEPS)
                video = RecordVideo(base, os.path.join(tmp, str(r)),
                                    episode_trigger=lambda _: True, disable_logger=True)
                t0 = time.perf_counter()
                video.reset(seed=SEED)
                for a in actions:
                    _, _, terminated, truncated, _ = video.step(a)
                    if terminated or truncated:
                        break
                video.close()  # stops the recording: moviepy encodes the mp4
                recorded.append(time.perf_counter() - t0)
        out["recorded"] = statistics.median(recorded)
    except Exception as exc:  # moviepy without a working ffmpeg, say
        out["recorded_error"] = f"{type(exc).__name__}: {exc}"
    return out


def census(steps: int) -> dict[str, Any]:
    """Untimed facts about what the workers run: the wrapper stacks, the vector envs'
    types, PoseReach's episodes under the random agent, moviepy's presence."""
    gym = _gym()
    out: dict[str, Any] = {"wrappers": {}}
    for name, env_id in SINGLE.items():
        env = gym.make(env_id)
        out["wrappers"][name] = str(env)
        env.close()
    env = gym.make(POSE_ID)
    env.reset(seed=SEED)
    env.action_space.seed(SEED)
    actions = [env.action_space.sample() for _ in range(steps)]
    env.reset(seed=SEED)
    skipped = contact = successes = limits = 0
    for a in actions:
        _, _, terminated, truncated, info = env.step(a)
        skipped += info["substeps"] == 0
        contact += bool(info["contact"])
        if terminated or truncated:
            successes += bool(terminated)
            limits += bool(truncated and not terminated)
            env.reset()
    out["posereach"] = {"steps": steps, "skipped": skipped, "contact": contact,
                        "successes": successes, "limits": limits}
    out["vector_types"] = {kind: _type_name(_vec_env(gym, kind, 8))
                           for kind in ("posereach", "cartpole")}
    out["moviepy"] = importlib.util.find_spec("moviepy") is not None
    return out


def run_worker(name: str, args: argparse.Namespace) -> None:
    kind, _, key = name.partition(":")
    if kind == "single":
        out = time_single(SINGLE[key], args.steps, args.inner, agent=key.endswith("-agent"))
    elif kind == "vec":
        env, _, n = key.partition(":")
        out = time_vector(env, int(n), vec_steps(int(n), args.vec_cycles), args.inner)
    elif kind == "render":
        out = time_render(args.frames, args.inner)
    elif kind == "video":
        out = time_video(args.inner)
    elif kind == "census":
        out = census(args.steps)
    else:
        raise SystemExit(f"unknown worker {name!r}")
    print(json.dumps(out))


# -- the driver ------------------------------------------------------------------------------
Sample = dict[str, Any]


def spawn(name: str, args: argparse.Namespace) -> Sample:
    proc = subprocess.run([sys.executable, os.path.abspath(__file__), "--worker", name,
                           "--steps", str(args.steps), "--inner", str(args.inner),
                           "--frames", str(args.frames), "--vec-cycles", str(args.vec_cycles)],
                          capture_output=True, text=True)
    if proc.returncode:
        raise RuntimeError(f"worker {name} failed:\n{proc.stderr}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def interleaved(names: list[str], args: argparse.Namespace) -> dict[str, list[Sample]]:
    """Round r runs every worker once, in an order rotated by r."""
    times: dict[str, list[Sample]] = {name: [] for name in names}
    for r in range(args.rounds):
        shift = r % len(names)
        for name in names[shift:] + names[:shift]:
            times[name].append(spawn(name, args))
        print(f"  round {r + 1}/{args.rounds} done", file=sys.stderr, flush=True)
    return times


def _met(ok: bool) -> str:
    return "met" if ok else "NOT MET"


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="3 rounds × 1 repeat, 5000 steps, 1 vector cycle, 200 frames")
    ap.add_argument("--rounds", type=int, default=None, help="interleaved rounds")
    ap.add_argument("--inner", type=int, default=None,
                    help="timed repeats per worker process (their median counts)")
    ap.add_argument("--steps", type=int, default=None, help="single-env steps per repeat")
    ap.add_argument("--vec-cycles", type=int, default=None,
                    help="151-step cycles per repeat at N = 4096 (same env-steps at 1024)")
    ap.add_argument("--frames", type=int, default=None, help="rendered frames per repeat")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    q = args.quick
    args.rounds = args.rounds or (3 if q else 9)
    args.inner = args.inner or (1 if q else 3)
    args.steps = args.steps or (5000 if q else 20000)
    args.vec_cycles = args.vec_cycles or (1 if q else 4)
    args.frames = args.frames or (200 if q else 600)
    if args.worker:
        run_worker(args.worker, args)
        return
    t_start = time.perf_counter()

    facts = spawn("census", args)
    expected = {"posereach": "envs.vector.PoseReachVectorEnv",
                "cartpole": "gymnasium.envs.classic_control.cartpole.CartPoleVectorEnv"}
    if facts["vector_types"] != expected:
        raise RuntimeError(f"unexpected vector env types: {facts['vector_types']}")

    versions = (f"{platform.python_implementation()} {platform.python_version()}, "
                + ", ".join(f"{p} {metadata.version(p)}"
                            for p in ("gymnasium", "numpy", "pymunk", "pillow")))
    print(f"bench_env: se2sim gymnasium envs vs gymnasium's classic control ({versions})")
    print(f"machine: {cpu_model()}, {os.cpu_count()} cores, {platform.system()} "
          f"{platform.machine()}; {time.strftime('%Y-%m-%d %H:%M %Z')}")
    print(f"{args.rounds} interleaved rounds, each measurement in a fresh process timing "
          f"{args.inner} repeat(s) (their median counts); medians over rounds; "
          "ratio = median of per-round ratios [range]\n")

    names = [f"single:{key}" for key in SINGLE]
    names += [f"vec:{kind}:{n}" for n in VEC_NS for kind in ("posereach", "cartpole")]
    names += ["render", "video"]
    times = interleaved(names, args)

    def med(name: str, field: str = "wall") -> float:
        return statistics.median(t[field] for t in times[name])

    def ratio(a: str, b: str) -> tuple[float, float, float]:
        """Median, min, max over the rounds of rate(a) / rate(b) = wall(b) / wall(a)."""
        rs = [y["wall"] / x["wall"] for x, y in zip(times[a], times[b], strict=True)]
        return statistics.median(rs), min(rs), max(rs)

    def fmt(r: tuple[float, float, float]) -> str:
        return f"{r[0]:.2f}× [{r[1]:.2f}–{r[2]:.2f}]"

    goals: list[str] = []

    # 1. single env
    pose = facts["posereach"]
    print(f"1. single env through gym.make, {args.steps} steps of pre-drawn actions "
          "(random agent), resets in the timed loop")
    for key, stack in facts["wrappers"].items():
        print(f"   {key:10s} {stack}")
    print(f"   PoseReach random agent (census, same actions): {pose['skipped'] / pose['steps']:.0%}"
          f" of steps skipped the physics (substeps == 0), {pose['contact'] / pose['steps']:.0%}"
          f" with contact; episodes ended: {pose['limits']} at the time limit, "
          f"{pose['successes']} by success")
    print(f"   {'env':30s} {'µs/step':>8s} {'steps/s':>9s} {'resets':>7s} "
          f"{'vs Pendulum-v1 [range]':>24s}")
    for key, env_id in SINGLE.items():
        name = f"single:{key}"
        wall = med(name)
        vs = "—" if key == "pendulum" else fmt(ratio(name, "single:pendulum"))
        label = env_id + (" (agent)" if key.endswith("-agent") else "")
        print(f"   {label:30s} {wall / args.steps * 1e6:8.1f} {args.steps / wall:9.0f} "
              f"{times[name][0]['resets']:7d} {vs:>24s}")
    for key, who in (("posereach", "a random agent"),
                     ("posereach-agent", "a goal-directed agent")):
        r = ratio(f"single:{key}", "single:pendulum")
        line = (f"(1) PoseReach-v0 steps/s ≥ {GOAL_SINGLE:g}× Pendulum-v1's (gym.make), "
                f"{who}: {fmt(r)} → {_met(r[0] >= GOAL_SINGLE)}")
        print(f"   goal {line}")
        goals.append(line)
    print()

    # 2. vector env
    print(f"2. native vector envs (gym.make_vec), {N_BATCHES} pre-drawn action batches cycled; "
          "env-steps/s = N × vector steps / s")
    print(f"   PoseReach: {facts['vector_types']['posereach']}; CartPole: "
          f"{facts['vector_types']['cartpole']}")
    print(f"   {'env':22s} {'N':>5s} {'vec steps':>9s} {'µs/vec step':>11s} "
          f"{'M env-steps/s':>13s} {'vs CartPole [range]':>21s}")
    for n in VEC_NS:
        steps = vec_steps(n, args.vec_cycles)
        for kind, env_id in (("posereach", POSE_ID), ("cartpole", "CartPole-v1")):
            name = f"vec:{kind}:{n}"
            wall = med(name)
            vs = fmt(ratio(name, f"vec:cartpole:{n}")) if kind == "posereach" else "—"
            print(f"   {env_id:22s} {n:5d} {steps:9d} {wall / steps * 1e6:11.1f} "
                  f"{n * steps / wall / 1e6:13.2f} {vs:>21s}")
    n, steps = VEC_GOAL_N, vec_steps(VEC_GOAL_N, args.vec_cycles)
    rates = [n * steps / t["wall"] for t in times[f"vec:posereach:{n}"]]
    rate = statistics.median(rates)
    line = (f"(2a) PoseReach vector env ≥ {GOAL_VEC_RATE / 1e6:g} M env-steps/s at N = {n}: "
            f"{rate / 1e6:.2f} M [{min(rates) / 1e6:.2f}–{max(rates) / 1e6:.2f}] → "
            f"{_met(rate >= GOAL_VEC_RATE)}")
    print(f"   goal {line}")
    goals.append(line)
    r = ratio(f"vec:posereach:{n}", f"vec:cartpole:{n}")
    line = (f"(2b) PoseReach vector env ≥ {GOAL_VEC_CARTPOLE:g}× CartPole's at N = {n}: "
            f"{fmt(r)} → {_met(r[0] >= GOAL_VEC_CARTPOLE)}")
    print(f"   goal {line}")
    goals.append(line)
    r = ratio("vec:posereach:1024", "vec:cartpole:1024")
    print(f"   (info) at N = 1024: {fmt(r)} CartPole's\n")

    # 3. rendering
    render_wall = med("render", "render")
    loop_wall = med("render", "loop")
    frame = times["render"][0]
    video = times["video"]
    capture = statistics.median(t["capture"] for t in video)
    print(f"3. rgb_array rendering, PoseReach-v0, {frame['shape'][1]}×{frame['shape'][0]} px "
          f"{frame['dtype']}, {args.frames} frames, random actions")
    print(f"   {'':38s} {'ms/frame':>8s} {'frames/s':>9s} {'per-round range':>16s}")
    for label, wall, field in (("env.render() alone", render_wall, "render"),
                               ("step + render loop (resets included)", loop_wall, "loop")):
        fps = [args.frames / t[field] for t in times["render"]]
        print(f"   {label:38s} {wall / args.frames * 1e3:8.2f} {args.frames / wall:9.0f} "
              f"{f'{min(fps):.0f}–{max(fps):.0f}':>16s}")
    frames = video[0]["frames"]
    print(f"   a {VIDEO_STEPS}-step episode through RecordVideo (reset + {frames - 1} steps, "
          f"{frames} frames, {video[0]['mb']:.0f} MB kept until encoded):")
    print(f"     capture as RecordVideo does it (measured): {capture * 1e3:.0f} ms")
    recorded = [t["recorded"] for t in video if t.get("recorded") is not None]
    if recorded:
        print(f"     the real RecordVideo, mp4 encoding included (measured): "
              f"{statistics.median(recorded) * 1e3:.0f} ms")
    else:
        why = video[0].get("recorded_error") or "moviepy not installed"
        print(f"     with the encoding: not measured ({why}); estimate ≥ {capture * 1e3:.0f} ms"
              " + moviepy's encoding of the frames")
    print()

    print("goals (ratio: median of the per-round ratios [their range]):")
    for line in goals:
        print(f"  {line}")
    print(f"\ntotal {time.perf_counter() - t_start:.0f} s")


if __name__ == "__main__":
    main()
