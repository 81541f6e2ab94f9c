# SAC on ContractileCrawl-v0, contraction mode: the quickstart's learner (contractile-gym
# quickstart).  Off-policy, one gradient step per transition: it learns to crawl in a
# budget of transitions a tenth of what PPO needs (docs/learning.md, benchmark).
env_id: ContractileCrawl-v0
env_kwargs:
  action_mode: contraction
  tol: 1.0e-4           # train where the physics is converged (docs/envs.md "Tolerance")
n_envs: 1
normalize:
  norm_obs: true        # the observation's scales span 1e-3 to 1e3
  norm_reward: false
  gamma: 0.99
policy: MlpPolicy
policy_kwargs:
  net_arch: [256, 256]
algo: sac
sac:
  learning_starts: 1000
  buffer_size: 100000   # holds every transition of the budget
  batch_size: 256
  learning_rate: 3.0e-4
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
total_timesteps: 20000
seed: 0
checkpoint_every: 0
eval_episodes: 5
