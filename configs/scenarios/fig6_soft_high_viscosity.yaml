# Paper Fig. 6 (d)-(e) (sect. 7.5): the drop of fig6_soft_low_viscosity with a higher
# viscosity mu = 5e2 Pa s: after a short while the dissipation slows down both the
# bouncing and the vibrations (free decay rate mu vol / K_e = 10 1/s instead of 2).
#
# Legible and chosen values: as fig6_soft_low_viscosity, except mu.
# Chosen: mu = 5e2 Pa s (printed "5 x 10^? Pa s", exponent illegible; the low run's 1e2
# times 5).
body:
  shape: disk
  size: 1.0
  density: 400.0
  c1: 6.0e4
  mu: 500.0
contact:
  d0: 0.002
  nu_r: 8
  nu_d: 2
  nu_f: 2
initial:
  clearance: 0.2
run:
  t_end: 3.0
  output_interval: 0.002
  tol: 2.0e-7
plots:
  title: "Fig. 6 (d-e): soft disk bounce with higher viscosity (mu = 500): vibrations die out"
  points:
    B: [0.0, -0.5]
    C: [0.0, 0.0]
  outline_times: [0.0, 0.21, 0.4, 3.0]
