"""Environments for training: the native vector env under SB3's VecEnv API."""

from __future__ import annotations

from typing import Any


def make_vec_env(env_id: str, n_envs: int, seed: int, env_kwargs: dict[str, Any]):
    """``n_envs`` bodies of ``env_id`` stepped in one compiled call, seeded from ``seed``."""
    from contractile_gym.envs.sb3 import ContractileSB3VecEnv

    venv = ContractileSB3VecEnv(env_id, n_envs, **env_kwargs)
    venv.seed(seed)
    return venv
