# Ray Tune search of PPO's hyperparameters on the crawl task.
#   contractile-gym sweep configs/sweeps/ppo_crawl.yaml --out runs/sweep_ppo_crawl
# Starts from the ContractileCrawl-v0 entry of configs/zoo/ppo.yml; 16 trials of 200k
# steps, ASHA stops the worse half at each of its rungs (every 50k steps), Optuna's TPE
# proposes the next values.  On 2 cores: two trials at a time, one core each.
algo: ppo
env_id: ContractileCrawl-v0
trials: 16
timesteps: 200000
eval_episodes: 5
metric: return
scheduler: asha
searcher: optuna
reports: 4
cpus_per_trial: 1
seed: 0
space:
  learning_rate: {loguniform: [3.0e-5, 1.0e-3]}
  n_epochs: {choice: [5, 10, 20]}
  gamma: {uniform: [0.95, 0.995]}
  gae_lambda: {uniform: [0.9, 0.99]}
  clip_range: {choice: [0.1, 0.2, 0.3]}
  ent_coef: {loguniform: [1.0e-5, 1.0e-2]}
  policy_kwargs.log_std_init: {uniform: [-1.5, 0.0]}
  policy_kwargs.net_arch: {choice: [[64, 64], [128, 128], [256, 256]]}
