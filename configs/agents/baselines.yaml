# The paper's open-loop gaits, as evaluated by `contractile-gym evaluate baseline:NAME`.
# fig9: Fig. 9's rotating contraction (contraction mode). The paper's values are
#   period 1.15 s, gamma0 1.2, spin 0.87 pi / period; `mirror: true` crawls towards +x
#   (the env rewards +x). "Best-tuned" parameters from agents.baselines.tune over
#   period {0.6, 0.8, 1.15, 1.6} x gamma0 {1.1, 1.2, 1.28} x spin_ratio {0.5, 0.87, 1.3, 2}
#   on the default env (1 episode each, scored by distance): see agents/pretrained/README.md.
# fig8: Fig. 8's couple Q = Q0 sin(2 pi t / T)(n n - tau tau), Q0 = ratio * mu_v (couple mode).
fig9:
  env_id: ContractileCrawl-v0
  params: {period: 1.15, gamma0: 1.2, spin_ratio: 0.5, mirror: true}
fig8:
  env_id: ContractileJump-v0
  params: {period: 0.4, ratio: 0.95}
