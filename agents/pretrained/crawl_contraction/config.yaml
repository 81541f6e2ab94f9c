env_id: ContractileCrawl-v0
env_kwargs:
  action_mode: contraction
  tol: 0.0001
n_envs: 64
normalize:
  norm_obs: true
  norm_reward: true
  gamma: 0.99
policy: MlpPolicy
policy_kwargs:
  net_arch:
  - 64
  - 64
  log_std_init: -0.5
ppo:
  n_steps: 128
  batch_size: 2048
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
total_timesteps: 4000000
seed: 1
checkpoint_every: 200000
eval_episodes: 5
