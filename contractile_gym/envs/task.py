"""What makes one task: its id, episode, reward, the keywords the reward reads, its
measure of success, its scripted baselines and its row in the docs.

Everything else (the body, its actuation, the observation, rendering, the vector env) is
shared by every task.  A task module (``crawl.py``, ``jump.py``, ...) defines one
:class:`Task` with its compiled reward and documents it in a Gymnasium-style module
docstring; :func:`contractile_gym.envs.registry.register_task` makes it an environment (the
shared env classes, built with ``task=``) and
puts it in :data:`TASKS`, where evaluation, the benchmark, the score table and the docs
find it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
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


Infos = Sequence[Mapping[str, Any]]


@dataclass(frozen=True)
class TaskMetric:
    """A task's own measure of success, read from an episode's infos.

    The return mixes a task's goal with its control cost and shaping; evaluation and the
    benchmark report this beside it.  ``value(env, first, infos)``: the unwrapped env (for
    its settings), the info of ``reset`` and the infos of every step.
    """

    name: str  # e.g. "distance"
    unit: str  # e.g. "m"
    what: str  # one line for the tables
    value: Callable[[Any, Mapping[str, Any], Infos], float]
    higher_is_better: bool = True  # False: smaller is better


@dataclass(frozen=True)
class ScriptedBaseline:
    """A scripted controller of the task: a gait and the settings it is evaluated with.

    ``gait`` is a class whose instances have ``action_mode`` and
    ``action(step, env, observation)`` (an action in [-1, 1], ``env`` the unwrapped env);
    ``params`` its constructor's keywords.  ``tuned=False`` marks the paper's own values,
    kept beside the tuned ones for comparison (the benchmark and the score table run the
    tuned ones).
    """

    gait: Callable[..., Any]
    params: Mapping[str, Any] = field(default_factory=dict)
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    tuned: bool = True

    def make(self, params: Mapping[str, Any] | None = None) -> Any:
        """The gait with ``params`` (default: the baseline's own)."""
        return self.gait(**(self.params if params is None else params))


@dataclass(frozen=True)
class TaskDoc:
    """The task's row in the table of tasks (docs/envs.md); each cell is markdown."""

    what: str  # e.g. "crawl along `forward_direction` (+x), on any `incline`"
    action_mode: str  # e.g. '`"contraction"` (the paper\'s Fig. 9 drive)'
    episode: str  # how an episode ends, e.g. "never terminates"


@dataclass(frozen=True)
class Task:
    """One task: registered id, episode length, default action mode, reward.

    ``reward`` is a compiled kernel
    ``reward(step, active, params, task_state, task_terms, obs, terminated)``: ``step`` holds
    one record of named step terms per body (``step[b].x_velocity``, ``.clearance``,
    ``.rest_clearance``, ``.reward_ctrl``, ``.adhesion``, ...: the info keys of
    ``contractile_gym.envs.core.COMMON_INFO`` and ``vx``, ``vy``, ``rest_clearance``,
    ``reward``, ``adhesion``).  From those of the ``active`` bodies, the task's keyword
    values (``params``, in the order of ``keywords``) and its per-body state
    (``task_state``, (N, len(state_names)), drawn by ``reset_state``) it writes
    ``step[b].reward``, its own named terms ``task_terms`` (N, len(term_names)), reported
    in ``info`` under the names ``term_names``, the last ``len(observation_extras)``
    columns of ``obs`` and ``terminated`` (N,) (bool).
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
    metric: TaskMetric | None = None  # None: the task is measured by its return alone
    # scripted controllers, by name (unique over all tasks: ``baseline:NAME`` names one)
    baselines: Mapping[str, ScriptedBaseline] = field(default_factory=dict)
    doc: TaskDoc | None = None  # its row in the docs' table of tasks
    # the learning benchmark trains SAC and TD3 on it too (PPO runs on every task): their
    # gradient steps make a seed cost minutes, so only where they are worth comparing
    off_policy_benchmark: bool = False

    def __reduce__(self):
        # a task is a registered singleton: pickles (envs sent to subprocesses) name it
        return registered_task, (self.env_id,)

    @property
    def tuned_baselines(self) -> list[str]:
        """The names of the baselines tuned on the task (the benchmark runs these)."""
        return [name for name, b in self.baselines.items() if b.tuned]

    def resolve(self, given: Mapping[str, Any]) -> dict[str, float]:
        """The task's keyword values: ``given`` checked, the rest at their defaults."""
        return {name: kw.default if given.get(name) is None else kw.check(given[name], name)
                for name, kw in self.keywords.items()}

    def params(self, values: Mapping[str, float]) -> np.ndarray:
        """The keyword values as the reward kernel's ``params`` row."""
        return np.array([float(values[name]) for name in self.keywords], dtype=np.float64)


TASKS: dict[str, Task] = {}  # env id -> task, filled by registry.register_task


def registered_task(env_id: str) -> Task:
    """The task registered as ``env_id`` (ValueError naming the registered ids otherwise)."""
    try:
        return TASKS[env_id]
    except KeyError:
        raise ValueError(f"unknown environment id {env_id!r} (registered: "
                         f"{', '.join(sorted(TASKS))})") from None


def env_task(task: Task | str | None, env_class: type) -> Task:
    """The task an env is built for: ``task`` (a :class:`Task` or a registered env id, as
    ``gym.make`` passes it), else the ``task`` attribute of a subclass of ``env_class``."""
    if task is None:
        task = getattr(env_class, "task", None)
        if task is None:
            raise TypeError(f"{env_class.__name__} needs task= (a Task or a registered env id)")
    if isinstance(task, str):
        return registered_task(task)
    if not isinstance(task, Task):
        raise TypeError(f"task must be a Task or a registered env id, got "
                        f"{type(task).__name__}")
    return task
