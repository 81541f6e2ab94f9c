"""Gymnasium environments: ContractileCrawl-v0 and ContractileJump-v0.

>>> import gymnasium as gym, contractile_gym
>>> env = gym.make("ContractileCrawl-v0")                 # one body
>>> venv = gym.make_vec("ContractileCrawl-v0", num_envs=64,
...                     vectorization_mode="vector_entry_point")   # 64 bodies, one call

``contractile_gym.envs.sb3.ContractileSB3VecEnv`` wraps the native vector env for
stable-baselines3.  Tables of observations, actions and rewards: ``docs/envs.md``.
"""

from contractile_gym.envs.base import EnvConfig
from contractile_gym.envs.crawl import CrawlEnv
from contractile_gym.envs.jump import JumpEnv
from contractile_gym.envs.vector import ContractileVectorEnv, CrawlVectorEnv, JumpVectorEnv

__all__ = ["ContractileVectorEnv", "CrawlEnv", "CrawlVectorEnv", "EnvConfig", "JumpEnv",
           "JumpVectorEnv"]
