# Paper Fig. 7 (sect. 7.5): a stiffer and heavier soft disk dropped from 100 d0 with a
# leftward velocity u0 = -1 m/s.  Friction makes it start rolling left at the first
# impact (omega R = -v_x), and it bounces a few times; it vibrates faster than the disk of
# Fig. 6 (shear mode omega^2 = 16 c1/(rho R^2): 31.2 Hz instead of 15.6 Hz) but bounces
# at about the same rate (every ~0.38 s).
#
# Legible: L = 1 m, d0 = 0.002 m, y0 = 100 d0, u0 = -1 m/s, rho = 1e3, nu_r = 8,
# nu_d = 2, nu_f = 2, beta_d = 0.
# Chosen:
#   c1 = 6e5 Pa (printed "6 x 10^? Pa"; "stiffer" than Fig. 6's 6e4).
#   mu = 1e2 Pa s (printed "10^? Pa s"), as in Fig. 6.
#   beta_f/d0^2 = 1e6 Pa s/m (beta_f = 4; printed "beta_f = 10^? alpha_r"): with nu_f = 2
#     a multiple 10^k alpha_r (alpha_r = 2.5e-18) is negligible unless k ~ 18.  This value
#     makes the disk roll after its first impact (omega R / |v_x| = 0.97 at 0.3 s) while it
#     brakes the 15 cm fall little (v_x -0.99 m/s at 0.1 s: a d^-2 field reaches far);
#     2.5e5 rolls only after the second impact, 2.5e7 already brakes v_x to -0.79 m/s in
#     the air.
#   tol = 3e-7 keeps the energy residual (6e-6) inside 1e-5.
body:
  shape: disk
  size: 1.0
  density: 1.0e3
  c1: 6.0e5
  mu: 100.0
contact:
  d0: 0.002
  nu_r: 8
  nu_d: 2
  nu_f: 2
  beta_f_at_d0: 1.0e6      # Pa s/m (beta_f = 4)
initial:
  clearance: 0.2           # m, 100 d0
  velocity: [-1.0, 0.0]    # m/s
run:
  t_end: 2.0
  output_interval: 0.002
  tol: 3.0e-7
plots:
  title: "Fig. 7: stiffer, heavier soft disk dropped at -1 m/s: rolls left, bounces, vibrates"
  points:
    B: [0.0, -0.5]
    C: [0.0, 0.0]
  outline_times: [0.0, 0.2, 0.6, 1.0, 1.4, 2.0]
