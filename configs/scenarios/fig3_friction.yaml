# Paper Fig. 3, right column (sect. 7.2): the rigid square of fig3_frictionless with
# viscous friction added.  Edge A no longer slides (it pivots on A), the body rocks on
# its face with bounces of A and B that fade, and the centre's path is different and
# longer than without friction; the first impact of B comes later.
#
# Legible: as fig3_frictionless, plus nu_f = 2, beta_f/d0^2 = 2.5e7 Pa s/m (beta_f = 100).
# Chosen: the start height 7.2312e-4 m (A's equilibrium height at theta0, as there).
body:
  shape: square
  size: 1.0
  rigid: true
  density: 1.0e3
contact:
  d0: 0.002
  nu_r: 8
  nu_d: 2
  beta_d_at_d0: 2.5e5    # Pa s/m  (beta_d = 1)
  nu_f: 2
  beta_f_at_d0: 2.5e7    # Pa s/m  (beta_f = 100)
initial:
  angle: 0.7775441817    # rad, 0.99 pi/4
  clearance: 7.2312e-4   # m
run:
  t_end: 3.0
  tol: 1.0e-6          # energy-exact (the core's default, 1e-3, is the RL setting)
  output_interval: 0.005
plots:
  title: "Fig. 3 right: rigid square falls off its edge A with friction (A pivots, rocking)"
  points:
    A: [-0.5, -0.5]
    B: [0.5, -0.5]
  outline_times: [0.0, 1.2, 1.6, 1.8, 3.0]
