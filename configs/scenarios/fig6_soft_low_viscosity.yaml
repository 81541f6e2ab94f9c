# Paper Fig. 6 (a)-(c) (sect. 7.5): a soft elastic cylinder (disk of diameter L) dropped
# from 100 d0 onto the support, vertical motion only.  The centre C bounces, and the
# bottom point B shows, on top of these bounces, faster and smaller ones from the
# stretching: the free shear mode, omega^2 = 16 c1 / (rho R^2), i.e. 15.6 Hz (the corrected
# value, see docs/physics.md: 4 c1 vol / K_e would be a factor 2 low).  The low viscosity
# damps this only slightly.
#
# Legible: L = 1 m, d0 = 0.002 m, y0 = 100 d0, c1 = 6e4 Pa, rho = 4e2, nu_r = 8, nu_d = 2,
# nu_f = 2, beta_d = 0.
# Chosen:
#   mu = 1e2 Pa s (printed "10^? Pa s", exponent illegible): its free decay rate
#     mu vol / K_e = 2 1/s is "slight" over a 0.4 s flight; mu = 1e3 already damps the
#     vibration within a bounce.
#   beta_f = 0: the caption prints "beta_f = 10^? alpha_r" but the text says friction and
#     damping are neglected; with nu_f = 2 any multiple up to ~1e15 alpha_r is
#     negligible anyway, and in this symmetric vertical motion friction only brakes the
#     spreading of the contact patch.
#   tol = 2e-7 keeps the energy residual (4e-6) well inside 1e-5.
body:
  shape: disk
  size: 1.0
  density: 400.0
  c1: 6.0e4
  mu: 100.0
contact:
  d0: 0.002
  nu_r: 8
  nu_d: 2
  nu_f: 2
initial:
  clearance: 0.2           # m, 100 d0
run:
  t_end: 3.0
  output_interval: 0.002
  tol: 2.0e-7
plots:
  title: "Fig. 6 (a-c): soft disk bounces, the bottom B vibrates at the shear frequency (mu = 100)"
  points:
    B: [0.0, -0.5]         # bottom
    C: [0.0, 0.0]          # centre
  outline_times: [0.0, 0.21, 0.44, 0.64]
