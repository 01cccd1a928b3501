"""se2sim: lecture scenarios, recordings and replays, and agents trained on its envs.

The subcommands: demo, list, run NAME, replay FILE, train ENV_ID, eval MODEL ENV_ID, bench,
sweep SPEC.

Errors a user can cause (an unknown scenario, a missing or broken file, a folder that cannot
be written, a bad option) end with a one-line message on stderr and exit code 2, never a
traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import inspect
import io
import os
import signal
import socket
import subprocess
import sys
import tempfile
import traceback
import zlib
from collections.abc import Callable, Sequence
from pathlib import Path
from types import FrameType, ModuleType
from typing import TYPE_CHECKING, Any, NoReturn

if TYPE_CHECKING:
    from se2sim.world import WorldConfig

__all__ = ["DEMO_SCENARIOS", "build_parser", "entry", "main", "scenario_options"]

DEMO_SCENARIOS = ("body_vs_world", "camera", "walls")
#: The options of ``se2sim run`` that only some scenarios use, by the keyword of the
#: scenario's ``run`` that takes each: a scenario uses the ones its ``run`` accepts.
SCENARIO_OPTIONS = {"seed": "--seed", "config": "--config"}

DESCRIPTION = "se2sim: lecture scenarios, recordings and replays, and agents trained on its envs."
EXAMPLES = """\
examples:
  se2sim demo                              the lecture scenarios into logs/
  se2sim run walls --format pdf            one scenario, its figure as PDF
  se2sim run walls --config world.toml     a scenario in a world of your own
  se2sim replay logs/walls.rrd --check     re-simulate a recording bit for bit
  se2sim replay logs/walls.rrd --web       watch it in a browser

