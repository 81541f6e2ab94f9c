"""Agents for contractile_gym: PPO training from YAML configs, evaluation, and the paper's
open-loop gaits as baseline policies.  Built on ``contractile_gym.envs``; nothing in the
physics core or the environments imports this package."""
