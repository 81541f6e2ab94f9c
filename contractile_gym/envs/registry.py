"""The tasks: one registry that Gymnasium, the vector env, the SB3 adapter and the agents
read (id, episode length, reward threshold, entry points, metric, baselines).

The tasks that ship with the package register when their modules are imported; a
third-party package adds its own through the ``contractile_gym.tasks`` entry-point group
(each entry point names a module that calls :func:`register_task`, or a :class:`Task`),
loaded on ``import contractile_gym``.
"""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Callable
from importlib import metadata

import gymnasium

from contractile_gym.envs.task import TASKS, ScriptedBaseline, Task, registered_task

ENTRY_POINT_GROUP = "contractile_gym.tasks"
# the env classes every task shares; gym.make passes them the task's id
ENV_ENTRY_POINT = "contractile_gym.envs.single:ContractileEnv"
VECTOR_ENTRY_POINT = "contractile_gym.envs.vector:ContractileVectorEnv"
BUILTIN_TASK_MODULES = ("contractile_gym.envs.crawl", "contractile_gym.envs.jump",
                        "contractile_gym.envs.climb", "contractile_gym.envs.reach")

__all__ = ["BUILTIN_TASK_MODULES", "ENTRY_POINT_GROUP", "TASKS", "baseline", "builtin_env_ids",
           "get_task", "load_plugin_tasks", "register_builtin_tasks", "register_task",
           "scripted_baselines"]


def register_task(task: Task, entry_point: str | Callable | None = None,
                  vector_entry_point: str | Callable | None = None) -> None:
    """Register ``task`` with Gymnasium (``gym.make`` / ``gym.make_vec``) and here.

    By default the shared env classes serve it (``gym.make`` passes them ``task=env_id``);
    ``entry_point`` and ``vector_entry_point`` name subclasses of them instead.
    """
    if (entry_point is None) != (vector_entry_point is None):
        raise ValueError(f"{task.env_id}: give both entry points or neither")
    if task.env_id in TASKS and TASKS[task.env_id] is not task:
        raise ValueError(f"a different task is already registered as {task.env_id!r}")
    taken = {name: other.env_id for other in TASKS.values() if other is not task
             for name in other.baselines}
    clash = [name for name in task.baselines if name in taken]
    if clash:
        raise ValueError(f"{task.env_id}: baseline {clash[0]!r} is {taken[clash[0]]}'s "
                         "already (baseline names are unique over all tasks)")
    TASKS[task.env_id] = task
    if task.env_id not in gymnasium.registry:
        shared = entry_point is None
        gymnasium.register(id=task.env_id,
                           entry_point=ENV_ENTRY_POINT if shared else entry_point,
                           vector_entry_point=VECTOR_ENTRY_POINT if shared else vector_entry_point,
                           max_episode_steps=task.max_episode_steps,
                           reward_threshold=task.reward_threshold,
                           kwargs={"task": task.env_id} if shared else {})


def get_task(env_id: str) -> Task:
    """The registered task of ``env_id`` (ValueError naming the known ids otherwise)."""
    if env_id not in TASKS:
        register_builtin_tasks()
    return registered_task(env_id)


def register_builtin_tasks() -> None:
    """Import the task modules that ship with the package (each registers itself)."""
    for name in BUILTIN_TASK_MODULES:
        importlib.import_module(name)


def load_plugin_tasks() -> list[str]:
    """Load the ``contractile_gym.tasks`` entry points of the installed packages.

    An entry point names a module that registers its task(s) when imported, or a
    :class:`Task` (registered here with the shared env classes).  A plug-in
    that fails to load is skipped with a warning naming it and the error, so that one
    broken package does not break the others.  Returns the names of those loaded.
    """
    loaded = []
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        try:
            loaded_object = ep.load()
            if isinstance(loaded_object, Task):
                register_task(loaded_object)
        except Exception as err:  # a plug-in's bug must not stop the package from loading
            warnings.warn(f"contractile_gym: the task plug-in {ep.name!r} ({ep.value}) of "
                          f"the {ENTRY_POINT_GROUP!r} entry points could not be loaded: "
                          f"{type(err).__name__}: {err}", RuntimeWarning, stacklevel=2)
            continue
        loaded.append(ep.name)
    return loaded


def builtin_env_ids() -> list[str]:
    """The env ids of the tasks that ship with the package (not those registered since)."""
    ids = []
    for name in BUILTIN_TASK_MODULES:
        module = importlib.import_module(name)
        ids += [v.env_id for v in vars(module).values()
                if isinstance(v, Task) and TASKS.get(v.env_id) is v]
    return sorted(set(ids))


def scripted_baselines() -> dict[str, tuple[Task, ScriptedBaseline]]:
    """Every registered task's scripted baselines: name -> (task, baseline)."""
    register_builtin_tasks()
    return {name: (task, b) for task in TASKS.values() for name, b in task.baselines.items()}


def baseline(name: str) -> tuple[Task, ScriptedBaseline]:
    """The task and the baseline registered as ``name`` (ValueError naming them otherwise)."""
    known = scripted_baselines()
    if name not in known:
        raise ValueError(f"unknown baseline {name!r} (choose from {', '.join(known)})")
    return known[name]