'se2sim COMMAND --help' tells more of each command."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors (``se2sim run: error: ...``, exit 2) and an
    epilog that may be computed when help is shown (``epilog_factory``)."""

    def __init__(self, *args: Any, epilog_factory: Callable[[], str] | None = None,
                 **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
        super().__init__(*args, **kwargs)
        self.epilog_factory = epilog_factory

    def format_help(self) -> str:
        if self.epilog_factory is not None:
            self.epilog = self.epilog_factory()
        return super().format_help()

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def _fail(message: str) -> int:
    """One line on stderr, exit status 2: whitespace collapsed, and control characters
    (from a path the user typed, say) escaped so that none reaches the terminal."""
    print(f"se2sim: error: {_printable(' '.join(message.split()), 2000)}", file=sys.stderr)
    return 2


def _print_outputs(files: Sequence[Path], replayable: Sequence[Path] | None = None) -> None:
    """The files written, and how to open and check a recording; ``replayable``: the
    recordings of a world that ``se2sim replay`` reads (default: every ``.rrd``)."""
    for f in files:
        print(f"  wrote {f}")
    recordings = [f for f in files if f.suffix == ".rrd"]
    worlds = recordings if replayable is None else [f for f in recordings if f in replayable]
    if recordings:
        print("open a recording with:  rerun " + str(recordings[0]))
    if worlds:
        print("check it replays with:  se2sim replay --check " + str(worlds[0]))


def _world_recordings(files: Sequence[Path]) -> list[Path]:
    """The recordings among ``files`` written by scenarios that record a world (a scenario
    module with ``REPLAYABLE = False``, e.g. 3D frames only, records none)."""
    import scenarios

    found = scenarios.available()
    return [f for f in files if f.suffix == ".rrd"
            and getattr(found.get(f.stem), "REPLAYABLE", True)]


# -- scenarios --------------------------------------------------------------------------------
def scenario_options(module: ModuleType) -> list[str]:
    """The options of ``SCENARIO_OPTIONS`` that scenario ``module`` uses (``["--seed"]``):
    those whose keyword its ``run`` accepts."""
    accepted = inspect.signature(module.run).parameters
    return [flag for keyword, flag in SCENARIO_OPTIONS.items() if keyword in accepted]


def _scenario_table() -> str:
    import scenarios

    found = scenarios.available()
    width = max(map(len, found), default=0) + 2
    lines = [f"  {name:<{width}}{', '.join(scenario_options(m)) or '(neither)'}"
             for name, m in found.items()]
    return ("scenarios, and which of " + " and ".join(SCENARIO_OPTIONS.values())
            + " each one uses ('se2sim list' describes them):\n" + "\n".join(lines))


def cmd_list(_: argparse.Namespace) -> int:
    import scenarios

    for name in sorted(scenarios.available()):
        print(f"  {name:<16} {scenarios.describe(name)}")
    return 0


def _out_folder_problem(out: Path) -> str | None:
    """Why scenario output cannot go into folder ``out`` (created if missing), or ``None``."""
    for place in (out, *out.parents):
        if place.exists():
            if not place.is_dir():
                return (f"--out {out} is not a folder" if place == out
                        else f"--out {out}: {place} is not a folder")
            break
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as err:
        return f"cannot write into the folder {out}: {err.strerror or err}"
    return None


def _raised_by_rerun(err: BaseException) -> bool:
    """Whether ``err`` came out of the rerun SDK (its file sink raises ``RuntimeError``)."""
    frames = traceback.extract_tb(err.__traceback__)
    return bool(frames) and "rerun" in Path(frames[-1].filename).parts


def _raised_for_a_held_path(err: ValueError) -> bool:
    """Whether ``err`` says that another recorder is writing the recording's path (another
    ``se2sim run`` into the same folder, say): rerun is imported only when it could be."""
    if "se2sim.record.recorder" not in sys.modules:
        return False
    from se2sim.record import PathInUseError

    return isinstance(err, PathInUseError)


def _run_scenarios(names: Sequence[str], out: Path, options: dict[str, Any]) -> list[Path]:
    from tqdm import tqdm

    import scenarios

    found = scenarios.available()
    files: list[Path] = []
    printed = io.StringIO()  # what the scenarios print comes after the bar, not through it
    bar = tqdm(names, desc="scenarios", unit="scenario", disable=len(names) < 2)
    try:
        for name in bar:
            bar.set_postfix_str(name)
            with contextlib.redirect_stdout(printed):
                files += found[name].run(out, **options)
    finally:
        bar.close()
        print(printed.getvalue(), end="")
    return files


def _run_and_report(names: Sequence[str], out: Path, options: dict[str, Any],
                    world: str | None = None) -> int:
    """Run scenarios ``names`` into ``out`` with ``options`` (keywords of their ``run``);
    ``world``: the ``--config`` file they run in, so that a scenario refusing that world
    (its own checks, a command the world's limits refuse) is the user's one-line error."""
    problem = _out_folder_problem(out)
    if problem:
        return _fail(problem)
    try:
        files = _run_scenarios(names, out, options)
    except (OSError, zlib.error) as err:  # (matplotlib's PDF writer fails in zlib)
        return _fail(_write_failure(err, out))
    except RuntimeError as err:
        if _raised_by_rerun(err):
            return _fail(f"cannot write the recording: {err}")  # rerun names the path
        if world is None:
            raise
        return _fail(f"{names[0]} in the world of {world}: {err}")
    except ValueError as err:
        if _raised_for_a_held_path(err):
            return _fail(str(err))
        if world is None:
            raise
        return _fail(f"{names[0]} in the world of {world}: {err}")
    _print_outputs(files, _world_recordings(files))
    return 0


def _load_world(path: str) -> WorldConfig | str:
    """The config in TOML file ``path``, or the one-line reason it cannot be had."""
    from se2sim.world import WorldConfig

    try:
        return WorldConfig.from_file(path)
    except ValueError as err:
        return str(err)
    except OSError as err:
        return f"cannot read --config {path}: {err.strerror or err}"


def cmd_run(args: argparse.Namespace) -> int:
    import scenarios

    found = scenarios.available()
    if args.name not in found:
        names = ", ".join(sorted(found))
        return _fail(f"unknown scenario {args.name!r}; the scenarios are: {names}")
    module = found[args.name]
    uses = scenario_options(module)
    options: dict[str, Any] = {"record": not args.no_record, "fmt": args.format}
    for keyword, flag in SCENARIO_OPTIONS.items():
        value = getattr(args, keyword)
        if value is None:
            continue
        if flag not in uses:
            able = [n for n, m in found.items() if flag in scenario_options(m)]
            return _fail(f"scenario {args.name!r} does not use {flag}; the scenarios that do: "
                         f"{', '.join(able) or 'none'}")
        options[keyword] = value
    if args.config is not None:
        world = _load_world(args.config)
        if isinstance(world, str):
            return _fail(world)
        options["config"] = world
    return _run_and_report([args.name], Path(args.out), options, world=args.config)


def cmd_demo(args: argparse.Namespace) -> int:
    print("se2sim demo: the lecture's body-frame vs world-frame deltas, the camera example "
          "and a run into the walls", flush=True)
    return _run_and_report(DEMO_SCENARIOS, Path(args.out), {"record": True, "fmt": args.format})


# -- argument types -------------------------------------------------------------------------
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


def _port(text: str) -> int:
    value = _int_at_least(1)(text)
    if value > 65535:
        raise argparse.ArgumentTypeError(f"must be a port number in [1, 65535], got {value}")
    return value


def _figure_format(text: str) -> str:
    from se2sim.plot import FIGURE_FORMATS

    if text.lower() not in FIGURE_FORMATS:
        raise argparse.ArgumentTypeError(f"must be {', '.join(FIGURE_FORMATS[:-1])} or "
                                         f"{FIGURE_FORMATS[-1]}, got {text!r}")
    return text.lower()


# -- replay -----------------------------------------------------------------------------------
def cmd_replay(args: argparse.Namespace) -> int:
    from se2sim import replay

    if args.port is not None and not args.web:
        return _fail("--port is the web viewer's: use it with --web")
    problem = _output_problem(args.export, _export_suffix) or _output_problem(
        args.plot, _figure_suffix)
    if problem:  # before the file is read: a mistake in the command shows first
        return _fail(problem)
    try:
        rec = replay.load(args.file)
    except replay.WorldlessRecording as err:
        if not (args.view or args.web) or args.check or args.export or args.plot:
            return _fail(str(err))
        _notice(f"{args.file}: no se2sim world in it (frames only): shown as it is")
        if args.view and not _view(Path(args.file)):
            return 1
        return _serve_web(Path(args.file), args.port, 0) if args.web else 0
    except replay.RecordingError as err:
        return _fail(str(err))
    print(replay.summary(rec))
    status = 0
    if args.check:
        report = replay.check(rec, progress=rec.steps >= 2000)
        print(report)
        status = 1 if report.failed else 0
    target = args.export
    try:
        if args.export:
            print(f"exported {replay.export(rec, args.export)}")
        if args.plot:
            from se2sim import plot

            target = args.plot
            print(f"plotted {plot.recording_figure(rec, Path(args.plot))}")
    except ValueError as err:
        return _fail(str(err))
    except (OSError, zlib.error) as err:  # (matplotlib's PDF writer fails in zlib)
        return _fail(_write_failure(err, target))
    if args.view and not _view(Path(args.file)):
        return 1
    if args.web:
        return _serve_web(Path(args.file), args.port, status)
    return status


def _write_failure(err: BaseException, target: str | Path | None) -> str:
    """One line for a failed write: the file (``target`` where the error names none), what
    went wrong; a full disk, say, where matplotlib's zlib gives up mid-file."""
    where = getattr(err, "filename", None) or target or "the output"
    why = getattr(err, "strerror", None) or str(err) or type(err).__name__
    if isinstance(err, zlib.error):  # (the OSError behind it is lost by then)
        why = f"the writer stopped part way, a full disk? (zlib: {why})"
    return f"cannot write {_printable(str(where))}: {why}"


def _printable(text: str, limit: int = 400) -> str:
    """``text`` (a path the user typed, say) with control characters escaped."""
    from se2sim.replay import printable

    return printable(text, limit)


def _output_problem(path: str | None, check_suffix: Callable[[Path], None]) -> str | None:
    """Why ``path`` (an output file, if given) cannot be written as asked, or ``None``;
    ``check_suffix``: the writer's own check of the file's suffix (its ``ValueError``)."""
    if path is None:
        return None
    out = Path(path)
    try:
        check_suffix(out)
    except ValueError as err:
        return str(err)
    if not out.parent.is_dir():
        return f"cannot write {out}: no such folder {out.parent}"
    return None


def _figure_suffix(out: Path) -> None:
    from se2sim import plot

    plot.path_format(out)


def _export_suffix(out: Path) -> None:
    from se2sim import replay

    replay.export_format(out)


def _view(path: Path) -> bool:
    """Open the native viewer on ``path``; ``False`` (and the alternatives printed on
    stderr) where there is no display."""
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
            or sys.platform in ("darwin", "win32")):
        print(f"se2sim: no display here: serve it to a browser with `se2sim replay {path} "
              f"--web`, or copy {path} to a machine with one and run `rerun {path}`",
              file=sys.stderr)
        return False
    subprocess.Popen([sys.executable, "-m", "rerun", str(path)])
    print(f"started the rerun viewer on {path}")
    return True


