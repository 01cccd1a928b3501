"""se2sim: lecture scenarios, recordings and replays, and agents trained on its envs.

The subcommands: demo, list, run NAME, replay FILE, train ENV_ID, eval MODEL ENV_ID, bench.

Errors a user can cause (an unknown scenario, a missing or broken file) end with a one-line
message on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import subprocess
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

DEMO_SCENARIOS = ("body_vs_world", "camera", "walls")


def _fail(message: str) -> int:
    print(f"se2sim: error: {message}", file=sys.stderr)
    return 2


def _print_outputs(files: Sequence[Path]) -> None:
    for f in files:
        print(f"  wrote {f}")
    recordings = [f for f in files if f.suffix == ".rrd"]
    if recordings:
        print("open a recording with:  rerun " + str(recordings[0]))
        print("check it replays with:  se2sim replay --check " + str(recordings[0]))


def cmd_list(_: argparse.Namespace) -> int:
    import scenarios

    for name in sorted(scenarios.available()):
        print(f"  {name:<16} {scenarios.describe(name)}")
    return 0


def _run_scenarios(names: Sequence[str], out: Path, record: bool,
                   seed: int | None) -> list[Path]:
    from tqdm import tqdm

    import scenarios

    found = scenarios.available()
    files: list[Path] = []
    out.mkdir(parents=True, exist_ok=True)
    printed = io.StringIO()  # what the scenarios print comes after the bar, not through it
    bar = tqdm(names, desc="scenarios", unit="scenario", disable=len(names) < 2)
    try:
        for name in bar:
            bar.set_postfix_str(name)
            with contextlib.redirect_stdout(printed):
                files += found[name].run(out, record=record, seed=seed)
    finally:
        bar.close()
        print(printed.getvalue(), end="")
    return files


def cmd_run(args: argparse.Namespace) -> int:
    import scenarios

    found = scenarios.available()
    if args.name not in found:
        names = ", ".join(sorted(found))
        return _fail(f"unknown scenario {args.name!r}; the scenarios are: {names}")
    try:
        files = _run_scenarios([args.name], Path(args.out), not args.no_record, args.seed)
    except OSError as err:
        return _fail(f"cannot write to {args.out}: {err.strerror or err}")
    _print_outputs(files)
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    print("se2sim demo: the lecture's body-frame vs world-frame deltas, the camera example "
          "and a run into the walls", flush=True)
    try:
        files = _run_scenarios(DEMO_SCENARIOS, Path(args.out), True, None)
    except OSError as err:
        return _fail(f"cannot write to {args.out}: {err.strerror or err}")
    _print_outputs(files)
    return 0


def _int_at_least(low: int) -> Callable[[str], int]:
    """An argparse type: an integer ≥ ``low``, with a message that says so."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an integer ≥ {low}, got {text!r}") \
                from None
        if value < low:
            raise argparse.ArgumentTypeError(f"must be an integer ≥ {low}, got {value}")
        return value

    return parse


_seed = _int_at_least(0)
_positive = _int_at_least(1)


def cmd_replay(args: argparse.Namespace) -> int:
    from se2sim import replay

    try:
        rec = replay.load(args.file)
    except replay.RecordingError as err:
        return _fail(str(err))
    print(replay.summary(rec))
    status = 0
    if args.check:
        report = replay.check(rec, progress=rec.steps >= 2000)
        print(report)
        status = 1 if report.failed else 0
    try:
        if args.export:
            print(f"exported {replay.export(rec, args.export)}")
        if args.plot:
            from se2sim import plot

            out = Path(args.plot)
            if out.suffix != ".png":
                return _fail(f"--plot file must end in .png, got {out.name!r}")
            if not out.parent.is_dir():
                return _fail(f"cannot write {out}: no such folder {out.parent}")
            print(f"plotted {plot.recording_figure(rec, out)}")
    except ValueError as err:
        return _fail(str(err))
    except OSError as err:
        return _fail(f"cannot write {err.filename or ''}: {err.strerror or err}")
    if args.view:
        _view(Path(args.file))
    return status


def _view(path: Path) -> None:
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
            or sys.platform in ("darwin", "win32")):
        print(f"no display here: copy {path} to a machine with one and run `rerun {path}`, "
              f"or serve it to a browser with `rerun --web-viewer {path}`")
        return
    subprocess.Popen([sys.executable, "-m", "rerun", str(path)])
    print(f"started the rerun viewer on {path}")


