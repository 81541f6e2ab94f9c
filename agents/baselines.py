"""The paper's open-loop gaits as policies with SB3's ``predict`` interface.

* ``fig9`` (crawl, contraction mode): :class:`contractile_gym.paper.Fig9Gait`;
* ``fig8`` (jump, couple mode): :class:`contractile_gym.paper.Fig8Couple`.

A gait keeps its own clock (steps since the episode started), so it needs no time in the
observation; ``contractile_gym.agents.evaluate.tune`` searches its parameters.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from contractile_gym import paper


@dataclass(frozen=True)
class Fig9Gait(paper.Fig9Gait):
    """Fig. 9's rotating contraction as a policy (contraction mode); ``mirror`` (the
    default here) crawls towards +x, the direction the crawl task rewards."""

    mirror: bool = True
    action_mode: str = field(default="contraction", init=False)

    def action(self, step: int, env: Any) -> np.ndarray:
        x = self.rate(step, env.dt)
        return np.clip(np.array([x[0, 0], x[0, 1], x[1, 0]]) / env.config.max_rate, -1, 1)


@dataclass(frozen=True)
class Fig8Couple(paper.Fig8Couple):
    """Fig. 8's vertical pulsing couple as a policy (couple mode), Q0 = ratio * mu_v."""

    action_mode: str = field(default="couple", init=False)

    def action(self, step: int, env: Any) -> np.ndarray:
        q11 = self.q11((step + 0.5) * env.dt, env.config.mu_v)  # held at its mid-step value
        return np.clip(np.array([q11 / env.config.max_couple, 0.0]), -1, 1)


# Each gait twice, named apart: "-paper" with the paper's values, "-tuned" with the values
# tuned on the environment (configs/agents/baselines.yaml says how).
GAITS = {"fig9-paper": Fig9Gait, "fig9-tuned": Fig9Gait,
         "fig8-paper": Fig8Couple, "fig8-tuned": Fig8Couple}
DEFAULT_ENV = {"fig9-paper": "ContractileCrawl-v0", "fig9-tuned": "ContractileCrawl-v0",
               "fig8-paper": "ContractileJump-v0", "fig8-tuned": "ContractileJump-v0"}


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
