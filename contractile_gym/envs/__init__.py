"""Gymnasium environments: one module per task (``crawl.py``, ``jump.py``), registered in
:mod:`~contractile_gym.envs.registry`, on the shared machinery of the others.

>>> import gymnasium as gym, contractile_gym
>>> env = gym.make("ContractileCrawl-v0")                 # one body
>>> venv = gym.make_vec("ContractileCrawl-v0", num_envs=64,
...                     vectorization_mode="vector_entry_point")   # 64 bodies, one call

* ``task.py`` - what makes a task (:class:`Task`); ``registry.py`` - the registered tasks;
* ``env_config.py`` - every keyword, checked; ``core.py`` - the step shared by all envs;
* ``features.py`` - the compiled observation and step terms;
* ``single.py`` / ``vector.py`` - the ``gymnasium.Env`` and the native ``VectorEnv``;
* ``sb3.py`` - the native vector env as a stable-baselines3 ``VecEnv``.

Tables of observations, actions and rewards: ``docs/envs.md``.
"""

from contractile_gym.envs.env_config import EnvConfig
from contractile_gym.envs.registry import TASKS, get_task, register_task
from contractile_gym.envs.single import ContractileEnv
from contractile_gym.envs.task import Task, TaskKeyword
from contractile_gym.envs.vector import ContractileVectorEnv

__all__ = ["TASKS", "ContractileEnv", "ContractileVectorEnv", "EnvConfig", "Task",
           "TaskKeyword", "get_task", "register_task"]
