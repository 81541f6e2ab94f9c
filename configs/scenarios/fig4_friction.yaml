# Paper Fig. 4, right column (sect. 7.3): the drop of fig4_frictionless with viscous
# friction.  The vertical motion is that of the frictionless run (to ~4e-9 m); at the
# first impact the spin jumps to the rolling value omega = -u/R and the horizontal speed
# drops from 5 to ~3.3 m/s (2/3 u0, as for a disk that starts rolling); the spin then
# decays.
#
# All values are legible: as fig4_frictionless plus nu_f = 6, beta_f/d0^6 = 1.6e10 Pa s/m
# (beta_f = 1.024e-6, printed "1e-6").
#
# Not as the paper says: the paper has the spin decay "slowly" after the bounces fade and
# credits the damping (35).  Here omega decays with an e-folding time of ~0.74 s (6.6 rad/s
# at 0.2 s, 2.5 at 1 s, 0.65 at 2 s, 0.17 at 3 s).  The cause is the viscous friction (36)
# on the points near the contact: with d > 0 they slide at v_tau ~ omega x^2 / (2R).
# Measured on a disk started at rest height with v = 3 m/s, omega = -6 rad/s: friction
# alone e-folds the spin in 0.81 s, damping alone in 3.0 s (that disk spins without
# rolling; a rolling disk has 3x the effective inertia, so ~9 s), both together 0.75 s.
# Kept as computed.
body:
  shape: disk
  size: 1.0
  rigid: true
  density: 1.0e3
contact:
  d0: 0.002
  nu_r: 8
  nu_d: 4
  beta_d_at_d0: 6.25e5   # Pa s/m  (beta_d = 1e-5)
  nu_f: 6
  beta_f_at_d0: 1.6e10   # Pa s/m  (beta_f = 1.024e-6)
initial:
  clearance: 0.15
  velocity: [5.0, 0.0]
run:
  t_end: 3.0
  tol: 1.0e-6          # energy-exact (the core's default, 1e-3, is the RL setting)
  output_interval: 0.005
plots:
  title: "Fig. 4 right: rigid disk dropped at 5 m/s with friction (starts rolling at impact)"
  points:
    C: [0.0, 0.0]
  outline_times: [0.0, 0.1, 0.2, 0.5, 1.0, 2.0]
