"""Learning benchmark: every registered task, PPO, SAC and TD3 over seeds, beside baselines.

    contractile-gym benchmark [--out docs] [--runs runs/benchmark] [--tasks ID,...]
                              [--algos ppo,sac,td3] [--ppo-steps N] [--sac-steps N]
                              [--td3-steps N] [--ppo-seeds N] [--off-policy-seeds N]
                              [--eval-episodes 10] [--jobs N] [--report-only]

PPO runs on every task of the registry, SAC and TD3 on the tasks that say so
(``Task.off_policy_benchmark``); hyperparameters are the zoo-format entries of
``configs/zoo/<algo>.yml`` (the task's own, else ``default``), budgets the options.  Each
trained seed is evaluated on ``--eval-episodes`` deterministic episodes with seeds
``EVAL_SEED + i``; so are the baselines: random actions, zero action, and the paper's
gaits tuned on the task (its ``Task.baselines``).  Reported per task and
agent: return (mean +- std over seeds; over episodes for a baseline), the task's metric
(``Task.metric``), cost of transport, training wall time and
steps per second.  Writes ``OUT/benchmark.json``, ``OUT/benchmark.md`` and one learning
curve per task, ``OUT/benchmark/<task>.png`` (mean return of the last 10 episodes against
env steps, mean +- std band over seeds).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import platform
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np
from contractile_gym.agents.agent_config import ALGOS

from contractile_gym.cli_args import UsageError, check_parent, path_arg, positive_int
from contractile_gym.commands import add_parser
from contractile_gym.threads import add_threads_argument, available_threads, set_threads

OFF_POLICY = ("sac", "td3")
DEFAULT_STEPS = {"ppo": 200_000, "sac": 10_000, "td3": 10_000}
DEFAULT_SEEDS = {"ppo": 3, "sac": 2, "td3": 2}
EVAL_SEED = 1000  # evaluation episodes use seeds EVAL_SEED + i (training uses 0, 1, ...)
CURVE_WINDOW = 10  # episodes in the running mean of a learning curve
CURVE_POINTS = 50
MAX_STEPS = 100_000_000  # a budget above this is a typo, not a benchmark


@dataclass(frozen=True)
class Job:
    """One training run of the benchmark (picklable: jobs run in worker processes)."""

    env_id: str
    algo: str
    seed: int
    timesteps: int
    run_dir: str
    eval_episodes: int
    eval_max_steps: int | None
    threads: int


# ----------------------------------------------------------------------------- plan


def benchmark_tasks(env_ids: Sequence[str] | None = None) -> list[str]:
    """The env ids to benchmark: ``env_ids`` (checked) or every registered task."""
    from contractile_gym.envs.registry import TASKS, register_builtin_tasks

    register_builtin_tasks()
    if env_ids is None:
        return sorted(TASKS)
    unknown = [e for e in env_ids if e not in TASKS]
    if unknown:
        raise UsageError(f"--tasks: {unknown[0]!r} is not a registered task (choose from "
                         f"{', '.join(sorted(TASKS))})")
    return list(env_ids)


def plan_jobs(env_ids: Sequence[str], algos: Sequence[str], seeds: dict[str, int],
              steps: dict[str, int], runs: Path, eval_episodes: int = 10,
              eval_max_steps: int | None = None, threads: int = 1) -> list[Job]:
    """Every (task, algo, seed) run: PPO on each task, SAC/TD3 on those whose
    ``Task.off_policy_benchmark`` is set."""
    from contractile_gym.envs.registry import get_task

    jobs = []
    for env_id in env_ids:
        task = get_task(env_id)
        for algo in algos:
            if algo in OFF_POLICY and not task.off_policy_benchmark:
                continue
            for seed in range(seeds[algo]):
                jobs.append(Job(env_id, algo, seed, steps[algo],
                                str(runs / task.name / f"{algo}_seed{seed}"), eval_episodes,
                                eval_max_steps, threads))
    return jobs


def fit_budget(cfg: Any, timesteps: int) -> Any:
    """``cfg`` with ``timesteps``; a budget below one PPO rollout shortens the rollout, one
    below the off-policy warm-up shortens the warm-up (to half the budget), so that a short
    benchmark still learns from what it collects."""
    from contractile_gym.agents.agent_config import fit_ppo_batch, parse_agent_config

    data = cfg.to_dict()
    data["total_timesteps"] = timesteps
    params = data.get(cfg.algo, {})
    if cfg.algo == "ppo" and "n_steps" in params:
        n_steps = max(min(params["n_steps"], timesteps // cfg.n_envs), 2)
        if n_steps != params["n_steps"]:
            params["n_steps"] = n_steps
            params["batch_size"] = fit_ppo_batch(params.get("batch_size", 64),
                                                 n_steps * cfg.n_envs)
    elif cfg.algo in OFF_POLICY:
        params["learning_starts"] = min(params.get("learning_starts", 100), timesteps // 2)
    return parse_agent_config(data)


# ----------------------------------------------------------------------------- runs


def _finite_mean(values: Sequence[float]) -> float | None:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.mean(finite)) if finite else None


def evaluate_agent(make_policy: Callable[[Any], Any], env_id: str, env_kwargs: dict[str, Any],
              episodes: int, max_steps: int | None, normalizer: Any, label: str
              ) -> dict[str, Any]:
    """Per-episode returns, task metric and cost of transport of one policy."""
    from contractile_gym.agents.episodes import evaluate_policy

    from contractile_gym.envs.registry import get_task

    res = evaluate_policy(make_policy, env_id, env_kwargs, episodes, EVAL_SEED, max_steps,
                          normalizer, label=label, task_metric=get_task(env_id).metric)
    returns = [e.episode_return for e in res.episodes]
    cot = [e.cost_of_transport for e in res.episodes]
    return {"returns": returns, "task_metric": res.task_metric, "costs_of_transport": cot,
            "return_mean": float(np.mean(returns)),
            "metric_mean": float(np.mean(res.task_metric)) if res.task_metric else None,
            "cost_of_transport": _finite_mean(cot)}


def run_job(job: Job) -> dict[str, Any]:
    """Train one seed (our trainer, the zoo entry's hyperparameters) and evaluate it."""
    from contractile_gym.agents.loading import load_agent
    from contractile_gym.agents.train import train
    from contractile_gym.agents.zoo import load_zoo_config

    set_threads(job.threads)
    cfg = fit_budget(load_zoo_config(job.algo, job.env_id, seed=job.seed), job.timesteps)
    run_dir = train(cfg, job.run_dir, progress=False)
    summary = json.loads((run_dir / "summary.json").read_text())
    make_policy, env_id, env_kwargs, normalizer, label = load_agent(str(run_dir))
    ev = evaluate_agent(make_policy, env_id, env_kwargs, job.eval_episodes, job.eval_max_steps,
                   normalizer, label)
    return {**asdict(job), **ev, "timesteps_trained": summary["timesteps"],
            "wall_time_s": summary["wall_time_s"], "steps_per_s": summary["timesteps_per_s"],
            "curve": learning_curve(run_dir / "monitor.csv", job.timesteps)}


def scripted_baselines(env_id: str) -> list[str]:
    """The scripted gaits of ``env_id`` (``baseline:NAME`` specs) tuned on it: its
    ``Task.baselines`` but the paper's own values."""
    from contractile_gym.envs.registry import get_task

    return [f"baseline:{name}" for name in get_task(env_id).tuned_baselines]


def run_baselines(env_id: str, episodes: int, max_steps: int | None) -> dict[str, Any]:
    """Random, zero-action and scripted baselines of one task, on the evaluation seeds."""
    from contractile_gym.agents.baselines import RandomPolicy, ZeroPolicy
    from contractile_gym.agents.loading import load_agent

    out = {"random": evaluate_agent(lambda env: RandomPolicy(env, EVAL_SEED), env_id, {},
                                    episodes, max_steps, None, "random"),
           "zero": evaluate_agent(ZeroPolicy, env_id, {}, episodes, max_steps, None, "zero")}
    for spec in scripted_baselines(env_id):
        make_policy, _, env_kwargs, _, label = load_agent(spec, env_id)
        out[spec.split(":", 1)[1]] = evaluate_agent(make_policy, env_id, env_kwargs, episodes,
                                                    max_steps, None, label)
    return out


# ----------------------------------------------------------------------------- curves


def learning_curve(monitor_csv: Path, timesteps: int) -> dict[str, list[float]]:
    """The running mean of the last ``CURVE_WINDOW`` episode returns against env steps
    (the steps of the finished episodes), on a grid of ``CURVE_POINTS`` up to
    ``timesteps``; NaN before the first episode ends."""
    returns, lengths = [], []
    with open(monitor_csv, newline="") as f:
        rows = csv.DictReader(line for line in f if not line.startswith("#"))
        for row in rows:
            returns.append(float(row["r"]))
            lengths.append(int(row["l"]))
    grid = np.linspace(0, timesteps, CURVE_POINTS + 1)[1:]
    if not returns:
        return {"steps": grid.tolist(), "return": [math.nan] * len(grid)}
    ends = np.cumsum(lengths)
    smooth = np.array([np.mean(returns[max(0, i + 1 - CURVE_WINDOW):i + 1])
                       for i in range(len(returns))])
    idx = np.searchsorted(ends, grid, side="right") - 1  # last episode finished by then
    values = np.where(idx >= 0, smooth[np.clip(idx, 0, None)], np.nan)
    return {"steps": grid.tolist(), "return": values.tolist()}


def plot_task_curves(env_id: str, runs: list[dict[str, Any]], baselines: dict[str, Any],
                     out: Path) -> Path:
    """One PNG: each algorithm's curve (mean over seeds, band +- std) and the baselines'
    mean returns as dashed lines."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import EngFormatter

    fig = Figure(figsize=(6, 3.6), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    for algo in ALGOS:
        curves = [r["curve"] for r in runs if r["algo"] == algo]
        if not curves:
            continue
        steps = np.array(curves[0]["steps"])
        values = np.array([c["return"] for c in curves])
        with warnings.catch_warnings():  # all-NaN columns: before the first episode
            warnings.simplefilter("ignore", RuntimeWarning)
            mean, std = np.nanmean(values, axis=0), np.nanstd(values, axis=0)
        line, = ax.plot(steps, mean, label=f"{algo} ({len(curves)} seeds)")
        ax.fill_between(steps, mean - std, mean + std, color=line.get_color(), alpha=0.25)
    if runs:
        ax.set_xlim(0, max(r["timesteps"] for r in runs))
    if not any(math.isfinite(v) for r in runs for v in r["curve"]["return"]):
        ax.text(0.5, 0.5, "no training episode has finished", ha="center", va="center",
                transform=ax.transAxes, fontsize=9, color="0.3")
    for i, (name, b) in enumerate(baselines.items()):
        ax.axhline(b["return_mean"], ls="--", lw=0.8, color=f"C{i + 3}", label=name)
    ax.xaxis.set_major_formatter(EngFormatter())
    ax.set_xlabel("env steps")
    ax.set_ylabel(f"return (mean of last {CURVE_WINDOW} episodes)")
    ax.set_title(env_id, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    return out


# ----------------------------------------------------------------------------- summary


def _stats(values: Sequence[float | None]) -> dict[str, float] | None:
    vals = [v for v in values if v is not None and math.isfinite(v)]
    if not vals:
        return None
    return {"mean": float(np.mean(vals)), "std": float(np.std(vals)), "n": len(vals)}


def summarize(env_id: str, runs: list[dict[str, Any]], baselines: dict[str, Any]
              ) -> dict[str, Any]:
    """A task's results: learned agents over seeds, baselines over episodes."""
    from contractile_gym.envs.registry import get_task

    task = get_task(env_id)
    metric = task.metric
    agents: dict[str, Any] = {}
    for algo in ALGOS:
        mine = [r for r in runs if r["algo"] == algo]
        if not mine:
            continue
        wall = sum(r["wall_time_s"] for r in mine)
        steps = sum(r["timesteps_trained"] for r in mine)
        agents[algo] = {
            "kind": "learned", "seeds": len(mine), "timesteps": mine[0]["timesteps"],
            "return": _stats([r["return_mean"] for r in mine]),
            "metric": _stats([r["metric_mean"] for r in mine]),
            "cost_of_transport": _stats([r["cost_of_transport"] for r in mine]),
            "wall_time_s": wall / len(mine), "steps_per_s": steps / wall,
            "wall_s_per_10k_steps": 1e4 * wall / steps,
            "per_seed": [{k: r[k] for k in ("seed", "return_mean", "metric_mean",
                                            "cost_of_transport", "wall_time_s",
                                            "steps_per_s", "run_dir")} for r in mine]}
    for name, b in baselines.items():
        agents[name] = {"kind": "baseline", "episodes": len(b["returns"]),
                        "return": _stats(b["returns"]),
                        "metric": _stats(b["task_metric"] or []),
                        "cost_of_transport": _stats(b["costs_of_transport"])}
    return {"task": task.name,
            "metric": None if metric is None else {"name": metric.name, "unit": metric.unit,
                                                   "what": metric.what,
                                                   "higher_is_better": metric.higher_is_better},
            "agents": agents, "suggested_reward_threshold": suggest_reward_threshold(agents)}


def ceil_2g(value: float) -> float:
    """``value`` rounded up (towards +inf) at two significant digits."""
    if value == 0.0 or not math.isfinite(value):
        return value
    unit = 10.0 ** (math.floor(math.log10(abs(value))) - 1)
    return float(f"{math.ceil(value / unit - 1e-9) * unit:.2g}")


def suggest_reward_threshold(agents: dict[str, Any]) -> float | None:
    """The return at which a task counts as solved: the higher of the level the best
    algorithm's seeds reach at the benchmark's budget (its mean return minus its std over
    seeds) and the best baseline's mean return, rounded up at two significant digits.  So
    no baseline solves a task, and an agent that solves it matches the best algorithm."""
    levels = [a["return"]["mean"] - a["return"]["std"] for a in agents.values()
              if a["kind"] == "learned" and a["return"]]
    if not levels:
        return None
    levels += [a["return"]["mean"] for a in agents.values()
               if a["kind"] == "baseline" and a["return"]]
    return ceil_2g(max(levels))


def _fmt(stats: dict[str, float] | None, digits: int = 3) -> str:
    if stats is None:
        return "–"
    return f"{stats['mean']:.{digits}g} ± {stats['std']:.2g}"


def overview(results: dict[str, Any]) -> list[str]:
    """One row per task: each learned agent's and baseline's mean return, the threshold."""
    learned = [a for a in ALGOS if any(a in t["agents"] for t in results["tasks"].values())]
    lines = ["| task | " + " | ".join(learned) + " | random | zero | scripted | threshold |",
             "|---" * (len(learned) + 5) + "|"]
    for env_id, t in results["tasks"].items():
        agents = t["agents"]
        scripted = [n for n, a in agents.items()
                    if a["kind"] == "baseline" and n not in ("random", "zero")]
        cells = [_fmt(agents[a]["return"]) if a in agents else "–" for a in learned]
        cells += [_fmt(agents[n]["return"]) if n in agents else "–" for n in ("random", "zero")]
        cells.append(", ".join(f"{_fmt(agents[n]['return'])} ({n})" for n in scripted) or "–")
        threshold = t["suggested_reward_threshold"]
        cells.append("–" if threshold is None else f"{threshold:g}")
        lines.append(f"| {env_id} | " + " | ".join(cells) + " |")
    return [*lines, "", "Return, mean ± std (over seeds for a learned agent, over episodes for "
            "a baseline); the threshold is the suggested `reward_threshold` (below).", ""]


def markdown(results: dict[str, Any], curve_dir: str) -> str:
    """The benchmark as a markdown page: settings, one table per task, its curves."""
    s = results["settings"]
    lines = [
        "# Learning benchmark", "",
        "Produced by `contractile-gym benchmark` (`agents/benchmark.py`); rerun it to "
        "update this page, `benchmark.json` beside it holds every number.", "",
        f"Budgets (env steps per seed): {', '.join(f'{a} {n:,}' for a, n in s['steps'].items())}"
        f"; seeds: {', '.join(f'{a} {n}' for a, n in s['seeds'].items())}. "
        f"Hyperparameters: `configs/zoo/<algo>.yml`. Each seed is evaluated on "
        f"{s['eval_episodes']} deterministic episodes (seeds {EVAL_SEED}+i); a learned "
        "agent's figures are mean ± std over seeds of the per-seed means, a baseline's over "
        "episodes. Cost of transport: positive actuator work / (weight × |distance|). "
        f"Wall time is training only, per seed, on {s['cores']} cores ({s['jobs']} "
        f"job(s) at once, {s['threads']} thread(s) each); run on {s['date']} in "
        f"{s['wall_time_s'] / 60:.1f} min.", ""]
    lines += overview(results)
    for env_id, t in results["tasks"].items():
        m = t["metric"]
        metric_head = f"{m['name']} ({m['unit']})" if m else "task metric"
        lines += [f"## {env_id}", ""]
        if m:
            lines += [f"Task metric: {m['what']} ({m['unit']}"
                      + ("" if m["higher_is_better"] else ", lower is better") + ").", ""]
        lines += [f"| agent | runs | return | {metric_head} | cost of transport | "
                  "train wall (s) | steps/s |", "|---|---|---|---|---|---|---|"]
        for name, a in t["agents"].items():
            if a["kind"] == "learned":
                runs = (f"{a['seeds']} seed{'s' if a['seeds'] != 1 else ''} × "
                        f"{a['timesteps']:,} steps")
                wall, rate = f"{a['wall_time_s']:.0f}", f"{a['steps_per_s']:.0f}"
            else:
                runs, wall, rate = f"{a['episodes']} episodes", "–", "–"
            lines.append(f"| {name} | {runs} | {_fmt(a['return'])} | {_fmt(a['metric'])} | "
                         f"{_fmt(a['cost_of_transport'])} | {wall} | {rate} |")
        if t["suggested_reward_threshold"] is not None:
            lines += ["", f"Suggested `reward_threshold`: {t['suggested_reward_threshold']:g} "
                      "(the higher of the best algorithm's mean return minus its std over "
                      "seeds and the best baseline's mean return, rounded up at 2 "
                      "significant digits)."]
        lines += ["", f"![{env_id}]({curve_dir}/{t['task']}.png)", ""]
    return "\n".join(lines)


# ----------------------------------------------------------------------------- driver


def run_benchmark(jobs: list[Job], env_ids: Sequence[str], out: Path, n_jobs: int = 1,
                  settings: dict[str, Any] | None = None,
                  log: Callable[[str], None] = lambda m: print(m, file=sys.stderr, flush=True)
                  ) -> dict[str, Any]:
    """Run ``jobs`` (``n_jobs`` at a time) and the baselines; write JSON, markdown, PNGs."""
    start = time.perf_counter()
    results: list[dict[str, Any]] = []
    if n_jobs > 1:
        import multiprocessing

        # spawn: numba's and torch's thread pools do not survive a fork
        with ProcessPoolExecutor(n_jobs, mp_context=multiprocessing.get_context("spawn")) as ex:
            for r in ex.map(run_job, jobs):
                log(f"{r['env_id']} {r['algo']} seed {r['seed']}: return "
                    f"{r['return_mean']:.3g}, {r['steps_per_s']:.0f} steps/s")
                results.append(r)
    else:
        for job in jobs:
            r = run_job(job)
            log(f"{r['env_id']} {r['algo']} seed {r['seed']}: return {r['return_mean']:.3g}, "
                f"{r['steps_per_s']:.0f} steps/s")
            results.append(r)
    episodes = jobs[0].eval_episodes if jobs else 10
    max_steps = jobs[0].eval_max_steps if jobs else None
    curve_dir = "benchmark"
    tasks = {}
    for env_id in env_ids:
        log(f"{env_id}: baselines")
        base = run_baselines(env_id, episodes, max_steps)
        mine = [r for r in results if r["env_id"] == env_id]
        tasks[env_id] = summarize(env_id, mine, base)
        plot_task_curves(env_id, mine, base, out / curve_dir / f"{tasks[env_id]['task']}.png")
    doc = {"settings": {**(settings or {}), "wall_time_s": time.perf_counter() - start},
           "tasks": tasks}
    out.mkdir(parents=True, exist_ok=True)
    (out / "benchmark.json").write_text(json.dumps(_json_safe(doc), indent=2))
    (out / "benchmark.md").write_text(markdown(doc, curve_dir))
    return doc


def rewrite_report(out: Path) -> dict[str, Any]:
    """Re-derive the thresholds and rewrite ``out/benchmark.md`` from ``out/benchmark.json``
    (after a change of the report's rules or layout; trains and evaluates nothing)."""
    path = out / "benchmark.json"
    if not path.is_file():
        raise UsageError(f"--report-only: no {path} to rewrite the report from")
    try:
        doc = json.loads(path.read_text())
        for t in doc["tasks"].values():
            t["suggested_reward_threshold"] = suggest_reward_threshold(t["agents"])
    except (ValueError, KeyError, TypeError) as err:
        raise UsageError(f"--report-only: {path} is not a benchmark's result ({err!r})") from None
    path.write_text(json.dumps(_json_safe(doc), indent=2))
    (out / "benchmark.md").write_text(markdown(doc, "benchmark"))
    return doc


def _json_safe(value: Any) -> Any:
    """NaN and infinities as null (JSON has neither)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def _names(text: str) -> list[str]:
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise argparse.ArgumentTypeError("must name at least one")
    return names


def build_parser(parser: argparse.ArgumentParser | None = None) -> argparse.ArgumentParser:
    parser = parser or argparse.ArgumentParser(prog="python -m contractile_gym.agents.benchmark",
                                               description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="docs", type=path_arg, metavar="DIR",
                        help="folder of benchmark.json, benchmark.md and benchmark/*.png")
    parser.add_argument("--runs", default="runs/benchmark", type=path_arg, metavar="DIR",
                        help="folder of the trained runs (one per task, algo and seed)")
    parser.add_argument("--tasks", type=_names, metavar="ID,...",
                        help="env ids to benchmark (default: every registered task)")
    parser.add_argument("--algos", type=_names, default=list(ALGOS), metavar="ALGO,...",
                        help=f"algorithms among {', '.join(ALGOS)} (default: all)")
    for algo in ALGOS:
        parser.add_argument(f"--{algo}-steps", type=positive_int, default=DEFAULT_STEPS[algo],
                            metavar="N", help=f"{algo.upper()} env steps per seed")
    parser.add_argument("--ppo-seeds", type=positive_int, default=DEFAULT_SEEDS["ppo"],
                        metavar="N", help="PPO seeds per task")
    parser.add_argument("--off-policy-seeds", type=positive_int, default=DEFAULT_SEEDS["sac"],
                        metavar="N", help="SAC and TD3 seeds per task")
    parser.add_argument("--eval-episodes", type=positive_int, default=10, metavar="N",
                        help="evaluation episodes per seed and per baseline")
    parser.add_argument("--eval-max-steps", type=positive_int, metavar="N",
                        help="cut evaluation episodes at N steps (default: the task's "
                        "episode length; for quick checks)")
    parser.add_argument("--jobs", type=positive_int, metavar="N",
                        help="training runs at once, each in its own process with --threads "
                        "split between them (default: one per core, one thread each: "
                        "SAC's and TD3's small networks run several times slower on "
                        "threads that share cores)")
    parser.add_argument("--report-only", action="store_true",
                        help="rewrite OUT/benchmark.md and the suggested thresholds from "
                        "OUT/benchmark.json; trains nothing")
    add_threads_argument(parser)
    return parser


def run(args: argparse.Namespace) -> int:
    # every argument is checked before anything is trained
    bad = [a for a in args.algos if a not in ALGOS]
    if bad:
        raise UsageError(f"--algos: unknown algorithm {bad[0]!r} (choose from "
                         f"{', '.join(ALGOS)})")
    steps = {a: getattr(args, f"{a}_steps") for a in ALGOS}
    big = [a for a in ALGOS if steps[a] > MAX_STEPS]
    if big:
        raise UsageError(f"--{big[0]}-steps {steps[big[0]]}: more than {MAX_STEPS:,}")
    out, runs = Path(args.out), Path(args.runs)
    if args.report_only:
        rewrite_report(out)
        print(f"rewrote {out / 'benchmark.md'} from {out / 'benchmark.json'}")
        return 0
    for option, path in (("--out", out / "benchmark.json"), ("--runs", runs / "x")):
        check_parent(option, path)
    env_ids = benchmark_tasks(args.tasks)
    threads = args.threads or available_threads()
    n_jobs = args.jobs or threads
    per_job = max(1, threads // n_jobs)
    seeds = {"ppo": args.ppo_seeds, "sac": args.off_policy_seeds, "td3": args.off_policy_seeds}
    jobs = plan_jobs(env_ids, args.algos, seeds, steps, runs, args.eval_episodes,
                     args.eval_max_steps, per_job)
    taken = [j.run_dir for j in jobs if Path(j.run_dir, "model.zip").exists()]
    if taken:
        raise UsageError(f"--runs: {taken[0]!r} holds a run already; pick another --runs "
                         "folder or remove it")
    set_threads(per_job)
    settings = {"steps": {a: steps[a] for a in args.algos},
                "seeds": {a: seeds[a] for a in args.algos},
                "eval_episodes": args.eval_episodes, "eval_max_steps": args.eval_max_steps,
                "jobs": n_jobs, "threads": per_job, "cores": os.cpu_count(),
                "platform": platform.platform(), "command": " ".join(sys.argv),
                "date": datetime.now(timezone.utc).strftime("%Y-%m-%d")}
    print(f"benchmark: {len(jobs)} training runs on {len(env_ids)} task(s)", file=sys.stderr)
    doc = run_benchmark(jobs, env_ids, out, n_jobs, settings)
    print(f"benchmark written to {out / 'benchmark.md'} and {out / 'benchmark.json'} "
          f"({doc['settings']['wall_time_s'] / 60:.1f} min)")
    return 0


HELP = "train PPO, SAC and TD3 over seeds on every task, beside baselines"
DESCRIPTION = ("The learning benchmark: every registered task, PPO with several seeds and SAC "
               "and TD3 on crawl, jump and climb at fixed budgets, each seed evaluated on "
               "seeded episodes beside random, zero-action and scripted baselines; writes "
               "JSON, a markdown table and learning curves.")


def add_subcommand(subparsers: argparse._SubParsersAction) -> None:
    """Register ``contractile-gym benchmark``."""
    add_parser(subparsers, "benchmark", HELP, DESCRIPTION, build_parser, run)


def main(argv: list[str] | None = None) -> int:
    """``python -m contractile_gym.agents.benchmark ...``: ``contractile-gym benchmark``."""
    from contractile_gym.commands import run_subcommand

    return run_subcommand(add_subcommand, sys.argv[1:] if argv is None else argv)


if __name__ == "__main__":
    raise SystemExit(main())
