# The paper's open-loop gaits, as evaluated by `contractile-gym evaluate baseline:NAME`:
# NAME-paper has the paper's values, NAME-tuned the values tuned on the environment.
# fig9: Fig. 9's rotating contraction (contraction mode). The paper's values are
#   period 1.15 s, gamma0 1.2, spin 0.87 pi / period; `mirror: true` crawls towards +x
#   (the env rewards +x). "Best-tuned" parameters from
#   contractile_gym.agents.evaluate.tune over
#   three successive grids (2 episodes each, scored by mean distance), 69 gaits in all:
#   period {0.6, 0.8, 1.15, 1.6} x gamma0 {1.1, 1.2, 1.28} x spin_ratio {0.5, 0.87, 1.3},
#   then period {1.15, 1.6, 2.2} x gamma0 {1.2, 1.28} x spin_ratio {0.2, 0.35, 0.5},
#   then period {0.9, 1.15, 1.4} x gamma0 1.28 x spin_ratio {0.05 .. 0.25}.
#   Best: period 1.15 s (the paper's), gamma0 1.28 (near the env's stretch bound 1.3),
#   spin 0.2 pi / T; the paper's own (1.2, 0.87) crawls about 4x less far.
# fig8: Fig. 8's couple Q = Q0 sin(2 pi t / T)(n n - tau tau), Q0 = ratio * mu_v (couple
#   mode). The paper's values are period 0.4 s, ratio 0.95 1/s. Best-tuned over period
#   {0.25 .. 3.0} x ratio {0.95 .. 2.0} (scored by peak clearance): period 1.5 s, ratio 2.0
#   (the env's max_couple caps the ratio at 2.0 with mu_v = 1e6).
fig9-paper:
  env_id: ContractileCrawl-v0
  params: {period: 1.15, gamma0: 1.2, spin_ratio: 0.87, mirror: true}
fig9-tuned:
  env_id: ContractileCrawl-v0
  params: {period: 1.15, gamma0: 1.28, spin_ratio: 0.2, mirror: true}
fig8-paper:
  env_id: ContractileJump-v0
  params: {period: 0.4, ratio: 0.95}
fig8-tuned:
  env_id: ContractileJump-v0
  params: {period: 1.5, ratio: 2.0}
# climb-shear: a shear of the relaxed shape parallel to the wall at full adhesion
#   (ShearClimb). Chosen over period {0.4, 0.6} s x rate {0.6, 0.8, 1.0} x the swing's
#   adhesion level {1.0, 0.9, 0.8, 0.7, 0.5, 0.3, 0} (scored by height climbed in 10 s):
#   a lower level in the swing only slid the body down and paid the release work.
climb-shear:
  env_id: ContractileClimb-v0
  params: {period: 0.6, rate: 1.0, adhesion: 1.0}
# reach-fig9: fig9-tuned towards the target, the side chosen once a period, paused while
#   faster than 0.15 m/s, frozen (no drive) within 3 cm, set off again beyond 6 cm
#   (ReachCrawl). Chosen over max_speed {0.05, 0.1, 0.15, 0.3, 0.5} x gamma0 {1.15, 1.28}
#   x stop_radius {0.03, 0.05} (6 episodes each, by return and final distance), then
#   0.15 and 0.3 on the 10 episodes of scripts/task_scores.py (return 5.3 against -0.6).
reach-fig9:
  env_id: ContractileReach-v0
  params: {period: 1.15, gamma0: 1.28, spin_ratio: 0.2, stop_radius: 0.03,
           restart_radius: 0.06, max_speed: 0.15}
