"""Each task's own measure of success, read from an episode's infos.

The return mixes a task's goal with its control cost and shaping; the benchmark reports
beside it the quantity the task is about.  A metric is a function of the environment
(unwrapped, for its settings), the info of ``reset`` and the infos of every step.  To
give a new task its metric, add an entry to ``TASK_METRICS`` under the task's name
(``Task.name``); a task without one is benchmarked on its return alone.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

Infos = Sequence[Mapping[str, Any]]


@dataclass(frozen=True)
class TaskMetric:
    """A task's measure of success (``higher_is_better=False``: smaller is better)."""

    name: str  # e.g. "distance"
    unit: str  # e.g. "m"
    what: str  # one line for the tables
    value: Callable[[Any, Mapping[str, Any], Infos], float]  # (env, reset info, step infos)
    higher_is_better: bool = True


def _distance(env: Any, first: Mapping[str, Any], infos: Infos) -> float:
    # the crawl task rewards motion along its forward direction (+1 or -1 along x)
    direction = float(env.config.task_values.get("forward_direction", 1.0))
    return direction * (float(infos[-1]["x_position"]) - float(first["x_position"]))


def _peak_clearance(env: Any, first: Mapping[str, Any], infos: Infos) -> float:
    return max(float(info["clearance"]) for info in infos)


def _height_climbed(env: Any, first: Mapping[str, Any], infos: Infos) -> float:
    # the climb task runs in the support's frame: x is the position up the wall
    return float(infos[-1]["x_position"]) - float(first["x_position"])


def _final_distance(env: Any, first: Mapping[str, Any], infos: Infos) -> float:
    return float(infos[-1]["distance_to_target"])


# task name -> its metric; add new tasks here
TASK_METRICS: dict[str, TaskMetric] = {
    "crawl": TaskMetric("distance", "m", "distance crawled forward", _distance),
    "jump": TaskMetric("peak_clearance", "m", "highest clearance of the lowest point",
                       _peak_clearance),
    "climb": TaskMetric("height_climbed", "m", "height climbed along the support",
                        _height_climbed),
    "reach": TaskMetric("final_distance", "m", "distance to the target at the end",
                        _final_distance, higher_is_better=False),
}


def task_metric(task_name: str) -> TaskMetric | None:
    """The metric of the task named ``task_name`` (None: it has none yet)."""
    return TASK_METRICS.get(task_name)


def env_task_metric(env_id: str) -> TaskMetric | None:
    """The metric of the task registered as ``env_id``."""
    from contractile_gym.envs.registry import get_task

    return task_metric(get_task(env_id).name)
