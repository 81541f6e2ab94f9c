# Paper Fig. 5a (sect. 7.4): adhesion to a ceiling.  A rigid square is thrown up (and a
# little sideways) at a ceiling, its top face parallel to it, with the speed calibrated so
# that it arrives at ~0.3 m/s: it sticks without bouncing back, friction stops its
# sliding, and it hangs at the adhesive equilibrium (top face 1.12 mm below the ceiling).
# From t = 0.5 s its density is ramped up (the paper's trick, alpha_r stays calibrated to
# the initial density): the face hangs lower and lower and detaches when the weight
# exceeds the largest adhesive pull, then the body falls.
#
# Legible: L = 1 m, d0 = 0.002 m, nu_r = 8, nu_a = 6, nu_d = 3, nu_f = 6; beta_r, beta_a,
# beta_d, beta_f are multiples "4 x 10^?" of alpha_r (exponents illegible).
# Chosen (alpha_r = 2.5099e-18 Pa m^8, calibrated for rho = 1e3, rho not legible either):
#   beta_r = 4 alpha_r, beta_a = 4e6 alpha_r (per m^2): a flat face hangs at
#     sqrt((alpha_r + beta_r)/beta_a) = 1.118 mm without gravity, and the largest pull of a
#     face, at d* = sqrt(4 (alpha_r + beta_r) / (3 beta_a)) = 1.291 mm, carries a square of
#     density rho_c = 5.53e4 kg/m^3 (55x the initial one).  beta_a = 4e5 alpha_r cannot hold
#     the body at all; 4e7 would need a 1e3-fold ramp.
#   beta_d = 1e15 alpha_r = 2.51e-3 (beta_d/d0^3 = 3.14e5 Pa s/m, the scale of Figs. 3-4):
#     it captures approach speeds 0.2-1 m/s; 4e14 alpha_r lets a body arriving obliquely
#     tip and peel off, 4e15 alpha_r brakes the approach before the adhesive range.
#   beta_f = 4e9 alpha_r = 1.0e-8 (beta_f/d0^6 = 1.57e8 Pa s/m): it holds the body of
#     fig5_wall (creep ~2e-6 m/s at rho = 1e3).  With a viscous law one coefficient cannot
#     both hold a body on a wall and stop a slide on the ceiling gradually: here the
#     sideways 0.2 m/s is stopped within about a millisecond of reaching the adhesive range
#     (slip ~10 um), not the visible slow-down the paper describes.
#   Ramp: +2.5e4 kg/m^3/s in steps of 0.01 s from t = 0.5 s; detachment near t = 2.7 s.
body:
  shape: square
  size: 1.0
  rigid: true
  density: 1.0e3
contact:
  d0: 0.002
  nu_r: 8
  beta_r_over_alpha_r: 4.0
  nu_a: 6
  beta_a_over_alpha_r: 4.0e6   # 1/m^2
  nu_d: 3
  beta_d_at_d0: 3.1374e5       # Pa s/m: beta_d = 2.5099e-3 = 1e15 alpha_r
  nu_f: 6
  beta_f_at_d0: 1.5687e8       # Pa s/m: beta_f = 1.0040e-8 = 4e9 alpha_r
support:
  point: [0.0, 0.0]
  normal: [0.0, -1.0]          # a ceiling: the body is below it
initial:
  clearance: 0.3               # m, top face 0.3 m below the ceiling
  velocity: [0.2, 2.4445859]   # m/s: sqrt(2 g 0.3 + 0.3^2), arrives at ~0.3 m/s
density_ramp:
  start: 0.5
  rate: 2.5e4                  # kg/m^3/s
  interval: 0.01
run:
  t_end: 3.5
  tol: 1.0e-6          # energy-exact (the core's default, 1e-3, is the RL setting)
  output_interval: 0.005
plots:
  title: "Fig. 5a: rigid square sticks to a ceiling, detaches as its density is ramped up"
  points:
    A: [-0.5, 0.5]             # top face, left corner
    B: [0.5, 0.5]              # top face, right corner
  outline_times: [0.0, 0.25, 2.5, 3.0, 3.5]