def _interrupt(_signum: int, _frame: FrameType | None) -> None:
    raise KeyboardInterrupt


def _serve_web(path: Path, port: int | None, status: int) -> int:
    """Serve ``path`` to browsers until Ctrl-C (or SIGTERM); ``status`` is returned then."""
    from se2sim.web_viewer import DEFAULT_PORT, WebViewer

    try:
        viewer = WebViewer(path, DEFAULT_PORT if port is None else port)
    except (OSError, RuntimeError) as err:
        return _fail(f"cannot serve {path}: {err}")
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        with viewer:
            print(f"serving {path} to browsers; open {viewer.url}")
            print(f"  from another machine: {viewer.url_for(socket.gethostname())}")
            print("press Ctrl-C to stop", flush=True)
            try:
                viewer.wait()
            except KeyboardInterrupt:
                print("stopped serving")
                return status
            return _fail(f"rerun stopped serving {path}: {viewer.last_words()}")
    finally:
        signal.signal(signal.SIGTERM, previous)


# -- train, eval, bench ---------------------------------------------------------------------
def cmd_train(args: argparse.Namespace) -> int:
    if args.engine == "rllib" and args.algo != "ppo":
        return _fail(f"--algo {args.algo}: --engine rllib trains ppo only")
    if args.engine == "sb3" and args.env_runners is not None:
        return _fail("--env-runners is for --engine rllib (stable-baselines3 steps "
                     f"{'8 envs' if args.algo == 'ppo' else '1 env'} in this process)")
    try:
        from envs import train, train_rllib
    except ImportError as err:
        return _fail(f"the envs package is not importable ({err})")
    try:  # the id and the engine's extra, before anything is written
        train._check_env_id(args.env_id)
        if args.engine == "rllib":
            train_rllib._rllib()
        else:
            train._sb3()
    except (ValueError, RuntimeError) as err:
        return _fail(str(err))
    problem = _out_folder_problem(Path(args.out))
    if problem:
        return _fail(problem)
    try:
        if args.engine == "rllib":
            result = train_rllib.train(args.env_id, steps=args.steps, seed=args.seed,
                                       out=Path(args.out), eval_every=args.eval_every,
                                       env_runners=args.env_runners or 1)
        else:
            result = train.train(args.env_id, algo=args.algo, steps=args.steps,
                                 seed=args.seed, out=Path(args.out),
                                 eval_every=args.eval_every)
    except (ValueError, RuntimeError) as err:
        return _fail(str(err))
    except OSError as err:
        return _fail(f"cannot write to {args.out}: {err.strerror or err}")
    reached = (f"reached 95% at {result.steps_to_target} steps"
               if result.steps_to_target is not None else "did not reach the target")
    engine = " (rllib)" if args.engine == "rllib" else ""
    print(f"{args.algo}{engine} on {args.env_id}: success {result.final_success:.0%} on "
          f"{len(train.EVAL_SEEDS)} evaluation seeds after {result.curve[-1][0]} steps "
          f"({reached}), {result.wall_seconds:.0f} s")
    side = result.model_path.with_suffix(".json")  # (what was trained, and how)
    _print_outputs([p for p in (result.model_path, side, result.curve_path,
                                result.figure_path, result.recording_path)
                    if p is not None and p.exists()])
    return 0


