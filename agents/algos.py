"""The algorithms a config may name (``algo: ppo | sac | td3``) as SB3 models.

PPO is on-policy and runs on many lanes of the native vector env; SAC and TD3 take one
gradient step per collected transition and run on few lanes (``n_envs`` of 1-4).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from contractile_gym.agents.agent_config import AgentConfig
    from stable_baselines3.common.base_class import BaseAlgorithm
    from stable_baselines3.common.vec_env import VecEnv

# keywords of a config section that are not the SB3 class's own (the zoo's names)
NOISE_KEYS = ("noise_type", "noise_std")


def algo_class(name: str) -> type[BaseAlgorithm]:
    """The SB3 class of ``name`` (ValueError naming the known ones otherwise)."""
    from stable_baselines3 import PPO, SAC, TD3

    classes = {"ppo": PPO, "sac": SAC, "td3": TD3}
    if name not in classes:
        raise ValueError(f"unknown algo {name!r} (choose from {', '.join(classes)})")
    return classes[name]


def algo_kwargs(cfg: AgentConfig, n_actions: int) -> dict[str, Any]:
    """The SB3 keyword arguments of ``cfg``'s section, the zoo's noise keys turned into an
    action-noise object."""
    kwargs = dict(cfg.hyperparams)
    noise_type = kwargs.pop("noise_type", None)
    noise_std = kwargs.pop("noise_std", None)
    if noise_type is None and noise_std is not None:
        noise_type = "normal"
    if noise_type == "normal":
        from stable_baselines3.common.noise import NormalActionNoise

        std = 0.1 if noise_std is None else float(noise_std)
        kwargs["action_noise"] = NormalActionNoise(np.zeros(n_actions), np.full(n_actions, std))
    return kwargs


def build_model(cfg: AgentConfig, venv: VecEnv) -> BaseAlgorithm:
    """A fresh model of ``cfg`` on ``venv`` (CPU, quiet)."""
    return algo_class(cfg.algo)(
        cfg.policy, venv, seed=cfg.seed, policy_kwargs=cfg.policy_kwargs or None,
        device="cpu", verbose=0, **algo_kwargs(cfg, int(np.prod(venv.action_space.shape))))