def cmd_train(args: argparse.Namespace) -> int:
    try:
        from envs import train
    except ImportError as err:
        return _fail(f"the envs package is not importable ({err})")
    try:
        result = train.train(args.env_id, algo=args.algo, steps=args.steps, seed=args.seed,
                             out=Path(args.out), eval_every=args.eval_every)
    except (ValueError, RuntimeError) as err:
        return _fail(str(err))
    except OSError as err:
        return _fail(f"cannot write to {args.out}: {err.strerror or err}")
    reached = (f"reached 95% at {result.steps_to_target} steps"
               if result.steps_to_target is not None else "did not reach the target")
    print(f"{args.algo} on {args.env_id}: success {result.final_success:.0%} on "
          f"{len(train.EVAL_SEEDS)} evaluation seeds after {result.curve[-1][0]} steps "
          f"({reached}), {result.wall_seconds:.0f} s")
    _print_outputs([p for p in (result.model_path, result.curve_path, result.figure_path,
                                result.recording_path) if p is not None])
    return 0


def cmd_eval(args: argparse.Namespace) -> int:
    try:
        from envs import train
    except ImportError as err:
        return _fail(f"the envs package is not importable ({err})")
    try:
        ev = train.evaluate(args.model, args.env_id, algo=args.algo)
    except (ValueError, RuntimeError) as err:
        return _fail(str(err))
    print(f"{args.model} on {args.env_id}: {ev}")
    return 0


def cmd_bench(_: argparse.Namespace) -> int:
    root = Path(__file__).resolve().parent.parent / "benchmarks"
    scripts = sorted(root.glob("bench_*.py"))
    if not scripts:
        return _fail("benchmarks/ is not here: run `se2sim bench` from a source checkout")
    for script in scripts:
        print(f"== {script.name}", flush=True)
        done = subprocess.run([sys.executable, str(script)], check=False)
        if done.returncode:
            return _fail(f"{script.name} failed with exit code {done.returncode}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="se2sim", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="run the lecture scenarios into logs/")
    demo.add_argument("--out", default="logs", help="output folder (default: logs)")
    demo.set_defaults(func=cmd_demo)
    sub.add_parser("list", help="name every scenario").set_defaults(func=cmd_list)
    run = sub.add_parser("run", help="run one scenario")
    run.add_argument("name")
    run.add_argument("--out", default="logs", help="output folder (default: logs)")
    run.add_argument("--no-record", action="store_true", help="write figures only")
    run.add_argument("--seed", type=_seed, default=None, help="random seed (≥ 0)")
    run.set_defaults(func=cmd_run)
    rp = sub.add_parser("replay", help="summarise, check, export or plot a recording")
    rp.add_argument("file")
    rp.add_argument("--check", action="store_true",
                    help="re-simulate and compare bit for bit (exit 1 on a divergence that a "
                         "changed contact model does not explain)")
    rp.add_argument("--export", metavar="OUT", help="write poses and commands to .csv or .npz")
    rp.add_argument("--plot", metavar="PNG", help="draw the trajectory with its frames")
    rp.add_argument("--view", action="store_true", help="open the rerun viewer")
    rp.set_defaults(func=cmd_replay)
    tr = sub.add_parser("train", help="train an agent on an env (extra 'rl')")
    tr.add_argument("env_id", help="e.g. se2sim/PoseReach-v0 (see envs.PRESETS)")
    tr.add_argument("--algo", choices=("ppo", "sac"), default="ppo",
                    help="stable-baselines3's PPO (default) or SAC")
    tr.add_argument("--steps", type=_positive, default=60_000,
                    help="env steps (default 60000; PPO rounds each evaluation interval up "
                         "to whole rollouts of 2048 steps)")
    tr.add_argument("--seed", type=_seed, default=0, help="training seed (≥ 0, default 0)")
    tr.add_argument("--eval-every", type=_positive, default=4096,
                    help="env steps between evaluations on the 100 seeds (default 4096)")
    tr.add_argument("--out", default="logs", help="output folder (default: logs)")
    tr.set_defaults(func=cmd_train)
    ev = sub.add_parser("eval", help="evaluate a saved model on the 100 evaluation seeds")
    ev.add_argument("model", help="a .zip written by se2sim train")
    ev.add_argument("env_id", help="the id the model was trained on, e.g. se2sim/PoseReach-v0")
    ev.add_argument("--algo", choices=("ppo", "sac"), default=None,
                    help="only for a model without its .json side file")
    ev.set_defaults(func=cmd_eval)
    sub.add_parser("bench", help="run the benchmarks (source checkout)").set_defaults(
        func=cmd_bench)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except KeyboardInterrupt:
        return _fail("interrupted")