def cmd_eval(args: argparse.Namespace) -> int:
    try:
        from envs import train, train_rllib
    except ImportError as err:
        return _fail(f"the envs package is not importable ({err})")
    engine = args.engine or ("rllib" if train_rllib.is_checkpoint(args.model) else "sb3")
    try:
        if engine == "rllib":
            if args.algo not in (None, "ppo"):
                return _fail(f"--algo {args.algo}: --engine rllib trains ppo only")
            ev = train_rllib.evaluate(args.model, args.env_id)
        else:
            ev = train.evaluate(args.model, args.env_id, algo=args.algo)
    except (ValueError, RuntimeError) as err:
        return _fail(str(err))
    print(f"{args.model} on {args.env_id}: {ev}")
    return 0


# benchmarks that need more than the extra 'bench' (their peers skip themselves): the extra
# and the modules it brings
BENCH_EXTRAS = {"bench_learn": ("rl", ("stable_baselines3", "torch")),
                "bench_sweep": ("scale", ("ray",))}
BENCH_DIR = Path(__file__).resolve().parent.parent / "benchmarks"  # (in a source checkout)


def cmd_bench(args: argparse.Namespace) -> int:
    """``se2sim bench [NAME ...]``: each benchmark in its own process, in name order; one
    whose extra is missing is skipped, saying which; the failures are named at the end."""
    scripts = {p.stem: p for p in sorted(BENCH_DIR.glob("bench_*.py"))}
    if not scripts:
        return _fail("benchmarks/ is not here: run `se2sim bench` from a source checkout")
    names = [n if n.startswith("bench_") else f"bench_{n}" for n in args.names] or list(scripts)
    unknown = [n for n in names if n not in scripts]
    if unknown:
        return _fail(f"no benchmark {', '.join(unknown)}; there are: "
                     f"{', '.join(n.removeprefix('bench_') for n in scripts)}")
    failed = []
    for name in names:
        extra, modules = BENCH_EXTRAS.get(name, ("", ()))
        missing = [m for m in modules if importlib.util.find_spec(m) is None]
        if missing:
            print(f"== {name}.py: skipped, it needs the extra '{extra}' ({', '.join(missing)} "
                  f"missing): pip install -e '.[{extra}]'", flush=True)
            continue
        print(f"== {name}.py", flush=True)
        done = subprocess.run([sys.executable, str(scripts[name])], check=False)
        if done.returncode:
            failed.append(f"{name}.py (exit code {done.returncode})")
    if failed:
        return _fail(f"failed: {', '.join(failed)}")
    return 0


