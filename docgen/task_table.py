"""The table of tasks at the top of docs/envs.md, from the registry (each task's
``Task.doc`` row, id and episode length).

    .venv/bin/python docgen/task_table.py          # prints the markdown table
"""

from __future__ import annotations

import contractile_gym  # noqa: F401  (registers the tasks)
from contractile_gym.envs.env_config import EnvConfig
from contractile_gym.envs.registry import TASKS, builtin_env_ids
from contractile_gym.envs.task import Task

HEADER = ["| id | task | default action mode | `max_episode_steps` | episode |",
          "|---|---|---|---|---|"]


def row(task: Task) -> str:
    """The task's line of the table (a task without ``doc`` gets its id and length only)."""
    seconds = task.max_episode_steps * EnvConfig.for_task(task).dt
    length = f"{task.max_episode_steps} ({seconds:g} s)"
    doc = task.doc
    cells = ([doc.what, doc.action_mode, length, doc.episode] if doc is not None
             else ["", f'`"{task.default_action_mode}"`', length, ""])
    return f"| `{task.env_id}` | " + " | ".join(cells) + " |"


def table(env_ids: list[str] | None = None) -> str:
    """The markdown table of ``env_ids`` (default: the tasks that ship with the package, in
    the order they register)."""
    shipped = builtin_env_ids()
    ids = env_ids if env_ids is not None else [e for e in TASKS if e in shipped]
    return "\n".join([*HEADER, *(row(TASKS[e]) for e in ids)])


if __name__ == "__main__":
    print(table())
