"""Reference scores of every registered task: random, zero and scripted actions.

    .venv/bin/python scripts/task_scores.py            # 10 seeded episodes each
    .venv/bin/python scripts/task_scores.py --episodes 2 --tasks climb

For each task and policy: the return and the task's own measure over full episodes
(seeds 0..episodes-1, ``reset(seed=s)``; random actions uniform in the action space's
bounds from ``numpy.random.default_rng(s)``), mean +- std, at the default keywords.
Writes ``docs/task_scores.json`` and prints the markdown table of docs/envs.md.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from contractile_gym.agents import baselines

import contractile_gym  # noqa: F401  (registers the tasks)
from contractile_gym.envs.registry import TASKS
from contractile_gym.resources import agent_config
from contractile_gym.yaml_reader import read_yaml

OUT = Path(__file__).resolve().parents[1] / "docs" / "task_scores.json"
# the scripted gait of each task (configs/agents/baselines.yaml) and its measure
SCRIPTED = {"crawl": "fig9-tuned", "jump": "fig8-tuned", "climb": "climb-shear",
            "reach": "reach-fig9"}
MEASURES: dict[str, tuple[str, Callable[[list[dict[str, Any]]], float]]] = {
    "crawl": ("distance (m)", lambda infos: infos[-1]["x_position"] - infos[0]["x_position"]),
    "jump": ("peak clearance (m)", lambda infos: max(i["clearance"] for i in infos)),
    "climb": ("height climbed (m)",
              lambda infos: infos[-1]["x_position"] - infos[0]["x_position"]),
    "reach": ("final distance to target (m)", lambda infos: infos[-1]["distance_to_target"]),
}


def episode(env_id: str, seed: int, policy: str, mode: str | None = None
            ) -> tuple[float, float, int]:
    """(return, measure, steps) of one full episode."""
    kwargs = {} if mode is None else {"action_mode": mode}
    env = gym.make(env_id, **kwargs)
    obs, info = env.reset(seed=seed)
    infos = [info]
    rng = np.random.default_rng(seed)
    space = env.action_space
    gait = None
    if policy == "scripted":
        name = SCRIPTED[TASKS[env_id].name]
        settings = read_yaml(agent_config("baselines"))[name]
        gait = baselines.OpenLoopPolicy(baselines.make_gait(name, settings["params"]),
                                        env.unwrapped)
    total, steps = 0.0, 0
    while True:
        if policy == "random":
            action = rng.uniform(space.low, space.high).astype(np.float32)
        elif policy == "zero":
            action = np.zeros(space.shape, np.float32)
        else:
            action, _ = gait.predict(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        total += reward
        steps += 1
        infos.append(info)
        if terminated or truncated:
            break
    env.close()
    return total, MEASURES[TASKS[env_id].name][1](infos), steps


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--tasks", nargs="*", default=None, help="task names (default: all)")
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args(argv)
    if not 1 <= args.episodes <= 1000:
        parser.error("--episodes must be in 1..1000")
    tasks = [t for t in TASKS.values() if t.name in SCRIPTED
             and (args.tasks is None or t.name in args.tasks)]
    results: dict[str, Any] = {}
    for task in tasks:
        rows = {}
        for policy in ("random", "zero", "scripted"):
            t0 = time.perf_counter()
            runs = [episode(task.env_id, s, policy) for s in range(args.episodes)]
            ret = np.array([r[0] for r in runs])
            measure = np.array([r[1] for r in runs])
            rows[policy] = {"return_mean": float(ret.mean()), "return_std": float(ret.std()),
                            "measure_mean": float(measure.mean()),
                            "measure_std": float(measure.std()),
                            "steps_mean": float(np.mean([r[2] for r in runs])),
                            "wall_s": time.perf_counter() - t0}
        results[task.env_id] = {"measure": MEASURES[task.name][0],
                                "scripted": SCRIPTED[task.name], "policies": rows}
    doc = {"episodes": args.episodes, "command": "python scripts/task_scores.py",
           "tasks": results}
    if args.out.exists():  # keep the other tasks' rows when only some were rerun
        old = json.loads(args.out.read_text())
        if old.get("episodes") == args.episodes:
            old["tasks"].update(results)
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
                 for k in ("random", "zero", "scripted")]
        lines.append(f"| {env_id} | return ({r['measure']}) | " + " | ".join(cells) + " |")
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main())
