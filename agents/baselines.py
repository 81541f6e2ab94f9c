"""Scripted policies with SB3's ``predict`` interface: a task's gaits, random actions and
the zero action.

Each task declares its scripted gaits in its own module (``Task.baselines``, e.g. the
crawl task's ``fig9-paper`` and ``fig9-tuned``); ``baseline:NAME`` names one of them.
A gait keeps its own clock (steps since the episode started), so it needs no time in the
observation; :func:`contractile_gym.agents.tune.tune` searches its parameters.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from contractile_gym.envs.registry import baseline as registered_baseline
from contractile_gym.envs.registry import scripted_baselines
from contractile_gym.envs.task import ScriptedBaseline, Task


def baseline_names() -> list[str]:
    """The names of every registered task's scripted baselines."""
    return list(scripted_baselines())


def find_baseline(name: str) -> tuple[Task, ScriptedBaseline]:
    """(task, baseline) of the scripted baseline ``name`` (ValueError naming them otherwise)."""
    return registered_baseline(name)


def make_gait(name: str, params: dict[str, Any] | None = None) -> Any:
    """The gait of the baseline ``name`` with ``params`` (default: the gait's own defaults,
    not the baseline's settings; :meth:`ScriptedBaseline.make` gives those)."""
    _, baseline = find_baseline(name)
    try:
        return baseline.gait(**(params or {}))
    except TypeError as err:
        raise ValueError(f"baseline {name}: {err}") from None


class OpenLoopPolicy:
    """A gait as a policy: ``predict(obs, state, episode_start)`` like an SB3 model.

    ``env`` is the (unwrapped) environment it drives, for dt and the action scales.
    """

    def __init__(self, gait: Any, env: Any) -> None:
        self.gait = gait
        self.env = env
        self._step = 0

    def reset(self) -> None:
        self._step = 0
        if hasattr(self.gait, "reset"):  # a closed-loop gait's own state
            self.gait.reset()

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        if episode_start is not None and np.any(episode_start):
            self.reset()
        action = self.gait.action(self._step, self.env, observation).astype(np.float32)
        self._step += 1
        return action, state


class RandomPolicy:
    """Uniform random actions from the action space, seeded once (``space.sample()``)."""

    def __init__(self, env: Any, seed: int) -> None:
        self.space = env.action_space
        self.space.seed(seed)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return self.space.sample(), state


class UniformPolicy:
    """Uniform random actions in the action space's bounds from
    ``numpy.random.default_rng(seed)`` (the score table's random actions)."""

    def __init__(self, env: Any, seed: int) -> None:
        self.space = env.action_space
        self.rng = np.random.default_rng(seed)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return self.rng.uniform(self.space.low, self.space.high).astype(np.float32), state


class ZeroPolicy:
    """The zero action: the body is left to its passive dynamics."""

    def __init__(self, env: Any) -> None:
        self.action = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return self.action, state
