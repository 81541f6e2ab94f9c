"""Reference scores of every registered task: random, zero and scripted actions.

    .venv/bin/python docgen/task_scores.py            # 10 seeded episodes each
    .venv/bin/python docgen/task_scores.py --episodes 2 --tasks climb

For each task and policy: the return and the task's own metric (``Task.metric``) over
full episodes (seeds 0..episodes-1, ``reset(seed=s)``; random actions uniform in the
action space's bounds from ``numpy.random.default_rng(s)``), mean +- std, at the default
keywords; the scripted policy is the task's first tuned baseline (``Task.baselines``).
The episodes run through ``contractile_gym.agents.episodes.evaluate_policy``, the loop of
``contractile-gym evaluate`` and the benchmark.  Writes ``docs/task_scores.json`` and
prints the markdown table of docs/envs.md.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from contractile_gym.agents.baselines import UniformPolicy, ZeroPolicy
from contractile_gym.agents.episodes import evaluate_policy
from contractile_gym.agents.loading import load_agent

import contractile_gym  # noqa: F401  (registers the tasks)
from contractile_gym.envs.registry import TASKS
from contractile_gym.envs.task import Task

OUT = Path(__file__).resolve().parents[1] / "docs" / "task_scores.json"
POLICIES = ("random", "zero", "scripted")


def measure_label(task: Task) -> str:
    """The table's name of the task's metric, e.g. "distance crawled forward (m)"."""
    return "–" if task.metric is None else f"{task.metric.what} ({task.metric.unit})"


def policy_factory(task: Task, policy: str, seed: int
                   ) -> tuple[Callable[[Any], Any], dict[str, Any]]:
    """(make_policy, env_kwargs) of ``policy`` on ``task`` for the episode of ``seed``."""
    if policy == "random":
        return (lambda env: UniformPolicy(env, seed)), {}
    if policy == "zero":
        return ZeroPolicy, {}
    make_policy, _, env_kwargs, _, _ = load_agent(f"baseline:{task.tuned_baselines[0]}",
                                                  task.env_id)
    return make_policy, env_kwargs


def episode(task: Task, seed: int, policy: str) -> tuple[float, float | None, int]:
    """(return, metric, steps) of one full episode of ``policy`` (one of ``POLICIES``)."""
    make_policy, env_kwargs = policy_factory(task, policy, seed)
    res = evaluate_policy(make_policy, task.env_id, env_kwargs, episodes=1, seed=seed,
                          label=policy, task_metric=task.metric)
    metric = res.task_metric[0] if res.task_metric else None
    return res.episodes[0].episode_return, metric, res.episodes[0].steps


def scored_tasks(names: Sequence[str] | None = None) -> list[Task]:
    """The registered tasks with a tuned scripted baseline (those named, if ``names``)."""
    return [t for t in TASKS.values() if t.tuned_baselines
            and (names is None or t.name in names)]


def scores(task: Task, episodes: int) -> dict[str, Any]:
    """The task's row of ``docs/task_scores.json``."""
    rows = {}
    for policy in POLICIES:
        t0 = time.perf_counter()
        runs = [episode(task, s, policy) for s in range(episodes)]
        ret = np.array([r[0] for r in runs])
        measure = np.array([np.nan if r[1] is None else r[1] for r in runs])
        rows[policy] = {"return_mean": float(ret.mean()), "return_std": float(ret.std()),
                        "measure_mean": float(measure.mean()),
                        "measure_std": float(measure.std()),
                        "steps_mean": float(np.mean([r[2] for r in runs])),
                        "wall_s": time.perf_counter() - t0}
    return {"measure": measure_label(task), "scripted": task.tuned_baselines[0],
            "policies": rows}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--tasks", nargs="*", default=None, help="task names (default: all)")
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args(argv)
    if not 1 <= args.episodes <= 1000:
        parser.error("--episodes must be in 1..1000")
    results = {task.env_id: scores(task, args.episodes) for task in scored_tasks(args.tasks)}
    doc = {"episodes": args.episodes, "command": "python docgen/task_scores.py",
           "tasks": results}
    if args.out.exists():  # keep the other tasks' rows when only some were rerun
        old = json.loads(args.out.read_text())
        if old.get("episodes") == args.episodes:
            old["tasks"].update(results)
            old["command"] = doc["command"]
            doc = old
    args.out.write_text(json.dumps(doc, indent=1) + "\n")
    print(table(doc))
    return 0


def table(doc: dict[str, Any]) -> str:
    lines = ["| task | measure | random | zero action | scripted |", "|---|---|---|---|---|"]
    for env_id, r in doc["tasks"].items():
        p = r["policies"]
        cells = [f"{p[k]['return_mean']:.3g} ± {p[k]['return_std']:.2g} "
                 f"({p[k]['measure_mean']:.3g} ± {p[k]['measure_std']:.2g})"
                 for k in POLICIES]
        lines.append(f"| {env_id} | return ({r['measure']}) | " + " | ".join(cells) + " |")
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main())
