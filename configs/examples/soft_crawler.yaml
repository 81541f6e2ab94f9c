# Soft contractile disk crawling on a rough support: the paper's Fig. 9.
# The relaxed shape G is prescribed: eigenvalues gamma, 1/gamma with
# gamma(t) = 1 + (gamma0 - 1) sin(2 pi t / T), its eigenvector rotating at 0.87 pi / T.
body:
  shape: disk
  size: 1.0            # m, diameter
  density: 400.0       # kg/m^3
  c1: 6.0e4            # Pa
  mu: 100.0            # Pa s
  mu_v: 1.0e3          # Pa s
contact:
  d0: 0.002
  nu_r: 8
  nu_f: 6
  beta_f_at_d0: 1.6e10 # Pa s/m
drive:
  kind: rotating_contraction
  gamma0: 1.2
  period: 1.15         # s  -> omega = 2 pi / 1.15
  spin: 2.3766831379   # rad/s = 0.87 pi / 1.15
initial:
  clearance: 0.0013    # m, about where a disk rests with the calibrated alpha_r
run:
  t_end: 4.6           # s, four periods
  output_interval: 0.01
