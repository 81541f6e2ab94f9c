"""What makes one task: its id, episode, reward and the keywords the reward reads.

Everything else (the body, its actuation, the observation, rendering, the vector env) is
shared by every task.  A task module (``crawl.py``, ``jump.py``, ...) defines one
:class:`Task` with its compiled reward and documents it in a Gymnasium-style docstring
table; :func:`contractile_gym.envs.registry.register_task` makes it an environment.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from contractile_gym import checks


def nonnegative(value: Any, name: str) -> float:
    return checks.number(value, name, ge=0)


@dataclass(frozen=True)
class TaskKeyword:
    """A keyword only this task reads (a reward weight, a direction, ...)."""

    default: float
    why: str  # the reason for the default, shown in the docs
    check: Callable[[Any, str], float] = nonnegative  # (value, name) -> canonical value


@dataclass(frozen=True)
class Task:
    """One task: registered id, episode length, default action mode, reward.

    ``reward`` is a compiled kernel
    ``reward(terms, active, params, task_state, task_terms, obs, terminated)``: from the
    common step terms (``terms``, (N, layout.NT)) of the ``active`` bodies, the task's
    keyword values (``params``, in the order of ``keywords``) and its per-body state
    (``task_state``, (N, len(state_names)), drawn by ``reset_state``) it writes
    ``terms[:, layout.T_REWARD]``, its own named terms ``task_terms`` (N, len(term_names)),
    reported in ``info`` under the names ``term_names``, the last
    ``len(observation_extras)`` columns of ``obs`` and ``terminated`` (N,) (bool).
    """

    name: str  # short name, e.g. "crawl"
    env_id: str  # e.g. "ContractileCrawl-v0"
    max_episode_steps: int
    default_action_mode: str  # "contraction" or "couple"
    reward: Any  # numba dispatcher, see above
    term_names: tuple[str, ...] = ()
    keywords: Mapping[str, TaskKeyword] = field(default_factory=dict)
    reward_threshold: float | None = None
    # defaults of common keywords for this task (e.g. Climb: incline 90 and an adhesion well)
    defaults: Mapping[str, Any] = field(default_factory=dict)
    adhesion_channel: bool = False  # a last action entry in [0, 1] sets the adhesion level
    # extra observation entries appended after the common ones: (name, low, high); the
    # reward kernel writes them
    observation_extras: tuple[tuple[str, float, float], ...] = ()
    # per-body task state (a target, ...): names, and its draw at reset
    # reset_state(rng, values) -> row; values are the task's keyword values
    state_names: tuple[str, ...] = ()
    reset_state: Callable[[Any, Mapping[str, float]], Any] | None = None
    caption: Callable[[Mapping[str, float]], str] = lambda info: ""  # from a step's info

    def __reduce__(self):
        # a task is a registered singleton: pickles (envs sent to subprocesses) name it
        from contractile_gym.envs.registry import get_task

        return get_task, (self.env_id,)

    def resolve(self, given: Mapping[str, Any]) -> dict[str, float]:
        """The task's keyword values: ``given`` checked, the rest at their defaults."""
        return {name: kw.default if given.get(name) is None else kw.check(given[name], name)
                for name, kw in self.keywords.items()}

    def params(self, values: Mapping[str, float]) -> np.ndarray:
        """The keyword values as the reward kernel's ``params`` row."""
        return np.array([float(values[name]) for name in self.keywords], dtype=np.float64)
