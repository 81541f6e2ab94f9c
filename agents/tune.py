"""Grid search of a scripted gait's parameters on a task (how the tasks' tuned
baselines were found)."""

from __future__ import annotations

import itertools
from dataclasses import replace
from typing import Any

from contractile_gym.agents import baselines
from contractile_gym.agents.episodes import evaluate_policy


def tune(name: str, env_id: str, grid: dict[str, list[Any]], score: str, episodes: int = 1,
         env_kwargs: dict[str, Any] | None = None, max_steps: int | None = None,
         seed: int = 0) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Grid search of a gait's parameters; returns (best parameters, every result)."""
    base = baselines.make_gait(name)
    results = []
    for values in itertools.product(*grid.values()):
        params = dict(zip(grid, values, strict=True))
        gait = replace(base, **params)
        res = evaluate_policy(lambda env, g=gait: baselines.OpenLoopPolicy(g, env), env_id,
                              {**(env_kwargs or {}), "action_mode": gait.action_mode},
                              episodes=episodes, max_steps=max_steps, seed=seed)
        results.append({"params": params, **res.summary()})
    best = max(results, key=lambda r: r[score]["mean"])
    return best["params"], results
