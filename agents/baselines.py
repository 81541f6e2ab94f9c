"""The paper's open-loop gaits as policies with SB3's ``predict`` interface.

* ``fig9`` (crawl, contraction mode): G(t) = R(a) diag(g, 1/g) R(a)^T with
  g = 1 + (gamma0 - 1) sin(2 pi t / T), a = +-spin_ratio pi t / T (Fig. 9);
* ``fig8`` (jump, couple mode): Q = Q0 sin(2 pi t / T) (n n - tau tau), Q0 = ratio mu_v.

A gait keeps its own clock (steps since the episode started), so it needs no time in the
observation; :func:`tune` searches its parameters on the environment.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from scipy.linalg import logm

from contractile_gym.envs.scripted import fig9_relaxed_shape


@dataclass(frozen=True)
class Fig9Gait:
    """Rotating contraction (contraction mode); ``mirror`` crawls towards +x."""

    period: float = 1.15  # s
    gamma0: float = 1.2
    spin_ratio: float = 0.87  # the eigenvector turns at spin_ratio * pi / period
    mirror: bool = True
    action_mode: str = field(default="contraction", init=False)

    def action(self, step: int, env: Any) -> np.ndarray:
        dt, max_rate = env.dt, env.config.max_rate
        g0 = self._shape(step * dt)
        g1 = self._shape((step + 1) * dt)
        x = np.real(logm(g1 @ np.linalg.inv(g0))) / dt
        return np.clip(np.array([x[0, 0], x[0, 1], x[1, 0]]) / max_rate, -1, 1)

    def _shape(self, t: float) -> np.ndarray:
        return fig9_relaxed_shape(t, self.mirror, self.period, self.gamma0, self.spin_ratio)


@dataclass(frozen=True)
class Fig8Couple:
    """Vertical pulsing couple (couple mode), Q0 = ratio * mu_v."""

    period: float = 0.4  # s
    ratio: float = 0.95  # Q0 / mu_v, 1/s
    action_mode: str = field(default="couple", init=False)

    def action(self, step: int, env: Any) -> np.ndarray:
        q0 = self.ratio * env.config.mu_v
        t_mid = (step + 0.5) * env.dt
        a0 = -q0 / env.config.max_couple * math.sin(2.0 * math.pi * t_mid / self.period)
        return np.clip(np.array([a0, 0.0]), -1, 1)


GAITS = {"fig9": Fig9Gait, "fig8": Fig8Couple}
DEFAULT_ENV = {"fig9": "ContractileCrawl-v0", "fig8": "ContractileJump-v0"}


class OpenLoopPolicy:
    """A gait as a policy: ``predict(obs, state, episode_start)`` like an SB3 model.

    ``env`` is the (unwrapped) environment it drives, for dt and the action scales.
    """

    def __init__(self, gait: Fig9Gait | Fig8Couple, env: Any) -> None:
        self.gait = gait
        self.env = env
        self._step = 0

    def reset(self) -> None:
        self._step = 0

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        if episode_start is not None and np.any(episode_start):
            self._step = 0
        action = self.gait.action(self._step, self.env).astype(np.float32)
        self._step += 1
        return action, state


def make_gait(name: str, params: dict[str, Any] | None = None) -> Fig9Gait | Fig8Couple:
    if name not in GAITS:
        raise ValueError(f"unknown baseline {name!r} (choose from {', '.join(GAITS)})")
    try:
        return GAITS[name](**(params or {}))
    except TypeError as err:
        raise ValueError(f"baseline {name}: {err}") from None


def tune(name: str, env_id: str, grid: dict[str, list[Any]], score: str, episodes: int = 1,
         env_kwargs: dict[str, Any] | None = None, max_steps: int | None = None,
         seed: int = 0) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Grid search of a gait's parameters; returns (best parameters, every result)."""
    from contractile_gym.agents.evaluate import evaluate_policy

    base = make_gait(name)
    results = []
    for values in itertools.product(*grid.values()):
        params = dict(zip(grid, values, strict=True))
        gait = replace(base, **params)
        res = evaluate_policy(lambda env, g=gait: OpenLoopPolicy(g, env), env_id,
                              {**(env_kwargs or {}), "action_mode": gait.action_mode},
                              episodes=episodes, max_steps=max_steps, seed=seed)
        results.append({"params": params, **res.summary()})
    best = max(results, key=lambda r: r[score]["mean"])
    return best["params"], results
