"""How fast PPO and SAC learn each env: env steps and wall seconds to ≥ 95% success on the
100 evaluation seeds (issue 9, acceptance 5).

For every id of ``envs.PRESETS`` and each algorithm, ``envs.train.train`` runs with the
hyperparameters of ``envs.train.HYPERPARAMETERS`` for each training seed, each in its own
fresh process (``--worker``), one torch thread, and stops at the first evaluation (every
``--eval-every`` env steps: that is the resolution of "steps to 95%") at or above 95%, or
at the step budget. Reported per id and algorithm: the median over the training seeds of
the env steps and of the wall seconds to 95% (a seed that never gets there counts as the
budget and is marked ``>``), and each seed's value. Wall time is one process on one core
(torch limited to one thread; the machine has 2 shared cores, and ``--jobs 2`` runs two
workers at once, each still on one core).

Goals for ``se2sim/PoseReach-v0``: PPO ≤ 60 k env steps, SAC ≤ 25 k.

``--engine rllib`` (extra ``rllib``, in its own venv) runs RLlib's PPO instead
(``envs.train_rllib``, ``--env-runners`` EnvRunner actors, one local Learner, a local Ray
started per run): the same evaluations, and each run's whole wall time besides (Ray's
start-up, the evaluations and checkpoints included).

Results go to ``--out`` (default ``logs/bench_learn/``): one JSON per run, written when it
ends (a rerun skips the runs already there: ``--fresh`` to redo them), and the learning
curves' CSVs.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

GOALS = {("se2sim/PoseReach-v0", "ppo"): 60_000, ("se2sim/PoseReach-v0", "sac"): 25_000}
BUDGET = {"ppo": 300_000, "sac": 60_000}
EVAL_EVERY = {"ppo": 4096, "sac": 2048}
TARGET = 0.95


def run_worker(env_id: str, algo: str, seed: int, budget: int, eval_every: int,
               out: Path, engine: str = "sb3", env_runners: int = 1) -> None:
    tic = time.perf_counter()
    if engine == "rllib":
        from envs import train_rllib

        result = train_rllib.train(env_id, steps=budget, seed=seed, out=out,
                                   eval_every=eval_every, target=TARGET, stop_at_target=True,
                                   progress=False, record=False, figure=False,
                                   env_runners=env_runners)
    else:
        from envs.train import train

        result = train(env_id, algo, steps=budget, seed=seed, out=out, eval_every=eval_every,
                       target=TARGET, stop_at_target=True, progress=False, record=False,
                       figure=False)
    total = time.perf_counter() - tic
    to_target = next((k for k, (_, rate) in enumerate(result.curve) if rate >= TARGET), None)
    print(json.dumps({
        "env_id": env_id, "algo": algo, "seed": seed, "budget": budget,
        "steps_to_target": result.steps_to_target,
        "wall_to_target": None if to_target is None else result.learn_seconds[to_target],
        "final_success": result.final_success, "curve": result.curve,
        "engine": engine, "total_wall": total,
    }))


def _result_path(out: Path, env_id: str, algo: str, seed: int, engine: str = "sb3") -> Path:
    tag = "" if engine == "sb3" else f"-{engine}"
    return out / f"{env_id.split('/')[-1]}-{algo}{tag}-s{seed}.result.json"


def spawn(env_id: str, algo: str, seed: int, args: argparse.Namespace) -> dict:
    path = _result_path(args.out, env_id, algo, seed, args.engine)
    if path.is_file() and not args.fresh:
        return json.loads(path.read_text())
    cmd = [sys.executable, __file__, "--worker", env_id, algo, str(seed),
           "--budget", str(args.budget or BUDGET[algo]),
           "--eval-every", str(args.eval_every or EVAL_EVERY[algo]), "--out", str(args.out),
           "--engine", args.engine, "--env-runners", str(args.env_runners)]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode:
        raise RuntimeError(f"{env_id} {algo} seed {seed} failed:\n{done.stderr[-2000:]}")
    result = json.loads(done.stdout.strip().splitlines()[-1])
    path.write_text(json.dumps(result))
    return result


def table(results: list[dict]) -> str:
    rows = ["| id | algo | env steps to 95% (median) | per seed | wall s to 95% (median) "
            "| per seed | goal |", "| --- | --- | --- | --- | --- | --- | --- |"]
    keys = sorted({(r["env_id"], r["algo"], _engine(r)) for r in results})
    for env_id, algo, engine in keys:
        runs = sorted((r for r in results if (r["env_id"], r["algo"], _engine(r))
                       == (env_id, algo, engine)), key=lambda r: r["seed"])
        steps = [r["steps_to_target"] if r["steps_to_target"] is not None else r["budget"]
                 for r in runs]
        walls = [r["wall_to_target"] for r in runs if r["wall_to_target"] is not None]
        missed = sum(r["steps_to_target"] is None for r in runs)
        median = statistics.median(steps)
        mark = ">" if missed > len(runs) / 2 else ""
        per_seed = ", ".join(f"{'>' if r['steps_to_target'] is None else ''}{s / 1000:.1f}k"
                             for r, s in zip(runs, steps, strict=True))
        wall = f"{statistics.median(walls):.0f}" if walls else "—"
        wall_seeds = ", ".join(f"{w:.0f}" for w in walls)
        goal = GOALS.get((env_id, algo))
        verdict = "" if goal is None else (
            f"≤ {goal / 1000:.0f}k: {'met' if not mark and median <= goal else 'NOT MET'}")
        rows.append(f"| {env_id} | {_label(runs[0])} | {mark}{median / 1000:.1f}k | {per_seed} "
                    f"| {wall} | {wall_seeds} | {verdict} |")
    return "\n".join(rows)


def _engine(result: dict) -> str:
    return str(result.get("engine", "sb3"))


def _label(result: dict) -> str:
    return result["algo"].upper() + (" (RLlib)" if _engine(result) == "rllib" else "")


def curves(results: list[dict], out: Path) -> list[Path]:
    """One learning-curve PNG per id under ``out``: every run of it, success against env
    steps."""
    from se2sim import plot

    paths = []
    for env_id in sorted({r["env_id"] for r in results}):
        runs = sorted((r for r in results if r["env_id"] == env_id),
                      key=lambda r: (r["algo"], r["seed"]))
        lines = {f"{_label(r)} seed {r['seed']}": [tuple(p) for p in r["curve"]]
                 for r in runs}
        tag = "".join(sorted({f"-{_engine(r)}" for r in runs} - {"-sb3"}))
        paths.append(plot.learning_curve(
            lines, out / f"curves-{env_id.split('/')[-1]}{tag}.png", target=TARGET,
            title=f"{env_id}: success on the 100 evaluation seeds (stops at 95%)"))
    return paths


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--worker", nargs=3, metavar=("ENV_ID", "ALGO", "SEED"))
    parser.add_argument("--ids", nargs="*", default=None, help="default: every preset")
    parser.add_argument("--algos", nargs="*", default=None,
                        help="default: ppo and sac (rllib: ppo, its only one here)")
    parser.add_argument("--seeds", type=int, default=3, help="training seeds 0..N-1")
    parser.add_argument("--budget", type=int, default=None,
                        help=f"env steps per run (default {BUDGET})")
    parser.add_argument("--eval-every", type=int, default=None,
                        help=f"env steps between evaluations (default {EVAL_EVERY})")
    parser.add_argument("--jobs", type=int, default=1, help="runs at once (one core each)")
    parser.add_argument("--out", type=Path, default=Path("logs/bench_learn"))
    parser.add_argument("--fresh", action="store_true", help="redo runs already on disk")
    parser.add_argument("--engine", choices=("sb3", "rllib"), default="sb3",
                        help="stable-baselines3 (default) or RLlib (PPO only; extra rllib)")
    parser.add_argument("--env-runners", type=int, default=1, help="rllib: EnvRunner actors")
    args = parser.parse_args()
    if args.algos is None:
        args.algos = ["ppo"] if args.engine == "rllib" else ["ppo", "sac"]
    if args.engine == "rllib" and args.algos != ["ppo"]:
        parser.error("--engine rllib runs PPO only: --algos ppo")
    args.out.mkdir(parents=True, exist_ok=True)
    if args.worker:
        env_id, algo, seed = args.worker
        run_worker(env_id, algo, int(seed), args.budget, args.eval_every, args.out,
                   args.engine, args.env_runners)
        return
    import envs

    ids = args.ids or list(envs.PRESETS)
    runs = [(env_id, algo, seed) for env_id in ids for algo in args.algos
            for seed in range(args.seeds)]
    start = time.perf_counter()
    results: list[dict] = []
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for result in pool.map(lambda run: spawn(*run, args), runs):
            results.append(result)
            steps = result["steps_to_target"]
            print(f"  {result['env_id']} {result['algo']} seed {result['seed']}: "
                  f"{'no 95% within ' + str(result['budget']) if steps is None else steps} "
                  f"steps, final {result['final_success']:.0%}, "
                  f"{result.get('total_wall', float('nan')):.0f} s in all", flush=True)
    print(f"\nsteps to {TARGET:.0%} success on the 100 evaluation seeds (median of "
          f"{args.seeds} training seeds; resolution: the evaluation interval "
          f"{args.eval_every or EVAL_EVERY}; wall seconds "
          + ("learning, on one core" if args.engine == "sb3" else
             f"learning, {args.env_runners} EnvRunner(s) and the driver's Learner")
          + f", {args.jobs} at once)")
    print(table(results))
    if args.engine == "rllib":
        totals = [r["total_wall"] for r in results]
        print(f"whole runs (Ray's start-up, evaluations and checkpoints included): median "
              f"{statistics.median(totals):.0f} s ({', '.join(f'{t:.0f}' for t in totals)})")
    for path in curves(results, args.out):
        print(f"  wrote {path}")
    print(f"total {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
