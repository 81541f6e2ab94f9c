# PPO hyperparameters in rl-baselines3-zoo's format, keyed by env id; `default` serves
# every other registered task (the zoo falls back to it too).  Read by
#   python -m rl_zoo3.train --algo ppo --env ContractileCrawl-v0 \
#       --gym-packages contractile_gym --conf-file configs/zoo/ppo.yml
# and by contractile-gym's benchmark and sweeps (contractile_gym.agents.zoo).  Plain data
# only: mappings, not the Python strings the zoo would evaluate.
# 16 lanes x 256 steps = 4096 transitions per update, 8 minibatches of 512.
ContractileCrawl-v0:
  n_timesteps: !!float 1e6
  policy: MlpPolicy
  n_envs: 16
  normalize: true
  env_kwargs: {action_mode: contraction}
  policy_kwargs: {net_arch: [64, 64], log_std_init: -0.5}
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  learning_rate: !!float 3e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
ContractileJump-v0:
  n_timesteps: !!float 1e6
  policy: MlpPolicy
  n_envs: 16
  normalize: true
  env_kwargs: {action_mode: couple}
  policy_kwargs: {net_arch: [64, 64], log_std_init: -0.5}
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  learning_rate: !!float 3e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
default:  # any other task, in its own default action mode
  n_timesteps: !!float 1e6
  policy: MlpPolicy
  n_envs: 16
  normalize: true
  policy_kwargs: {net_arch: [64, 64], log_std_init: -0.5}
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  learning_rate: !!float 3e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
