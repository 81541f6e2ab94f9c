# Paper Fig. 9b (sect. 7.6): the drive of fig9_crawl on a frictionless support.  All
# tractions are then normal to the support, so the horizontal momentum is conserved: the
# body cannot advance, and its centre moves straight up and down (x stays at 0 to
# round-off) while it pulses and turns.
#
# Legible and chosen values: as fig9_crawl, without friction.
# Note: the body's rotation angle here is sensitive to the tolerance (-44 rad at tol 1e-6,
# -26 rad at 5e-7 after 10 s: nothing fixes the spin), the centre's x is not.
body:
  shape: disk
  size: 1.0
  density: 400.0
  c1: 6.0e4
  mu: 100.0
  mu_v: 1.0e3
contact:
  d0: 0.002
  nu_r: 8
drive:
  kind: rotating_contraction
  gamma0: 1.2
  period: 1.15
  spin: 2.3766831379
initial:
  clearance: 0.0013
run:
  t_end: 10.0
  output_interval: 0.01
  tol: 5.0e-7
plots:
  title: "Fig. 9b: the same drive without friction: no advance, the centre goes straight up and down"
  points:
    B: [0.0, -0.5]
    C: [0.0, 0.0]
  outline_times: [0.0, 2.5, 5.0, 7.5, 10.0]