# -- sweep ------------------------------------------------------------------------------------
def _notice(message: str) -> None:
    """One line on stderr that is not an error (the command goes on)."""
    print(f"se2sim: {_printable(' '.join(message.split()), 2000)}", file=sys.stderr,
          flush=True)


def cmd_sweep(args: argparse.Namespace) -> int:
    """``se2sim sweep SPEC.toml``: the spec checked first, then its episodes on Ray."""
    from se2sim import sweep

    try:
        spec = sweep.load_spec(args.spec)
    except OSError as err:
        return _fail(f"cannot read {args.spec}: {err.strerror or err}")
    except sweep.SpecError as err:
        return _fail(str(err))
    try:
        result = sweep.run_sweep(spec, Path(args.out), address=args.address,
                                 workers=args.workers, resume=args.resume,
                                 record=args.record, notice=_notice)
    except (sweep.SpecError, sweep.StoreError, sweep.SweepError) as err:
        return _fail(str(err))
    except OSError as err:
        return _fail(f"cannot write to {args.out}: {err.strerror or err}")
    table = result.table
    successes = sum(table.column("success").to_pylist())
    print(f"{table.num_rows} episodes in {len(spec.cells())} cells ({result.ran} tasks run, "
          f"{result.skipped} already done), success {successes / max(1, table.num_rows):.1%}, "
          f"{result.wall_s:.1f} s")
    first = Path(args.out) / sweep.recording_name(  # (the first row's, to check one)
        table["cell"][0].as_py(), table["episode"][0].as_py()) if table.num_rows else None
    _print_outputs([Path(args.out) / "results", result.summary]
                   + ([first] if args.record and first and first.is_file() else []))
    return 0


