# TD3 hyperparameters in rl-baselines3-zoo's format, keyed by env id; `default` serves
# every other registered task (the zoo falls back to it too).  Read by
#   python -m rl_zoo3.train --algo td3 --env ContractileCrawl-v0 \
#       --gym-packages contractile_gym --conf-file configs/zoo/td3.yml
# and by contractile-gym's benchmark and sweeps.  The zoo's MuJoCo settings (400x300,
# Gaussian exploration noise 0.1, one gradient step per transition), with observations
# normalised and a shorter warm-up.
ContractileCrawl-v0:
  n_timesteps: !!float 1e6
  policy: MlpPolicy
  n_envs: 1
  normalize: {norm_obs: true, norm_reward: false}
  env_kwargs: {action_mode: contraction}
  policy_kwargs: {net_arch: [400, 300]}
  learning_starts: 1000
  buffer_size: 1000000
  batch_size: 256
  learning_rate: !!float 1e-3
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  noise_type: normal
  noise_std: 0.1
ContractileJump-v0:
  n_timesteps: !!float 1e6
  policy: MlpPolicy
  n_envs: 1
  normalize: {norm_obs: true, norm_reward: false}
  env_kwargs: {action_mode: couple}
  policy_kwargs: {net_arch: [400, 300]}
  learning_starts: 1000
  buffer_size: 1000000
  batch_size: 256
  learning_rate: !!float 1e-3
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  noise_type: normal
  noise_std: 0.1
default:  # any other task, in its own default action mode
  n_timesteps: !!float 1e6
  policy: MlpPolicy
  n_envs: 1
  normalize: {norm_obs: true, norm_reward: false}
  policy_kwargs: {net_arch: [400, 300]}
  learning_starts: 1000
  buffer_size: 1000000
  batch_size: 256
  learning_rate: !!float 1e-3
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  noise_type: normal
  noise_std: 0.1
