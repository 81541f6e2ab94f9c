env_id: ContractileClimb-v0
env_kwargs: {}
n_envs: 1
normalize:
  norm_obs: true
  norm_reward: false
  gamma: 0.99
policy: MlpPolicy
policy_kwargs:
  net_arch:
  - 256
  - 256
algo: sac
sac:
  learning_starts: 1000
  buffer_size: 1000000
  batch_size: 256
  learning_rate: 0.0003
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
total_timesteps: 10000
seed: 0
checkpoint_every: 0
eval_episodes: 5
