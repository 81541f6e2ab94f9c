# PPO on ContractileCrawl-v0, contraction mode (the action is the rate dG/dt G^-1).
# rl-baselines3-zoo style: env, vectorisation, normalisation, policy, PPO, budget.
env_id: ContractileCrawl-v0
env_kwargs:
  action_mode: contraction
  tol: 1.0e-4           # train where the physics is converged (docs/envs.md "Tolerance")
n_envs: 64              # bodies stepped in one compiled call
normalize:
  norm_obs: true
  norm_reward: true
  gamma: 0.99
policy: MlpPolicy
policy_kwargs:
  net_arch: [64, 64]
  log_std_init: -0.5
ppo:
  n_steps: 128          # 64 x 128 = 8192 transitions per update
  batch_size: 2048
  n_epochs: 10
  learning_rate: 3.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
total_timesteps: 1000000
seed: 0
checkpoint_every: 200000
eval_episodes: 5
