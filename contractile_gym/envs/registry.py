"""The tasks: one registry that Gymnasium, the vector env, the SB3 adapter and the agents
read (id, episode length, reward threshold, entry points)."""

from __future__ import annotations

from collections.abc import Callable

import gymnasium

from contractile_gym.envs.task import Task

TASKS: dict[str, Task] = {}  # env id -> task

BUILTIN_TASK_MODULES = ("contractile_gym.envs.crawl", "contractile_gym.envs.jump",
                        "contractile_gym.envs.climb", "contractile_gym.envs.reach")


def register_task(task: Task, entry_point: str | Callable, vector_entry_point: str | Callable
                  ) -> None:
    """Register ``task`` with Gymnasium (``gym.make`` / ``gym.make_vec``) and here."""
    if task.env_id in TASKS and TASKS[task.env_id] is not task:
        raise ValueError(f"a different task is already registered as {task.env_id!r}")
    TASKS[task.env_id] = task
    if task.env_id not in gymnasium.registry:
        gymnasium.register(id=task.env_id, entry_point=entry_point,
                           vector_entry_point=vector_entry_point,
                           max_episode_steps=task.max_episode_steps,
                           reward_threshold=task.reward_threshold)


def get_task(env_id: str) -> Task:
    """The registered task of ``env_id`` (ValueError naming the known ids otherwise)."""
    if env_id not in TASKS:
        register_builtin_tasks()
    try:
        return TASKS[env_id]
    except KeyError:
        raise ValueError(f"unknown environment id {env_id!r} (registered: "
                         f"{', '.join(sorted(TASKS))})") from None


def register_builtin_tasks() -> None:
    """Import the task modules that ship with the package (each registers itself)."""
    import importlib

    for name in BUILTIN_TASK_MODULES:
        importlib.import_module(name)


def builtin_env_ids() -> list[str]:
    """The env ids of the tasks that ship with the package (not those registered since)."""
    import importlib

    ids = []
    for name in BUILTIN_TASK_MODULES:
        module = importlib.import_module(name)
        ids += [v.env_id for v in vars(module).values()
                if isinstance(v, Task) and TASKS.get(v.env_id) is v]
    return sorted(set(ids))
