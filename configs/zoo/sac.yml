# SAC hyperparameters in rl-baselines3-zoo's format, keyed by env id; `default` serves
# every other registered task (the zoo falls back to it too).  Read by
#   python -m rl_zoo3.train --algo sac --env ContractileCrawl-v0 \
#       --gym-packages contractile_gym --conf-file configs/zoo/sac.yml
# and by contractile-gym's benchmark and sweeps.  The zoo's MuJoCo settings (256x256,
# one gradient step per transition), with observations normalised (their scales span
# 1e-3 to 1e3) and a shorter warm-up.
ContractileCrawl-v0:
  n_timesteps: !!float 1e6
  policy: MlpPolicy
  n_envs: 1
  normalize: {norm_obs: true, norm_reward: false}
  env_kwargs: {action_mode: contraction}
  policy_kwargs: {net_arch: [256, 256]}
  learning_starts: 1000
  buffer_size: 1000000
  batch_size: 256
  learning_rate: !!float 3e-4
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
ContractileJump-v0:
  n_timesteps: !!float 1e6
  policy: MlpPolicy
  n_envs: 1
  normalize: {norm_obs: true, norm_reward: false}
  env_kwargs: {action_mode: couple}
  policy_kwargs: {net_arch: [256, 256]}
  learning_starts: 1000
  buffer_size: 1000000
  batch_size: 256
  learning_rate: !!float 3e-4
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
default:  # any other task, in its own default action mode
  n_timesteps: !!float 1e6
  policy: MlpPolicy
  n_envs: 1
  normalize: {norm_obs: true, norm_reward: false}
  policy_kwargs: {net_arch: [256, 256]}
  learning_starts: 1000
  buffer_size: 1000000
  batch_size: 256
  learning_rate: !!float 3e-4
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
