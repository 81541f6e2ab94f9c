"""stable-baselines3 ``VecEnv`` over the native vector environment.

>>> from stable_baselines3 import PPO
>>> from stable_baselines3.common.vec_env import VecMonitor
>>> venv = VecMonitor(ContractileSB3VecEnv("ContractileCrawl-v0", num_envs=64))
>>> PPO("MlpPolicy", venv).learn(100_000)

All bodies are stepped in one compiled call.  SB3's conventions: a finished episode is
reset in the same step (the native env runs with ``AutoresetMode.SAME_STEP``), its last
observation is in ``infos[i]["terminal_observation"]`` and ``infos[i]
["TimeLimit.truncated"]`` tells a time-limit (or integrator-failure) truncation.
Seeds set with ``seed(s)`` apply at the next ``reset()``: env i gets ``s + i``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from contractile_gym.envs.registry import get_task
from contractile_gym.envs.vector import ContractileVectorEnv


def vector_env_class(env_id: str) -> type[ContractileVectorEnv]:
    """The native vector env class registered for ``env_id`` (called with
    ``gym.spec(env_id).kwargs``, the task's id for the shared class)."""
    from gymnasium.envs.registration import load_env_creator

    get_task(env_id)  # a clear error for an unknown id
    entry = gym.spec(env_id).vector_entry_point
    return load_env_creator(entry) if isinstance(entry, str) else entry


class ContractileSB3VecEnv(VecEnv):
    """``num_envs`` bodies of ``env_id`` as an SB3 VecEnv (see the module docstring).

    ``max_episode_steps`` defaults to the registered value; the other keywords are the
    environment's (``action_mode``, physical parameters, reward weights, ...).
    """

    def __init__(self, env_id: str = "ContractileCrawl-v0", num_envs: int = 8, *,
                 max_episode_steps: int | None = -1, **kwargs: Any) -> None:
        task = get_task(env_id)
        if max_episode_steps == -1:
            max_episode_steps = task.max_episode_steps
        self.venv: ContractileVectorEnv = vector_env_class(env_id)(
            num_envs, max_episode_steps=max_episode_steps,
            autoreset_mode=AutoresetMode.SAME_STEP, **{**gym.spec(env_id).kwargs, **kwargs})
        self.env_id = env_id
        self._actions: np.ndarray | None = None
        super().__init__(num_envs, self.venv.single_observation_space,
                         self.venv.single_action_space)

    # --- VecEnv API ------------------------------------------------------------------
    def reset(self) -> np.ndarray:
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        obs, info = self.venv.reset(seed=seeds)
        self.reset_infos = [{} for _ in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self):
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        dones = terminated | truncated
        keys = [k for k in info if not k.startswith("_") and k not in ("final_obs",
                                                                        "final_info")]
        # the top-level info holds the step's values for every env (also the finished
        # ones), so one conversion per key gives the per-env dicts
        cols = [info[k].tolist() for k in keys]
        infos: list[dict[str, Any]] = [dict(zip(keys, vals, strict=True))
                                       for vals in zip(*cols, strict=True)]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = info["final_obs"][i]
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        return super().seed(seed)

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        if attr_name == "render_mode":
            return [self.venv.render_mode for _ in self._get_indices(indices)]
        value = getattr(self.venv, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None,
                   **method_kwargs) -> list[Any]:
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper],
                       indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        frames = self.venv.render()
        return list(frames) if frames is not None else [None] * self.num_envs