# -- the parser -------------------------------------------------------------------------------
def _add_format(p: argparse.ArgumentParser) -> None:
    p.add_argument("--format", type=_figure_format, default="png", metavar="png|pdf|svg",
                   help="file format of the figures (default: png)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="se2sim", description=DESCRIPTION, epilog=EXAMPLES)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND",
                                parser_class=_Parser)
    demo = sub.add_parser("demo", help="run the lecture scenarios into logs/",
                          description="Run body_vs_world, camera and walls: figures and "
                                      "recordings.")
    demo.add_argument("--out", metavar="DIR", default="logs",
                      help="output folder, created if missing (default: logs)")
    _add_format(demo)
    demo.set_defaults(func=cmd_demo)
    sub.add_parser("list", help="name every scenario with its description",
                   description="Name every scenario with its description.").set_defaults(
        func=cmd_list)
    run = sub.add_parser("run", help="run one scenario", epilog_factory=_scenario_table,
                         description="Run one scenario: its figure, and its recording (.rrd) "
                                     "unless --no-record.")
    run.add_argument("name", metavar="NAME", help="the scenario (listed below)")
    run.add_argument("--out", metavar="DIR", default="logs",
                     help="output folder, created if missing (default: logs)")
    run.add_argument("--no-record", action="store_true", help="write the figure only")
    _add_format(run)
    run.add_argument("--seed", metavar="N", type=_seed, default=None,
                     help="random seed (≥ 0), for the scenarios that draw at random")
    run.add_argument("--config", metavar="TOML", default=None,
                     help="run in the world of this WorldConfig file (WorldConfig.to_file "
                          "writes one), for the scenarios that take a world")
    run.set_defaults(func=cmd_run)
    rp = sub.add_parser("replay", help="summarise, check, export, plot or view a recording",
                        description="Summarise a recording, and check, export, plot or view "
                                    "it.")
    rp.add_argument("file", metavar="FILE", help="a .rrd recording")
    rp.add_argument("--check", action="store_true",
                    help="re-simulate and compare bit for bit (exit 1 on a divergence that a "
                         "changed contact model does not explain)")
    rp.add_argument("--export", metavar="OUT", help="write poses and commands to .csv or .npz")
    rp.add_argument("--plot", metavar="OUT",
                    help="draw the trajectory with its frames into a .png, .pdf or .svg")
    viewers = rp.add_mutually_exclusive_group()
    viewers.add_argument("--view", action="store_true", help="open the native rerun viewer")
    viewers.add_argument("--web", action="store_true",
                         help="serve it to browsers through rerun's web viewer until Ctrl-C")
    rp.add_argument("--port", metavar="N", type=_port, default=None,
                    help="the web viewer's HTTP port (default: 9090)")
    rp.set_defaults(func=cmd_replay)
    tr = sub.add_parser("train", help="train an agent on an env (extra 'rl', or 'rllib')",
                        description="Train an agent on an env: stable-baselines3 (extra 'rl') "
                                    "or RLlib on Ray (extra 'rllib', in its own venv).")
    tr.add_argument("env_id", help="e.g. se2sim/PoseReach-v0 (see envs.PRESETS)")
    tr.add_argument("--algo", choices=("ppo", "sac"), default="ppo",
                    help="stable-baselines3's PPO (default) or SAC (rllib: ppo)")
    tr.add_argument("--engine", choices=("sb3", "rllib"), default="sb3",
                    help="stable-baselines3 in this process (default) or RLlib's PPO on a "
                         "local Ray")
    tr.add_argument("--env-runners", metavar="K", type=_positive, default=None,
                    help="rllib: EnvRunner actors sampling at once, 8 envs each (default 1; "
                         "the local Ray gets K + 1 CPUs)")
    tr.add_argument("--steps", type=_positive, default=60_000,
                    help="env steps (default 60000; each evaluation interval is rounded up "
                         "to whole rollouts: 2048 steps for PPO)")
    tr.add_argument("--seed", type=_seed, default=0, help="training seed (≥ 0, default 0)")
    tr.add_argument("--eval-every", type=_positive, default=4096,
                    help="env steps between evaluations on the 100 seeds (default 4096)")
    tr.add_argument("--out", metavar="DIR", default="logs",
                    help="output folder (default: logs)")
    tr.set_defaults(func=cmd_train)
    ev = sub.add_parser("eval", help="evaluate a saved model on the 100 evaluation seeds",
                        description="Evaluate a saved model on the 100 evaluation seeds.")
    ev.add_argument("model", help="a .zip written by se2sim train, or the checkpoint folder "
                                  "of se2sim train --engine rllib")
    ev.add_argument("env_id", help="the id the model was trained on, e.g. se2sim/PoseReach-v0")
    ev.add_argument("--algo", choices=("ppo", "sac"), default=None,
                    help="only for a model without its .json side file")
    ev.add_argument("--engine", choices=("sb3", "rllib"), default=None,
                    help="default: rllib for an RLlib checkpoint folder, else sb3")
    ev.set_defaults(func=cmd_eval)
    bench = sub.add_parser("bench", help="run the benchmarks (source checkout)",
                           description="Run the benchmarks (source checkout, extra 'bench'; "
                                       "bench_learn needs 'rl' and bench_sweep 'scale', and "
                                       "are skipped without them).")
    bench.add_argument("names", nargs="*", metavar="NAME",
                       help="which ones, e.g. se3 world (default: all)")
    bench.set_defaults(func=cmd_bench)
    sw = sub.add_parser("sweep", help="run a sweep of episodes on Ray (extra 'scale')",
                        description="Run the episodes of a sweep spec (TOML) on Ray: a local "
                                    "Ray, or the cluster at --address. Results go to "
                                    "DIR/results (Parquet, one file per task) with "
                                    "DIR/summary.png.")
    sw.add_argument("spec", metavar="SPEC.toml", help="the sweep spec, e.g. "
                    "scenarios/sweeps/arena_size.toml")
    sw.add_argument("--address", metavar="ADDR", default=None,
                    help="a running Ray cluster (default: start a local Ray)")
    sw.add_argument("--out", metavar="DIR", default="logs/sweep",
                    help="output folder (default: logs/sweep)")
    sw.add_argument("--resume", action="store_true",
                    help="run only the tasks whose results are not in DIR yet")
    sw.add_argument("--workers", metavar="N", type=_positive, default=None,
                    help="tasks at once (and a local Ray's CPUs; default: all CPUs)")
    sw.add_argument("--record", action="store_true",
                    help="also record each episode run now to DIR/recordings/c<cell:07d>/"
                         "e<episode:06d>.rrd (the row's cell and episode; se2sim replay "
                         "--check re-runs one); the rows stay the same. Costs ~35 ms and ~215 kB "
                         "per episode, ~13× an episode's own time: the 1400 episodes of "
                         "scenarios/sweeps/arena_size.toml take 49 s instead of 3.7 s on 2 "
                         "workers, and 302 MB")
    sw.set_defaults(func=cmd_sweep)
    return parser


def entry(argv: Sequence[str] | None = None) -> int:
    """The ``se2sim`` command (and ``python -m se2sim``): ``main``, then Ctrl-C ignored for
    the rest of the process's life, while the interpreter shuts down (recordings closed,
    the reader process stopped), so that an interrupt landing then cannot end the command
    by the signal after it has done its work and set its exit status."""
    status = main(argv)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    return status


def main(argv: Sequence[str] | None = None) -> int:
    # rerun's own log (its Rust side, coloured) would add lines to our one-line errors,
    # e.g. "WARN re_sdk::log_sink: Dropping data" after a full disk: errors only, unless
    # the user asks for more with RUST_LOG
    os.environ.setdefault("RUST_LOG", "error")
    args = build_parser().parse_args(argv)
    try:
        status = int(args.func(args))
        sys.stdout.flush()
        return status
    except KeyboardInterrupt:
        return _fail("interrupted")
    except BrokenPipeError:  # the reader went away (`se2sim ... | head`): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
